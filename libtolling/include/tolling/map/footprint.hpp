// Footprint cleaning with GEOS: validity check, make-valid repair, degenerate removal and
// counter-clockwise orientation of building outlines given in local east/north metres.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace urbantoll::map {

enum class FootprintStatus { Ok, Repaired, Degenerate, Invalid };

struct CleanedFootprint {
  FootprintStatus status = FootprintStatus::Ok;
  /// Valid polygons (outer rings only, counter-clockwise, not closed). A repair may split one
  /// outline into several polygons; empty when status is degenerate or invalid.
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  std::string reason;  // GEOS's validity reason when the input was invalid
};

/// Owns one GEOS context (reentrant API); not thread-safe, use one per thread.
class FootprintCleaner {
 public:
  explicit FootprintCleaner(double min_area_m2 = 1.0);
  ~FootprintCleaner();
  FootprintCleaner(const FootprintCleaner&) = delete;
  FootprintCleaner& operator=(const FootprintCleaner&) = delete;
  FootprintCleaner(FootprintCleaner&&) noexcept;
  FootprintCleaner& operator=(FootprintCleaner&&) noexcept;

  /// ring: the outline, closed or not, either orientation.
  CleanedFootprint clean(const std::vector<Eigen::Vector2d>& ring) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Signed area (m^2) of a ring, positive when counter-clockwise (shoelace; closed or not).
double signed_area_m2(const std::vector<Eigen::Vector2d>& ring);

}  // namespace urbantoll::map
