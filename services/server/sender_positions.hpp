// Plausibility of satellite positions supplied by the sender (smartLoc-style epochs): each within
// its constellation's orbit band and, when the server holds a broadcast ephemeris, next to it.
#pragma once

#include <string>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/solver/position_engine.hpp"

namespace urbantoll::server {

enum class SenderPositions {
  None,          // the epoch carries no satellite position: the server computes them
  Verified,      // every supplied position agrees with a broadcast ephemeris the server holds
  Unverifiable,  // plausible orbits, but some satellite has no ephemeris here to check against
  Implausible,   // a position outside its orbit band or away from the broadcast ephemeris
};

/// A supplied position farther than this from the broadcast one is refused. Honest input differs
/// by the frame of its time (Earth rotation over the ~70 ms travel, ~150 m) and the emission time
/// error of a receiver clock offset (1 ms, ~4 m); a position forged to move a fix by kilometres
/// must move its satellites by far more.
inline constexpr double kSenderPositionTolerance_m = 2000.0;

/// Checks every satellite of `epoch` that carries a position; `why` names the first offender.
SenderPositions check_sender_positions(const gnss::ObsEpoch& epoch, const gnss::NavStore& nav,
                                       std::string* why);

/// A fix of a vehicle on a road: farther than this from the ellipsoid (below / above) is not one.
inline constexpr double kMinRoadHeight_m = -1000.0;  // below the Dead Sea shore, with margin
inline constexpr double kMaxRoadHeight_m = 20000.0;  // above any road (5.6 km) and any geoid error

/// Applies the consequences to a fix computed from sender-supplied positions: a fix off the
/// Earth's surface is `failed`; an unverifiable input caps the status at `unchecked` (unless the
/// sender is trusted). Returns true if the status was changed.
bool apply_sender_position_policy(SenderPositions check, bool trust_sender, gnss::Fix& fix);

}  // namespace urbantoll::server
