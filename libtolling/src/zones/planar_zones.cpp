// Zones in a local frame, clipped with GEOS. Thread safety: GEOS contexts and prepared geometries
// (lazily indexed) must not be shared by threads, so the zones keep a pool of workers, each a
// context with its own copy of every zone's union polygon and prepared form. A const call leases a
// worker under a mutex (held only to pop and push), works lock-free, and returns it; the pool grows
// to the number of concurrent callers and lives as long as the PlanarZones.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include "geos_context.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::zones {

namespace {

using detail::GeosContext;

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Stretches closer than this are contiguous: the float noise of GEOS's intersection points and of
// arc lengths summed along a city-sized polyline (~1e-12 m) is far smaller; real gaps are longer.
constexpr double kContiguousM = 1e-7;
// Margin of the box the zone is cut to around a crossing segment: keeps the box's own edges (new
// vertices) 1 m away from the segment, so they never touch it.
constexpr double kBoxMarginM = 1.0;

struct Box {
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  void add(const Eigen::Vector2d& p) {
    min_x = std::min(min_x, p.x()), min_y = std::min(min_y, p.y());
    max_x = std::max(max_x, p.x()), max_y = std::max(max_y, p.y());
  }
  bool overlaps(const Box& o) const {
    return min_x <= o.max_x && o.min_x <= max_x && min_y <= o.max_y && o.min_y <= max_y;
  }
};

struct PlanarPolygon {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;
};

struct PlanarZone {
  std::vector<PlanarPolygon> polygons;
  Box box;
};

/// One thread's GEOS objects: a context, each zone's union geometry and its prepared form.
struct Worker {
  GeosContext geos;
  std::vector<GeosContext::Geom> shapes;
  std::vector<GeosContext::Prepared> prepared;

