// The tariff file: JSON read strictly (unknown keys, wrong types, bad times, bad currency,
// overlapping bands are errors located by JSON pointer). Schema in docs/tolling.md.
#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <nlohmann/json.hpp>

#include "tariff_rules.hpp"
#include "tolling/tariff/tariff.hpp"

namespace urbantoll::tariff::detail {

namespace {

using nlohmann::json;

/// ISO 4217 codes this build knows, with their minor unit exponents (a subset: Europe and
/// the main world currencies; add a code here to price in it).
constexpr std::pair<const char*, int> kCurrencies[] = {
    {"GBP", 2}, {"EUR", 2}, {"USD", 2}, {"CHF", 2}, {"SEK", 2}, {"NOK", 2}, {"DKK", 2}, {"PLN", 2},
    {"CZK", 2}, {"HUF", 2}, {"RON", 2}, {"BGN", 2}, {"ISK", 0}, {"JPY", 0}, {"KRW", 0}, {"SGD", 2},
    {"HKD", 2}, {"CNY", 2}, {"CAD", 2}, {"AUD", 2}, {"NZD", 2}, {"INR", 2}, {"BRL", 2}, {"MXN", 2},
    {"ZAR", 2}, {"TRY", 2}, {"AED", 2}, {"KWD", 3}, {"BHD", 3}, {"OMR", 3}, {"TND", 3}, {"JOD", 3}};

std::string token(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  TariffRules read(const std::string& text) {
    json root;
    try {
      root = json::parse(text);
    } catch (const json::parse_error& e) {
      const std::size_t before = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
      const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(before), '\n');
      const std::size_t nl = before == 0 ? std::string::npos : text.rfind('\n', before - 1);
      const std::size_t column = nl == std::string::npos ? before + 1 : before - nl;
      throw TariffError(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                        ": not JSON: " + e.what());
    }
    object(root, "",
           {"currency", "minor_unit_exponent", "time", "holidays", "default_vehicle_class", "vehicle_classes",
            "zones", "exempt_roads", "description"});
    currency(root);
    clock(required(root, "", "time"), "/time");
    if (const auto it = root.find("holidays"); it != root.end()) holidays(*it, "/holidays");
    vehicle_classes(required(root, "", "vehicle_classes"), "/vehicle_classes");
    r_.default_vehicle_class = string(required(root, "", "default_vehicle_class"), "/default_vehicle_class");
    if (!r_.vehicle_exempt.contains(r_.default_vehicle_class)) {
      fail("/default_vehicle_class", "'" + r_.default_vehicle_class + "' is not in vehicle_classes");
    }
    const json& zones = required(root, "", "zones");
    object(zones, "/zones", {});
    for (const auto& [id, z] : zones.items()) zone(z, "/zones/" + token(id), r_.zones[id]);
    if (const auto it = root.find("exempt_roads"); it != root.end()) exempt_roads(*it, "/exempt_roads");
    if (const auto it = root.find("description"); it != root.end()) (void)string(*it, "/description");
    return std::move(r_);
  }

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw TariffError(source_ + ": " + (pointer.empty() ? "/" : pointer) + ": " + what);
  }

