#include "sim/simulator/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"
#include "sim/signal/multipath_error.hpp"
#include "sim/signal/random.hpp"
#include "sim/signal/sat_state_cache.hpp"
#include "sim/traffic/route.hpp"

namespace urbantoll::sim {

const char* signal_class_name(SignalClass c) {
  switch (c) {
    case SignalClass::Los:
      return "LOS";
    case SignalClass::Multipath:
      return "MULTIPATH";
    case SignalClass::Nlos:
      return "NLOS";
  }
  return "?";
}

std::string vehicle_id(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "sim-%04zu", i + 1);
  return buf;
}

namespace {

constexpr double kC = gnss::kSpeedOfLight_mps;

gnss::GpsTime round_100ns(const gnss::GpsTime& t) {
  return gnss::GpsTime::from_seconds(t.whole_seconds(), std::round(t.fraction_s() * 1e7) / 1e7);
}

/// Tracking state of one satellite channel of one receiver.
struct Channel {
  bool tracked = false;
  SignalClass cls = SignalClass::Los;
  std::int32_t path_facade = -1;  // first facade of the tracked reflected path (NLOS)
  int path_reflections = 0;
  double extra_m = 0.0;
  double ambiguity_cycles = 0.0;
  double code_noise_z = 0.0;  // normalised AR(1) state of the DLL noise
};

struct Vehicle {
  VehicleMotion motion;
  ReceiverClock clock;
  Random clock_rng;
  Random noise_rng;
  std::vector<Channel> channels;  // by slot (Impl::slot_of_sat)
};

}  // namespace

struct Simulator::Impl {
  const map::CityMap* map;
  const RayTracer* tracer;
  const gnss::NavStore* nav;
  SimulatorOptions options;
  std::vector<std::string> ids;
  std::vector<Vehicle> vehicles;
  SatStateCache cache;
  std::vector<std::int16_t> slot_of_sat;  // SatId::index() -> channel slot (the cache's candidates)
  Random atmosphere_rng;
  TruthIonosphere iono;
  TruthTroposphere tropo;
  Eigen::Matrix3d ecef_to_enu;  // at the map origin
  Eigen::Vector3d origin_ecef;
  std::size_t n_epochs = 0;
  std::size_t done = 0;
  // Per-epoch scratch (no allocation after the first epoch).
  std::vector<double> iono_vertical_m;
  std::vector<Eigen::Vector3d> to_sat;
  std::vector<TraceResult> traces;
  std::vector<EmissionGeometry> geometry;
  std::vector<std::size_t> sat_of_ray;

  Impl(const map::CityMap& m, const RayTracer& t, const gnss::NavStore& n, SimulatorOptions o)
      : map(&m),
        tracer(&t),
        nav(&n),
        options(std::move(o)),
        cache(n, options.system_mask, m.origin),
        atmosphere_rng(
            Random::derive_seed(options.seed, static_cast<std::uint64_t>(StreamKind::Atmosphere), 0)),
        iono(n.gps_klobuchar, options.ionosphere, atmosphere_rng),
        tropo(m.origin, options.troposphere, atmosphere_rng) {
    if (!(options.rate_hz >= 1.0 && options.rate_hz <= 10.0))
      throw std::invalid_argument("rate must be within 1..10 Hz");
    if (!(options.duration_s > 0.0) || !std::isfinite(options.duration_s))
      throw std::invalid_argument("duration must be positive");
    if (options.vehicles < 1) throw std::invalid_argument("at least one vehicle");
    options.start = round_100ns(options.start);
    n_epochs = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::floor(options.duration_s * options.rate_hz + 1e-9)));
    slot_of_sat.assign(gnss::kMaxSatIndex, -1);
    for (std::size_t i = 0; i < cache.candidates().size(); ++i)
      slot_of_sat[static_cast<std::size_t>(cache.candidates()[i].index())] = static_cast<std::int16_t>(i);
    ecef_to_enu = gnss::ecef_to_enu_rotation(m.origin.lat_rad, m.origin.lon_rad);
    origin_ecef = gnss::geodetic_to_ecef(m.origin);
    std::vector<DirectedSegment> given;
    if (!options.route.empty()) given = route_from_ids(m, options.route);
    const double route_length_m = options.duration_s * 25.0 + 1000.0;
    for (int v = 0; v < options.vehicles; ++v) {
      const auto iv = static_cast<std::uint64_t>(v);
      Random traffic_rng(
          Random::derive_seed(options.seed, static_cast<std::uint64_t>(StreamKind::Traffic), iv));
      std::vector<DirectedSegment> route =
          given.empty() ? random_route(m, route_length_m, traffic_rng) : given;
      Random clock_rng(Random::derive_seed(options.seed, static_cast<std::uint64_t>(StreamKind::Clock), iv));
      ReceiverClock clock(options.clock, clock_rng);
      vehicles.push_back(Vehicle{
          VehicleMotion(m, std::move(route), options.traffic, traffic_rng.bits()), clock, clock_rng,
          Random(Random::derive_seed(options.seed, static_cast<std::uint64_t>(StreamKind::Noise), iv)),
          std::vector<Channel>(gnss::kMaxSatIndex)});
      ids.push_back(vehicle_id(static_cast<std::size_t>(v)));
    }
  }

  gnss::GpsTime epoch_time(std::size_t k) const {
    return round_100ns(options.start + static_cast<double>(k) / options.rate_hz);
  }

  void simulate_vehicle(std::size_t vi, const gnss::GpsTime& t, VehicleEpoch& out);
};