  explicit Worker(const std::vector<PlanarZone>& zones) {
    for (std::size_t z = 0; z < zones.size(); ++z) {
      std::vector<GEOSGeometry*> parts;
      for (const auto& p : zones[z].polygons) {
        if (auto g = geos.polygon(p.outer, p.holes)) parts.push_back(g.release());
      }
      // Polygons of one zone may touch along edges (London's CSS areas): their union is valid.
      auto collection = geos.own(GEOSGeom_createCollection_r(
          geos.get(), GEOS_GEOMETRYCOLLECTION, parts.data(), static_cast<unsigned>(parts.size())));
      if (!collection) throw std::runtime_error("GEOS: cannot collect zone " + std::to_string(z));
      auto shape = geos.own(GEOSUnaryUnion_r(geos.get(), collection.get()));
      if (!shape)
        throw std::runtime_error("GEOS: union of zone " + std::to_string(z) + ": " + geos.last_message());
      prepared.push_back(geos.prepare(shape.get()));
      shapes.push_back(std::move(shape));
    }
  }
};

/// Appends [min t, max t] of each linear piece of `g` (all on the segment a + t d).
void collect_pieces(GEOSContextHandle_t ctx, const GEOSGeometry* g, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& d, std::vector<std::pair<double, double>>& out) {
  const int type = GEOSGeomTypeId_r(ctx, g);
  if (type == GEOS_LINESTRING) {
    const GEOSCoordSequence* seq = GEOSGeom_getCoordSeq_r(ctx, g);
    unsigned n = 0;
    GEOSCoordSeq_getSize_r(ctx, seq, &n);
    double lo = 1.0, hi = 0.0;
    for (unsigned i = 0; i < n; ++i) {
      double x = 0.0, y = 0.0;
      GEOSCoordSeq_getXY_r(ctx, seq, i, &x, &y);
      const double t = std::clamp((Eigen::Vector2d(x, y) - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    if (hi > lo) out.emplace_back(lo, hi);
  } else if (type == GEOS_MULTILINESTRING || type == GEOS_GEOMETRYCOLLECTION) {
    const int n = GEOSGetNumGeometries_r(ctx, g);
    for (int i = 0; i < n; ++i) collect_pieces(ctx, GEOSGetGeometryN_r(ctx, g, i), a, d, out);
  }  // points: the path only touches the zone there (no length)
}

class GeosPlanarZones final : public PlanarZones {
 public:
  explicit GeosPlanarZones(std::vector<PlanarZone> zones) : zones_(std::move(zones)) {
    idle_.push_back(std::make_unique<Worker>(zones_));  // fails here, not in a later clip
  }

  std::size_t size() const override { return zones_.size(); }

  void clip(std::span<const Eigen::Vector2d> polyline, std::vector<ZoneInterval>& out) const override {
    if (polyline.size() < 2) return;
    std::vector<double> cum(polyline.size(), 0.0);
    Box box;
    box.add(polyline[0]);
    for (std::size_t i = 1; i < polyline.size(); ++i) {
      cum[i] = cum[i - 1] + (polyline[i] - polyline[i - 1]).norm();
      box.add(polyline[i]);
    }
    const Lease lease(*this);
    const std::size_t first = out.size();
    for (std::size_t z = 0; z < zones_.size(); ++z) {
      if (box.overlaps(zones_[z].box))
        clip_zone(*lease.worker, static_cast<std::uint32_t>(z), polyline, cum, out);
    }
    std::sort(out.begin() + static_cast<long>(first), out.end(),
              [](const ZoneInterval& a, const ZoneInterval& b) {
                return a.from_m != b.from_m ? a.from_m < b.from_m : a.zone < b.zone;
              });
  }

  bool contains(std::uint32_t zone, const Eigen::Vector2d& en_m) const override {
    if (zone >= zones_.size()) return false;
    Box point;
    point.add(en_m);
    if (!point.overlaps(zones_[zone].box)) return false;
    const Lease lease(*this);
    const GeosContext& geos = lease.worker->geos;
    const auto g = geos.point(en_m);
    return GEOSPreparedCovers_r(geos.get(), lease.worker->prepared[zone].get(), g.get()) == 1;
  }

  std::vector<std::vector<Eigen::Vector2d>> rings(std::uint32_t zone) const override {
    std::vector<std::vector<Eigen::Vector2d>> out;
    if (zone >= zones_.size()) return out;
    for (const auto& p : zones_[zone].polygons) out.push_back(p.outer);
    for (const auto& p : zones_[zone].polygons) out.insert(out.end(), p.holes.begin(), p.holes.end());
    return out;
  }

 private:
  /// A worker taken from the pool for one call, given back on destruction.
  struct Lease {
    explicit Lease(const GeosPlanarZones& zones) : owner(zones) {
      {
        const std::lock_guard lock(owner.mutex_);
        if (!owner.idle_.empty()) {
          worker = std::move(owner.idle_.back());
          owner.idle_.pop_back();
        }
      }
      if (!worker) worker = std::make_unique<Worker>(owner.zones_);
    }
    ~Lease() {
      const std::lock_guard lock(owner.mutex_);
      owner.idle_.push_back(std::move(worker));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    const GeosPlanarZones& owner;
    std::unique_ptr<Worker> worker;
  };

  void clip_zone(const Worker& w, std::uint32_t z, std::span<const Eigen::Vector2d> polyline,
                 const std::vector<double>& cum, std::vector<ZoneInterval>& out) const {
    const GEOSContextHandle_t ctx = w.geos.get();
    const GEOSPreparedGeometry* prepared = w.prepared[z].get();
    const auto whole = w.geos.line(polyline.data(), polyline.size());
    if (GEOSPreparedCovers_r(ctx, prepared, whole.get()) == 1) {
      if (cum.back() > 0.0) out.push_back({z, 0.0, cum.back()});
      return;
    }
    if (GEOSPreparedIntersects_r(ctx, prepared, whole.get()) != 1) return;
    std::vector<std::pair<double, double>> stretches;  // arc lengths
    std::vector<std::pair<double, double>> pieces;     // segment parameters
    for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
      const double length = cum[i + 1] - cum[i];
      Box seg_box;
      seg_box.add(polyline[i]);
      seg_box.add(polyline[i + 1]);
      if (length <= 0.0 || !seg_box.overlaps(zones_[z].box)) continue;
      const auto seg = w.geos.line(&polyline[i], 2);
      if (GEOSPreparedCovers_r(ctx, prepared, seg.get()) == 1) {
        stretches.emplace_back(cum[i], cum[i + 1]);
        continue;
      }
      if (GEOSPreparedIntersects_r(ctx, prepared, seg.get()) != 1) continue;
      // The zone cut to a box around the segment first: the overlay then sees a few edges, not
      // the whole ring (London: 1164 points); inside the box the boundary is unchanged, so the
      // result is the same.
      const auto local = w.geos.own(GEOSClipByRect_r(ctx, w.shapes[z].get(), seg_box.min_x - kBoxMarginM,
                                                     seg_box.min_y - kBoxMarginM, seg_box.max_x + kBoxMarginM,
                                                     seg_box.max_y + kBoxMarginM));
      if (!local) throw std::runtime_error("GEOS clip by box failed: " + w.geos.last_message());
      const auto cut = w.geos.own(GEOSIntersection_r(ctx, local.get(), seg.get()));
      if (!cut) throw std::runtime_error("GEOS intersection failed: " + w.geos.last_message());
      pieces.clear();
      collect_pieces(ctx, cut.get(), polyline[i], polyline[i + 1] - polyline[i], pieces);
      for (const auto& [lo, hi] : pieces) {
        stretches.emplace_back(lo >= 1.0 ? cum[i + 1] : cum[i] + lo * length,
                               hi >= 1.0 ? cum[i + 1] : cum[i] + hi * length);
      }
    }
    std::sort(stretches.begin(), stretches.end());
    for (std::size_t k = 0; k < stretches.size();) {
      double from = stretches[k].first, to = stretches[k].second;
      for (++k; k < stretches.size() && stretches[k].first <= to + kContiguousM; ++k)
        to = std::max(to, stretches[k].second);
      out.push_back({z, from, to});
    }
  }

  std::vector<PlanarZone> zones_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Worker>> idle_;
};

std::vector<Eigen::Vector2d> to_frame(const Zone::Ring& ring, const map::LocalFrame& frame, Box* box) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(ring.size());
  for (const auto& p : ring) {
    out.push_back(frame.to_en(p.y() * kDegToRad, p.x() * kDegToRad));
    if (box != nullptr) box->add(out.back());
  }
  return out;
}

}  // namespace

std::shared_ptr<const PlanarZones> ZoneSet::in_frame(const map::LocalFrame& frame) const {
  std::vector<PlanarZone> planar;
  for (const Zone& zone : zones_) {
    PlanarZone pz;
    for (const auto& p : zone.polygons) {
      PlanarPolygon pp;
      pp.outer = to_frame(p.outer, frame, &pz.box);
      for (const auto& h : p.holes) pp.holes.push_back(to_frame(h, frame, nullptr));
      pz.polygons.push_back(std::move(pp));
    }
    planar.push_back(std::move(pz));
  }
  return std::make_shared<GeosPlanarZones>(std::move(planar));
}

}  // namespace urbantoll::zones
