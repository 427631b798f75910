// `urbantoll eval`: accuracy and integrity of a fixes file against ground truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gnss/core/error.hpp"
#include "gnss/eval/accuracy.hpp"
#include "gnss/eval/truth.hpp"
#include "gnss/frames/frames.hpp"

namespace urbantoll::cli {
namespace {

struct EvalArgs {
  std::string fixes;
  std::string truth;
  std::string truth_format = "urbannav";
  bool is_static = false;
  double tolerance_s = 0.5;
  bool json = false;
};

struct FixRow {
  int week = -1;
  double tow = 0;
  bool has_fix = false;
  bool valid = false;
  Eigen::Vector3d position{0, 0, 0};
  double hpl = 0, vpl = 0;
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  f.push_back(cur);
  return f;
}

std::vector<FixRow> read_fixes(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw gnss::ParseError(path, 0, "cannot open fixes file");
  std::string line;
  long ln = 0;
  std::map<std::string, int> col;
  std::vector<FixRow> rows;
  auto num = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      throw gnss::ParseError(path, ln, "bad number '" + s + "'");
    }
    if (used != s.size()) throw gnss::ParseError(path, ln, "bad number '" + s + "'");
    return v;
  };
  while (std::getline(in, line)) {
    ++ln;
    const auto f = split_csv(line);
    if (col.empty()) {
      for (int i = 0; i < static_cast<int>(f.size()); ++i) col[f[i]] = i;
      for (const char* need : {"week", "tow", "x", "y", "z", "status", "hpl", "vpl"})
        if (!col.count(need)) throw gnss::ParseError(path, ln, std::string("missing column ") + need);
      continue;
    }
    if (line.empty()) continue;
    auto get = [&](const char* c) -> const std::string& {
      const int i = col[c];
      if (i >= static_cast<int>(f.size())) throw gnss::ParseError(path, ln, "short row");
      return f[i];
    };
    FixRow r;
    r.week = get("week").empty() ? -1 : static_cast<int>(num(get("week")));
    r.tow = num(get("tow"));
    r.has_fix = !get("x").empty();
    if (r.has_fix) r.position = Eigen::Vector3d(num(get("x")), num(get("y")), num(get("z")));
    const std::string& st = get("status");
    r.valid = r.has_fix && (st == "valid" || st == "excluded");
    if (r.valid) {
      r.hpl = get("hpl").empty() ? 0.0 : num(get("hpl"));
      r.vpl = get("vpl").empty() ? 0.0 : num(get("vpl"));
    }
    rows.push_back(r);
  }
  if (col.empty()) throw gnss::ParseError(path, ln, "empty fixes file");
  return rows;
}

gnss::ErrorSample error_of(const FixRow& r, const Eigen::Vector3d& truth) {
  gnss::ErrorSample s;
  s.has_fix = r.has_fix;
  s.valid = r.valid;
  s.hpl_m = r.hpl;
  s.vpl_m = r.vpl;
  if (r.has_fix) {
    const Eigen::Vector3d enu = gnss::ecef_to_enu(r.position, truth);
    s.h_error_m = std::hypot(enu.x(), enu.y());
    s.v_error_m = std::fabs(enu.z());
  }
  return s;
}

