#include "replay/fleet.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "common/dds_convert.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "gnss/smartloc/smartloc_reader.hpp"

namespace urbantoll::replay {

namespace fs = std::filesystem;

namespace {

bool is_observation_file(const fs::path& p, const std::string& format) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (format == "smartloc") return ext == ".txt";
  // RINEX: .obs, .rnx, or the RINEX 2 short name's yy + 'o' (.19o).
  return ext == ".obs" || ext == ".rnx" ||
         (ext.size() == 4 && ext[3] == 'o' && std::isdigit(ext[1]) && std::isdigit(ext[2]));
}

}  // namespace

std::vector<SourcePath> expand_sources(const std::vector<std::string>& args, const std::string& format) {
  std::vector<SourcePath> out;
  for (const auto& a : args) {
    const fs::path p(a);
    if (fs::is_directory(p)) {
      std::vector<std::string> in_dir;
      for (const auto& entry : fs::directory_iterator(p))
        if (entry.is_regular_file() && is_observation_file(entry.path(), format))
          in_dir.push_back(entry.path().string());
      if (in_dir.empty()) throw std::invalid_argument("no " + format + " observation files in " + a);
      std::sort(in_dir.begin(), in_dir.end());
      for (auto& f : in_dir) out.push_back(SourcePath{std::move(f), true});
    } else if (fs::is_regular_file(p)) {
      out.push_back(SourcePath{a, false});
    } else {
      throw std::invalid_argument("--source " + a + ": no such file or directory");
    }
  }
  return out;
}

std::vector<Source> load_sources(const std::vector<SourcePath>& paths, const std::string& format) {
  std::vector<Source> sources;
  for (const auto& [path, from_directory] : paths) {
    Source s;
    s.path = path;
    gnss::ObsEpoch epoch;
    try {
      if (format == "smartloc") {
        gnss::SmartLocReader reader(path);
        while (reader.next(epoch)) s.epochs.push_back(epoch);
      } else {
        gnss::RinexObsReader reader(path);
        while (reader.next(epoch)) s.epochs.push_back(epoch);
      }
    } catch (const std::exception& e) {
      if (!from_directory) throw;
      // A directory may hold other text files (licence, ground truth): not a vehicle.
      std::fprintf(stderr, "replay: skipping %s (%s)\n", path.c_str(), e.what());
      continue;
    }
    if (s.epochs.empty()) {
      if (!from_directory) throw std::invalid_argument(path + ": no observation epochs");
      std::fprintf(stderr, "replay: skipping %s (no observation epochs)\n", path.c_str());
      continue;
    }
    sources.push_back(std::move(s));
  }
  if (sources.empty()) throw std::invalid_argument("no observation epochs in any source");
  return sources;
}

double epoch_time_s(const gnss::ObsEpoch& e) {
  return e.gps_time_valid ? service::gps_seconds(e.time) : e.stamp_s;
}

double median_epoch_interval_s(const std::vector<Source>& sources) {
  std::vector<double> d;
  for (const auto& s : sources)
    for (std::size_t i = 1; i < s.epochs.size(); ++i) {
      const double dt = epoch_time_s(s.epochs[i]) - epoch_time_s(s.epochs[i - 1]);
      if (dt > 0.0 && std::isfinite(dt)) d.push_back(dt);
    }
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::vector<Vehicle> make_vehicles(std::size_t sources, std::size_t count, const std::string& prefix) {
  if (sources == 0) throw std::invalid_argument("no sources to replay");
  if (count == 0) count = sources;
  std::vector<Vehicle> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    char number[32];
    std::snprintf(number, sizeof number, "-%04zu", i + 1);
    Vehicle v;
    v.id = prefix + number;
    if (!service::valid_vehicle_id(v.id))
      throw std::invalid_argument("vehicle id '" + v.id + "' is invalid (at most 32 of [A-Za-z0-9._:-])");
    v.source = i % sources;
    out.push_back(std::move(v));
  }
  return out;
}

EpochMerge::EpochMerge(const std::vector<Source>& sources, const std::vector<Vehicle>& vehicles)
    : sources_(sources), vehicles_(vehicles) {
  for (std::size_t v = 0; v < vehicles.size(); ++v) {
    const auto& epochs = sources[vehicles[v].source].epochs;
    total_ += epochs.size();
    if (!epochs.empty()) queue_.push(Item{epoch_time_s(epochs.front()), v, 0});
  }
}

bool EpochMerge::next(Item& out) {
  if (queue_.empty()) return false;
  out = queue_.top();
  queue_.pop();
  const auto& epochs = sources_[vehicles_[out.vehicle].source].epochs;
  if (out.epoch + 1 < epochs.size())
    queue_.push(Item{epoch_time_s(epochs[out.epoch + 1]), out.vehicle, out.epoch + 1});
  return true;
}

}  // namespace urbantoll::replay
