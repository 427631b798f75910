#include "common/trench_sections.hpp"

#include <stdexcept>

namespace urbantoll::service {

std::unique_ptr<trench::SectionIndex> load_trench_sections(const std::string& path, std::string* summary) {
  trench::SectionReadReport report;
  trench::SectionSet set = trench::read_sections_geojson(path, nullptr, &report);
  if (set.sections.empty()) throw std::runtime_error(path + ": no street section in the file");
  auto index = std::make_unique<trench::SectionIndex>(std::move(set));
  if (summary)
    *summary = path + ": " + std::to_string(report.sections) + " street sections, " +
               std::to_string(report.guessed_height) + " on guessed heights";
  return index;
}

}  // namespace urbantoll::service
