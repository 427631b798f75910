// `urbantoll solve`: positions every epoch of a RINEX or smartLoc observation file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common/charge_fix_convert.hpp"
#include "common/charges_csv.hpp"
#include "common/charging_settings.hpp"
#include "common/dds_convert.hpp"
#include "common/positioning_settings.hpp"
#include "common/revised_fixes.hpp"
#include "common/road_map.hpp"
#include "common/split_list.hpp"
#include "common/trench_sections.hpp"
#include "fix_writer.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/integrity/thresholds.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "gnss/smartloc/smartloc_reader.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "progress.hpp"
#include "sat_subset.hpp"
#include "tolling/charging/charger.hpp"

namespace urbantoll::cli {
namespace {

struct SolveArgs {
  std::string obs;
  std::string nav;
  std::string format = "rinex";
  std::string out = "-";
  bool out_given = false;  // a folder --obs writes fixes only when --out is given
  bool quiet = false;
  std::string residuals;                     // per-satellite CSV, empty = none
  std::string sat_subset;                    // hidden: along:N | across:N (evaluation)
  service::PositioningSettings positioning;  // the options `serve` shares (common/positioning_settings)
  service::ChargingSettings charging;        // likewise (common/charging_settings)
  std::string charges;                       // charges.csv, empty = none
  std::string route;                         // the charged path's pieces (CSV), empty = none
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

/// One observation file to solve: a single vehicle (its id from the file name when a folder was
/// given).
struct SolveInput {
  std::string obs;
  std::string vehicle;
};

/// `--obs` names one file, or a folder whose observation files (*.obs, RINEX *.??o, *.rnx, as the
/// simulator writes them) are one vehicle each, named by the file's stem (a valid vehicle id).
std::vector<SolveInput> solve_inputs(const std::string& obs) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(obs)) return {{obs, fs::path(obs).stem().string()}};
  std::vector<SolveInput> inputs;
  for (const auto& entry : fs::directory_iterator(obs)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    const bool rinex2 = ext.size() == 4 && (ext[3] == 'o' || ext[3] == 'O');
    if (ext != ".obs" && ext != ".rnx" && !rinex2) continue;
    const std::string vehicle = entry.path().stem().string();
    if (!service::valid_vehicle_id(vehicle))
      throw std::invalid_argument("--obs " + entry.path().string() +
                                  ": the file name is not a vehicle id (1-32 of A-Z a-z 0-9 . _ -)");
    inputs.push_back({entry.path().string(), vehicle});
  }
  if (inputs.empty())
    throw std::invalid_argument("--obs " + obs + ": no observation file (*.obs, *.rnx, *.??o)");
  std::sort(inputs.begin(), inputs.end(), [](const auto& x, const auto& y) { return x.vehicle < y.vehicle; });
  return inputs;
}

/// What solving one file counted, summed over a folder for the summary.
struct SolveTally {
  std::map<gnss::FixStatus, long> by_status;
  std::map<gnss::RoadState, long> by_road;
  std::map<gnss::FixReason, long> no_fix_by_reason;
  long epochs = 0;
  int observations = 0, no_ephemeris = 0, bad_range = 0;
  long duplicates = 0, out_of_order = 0;
};

/// What every file of a run shares: options, ephemerides, the map and its sections.
struct SolveShared {
  SolveShared(const SolveArgs& a, gnss::PipelineOptions o) : args(a), options(std::move(o)) {}
  const SolveArgs& args;
  gnss::PipelineOptions options;
  std::shared_ptr<const gnss::IntegrityThresholds> thresholds;  // built once, every file's pipeline
  bool smartloc = false;
  gnss::NavStore nav;
  std::shared_ptr<const trench::SectionIndex> sections;
  std::shared_ptr<const map::RoadNetwork> roads;
  bool map_aided = true;  // --map-aid: the roads aid the positioning, not only the charging
};

/// The charges of a run (--zones, --tariffs, --charges): every vehicle's final fixes, in time
/// order, through the same charging as `serve`; charges.csv at the end.
class SolveCharges {
 public:
  SolveCharges(std::shared_ptr<const charging::ChargingContext> context, std::string path,
               std::string route_path)
      : charger_(std::move(context)), path_(std::move(path)), route_path_(std::move(route_path)) {
    out_.keep_route = !route_path_.empty();
  }
  void add(const std::string& vehicle, const gnss::Fix& fix) {
    charger_.add(vehicle, service::to_charge_fix(fix), out_);
  }
  /// End of a vehicle's data: its open trip closes.
  void end_of_vehicle() { charger_.close_all(out_); }
  void write() const {
    std::ofstream f(path_);
    if (!f) throw std::runtime_error("cannot write " + path_);
    service::write_charges_csv(f, out_.records);
    f.flush();
    if (!f) throw std::runtime_error("write error on " + path_);
    if (!route_path_.empty()) write_route();
  }
  /// --route: the charged path, a line per piece in driving order.
  void write_route() const {
    std::ofstream f(route_path_);
    if (!f) throw std::runtime_error("cannot write " + route_path_);
    f << "vehicle,trip,segment,from_along_m,to_along_m,start_ns,end_ns,evidence\n";
    char buf[96];
    for (const auto& r : out_.route) {
      std::snprintf(buf, sizeof buf, "%.3f,%.3f,%lld,%lld,", r.piece.piece.from_along_m,
                    r.piece.piece.to_along_m, static_cast<long long>(r.piece.start_ns),
                    static_cast<long long>(r.piece.end_ns));
      f << service::csv_field(r.vehicle) << ',' << service::csv_field(r.trip) << ','
        << service::csv_field(charger_.context().network->segment(r.piece.piece.key).id) << ',' << buf
        << charging::to_string(r.piece.evidence) << '\n';
    }
    f.flush();
    if (!f) throw std::runtime_error("write error on " + route_path_);
  }
  void print_summary() const {
    const auto& c = charger_.counters();
    std::int64_t minor = 0;
    double metres = 0.0;
    for (const auto& r : out_.records) {
      metres += r.distance_m;
      if (r.status != charging::ChargeStatus::Held) minor += r.amount_minor;
    }
    std::fprintf(
        stderr,
        "solve: charges: %zu records, %.1f m charged, %lld minor units billed; trips %llu, gaps %llu; "
        "fixes used %llu, unmatched %llu, rejected duplicate %llu, out of order %llu -> %s\n",
        out_.records.size(), metres, static_cast<long long>(minor), static_cast<unsigned long long>(c.trips),
        static_cast<unsigned long long>(c.gaps), static_cast<unsigned long long>(c.fixes_used),
        static_cast<unsigned long long>(c.fixes_unmatched),
        static_cast<unsigned long long>(c.rejected_duplicate),
        static_cast<unsigned long long>(c.rejected_out_of_order), path_.c_str());
    if (charger_.context().options.path_method == charging::PathMethod::Decoded) {
      const auto r = charger_.route_summary();
      std::fprintf(stderr, "solve: route decoder: %s (the bill waits at most %llu epochs)\n",
                   r.to_string().c_str(), static_cast<unsigned long long>(r.max_held));
    }
  }

