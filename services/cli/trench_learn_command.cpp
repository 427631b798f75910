// `urbantoll trench learn`: street sections (W, H_left, H_right, P) learned from many vehicles'
// fixes and per-satellite residuals as `urbantoll solve --out F --residuals R` writes them
// (libtolling's trench/section_learn; docs/urban-trench.md, "Learned from the fleet").
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "common/split_list.hpp"
#include "gnss/core/constants.hpp"
#include "tolling/trench/section_index.hpp"
#include "tolling/trench/section_learn.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kResidualSuffix = ".res.csv";
constexpr const char* kFixesSuffix = ".fixes.csv";
constexpr double kSecondsPerWeek = 604800.0;

struct LearnArgs {
  std::string sections;
  std::string residuals;
  std::string fixes;
  std::string out;
  std::string fits;
  bool only_guessed = false;
  bool fixed_lateral = false;
  bool one_height = false;
  bool no_residuals = false;
  bool quiet = false;
  int min_pass_epochs = trench::PassOptions{}.min_pass_epochs;
  trench::LearnOptions options;
};

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// The residual files: each listed file, and each directory's *.res.csv (sorted by name).
std::vector<fs::path> residual_files(const std::string& list) {
  std::vector<fs::path> out;
  for (const auto& item : service::split_commas(list)) {
    const fs::path p(item);
    if (fs::is_directory(p)) {
      std::vector<fs::path> in_dir;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && ends_with(e.path().filename().string(), kResidualSuffix))
          in_dir.push_back(e.path());
      if (in_dir.empty())
        throw std::runtime_error("no *" + std::string(kResidualSuffix) + " file in '" + item + "'");
      std::sort(in_dir.begin(), in_dir.end());
      out.insert(out.end(), in_dir.begin(), in_dir.end());
    } else if (fs::is_regular_file(p)) {
      out.push_back(p);
    } else {
      throw std::runtime_error("--residuals: '" + item + "' is neither a file nor a directory");
    }
  }
  return out;
}

/// The fixes file of each residual file: the i-th of --fixes when it lists files, else NAME.fixes.csv
/// (NAME.res.csv's NAME) in the --fixes directory or beside the residual file.
std::vector<fs::path> fixes_files(const std::vector<fs::path>& residuals, const std::string& list) {
  std::vector<fs::path> given;
  for (const auto& item : service::split_commas(list)) given.emplace_back(item);
  const bool one_dir = given.size() == 1 && fs::is_directory(given[0]);
  if (!given.empty() && !one_dir) {
    if (given.size() != residuals.size())
      throw std::runtime_error("--fixes lists " + std::to_string(given.size()) + " files for " +
                               std::to_string(residuals.size()) + " residual files");
    return given;
  }
  std::vector<fs::path> out;
  for (const auto& r : residuals) {
    const std::string name = r.filename().string();
    if (!ends_with(name, kResidualSuffix))
      throw std::runtime_error("cannot pair '" + r.string() + "' with its fixes: not NAME" + kResidualSuffix +
                               " (list the fixes files with --fixes)");
    const std::string stem = name.substr(0, name.size() - std::string_view(kResidualSuffix).size());
    out.push_back((one_dir ? given[0] : r.parent_path()) / (stem + kFixesSuffix));
  }
  return out;
}

/// A CSV file with a header, read line by line; columns by name.
class CsvFile {
 public:
  explicit CsvFile(const fs::path& path) : path_(path.string()), in_(path) {
    if (!in_) throw std::runtime_error("cannot open '" + path_ + "'");
    std::string header;
    if (!std::getline(in_, header)) throw std::runtime_error("'" + path_ + "' is empty");
    split(header, names_);
  }
  int column(const std::string& name) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it == names_.end()) throw std::runtime_error("'" + path_ + "' has no column '" + name + "'");
    return static_cast<int>(it - names_.begin());
  }
  bool next(std::vector<std::string>& fields) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (line.empty() || line == "\r") continue;
      split(line, fields);
      return true;
    }
    return false;
  }
  /// A field as a number (NaN when empty); throws naming the file and line when it is not one.
  double number(const std::vector<std::string>& fields, int col) const {
    if (col >= static_cast<int>(fields.size()) || fields[col].empty()) return std::nan("");
    try {
      std::size_t used = 0;
      const double v = std::stod(fields[col], &used);
      if (used == fields[col].size()) return v;
    } catch (const std::exception&) {
    }
    throw std::runtime_error("'" + path_ + "' line " + std::to_string(line_ + 1) + ": '" + fields[col] +
                             "' is not a number");
  }

 private:
  static void split(const std::string& line, std::vector<std::string>& out) {
    out.clear();
    std::string cur;
    for (char c : line) {
      if (c == ',') {
        out.push_back(cur);
        cur.clear();
      } else if (c != '\r') {
        cur.push_back(c);
      }
    }
    out.push_back(cur);
  }
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> names_;
  long line_ = 0;
};

