// `urbantoll solve`: positions every epoch of a RINEX or smartLoc observation file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common/positioning_settings.hpp"
#include "common/revised_fixes.hpp"
#include "common/road_map.hpp"
#include "common/split_list.hpp"
#include "common/trench_sections.hpp"
#include "fix_writer.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "gnss/smartloc/smartloc_reader.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "progress.hpp"
#include "sat_subset.hpp"

namespace urbantoll::cli {
namespace {

struct SolveArgs {
  std::string obs;
  std::string nav;
  std::string format = "rinex";
  std::string out = "-";
  bool quiet = false;
  std::string residuals;                     // per-satellite CSV, empty = none
  std::string sat_subset;                    // hidden: along:N | across:N (evaluation)
  service::PositioningSettings positioning;  // the options `serve` shares (common/positioning_settings)
};

/// What the Urban Trench did with a satellite.
const char* trench_use(const gnss::SatResult& r) {
  if (r.trench_dropped) return "dropped";
  if (r.trench_disputed) return "disputed";
  return r.correction_m != 0.0 ? "corrected" : "kept";
}

/// Per-satellite residual rows, like RTKLIB's $SAT solution-status records.
class ResidualWriter {
 public:
  explicit ResidualWriter(const std::string& path) {
    if (path.empty()) return;
    file_.reset(std::fopen(path.c_str(), "w"));
    if (!file_) throw std::runtime_error("cannot write " + path);
    std::fputs(
        "week,tow,sat,az_deg,el_deg,cn0,residual_m,sigma_m,iono_m,tropo_m,used,excluded,class,reflections,"
        "extra_m,trench_use\n",
        file_.get());
  }
  void write(const gnss::Fix& f) {
    if (!file_ || !f.has_position()) return;
    for (const auto& r : f.sat_results) {
      std::fprintf(file_.get(), "%d,%.3f,%s,%.3f,%.3f,%.1f,%.3f,%.3f,%.3f,%.3f,%d,%d,",
                   f.gps_time_valid ? f.time.week() : -1, f.gps_time_valid ? f.time.tow_s() : f.stamp_s,
                   r.sat.to_string().c_str(), r.azimuth_rad * gnss::kRadToDeg,
                   r.elevation_rad * gnss::kRadToDeg, r.cn0_dbhz, r.residual_m, r.sigma_m, r.iono_m,
                   r.tropo_m, r.used ? 1 : 0, r.excluded ? 1 : 0);
      if (r.trench_known)
        std::fprintf(file_.get(), "%s,%d,%.3f,%s\n", gnss::to_string(r.trench_class), r.reflections,
                     r.extra_m, trench_use(r));
      else
        std::fputs(",,,\n", file_.get());
    }
  }
  void close() {
    if (file_ && (std::fflush(file_.get()) != 0 || std::ferror(file_.get())))
      throw std::runtime_error("write error on residuals file");
    file_.reset();
  }

