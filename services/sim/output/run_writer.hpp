// Files of one simulator run: <vehicle>.obs (RINEX 3.03), truth.csv and <vehicle>.truth.csv,
// route.csv and <vehicle>.route.csv, labels.csv, roads/buildings GeoJSON (and a scene's true street
// sections), written from the Simulator's epochs (nothing simulated here).
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gnss/rinex/obs_writer.hpp"
#include "sim/simulator/simulator.hpp"
#include "tolling/map/city_map.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::sim {

struct RunWriterOptions {
  std::filesystem::path dir;
  std::string program = "urbantoll sim";
  std::string systems = "G";  // RINEX system letters declared in the observation files
  std::map<int, int> glonass_slot_frequency;
  double interval_s = 1.0;
  int leap_seconds = -1;
  std::vector<std::string> comments;           // RINEX header comments (scene, seed, ...)
  std::optional<trench::SectionSet> sections;  // written to sections.geojson (a scene's true sections)
};

/// Buffers every file in memory and appends to disk in large blocks (thousands of vehicles do
/// not need thousands of open files). The bytes depend only on the epochs given.
class RunWriter {
 public:
  /// Creates dir (and parents); throws std::runtime_error when it cannot.
  RunWriter(RunWriterOptions options, const map::CityMap& map, const std::vector<std::string>& vehicle_ids);
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  /// One epoch of every vehicle (as produced by Simulator::next).
  void write(const std::vector<VehicleEpoch>& epochs);
  /// The road vehicle v drove (Simulator::driven after the last epoch; piece times in seconds since
  /// start), for route.csv and <vehicle>.route.csv. Once per vehicle, before finish; the route
  /// files are written when it was called for at least one vehicle.
  void write_route(std::size_t vehicle, const std::vector<DrivenPiece>& pieces, const gnss::GpsTime& start);
  /// Writes what is buffered, the route files, the headers of empty observation files, the map GeoJSON and
  /// the sections GeoJSON when options.sections holds a set.
  void finish();

  /// Counts for the summary line.
  std::size_t observations() const { return observations_; }
  std::size_t los() const { return counts_[0]; }
  std::size_t multipath() const { return counts_[1]; }
  std::size_t nlos() const { return counts_[2]; }

 private:
  struct File {
    std::filesystem::path path;
    std::string buffer;
    bool created = false;
  };
  void append(File& f, bool force);

  RunWriterOptions options_;
  const map::CityMap* map_;
  std::vector<std::string> ids_;
  std::vector<gnss::RinexObsWriter> rinex_;
  std::vector<File> obs_files_;
  std::vector<File> vehicle_truth_;
  std::vector<File> vehicle_route_;
  File truth_, labels_, route_;
  bool routes_ = false;
  std::size_t observations_ = 0;
  std::size_t counts_[3] = {0, 0, 0};
  bool finished_ = false;
};

/// CSV rows, shared by the writer and its tests. Header lines end with '\n'.
extern const char* const kTruthCsvHeader;   // vehicle,week,tow,x,y,z,lat,lon,h,segment,lateral
extern const char* const kLabelsCsvHeader;  // vehicle,week,tow,sys,prn,class,reflections,extra_m
// vehicle,segment,from_along_m,to_along_m,start_week,start_tow,end_week,end_tow
extern const char* const kRouteCsvHeader;
void append_truth_row(std::string& out, const std::string& vehicle, const VehicleTruth& t,
                      const map::CityMap& map);
void append_route_rows(std::string& out, const std::string& vehicle, const std::vector<DrivenPiece>& pieces,
                       const map::CityMap& map, const gnss::GpsTime& start);
void append_label_rows(std::string& out, const std::string& vehicle, const VehicleEpoch& e);

}  // namespace urbantoll::sim
