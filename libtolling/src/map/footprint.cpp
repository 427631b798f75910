// Footprint cleaning with GEOS (reentrant C API, one context per cleaner): validity check,
// make-valid repair, removal of degenerate outlines and counter-clockwise orientation.
#include "tolling/map/footprint.hpp"

#include <geos_c.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>

namespace urbantoll::map {

namespace {

constexpr double kDuplicateVertexM = 1e-4;  // vertices closer than 0.1 mm are merged

void geos_message(const char* fmt, ...) {
  // GEOS errors surface through return values; the text is ignored here (no global state).
  (void)fmt;
}

std::vector<Eigen::Vector2d> open_dedup(const std::vector<Eigen::Vector2d>& ring) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(ring.size());
  for (const auto& p : ring) {
    if (!out.empty() && (p - out.back()).norm() < kDuplicateVertexM) continue;
    out.push_back(p);
  }
  while (out.size() > 1 && (out.front() - out.back()).norm() < kDuplicateVertexM) out.pop_back();
  return out;
}

}  // namespace

double signed_area_m2(const std::vector<Eigen::Vector2d>& ring) {
  double twice = 0.0;
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = ring[i];
    const auto& b = ring[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

struct FootprintCleaner::Impl {
  GEOSContextHandle_t ctx = nullptr;
  double min_area_m2 = 1.0;

  struct GeomDeleter {
    GEOSContextHandle_t ctx;
    void operator()(GEOSGeometry* g) const {
      if (g != nullptr) GEOSGeom_destroy_r(ctx, g);
    }
  };
  using Geom = std::unique_ptr<GEOSGeometry, GeomDeleter>;

  Geom make_polygon(const std::vector<Eigen::Vector2d>& open) const {
    const auto n = static_cast<unsigned>(open.size());
    GEOSCoordSequence* seq = GEOSCoordSeq_create_r(ctx, n + 1, 2);
    if (seq == nullptr) return Geom(nullptr, GeomDeleter{ctx});
    for (unsigned i = 0; i <= n; ++i) {
      const auto& p = open[i % n];
      GEOSCoordSeq_setXY_r(ctx, seq, i, p.x(), p.y());
    }
    GEOSGeometry* shell = GEOSGeom_createLinearRing_r(ctx, seq);  // takes seq
    if (shell == nullptr) return Geom(nullptr, GeomDeleter{ctx});
    return Geom(GEOSGeom_createPolygon_r(ctx, shell, nullptr, 0), GeomDeleter{ctx});  // takes shell
  }

  // Exterior rings of every polygon in g (a Polygon, MultiPolygon or GeometryCollection).
  void collect(const GEOSGeometry* g, std::vector<std::vector<Eigen::Vector2d>>& out) const {
    const int type = GEOSGeomTypeId_r(ctx, g);
    if (type == GEOS_POLYGON) {
      const GEOSGeometry* ring = GEOSGetExteriorRing_r(ctx, g);
      if (ring == nullptr) return;
      const GEOSCoordSequence* seq = GEOSGeom_getCoordSeq_r(ctx, ring);
      unsigned size = 0;
      if (seq == nullptr || GEOSCoordSeq_getSize_r(ctx, seq, &size) == 0) return;
      std::vector<Eigen::Vector2d> pts;
      pts.reserve(size);
      for (unsigned i = 0; i < size; ++i) {
        double x = 0.0, y = 0.0;
        GEOSCoordSeq_getXY_r(ctx, seq, i, &x, &y);
        pts.emplace_back(x, y);
      }
      out.push_back(std::move(pts));
    } else if (type == GEOS_MULTIPOLYGON || type == GEOS_GEOMETRYCOLLECTION) {
      const int n = GEOSGetNumGeometries_r(ctx, g);
      for (int i = 0; i < n; ++i) collect(GEOSGetGeometryN_r(ctx, g, i), out);
    }
  }

  // Dedup, orient CCW, drop below the minimum area.
  void finish(std::vector<std::vector<Eigen::Vector2d>>& polys) const {
    std::vector<std::vector<Eigen::Vector2d>> kept;
    for (auto& raw : polys) {
      auto p = open_dedup(raw);
      if (p.size() < 3) continue;
      const double a = signed_area_m2(p);
      if (std::abs(a) < min_area_m2) continue;
      if (a < 0.0) std::reverse(p.begin(), p.end());
      kept.push_back(std::move(p));
    }
    polys = std::move(kept);
  }
};

FootprintCleaner::FootprintCleaner(double min_area_m2) : impl_(std::make_unique<Impl>()) {
  impl_->ctx = GEOS_init_r();
  if (impl_->ctx == nullptr) throw std::runtime_error("GEOS: cannot create a context");
  GEOSContext_setNoticeHandler_r(impl_->ctx, geos_message);
  GEOSContext_setErrorHandler_r(impl_->ctx, geos_message);
  impl_->min_area_m2 = min_area_m2;
}

FootprintCleaner::~FootprintCleaner() {
  if (impl_ && impl_->ctx != nullptr) GEOS_finish_r(impl_->ctx);
}
FootprintCleaner::FootprintCleaner(FootprintCleaner&&) noexcept = default;
FootprintCleaner& FootprintCleaner::operator=(FootprintCleaner&& other) noexcept {
  if (this != &other) {
    if (impl_ && impl_->ctx != nullptr) GEOS_finish_r(impl_->ctx);
    impl_ = std::move(other.impl_);
  }
  return *this;
}

CleanedFootprint FootprintCleaner::clean(const std::vector<Eigen::Vector2d>& ring) const {
  CleanedFootprint result;
  const auto open = open_dedup(ring);
  if (open.size() < 3) {
    result.status = FootprintStatus::Degenerate;
    result.reason = "fewer than 3 distinct vertices";
    return result;
  }
  for (const auto& p : open) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      result.status = FootprintStatus::Invalid;
      result.reason = "non-finite coordinate";
      return result;
    }
  }
  const GEOSContextHandle_t ctx = impl_->ctx;
  auto poly = impl_->make_polygon(open);
  if (!poly) {
    result.status = FootprintStatus::Invalid;
    result.reason = "GEOS could not build the ring";
    return result;
  }
  const char valid = GEOSisValid_r(ctx, poly.get());
  if (valid == 1) {
    result.polygons.push_back(open);
  } else {
    if (char* why = GEOSisValidReason_r(ctx, poly.get()); why != nullptr) {
      result.reason = why;
      GEOSFree_r(ctx, why);
    }
    Impl::Geom fixed(GEOSMakeValid_r(ctx, poly.get()), Impl::GeomDeleter{ctx});
    if (!fixed) {
      result.status = FootprintStatus::Invalid;
      return result;
    }
    impl_->collect(fixed.get(), result.polygons);
    result.status = FootprintStatus::Repaired;
  }
  impl_->finish(result.polygons);
  if (result.polygons.empty()) {
    if (result.status == FootprintStatus::Ok) {
      result.status = FootprintStatus::Degenerate;
      result.reason = "area below the minimum";
    } else if (std::abs(signed_area_m2(open)) < impl_->min_area_m2) {
      result.status = FootprintStatus::Degenerate;  // e.g. collinear vertices
    } else {
      result.status = FootprintStatus::Invalid;
      if (result.reason.empty()) result.reason = "no polygon left after repair";
    }
  }
  return result;
}

}  // namespace urbantoll::map
