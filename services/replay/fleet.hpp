// The replayed fleet: every source file read into memory once, vehicles mapped onto sources
// (round-robin clones with distinct ids), and a time-ordered merge of all vehicles' epochs.
#pragma once

#include <cstddef>
#include <queue>
#include <string>
#include <vector>

#include "gnss/obs/observation.hpp"

namespace urbantoll::replay {

struct Source {
  std::string path;
  std::vector<gnss::ObsEpoch> epochs;
};

struct SourcePath {
  std::string path;
  bool from_directory = false;  // found in a directory: skipped if it holds no epochs
};

/// Observation files named by `args` (files, or directories whose observation files are taken in
/// name order). format: "rinex" or "smartloc".
std::vector<SourcePath> expand_sources(const std::vector<std::string>& args, const std::string& format);

/// Reads every epoch of every file (throws gnss::ParseError on malformed input). A file named
/// explicitly must parse and hold epochs; one found in a directory that does not (a licence or
/// ground-truth file next to the input) is skipped with a note on stderr.
std::vector<Source> load_sources(const std::vector<SourcePath>& paths, const std::string& format);

/// Time of an epoch on one scale for ordering and pacing: GPS seconds, or the data-set stamp.
double epoch_time_s(const gnss::ObsEpoch& e);
/// Median spacing of consecutive epochs over all sources (1 s when there are fewer than two).
double median_epoch_interval_s(const std::vector<Source>& sources);

struct Vehicle {
  std::string id;
  std::size_t source = 0;
  unsigned long long next_sequence = 1;  // sequence numbers per vehicle start at 1
};

/// `count` vehicles (0 = one per source) named `<prefix>-0001`..., cloned round-robin.
std::vector<Vehicle> make_vehicles(std::size_t sources, std::size_t count, const std::string& prefix);

/// Yields (vehicle, epoch index) pairs in epoch-time order, vehicles interleaved; ties go to the
/// lower vehicle index.
class EpochMerge {
 public:
  EpochMerge(const std::vector<Source>& sources, const std::vector<Vehicle>& vehicles);
  struct Item {
    double time_s;
    std::size_t vehicle;
    std::size_t epoch;
  };
  bool next(Item& out);
  std::size_t total() const { return total_; }

 private:
  struct Later {
    bool operator()(const Item& a, const Item& b) const {
      return a.time_s != b.time_s ? a.time_s > b.time_s : a.vehicle > b.vehicle;
    }
  };
  const std::vector<Source>& sources_;
  const std::vector<Vehicle>& vehicles_;
  std::priority_queue<Item, std::vector<Item>, Later> queue_;
  std::size_t total_ = 0;
};

}  // namespace urbantoll::replay
