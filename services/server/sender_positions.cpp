#include "server/sender_positions.hpp"

#include <array>
#include <cmath>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"

namespace urbantoll::server {
namespace {

struct Band {
  double min_m, max_m;
};

/// Geocentric radius of the orbits of each system (semi-major axis +- eccentricity, with margin):
/// GPS 26 560 km (e < 0.03); GLONASS 25 508 km (e < 0.01); Galileo 29 600 km, and E14/E18 on
/// their eccentric orbit (e 0.16); BeiDou MEO 27 906 km and GEO/IGSO 42 164 km; QZSS 42 164 km
/// (e 0.075); SBAS geostationary.
bool in_orbit_band(gnss::GnssSystem s, double r_m) {
  auto in = [r_m](Band b) { return r_m >= b.min_m && r_m <= b.max_m; };
  switch (s) {
    case gnss::GnssSystem::Gps:
      return in({25.5e6, 27.6e6});
    case gnss::GnssSystem::Glonass:
      return in({25.0e6, 26.0e6});
    case gnss::GnssSystem::Galileo:
      return in({23.5e6, 34.5e6});
    case gnss::GnssSystem::Beidou:
      return in({27.4e6, 28.4e6}) || in({41.6e6, 42.7e6});
    case gnss::GnssSystem::Qzss:
      return in({38.5e6, 45.8e6});
    case gnss::GnssSystem::Sbas:
      return in({41.8e6, 42.6e6});
  }
  return false;
}

/// Emission time of a supplied position: reception minus the travel time the range implies
/// (a corrected range is close to the geometric one; 75 ms when it is absent).
gnss::GpsTime emission_time(const gnss::ObsEpoch& e, const gnss::SatObservation& o) {
  const double travel_s = o.pseudorange_m > 0 ? o.pseudorange_m / gnss::kSpeedOfLight_mps : 0.075;
  return e.time + (-travel_s);
}

}  // namespace

SenderPositions check_sender_positions(const gnss::ObsEpoch& epoch, const gnss::NavStore& nav,
                                       std::string* why) {
  SenderPositions result = SenderPositions::None;
  for (const auto& o : epoch.sats) {
    if (!o.has_sat_position) continue;
    if (!in_orbit_band(o.sat.system, o.sat_position_m.norm())) {
      if (why) *why = o.sat.to_string() + " position is not on an orbit of its system";
      return SenderPositions::Implausible;
    }
    // Without an absolute GPS time there is nothing to evaluate an ephemeris at.
    const auto broadcast =
        epoch.gps_time_valid ? nav.state(o.sat, emission_time(epoch, o), true) : std::nullopt;
    if (!broadcast) {
      result = SenderPositions::Unverifiable;
      continue;
    }
    const double d = (broadcast->position_m - o.sat_position_m).norm();
    if (d > kSenderPositionTolerance_m) {
      if (why)
        *why = o.sat.to_string() + " position is " + std::to_string(std::lround(d)) +
               " m from its broadcast ephemeris";
      return SenderPositions::Implausible;
    }
    if (result == SenderPositions::None) result = SenderPositions::Verified;
  }
  return result;
}

bool apply_sender_position_policy(SenderPositions check, bool trust_sender, gnss::Fix& fix) {
  if (check == SenderPositions::None || !fix.has_position()) return false;
  const double h = fix.geodetic.height_m;
  if (!(h >= kMinRoadHeight_m && h <= kMaxRoadHeight_m)) {
    fix.status = gnss::FixStatus::Failed;
    return true;
  }
  const bool capped = check == SenderPositions::Unverifiable && !trust_sender &&
                      (fix.status == gnss::FixStatus::Valid || fix.status == gnss::FixStatus::Excluded);
  if (capped) fix.status = gnss::FixStatus::Unchecked;
  return capped;
}

}  // namespace urbantoll::server
