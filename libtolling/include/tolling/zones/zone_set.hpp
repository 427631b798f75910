// Charging zones: polygons with holes (GeoJSON Polygon / MultiPolygon, the Berlin LEZ ring list),
// loaded in WGS-84 and prepared in a map's local frame to clip a road path to each zone (GEOS).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "tolling/map/local_frame.hpp"

namespace urbantoll::zones {

/// A malformed zones file: what and where (file, feature index, coordinate path).
class ZoneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One zone: an id, a name, and its area as polygons with holes (degrees, lon/lat order as GeoJSON).
struct Zone {
  std::string id;  // feature property "id" (else "zone" / "name", else "zone-<index>"); see ZoneSet::parse
  std::string name;
  std::string properties_json;  // the first feature's "properties" as JSON text ("{}" when none)
  using Ring = std::vector<Eigen::Vector2d>;  // closed: first == last, lon/lat degrees
  struct Polygon {
    Ring outer;
    std::vector<Ring> holes;
  };
  std::vector<Polygon> polygons;
};

/// A stretch of a polyline inside one zone: arc lengths from the polyline's start [m].
struct ZoneInterval {
  std::uint32_t zone = 0;  // index into ZoneSet::zones()
  double from_m = 0.0;
  double to_m = 0.0;
};

class PlanarZones;

/// How a zones file is read.
struct ZoneLoadOptions {
  /// When set, every feature of the file forms one zone with this id (e.g. "london-ccz").
  std::string zone_id;
  std::string zone_name;  // with zone_id: the zone's name (default: zone_id)
  std::string validate() const;
};

class ZoneSet {
 public:
  /// Reads a zones file (format from its content: GeoJSON FeatureCollection / Feature / geometry,
  /// or the Berlin LEZ list of {latitude, longitude} rings). Throws ZoneError with the location.
  /// Ids: property "id", else "zone", else "name", else the feature's own "id"; features sharing an
  /// id form one zone. A file where no feature has an id is one zone named after the file's stem
  /// (lower case, '_' and ' ' -> '-'); a feature without id in a file with ids is "zone-<feature index>".
  static ZoneSet load(const std::string& path);
  static ZoneSet parse(const std::string& text, const std::string& source_name);
  static ZoneSet load(const std::string& path, const ZoneLoadOptions& options);
  static ZoneSet parse(const std::string& text, const std::string& source_name,
                       const ZoneLoadOptions& options);
  /// Validates (ZoneError): rings closed, >= 4 points, finite, lat/lon in range, GEOS-valid; a
  /// polygon whose outer ring lies inside another polygon of the same zone becomes its hole.
  explicit ZoneSet(std::vector<Zone> zones);

  const std::vector<Zone>& zones() const { return zones_; }
  /// Index of the zone with this id, or -1.
  int find(const std::string& id) const;
  /// The zones projected into `frame` (east/north metres), ready to clip; shareable across threads.
  std::shared_ptr<const PlanarZones> in_frame(const map::LocalFrame& frame) const;

 private:
  std::vector<Zone> zones_;
};

/// Zones in a local east/north frame (GEOS prepared geometries). Thread-safe for const use.
class PlanarZones {
 public:
  virtual ~PlanarZones() = default;
  virtual std::size_t size() const = 0;
  /// Appends to `out` the stretches of the polyline (east/north m, >= 2 points) inside each zone,
  /// ordered by from_m then zone; a stretch on a zone boundary counts as inside. Exact to 1e-6 m.
  virtual void clip(std::span<const Eigen::Vector2d> polyline_en_m, std::vector<ZoneInterval>& out) const = 0;
  /// Whether the point lies inside (or on the boundary of) zone `zone`.
  virtual bool contains(std::uint32_t zone, const Eigen::Vector2d& en_m) const = 0;
  /// The zone's boundary rings in the frame (for reports), outer rings then holes.
  virtual std::vector<std::vector<Eigen::Vector2d>> rings(std::uint32_t zone) const = 0;
};

}  // namespace urbantoll::zones