 private:
  charging::Charger charger_;
  charging::ChargeOutput out_;
  std::string path_, route_path_;
};

/// Called with each final fix (after the decoder's revision), in time order per vehicle.
using FinalFix = std::function<void(const SolveInput&, const gnss::Fix&)>;

void solve_file(const SolveShared& sh, const SolveInput& in, FixWriter* writer, ResidualWriter& residuals,
                ProgressBar& bar, std::uint64_t bytes_before, SolveTally& tally, const FinalFix& final_fix) {
  const SolveArgs& a = sh.args;
  gnss::PositioningPipeline pipeline(sh.options, sh.thresholds);
  const map::RoadNetwork* aiding = sh.map_aided ? sh.roads.get() : nullptr;
  const gnss::SolveContext context{sh.smartloc ? nullptr : &sh.nav, sh.sections.get(), aiding};
  gnss::ObsEpoch epoch;
  // Map-aided fixes wait for the decoder's revision (its lag) before they are written.
  struct NoTag {};
  service::RevisedFixes<NoTag> held(service::road_lag_epochs(sh.options, aiding != nullptr));
  auto write = [&](const gnss::Fix& f, NoTag&) {
    if (writer) writer->write(f, in.vehicle);
    residuals.write(f);
    if (final_fix) final_fix(in, f);
  };
  // Hidden evaluation aid: only N satellites along / across the road (sat_subset.hpp).
  std::unique_ptr<SatelliteSubset> subset;
  if (!a.sat_subset.empty()) subset = std::make_unique<SatelliteSubset>(a.sat_subset);
  auto solve_subset = [&](const gnss::ObsEpoch& ep) {
    gnss::MeasurementSet ms;
    gnss::build_measurements(ep, sh.smartloc ? nullptr : &sh.nav, sh.options.build, ms, nullptr);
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
    ++tally.by_status[fix.status];
    ++tally.by_road[fix.road.state];
    if (fix.status == gnss::FixStatus::None) ++tally.no_fix_by_reason[fix.reason];
    ++tally.epochs;
    held.push(std::move(fix), NoTag{}, write);
    bar.update(bytes_before + bytes);
  };
  if (sh.smartloc) {
    gnss::SmartLocReader reader(in.obs);
    while (reader.next(epoch)) handle(reader.bytes_read());
  } else {
    gnss::RinexObsOptions ro;
    ro.system_mask = sh.options.build.system_mask;
    gnss::RinexObsReader reader(in.obs, ro);
    while (reader.next(epoch)) handle(reader.bytes_read());
  }
  held.flush(write);
  const auto& c = pipeline.build_counters();
  tally.observations += c.input;
  tally.no_ephemeris += c.no_ephemeris;
  tally.bad_range += c.bad_range;
  tally.duplicates += pipeline.duplicate_epochs();
  tally.out_of_order += pipeline.out_of_order_epochs();
}

void print_summary(const SolveTally& t, std::size_t files, double dt, bool roads) {
  std::fprintf(stderr, "solve: %ld epochs", t.epochs);
  if (files > 1) std::fprintf(stderr, " of %zu vehicles", files);
  std::fprintf(stderr, " in %.3f s (%.0f epochs/s); fixes:", dt, static_cast<double>(t.epochs) / dt);
  for (const auto& [s, n] : t.by_status) std::fprintf(stderr, " %s=%ld", gnss::to_string(s), n);
  std::fprintf(stderr,
               "; observations %d, no ephemeris %d, bad range %d; epochs rejected: duplicate %ld, out of "
               "order %ld\n",
               t.observations, t.no_ephemeris, t.bad_range, t.duplicates, t.out_of_order);
  if (roads) {
    std::fputs("solve: map-aided epochs:", stderr);
    for (const auto& [s, n] : t.by_road) std::fprintf(stderr, " %s=%ld", gnss::to_string(s), n);
    std::fputc('\n', stderr);
  }
  if (!t.no_fix_by_reason.empty()) {
    std::fputs("solve: epochs without a position:", stderr);
    const char* sep = " ";
    for (const auto& [r, n] : t.no_fix_by_reason) {
      std::fprintf(stderr, "%s%s %ld", sep, gnss::to_string(r), n);
      sep = ", ";
    }
    std::fputc('\n', stderr);
  }
}

int run_solve(const SolveArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  SolveShared sh(a, service::to_pipeline_options(a.positioning));
  sh.smartloc = a.format == "smartloc";
  if (!sh.smartloc && a.format != "rinex") throw std::invalid_argument("--format must be rinex or smartloc");
  // Invalid options are refused before any file is read.
  if (const std::string why = sh.options.validate(); !why.empty()) throw std::invalid_argument(why);
  sh.thresholds = std::make_shared<const gnss::IntegrityThresholds>(sh.options.p_false_alarm,
                                                                    sh.options.p_missed_detection);
  const bool folder = std::filesystem::is_directory(a.obs);
  const std::vector<SolveInput> inputs = solve_inputs(a.obs);
  if (folder && !a.residuals.empty())
    throw std::invalid_argument("--residuals takes one observation file, not a folder");
  if (!sh.smartloc) {
    if (a.nav.empty()) throw std::invalid_argument("--nav is required for RINEX input");
    for (const auto& f : split_commas(a.nav)) gnss::read_rinex_nav(f, sh.nav);
    sh.nav.finalize();
  }
  if (!a.positioning.trench.empty()) {
    std::string summary;
    sh.sections = service::load_trench_sections(a.positioning.trench, &summary);
    if (!a.quiet) std::fprintf(stderr, "solve: %s\n", summary.c_str());
  }
  if (!a.positioning.roads.empty()) {
    std::string summary;
    sh.roads = service::load_road_network(a.positioning.roads, sh.sections, &summary);
    sh.map_aided = a.positioning.map_aided(a.charging.enabled());
    if (!a.quiet) std::fprintf(stderr, "solve: %s\n", summary.c_str());
  }
  // A folder's vehicles share one fixes file, with a trailing vehicle column; without --out, a
  // folder writes no fixes (its charges are the output).
  std::unique_ptr<FixWriter> writer;
  if (!folder || a.out_given) {
    writer = std::make_unique<FixWriter>(a.out, folder);
    if (sh.roads)
      writer->set_segment_names(
          [&sh](std::uint32_t key) -> std::string_view { return sh.roads->segment(key).id; });
  }
  ResidualWriter residuals(a.residuals);
  std::unique_ptr<SolveCharges> charges;
  if (a.charging.enabled() || !a.charges.empty()) {
    if (a.charges.empty()) throw std::invalid_argument("--zones and --tariffs need --charges FILE");
    std::string summary;
    std::vector<std::string> warnings;
    charges = std::make_unique<SolveCharges>(
        service::load_charging(a.charging, sh.roads, a.positioning.roads, &summary, &warnings), a.charges,
        a.route);
    if (!a.quiet) std::fprintf(stderr, "solve: %s\n", summary.c_str());
    for (const auto& w : warnings) std::fprintf(stderr, "solve: warning: %s\n", w.c_str());
  }
  FinalFix final_fix;
  if (charges)
    final_fix = [&charges](const SolveInput& in, const gnss::Fix& f) { charges->add(in.vehicle, f); };
  std::uint64_t total = 0;
  for (const auto& in : inputs) total += std::filesystem::file_size(in.obs);
  ProgressBar bar("solve", total);
  SolveTally tally;
  std::uint64_t done = 0;
  for (const auto& in : inputs) {
    solve_file(sh, in, writer.get(), residuals, bar, done, tally, final_fix);
    if (charges) charges->end_of_vehicle();
    done += std::filesystem::file_size(in.obs);
  }
  bar.finish();
  if (writer) writer->close();
  residuals.close();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (charges) charges->write();
  if (!a.quiet) print_summary(tally, inputs.size(), dt, sh.roads != nullptr);
  if (charges && !a.quiet) charges->print_summary();
  return 0;
}

}  // namespace

