#include "server/epoch_processor.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/charge_fix_convert.hpp"
#include "common/dds_convert.hpp"
#include "server/fix_record.hpp"

namespace urbantoll::server {
namespace {

using service::EpochRejection;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The server's clock on the GPS scale (seconds since 1980-01-06; leap seconds ignored: 18 s
/// are nothing against a window of hours).
double gps_now_s() {
  constexpr double kUnixToGps_s = 315964800.0;
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
         kUnixToGps_s;
}

/// A shard releases memory to the system after an eviction sweep that freed at least this many
/// vehicles (~3 KB each): glibc keeps freed heap at its peak otherwise.
constexpr std::size_t kTrimAfterEvictions = 256;

}  // namespace

void EpochProcessor::reject(EpochRejection r, const dds::GnssEpoch& s) {
  ctx_.metrics->reject(r);
  ctx_.log->log(r, s.vehicle_id().to_string(), s.sequence_number());
}

EpochProcessor::EpochProcessor(const ProcessingContext& ctx) : ctx_(ctx) {
  if (ctx_.charging) charger_ = std::make_unique<charging::Charger>(ctx_.charging);
}

void EpochProcessor::tick(Clock::time_point now) {
  release_quiet(now);
  close_silent_trips(now);
  if (ctx_.idle_timeout_s <= 0) return;
  // Sweep a tenth of the timeout apart (at least a second): a vehicle leaves at most 10 % late.
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(ctx_.idle_timeout_s));
  if (now - last_sweep_ < std::max<Clock::duration>(timeout / 10, std::chrono::seconds(1))) return;
  last_sweep_ = now;
  const std::size_t n = vehicles_.evict_idle(
      now - timeout, ctx_.store->answered(), [this](const std::string& id, const VehicleState& v) {
        if (v.has_fix_instance)
          ctx_.publisher->forget(id);                     // frees the fix writer's instance of that vehicle
        if (charger_) charger_->forget(id, charge_out_);  // its open trip closes
      });
  emit_charges();
  if (n == 0) return;
  ctx_.metrics->vehicles_evicted.fetch_add(n, std::memory_order_relaxed);
  ctx_.vehicles_tracked->fetch_sub(n, std::memory_order_relaxed);
  if (n >= kTrimAfterEvictions) malloc_trim(0);
}

EpochRejection EpochProcessor::check_time() const {
  // Absolute bound: no receiver reports a time far in the server's future. (The lower bounds,
  // GPS week >= 1024 and a stamp >= 0, are checked with the sample in service::from_dds.)
  const double latest_s = gps_now_s() + ctx_.time_window_s;
  if (epoch_.gps_time_valid)
    return service::gps_seconds(epoch_.time) > latest_s ? EpochRejection::TimeOutOfWindow
                                                        : EpochRejection::None;
  return epoch_.stamp_s > latest_s ? EpochRejection::BadTime : EpochRejection::None;
}

EpochRejection EpochProcessor::check_writer(const EpochItem& item, const std::string& id,
                                            VehicleState* v) const {
  // A writer naming partitions speaks only for the vehicles it names (with DDS Security the
  // permissions bind its partitions to its certificate); a writer without partitions only
  // unsecured.
  const WriterDirectory::Partitions p = ctx_.writers->names(item.writer, id);
  if (p == WriterDirectory::Partitions::NotNamed) return EpochRejection::WriterMismatch;
  if (ctx_.secure && p != WriterDirectory::Partitions::Named) return EpochRejection::WriterMismatch;
  // Unsecured, anyone may name any partition: a vehicle is bound to the live writer that spoke
  // for it first. Secured, partitions are granted by signed permissions: every writer naming the
  // vehicle may (a restarted gateway before its old writer left discovery, a fail-over unit).
  if (ctx_.secure) return EpochRejection::None;
  if (v && v->writer != item.writer && v->writer != WriterKey{} && ctx_.writers->alive(v->writer))
    return EpochRejection::WriterMismatch;
  return EpochRejection::None;
}

EpochRejection EpochProcessor::check_order(const VehicleState* v, std::uint64_t seq, Clock::time_point now,
                                           Order& order) const {
  if (!v) {
    order = Order::First;
    return EpochRejection::None;
  }
  // Time orders the epochs; the sequence number only names them (it restarts when a unit reboots).
  if (epoch_.time == v->last_time)
    return seq < v->last_seq ? EpochRejection::OutOfOrder : EpochRejection::Duplicate;
  const double ahead_s = epoch_.time - v->last_time;
  const double elapsed_s = std::chrono::duration<double>(now - v->last_time_at).count();
  if (ahead_s > elapsed_s + ctx_.time_window_s || -ahead_s > ctx_.time_window_s)
    return EpochRejection::TimeOutOfWindow;
  order = ahead_s > 0 ? Order::Newer : Order::Late;
  return EpochRejection::None;
}

