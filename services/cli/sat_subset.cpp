#include "sat_subset.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"

namespace urbantoll::cli {

SatelliteSubset::SatelliteSubset(const std::string& spec) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  if (colon == std::string::npos || (kind != "along" && kind != "across"))
    throw std::invalid_argument("--sat-subset must be along:N or across:N");
  along_ = kind == "along";
  try {
    count_ = std::stoi(spec.substr(colon + 1));
  } catch (const std::exception&) {
    count_ = 0;
  }
  if (count_ < 1) throw std::invalid_argument("--sat-subset: N must be an integer >= 1");
}

void SatelliteSubset::select(gnss::MeasurementSet& ms) const {
  if (fixes_ < kWarmUpFixes || !have_heading_ || static_cast<int>(ms.size()) <= count_) return;
  const gnss::Geodetic g = gnss::ecef_to_geodetic(last_m_);
  // A satellite lower than this is mostly blocked in a street: Figs. 3-4 use well-placed ones.
  constexpr double kMinElevation_rad = 15.0 * gnss::kDegToRad;
  std::array<std::pair<double, int>, gnss::kMaxSatsPerEpoch> score{};
  int n = 0;
  for (int i = 0; i < static_cast<int>(ms.size()); ++i) {
    const gnss::AzEl ae = gnss::azimuth_elevation(last_m_, g, ms[i].sat_position_m);
    if (ae.elevation_rad < kMinElevation_rad) continue;
    const double beta = ae.azimuth_rad - heading_rad_;
    score[n++] = {along_ ? std::fabs(std::sin(beta)) : std::fabs(std::cos(beta)), i};
  }
  std::sort(score.begin(), score.begin() + n);
  gnss::MeasurementSet kept;
  for (int k = 0; k < std::min(n, count_); ++k) kept.push_back(ms[score[k].second]);
  ms = kept;
}

void SatelliteSubset::observe(const gnss::Fix& fix) {
  if (!fix.has_position()) return;
  ++fixes_;
  if (have_last_) {
    const Eigen::Vector3d d = gnss::ecef_to_enu(fix.position_m, last_m_);
    // Under 1 m between fixes the direction is noise (a stop): keep the last one.
    if (std::hypot(d.x(), d.y()) > 1.0) {
      heading_rad_ = std::atan2(d.x(), d.y());
      have_heading_ = true;
    }
  }
  last_m_ = fix.position_m;
  have_last_ = true;
}

}  // namespace urbantoll::cli
