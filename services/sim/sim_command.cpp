// `urbantoll sim`: simulates a fleet driving a city (OSM file or synthetic scene) under real
// broadcast satellites and writes the observations, truth, labels, map and scenario (docs/sim.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "common/split_list.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "sim/output/run_writer.hpp"
#include "sim/output/scenario_json.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "sim/scene/scene.hpp"
#include "sim/scene/true_sections.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim/simulator/sky_check.hpp"
#include "tolling/map/osm_import.hpp"

namespace urbantoll::cli {
namespace {

struct SimArgs {
  std::string city;
  std::string scene;
  std::string nav;
  std::string start;
  double duration_s = 0.0;
  int vehicles = 1;
  double rate_hz = 1.0;
  std::uint64_t seed = 1;
  std::string out;
  std::string systems = "GRECJ";
  std::string origin;
  std::string route;
  double elmask_deg = 0.0;
  int max_bounces = 3;
  double reflection_loss_db = 7.0;
  double polarization_loss_db = 0.0;
  double correlator_spacing = 0.5;
  double cn0_zenith_dbhz = 47.0, cn0_horizon_dbhz = 32.0, tracking_threshold_dbhz = 20.0;
  bool no_noise = false, no_atmosphere = false, no_multipath = false, no_clock = false, no_carrier = false;
  bool quiet = false;
};

double parse_number(const std::string& s, const char* what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v))
    throw std::invalid_argument(std::string("bad number in ") + what + ": '" + s + "'");
  return v;
}

/// "lat,lon[,h]" in degrees / metres.
gnss::Geodetic parse_origin(const std::string& s) {
  const auto f = service::split_commas(s);
  if (f.size() != 2 && f.size() != 3)
    throw std::invalid_argument("--origin must be lat,lon[,h] (degrees, metres)");
  const double lat = parse_number(f[0], "--origin"), lon = parse_number(f[1], "--origin");
  const double h = f.size() == 3 ? parse_number(f[2], "--origin") : 0.0;
  if (std::abs(lat) > 90.0 || std::abs(lon) > 180.0)
    throw std::invalid_argument("--origin: latitude/longitude out of range");
  return gnss::Geodetic{lat * gnss::kDegToRad, lon * gnss::kDegToRad, h};
}

/// ISO 8601 "YYYY-MM-DDTHH:MM:SS[.fff]" (a trailing Z is accepted), read as GPST.
gnss::GpsTime parse_start(const std::string& s) {
  gnss::CivilTime c;
  std::string t = s;
  if (!t.empty() && (t.back() == 'Z' || t.back() == 'z')) t.pop_back();
  int n = 0;
  char sep = 0;
  if (std::sscanf(t.c_str(), "%4d-%2d-%2d%c%2d:%2d:%lf%n", &c.year, &c.month, &c.day, &sep, &c.hour,
                  &c.minute, &c.second, &n) != 7 ||
      static_cast<std::size_t>(n) != t.size() || (sep != 'T' && sep != ' ') || c.month < 1 || c.month > 12 ||
      c.day < 1 || c.day > 31 || c.hour < 0 || c.hour > 23 || c.minute < 0 || c.minute > 59 || c.second < 0 ||
      c.second >= 60.0 || c.year < 1980 || c.year > 2100) {
    throw std::invalid_argument("--start must be ISO 8601 GPST, e.g. 2019-04-28T12:44:34 (got '" + s + "')");
  }
  return gnss::GpsTime::from_civil(c);
}

struct NavData {
  gnss::NavStore store;
  std::vector<gnss::KeplerEphemeris> kepler;
  std::vector<gnss::GpsTime> epochs;  // toe of every record
};

/// Default start: the first record epoch (toe, rounded up to the second) at which at least half
/// as many satellites have a valid record as at the best such epoch (and at least 4): files often
/// carry a few stale records days older than the rest.
gnss::GpsTime default_start(const NavData& nav, std::uint32_t mask, const std::string& systems) {
  std::vector<std::int64_t> cand;
  for (const auto& t : nav.epochs) cand.push_back(t.whole_seconds() + (t.fraction_s() > 0 ? 1 : 0));
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  std::vector<gnss::SatId> sats;
  for (const auto s : nav.store.satellites())
    if (mask & (1u << static_cast<int>(s.system))) sats.push_back(s);
  if (sats.empty())
    throw std::runtime_error("the navigation data hold no satellite of the systems " + systems);
  std::vector<int> counts;
  int best = 0;
  for (const std::int64_t c : cand) {
    const gnss::GpsTime t = gnss::GpsTime::from_seconds(c, 0.0);
    int n = 0;
    for (const auto s : sats) n += nav.store.state(s, t).has_value();
    counts.push_back(n);
    best = std::max(best, n);
  }
  const int need = std::max(4, (best + 1) / 2);
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (counts[i] >= need) return gnss::GpsTime::from_seconds(cand[i], 0.0);
  if (cand.empty()) throw std::runtime_error("the navigation file(s) hold no record");
  throw std::runtime_error(
      "the navigation data never serve 4 satellites of the chosen systems at once: give --start");
}

