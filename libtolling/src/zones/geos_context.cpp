// GEOS context RAII and geometry construction for the zones (reentrant C API).
#include "geos_context.hpp"

#include <stdexcept>

namespace urbantoll::zones::detail {

namespace {

void keep_message(const char* message, void* user_data) {
  *static_cast<std::string*>(user_data) = message != nullptr ? message : "";
}

GEOSCoordSequence* sequence(GEOSContextHandle_t ctx, const Eigen::Vector2d* points, std::size_t n) {
  GEOSCoordSequence* seq = GEOSCoordSeq_create_r(ctx, static_cast<unsigned>(n), 2);
  if (seq == nullptr) return nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    GEOSCoordSeq_setXY_r(ctx, seq, static_cast<unsigned>(i), points[i].x(), points[i].y());
  }
  return seq;
}

}  // namespace

GeosContext::GeosContext() : message_(std::make_unique<std::string>()) {
  ctx_ = GEOS_init_r();
  if (ctx_ == nullptr) throw std::runtime_error("GEOS: cannot create a context");
  GEOSContext_setErrorMessageHandler_r(ctx_, keep_message, message_.get());
  GEOSContext_setNoticeMessageHandler_r(ctx_, keep_message, message_.get());
}

GeosContext::~GeosContext() { GEOS_finish_r(ctx_); }

GEOSGeometry* GeosContext::ring(const std::vector<Eigen::Vector2d>& closed) const {
  GEOSCoordSequence* seq = sequence(ctx_, closed.data(), closed.size());
  if (seq == nullptr) return nullptr;
  return GEOSGeom_createLinearRing_r(ctx_, seq);  // takes seq (also on failure)
}

GeosContext::Geom GeosContext::polygon(const std::vector<Eigen::Vector2d>& outer,
                                       const std::vector<std::vector<Eigen::Vector2d>>& holes) const {
  GEOSGeometry* shell = ring(outer);
  if (shell == nullptr) return own(nullptr);
  std::vector<GEOSGeometry*> inner;
  for (const auto& h : holes) {
    GEOSGeometry* r = ring(h);
    if (r == nullptr) {
      GEOSGeom_destroy_r(ctx_, shell);
      for (GEOSGeometry* g : inner) GEOSGeom_destroy_r(ctx_, g);
      return own(nullptr);
    }
    inner.push_back(r);
  }
  // Takes the shell and the holes.
  return own(GEOSGeom_createPolygon_r(ctx_, shell, inner.data(), static_cast<unsigned>(inner.size())));
}

GeosContext::Geom GeosContext::line(const Eigen::Vector2d* points, std::size_t n) const {
  GEOSCoordSequence* seq = sequence(ctx_, points, n);
  if (seq == nullptr) return own(nullptr);
  return own(GEOSGeom_createLineString_r(ctx_, seq));
}

GeosContext::Geom GeosContext::point(const Eigen::Vector2d& p) const {
  return own(GEOSGeom_createPointFromXY_r(ctx_, p.x(), p.y()));
}

}  // namespace urbantoll::zones::detail