/// week and tow (ms) -> one key.
std::int64_t epoch_key(double week, double tow) {
  return static_cast<std::int64_t>(std::isfinite(week) ? week : -1.0) * 1'000'000'000LL +
         std::llround(tow * 1000.0);
}

/// The receiver clock of a satellite id's constellation (QZSS shares GPS time, as in the solver).
int clock_of(const std::string& sat) {
  switch (sat.empty() ? '?' : sat[0]) {
    case 'G':
    case 'J':
      return 0;
    case 'R':
      return 1;
    case 'E':
      return 2;
    case 'C':
      return 3;
    default:
      return 4;
  }
}

struct Input {
  std::vector<std::vector<trench::SatObservation>> by_section;
  std::vector<trench::SatObservation> outside;  // in no section: for the C/N0 law only
  long vehicles = 0, epochs = 0, epochs_in_section = 0, rows = 0, rows_without_fix = 0;
  int passes = 0;
};

void read_vehicle(const fs::path& fixes_path, const fs::path& res_path, const trench::SectionIndex& index,
                  const trench::PassOptions& po, std::int64_t& next_epoch, Input& in) {
  // Fixes with a position, in file (time) order.
  std::vector<trench::VehicleEpoch> epochs;
  std::map<std::int64_t, std::size_t> by_key;
  {
    CsvFile f(fixes_path);
    const int cw = f.column("week"), ct = f.column("tow"), cx = f.column("x"), cy = f.column("y"),
              cz = f.column("z");
    std::vector<std::string> row;
    while (f.next(row)) {
      const double x = f.number(row, cx), y = f.number(row, cy), z = f.number(row, cz);
      if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) continue;  // no position
      const double week = f.number(row, cw), tow = f.number(row, ct);
      if (!std::isfinite(tow)) continue;
      const std::int64_t key = epoch_key(week, tow);
      if (by_key.count(key)) continue;  // a repeated epoch (rejected by the solver anyway)
      by_key[key] = epochs.size();
      epochs.push_back({next_epoch++, (std::isfinite(week) ? week : 0.0) * kSecondsPerWeek + tow, {x, y, z}});
    }
  }
  int next_pass = in.passes;
  const std::vector<trench::EpochPlace> places = trench::assign_passes(index, epochs, next_pass, po);
  in.passes = next_pass;
  in.epochs += static_cast<long>(epochs.size());
  for (const auto& p : places)
    if (p.section >= 0) ++in.epochs_in_section;
  CsvFile r(res_path);
  const int cw = r.column("week"), ct = r.column("tow"), cs = r.column("sat"), caz = r.column("az_deg"),
            cel = r.column("el_deg"), ccn0 = r.column("cn0"), cres = r.column("residual_m"),
            cused = r.column("used");
  std::vector<std::string> row;
  while (r.next(row)) {
    ++in.rows;
    const auto it = by_key.find(epoch_key(r.number(row, cw), r.number(row, ct)));
    if (it == by_key.end()) {
      ++in.rows_without_fix;
      continue;
    }
    const trench::EpochPlace& place = places[it->second];
    trench::SatObservation o;
    o.azimuth_rad = r.number(row, caz) * gnss::kDegToRad;
    o.elevation_rad = r.number(row, cel) * gnss::kDegToRad;
    o.cn0_dbhz = r.number(row, ccn0);
    o.residual_m = r.number(row, cres);
    o.used = r.number(row, cused) == 1.0;
    o.clock = cs < static_cast<int>(row.size()) ? clock_of(row[cs]) : 0;
    o.epoch = place.epoch;
    o.time_s = epochs[it->second].time_s;
    o.pass = place.pass;
    o.reversed = place.reversed;
    if (!(std::isfinite(o.azimuth_rad) && std::isfinite(o.elevation_rad) && std::isfinite(o.cn0_dbhz)))
      continue;
    if (place.section >= 0)
      in.by_section[static_cast<std::size_t>(place.section)].push_back(o);
    else
      in.outside.push_back(o);
  }
  ++in.vehicles;
}

void write_fits(const std::string& path, const trench::SectionSet& set, const trench::LearnSummary& sum) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  std::fputs(
      "section,segment,outcome,passes,observations,epochs,W,H_left,H_right,P,W_sigma,H_sigma,P_sigma,"
      "loglik_per_obs,gain_per_obs,agreement,nlos_share,residuals,residual_median_m\n",
      f.get());
  for (const auto& fit : sum.fits) {
    std::fprintf(
        f.get(), "%u,%s,%s,%d,%lld,%lld,%.2f,%.2f,%.2f,%.3f,%.2f,%.2f,%.3f,%.4f,%.4f,%.3f,%.3f,%lld,%.2f\n",
        fit.section, set.sections[fit.section].segment.c_str(), trench::to_string(fit.outcome), fit.passes,
        static_cast<long long>(fit.observations), static_cast<long long>(fit.epochs), fit.width_m,
        fit.height_left_m, fit.height_right_m, fit.lateral_p, fit.width_sigma_m, fit.height_sigma_m,
        fit.lateral_sigma_p, fit.log_likelihood_per_obs, fit.gain_per_obs, fit.agreement, fit.nlos_predicted,
        static_cast<long long>(fit.residuals), fit.residual_median_m);
  }
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
    throw std::runtime_error("write error on '" + path + "'");
}

