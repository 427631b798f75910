// Names of a charge's evidence and status, as stored and printed (charges.csv, the store, the audit).
#include "tolling/charging/charge_record.hpp"

#include <array>
#include <utility>

namespace urbantoll::charging {
namespace {

constexpr std::array<std::pair<Evidence, const char*>, 4> kEvidenceNames{{
    {Evidence::Good, "good"},
    {Evidence::Degraded, "degraded"},
    {Evidence::Bridged, "bridged"},
    {Evidence::Entry, "entry"},
}};
constexpr std::array<std::pair<ChargeStatus, const char*>, 4> kStatusNames{{
    {ChargeStatus::Charged, "charged"},
    {ChargeStatus::LowerBound, "lower_bound"},
    {ChargeStatus::Held, "held"},
    {ChargeStatus::Capped, "capped"},
}};

template <class Enum, std::size_t N>
const char* name_of(const std::array<std::pair<Enum, const char*>, N>& names, Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "?";
}

template <class Enum, std::size_t N>
bool value_of(const std::array<std::pair<Enum, const char*>, N>& names, const std::string& name, Enum& out) {
  for (const auto& [v, n] : names) {
    if (name == n) {
      out = v;
      return true;
    }
  }
  return false;
}

}  // namespace

const char* to_string(Evidence e) { return name_of(kEvidenceNames, e); }
bool parse_evidence(const std::string& name, Evidence& out) { return value_of(kEvidenceNames, name, out); }
const char* to_string(ChargeStatus s) { return name_of(kStatusNames, s); }
bool parse_charge_status(const std::string& name, ChargeStatus& out) {
  return value_of(kStatusNames, name, out);
}

}  // namespace urbantoll::charging
