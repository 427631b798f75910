#include "gnss/map_aided/road_observations.hpp"

#include <cmath>

#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/solver/measurement_model.hpp"

namespace urbantoll::gnss {

void build_road_observations(const MeasurementSet& ms, const WlsOptions& wls, double gps_tow_s,
                             double day_of_year, const Eigen::Vector3d& prior_m,
                             const LocalTangentFrame& frame, RoadObservations& out) {
  out.clear();
  AtmosphereSite site;
  site.receiver = ecef_to_geodetic(prior_m);
  site.tropo = wls.troposphere ? make_tropo_context(site.receiver, day_of_year) : TropoContext{};
  site.gps_tow_s = gps_tow_s;
  site.bdt_tow_s = bdt_tow_s(gps_tow_s);
  const Eigen::Matrix3d enu_rot = ecef_to_enu_rotation(site.receiver.lat_rad, site.receiver.lon_rad);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (!std::isfinite(m.range_m) || !m.sat_position_m.allFinite()) continue;
    const Eigen::Vector3d sat = satellite_position_at_reception(m, prior_m);
    const Eigen::Vector3d los = sat - prior_m;
    PseudorangeTerms t;
    const AzEl ae = azimuth_elevation(enu_rot, los.normalized());
    t.azimuth_rad = ae.azimuth_rad;
    t.elevation_rad = ae.elevation_rad;
    if (t.elevation_rad < wls.elevation_mask_rad) continue;
    model_atmosphere(m, wls, site, t);
    RoadObservation o;
    o.index = static_cast<int>(i);
    o.sat_enu = frame.enu(sat);
    o.range_m = m.range_m - t.iono_m - t.tropo_m;
    o.sigma_m = std::sqrt(pseudorange_variance_m2(m, wls, t.elevation_rad, t.iono_m));
    o.elevation_rad = t.elevation_rad;
    o.iono_m = t.iono_m;
    o.tropo_m = t.tropo_m;
    o.azimuth_rad = t.azimuth_rad;
    o.clock_group = clock_group(m.sat.system);
    out.push_back(o);
  }
}

void apply_trench_to_observations(const RoadObservations& base, const TrenchSats& sats,
                                  const MeasurementSet& trench_set, const WlsOptions& wls,
                                  RoadObservations& out) {
  out.clear();
  // trench_set holds the kept measurements in input order: walk it beside the input indices.
  std::size_t k = 0;
  int input = 0;
  for (const RoadObservation& b : base) {
    for (; input < b.index; ++input)
      if (!sats[input].dropped) ++k;
    if (sats[b.index].dropped || k >= trench_set.size()) continue;
    RoadObservation o = b;
    o.range_m -= sats[b.index].correction_m;
    o.sigma_m = std::sqrt(pseudorange_variance_m2(trench_set[k], wls, b.elevation_rad, b.iono_m));
    out.push_back(o);
  }
}

void road_models(const RoadObservations& obs, const MeasurementSet& input, const MeasurementSet& set,
                 MeasurementResults& out) {
  out.clear();
  for (const Measurement& m : set) {
    MeasurementResult r;
    r.below_mask = true;
    for (const RoadObservation& o : obs)
      if (input[o.index].sat == m.sat) {
        r.below_mask = false;
        r.azimuth_rad = o.azimuth_rad;
        r.elevation_rad = o.elevation_rad;
        r.iono_m = o.iono_m;
        r.tropo_m = o.tropo_m;
        r.sigma_m = o.sigma_m;
        break;
      }
    out.push_back(r);
  }
}

}  // namespace urbantoll::gnss
