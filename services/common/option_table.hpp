// Options described once: each has a key (the flag without "--", and the JSON key, which also
// takes '_' for '-'), a help text, and how it reaches its field; flags and JSON both come from it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace urbantoll::service {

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
  o.read_json = [access](const nlohmann::json& j, Config& c) { access(c) = j.get<T>(); };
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
