#include "server/epoch_processor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/dds_convert.hpp"
#include "gnss/solver/measurement_builder.hpp"

namespace urbantoll::server {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double wall_clock_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

store::FixRecord to_record(const dds::PositionFix& f, const gnss::Fix& fix) {
  store::FixRecord r;
  r.vehicle = f.vehicle_id().to_string();
  r.seq = f.sequence_number();
  r.week = f.gps_week();
  r.tow = f.gps_tow_s();
  r.x = f.x_m();
  r.y = f.y_m();
  r.z = f.z_m();
  r.lat = f.lat_deg();
  r.lon = f.lon_deg();
  r.h = f.height_m();
  r.status = gnss::to_string(fix.status);
  r.mode = gnss::to_string(fix.mode);
  r.hpl = fix.hpl_m;
  r.vpl = fix.vpl_m;
  r.nsat = fix.satellites_used;
  r.excluded = f.excluded().to_string();
  return r;
}

}  // namespace

void EpochProcessor::reject(service::EpochRejection r, const dds::GnssEpoch& s) {
  ctx_.metrics->reject(r);
  ctx_.log->log(r, s.vehicle_id().to_string(), s.sequence_number());
}

bool EpochProcessor::in_time_window(double t) {
  std::atomic<double>& newest = *ctx_.newest_gps_s;
  double n = newest.load(std::memory_order_relaxed);
  if (n != 0.0 && std::fabs(t - n) > ctx_.time_window_s) return false;
  while (t > n && !newest.compare_exchange_weak(n, t, std::memory_order_relaxed)) {
  }
  return true;
}

void EpochProcessor::tick(std::chrono::steady_clock::time_point now) {
  if (ctx_.idle_timeout_s <= 0) return;
  // Sweep a tenth of the timeout apart (at least a second): a vehicle leaves at most 10 % late.
  const auto timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(ctx_.idle_timeout_s));
  if (now - last_sweep_ <
      std::max<std::chrono::steady_clock::duration>(timeout / 10, std::chrono::seconds(1)))
    return;
  last_sweep_ = now;
  const std::size_t n = vehicles_.evict_idle(now - timeout, [this](const std::string& id) {
    ctx_.publisher->forget(id);  // frees the fix writer's instance of that vehicle
  });
  if (n > 0) ctx_.metrics->vehicles_evicted.fetch_add(n, std::memory_order_relaxed);
}

void EpochProcessor::process(EpochItem& item) {
  using service::EpochRejection;
  ServerMetrics& m = *ctx_.metrics;
  m.queue_wait.observe(seconds_since(item.taken));
  const dds::GnssEpoch& s = item.sample;
  if (const EpochRejection r = service::from_dds(s, epoch_); r != EpochRejection::None) return reject(r, s);

  const std::string id = s.vehicle_id().to_string();
  if (!ctx_.admission->admits(id)) return reject(EpochRejection::UnknownVehicle, s);
  VehicleState& v = vehicles_.get(id);
  v.last_seen = item.taken;
  const std::uint64_t seq = s.sequence_number();
  if (v.has_seq && seq == v.last_seq) return reject(EpochRejection::Duplicate, s);
  if (v.has_seq && seq < v.last_seq) return reject(EpochRejection::OutOfOrder, s);
  if (epoch_.gps_time_valid && !in_time_window(service::gps_seconds(epoch_.time)))
    return reject(EpochRejection::TimeOutOfWindow, s);
  // The tracking filter needs time to advance (PositionEngine::solve refuses the same way).
  if (v.has_time && !(epoch_.time > v.last_time))
    return reject(epoch_.time == v.last_time ? EpochRejection::Duplicate : EpochRejection::OutOfOrder, s);
  v.has_seq = true;
  v.last_seq = seq;
  v.has_time = true;
  v.last_time = epoch_.time;

  const auto t_solve = std::chrono::steady_clock::now();
  // Ephemerides that arrived before this epoch are visible to it: a pending update is published
  // now rather than at the next periodic snapshot (an epoch that follows its ephemerides on the
  // wire must not be solved without them).
  ctx_.ephemerides->publish_if_due(true);
  const std::shared_ptr<const gnss::NavStore> nav = ctx_.ephemerides->current();
  const bool iono = nav->gps_klobuchar.valid || nav->beidou_klobuchar.valid;
  if (!v.engine || (iono && !v.engine_has_iono)) {
    // Built without a NavStore: measurements are built here on the snapshot of this epoch, so an
    // engine never holds a pointer to a snapshot that may be replaced.
    gnss::PositionEngineOptions o = ctx_.engine_options;
    if (!o.wls.gps_klobuchar.valid) o.wls.gps_klobuchar = nav->gps_klobuchar;
    if (!o.wls.beidou_klobuchar.valid) o.wls.beidou_klobuchar = nav->beidou_klobuchar;
    v.engine = std::make_unique<gnss::PositionEngine>(std::move(o), nullptr, ctx_.thresholds);
    v.engine_has_iono = iono;
  }
  gnss::MeasurementSet ms;
  gnss::BuildCounters c;
  gnss::build_measurements(epoch_, nav.get(), ctx_.engine_options.build, ms, &c);
  if (c.input > 0 && c.no_ephemeris == c.input)
    m.epochs_without_ephemeris.fetch_add(1, std::memory_order_relaxed);
  gnss::Fix fix = v.engine->solve_measurements(
      ms, epoch_.time, epoch_.gps_time_valid ? gnss::day_of_year(epoch_.time) : 180.0);
  fix.stamp_s = epoch_.stamp_s;
  fix.gps_time_valid = epoch_.gps_time_valid;
  fix.satellites_in = static_cast<int>(epoch_.sats.size());
  m.solve.observe(seconds_since(t_solve));

  dds::PositionFix out;
  service::to_dds(id, seq, fix, s.sent_time_s(), out);
  ctx_.publisher->publish(out);
  ctx_.store->append(to_record(out, fix));
  if (s.sent_time_s() > 0) m.end_to_end.observe(wall_clock_s() - s.sent_time_s());
}

}  // namespace urbantoll::server