 private:
  struct Closer {
    void operator()(std::FILE* f) const {
      if (f) std::fclose(f);
    }
  };
  std::unique_ptr<std::FILE, Closer> file_;
};

using service::split_commas;

int run_solve(const SolveArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const gnss::PipelineOptions options = service::to_pipeline_options(a.positioning);
  const bool smartloc = a.format == "smartloc";
  if (!smartloc && a.format != "rinex") throw std::invalid_argument("--format must be rinex or smartloc");

  gnss::PositioningPipeline pipeline(options);  // throws on invalid options, before any file is read
  gnss::NavStore nav;
  if (!smartloc) {
    if (a.nav.empty()) throw std::invalid_argument("--nav is required for RINEX input");
    for (const auto& f : split_commas(a.nav)) gnss::read_rinex_nav(f, nav);
    nav.finalize();
  }
  std::shared_ptr<const trench::SectionIndex> sections;
  if (!a.positioning.trench.empty()) {
    std::string summary;
    sections = service::load_trench_sections(a.positioning.trench, &summary);
    if (!a.quiet) std::fprintf(stderr, "solve: %s\n", summary.c_str());
  }
  std::unique_ptr<map::RoadNetwork> roads;
  if (!a.positioning.roads.empty()) {
    std::string summary;
    roads = service::load_road_network(a.positioning.roads, sections, &summary);
    if (!a.quiet) std::fprintf(stderr, "solve: %s\n", summary.c_str());
  }
  const gnss::SolveContext context{smartloc ? nullptr : &nav, sections.get(), roads.get()};
  FixWriter writer(a.out);
  if (roads)
    writer.set_segment_names(
        [&roads](std::uint32_t key) -> std::string_view { return roads->segment(key).id; });
  ResidualWriter residuals(a.residuals);
  const std::uint64_t total = std::filesystem::file_size(a.obs);
  ProgressBar bar("solve", total);
  std::map<gnss::FixStatus, long> by_status;
  std::map<gnss::RoadState, long> by_road;
  std::map<gnss::FixReason, long> no_fix_by_reason;
  long epochs = 0;
  gnss::ObsEpoch epoch;
  // Map-aided fixes wait for the decoder's revision (its lag) before they are written.
  struct NoTag {};
  service::RevisedFixes<NoTag> held(service::road_lag_epochs(options, roads != nullptr));
  auto write = [&](const gnss::Fix& f, NoTag&) {
    writer.write(f);
    residuals.write(f);
  };
  // Hidden evaluation aid: only N satellites along / across the road (sat_subset.hpp).
  std::unique_ptr<SatelliteSubset> subset;
  if (!a.sat_subset.empty()) subset = std::make_unique<SatelliteSubset>(a.sat_subset);
  auto solve_subset = [&](const gnss::ObsEpoch& ep) {
    gnss::MeasurementSet ms;
    gnss::build_measurements(ep, smartloc ? nullptr : &nav, options.build, ms, nullptr);
    subset->select(ms);
    gnss::Fix f = pipeline.solve_measurements(
        ms, ep.time, ep.gps_time_valid ? gnss::day_of_year(ep.time) : 180.0, context);
    f.stamp_s = ep.stamp_s;
    f.satellites_in = static_cast<int>(ep.sats.size());
    return f;
  };
  auto handle = [&](std::uint64_t bytes) {
    gnss::Fix fix = subset ? solve_subset(epoch) : pipeline.solve(epoch, context);
    if (subset) subset->observe(fix);
    ++by_status[fix.status];
    ++by_road[fix.road.state];
    if (fix.status == gnss::FixStatus::None) ++no_fix_by_reason[fix.reason];
    ++epochs;
    held.push(std::move(fix), NoTag{}, write);
    bar.update(bytes);
  };
  if (smartloc) {
    gnss::SmartLocReader reader(a.obs);
    while (reader.next(epoch)) handle(reader.bytes_read());
  } else {
    gnss::RinexObsOptions ro;
    ro.system_mask = options.build.system_mask;
    gnss::RinexObsReader reader(a.obs, ro);
    while (reader.next(epoch)) handle(reader.bytes_read());
  }
  held.flush(write);
  bar.finish();
  writer.close();
  residuals.close();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.quiet) {
    std::fprintf(stderr, "solve: %ld epochs in %.3f s (%.0f epochs/s); fixes:", epochs, dt,
                 static_cast<double>(epochs) / dt);
    for (const auto& [s, n] : by_status) std::fprintf(stderr, " %s=%ld", gnss::to_string(s), n);
    const auto& c = pipeline.build_counters();
    std::fprintf(stderr,
                 "; observations %d, no ephemeris %d, bad range %d; epochs rejected: duplicate %ld, out of "
                 "order %ld\n",
                 c.input, c.no_ephemeris, c.bad_range, pipeline.duplicate_epochs(),
                 pipeline.out_of_order_epochs());
    if (roads) {
      std::fputs("solve: map-aided epochs:", stderr);
      for (const auto& [s, n] : by_road) std::fprintf(stderr, " %s=%ld", gnss::to_string(s), n);
      std::fputc('\n', stderr);
    }
    if (!no_fix_by_reason.empty()) {
      std::fputs("solve: epochs without a position:", stderr);
      const char* sep = " ";
      for (const auto& [r, n] : no_fix_by_reason) {
        std::fprintf(stderr, "%s%s %ld", sep, gnss::to_string(r), n);
        sep = ", ";
      }
      std::fputc('\n', stderr);
    }
  }
  return 0;
}

}  // namespace

std::function<int()> add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* s = app.add_subcommand("solve", "Position every epoch of an observation file");
  s->add_option("--obs", args->obs, "Observation file (RINEX 2.10-3.05, or smartLoc text)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--nav", args->nav, "Navigation file(s), comma-separated (RINEX 2/3; not for smartLoc)");
  s->add_option("--format", args->format, "Input format: rinex | smartloc")->capture_default_str();
  s->add_option("--out", args->out, "Output: fixes.csv, fixes.geojson, or - for CSV on stdout")
      ->capture_default_str();
  const auto positioning = service::positioning_options<SolveArgs>(
      [](SolveArgs& a) -> service::PositioningSettings& { return a.positioning; });
  for (const auto& o : positioning) o.add_flag(*s, *args);
  s->add_option("--residuals", args->residuals, "Also write per-satellite residuals (CSV) to this file");
  s->add_flag("--quiet", args->quiet, "No summary on stderr");
  // Evaluation only (docs/results/map-matching.md, the paper's Figs. 3-4); not part of the contract.
  s->add_option("--sat-subset", args->sat_subset, "along:N | across:N satellites per epoch")->group("");
  return [args] { return run_solve(*args); };
}

}  // namespace urbantoll::cli
