// Street sections found by position: an R-tree over the pieces of every section's centre line in the
// set's local frame, answering libgnss's StreetSectionSource (the section at an ECEF position).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gnss/urban_trench/street_section.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::trench {

/// How SectionIndex gives a position its section.
struct SectionIndexOptions {
  /// How far from a section's centre line a position may lie and still get that section [m].
  /// 0 (the default): each section's own W/2 + margin_m. A vehicle is between the facades (at most
  /// W/2 from the centre line) and the position asked about is a prior (the previous fix, a
  /// prediction) that may be off by a few metres across the street; beyond that it is more likely
  /// on another street, a square or a car park than in this trench. > 0: one reach for every
  /// section.
  double max_distance_m = 0.0;
  double margin_m = 5.0;  // added to W/2 when max_distance_m is 0
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

class SectionIndex : public gnss::StreetSectionSource {
 public:
  using Options = SectionIndexOptions;

  /// Copies (or takes) the set. Throws std::invalid_argument for invalid options or a section whose line has
  /// fewer than 2 points, non-finite coordinates, no length or a width that is not > 0. The
  /// sections' model.index is set to their position in the set.
  explicit SectionIndex(const SectionSet& set, const Options& options = {});
  explicit SectionIndex(SectionSet&& set, const Options& options = {});
  ~SectionIndex() override;
  SectionIndex(SectionIndex&&) noexcept;
  SectionIndex& operator=(SectionIndex&&) noexcept;
  SectionIndex(const SectionIndex&) = delete;
  SectionIndex& operator=(const SectionIndex&) = delete;

  /// The section at an ECEF position (its horizontal position in the set's ENU frame; the height
  /// is ignored): of the sections whose centre line lies within reach (Options), the nearest one
  /// whose projection falls inside its extent (not before its start nor past its end); when there
  /// is none, the nearest one whose projection is clamped to an end; else no section. Ties go to
  /// the lower index. along_m is measured along the line from its first point, lateral_m from the
  /// line, positive to the right of from -> to, distance_m = from the position to the line. For a
  /// clamped projection along_m is < 0 (before the start) or > the line's length (past the end) and
  /// lateral_m is taken from the first / last piece extended; outside a bend (nearest to an inner
  /// vertex) along_m is the vertex's and |lateral_m| = distance_m.
  /// Allocates nothing; const calls from many threads at once are safe.
  gnss::SectionMatch section_at(const Eigen::Vector3d& ecef_m) const override;
  /// The same for an east/north position in the set's frame.
  gnss::SectionMatch section_at_en(const Eigen::Vector2d& en_m) const;

  std::size_t size() const;
  /// Throws std::out_of_range for index >= size().
  const SectionRecord& record(std::uint32_t index) const;
  /// The sections of a road segment, in the set's order (empty for an unknown id).
  std::span<const std::uint32_t> sections_for_segment(const std::string& id) const;
  const gnss::Geodetic& origin() const;
  const Options& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::trench