VehicleState& EpochProcessor::admit(const std::string& id, VehicleState* v, const EpochItem& item,
                                    Order order) {
  if (!v) {
    v = &vehicles_.create(id);
    ctx_.vehicles_tracked->fetch_add(1, std::memory_order_relaxed);
  }
  const std::uint64_t seq = item.sample.sequence_number();
  if (order == Order::Newer && seq <= v->last_seq)
    ctx_.metrics->sequence_restarts.fetch_add(1, std::memory_order_relaxed);
  if (order == Order::Late) ctx_.metrics->epochs_late.fetch_add(1, std::memory_order_relaxed);
  if (order != Order::Late) {
    v->last_seq = seq;
    v->last_time = epoch_.time;
    v->last_time_at = item.taken;
  }
  v->writer = item.writer;
  v->last_seen = item.taken;
  return *v;
}

namespace {
void count_trench(const gnss::TrenchSummary& t, ServerMetrics& m) {
  if (t.state == gnss::TrenchState::Off) return;
  m.trench_epochs[static_cast<std::size_t>(t.state)].fetch_add(1, std::memory_order_relaxed);
  m.trench_nlos_satellites.fetch_add(static_cast<std::uint64_t>(t.nlos + t.blocked),
                                     std::memory_order_relaxed);
  m.trench_dropped_satellites.fetch_add(static_cast<std::uint64_t>(t.dropped), std::memory_order_relaxed);
}

void count_road(const gnss::RoadMatch& r, ServerMetrics& m) {
  if (r.state == gnss::RoadState::Off) return;
  m.road_epochs[static_cast<std::size_t>(r.state)].fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

gnss::Fix EpochProcessor::solve(VehicleState& v, Order order, const gnss::NavStore& nav) {
  const gnss::SolveContext context{&nav, ctx_.sections, ctx_.roads};
  if (order == Order::Late) {
    // An epoch older than the vehicle's newest (re-sent after a restart) cannot enter its tracking
    // filter: a single-epoch pipeline positions it, the vehicle's own is left as it is.
    gnss::PipelineOptions o = ctx_.pipeline_options;
    if (o.mode == gnss::SolveMode::Track) o.mode = gnss::SolveMode::Robust;
    gnss::PositioningPipeline late(std::move(o), ctx_.thresholds);
    return late.solve(epoch_, context);
  }
  if (!v.pipeline)
    v.pipeline = std::make_unique<gnss::PositioningPipeline>(ctx_.pipeline_options, ctx_.thresholds);
  const gnss::BuildCounters before = v.pipeline->build_counters();
  gnss::Fix fix = v.pipeline->solve(epoch_, context);
  const gnss::BuildCounters& after = v.pipeline->build_counters();
  const int input = after.input - before.input;
  if (input > 0 && after.no_ephemeris - before.no_ephemeris == input)
    ctx_.metrics->epochs_without_ephemeris.fetch_add(1, std::memory_order_relaxed);
  return fix;
}

void EpochProcessor::store(const std::string& id, const HeldFixTag& tag, VehicleState& v,
                           const gnss::Fix& fix) {
  // Published by the store once committed (serve_command): a fix a vehicle receives is stored.
  std::string_view segment;
  if (ctx_.roads && fix.road.state == gnss::RoadState::Matched)
    segment = ctx_.roads->segment(fix.road.key).id;
  dds::PositionFix out;
  service::to_dds(id, tag.sequence, fix, tag.sent_time_s, out, segment);
  v.store_ticket = ctx_.store->append(to_record(out, tag.time_ns));
  v.has_fix_instance = true;
  if (charger_) charge(id, tag, fix);
}

void EpochProcessor::charge(const std::string& id, const HeldFixTag& tag, const gnss::Fix& fix) {
  const charging::FixOutcome o = charger_->add(id, service::to_charge_fix(fix, tag.sequence), charge_out_);
  if (o == charging::FixOutcome::Duplicate || o == charging::FixOutcome::OutOfOrder)
    ctx_.metrics->charge_fixes_refused.fetch_add(1, std::memory_order_relaxed);
  emit_charges();
}

void EpochProcessor::emit_charges() {
  if (!charger_) return;
  if (!charge_out_.trips.empty())
    ctx_.metrics->charge_trips.fetch_add(charge_out_.trips.size(), std::memory_order_relaxed);
  for (auto& r : charge_out_.records) ctx_.charges->append(std::move(r));
  charge_out_.records.clear();
  charge_out_.trips.clear();
}

void EpochProcessor::close_silent_trips(Clock::time_point now) {
  // The server's clock, not the fixes': replayed drives carry old times. Once a second at most;
  // the vehicle's held fixes were released (held_release_s < trip_silence_s) before its trip closes.
  if (!charger_ || now - last_trip_check_ < std::chrono::seconds(1)) return;
  last_trip_check_ = now;
  const auto cutoff = now - std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(ctx_.charging->options.trip_silence_s));
  vehicles_.for_each([&](const std::string& id, VehicleState& v) {
    if (v.last_seen >= cutoff) return;
    release_held(id, v);
    charger_->close(id, charge_out_);
  });
  emit_charges();
}

void EpochProcessor::close_all_trips() {
  if (!charger_) return;
  charger_->close_all(charge_out_);
  emit_charges();
}

void EpochProcessor::hold_or_store(const std::string& id, const HeldFixTag& tag, VehicleState& v,
                                   gnss::Fix fix, Order order) {
  // A late epoch was positioned by a pipeline of its own (no decoder history): nothing revises it.
  if (ctx_.road_lag == 0 || order == Order::Late) return store(id, tag, v, fix);
  if (!v.held) v.held = std::make_unique<HeldFixes>(ctx_.road_lag);
  v.held->push(std::move(fix), tag, [&](const gnss::Fix& f, const HeldFixTag& t) { store(id, t, v, f); });
}

void EpochProcessor::release_held(const std::string& id, VehicleState& v) {
  if (!v.held || v.held->empty()) return;
  ctx_.metrics->road_fixes_released_early.fetch_add(v.held->size(), std::memory_order_relaxed);
  v.held->flush([&](const gnss::Fix& f, const HeldFixTag& t) { store(id, t, v, f); });
}

void EpochProcessor::release_quiet(Clock::time_point now) {
  // Once a second at most: held fixes wait for newer epochs, a vehicle that went quiet sends none.
  if (ctx_.road_lag == 0 || now - last_release_ < std::chrono::seconds(1)) return;
  last_release_ = now;
  const auto cutoff =
      now - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(ctx_.held_release_s));
  vehicles_.for_each([&](const std::string& id, VehicleState& v) {
    if (v.last_seen < cutoff) release_held(id, v);
  });
}

