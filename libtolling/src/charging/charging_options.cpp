// Validation and names of the charging options.
#include "tolling/charging/charging_options.hpp"

#include <cmath>

namespace urbantoll::charging {

namespace {

bool positive(double v) { return v > 0.0 && std::isfinite(v); }
bool non_negative(double v) { return v >= 0.0 && std::isfinite(v); }

}  // namespace

const char* to_string(EvidencePolicy p) {
  switch (p) {
    case EvidencePolicy::Charge:
      return "charge";
    case EvidencePolicy::LowerBound:
      return "lower_bound";
    case EvidencePolicy::Hold:
      return "hold";
  }
  return "charge";
}

bool parse_evidence_policy(const std::string& name, EvidencePolicy& out) {
  for (const EvidencePolicy p : {EvidencePolicy::Charge, EvidencePolicy::LowerBound, EvidencePolicy::Hold}) {
    if (name == to_string(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

const char* to_string(PathMethod m) { return m == PathMethod::FixSteps ? "fix_steps" : "decoded"; }

bool parse_path_method(const std::string& name, PathMethod& out) {
  for (const PathMethod m : {PathMethod::Decoded, PathMethod::FixSteps}) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

std::string ChargingOptions::validate() const {
  if (!positive(trip_silence_s)) return "trip_silence_s must be > 0";
  if (!positive(max_fix_interval_s)) return "max_fix_interval_s must be > 0";
  if (!(bridge_max_s >= max_fix_interval_s) || !std::isfinite(bridge_max_s))
    return "bridge_max_s must be >= max_fix_interval_s";
  if (!(bridge_max_s < trip_silence_s)) return "bridge_max_s must be < trip_silence_s";
  if (!non_negative(bridge_max_m)) return "bridge_max_m must be >= 0";
  if (!positive(max_speed_mps)) return "max_speed_mps must be > 0";
  if (!non_negative(route_slack_m)) return "route_slack_m must be >= 0";
  if (!non_negative(stationary_deadband_m)) return "stationary_deadband_m must be >= 0";
  if (!non_negative(detour_max_hop_m)) return "detour_max_hop_m must be >= 0";
  if (!non_negative(stopped_speed_mps)) return "stopped_speed_mps must be >= 0";
  if (!non_negative(reverse_speed_mps)) return "reverse_speed_mps must be >= 0";
  if (!non_negative(detour_slack_m)) return "detour_slack_m must be >= 0";
  if (!positive(max_hpl_m)) return "max_hpl_m must be > 0";
  if (!std::isfinite(min_road_margin)) return "min_road_margin must be finite";
  if (min_nsat < 0) return "min_nsat must be >= 0";
  if (min_trench_los < 0) return "min_trench_los must be >= 0";
  if (!non_negative(unknown_uncertainty_m)) return "unknown_uncertainty_m must be >= 0";
  if (path_method != PathMethod::Decoded && path_method != PathMethod::FixSteps) return "unknown path_method";
  if (const std::string e = route.validate(); !e.empty()) return e;
  if (!std::isfinite(certain_margin)) return "certain_margin must be finite";
  if (!non_negative(certain_length_m) || !non_negative(certain_length_fraction))
    return "certain_length_m and certain_length_fraction must be >= 0";
  if (!non_negative(doppler_speed_sigma_mps)) return "doppler_speed_sigma_mps must be >= 0";
  return {};
}

bool ChargingOptions::IsValid(std::string* why) const {
  const std::string e = validate();
  if (why != nullptr) *why = e;
  return e.empty();
}

}  // namespace urbantoll::charging
