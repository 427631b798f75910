// `urbantoll replay`: publishes recorded drives over DDS as a fleet of vehicles (keyed instances of
// one participant), with the ephemerides first, and collects the server's fixes (docs/replay.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "common/dds_convert.hpp"
#include "common/split_list.hpp"
#include "gnss/core/sat_id.hpp"
#include "replay/ephemeris_feed.hpp"
#include "replay/epoch_sender.hpp"
#include "replay/fix_collector.hpp"
#include "replay/fleet.hpp"
#include "replay/injection.hpp"
#include "replay/replay_participant.hpp"

namespace urbantoll::cli {
namespace {

using replay::Injection;

struct ReplayArgs {
  std::vector<std::string> sources;
  std::string nav;
  std::string format = "rinex";
  std::string systems = "GRECJ";
  std::size_t vehicles = 0;
  std::string speed = "max";
  bool stagger = false;  // spread the vehicles' epochs over the epoch interval
  int domain = 0;
  std::string id_prefix = "veh";
  double wait_fixes_s = 10.0;
  double match_timeout_s = 10.0;
  double settle_s = 0.5;
  double retry_window_s = 120.0;  // a write may keep failing this long (server restarting) before giving up
                                  // // after the ephemerides are acknowledged, before the first epoch
  std::string out;
  std::string out_vehicle;
  std::string security_dir;        // DDS Security files (deploy/security/make-certs.sh), empty = off
  std::string identity = "fleet";  // whose certificate and permissions in security_dir
  std::string interfaces;          // DDS network interfaces ("" = loopback, "all", addresses)
  std::string partition;           // hidden: the epoch publisher's partitions instead of the vehicle ids
  // Hidden: rejection tests.
  std::string inject;
  int inject_count = 5;
  std::size_t limit = 0;  // epochs per vehicle, 0 = all
};

using service::split_commas;

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

/// 0 = as fast as the writer allows.
double parse_speed(const std::string& s) {
  if (s == "max") return 0.0;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument("--speed must be a positive factor or max");
  return v;
}

/// Drops observations of systems outside the mask, like `solve --systems` does when reading.
void apply_system_mask(std::vector<replay::Source>& sources, std::uint32_t mask) {
  for (auto& s : sources)
    for (auto& e : s.epochs) {
      std::size_t keep = 0;
      for (std::size_t i = 0; i < e.sats.size(); ++i)
        if (mask & (1u << static_cast<int>(e.sats[i].sat.system))) e.sats[keep++] = e.sats[i];
      e.sats.resize(keep);
    }
}

int run_replay(const ReplayArgs& a) {
  if (a.format != "rinex" && a.format != "smartloc")
    throw std::invalid_argument("--format must be rinex or smartloc");
  if (a.domain < 0 || a.domain > 232) throw std::invalid_argument("--domain must be in 0..232");
  const double speed = parse_speed(a.speed);
  const Injection inject = replay::injection_from_string(a.inject);

  // Everything is read before anything is published: the publish loop never touches a file.
  const auto paths = replay::expand_sources(a.sources, a.format);
  auto sources = replay::load_sources(paths, a.format);
  apply_system_mask(sources, gnss::system_mask_from_string(a.systems));
  if (a.limit > 0)
    for (auto& s : sources)
      if (s.epochs.size() > a.limit) s.epochs.resize(a.limit);
  auto vehicles = replay::make_vehicles(sources.size(), a.vehicles, a.id_prefix);
  std::fprintf(stderr, "replay: %zu vehicle(s) from %zu source file(s)\n", vehicles.size(), sources.size());

  std::vector<std::string> ids;
  ids.reserve(vehicles.size());
  for (const auto& v : vehicles) ids.push_back(v.id);
  // Fixes are read (and so epochs answered) only when they are waited for or written out: a
  // vehicle identity under DDS Security may not read them.
  const bool reads_fixes = a.wait_fixes_s > 0.0 || !a.out.empty();
  replay::Outbox outbox(ids);
  replay::FixCollector collector(!a.out.empty(), a.out_vehicle, &outbox);
  replay::ReplayDdsOptions dds_options;  // (security helper: interfaces / partitions are set here too)
  dds_options.security = service::SecurityOptions{a.security_dir, a.identity};
  dds_options.interfaces = a.interfaces;
  dds_options.epoch_partitions = split_commas(a.partition);
  replay::ReplayParticipant participant(a.domain, ids, reads_fixes ? &collector : nullptr, dds_options);

  const auto nav_files = split_commas(a.nav);
  if (!nav_files.empty()) {
    if (!participant.wait_ephemeris_reader(a.match_timeout_s))
      throw std::runtime_error("no ephemeris reader matched on domain " + std::to_string(a.domain) +
                               " within " + seconds(a.match_timeout_s) +
                               " s (is `urbantoll serve` running?)");
    const auto counts = replay::publish_ephemerides(nav_files, participant);
    if (!participant.wait_ephemerides_acknowledged(a.match_timeout_s))
      throw std::runtime_error("the ephemerides were not acknowledged within " + seconds(a.match_timeout_s) +
                               " s");
    std::fprintf(stderr, "replay: published %zu ephemerides and %zu ionosphere sample(s)\n",
                 counts.ephemerides, counts.ionosphere);
    // An acknowledgment means the samples reached the server's reader, not that the server has
    // filed them: give it a moment, or its first epochs may be solved without them.
    std::this_thread::sleep_for(std::chrono::duration<double>(a.settle_s));
  }
  if (!participant.wait_epoch_reader(a.match_timeout_s))
    throw std::runtime_error("no GnssEpoch reader matched on domain " + std::to_string(a.domain) +
                             " within " + seconds(a.match_timeout_s) + " s (is `urbantoll serve` running?)");
  if (a.wait_fixes_s > 0.0 && !participant.wait_fix_writer(a.match_timeout_s))
    throw std::runtime_error("no PositionFix writer matched on domain " + std::to_string(a.domain) +
                             " within " + seconds(a.match_timeout_s) + " s");

  // --stagger: vehicle i publishes i/N of an epoch interval after the epoch time, as a fleet whose
  // receivers report at whole seconds but whose uplinks are spread, instead of all at once.
  std::vector<double> phase_s(vehicles.size(), 0.0);
  if (a.stagger && speed > 0.0) {
    const double interval_s = replay::median_epoch_interval_s(sources);
    for (std::size_t i = 0; i < vehicles.size(); ++i)
      phase_s[i] = interval_s * static_cast<double>(i) / static_cast<double>(vehicles.size());
  }
  replay::EpochMerge merge(sources, vehicles);
  replay::EpochSender sender(participant, sources, vehicles, reads_fixes ? &outbox : nullptr,
                             a.retry_window_s);
  ProgressBar bar("replay", merge.total());
  std::size_t published = 0;  // valid epochs
  std::size_t injected = 0;
  dds::GnssEpoch sample;
  replay::EpochMerge::Item item{};
  double first_time = 0.0;
  const auto start = std::chrono::steady_clock::now();
  const double start_wall_s = replay::wall_time_s();
  while (merge.next(item)) {
    if (published == 0) first_time = item.time_s;
    if (speed > 0.0) {
      const auto due =
          start +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>((item.time_s - first_time + phase_s[item.vehicle]) / speed));
      std::this_thread::sleep_until(due);
    }
    auto& v = vehicles[item.vehicle];
    // Injections: vehicle 1 only, after its epochs 10, 12, 14, ...
    const bool inject_here = inject != Injection::None && item.vehicle == 0 && item.epoch >= 10 &&
                             item.epoch % 2 == 0 && injected < static_cast<std::size_t>(a.inject_count);
    if (inject_here && inject == Injection::OutOfOrder) ++v.next_sequence;  // leaves a number unused below
    const std::uint64_t seq = v.next_sequence++;
    service::to_dds(v.id, seq, sources[v.source].epochs[item.epoch], replay::wall_time_s(), sample);
    sender.send(item.vehicle, seq, item.epoch, sample);
    ++published;
    if (inject_here) {
      dds::GnssEpoch bad = replay::make_bad_sample(inject, sample, v.next_sequence);
      bad.sent_time_s(replay::wall_time_s());
      sender.write_unkept(bad);
      ++injected;
    }
    bar.update(published);
  }
  const double publish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.finish();
  const double rate = publish_s > 0.0 ? static_cast<double>(published + injected) / publish_s : 0.0;
  std::printf("replay: published %zu epochs%s in %.3f s (%.0f epochs/s)\n", published + injected,
              injected
                  ? (" (" + std::to_string(injected) + " injected " + replay::to_string(inject) + ")").c_str()
                  : "",
              publish_s, rate);
  std::fflush(stdout);