void Simulator::Impl::simulate_vehicle(std::size_t vi, const gnss::GpsTime& t, VehicleEpoch& out) {
  Vehicle& veh = vehicles[vi];
  const VehicleState st = veh.motion.state();
  const double bias_s = options.receiver_clock ? veh.clock.bias_s() : 0.0;
  const double drift_sps = options.receiver_clock ? veh.clock.drift_sps() : 0.0;
  // The receiver samples at its own clock's epoch t: true reception time t - bias. The vehicle
  // state is that of the epoch tag; move it back along its velocity by the bias.
  const Eigen::Vector3d enu = st.enu_m - st.velocity_enu_mps * bias_s;
  const Eigen::Vector3d rx = origin_ecef + ecef_to_enu.transpose() * enu;
  const Eigen::Vector3d rx_vel = ecef_to_enu.transpose() * st.velocity_enu_mps;

  VehicleTruth& truth = out.truth;
  truth.vehicle = vi;
  truth.epoch_time = t;
  truth.reception_time = t - bias_s;
  truth.position_m = rx;
  truth.geodetic = gnss::ecef_to_geodetic(rx);
  truth.enu_m = enu;
  truth.velocity_enu_mps = st.velocity_enu_mps;
  truth.segment = st.segment;
  truth.lateral_m = st.lateral_m;
  truth.clock_bias_s = bias_s;
  truth.clock_drift_sps = drift_sps;

  out.obs = gnss::ObsEpoch{};
  out.obs.time = t;
  out.obs.stamp_s = t.tow_s();
  out.labels.clear();

  // Geometry of every cached satellite; trace those above the mask.
  const auto& sats = cache.sats();
  to_sat.clear();
  sat_of_ray.clear();
  geometry.resize(sats.size());
  for (std::size_t i = 0; i < sats.size(); ++i) {
    geometry[i] = cache.emission(sats[i], rx, rx_vel, -bias_s);
    const Eigen::Vector3d u = ecef_to_enu * geometry[i].to_sat_ecef;
    if (std::asin(std::clamp(u.z(), -1.0, 1.0)) <= options.elevation_mask_rad) continue;
    to_sat.push_back(u);
    sat_of_ray.push_back(i);
  }
  truth.satellites_above_mask = static_cast<int>(to_sat.size());
  traces.resize(to_sat.size());
  tracer->trace_all(enu, to_sat, traces);

  const double dt_s = 1.0 / options.rate_hz;
  const double d = options.dll.correlator_spacing_chips;
  for (std::size_t r = 0; r < to_sat.size(); ++r) {
    const CachedSat& cs = sats[sat_of_ray[r]];
    const EmissionGeometry& g = geometry[sat_of_ray[r]];
    const TraceResult& tr = traces[r];
    Channel& ch =
        veh.channels[static_cast<std::size_t>(slot_of_sat[static_cast<std::size_t>(cs.sat.index())])];
    const bool was_tracked = ch.tracked;
    ch.tracked = false;
    if (!tr.los && tr.n_paths == 0) continue;  // blocked: not tracked

    const double lambda_m = kC / cs.carrier_freq_hz;
    const double chip_m = chip_length_m(cs.sat.system);
    const double el = std::asin(std::clamp(to_sat[r].z(), -1.0, 1.0));
    const double az = std::atan2(to_sat[r].x(), to_sat[r].y());
    // Reference (tracked) path: the direct one, else the shortest reflection.
    const double ref_extra_m = tr.los ? 0.0 : tr.paths[0].extra_m;
    const int ref_bounces = tr.los ? 0 : tr.paths[0].reflections;
    const double ref_amp = reflection_amplitude(options.strength, ref_bounces);
    gnss::StaticVector<PathCopy, TraceResult::kMaxPaths> copies;
    for (int k = tr.los ? 0 : 1; k < tr.n_paths; ++k) {
      const ReflectedPath& p = tr.paths[static_cast<std::size_t>(k)];
      const double delay_m = p.extra_m - ref_extra_m;
      PathCopy c;
      c.delay_chips = delay_m / chip_m;
      c.amplitude = reflection_amplitude(options.strength, p.reflections) / ref_amp;
      // Carrier phase of the copy: its extra length, plus half a cycle per extra reflection.
      c.phase_rad =
          2.0 * gnss::kPi * std::fmod(delay_m / lambda_m, 1.0) + gnss::kPi * (p.reflections - ref_bounces);
      copies.push_back(c);
    }
    const std::span<const PathCopy> copy_span(copies.begin(), copies.size());
    double cn0 = direct_cn0_dbhz(options.strength, el) + 20.0 * std::log10(ref_amp);
    if (options.multipath) cn0 += 20.0 * std::log10(std::max(0.05, prompt_amplitude(copy_span)));
    if (options.noise) cn0 += options.strength.fading_sigma_db * veh.noise_rng.normal();
    if (cn0 < options.strength.tracking_threshold_dbhz) continue;  // too weak to track

    SatLabel lab;
    lab.sat = cs.sat;
    lab.cls = !tr.los ? SignalClass::Nlos : (tr.n_paths > 0 ? SignalClass::Multipath : SignalClass::Los);
    lab.reflections = tr.los ? 0 : ref_bounces;
    lab.extra_m = tr.n_paths > 0 ? tr.paths[0].extra_m : 0.0;
    lab.azimuth_rad = az < 0 ? az + 2.0 * gnss::kPi : az;
    lab.elevation_rad = el;
    lab.geometric_range_m = g.range_m;
    lab.sat_clock_s = g.clock_bias_s;
    lab.group_delay_s = g.group_delay_s;
    lab.cn0_dbhz = cn0;
    if (options.atmosphere) {
      lab.iono_m = iono.slant_m(iono_vertical_m[sat_of_ray[r]], el, cs.carrier_freq_hz);
      lab.tropo_m = tropo.slant_m(el);
    }
    if (options.multipath) lab.multipath_m = dll_multipath_error_chips(copy_span, d) * chip_m;
    // DLL noise: AR(1) with the loop's correlation time 1 / (4 B_L), scaled by this epoch's sigma.
    const double phi = std::exp(-dt_s * 4.0 * options.dll.loop_bandwidth_hz);
    // The tracked path: the direct one (LOS and MULTIPATH alike), or one reflected path (NLOS).
    const bool direct_now = lab.cls != SignalClass::Nlos;
    const bool direct_before = ch.cls != SignalClass::Nlos;
    const bool same_path =
        was_tracked && direct_now == direct_before &&
        (direct_now || (ch.path_facade == tr.paths[0].facade[0] && ch.path_reflections == ref_bounces));
    if (options.noise) {
      const double w = veh.noise_rng.normal();
      ch.code_noise_z = was_tracked ? phi * ch.code_noise_z + std::sqrt(1.0 - phi * phi) * w : w;
      lab.noise_m = dll_sigma_m(options.dll, cn0, cs.sat.system) * ch.code_noise_z;
    }
    const double clock_m = kC * (bias_s - g.clock_bias_s);
    const double path_m = g.range_m + ref_extra_m;

    gnss::SatObservation o;
    o.sat = cs.sat;
    o.glonass_channel = static_cast<std::int8_t>(cs.glonass_channel);
    o.cn0_dbhz = cn0;
    o.pseudorange_m =
        path_m + clock_m + kC * g.group_delay_s + lab.iono_m + lab.tropo_m + lab.multipath_m + lab.noise_m;
    // Doppler: range rate of the tracked path (the reflected path's extra length changes too:
    // differenced from the previous epoch while the same path is tracked) plus the clock drifts.
    double extra_rate = 0.0;
    if (lab.cls == SignalClass::Nlos && same_path) extra_rate = (ref_extra_m - ch.extra_m) / dt_s;
    const double pr_rate = g.range_rate_mps + extra_rate + kC * (drift_sps - g.clock_drift_sps);
    double doppler_noise_hz = 0.0;
    if (options.noise)
      doppler_noise_hz = veh.noise_rng.normal() * pll_sigma_m(options.dll, cn0, lambda_m) / lambda_m / dt_s;
    o.doppler_hz = -pr_rate / lambda_m + doppler_noise_hz;
    if (options.carrier) {
      // Carrier: a new ambiguity (and LLI) whenever the tracked path changes or tracking resumes.
      if (!same_path) {
        ch.ambiguity_cycles =
            static_cast<double>(static_cast<std::int64_t>(veh.noise_rng.below(2001)) - 1000);
        o.lli = 1;
      }
      double phase_noise_m = 0.0;
      if (options.noise) phase_noise_m = veh.noise_rng.normal() * pll_sigma_m(options.dll, cn0, lambda_m);
      const double carrier_m = path_m + clock_m + lab.tropo_m - lab.iono_m + phase_noise_m;
      o.carrier_cycles = carrier_m / lambda_m + ch.ambiguity_cycles;
    }
    ch.tracked = true;
    ch.cls = lab.cls;
    ch.path_facade = tr.los ? -1 : tr.paths[0].facade[0];
    ch.path_reflections = ref_bounces;
    ch.extra_m = ref_extra_m;
    if (out.obs.sats.full()) break;
    out.obs.sats.push_back(o);
    out.labels.push_back(lab);
  }
}

