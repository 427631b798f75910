// `urbantoll roads`: the road map's own tools. `roads match` matches fixes made without the map
// onto the roads by one of the two baselines map-aided positioning is compared with
// (docs/map-matching-baselines.md): the nearest segment, or an HMM over the trip.
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "common/road_map.hpp"
#include "gnss/core/error.hpp"
#include "tolling/matching/hmm_matcher.hpp"
#include "tolling/matching/nearest_matcher.hpp"

namespace urbantoll::cli {
namespace {

constexpr double kSecondsPerWeek = 604800.0;

struct MatchArgs {
  std::string roads;
  std::string fixes;
  std::string method = "hmm";
  std::string out;
  double radius_m = 30.0;
  bool quiet = false;
};

/// One row of the fixes file: the time fields as written (copied to the output) and the fix.
struct FixRow {
  std::string week, tow;
};

struct FixFile {
  std::vector<FixRow> rows;
  std::vector<matching::TimedFix> fixes;
};

std::vector<std::string_view> split_csv(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      f.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return f;
}

class FixReader {
 public:
  explicit FixReader(std::string path) : path_(std::move(path)) {}

  FixFile read() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw gnss::ParseError(path_, 0, "cannot open fixes file");
    FixFile file;
    std::string line;
    while (std::getline(in, line)) {
      ++line_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (columns_ == 0) {
        header(line);
      } else if (!line.empty()) {
        row(line, file);
      }
    }
    if (columns_ == 0) fail("empty fixes file (no header)");
    return file;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw gnss::ParseError(path_, line_, what); }

  void header(const std::string& line) {
    const auto f = split_csv(line);
    std::map<std::string, std::size_t, std::less<>> at;
    for (std::size_t i = 0; i < f.size(); ++i) at.emplace(std::string(f[i]), i);
    std::string missing;
    for (const char* need : {"week", "tow", "x", "y", "z"}) {
      const auto it = at.find(std::string_view(need));
      if (it == at.end()) {
        missing += missing.empty() ? need : std::string(", ") + need;
      } else {
        index_.push_back(it->second);
      }
    }
    if (!missing.empty())
      fail("not a fixes CSV: no column " + missing + " (need week,tow,x,y,z as `urbantoll solve` writes)");
    columns_ = f.size();
  }

  double number(std::string_view text, const char* column) const {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
      fail(std::string("bad number '") + std::string(text) + "' in column " + column);
    return v;
  }

  void row(const std::string& line, FixFile& file) {
    const auto f = split_csv(line);
    if (f.size() != columns_)
      fail(std::to_string(f.size()) + " fields, the header has " + std::to_string(columns_));
    const std::string_view week = f[index_[0]], tow = f[index_[1]];
    const std::string_view x = f[index_[2]], y = f[index_[3]], z = f[index_[4]];
    if (!file.rows.empty() && file.rows.front().week.empty() != week.empty())
      fail("week empty on some rows only (times not on one scale)");
    matching::TimedFix fix;
    fix.time_s = number(tow, "tow") + (week.empty() ? 0.0 : number(week, "week") * kSecondsPerWeek);
    if (!file.fixes.empty() && fix.time_s < file.fixes.back().time_s) fail("time goes back");
    if (!x.empty() || !y.empty() || !z.empty())
      fix.ecef_m = Eigen::Vector3d(number(x, "x"), number(y, "y"), number(z, "z"));
    file.rows.push_back({std::string(week), std::string(tow)});
    file.fixes.push_back(fix);
  }

  std::string path_;
  long line_ = 0;
  std::size_t columns_ = 0;
  std::vector<std::size_t> index_;  // week, tow, x, y, z
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

void write_matched(const std::string& path, const map::RoadNetwork& net, const std::vector<FixRow>& rows,
                   const std::vector<matching::MatchedFix>& out) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "w"));
  if (!file) throw std::runtime_error("cannot write " + path);
  std::fputs("week,tow,segment,along_m,lateral_m,x,y,z\n", file.get());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const matching::MatchedFix& m = out[i];
    std::fprintf(file.get(), "%s,%s", rows[i].week.c_str(), rows[i].tow.c_str());
    if (m.matched)
      std::fprintf(file.get(), ",%s,%.3f,%.3f,%.4f,%.4f,%.4f\n", net.segment(m.key).id.c_str(), m.along_m,
                   m.lateral_m, m.point_m.x(), m.point_m.y(), m.point_m.z());
    else
      std::fputs(",,,,,,\n", file.get());
  }
  const bool bad = std::ferror(file.get()) != 0;
  if (std::fclose(file.release()) != 0 || bad) throw std::runtime_error("error writing " + path);
}

int run_match(const MatchArgs& a) {
  matching::NearestOptions nearest;
  matching::HmmOptions hmm;
  nearest.radius_m = hmm.radius_m = a.radius_m;
  if (a.method != "nearest" && a.method != "hmm")
    throw std::invalid_argument("--method must be nearest or hmm");
  if (const std::string why = a.method == "hmm" ? hmm.validate() : nearest.validate(); !why.empty())
    throw std::invalid_argument(why);
  std::string road_summary;
  const auto net = service::load_road_network(a.roads, nullptr, &road_summary);
  const FixFile file = FixReader(a.fixes).read();
  matching::MatchSummary sum;
  const auto start = std::chrono::steady_clock::now();
  const auto out = a.method == "hmm" ? matching::match_hmm(*net, file.fixes, hmm, &sum)
                                     : matching::match_nearest(*net, file.fixes, nearest, &sum);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_matched(a.out, *net, file.rows, out);
  if (!a.quiet) {
    std::fprintf(stderr, "roads match: %s\n", road_summary.c_str());
    std::fprintf(
        stderr,
        "roads match: %s: %lld epochs, %lld fixes, %lld matched, %lld breaks, %.0f fixes/s; wrote %s\n",
        a.method.c_str(), static_cast<long long>(sum.epochs), static_cast<long long>(sum.fixes),
        static_cast<long long>(sum.matched), static_cast<long long>(sum.breaks),
        took_s > 0.0 ? static_cast<double>(sum.fixes) / took_s : 0.0, a.out.c_str());
  }
  return 0;
}

std::function<int()> add_match(CLI::App& roads) {
  auto args = std::make_shared<MatchArgs>();
  CLI::App* s = roads.add_subcommand(
      "match", "Match fixes made without the map onto the roads: nearest segment or HMM (baselines)");
  s->add_option("--roads", args->roads, "Roads: OpenStreetMap file or roads GeoJSON (urbantoll sim's)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--fixes", args->fixes, "Fixes CSV with columns week,tow,x,y,z (urbantoll solve's)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--method", args->method, "nearest or hmm")->capture_default_str();
  s->add_option("--out", args->out, "Matched CSV to write: week,tow,segment,along_m,lateral_m,x,y,z")
      ->required();
  s->add_option("--radius", args->radius_m, "Candidate search radius around each fix [m]")
      ->capture_default_str();
  s->add_flag("--quiet", args->quiet, "No summary on stderr");
  return [args] { return run_match(*args); };
}

}  // namespace

std::function<int()> add_roads_command(CLI::App& app) {
  CLI::App* r = app.add_subcommand("roads", "Road map tools (docs/map-matching-baselines.md)");
  r->require_subcommand(1);
  auto runners = std::make_shared<std::map<std::string, std::function<int()>>>();
  (*runners)["match"] = add_match(*r);
  return [r, runners] {
    for (const auto* sub : r->get_subcommands()) return runners->at(sub->get_name())();
    return 1;  // unreachable: require_subcommand(1)
  };
}

}  // namespace urbantoll::cli
