// A GEOS reentrant context owned by RAII, with owning handles for geometries, prepared geometries
// and the last error text (kept per context, no global state). One context per thread at a time.
#pragma once

#include <geos_c.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace urbantoll::zones::detail {

class GeosContext {
 public:
  GeosContext();
  ~GeosContext();
  GeosContext(const GeosContext&) = delete;
  GeosContext& operator=(const GeosContext&) = delete;

  GEOSContextHandle_t get() const { return ctx_; }
  /// GEOS's last error or notice message on this context.
  const std::string& last_message() const { return *message_; }

  struct GeomDeleter {
    GEOSContextHandle_t ctx;
    void operator()(GEOSGeometry* g) const { GEOSGeom_destroy_r(ctx, g); }
  };
  struct PreparedDeleter {
    GEOSContextHandle_t ctx;
    void operator()(const GEOSPreparedGeometry* g) const { GEOSPreparedGeom_destroy_r(ctx, g); }
  };
  using Geom = std::unique_ptr<GEOSGeometry, GeomDeleter>;
  using Prepared = std::unique_ptr<const GEOSPreparedGeometry, PreparedDeleter>;

  Geom own(GEOSGeometry* g) const { return Geom(g, GeomDeleter{ctx_}); }
  /// A closed ring's points (first == last) as a LinearRing; nullptr when GEOS refuses it.
  GEOSGeometry* ring(const std::vector<Eigen::Vector2d>& closed) const;
  /// A polygon from an outer ring and holes (closed rings); nullptr when GEOS refuses it.
  Geom polygon(const std::vector<Eigen::Vector2d>& outer,
               const std::vector<std::vector<Eigen::Vector2d>>& holes) const;
  Geom line(const Eigen::Vector2d* points, std::size_t n) const;
  Geom point(const Eigen::Vector2d& p) const;
  Prepared prepare(const GEOSGeometry* g) const {
    return Prepared(GEOSPrepare_r(ctx_, g), PreparedDeleter{ctx_});
  }

 private:
  GEOSContextHandle_t ctx_ = nullptr;
  std::unique_ptr<std::string> message_;  // stable address for the message handler's user data
};

}  // namespace urbantoll::zones::detail