  // One fix per valid epoch is expected; receiving them all implies every epoch was delivered.
  if (a.wait_fixes_s > 0.0)
    sender.wait_answers(a.wait_fixes_s);
  else if (!participant.wait_epochs_acknowledged(a.match_timeout_s))
    std::fprintf(stderr, "replay: warning: not every epoch was acknowledged within %s s\n",
                 seconds(a.match_timeout_s).c_str());
  const std::size_t received = collector.received();
  const std::size_t lost = received >= published ? 0 : published - received;
  if (!a.out.empty()) collector.write_csv(a.out);
  // End to end: fixes back per second, from the first epoch published to the last fix received.
  const double fix_span_s = collector.last_arrival_s() - start_wall_s;
  const double fixes_per_s =
      received > 0 && fix_span_s > 0.0 ? static_cast<double>(received) / fix_span_s : 0.0;
  const double p50 = collector.latency_ms(0.50);
  const double p99 = collector.latency_ms(0.99);
  std::printf("replay: fixes received %zu of %zu (lost %zu); latency epoch -> fix p50 %.2f ms, p99 %.2f ms\n",
              received, published, lost, p50, p99);
  if (sender.resent() > 0 || sender.write_retries() > 0 || collector.ignored() > 0)
    std::printf(
        "replay: re-sent %llu epoch(s) to a new server, %llu write retries, %zu repeated or foreign fix(es) "
        "ignored\n",
        static_cast<unsigned long long>(sender.resent()),
        static_cast<unsigned long long>(sender.write_retries()), collector.ignored());
  const auto per_vehicle = collector.per_vehicle();
  if (vehicles.size() <= 10)
    for (const auto& v : vehicles) {
      const auto it = per_vehicle.find(v.id);
      std::printf("replay:   %s (%s): %zu fixes\n", v.id.c_str(), sources[v.source].path.c_str(),
                  it == per_vehicle.end() ? std::size_t{0} : it->second);
    }
  if (!a.out.empty()) std::printf("replay: fixes written to %s\n", a.out.c_str());
  std::printf(
      "{\"vehicles\":%zu,\"published\":%zu,\"fixes_received\":%zu,\"lost\":%zu,\"epochs_per_s\":%.1f,"
      "\"latency_p50_ms\":%.3f,\"latency_p99_ms\":%.3f,\"fixes_per_s\":%.1f}\n",
      vehicles.size(), published + injected, received, lost, rate, p50, p99, fixes_per_s);
  return 0;
}

}  // namespace

