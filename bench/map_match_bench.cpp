// Throughput of the map-matching baselines on the London St George's map (307 segments): a 1 Hz
// drive of 20 routes of ~1.5 km at 10 m/s with 5 m noise per axis, matched by the HMM (offline
// Viterbi, the classic FMM; and online, lag 0) and by the nearest segment, with the candidate
// radius set for about 10 candidates per fix. items processed = fixes; single thread, so
// items_per_second is fixes/s per core (FMM reports 25-45k fixes/s per core).
// The route decoder (the charged path's HMM: directed states, settled online) on the same trip,
// with 5 m noise and with 2 m (a filtered fix), the velocity unknown (no heading term).
// Run: map_match_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/matching/hmm_matcher.hpp"
#include "tolling/matching/nearest_matcher.hpp"
#include "tolling/matching/route_decoder.hpp"

namespace {

using namespace urbantoll;

const map::RoadNetwork& london() {
  static const map::RoadNetwork net(
      map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm"));
  return net;
}

Eigen::Vector3d ecef_at(const map::CityMap& m, const Eigen::Vector2d& en) {
  return gnss::enu_to_ecef(Eigen::Vector3d(en.x(), en.y(), 0.0), gnss::geodetic_to_ecef(m.origin));
}

/// Appends a drive of about 1.5 km from segment `first` (random turns, one-way rules obeyed,
/// U-turns at dead ends of two-way roads).
void drive(const map::CityMap& m, std::uint32_t first, std::mt19937& rng,
           std::vector<matching::TimedFix>& out) {
  std::normal_distribution<double> noise(0.0, 5.0);
  std::uint32_t key = first;
  bool forward = true;
  double along_m = 0.0, driven_m = 0.0;
  double gap_s = out.empty() ? 0.0 : 60.0;  // a minute between drives: the HMM breaks there
  while (driven_m < 1500.0) {
    const auto& s = m.segments[key];
    const Eigen::Vector2d a = m.nodes[forward ? s.from_node : s.to_node].en_m;
    const Eigen::Vector2d b = m.nodes[forward ? s.to_node : s.from_node].en_m;
    for (; along_m < s.length_m; along_m += 10.0, driven_m += 10.0) {
      const Eigen::Vector2d en =
          a + (along_m / s.length_m) * (b - a) + Eigen::Vector2d(noise(rng), noise(rng));
      const double t_s = out.empty() ? 0.0 : out.back().time_s + 1.0 + gap_s;
      out.push_back({t_s, ecef_at(m, en)});
      gap_s = 0.0;
    }
    along_m -= s.length_m;
    const std::uint32_t node = forward ? s.to_node : s.from_node;
    std::vector<std::pair<std::uint32_t, bool>> next;
    for (const std::uint32_t k : m.segments_at_node[node]) {
      if (k == key) continue;
      if (m.segments[k].from_node == node)
        next.push_back({k, true});
      else if (!m.segments[k].oneway)
        next.push_back({k, false});
    }
    if (next.empty() && !m.segments[key].oneway) next.push_back({key, !forward});  // U-turn at a dead end
    if (next.empty()) return;
    std::tie(key, forward) = next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)];
  }
}

const std::vector<matching::TimedFix>& trip() {
  static const std::vector<matching::TimedFix> fixes = [] {
    std::mt19937 rng(17);
    std::vector<matching::TimedFix> out;
    const auto& m = london().map();
    for (std::uint32_t k = 0; k < m.segments.size(); k += 15) drive(m, k, rng, out);
    return out;
  }();
  return fixes;
}

/// Mean number of candidates per fix within radius_m (at most 10).
double candidates_per_fix(double radius_m) {
  std::vector<gnss::RoadCandidate> c(10);
  double n = 0.0;
  for (const auto& f : trip()) n += london().candidates_near(*f.ecef_m, radius_m, c);
  return n / static_cast<double>(trip().size());
}

void BM_Hmm(benchmark::State& state) {
  matching::HmmOptions o;
  o.radius_m = static_cast<double>(state.range(0));
  o.mode = state.range(1) != 0 ? matching::HmmMode::Online : matching::HmmMode::Offline;
  matching::MatchSummary sum;
  for (auto _ : state) {
    const auto out = matching::match_hmm(london(), trip(), o, &sum);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(trip().size()));
  state.counters["candidates"] = candidates_per_fix(o.radius_m);
  state.counters["breaks"] = static_cast<double>(sum.breaks);
  state.counters["fixes"] = static_cast<double>(trip().size());
}
BENCHMARK(BM_Hmm)
    ->Args({30, 0})
    ->Args({60, 0})
    ->Args({80, 0})
    ->Args({100, 0})
    ->Args({80, 1})
    ->ArgNames({"radius_m", "online"})
    ->Unit(benchmark::kMillisecond);

void BM_RouteDecoder(benchmark::State& state) {
  matching::RouteDecoderOptions o;
  o.radius_m = static_cast<double>(state.range(0));
  const map::CityMap& m = london().map();
  const map::LocalFrame frame(m.origin);
  std::vector<matching::RouteFix> fixes;
  for (const auto& f : trip()) {
    matching::RouteFix r;
    r.time_ns = static_cast<std::int64_t>(f.time_s * 1e9);
    r.ecef_m = *f.ecef_m;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(*f.ecef_m);
    r.en_m = frame.to_en(g.lat_rad, g.lon_rad);
    r.tag = fixes.size();
    fixes.push_back(r);
  }
  std::vector<matching::SettledFix> out;
  out.reserve(fixes.size());
  matching::RouteDecoderSummary sum;
  for (auto _ : state) {
    matching::RouteDecoder decoder(london(), o);
    out.clear();
    for (const auto& f : fixes) decoder.add(f, out);
    decoder.finish(out);
    benchmark::DoNotOptimize(out.data());
    sum = decoder.summary();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(fixes.size()));
  state.counters["candidates"] = candidates_per_fix(o.radius_m);
  state.counters["chains"] = static_cast<double>(sum.chains);
  state.counters["most_held"] = static_cast<double>(sum.max_held);
}
BENCHMARK(BM_RouteDecoder)->Arg(30)->ArgName("radius_m")->Unit(benchmark::kMillisecond);

void BM_Nearest(benchmark::State& state) {
  matching::NearestOptions o;
  o.radius_m = 50.0;
  for (auto _ : state) {
    const auto out = matching::match_nearest(london(), trip(), o);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(trip().size()));
}
BENCHMARK(BM_Nearest)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
