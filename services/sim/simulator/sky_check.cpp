#include "sim/simulator/sky_check.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#include "gnss/ephemeris/kepler_orbit.hpp"

namespace urbantoll::sim {

SkyReport check_sky(const gnss::NavStore& nav, std::span<const gnss::KeplerEphemeris> all_kepler,
                    std::uint32_t system_mask, const gnss::Geodetic& origin, const gnss::GpsTime& start,
                    double duration_s) {
  SkyReport rep;
  const gnss::Ecef o = gnss::geodetic_to_ecef(origin);
  std::vector<double> offsets;
  for (double s = 0.0; s < duration_s; s += 300.0) offsets.push_back(s);
  offsets.push_back(duration_s);
  bool any = false;
  bool first = true;
  for (const double off : offsets) {
    const gnss::GpsTime t = start + off;
    int visible = 0;
    int gps_visible = 0;
    bool gps_in_file = false;
    std::string missing;
    int n_missing = 0;
    for (const gnss::SatId sat : nav.satellites()) {
      if (!(system_mask & (1u << static_cast<int>(sat.system))) || sat.system == gnss::GnssSystem::Sbas)
        continue;
      if (sat.system == gnss::GnssSystem::Gps) gps_in_file = true;
      const auto st = nav.state(sat, t);
      if (st && st->position_m.allFinite()) {
        if (gnss::azimuth_elevation(o, origin, st->position_m).elevation_rad > 0.0) {
          ++visible;
          if (sat.system == gnss::GnssSystem::Gps) ++gps_visible;
        }
        continue;
      }
      // No valid record: extrapolate the nearest one (kilometres off after hours, enough to
      // tell whether the satellite is above the horizon).
      const gnss::KeplerEphemeris* nearest = nullptr;
      for (const auto& e : all_kepler) {
        if (e.sat != sat) continue;
        if (!nearest || std::abs(e.toe - t) < std::abs(nearest->toe - t)) nearest = &e;
      }
      if (!nearest) continue;
      const gnss::SatState x = gnss::kepler_state(*nearest, t);
      if (x.position_m.allFinite() && gnss::azimuth_elevation(o, origin, x.position_m).elevation_rad > 0.0) {
        ++n_missing;
        missing += ' ';
        missing += sat.to_string();
      }
    }
    if (first) {
      rep.min_visible = rep.max_visible = visible;
      first = false;
    }
    rep.min_visible = std::min(rep.min_visible, visible);
    rep.max_visible = std::max(rep.max_visible, visible);
    any = any || visible > 0;
    if (n_missing > 0) {
      std::string w = "at ";
      w += t.to_iso();
      w += " the navigation data hold no valid record for ";
      w += std::to_string(n_missing);
      w += " satellite(s) above the horizon (";
      w += missing.substr(1);
      w += "): a station's file holds only the satellites that station saw; use a merged broadcast file "
           "(brdcDDD0.YYn) or a station near the scene";
      rep.warnings.push_back(std::move(w));
    }
    if (gps_in_file && gps_visible < 6) {
      std::string w = "at ";
      w += t.to_iso();
      w += " only ";
      w += std::to_string(gps_visible);
      w += " GPS satellite(s) with a valid record are above the horizon (a full constellation gives 7 or "
           "more everywhere): the navigation file lacks satellites for this place or time";
      rep.warnings.push_back(std::move(w));
    }
  }
  if (!any) {
    std::string w =
        "no satellite of the navigation data is above the horizon at the scene during the run (start ";
    w += start.to_iso();
    w += " GPST): choose --start inside the navigation file's validity, or another file";
    throw std::runtime_error(w);
  }
  return rep;
}

}  // namespace urbantoll::sim
