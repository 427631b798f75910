// The four test sites of the Urban Trench paper (Bétaille, Peyret, Ortiz) as street layouts:
// Nantes residential, Paris XII, Paris Grands Boulevards, Toulouse centre (docs/sim-scenes.md).
#include <numbers>
#include <string>

#include "scene_kinds.hpp"
#include "street_layout.hpp"

namespace urbantoll::sim {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

gnss::Geodetic site(double lat_deg, double lon_deg, double height_m) {
  return {lat_deg * kDegToRad, lon_deg * kDegToRad, height_m};
}

// Nantes, residential district: W = 10 m, H = 8 m (paper). Detached and semi-detached houses
// (depth 8-12 m, frontage 8-16 m, a gap after half of them) on a regular grid of 10 m streets.
StreetLayout nantes() {
  StreetLayout l;
  l.prefix = "nantes";
  l.x_axis_azimuth_deg = 90.0;
  l.margin_m = 30.0;
  l.h_streets = {{-90.0, 10.0, "Nantes E-W 0"}, {0.0, 10.0, "Nantes E-W 1"}, {90.0, 10.0, "Nantes E-W 2"}};
  l.v_streets = {{-160.0, 10.0, "Nantes N-S 0"},
                 {-50.0, 10.0, "Nantes N-S 1"},
                 {60.0, 10.0, "Nantes N-S 2"},
                 {160.0, 10.0, "Nantes N-S 3"}};
  l.style = {8.0, 12.0, 8.0, 16.0, 0.5, 2.0, 6.0, 6.0, 10.0};
  return l;
}

// Paris XIIth: an avenue (24 m) with two parallel streets (12 m) and irregularly spaced cross
// streets (12-16 m); continuous Haussmann-era frontage, 15-24 m, few gaps. Grid turned to the
// avenue's direction (about 120 degrees, north-west to south-east).
StreetLayout paris_xii() {
  StreetLayout l;
  l.prefix = "paris-xii";
  l.x_axis_azimuth_deg = 120.0;
  l.margin_m = 35.0;
  l.h_streets = {{-85.0, 12.0, "Paris XII street S"},
                 {0.0, 24.0, "Paris XII avenue"},
                 {95.0, 12.0, "Paris XII street N"}};
  l.v_streets = {{-170.0, 14.0, "Paris XII cross 0"},
                 {-60.0, 12.0, "Paris XII cross 1"},
                 {40.0, 16.0, "Paris XII cross 2"},
                 {165.0, 12.0, "Paris XII cross 3"}};
  l.style = {12.0, 18.0, 12.0, 25.0, 0.1, 2.0, 5.0, 15.0, 24.0};
  return l;
}

// Grands Boulevards: a 30 m boulevard with 20-25 m Haussmann buildings (paper, brief), parallel
// 12 m streets about 90 m north and south, 12-14 m cross streets; almost continuous frontage.
StreetLayout grands_boulevards() {
  StreetLayout l;
  l.prefix = "grands-boulevards";
  l.x_axis_azimuth_deg = 80.0;
  l.margin_m = 35.0;
  l.h_streets = {{-95.0, 12.0, "Rue (south)"}, {0.0, 30.0, "Boulevard"}, {90.0, 12.0, "Rue (north)"}};
  l.v_streets = {
      {-200.0, 12.0, "Cross 0"}, {-80.0, 14.0, "Cross 1"}, {50.0, 12.0, "Cross 2"}, {190.0, 14.0, "Cross 3"}};
  l.style = {14.0, 20.0, 15.0, 30.0, 0.05, 2.0, 4.0, 20.0, 25.0};
  return l;
}

// Toulouse centre: narrow streets (7-9 m) between 15-20 m buildings, short irregular blocks,
// one wider street (14 m); the interior narrow streets are oneway in alternating directions.
StreetLayout toulouse() {
  StreetLayout l;
  l.prefix = "toulouse";
  l.x_axis_azimuth_deg = 100.0;
  l.margin_m = 25.0;
  l.h_streets = {{-110.0, 8.0, "Rue S", false, false},
                 {-55.0, 7.0, "Rue 1", true, false},
                 {0.0, 14.0, "Rue principale", false, false},
                 {50.0, 8.0, "Rue 3", true, true},
                 {100.0, 9.0, "Rue N", false, false}};
  l.v_streets = {{-130.0, 9.0, "Rue W", false, false},
                 {-70.0, 7.0, "Rue A", true, true},
                 {-15.0, 8.0, "Rue B", true, false},
                 {45.0, 7.0, "Rue C", true, true},
                 {120.0, 9.0, "Rue E", false, false}};
  l.style = {10.0, 15.0, 8.0, 18.0, 0.08, 1.5, 3.0, 15.0, 20.0};
  return l;
}

struct Site {
  const char* name;
  StreetLayout (*layout)();
  gnss::Geodetic origin;
};

}  // namespace

std::vector<std::string> paper_site_names() {
  return {"nantes", "paris-xii", "grands-boulevards", "toulouse"};
}

bool make_paper_site(const std::string& name, const gnss::Geodetic* origin, std::uint64_t seed,
                     map::CityMap& out, SceneStreets* streets) {
  // Approximate coordinates of each district; ellipsoidal heights = altitude + geoid (~44-50 m).
  const Site sites[] = {
      {"nantes", nantes, site(47.2336, -1.5780, 70.0)},
      {"paris-xii", paris_xii, site(48.8406, 2.3876, 90.0)},
      {"grands-boulevards", grands_boulevards, site(48.8710, 2.3467, 80.0)},
      {"toulouse", toulouse, site(43.6045, 1.4440, 196.0)},
  };
  for (const auto& s : sites) {
    if (name == s.name) {
      out = build_street_layout(s.layout(), origin != nullptr ? *origin : s.origin, seed, streets);
      return true;
    }
  }
  return false;
}

}  // namespace urbantoll::sim
