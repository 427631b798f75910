// The audit HTTP API on a free loopback port over the in-memory sample: every endpoint, bad
// parameters (400 with a JSON error), other methods (405), unknown paths (404), bounded answers.
#include "audit/audit_http.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <nlohmann/json.hpp>

#include "audit_sample.hpp"

namespace urbantoll {
namespace {

using nlohmann::json;

class AuditHttp : public ::testing::Test {
 protected:
  void SetUp() override {
    test::fill_sample(sample_);
    audit::AuditHttpOptions options;
    options.limits.max_charges = 2;  // the sample has 3: the bound shows
    server_ = std::make_unique<audit::AuditHttpServer>(sample_.reader, options);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  }
  /// GET `path`: status and body (parsed when JSON).
  std::pair<int, json> get(const std::string& path) {
    const auto res = client_->Get(path.c_str());
    if (!res) return {0, json()};
    content_type_ = res->get_header_value("Content-Type");
    body_ = res->body;
    return {res->status, content_type_ == "application/json" ? json::parse(res->body) : json()};
  }

  test::AuditSample sample_;
  std::unique_ptr<audit::AuditHttpServer> server_;
  std::unique_ptr<httplib::Client> client_;
  std::string content_type_, body_;
};

TEST_F(AuditHttp, Charges) {
  auto [status, body] = get("/v1/charges");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["count"], 2);
  EXPECT_EQ(body["truncated"], true);
  std::tie(status, body) = get("/v1/charges?vehicle=van-7&day=2026-03-03");
  EXPECT_EQ(status, 200);
  ASSERT_EQ(body["count"], 1);
  EXPECT_EQ(body["charges"][0]["evidence"], "entry");
  EXPECT_EQ(body["truncated"], false);
  std::tie(status, body) = get("/v1/charges?zone=ccz&trip=2026-03-02T08%3A15%3A00Z");
  EXPECT_EQ(body["count"], 2);
  std::tie(status, body) = get("/v1/charges?vehicle=nobody");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["count"], 0);
}

TEST_F(AuditHttp, BadParametersAre400WithTheReason) {
  auto [status, body] = get("/v1/charges?day=2026-02-30");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(body["error"], "day: 2026-02-30 is not a calendar date");
  std::tie(status, body) = get("/v1/charges?colour=red");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(body["error"], "unknown parameter 'colour'");
  std::tie(status, body) = get("/v1/charges?vehicle=a&vehicle=b");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(body["error"], "parameter 'vehicle' given twice");
  std::tie(status, body) = get("/v1/charges/explain?vehicle=car-1");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(body["error"], "parameter 'trip' is required");
  std::tie(status, body) = get("/v1/charges?vehicle=car%0A1");
  EXPECT_EQ(status, 400);
  EXPECT_EQ(body["error"], "vehicle: holds a control character");
  std::tie(status, body) = get("/v1/integrity?x=1");
  EXPECT_EQ(status, 400);
}

TEST_F(AuditHttp, ExplainVerifyIntegrityVehicles) {
  auto [status, body] = get("/v1/charges/explain?vehicle=car-1&trip=2026-03-02T08:15:00Z");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["charges"].size(), 2u);
  EXPECT_EQ(body["fixes"].size(), 25u);
  std::tie(status, body) = get("/v1/charges/explain?vehicle=car-1&trip=none");
  EXPECT_EQ(status, 404);
  EXPECT_EQ(body["error"], "no charge for this vehicle and trip");
  sample_.reader.break_chain("van-7", 1, "hash mismatch");
  std::tie(status, body) = get("/v1/chains/verify");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["intact"], false);
  EXPECT_EQ(body["chains"].size(), 2u);
  std::tie(status, body) = get("/v1/chains/verify?vehicle=car-1");
  EXPECT_EQ(body["intact"], true);
  EXPECT_EQ(body["chains"][0]["records"], 2);
  std::tie(status, body) = get("/v1/integrity");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(body["truncated"], true);  // limited to 2 of 3 records
  EXPECT_EQ(body["records"], 2);
  std::tie(status, body) = get("/v1/vehicles");
  EXPECT_EQ(body["vehicles"], json::array({"car-1", "van-7"}));
}

TEST_F(AuditHttp, TripReportIsHtml) {
  auto [status, body] = get("/v1/trips/car-1/2026-03-02T08:15:00Z/report.html");
  EXPECT_EQ(status, 200);
  EXPECT_EQ(content_type_, "text/html; charset=utf-8");
  EXPECT_NE(body_.find("id=\"matched-path\""), std::string::npos);
  std::tie(status, body) = get("/v1/trips/car-1/nope/report.html");
  EXPECT_EQ(status, 404);
}

TEST_F(AuditHttp, OtherMethodsAre405AndUnknownPaths404) {
  const auto post = client_->Post("/v1/charges", "{}", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
  EXPECT_EQ(post->get_header_value("Allow"), "GET");
  EXPECT_EQ(json::parse(post->body)["error"], "read-only API: GET only");
  const auto del = client_->Delete("/v1/vehicles");
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 405);
  const auto put = client_->Put("/v1/integrity", "x", "text/plain");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 405);
  auto [status, body] = get("/v1/nothing");
  EXPECT_EQ(status, 404);
  EXPECT_EQ(body["error"], "no such endpoint: /v1/nothing");
}

TEST(AuditHttpOptions, Checked) {
  audit::AuditHttpOptions o;
  EXPECT_EQ(o.validate(), "");
  o.port = 70000;
  EXPECT_NE(o.validate(), "");
  test::MemoryAuditReader reader;
  EXPECT_THROW(audit::AuditHttpServer(reader, o), std::invalid_argument);
}

}  // namespace
}  // namespace urbantoll
