// The Urban Trench's sections as `solve` and `serve` load them: the GeoJSON file read and indexed
// (libtolling), ready to hand the positioning pipeline as its StreetSectionSource.
#pragma once

#include <memory>
#include <string>

#include "tolling/trench/section_index.hpp"

namespace urbantoll::service {

/// Reads and indexes a sections file; throws std::runtime_error naming the file and the feature
/// at fault. `summary` (optional) receives a one-line description (sections, guessed heights).
std::unique_ptr<trench::SectionIndex> load_trench_sections(const std::string& path,
                                                           std::string* summary = nullptr);

}  // namespace urbantoll::service