int run_learn(LearnArgs a) {
  trench::LearnOptions& o = a.options;
  if (a.only_guessed) o.selection = trench::LearnSelection::Guessed;
  if (a.fixed_lateral) o.learn_lateral = false;
  if (a.one_height) o.per_side_heights = false;
  if (a.no_residuals) o.use_residuals = false;
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  trench::PassOptions po;
  po.min_pass_epochs = a.min_pass_epochs;
  if (const std::string why = po.validate(); !why.empty()) throw std::invalid_argument(why);

  trench::SectionReadReport report;
  trench::SectionSet set = trench::read_sections_geojson(a.sections, nullptr, &report);
  if (set.sections.empty()) throw std::runtime_error("'" + a.sections + "' has no section");
  const trench::SectionIndex index(set);
  const std::vector<fs::path> res = residual_files(a.residuals);
  const std::vector<fs::path> fixes = fixes_files(res, a.fixes);
  Input in;
  in.by_section.resize(set.sections.size());
  std::int64_t next_epoch = 0;
  for (std::size_t i = 0; i < res.size(); ++i) read_vehicle(fixes[i], res[i], index, po, next_epoch, in);

  const trench::LearnSummary sum = trench::learn_sections(set, in.by_section, o, nullptr, in.outside);
  trench::write_sections_geojson(set, a.out);
  if (!a.fits.empty()) write_fits(a.fits, set, sum);
  if (!a.quiet) {
    std::fprintf(
        stderr,
        "trench learn: %lld sections (%lld with guessed heights) from %s; %ld vehicles, %ld epochs with "
        "a fix, %ld in a section, %d passes; %ld signal rows (%ld without a fix)\n",
        static_cast<long long>(report.sections), static_cast<long long>(report.guessed_height),
        a.sections.c_str(), in.vehicles, in.epochs, in.epochs_in_section, in.passes, in.rows,
        in.rows_without_fix);
    std::fprintf(stderr, "trench learn: %s; wrote %s\n", sum.to_string().c_str(), a.out.c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> add_trench_learn_command(CLI::App& trench_app) {
  auto args = std::make_shared<LearnArgs>();
  trench::LearnOptions& o = args->options;
  CLI::App* s = trench_app.add_subcommand(
      "learn", "Street sections (W, H, P) learned from many vehicles' fixes and per-satellite residuals");
  s->add_option("--sections", args->sections, "Sections GeoJSON to learn (the streets; W/H may be guesses)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option(
       "--residuals", args->residuals,
       "Residual CSVs of `solve --residuals`, comma-separated files or directories (their *.res.csv)")
      ->required();
  s->add_option(
      "--fixes", args->fixes,
      "Fixes CSVs in the same order, or a directory; default: NAME.fixes.csv beside each NAME.res.csv");
  s->add_option("--out", args->out, "Sections GeoJSON to write (learned sections: origin learned)")
      ->required();
  s->add_option("--fits", args->fits,
                "Also write one CSV row per section: the fit, its quality, or why skipped");
  s->add_flag("--only-guessed", args->only_guessed,
              "Learn only sections whose heights are guessed (height_guessed) or that have no wall");
  s->add_flag("--fixed-lateral", args->fixed_lateral, "Keep each section's P (do not learn it)");
  s->add_flag("--one-height", args->one_height, "One height for both sides");
  s->add_flag("--no-residuals", args->no_residuals, "C/N0 evidence only (no residual term)");
  s->add_option("--min-passes", o.min_passes, "Passes a section needs to be learned")->capture_default_str();
  s->add_option("--min-observations", o.min_observations, "Signals a section needs to be learned")
      ->capture_default_str();
  s->add_option("--min-pass-epochs", args->min_pass_epochs, "Shorter runs of fixes in a section are no pass")
      ->capture_default_str();
  s->add_option("--epoch-spacing", o.epoch_spacing_s,
                "Within a pass, epochs used at least this far apart [s]")
      ->capture_default_str();
  s->add_option("--width-min", o.width_min_m, "Smallest W searched [m]")->capture_default_str();
  s->add_option("--width-max", o.width_max_m, "Largest W searched [m]")->capture_default_str();
  s->add_option("--height-max", o.height_max_m, "Largest H (above the antenna) searched [m]")
      ->capture_default_str();
  s->add_option("--nlos-deficit", o.nlos_deficit_db, "C/N0 this far below the direct law looks NLOS [dB]")
      ->capture_default_str();
  s->add_option("--prior-weight", o.prior_weight, "Weight of the prior toward the given W/H/P (0 = none)")
      ->capture_default_str();
  s->add_option("--threads", o.threads, "Sections fitted in parallel (0 = one per core)")
      ->capture_default_str();
  s->add_flag("--quiet", args->quiet, "No report on stderr");
  return [args] { return run_learn(*args); };
}

}  // namespace urbantoll::cli
