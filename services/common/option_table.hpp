// Options described once: each has a key (the flag without "--", and the JSON key, which also
// takes '_' for '-'), a help text, and how it reaches its field; flags and JSON both come from it.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace urbantoll::service {

/// A JSON value as a T, refusing what T cannot hold exactly: a fraction or a number out of range
/// for an integer field (nlohmann's get<T>() would cast: -1 became 2^64-1 queued epochs).
template <class T>
T json_value(const nlohmann::json& j) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (!j.is_number_integer()) throw std::runtime_error("must be a whole number, not " + j.dump());
    bool in_range = false;
    if (j.is_number_unsigned()) {
      in_range = j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    } else if constexpr (std::is_signed_v<T>) {
      const auto v = j.get<std::int64_t>();
      in_range = v >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                 v <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
    }
    if (!in_range) throw std::runtime_error(j.dump() + " is out of range");
  }
  return j.get<T>();
}

template <class Config>
struct Option {
  std::string key;
  std::string help;
  std::function<CLI::Option*(CLI::App&, Config&)> add_flag;  // binds the flag to that config's field
  std::function<void(const nlohmann::json&, Config&)> read_json;
  std::function<void(const Config& from, Config& to)> copy;
};

/// An option of field `access(config)` (a T&), read from JSON as a T.
template <class Config, class T, class Access>
Option<Config> option(std::string key, std::string help, Access access) {
  Option<Config> o;
  o.key = std::move(key);
  o.help = std::move(help);
  o.add_flag = [key = o.key, help = o.help, access](CLI::App& app, Config& c) {
    return app.add_option("--" + key, access(c), help)->capture_default_str();
  };
  o.read_json = [key = o.key, access](const nlohmann::json& j, Config& c) {
    try {
      access(c) = json_value<T>(j);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("\"" + key + "\" " + e.what());
    }
  };
  o.copy = [access](const Config& from, Config& to) { access(to) = access(const_cast<Config&>(from)); };
  return o;
}

/// The option whose key is `key` or its '_' spelling; nullptr when none.
template <class Config>
const Option<Config>* find_option(const std::vector<Option<Config>>& table, std::string key) {
  for (char& ch : key)
    if (ch == '_') ch = '-';
  for (const auto& o : table)
    if (o.key == key) return &o;
  return nullptr;
}

/// Flags of a table registered on `app`, bound to `flags`; apply() copies the given ones onto a
/// config (after a JSON file was read into it: flags override the file).
template <class Config>
class BoundFlags {
 public:
  BoundFlags(const std::vector<Option<Config>>& table, CLI::App& app, Config& flags) : flags_(flags) {
    for (const auto& o : table) bound_.emplace_back(&o, o.add_flag(app, flags));
  }
  void apply(Config& cfg) const {
    for (const auto& [o, flag] : bound_)
      if (flag->count()) o->copy(flags_, cfg);
  }

 private:
  Config& flags_;
  std::vector<std::pair<const Option<Config>*, CLI::Option*>> bound_;
};

}  // namespace urbantoll::service
