#include "audit/charge_detail.hpp"

#include <cmath>

namespace urbantoll::audit {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& pointer, const std::string& what) {
  throw DetailError("detail_json " + (pointer.empty() ? std::string("/") : pointer) + ": " + what);
}

const json& member(const json& object, const char* name, const std::string& at) {
  const auto it = object.find(name);
  if (it == object.end()) fail(at + "/" + name, "missing");
  return *it;
}

double number(const json& object, const char* name, const std::string& at) {
  const json& v = member(object, name, at);
  if (!v.is_number()) fail(at + "/" + name, "not a number");
  return v.get<double>();
}

std::int64_t integer(const json& v, const std::string& at) {
  if (!v.is_number_integer()) fail(at, "not an integer");
  return v.get<std::int64_t>();
}

std::string text(const json& object, const char* name, const std::string& at) {
  const json& v = member(object, name, at);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());  // numeric segment ids
  fail(at + "/" + name, "not a string");
}

const json* array_member(const json& root, const char* name) {
  const auto it = root.find(name);
  if (it == root.end()) return nullptr;
  if (!it->is_array()) fail(std::string("/") + name, "not an array");
  return &*it;
}

void read_path(const json& root, ChargeDetail& d) {
  const json* path = array_member(root, "path");
  if (!path) return;
  for (std::size_t i = 0; i < path->size(); ++i) {
    const std::string at = "/path/" + std::to_string(i);
    const json& p = (*path)[i];
    if (!p.is_object()) fail(at, "not an object");
    d.path.push_back({text(p, "segment", at), number(p, "from_m", at), number(p, "to_m", at)});
  }
}

void read_crossings(const json& root, ChargeDetail& d) {
  const json* crossings = array_member(root, "crossings");
  if (!crossings) return;
  for (std::size_t i = 0; i < crossings->size(); ++i) {
    const std::string at = "/crossings/" + std::to_string(i);
    const json& c = (*crossings)[i];
    if (!c.is_object()) fail(at, "not an object");
    Crossing x{text(c, "kind", at), integer(member(c, "t_ns", at), at + "/t_ns"), number(c, "lat", at),
               number(c, "lon", at)};
    if (x.kind != "enter" && x.kind != "exit") fail(at + "/kind", "neither \"enter\" nor \"exit\"");
    if (std::abs(x.lat_deg) > 90.0 || std::abs(x.lon_deg) > 180.0)
      fail(at, "latitude/longitude out of range");
    d.crossings.push_back(std::move(x));
  }
}

}  // namespace

ChargeDetail parse_charge_detail(const std::string& json_text) {
  ChargeDetail d;
  if (json_text.empty()) return d;
  const json root = json::parse(json_text, nullptr, false);
  if (root.is_discarded()) fail("", "not JSON");
  if (!root.is_object()) fail("", "not an object");
  if (const auto it = root.find("fixes"); it != root.end()) d.fixes = integer(*it, "/fixes");
  read_path(root, d);
  read_crossings(root, d);
  if (const json* gaps = array_member(root, "gaps")) d.gaps = *gaps;
  if (const auto it = root.find("evidence"); it != root.end()) {
    if (!it->is_object()) fail("/evidence", "not an object");
    for (const auto& [name, count] : it->items())
      d.evidence_counts[name] = integer(count, "/evidence/" + name);
  }
  return d;
}

json to_json(const ChargeDetail& d) {
  json path = json::array(), crossings = json::array();
  for (const auto& p : d.path)
    path.push_back({{"segment", p.segment}, {"from_m", p.from_m}, {"to_m", p.to_m}});
  for (const auto& c : d.crossings)
    crossings.push_back({{"kind", c.kind}, {"t_ns", c.t_ns}, {"lat", c.lat_deg}, {"lon", c.lon_deg}});
  return {{"fixes", d.fixes},
          {"path", path},
          {"crossings", crossings},
          {"gaps", d.gaps},
          {"evidence", d.evidence_counts}};
}

}  // namespace urbantoll::audit