std::function<int()> add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* s = app.add_subcommand("solve", "Position every epoch of an observation file");
  s->add_option("--obs", args->obs,
                "Observation file (RINEX 2.10-3.05, or smartLoc text), or a folder of one RINEX file per "
                "vehicle named by its id (as `sim` writes them)")
      ->required()
      ->check(CLI::ExistingPath);
  s->add_option("--nav", args->nav, "Navigation file(s), comma-separated (RINEX 2/3; not for smartLoc)");
  s->add_option("--format", args->format, "Input format: rinex | smartloc")->capture_default_str();
  s->add_option("--out", args->out,
                "Output: fixes.csv, fixes.geojson, or - for CSV on stdout; with a folder --obs, one file for "
                "every vehicle, with a trailing vehicle column (no fixes written without --out)")
      ->capture_default_str();
  const auto positioning = service::positioning_options<SolveArgs>(
      [](SolveArgs& a) -> service::PositioningSettings& { return a.positioning; });
  for (const auto& o : positioning) o.add_flag(*s, *args);
  const auto charging = service::charging_options<SolveArgs>(
      [](SolveArgs& a) -> service::ChargingSettings& { return a.charging; });
  for (const auto& o : charging) o.add_flag(*s, *args);
  s->add_option("--charges", args->charges,
                "With --zones and --tariffs: write the charges here (CSV, the columns of `audit charges`)");
  s->add_option("--route", args->route,
                "With --charges: write the charged path here (CSV: vehicle,trip,segment,from_along_m,"
                "to_along_m,start_ns,end_ns,evidence; a line per piece in driving order)");
  s->add_option("--residuals", args->residuals, "Also write per-satellite residuals (CSV) to this file");
  s->add_flag("--quiet", args->quiet, "No summary on stderr");
  // Evaluation only (docs/results/map-matching.md, the paper's Figs. 3-4); not part of the contract.
  s->add_option("--sat-subset", args->sat_subset, "along:N | across:N satellites per epoch")->group("");
  return [args, s] {
    args->out_given = s->count("--out") > 0;
    return run_solve(*args);
  };
}

}  // namespace urbantoll::cli
