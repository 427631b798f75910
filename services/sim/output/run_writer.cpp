#include "sim/output/run_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "gnss/core/constants.hpp"
#include "tolling/map/geojson.hpp"

namespace urbantoll::sim {

const char* const kTruthCsvHeader = "vehicle,week,tow,x,y,z,lat,lon,h,segment,lateral\n";
const char* const kLabelsCsvHeader = "vehicle,week,tow,sys,prn,class,reflections,extra_m\n";
const char* const kRouteCsvHeader =
    "vehicle,segment,from_along_m,to_along_m,start_week,start_tow,end_week,end_tow\n";

void append_truth_row(std::string& out, const std::string& vehicle, const VehicleTruth& t,
                      const map::CityMap& map) {
  char buf[320];
  const std::string& seg = t.segment < map.segments.size() ? map.segments[t.segment].id : std::string();
  std::snprintf(buf, sizeof buf, "%s,%d,%.7f,%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,%s,%.3f\n", vehicle.c_str(),
                t.epoch_time.week(), t.epoch_time.tow_s(), t.position_m.x(), t.position_m.y(),
                t.position_m.z(), t.geodetic.lat_rad * gnss::kRadToDeg, t.geodetic.lon_rad * gnss::kRadToDeg,
                t.geodetic.height_m, seg.c_str(), t.lateral_m);
  out += buf;
}

void append_route_rows(std::string& out, const std::string& vehicle, const std::vector<DrivenPiece>& pieces,
                       const map::CityMap& map, const gnss::GpsTime& start) {
  char buf[320];
  for (const DrivenPiece& p : pieces) {
    const std::string& seg = p.segment < map.segments.size() ? map.segments[p.segment].id : std::string();
    const gnss::GpsTime t0 = start + p.start_s, t1 = start + p.end_s;
    std::snprintf(buf, sizeof buf, "%s,%s,%.3f,%.3f,%d,%.7f,%d,%.7f\n", vehicle.c_str(), seg.c_str(),
                  p.from_m, p.to_m, t0.week(), t0.tow_s(), t1.week(), t1.tow_s());
    out += buf;
  }
}

void append_label_rows(std::string& out, const std::string& vehicle, const VehicleEpoch& e) {
  char buf[160];
  for (const SatLabel& l : e.labels) {
    std::snprintf(buf, sizeof buf, "%s,%d,%.7f,%c,%d,%s,%d,%.3f\n", vehicle.c_str(),
                  e.truth.epoch_time.week(), e.truth.epoch_time.tow_s(), gnss::system_letter(l.sat.system),
                  static_cast<int>(l.sat.prn), signal_class_name(l.cls), l.reflections, l.extra_m);
    out += buf;
  }
}

RunWriter::RunWriter(RunWriterOptions options, const map::CityMap& map,
                     const std::vector<std::string>& vehicle_ids)
    : options_(std::move(options)), map_(&map), ids_(vehicle_ids) {
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec || !std::filesystem::is_directory(options_.dir))
    throw std::runtime_error("cannot create output directory " + options_.dir.string() +
                             (ec ? ": " + ec.message() : std::string()));
  const Eigen::Vector3d approx = gnss::geodetic_to_ecef(map.origin);
  for (const std::string& id : ids_) {
    gnss::RinexObsWriterHeader h;
    h.program = options_.program;
    h.run_by = "urbantoll";
    h.marker_name = id;
    h.systems = options_.systems;
    h.interval_s = options_.interval_s;
    h.leap_seconds = options_.leap_seconds;
    h.glonass_slot_frequency = options_.glonass_slot_frequency;
    h.approx_position_m = approx;
    h.comments = options_.comments;
    rinex_.emplace_back(std::move(h));
    obs_files_.push_back(File{options_.dir / (id + ".obs"), {}, false});
    vehicle_truth_.push_back(File{options_.dir / (id + ".truth.csv"), kTruthCsvHeader, false});
    vehicle_route_.push_back(File{options_.dir / (id + ".route.csv"), kRouteCsvHeader, false});
  }
  truth_ = File{options_.dir / "truth.csv", kTruthCsvHeader, false};
  route_ = File{options_.dir / "route.csv", kRouteCsvHeader, false};
  labels_ = File{options_.dir / "labels.csv", kLabelsCsvHeader, false};
}

RunWriter::~RunWriter() = default;

void RunWriter::append(File& f, bool force) {
  // About 64 MiB of buffers in all, 16 KiB to 1 MiB per file.
  const std::size_t flush_bytes = std::clamp<std::size_t>((std::size_t{64} << 20) / (2 * ids_.size() + 2),
                                                          std::size_t{16} << 10, std::size_t{1} << 20);
  if (!force && f.buffer.size() < flush_bytes) return;
  std::ofstream out(f.path,
                    f.created ? std::ios::binary | std::ios::app : std::ios::binary | std::ios::trunc);
  out.write(f.buffer.data(), static_cast<std::streamsize>(f.buffer.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + f.path.string());
  f.created = true;
  f.buffer.clear();
}

void RunWriter::write(const std::vector<VehicleEpoch>& epochs) {
  if (finished_) throw std::logic_error("RunWriter: write after finish");
  for (const VehicleEpoch& e : epochs) {
    const std::size_t v = e.truth.vehicle;
    if (v >= ids_.size()) throw std::invalid_argument("RunWriter: unknown vehicle index");
    rinex_[v].write(e.obs);
    obs_files_[v].buffer += rinex_[v].take();
    append_truth_row(truth_.buffer, ids_[v], e.truth, *map_);
    append_truth_row(vehicle_truth_[v].buffer, ids_[v], e.truth, *map_);
    append_label_rows(labels_.buffer, ids_[v], e);
    observations_ += e.labels.size();
    for (const SatLabel& l : e.labels) ++counts_[static_cast<int>(l.cls)];
    append(obs_files_[v], false);
    append(vehicle_truth_[v], false);
  }
  append(truth_, false);
  append(labels_, false);
}

void RunWriter::write_route(std::size_t vehicle, const std::vector<DrivenPiece>& pieces,
                            const gnss::GpsTime& start) {
  if (finished_) throw std::logic_error("RunWriter: write_route after finish");
  if (vehicle >= ids_.size()) throw std::invalid_argument("RunWriter: unknown vehicle index");
  routes_ = true;
  std::string rows;  // the same lines in the fleet's file and the vehicle's: formatted once
  append_route_rows(rows, ids_[vehicle], pieces, *map_, start);
  route_.buffer += rows;
  vehicle_route_[vehicle].buffer += rows;
  append(route_, false);
  append(vehicle_route_[vehicle], false);
}

void RunWriter::finish() {
  if (finished_) return;
  for (std::size_t v = 0; v < ids_.size(); ++v) {
    rinex_[v].finish();
    obs_files_[v].buffer += rinex_[v].take();
    append(obs_files_[v], true);
    append(vehicle_truth_[v], true);
    if (routes_) append(vehicle_route_[v], true);
  }
  append(truth_, true);
  if (routes_) append(route_, true);
  append(labels_, true);
  map::write_roads_geojson(*map_, (options_.dir / "roads.geojson").string());
  map::write_buildings_geojson(*map_, (options_.dir / "buildings.geojson").string());
  if (options_.sections)
    trench::write_sections_geojson(*options_.sections, (options_.dir / "sections.geojson").string());
  finished_ = true;
}

}  // namespace urbantoll::sim