Simulator::Simulator(const map::CityMap& map, const RayTracer& tracer, const gnss::NavStore& nav,
                     SimulatorOptions options)
    : impl_(std::make_unique<Impl>(map, tracer, nav, std::move(options))) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

std::size_t Simulator::epoch_count() const { return impl_->n_epochs; }
std::size_t Simulator::epochs_done() const { return impl_->done; }
const std::vector<std::string>& Simulator::vehicle_ids() const { return impl_->ids; }
const SimulatorOptions& Simulator::options() const { return impl_->options; }
const TruthIonosphere& Simulator::ionosphere() const { return impl_->iono; }
const TruthTroposphere& Simulator::troposphere() const { return impl_->tropo; }
const std::vector<DrivenPiece>& Simulator::driven(std::size_t vehicle) const {
  return impl_->vehicles.at(vehicle).motion.driven();
}

bool Simulator::next(std::vector<VehicleEpoch>& out) {
  Impl& s = *impl_;
  if (s.done >= s.n_epochs) return false;
  const gnss::GpsTime t = s.epoch_time(s.done);
  if (s.done > 0) {
    const double dt = t - s.epoch_time(s.done - 1);
    for (Vehicle& v : s.vehicles) {
      v.motion.advance(dt);
      v.clock.advance(dt, v.clock_rng);
    }
  }
  // Satellite states once per epoch time for all vehicles, and the ionosphere at the origin
  // (vehicles of one city share the pierce points to within a few km).
  s.cache.update(t);
  const auto& sats = s.cache.sats();
  s.iono_vertical_m.resize(sats.size());
  for (std::size_t i = 0; i < sats.size(); ++i) {
    const gnss::AzEl ae{sats[i].azimuth_at_origin_rad, std::max(0.0, sats[i].elevation_at_origin_rad)};
    s.iono_vertical_m[i] = s.options.atmosphere ? s.iono.vertical_l1_m(t.tow_s(), s.map->origin, ae) : 0.0;
  }
  out.resize(s.vehicles.size());
  for (std::size_t v = 0; v < s.vehicles.size(); ++v) s.simulate_vehicle(v, t, out[v]);
  ++s.done;
  return true;
}

}  // namespace urbantoll::sim
