// The four evidence thresholds of a fix.
#include "tolling/charging/fix_evidence.hpp"

#include <cmath>

namespace urbantoll::charging {

const char* criterion_name(Criterion c) {
  switch (c) {
    case kHpl:
      return "hpl";
    case kMargin:
      return "road_margin";
    case kNsat:
      return "nsat";
    case kTrenchLos:
      return "trench_los";
  }
  return "unknown";
}

FixEvidence assess(const ChargeFix& fix, const ChargingOptions& options) {
  FixEvidence e;
  const bool hpl_known = fix.hpl_m > 0.0 && std::isfinite(fix.hpl_m);
  if (!hpl_known || fix.hpl_m > options.max_hpl_m) e.failed |= kHpl;
  if (options.min_road_margin > 0.0 && !(fix.road_margin >= options.min_road_margin)) e.failed |= kMargin;
  if (fix.nsat < options.min_nsat) e.failed |= kNsat;
  if (options.min_trench_los > 0 && fix.trench_los >= 0 && fix.trench_los < options.min_trench_los)
    e.failed |= kTrenchLos;
  return e;
}

double position_uncertainty_m(const ChargeFix& fix, const ChargingOptions& options) {
  const bool known = fix.hpl_m > 0.0 && std::isfinite(fix.hpl_m);
  return known ? fix.hpl_m : options.unknown_uncertainty_m;
}

}  // namespace urbantoll::charging