NavData read_nav(const std::vector<std::string>& files) {
  NavData nav;
  for (const auto& f : files) {
    const gnss::NavFileContents c = gnss::parse_rinex_nav_file(f);
    for (const auto& e : c.kepler) {
      nav.store.add(e);
      nav.kepler.push_back(e);
      nav.epochs.push_back(e.toe);
    }
    for (const auto& e : c.glonass) {
      nav.store.add(e);
      nav.epochs.push_back(e.toe);
    }
    if (c.gps_klobuchar.valid) nav.store.gps_klobuchar = c.gps_klobuchar;
    if (c.beidou_klobuchar.valid) nav.store.beidou_klobuchar = c.beidou_klobuchar;
    if (c.leap_seconds >= 0) nav.store.leap_seconds = c.leap_seconds;
  }
  nav.store.finalize();
  if (nav.epochs.empty())
    throw std::runtime_error("the navigation file(s) hold no GPS/Galileo/BeiDou/QZSS/GLONASS record");
  return nav;
}

int run_sim(const SimArgs& a) {
  if (a.city.empty() == a.scene.empty())
    throw std::invalid_argument("give exactly one of --city FILE.osm and --scene NAME");
  if (!(a.duration_s > 0.0) || a.duration_s > 7.0 * 86400.0)
    throw std::invalid_argument("--duration must be in (0, 604800] s");
  // About 16 KiB of state per vehicle (its epoch buffer and satellite channels).
  if (a.vehicles < 1 || a.vehicles > 20000) throw std::invalid_argument("--vehicles must be in 1..20000");
  if (!(a.rate_hz >= 1.0 && a.rate_hz <= 10.0)) throw std::invalid_argument("--rate must be within 1..10 Hz");
  if (a.max_bounces < 0 || a.max_bounces > 3) throw std::invalid_argument("--max-bounces must be in 0..3");
  if (!(a.correlator_spacing > 0.0 && a.correlator_spacing <= 1.0))
    throw std::invalid_argument("--correlator-spacing must be in (0, 1] chip");
  if (!(a.reflection_loss_db >= 0.0)) throw std::invalid_argument("--reflection-loss must be >= 0 dB");
  if (!(a.polarization_loss_db >= 0.0)) throw std::invalid_argument("--polarization-loss must be >= 0 dB");
  if (!(a.cn0_zenith_dbhz >= a.cn0_horizon_dbhz) || !(a.cn0_horizon_dbhz > 0.0) || a.cn0_zenith_dbhz > 70.0)
    throw std::invalid_argument("--cn0-zenith and --cn0-horizon: 0 < horizon <= zenith <= 70 dB-Hz");
  if (!(a.tracking_threshold_dbhz >= 0.0))
    throw std::invalid_argument("--tracking-threshold must be >= 0 dB-Hz");
  const std::uint32_t mask = gnss::system_mask_from_string(a.systems) & 0x1Fu;
  const auto nav_files = service::split_commas(a.nav);
  if (nav_files.empty()) throw std::invalid_argument("--nav needs at least one navigation file");
  const auto t0 = std::chrono::steady_clock::now();

  NavData nav = read_nav(nav_files);
  std::optional<gnss::Geodetic> origin;
  if (!a.origin.empty()) origin = parse_origin(a.origin);
  map::CityMap city;
  sim::SceneStreets streets;  // a scene's street data, for its true sections
  if (!a.scene.empty()) {
    city = sim::make_scene(a.scene, origin ? &*origin : nullptr, a.seed, &streets);
  } else {
    map::OsmImportOptions oo;
    oo.origin = origin;
    city = map::load_osm(a.city, oo);
  }
  if (city.segments.empty()) throw std::runtime_error("the map has no road segment to drive on");

  sim::SimulatorOptions so;
  so.start = a.start.empty() ? default_start(nav, mask, a.systems) : parse_start(a.start);
  so.duration_s = a.duration_s;
  so.rate_hz = a.rate_hz;
  so.vehicles = a.vehicles;
  so.seed = a.seed;
  so.system_mask = mask;
  so.elevation_mask_rad = a.elmask_deg * gnss::kDegToRad;
  so.route = service::split_commas(a.route);
  so.noise = !a.no_noise;
  so.atmosphere = !a.no_atmosphere;
  so.multipath = !a.no_multipath;
  so.receiver_clock = !a.no_clock;
  so.carrier = !a.no_carrier;
  so.strength.reflection_loss_db = a.reflection_loss_db;
  so.strength.polarization_loss_db = a.polarization_loss_db;
  so.dll.correlator_spacing_chips = a.correlator_spacing;
  so.strength.cn0_zenith_dbhz = a.cn0_zenith_dbhz;
  so.strength.cn0_horizon_dbhz = a.cn0_horizon_dbhz;
  so.strength.tracking_threshold_dbhz = a.tracking_threshold_dbhz;

  // RINEX systems: those simulated that the navigation data hold.
  std::string letters;
  std::map<int, int> glonass;
  for (const char c : std::string("GRECJ")) {
    const auto sys = gnss::system_from_letter(c);
    if (!(mask & (1u << static_cast<int>(*sys)))) continue;
    bool present = false;
    for (const auto s : nav.store.satellites()) {
      if (s.system != *sys) continue;
      present = true;
      if (c == 'R') {
        const int k = nav.store.glonass_frequency(s.prn);
        if (k != gnss::NavStore::kGlonassFrequencyUnknown) glonass[s.prn] = k;
      }
    }
    if (present) letters += c;
  }
  if (letters.empty())
    throw std::runtime_error("the navigation data hold no satellite of the systems " + a.systems);

  const sim::SkyReport sky =
      sim::check_sky(nav.store, nav.kepler, mask, city.origin, so.start, so.duration_s);
  for (const auto& w : sky.warnings) std::fprintf(stderr, "sim: warning: %s\n", w.c_str());

  sim::RayTracerOptions to;
  to.max_bounces = a.max_bounces;
  const sim::RayTracer tracer(city.buildings, to);
  sim::Simulator simulator(city, tracer, nav.store, so);

  sim::RunWriterOptions wo;
  wo.dir = a.out;
  wo.systems = letters;
  wo.glonass_slot_frequency = glonass;
  wo.interval_s = 1.0 / a.rate_hz;
  wo.leap_seconds =
      nav.store.leap_seconds >= 0 ? nav.store.leap_seconds : gnss::leap_seconds_at_gps(so.start);
  // The true street sections: only a scene knows them (an OSM city's are unknown).
  if (!a.scene.empty()) wo.sections = sim::true_sections(city, streets, so.traffic);
  wo.comments = {
      "simulated by urbantoll sim (docs/sim.md)",
      (a.scene.empty() ? "city " + std::filesystem::path(a.city).filename().string() : "scene " + a.scene),
      "seed " + std::to_string(a.seed)};
  sim::RunWriter writer(wo, city, simulator.vehicle_ids());
  std::vector<sim::VehicleEpoch> epochs;
  std::size_t vehicle_epochs = 0;
  const auto t_sim = std::chrono::steady_clock::now();
  while (simulator.next(epochs)) {
    writer.write(epochs);
    vehicle_epochs += epochs.size();
  }
  for (std::size_t v = 0; v < simulator.vehicle_ids().size(); ++v)
    writer.write_route(v, simulator.driven(v), simulator.options().start);
  writer.finish();
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_sim).count();

  sim::ScenarioInfo info;
  info.version = "0.1.0";
  info.source_kind = a.scene.empty() ? "osm" : "scene";
  info.source = a.scene.empty() ? a.city : a.scene;
  info.nav_files = nav_files;
  info.systems = letters;
  info.origin_overridden = origin.has_value();
  info.tracer = to;
  info.warnings = sky.warnings;
  info.observations = writer.observations();
  info.los = writer.los();
  info.multipath = writer.multipath();
  info.nlos = writer.nlos();
  {
    const auto path = std::filesystem::path(a.out) / "scenario.json";
    std::ofstream f(path, std::ios::binary);
    f << sim::scenario_json(info, simulator, city);
    if (!f) throw std::runtime_error("cannot write " + path.string());
  }
  if (!a.quiet) {
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = static_cast<double>(std::max<std::size_t>(1, info.observations));
    std::fprintf(
        stderr,
        "sim: %zu vehicle(s) x %zu epoch(s) = %zu vehicle-epochs in %.2f s (%.0f/s simulating, %.2f s "
        "total); %zu observations: LOS %.1f %%, MULTIPATH %.1f %%, NLOS %.1f %%; %zu buildings, %zu "
        "segments; out %s\n",
        simulator.vehicle_ids().size(), simulator.epoch_count(), vehicle_epochs, sim_s,
        static_cast<double>(vehicle_epochs) / std::max(sim_s, 1e-9), total_s, info.observations,
        100.0 * static_cast<double>(info.los) / n, 100.0 * static_cast<double>(info.multipath) / n,
        100.0 * static_cast<double>(info.nlos) / n, city.buildings.size(), city.segments.size(),
        a.out.c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> add_sim_command(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* s =
      app.add_subcommand("sim", "Simulate vehicles driving a city under real satellites (docs/sim.md)");
  s->add_option("--city", args->city, "OpenStreetMap file (.osm, .osm.pbf) of the city")
      ->check(CLI::ExistingFile);
  s->add_option("--scene", args->scene,
                "Synthetic scene: canyon:W,H,L | grid[:...] | nantes | paris-xii | ...");
  s->add_option("--nav", args->nav, "RINEX navigation file(s), comma-separated")->required();
  s->add_option("--start", args->start, "Start, ISO 8601 GPST (default: the navigation data's first epoch)");
  s->add_option("--duration", args->duration_s, "Duration [s]")->required();
  s->add_option("--vehicles", args->vehicles, "Number of vehicles")->capture_default_str();
  s->add_option("--rate", args->rate_hz, "Epochs per second, 1..10")->capture_default_str();
  s->add_option("--seed", args->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  s->add_option("--out", args->out, "Output directory")->required();
  s->add_option("--systems", args->systems, "Constellations simulated: letters of GRECJ")
      ->capture_default_str();
  s->add_option("--origin", args->origin,
                "Map origin lat,lon[,h] (degrees, metres): moves a scene or sets the OSM frame");
  s->add_option("--route", args->route,
                "Segment ids every vehicle drives, comma-separated (default: random routes)");
  s->add_option("--elmask", args->elmask_deg, "Satellites below this elevation are not traced [deg]")
      ->capture_default_str();
  s->add_option("--max-bounces", args->max_bounces, "Reflections per path at most, 0..3")
      ->capture_default_str();
  s->add_option("--reflection-loss", args->reflection_loss_db, "Signal loss per reflection [dB]")
      ->capture_default_str();
  s->add_option("--polarization-loss", args->polarization_loss_db,
                "Extra loss after an odd number of reflections (LHCP into an RHCP antenna) [dB]")
      ->capture_default_str();
  s->add_option("--correlator-spacing", args->correlator_spacing, "DLL early-late spacing [chips]")
      ->capture_default_str();
  s->add_option("--cn0-zenith", args->cn0_zenith_dbhz, "Direct-signal C/N0 at 90 deg [dB-Hz]")
      ->capture_default_str();
  s->add_option("--cn0-horizon", args->cn0_horizon_dbhz, "Direct-signal C/N0 at 0 deg [dB-Hz]")
      ->capture_default_str();
  s->add_option("--tracking-threshold", args->tracking_threshold_dbhz,
                "Signals below are not tracked [dB-Hz]")
      ->capture_default_str();
  s->add_flag("--no-noise", args->no_noise, "No thermal noise and C/N0 fading (tests)");
  s->add_flag("--no-atmosphere", args->no_atmosphere, "No ionosphere and troposphere (tests)");
  s->add_flag("--no-multipath", args->no_multipath, "No DLL multipath error (NLOS extra paths stay)");
  s->add_flag("--no-clock", args->no_clock, "Receiver clock bias and drift zero (tests)");
  s->add_flag("--no-carrier", args->no_carrier, "No carrier phase in the output");
  s->add_flag("--quiet", args->quiet, "No summary on stderr");
  return [args] { return run_sim(*args); };
}

}  // namespace urbantoll::cli
