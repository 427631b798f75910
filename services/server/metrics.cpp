#include "server/metrics.hpp"

#include "tolling/charging/charge_record.hpp"

#include <cmath>
#include <cstdio>

namespace urbantoll::server {
namespace {

void line(std::string& out, const std::string& name, const std::string& labels, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  out += name;
  if (!labels.empty()) out += "{" + labels + "}";
  out += ' ';
  out += buf;
  out += '\n';
}

void counter(std::string& out, const char* name, const char* help, std::uint64_t v) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " counter\n";
  line(out, name, "", static_cast<double>(v));
}

void gauge(std::string& out, const char* name, const char* help, double v) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " gauge\n";
  line(out, name, "", v);
}

}  // namespace

void LatencyHistogram::observe(double seconds) {
  if (!(seconds >= 0)) seconds = 0;  // NaN or a clock step
  std::size_t i = 0;
  while (i < kBounds.size() && seconds > kBounds[i]) ++i;
  buckets_[i].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(static_cast<std::uint64_t>(std::llround(seconds * 1e9)), std::memory_order_relaxed);
}

void LatencyHistogram::render(std::string& out, const std::string& name, const std::string& labels) const {
  std::uint64_t cumulative = 0;
  const std::string sep = labels.empty() ? "" : ",";
  for (std::size_t i = 0; i < kBounds.size(); ++i) {
    cumulative += buckets_[i].load(std::memory_order_relaxed);
    char le[32];
    std::snprintf(le, sizeof le, "%g", kBounds[i]);
    line(out, name + "_bucket", labels + sep + "le=\"" + le + "\"", static_cast<double>(cumulative));
  }
  cumulative += buckets_[kBounds.size()].load(std::memory_order_relaxed);
  line(out, name + "_bucket", labels + sep + "le=\"+Inf\"", static_cast<double>(cumulative));
  line(out, name + "_sum", labels, static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9);
  line(out, name + "_count", labels, static_cast<double>(cumulative));
}

std::uint64_t ServerMetrics::rejected_total() const {
  std::uint64_t n = 0;
  for (const auto& r : epochs_rejected) n += r.load(std::memory_order_relaxed);
  return n;
}

