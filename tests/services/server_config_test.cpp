// `urbantoll serve --config FILE`: every documented key is read into ServerConfig (dash and
// underscore spellings), malformed files are errors naming the file, and validate() refuses each
// out-of-range value with a message naming the option.
#include "server/server_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "test_support.hpp"

namespace urbantoll::server {
namespace {

/// What load_json_config throws for `json` (empty when it does not throw); `cfg` gets the result.
std::string load_error(const test::TempFile& file, ServerConfig& cfg) {
  try {
    load_json_config(file.str(), cfg);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

std::string validate_error(const ServerConfig& cfg) {
  try {
    validate(cfg);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(ServerConfig, EveryDocumentedKeyIsRead) {
  const test::TempFile file(R"({
    "domain": 61, "db": "/var/lib/urbantoll/fixes.db", "workers": 8, "metrics-port": 9999,
    "nav": "a.19n,b.19b", "mode": "robust", "profile": "deploy/dds/profiles.xml", "duration": 12.5,
    "queue-capacity": 500, "time-window": 3600, "allow-list": "fleet.txt", "idle-timeout": 30,
    "max-vehicles": 1000, "sender-positions": "trust", "commit-delay": 0.25,
    "interfaces": "127.0.0.1,10.0.0.2", "security": "deploy/security/out", "identity": "server2"
  })");
  ServerConfig cfg;
  ASSERT_EQ(load_error(file, cfg), "");
  EXPECT_EQ(cfg.domain, 61);
  EXPECT_EQ(cfg.db, "/var/lib/urbantoll/fixes.db");
  EXPECT_EQ(cfg.workers, 8);
  EXPECT_EQ(cfg.metrics_port, 9999);
  EXPECT_EQ(cfg.nav, (std::vector<std::string>{"a.19n", "b.19b"}));
  EXPECT_EQ(cfg.positioning.mode, "robust");
  EXPECT_EQ(cfg.profile, "deploy/dds/profiles.xml");
  EXPECT_EQ(cfg.duration_s, 12.5);
  EXPECT_EQ(cfg.queue_capacity, 500u);
  EXPECT_EQ(cfg.time_window_s, 3600.0);
  EXPECT_EQ(cfg.allow_list, "fleet.txt");
  EXPECT_EQ(cfg.idle_timeout_s, 30.0);
  EXPECT_EQ(cfg.max_vehicles, 1000u);
  EXPECT_EQ(cfg.sender_positions, "trust");
  EXPECT_EQ(cfg.commit_delay_s, 0.25);
  EXPECT_EQ(cfg.interfaces, "127.0.0.1,10.0.0.2");
  EXPECT_EQ(cfg.security_dir, "deploy/security/out");
  EXPECT_EQ(cfg.identity, "server2");
  EXPECT_EQ(validate_error(cfg), "");
}

TEST(ServerConfig, UnderscoreSpellingsAreRead) {
  const test::TempFile file(R"({
    "metrics_port": 0, "queue_capacity": 7, "time_window": 60, "allow_list": "ids.txt",
    "idle_timeout": 0, "max_vehicles": 3, "sender_positions": "trust", "commit_delay": 0.5
  })");
  ServerConfig cfg;
  ASSERT_EQ(load_error(file, cfg), "");
  EXPECT_EQ(cfg.metrics_port, 0);
  EXPECT_EQ(cfg.queue_capacity, 7u);
  EXPECT_EQ(cfg.time_window_s, 60.0);
  EXPECT_EQ(cfg.allow_list, "ids.txt");
  EXPECT_EQ(cfg.idle_timeout_s, 0.0);
  EXPECT_EQ(cfg.max_vehicles, 3u);
  EXPECT_EQ(cfg.sender_positions, "trust");
  EXPECT_EQ(cfg.commit_delay_s, 0.5);
}

TEST(ServerConfig, PositioningKeysOfSolveAreRead) {
  const test::TempFile file(R"({
    "mode": "raim", "systems": "GC", "elmask": 15, "iono": "none", "tropo": "saastamoinen",
    "weight": "elevation", "pfa": 0.01, "pmd": 0.002, "max_exclusions": 2, "sigma-cn0": 3.5,
    "cn0_ref": 42, "cn0-decade": 15, "inlier_sigma": 4, "trials": 40
  })");
  ServerConfig cfg;
  ASSERT_EQ(load_error(file, cfg), "");
  const service::PositioningSettings& p = cfg.positioning;
  EXPECT_EQ(p.mode, "raim");
  EXPECT_EQ(p.systems, "GC");
  EXPECT_EQ(p.elmask_deg, 15.0);
  EXPECT_EQ(p.iono, "none");
  EXPECT_EQ(p.tropo, "saastamoinen");
  EXPECT_EQ(p.weight, "elevation");
  EXPECT_EQ(p.pfa, 0.01);
  EXPECT_EQ(p.pmd, 0.002);
  EXPECT_EQ(p.max_exclusions, 2);
  EXPECT_EQ(p.sigma_cn0_m, 3.5);
  EXPECT_EQ(p.cn0_ref_dbhz, 42.0);
  EXPECT_EQ(p.cn0_decade_db, 15.0);
  EXPECT_EQ(p.inlier_sigma, 4.0);
  EXPECT_EQ(p.trials, 40);
  EXPECT_EQ(validate_error(cfg), "");
}

TEST(ServerConfig, AbsentKeysKeepTheirValues) {
  const test::TempFile file(R"({"domain": 5})");
  ServerConfig cfg;
  cfg.workers = 3;
  ASSERT_EQ(load_error(file, cfg), "");
  EXPECT_EQ(cfg.domain, 5);
  EXPECT_EQ(cfg.workers, 3);
  EXPECT_EQ(cfg.db, ServerConfig{}.db);
  EXPECT_EQ(cfg.positioning.mode, "track");
  EXPECT_EQ(cfg.max_vehicles, 200000u);
}

TEST(ServerConfig, NavIsACommaStringOrAnArray) {
  ServerConfig cfg;
  ASSERT_EQ(load_error(test::TempFile(R"({"nav": "x.19n,,y.19b,"})"), cfg), "");
  EXPECT_EQ(cfg.nav, (std::vector<std::string>{"x.19n", "y.19b"}));
  ASSERT_EQ(load_error(test::TempFile(R"({"nav": ["p,q.19n", "r.19b"]})"), cfg), "");
  EXPECT_EQ(cfg.nav, (std::vector<std::string>{"p,q.19n", "r.19b"}));  // array items are not split
  ASSERT_EQ(load_error(test::TempFile(R"({"nav": []})"), cfg), "");
  EXPECT_TRUE(cfg.nav.empty());
}

TEST(ServerConfig, UnknownKeyIsAnErrorNamingItAndTheFile) {
  const test::TempFile file(R"({"domain": 1, "metrics-prot": 9464})");
  ServerConfig cfg;
  const std::string e = load_error(file, cfg);
  EXPECT_NE(e.find("metrics-prot"), std::string::npos) << e;
  EXPECT_NE(e.find(file.str()), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(ServerConfig, HiddenNullSinkIsNoConfigKey) {
  ServerConfig cfg;
  EXPECT_NE(load_error(test::TempFile(R"({"null-sink": true})"), cfg), "");
  EXPECT_FALSE(cfg.null_sink);
}

TEST(ServerConfig, ValueOfTheWrongTypeIsAnError) {
  for (const char* json : {R"({"workers": "four"})", R"({"db": 3})", R"({"nav": 7})", R"({"nav": [1, 2]})",
                           R"({"duration": "10s"})", R"({"max-vehicles": "many"})", R"({"mode": ["track"]})",
                           R"({"domain": null})"}) {
    const test::TempFile file(json);
    ServerConfig cfg;
    const std::string e = load_error(file, cfg);
    EXPECT_NE(e, "") << json;
    EXPECT_NE(e.find(file.str()), std::string::npos) << e;
  }
}

TEST(ServerConfig, SyntaxErrorIsAnErrorNamingTheFile) {
  for (const char* text : {R"({"domain": 3,)", "", "domain = 3", R"({"domain": 3)"}) {
    const test::TempFile file(text);
    ServerConfig cfg;
    const std::string e = load_error(file, cfg);
    EXPECT_NE(e.find(file.str()), std::string::npos) << '\'' << text << "': " << e;
  }
}

// BUG (disabled until fixed): load_json_config reads with `in >> j`, which stops after the first
// JSON value, so text after the top-level object is ignored: `{"domain": 3} {"domain": 4}`
// loads domain 3 without an error (expected: a syntax error naming the file). nlohmann::json::
// parse(in) would refuse it.
TEST(ServerConfig, TrailingTextIsASyntaxError) {
  const test::TempFile file(R"({"domain": 3} {"domain": 4})");
  ServerConfig cfg;
  const std::string e = load_error(file, cfg);
  EXPECT_NE(e.find(file.str()), std::string::npos) << e;
}

TEST(ServerConfig, NegativeMaxVehiclesIsRefused) {
  const test::TempFile file(R"({"max-vehicles": -1})");
  ServerConfig cfg;
  const std::string e = load_error(file, cfg);
  EXPECT_TRUE(e != "" || validate_error(cfg).find("max-vehicles") != std::string::npos)
      << "max_vehicles " << cfg.max_vehicles;
}

// Regression: nlohmann's get<T>() cast a number outside its field's type, so
// `{"queue-capacity": -1}` gave 18446744073709551615 (every shard queue unbounded: no
// back-pressure to the DDS reader), `{"domain": 4294967357}` domain 61, `{"workers": 4294967298}`
// 2, and a fraction was truncated; validate() accepted them all.
TEST(ServerConfig, NumberOutOfItsFieldsRangeIsRefused) {
  for (const char* json : {R"({"queue-capacity": -1})", R"({"domain": 4294967357})",
                           R"({"workers": 4294967298})", R"({"workers": 2.7})"}) {
    const test::TempFile file(json);
    ServerConfig cfg;
    const std::string e = load_error(file, cfg);
    EXPECT_NE(e, "") << json << " loaded as queue_capacity " << cfg.queue_capacity << ", domain "
                     << cfg.domain << ", workers " << cfg.workers;
    EXPECT_NE(e.find(file.str()), std::string::npos) << e;
  }
}

TEST(ServerConfig, TopLevelMustBeAnObject) {
  const test::TempFile file(R"(["domain", 3])");
  ServerConfig cfg;
  const std::string e = load_error(file, cfg);
  EXPECT_NE(e.find("object"), std::string::npos) << e;
  EXPECT_NE(e.find(file.str()), std::string::npos) << e;
}

TEST(ServerConfig, UnreadableFileIsAnError) {
  const test::TempFile missing;  // path only, never written
  ServerConfig cfg;
  const std::string e = load_error(missing, cfg);
  EXPECT_NE(e.find(missing.str()), std::string::npos) << e;
}

TEST(ServerConfig, DefaultsAreValid) { EXPECT_EQ(validate_error(ServerConfig{}), ""); }

/// validate() of the defaults with one change: the message, or "" when accepted.
template <class Change>
std::string validate_with(Change change) {
  ServerConfig cfg;
  change(cfg);
  return validate_error(cfg);
}

#define EXPECT_REFUSED_NAMING(option, change)                                        \
  do {                                                                               \
    const std::string e = validate_with([](ServerConfig& c) { change; });            \
    EXPECT_NE(e.find(option), std::string::npos) << #change << " -> \"" << e << '"'; \
  } while (0)
#define EXPECT_ACCEPTED(change) EXPECT_EQ(validate_with([](ServerConfig& c) { change; }), "") << #change

TEST(ServerConfig, ValidateRefusesEachOutOfRangeValueNamingTheOption) {
  EXPECT_REFUSED_NAMING("domain", c.domain = 233);
  EXPECT_REFUSED_NAMING("domain", c.domain = -1);
  EXPECT_REFUSED_NAMING("workers", c.workers = 0);
  EXPECT_REFUSED_NAMING("workers", c.workers = 257);
  EXPECT_REFUSED_NAMING("metrics-port", c.metrics_port = 70000);
  EXPECT_REFUSED_NAMING("metrics-port", c.metrics_port = -1);
  EXPECT_REFUSED_NAMING("duration", c.duration_s = -1);
  EXPECT_REFUSED_NAMING("queue-capacity", c.queue_capacity = 0);
  EXPECT_REFUSED_NAMING("time-window", c.time_window_s = 0);
  EXPECT_REFUSED_NAMING("time-window", c.time_window_s = std::nan(""));
  EXPECT_REFUSED_NAMING("idle-timeout", c.idle_timeout_s = -1);
  EXPECT_REFUSED_NAMING("mode", c.positioning.mode = "fast");
  EXPECT_REFUSED_NAMING("db", c.db = "");
  EXPECT_REFUSED_NAMING("max-vehicles", c.max_vehicles = 0);
  EXPECT_REFUSED_NAMING("max-vehicles", c.max_vehicles = 5000001);
  EXPECT_REFUSED_NAMING("sender-positions", c.sender_positions = "maybe");
  EXPECT_REFUSED_NAMING("commit-delay", c.commit_delay_s = 0);
  EXPECT_REFUSED_NAMING("commit-delay", c.commit_delay_s = 2);
  EXPECT_REFUSED_NAMING("system", c.positioning.systems = "X");
  EXPECT_REFUSED_NAMING("iono", c.positioning.iono = "ionex");
  EXPECT_NE(validate_with([](ServerConfig& c) { c.positioning.pfa = 2; }), "");
}

TEST(ServerConfig, ValidateAcceptsTheBoundaries) {
  EXPECT_ACCEPTED(c.domain = 232);
  EXPECT_ACCEPTED(c.workers = 1);
  EXPECT_ACCEPTED(c.workers = 256);
  EXPECT_ACCEPTED(c.metrics_port = 0);
  EXPECT_ACCEPTED(c.metrics_port = 65535);
  EXPECT_ACCEPTED(c.idle_timeout_s = 0);
  EXPECT_ACCEPTED(c.max_vehicles = 1);
  EXPECT_ACCEPTED(c.max_vehicles = 5000000);
  EXPECT_ACCEPTED(c.commit_delay_s = 0.001);
  EXPECT_ACCEPTED(c.commit_delay_s = 1.0);
  for (const char* mode : {"spp", "raim", "robust", "track"}) {
    ServerConfig cfg;
    cfg.positioning.mode = mode;
    EXPECT_EQ(validate_error(cfg), "") << mode;
  }
}

}  // namespace
}  // namespace urbantoll::server