  /// Checks that `j` is an object whose keys are all in `allowed` (empty list: any key).
  void object(const json& j, const std::string& pointer, std::initializer_list<const char*> allowed) const {
    if (!j.is_object()) fail(pointer, "not an object");
    if (allowed.size() == 0) return;
    for (const auto& [key, v] : j.items()) {
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        fail(pointer + "/" + token(key), "unknown key");
      }
    }
  }

  const json& required(const json& j, const std::string& pointer, const char* key) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(pointer + "/" + key, "missing");
    return *it;
  }

  std::string string(const json& j, const std::string& pointer) const {
    if (!j.is_string()) fail(pointer, "not a string");
    return j.get<std::string>();
  }

  std::int64_t minor(const json& j, const std::string& pointer) const {
    if (!j.is_number_integer()) fail(pointer, "not an integer (money is in integer minor units)");
    const auto v = j.get<std::int64_t>();
    if (v < 0) fail(pointer, "negative amount " + std::to_string(v));
    return v;
  }

  void currency(const json& root) {
    r_.currency = string(required(root, "", "currency"), "/currency");
    const auto* known = std::find_if(std::begin(kCurrencies), std::end(kCurrencies),
                                     [&](const auto& c) { return r_.currency == c.first; });
    if (known == std::end(kCurrencies))
      fail("/currency", "'" + r_.currency + "' is not an ISO 4217 code known here");
    r_.minor_unit_exponent = known->second;
    if (const auto it = root.find("minor_unit_exponent"); it != root.end()) {
      if (!it->is_number_integer() || it->get<int>() != known->second) {
        fail("/minor_unit_exponent", "must be " + std::to_string(known->second) + " for " + r_.currency);
      }
    }
  }

  void clock(const json& j, const std::string& pointer) {
    object(j, pointer, {"utc_offset_min", "dst"});
    const json& offset = required(j, pointer, "utc_offset_min");
    if (!offset.is_number_integer() || std::abs(offset.get<std::int64_t>()) > 14 * 60) {
      fail(pointer + "/utc_offset_min", "not an integer in [-840, 840]");
    }
    r_.clock.utc_offset_min = offset.get<int>();
    const std::string dst = string(required(j, pointer, "dst"), pointer + "/dst");
    if (dst == "eu")
      r_.clock.dst = DstRule::Eu;
    else if (dst == "none")
      r_.clock.dst = DstRule::None;
    else
      fail(pointer + "/dst", "'" + dst + "' is not \"eu\" or \"none\"");
  }

  void holidays(const json& j, const std::string& pointer) {
    if (!j.is_array()) fail(pointer, "not an array of dates");
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string at = pointer + "/" + std::to_string(i);
      std::int64_t day = 0;
      if (!parse_date(string(j[i], at), &day))
        fail(at, "'" + j[i].get<std::string>() + "' is not a date YYYY-MM-DD");
      r_.holidays.insert(day);
    }
  }

  void vehicle_classes(const json& j, const std::string& pointer) {
    object(j, pointer, {});
    if (j.empty()) fail(pointer, "no vehicle class");
    for (const auto& [name, c] : j.items()) {
      const std::string at = pointer + "/" + token(name);
      object(c, at, {"exempt", "description"});
      bool exempt = false;
      if (const auto it = c.find("exempt"); it != c.end()) {
        if (!it->is_boolean()) fail(at + "/exempt", "not a boolean");
        exempt = it->get<bool>();
      }
      r_.vehicle_exempt[name] = exempt;
    }
  }

  void zone(const json& j, const std::string& pointer, ZoneRules& out) const {
    object(j, pointer, {"name", "classes"});
    const json& classes = required(j, pointer, "classes");
    object(classes, pointer + "/classes", {});
    for (const auto& [name, c] : classes.items()) {
      const std::string at = pointer + "/classes/" + token(name);
      if (name != "*" && !r_.vehicle_exempt.contains(name))
        fail(at, "'" + name + "' is not in vehicle_classes");
      out.classes[name] = class_rules(c, at);
    }
  }

  ClassRules class_rules(const json& j, const std::string& pointer) const {
    object(j, pointer, {"bands", "entry_fee_minor", "daily_cap_minor"});
    ClassRules rules;
    if (const auto it = j.find("entry_fee_minor"); it != j.end())
      rules.entry_fee_minor = minor(*it, pointer + "/entry_fee_minor");
    if (const auto it = j.find("daily_cap_minor"); it != j.end())
      rules.daily_cap_minor = minor(*it, pointer + "/daily_cap_minor");
    const json& bands = required(j, pointer, "bands");
    if (!bands.is_array()) fail(pointer + "/bands", "not an array");
    for (std::size_t i = 0; i < bands.size(); ++i) {
      const std::string at = pointer + "/bands/" + std::to_string(i);
      Band b = band(bands[i], at);
      for (const Band& other : rules.bands) {
        for (int d = 0; d < kDayTypes; ++d) {
          if (b.days[d] && other.days[d] && b.from_ns < other.to_ns && other.from_ns < b.to_ns) {
            fail(at, "band '" + b.id + "' overlaps band '" + other.id + "' on " + kDayNames[d]);
          }
        }
      }
      rules.bands.push_back(std::move(b));
    }
    return rules;
  }

  Band band(const json& j, const std::string& pointer) const {
    object(j, pointer, {"id", "days", "from", "to", "minor_per_km"});
    Band b;
    b.id = string(required(j, pointer, "id"), pointer + "/id");
    const json& days = required(j, pointer, "days");
    if (!days.is_array() || days.empty()) fail(pointer + "/days", "not a non-empty array of day types");
    for (std::size_t i = 0; i < days.size(); ++i) {
      const std::string at = pointer + "/days/" + std::to_string(i);
      const std::string name = string(days[i], at);
      const auto* d = std::find(std::begin(kDayNames), std::end(kDayNames), name);
      if (d == std::end(kDayNames)) fail(at, "'" + name + "' is not weekday, saturday, sunday or holiday");
      b.days[static_cast<std::size_t>(d - std::begin(kDayNames))] = true;
    }
    b.from_ns = time_of_day(required(j, pointer, "from"), pointer + "/from");
    b.to_ns = time_of_day(required(j, pointer, "to"), pointer + "/to");
    if (b.from_ns >= b.to_ns)
      fail(pointer + "/to", "not after 'from' (split a band that crosses midnight in two)");
    b.minor_per_km = minor(required(j, pointer, "minor_per_km"), pointer + "/minor_per_km");
    return b;
  }

  /// "HH:MM" in 00:00 .. 24:00 -> ns since local midnight.
  std::int64_t time_of_day(const json& j, const std::string& pointer) const {
    const std::string t = string(j, pointer);
    const bool shape = t.size() == 5 && t[2] == ':' && std::isdigit(static_cast<unsigned char>(t[0])) &&
                       std::isdigit(static_cast<unsigned char>(t[1])) &&
                       std::isdigit(static_cast<unsigned char>(t[3])) &&
                       std::isdigit(static_cast<unsigned char>(t[4]));
    const int h = shape ? (t[0] - '0') * 10 + (t[1] - '0') : -1;
    const int m = shape ? (t[3] - '0') * 10 + (t[4] - '0') : -1;
    if (!shape || h > 24 || m > 59 || (h == 24 && m != 0))
      fail(pointer, "'" + t + "' is not a time HH:MM in 00:00..24:00");
    return (h * 60 + m) * kNsPerMin;
  }

  void exempt_roads(const json& j, const std::string& pointer) {
    object(j, pointer, {"segment_ids", "highway", "names"});
    const std::pair<const char*, std::set<std::string, std::less<>>*> lists[] = {
        {"segment_ids", &r_.exempt_segment_ids},
        {"highway", &r_.exempt_highways},
        {"names", &r_.exempt_names}};
    for (const auto& [key, set] : lists) {
      const auto it = j.find(key);
      if (it == j.end()) continue;
      const std::string at = pointer + "/" + key;
      if (!it->is_array()) fail(at, "not an array of strings");
      for (std::size_t i = 0; i < it->size(); ++i)
        set->insert(string((*it)[i], at + "/" + std::to_string(i)));
    }
  }

  static constexpr const char* kDayNames[kDayTypes] = {"weekday", "saturday", "sunday", "holiday"};
  std::string source_;
  TariffRules r_;
};

}  // namespace

TariffRules read_tariff(const std::string& json_text, const std::string& source_name) {
  return Reader(source_name).read(json_text);
}

}  // namespace urbantoll::tariff::detail
