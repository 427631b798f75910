// DIR/scenario.json of a simulator run: every parameter that determines the output (seed,
// version, sources, navigation files, start, origin, model parameters, the truth atmosphere drawn).
#pragma once

#include <string>
#include <vector>

#include "sim/raytrace/ray_tracer.hpp"
#include "sim/simulator/simulator.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

struct ScenarioInfo {
  std::string version;      // program version
  std::string source_kind;  // "scene" or "osm"
  std::string source;       // scene name or OSM file as given
  std::vector<std::string> nav_files;
  std::string systems;  // RINEX letters simulated
  bool origin_overridden = false;
  RayTracerOptions tracer;
  std::vector<std::string> warnings;
  std::size_t observations = 0, los = 0, multipath = 0, nlos = 0;
};

/// Pretty-printed JSON (keys in a fixed order, numbers as printed by nlohmann::json: the same
/// run always gives the same bytes).
std::string scenario_json(const ScenarioInfo& info, const Simulator& sim, const map::CityMap& map);

}  // namespace urbantoll::sim