void EpochProcessor::release_all_held() {
  vehicles_.for_each([this](const std::string& id, VehicleState& v) { release_held(id, v); });
}

void EpochProcessor::process(EpochItem& item) {
  ServerMetrics& m = *ctx_.metrics;
  m.queue_wait.observe(seconds_since(item.taken));
  const dds::GnssEpoch& s = item.sample;
  const Clock::time_point now = item.taken;
  if (const EpochRejection r = service::from_dds(s, epoch_); r != EpochRejection::None) return reject(r, s);
  if (const EpochRejection r = check_time(); r != EpochRejection::None) return reject(r, s);

  const std::string id = s.vehicle_id().to_string();
  if (!ctx_.admission->admits(id)) return reject(EpochRejection::UnknownVehicle, s);
  VehicleState* known = vehicles_.find(id);
  if (!known && ctx_.vehicles_tracked->load(std::memory_order_relaxed) >= ctx_.max_vehicles)
    return reject(EpochRejection::VehicleLimit, s);
  if (const EpochRejection r = check_writer(item, id, known); r != EpochRejection::None) return reject(r, s);
  Order order = Order::First;
  if (const EpochRejection r = check_order(known, s.sequence_number(), now, order); r != EpochRejection::None)
    return reject(r, s);

  const auto t_solve = Clock::now();
  // Ephemerides that arrived before this epoch are visible to it: a pending update is published
  // now rather than at the next periodic snapshot (an epoch that follows its ephemerides on the
  // wire must not be solved without them).
  ctx_.ephemerides->publish_if_due(true);
  const std::shared_ptr<const gnss::NavStore> nav = ctx_.ephemerides->current();
  const SenderPositions sender = check_sender_positions(epoch_, *nav, nullptr);
  if (sender == SenderPositions::Implausible) return reject(EpochRejection::ImplausibleSatellite, s);

  VehicleState& v = admit(id, known, item, order);
  gnss::Fix fix = solve(v, order, *nav);
  if (apply_sender_position_policy(sender, ctx_.trust_sender_positions, fix))
    m.sender_positions_capped.fetch_add(1, std::memory_order_relaxed);
  m.solve.observe(seconds_since(t_solve));
  count_trench(fix.trench, m);
  count_road(fix.road, m);
  const HeldFixTag tag{s.sequence_number(), s.sent_time_s(), store_time_ns(epoch_)};
  hold_or_store(id, tag, v, std::move(fix), order);
}

}  // namespace urbantoll::server