int run_eval(const EvalArgs& a) {
  const auto rows = read_fixes(a.fixes);
  const auto truth = gnss::Truth::load(a.truth, gnss::truth_format_from_string(a.truth_format));
  if (truth.points().empty()) throw std::runtime_error("truth file " + a.truth + " has no points");
  std::vector<gnss::ErrorSample> samples;
  if (a.is_static) {
    // Fixed point: the mean of the truth records; every epoch of the fixes file counts.
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& t : truth.points()) p += t.position_m;
    p /= static_cast<double>(truth.points().size());
    for (const auto& r : rows) samples.push_back(error_of(r, p));
  } else {
    // Every truth epoch counts; the nearest fix row within the tolerance stands for it.
    std::vector<const FixRow*> sorted;
    for (const auto& r : rows) sorted.push_back(&r);
    std::sort(sorted.begin(), sorted.end(), [](const FixRow* x, const FixRow* y) { return x->tow < y->tow; });
    for (const auto& t : truth.points()) {
      auto it = std::lower_bound(sorted.begin(), sorted.end(), t.key_s,
                                 [](const FixRow* r, double k) { return r->tow < k; });
      const FixRow* best = nullptr;
      double best_d = a.tolerance_s;
      for (auto c : {it, it == sorted.begin() ? it : it - 1}) {
        if (c == sorted.end()) continue;
        if (t.week >= 0 && (*c)->week >= 0 && t.week != (*c)->week) continue;
        const double d = std::fabs((*c)->tow - t.key_s);
        // nearest row; on a tie (duplicate epochs) the one with a fix
        if (d < best_d || (d == best_d && (!best || (!best->has_fix && (*c)->has_fix)))) {
          best_d = d;
          best = *c;
        }
      }
      if (best)
        samples.push_back(error_of(*best, t.position_m));
      else
        samples.push_back(gnss::ErrorSample{});
    }
  }
  const gnss::AccuracyReport r = gnss::accuracy_report(samples);
  if (a.json) {
    nlohmann::json j;
    j["truth_epochs"] = r.truth_epochs;
    j["fixes"] = r.fixes;
    j["availability_pct"] = r.availability_pct;
    j["h_median_m"] = r.horizontal.median;
    j["h_p95_m"] = r.horizontal.p95;
    j["h_max_m"] = r.horizontal.max;
    j["v_median_m"] = r.vertical.median;
    j["v_p95_m"] = r.vertical.p95;
    j["v_max_m"] = r.vertical.max;
    j["d3_median_m"] = r.three_d.median;
    j["d3_p95_m"] = r.three_d.p95;
    j["valid_fixes"] = r.valid_fixes;
    j["valid_pct"] = r.valid_pct;
    j["h_valid_median_m"] = r.horizontal_valid.median;
    j["h_valid_p95_m"] = r.horizontal_valid.p95;
    j["hpl_exceeded"] = r.hpl_exceeded;
    j["hpl_exceeded_pct"] = r.hpl_exceeded_pct;
    j["vpl_exceeded"] = r.vpl_exceeded;
    j["vpl_exceeded_pct"] = r.vpl_exceeded_pct;
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("epochs with truth        %8d\n", r.truth_epochs);
  std::printf("fixes                    %8d   availability %6.1f %%\n", r.fixes, r.availability_pct);
  std::printf("                           median      p95      max   [m]\n");
  std::printf("horizontal error         %8.2f %8.2f %8.2f\n", r.horizontal.median, r.horizontal.p95,
              r.horizontal.max);
  std::printf("vertical error           %8.2f %8.2f %8.2f\n", r.vertical.median, r.vertical.p95,
              r.vertical.max);
  std::printf("3D error                 %8.2f %8.2f %8.2f\n", r.three_d.median, r.three_d.p95, r.three_d.max);
  std::printf("valid (integrity-checked) %7d   %6.1f %% of epochs, H median %.2f m, p95 %.2f m\n",
              r.valid_fixes, r.valid_pct, r.horizontal_valid.median, r.horizontal_valid.p95);
  std::printf("error > HPL              %8d   %6.2f %% of valid fixes\n", r.hpl_exceeded, r.hpl_exceeded_pct);
  std::printf("error > VPL              %8d   %6.2f %% of valid fixes\n", r.vpl_exceeded, r.vpl_exceeded_pct);
  return 0;
}

}  // namespace

std::function<int()> add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* s = app.add_subcommand("eval", "Accuracy and integrity of fixes against ground truth");
  s->add_option("--fixes", args->fixes, "Fixes CSV written by `urbantoll solve`")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--truth", args->truth, "Ground-truth file")->required()->check(CLI::ExistingFile);
  s->add_option("--truth-format", args->truth_format, "urbannav | smartloc | csv")->capture_default_str();
  s->add_flag("--static", args->is_static, "Truth is one fixed point: every epoch is compared to it");
  s->add_option("--tolerance", args->tolerance_s, "Time matching tolerance [s]")->capture_default_str();
  s->add_flag("--json", args->json, "Print the figures as one JSON object");
  return [args] { return run_eval(*args); };
}

}  // namespace urbantoll::cli
