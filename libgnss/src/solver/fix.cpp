#include "gnss/solver/fix.hpp"

#include <stdexcept>

namespace urbantoll::gnss {

const char* to_string(SolveMode m) {
  switch (m) {
    case SolveMode::Spp:
      return "spp";
    case SolveMode::Raim:
      return "raim";
    case SolveMode::Robust:
      return "robust";
    case SolveMode::Track:
      return "track";
  }
  return "?";
}

SolveMode solve_mode_from_string(const std::string& s) {
  if (s == "spp") return SolveMode::Spp;
  if (s == "raim") return SolveMode::Raim;
  if (s == "robust") return SolveMode::Robust;
  if (s == "track") return SolveMode::Track;
  throw std::invalid_argument("unknown solve mode '" + s + "' (expected spp, raim, robust or track)");
}

const char* to_string(FixStatus s) {
  switch (s) {
    case FixStatus::None:
      return "none";
    case FixStatus::Unchecked:
      return "unchecked";
    case FixStatus::Valid:
      return "valid";
    case FixStatus::Excluded:
      return "excluded";
    case FixStatus::Failed:
      return "failed";
    case FixStatus::Rejected:
      return "rejected";
  }
  return "?";
}

const char* to_string(FixReason r) {
  switch (r) {
    case FixReason::Ok:
      return "ok";
    case FixReason::NoMeasurements:
      return "no usable measurement";
    case FixReason::NoEphemeris:
      return "too few satellites with a valid ephemeris";
    case FixReason::TooFewSatellites:
      return "too few satellites above the elevation mask";
    case FixReason::SingularGeometry:
      return "singular geometry";
    case FixReason::NoConvergence:
      return "no convergence";
    case FixReason::WeakGeometry:
      return "GDOP above the limit";
    case FixReason::IntegrityFailed:
      return "integrity test failed";
    case FixReason::DuplicateEpoch:
      return "duplicate epoch";
    case FixReason::EpochOutOfOrder:
      return "epoch out of order";
  }
  return "?";
}

double day_of_year(const GpsTime& t) {
  const CivilTime c = t.to_civil();
  const std::int64_t d = days_from_civil(c.year, c.month, c.day) - days_from_civil(c.year, 1, 1);
  return static_cast<double>(d + 1) + (c.hour * 3600.0 + c.minute * 60.0 + c.second) / 86400.0;
}

}  // namespace urbantoll::gnss