std::string render_prometheus(const ServerMetrics& m, const MetricGauges& g) {
  std::string out;
  out.reserve(8192);
  counter(out, "urbantoll_epochs_received_total", "GnssEpoch samples taken from DDS.",
          m.epochs_received.load(std::memory_order_relaxed));
  out +=
      "# HELP urbantoll_epochs_rejected_total Epochs refused before solving, by reason.\n"
      "# TYPE urbantoll_epochs_rejected_total counter\n";
  for (int r = 1; r < kRejectionReasons; ++r)
    line(out, "urbantoll_epochs_rejected_total",
         std::string("reason=\"") + service::to_string(static_cast<service::EpochRejection>(r)) + "\"",
         static_cast<double>(m.epochs_rejected[static_cast<std::size_t>(r)].load(std::memory_order_relaxed)));
  counter(out, "urbantoll_epochs_without_ephemeris_total",
          "Accepted epochs with no ephemeris for any of their satellites (fix status none).",
          m.epochs_without_ephemeris.load(std::memory_order_relaxed));
  counter(out, "urbantoll_fixes_published_total", "PositionFix samples written.",
          m.fixes_published.load(std::memory_order_relaxed));
  counter(out, "urbantoll_fixes_publish_failed_total", "PositionFix writes that failed.",
          m.fixes_publish_failed.load(std::memory_order_relaxed));
  counter(out, "urbantoll_fixes_stored_total", "Fix rows committed to the store.",
          m.fixes_stored.load(std::memory_order_relaxed));
  counter(out, "urbantoll_ephemerides_total", "Broadcast ephemerides accepted (topic and files).",
          m.ephemerides.load(std::memory_order_relaxed));
  counter(out, "urbantoll_ephemerides_rejected_total", "Malformed broadcast ephemeris samples.",
          m.ephemerides_rejected.load(std::memory_order_relaxed));
  counter(out, "urbantoll_ionosphere_total", "Ionosphere coefficient samples accepted.",
          m.ionosphere.load(std::memory_order_relaxed));
  counter(out, "urbantoll_vehicles_evicted_total", "Vehicles dropped after the idle timeout.",
          m.vehicles_evicted.load(std::memory_order_relaxed));
  counter(out, "urbantoll_fix_instances_unregistered_total",
          "PositionFix instances unregistered (evicted vehicles).",
          m.fix_instances_unregistered.load(std::memory_order_relaxed));
  counter(out, "urbantoll_allow_list_reloads_total", "Allow-list reloads (SIGHUP) that succeeded.",
          m.allow_list_reloads.load(std::memory_order_relaxed));
  counter(out, "urbantoll_allow_list_reload_errors_total", "Allow-list reloads that failed (old list kept).",
          m.allow_list_reload_errors.load(std::memory_order_relaxed));
  counter(out, "urbantoll_sequence_restarts_total",
          "Epochs accepted whose sequence number went back while their time moved on (a reboot).",
          m.sequence_restarts.load(std::memory_order_relaxed));
  counter(out, "urbantoll_epochs_late_total",
          "Epochs older than their vehicle's newest (re-sent after a restart), positioned single-epoch.",
          m.epochs_late.load(std::memory_order_relaxed));
  counter(out, "urbantoll_dds_samples_rejected_total",
          "Epoch samples the DDS reader itself refused (resource limits: instances).",
          m.dds_samples_rejected.load(std::memory_order_relaxed));
  counter(out, "urbantoll_fixes_store_duplicates_total",
          "Fixes of epochs already stored (acknowledged again with the stored fix).",
          m.fixes_store_duplicates.load(std::memory_order_relaxed));
  counter(out, "urbantoll_sender_positions_capped_total",
          "Fixes from sender-supplied satellite positions whose status was lowered (unverifiable, off the "
          "ground).",
          m.sender_positions_capped.load(std::memory_order_relaxed));
  out +=
      "# HELP urbantoll_trench_epochs_total Epochs the Urban Trench stage saw (--trench), by what it did.\n"
      "# TYPE urbantoll_trench_epochs_total counter\n";
  for (const gnss::TrenchState st :
       {gnss::TrenchState::NoPrior, gnss::TrenchState::NoSection, gnss::TrenchState::Applied})
    line(out, "urbantoll_trench_epochs_total", std::string("state=\"") + gnss::to_string(st) + "\"",
         static_cast<double>(m.trench_epochs[static_cast<std::size_t>(st)].load(std::memory_order_relaxed)));
  counter(out, "urbantoll_trench_nlos_satellites_total",
          "Satellites the Urban Trench predicted NLOS or blocked.",
          m.trench_nlos_satellites.load(std::memory_order_relaxed));
  counter(out, "urbantoll_trench_dropped_satellites_total",
          "Satellites the Urban Trench kept from the estimator (--nlos exclude, or beyond correction).",
          m.trench_dropped_satellites.load(std::memory_order_relaxed));
  out +=
      "# HELP urbantoll_road_epochs_total Epochs map-aided positioning saw (--roads), by its road state.\n"
      "# TYPE urbantoll_road_epochs_total counter\n";
  for (const gnss::RoadState st : {gnss::RoadState::NoPrior, gnss::RoadState::NoCandidate,
                                   gnss::RoadState::NoValid, gnss::RoadState::Matched})
    line(out, "urbantoll_road_epochs_total", std::string("state=\"") + gnss::to_string(st) + "\"",
         static_cast<double>(m.road_epochs[static_cast<std::size_t>(st)].load(std::memory_order_relaxed)));
  counter(out, "urbantoll_road_fixes_released_early_total",
          "Fixes released before the decoder's lag passed (their vehicle went quiet, or shutdown).",
          m.road_fixes_released_early.load(std::memory_order_relaxed));
  out +=
      "# HELP urbantoll_charges_total Charge records committed to the store (--zones), by evidence class.\n"
      "# TYPE urbantoll_charges_total counter\n";
  for (const charging::Evidence e : {charging::Evidence::Good, charging::Evidence::Degraded,
                                     charging::Evidence::Bridged, charging::Evidence::Entry})
    line(out, "urbantoll_charges_total", std::string("evidence=\"") + charging::to_string(e) + "\"",
         static_cast<double>(m.charges_stored[static_cast<std::size_t>(e)].load(std::memory_order_relaxed)));
  out +=
      "# HELP urbantoll_charged_metres_total Metres of the committed charge records.\n"
      "# TYPE urbantoll_charged_metres_total counter\n";
  line(out, "urbantoll_charged_metres_total", "",
       static_cast<double>(m.charged_mm.load(std::memory_order_relaxed)) / 1000.0);
  counter(out, "urbantoll_charged_minor_total", "Amount billed by the committed records, in minor units (held excluded).",
          m.charged_minor.load(std::memory_order_relaxed));
  counter(out, "urbantoll_charge_trips_total", "Trips the charging closed.", m.charge_trips.load(std::memory_order_relaxed));
  counter(out, "urbantoll_charge_fixes_refused_total",
          "Fixes the charging refused (duplicate or out of order for the vehicle's trip).",
          m.charge_fixes_refused.load(std::memory_order_relaxed));
  if (g.store_health) {
    const store::StoreHealth h = g.store_health();
    gauge(out, "urbantoll_store_healthy", "1 while the store commits, 0 while its commits fail.",
          h.healthy ? 1 : 0);
    counter(out, "urbantoll_store_commit_failures_total", "Failed store commit attempts (each is retried).",
            h.commit_failures);
    gauge(out, "urbantoll_store_queued_rows", "Fix rows waiting to be committed.",
          static_cast<double>(h.queued));
    gauge(out, "urbantoll_store_oldest_queued_seconds", "Age of the oldest fix row waiting to be committed.",
          h.oldest_queued_s);
  }
  if (g.epoch_writers)
    gauge(out, "urbantoll_epoch_writers", "DDS writers of epochs known from discovery.",
          static_cast<double>(g.epoch_writers()));
  out +=
      "# HELP urbantoll_queue_depth Epochs waiting in each shard queue.\n"
      "# TYPE urbantoll_queue_depth gauge\n";
  if (g.queue_depths) {
    const auto depths = g.queue_depths();
    for (std::size_t i = 0; i < depths.size(); ++i)
      line(out, "urbantoll_queue_depth", "shard=\"" + std::to_string(i) + "\"",
           static_cast<double>(depths[i]));
  }
  out +=
      "# HELP urbantoll_vehicles_tracked Vehicles with state in the server.\n"
      "# TYPE urbantoll_vehicles_tracked gauge\n";
  line(out, "urbantoll_vehicles_tracked", "",
       g.vehicles_tracked ? static_cast<double>(g.vehicles_tracked()) : 0.0);
  if (g.allow_list_size) {
    out +=
        "# HELP urbantoll_allow_list_vehicles Vehicle ids in the allow-list.\n"
        "# TYPE urbantoll_allow_list_vehicles gauge\n";
    line(out, "urbantoll_allow_list_vehicles", "", static_cast<double>(g.allow_list_size()));
  }
  out +=
      "# HELP urbantoll_stage_latency_seconds Latency per stage: queue (taken from DDS to worker), solve, "
      "store (append to commit), end_to_end (publisher clock to fix written; needs synchronised clocks).\n"
      "# TYPE urbantoll_stage_latency_seconds histogram\n";
  m.queue_wait.render(out, "urbantoll_stage_latency_seconds", "stage=\"queue\"");
  m.solve.render(out, "urbantoll_stage_latency_seconds", "stage=\"solve\"");
  m.store.render(out, "urbantoll_stage_latency_seconds", "stage=\"store\"");
  m.end_to_end.render(out, "urbantoll_stage_latency_seconds", "stage=\"end_to_end\"");
  return out;
}

}  // namespace urbantoll::server