std::function<int()> add_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* s = app.add_subcommand("replay", "Publish recorded drives over DDS as a fleet of vehicles");
  s->add_option("--source", args->sources, "Observation file(s) or directories of them, one vehicle each")
      ->required();
  s->add_option("--nav", args->nav, "Navigation file(s), comma-separated, published as ephemerides first");
  s->add_option("--format", args->format, "Input format: rinex | smartloc")->capture_default_str();
  s->add_option("--systems", args->systems, "Constellations to publish: letters of GRECJ")
      ->capture_default_str();
  s->add_option("--vehicles", args->vehicles,
                "Number of vehicles (sources cloned round-robin; 0 = one per source)")
      ->capture_default_str();
  s->add_flag("--stagger", args->stagger,
              "With a paced --speed: spread the vehicles' epochs evenly over the epoch interval");
  s->add_option("--speed", args->speed, "Replay speed: factor of real time (1 = real time), or max")
      ->capture_default_str();
  s->add_option("--domain", args->domain, "DDS domain id")->capture_default_str();
  s->add_option("--id-prefix", args->id_prefix, "Vehicle id prefix: <prefix>-0001, ...")
      ->capture_default_str();
  s->add_option("--wait-fixes", args->wait_fixes_s,
                "Seconds to wait for the fixes after publishing (0 = none)")
      ->capture_default_str();
  s->add_option("--match-timeout", args->match_timeout_s, "Seconds to wait for the server's readers to match")
      ->capture_default_str();
  s->add_option("--settle", args->settle_s, "Seconds between the ephemerides and the first epoch")
      ->capture_default_str();
  s->add_option("--retry-window", args->retry_window_s,
                "Seconds a write may keep failing (server away) before the replay gives up")
      ->capture_default_str();
  s->add_option("--out", args->out,
                "Write the received fixes as CSV (solve's columns), by vehicle and sequence");
  s->add_option("--out-vehicle", args->out_vehicle, "Only this vehicle's fixes in --out");
  s->add_option("--security", args->security_dir,
                "DDS Security: folder of deploy/security/make-certs.sh (CA, governance, certificates)");
  s->add_option("--identity", args->identity, "With --security: the certificate to use (fleet, a vehicle id)")
      ->capture_default_str();
  s->add_option("--interfaces", args->interfaces,
                "DDS network interfaces: IPv4 addresses, comma-separated, or all (default 127.0.0.1; "
                "docs/security.md)");
  // Hidden options for the rejection tests (docs/replay.md).
  s->add_option("--inject", args->inject, "duplicate | out-of-order | nan | bad-id | future")->group("");
  s->add_option("--inject-count", args->inject_count, "Bad samples to inject")->group("");
  s->add_option("--limit", args->limit, "Epochs per vehicle (0 = all)")->group("");
  s->add_option("--partition", args->partition, "Epoch publisher partitions instead of the vehicle ids")
      ->group("");
  return [args] { return run_replay(*args); };
}

}  // namespace urbantoll::cli
