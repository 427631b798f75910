// The urban GNSS scene simulator's epoch generator: vehicles on a map, broadcast satellites, traced
// paths, and per epoch each receiver's observations with truth and labels (no file I/O here).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/obs/observation.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "sim/signal/code_noise.hpp"
#include "sim/signal/receiver_clock.hpp"
#include "sim/signal/signal_strength.hpp"
#include "sim/signal/truth_ionosphere.hpp"
#include "sim/signal/truth_troposphere.hpp"
#include "sim/traffic/vehicle_motion.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

struct SimulatorOptions {
  gnss::GpsTime start;  // receiver time of the first epoch (GPST, rounded to 100 ns)
  double duration_s = 60.0;
  double rate_hz = 1.0;  // 1..10
  int vehicles = 1;
  std::uint64_t seed = 1;
  std::uint32_t system_mask = 0x1F;  // G R E C J
  double elevation_mask_rad = 0.0;   // satellites below are not traced (receivers track from the horizon)
  std::vector<std::string> route;    // segment ids every vehicle drives; empty = a random route each
  // Switches (tests, calibration): each term of the observation model can be turned off.
  bool noise = true;           // code/carrier thermal noise and C/N0 fading
  bool atmosphere = true;      // truth ionosphere and troposphere
  bool multipath = true;       // DLL multipath error (the NLOS extra path stays)
  bool receiver_clock = true;  // bias and drift random walk (off: 0)
  bool carrier = true;         // carrier phase with cycle slips at path changes
  SignalStrengthOptions strength;
  DllOptions dll;
  ReceiverClockOptions clock;
  TruthIonosphereOptions ionosphere;
  TruthTroposphereOptions troposphere;
  TrafficOptions traffic;
};

enum class SignalClass : std::uint8_t { Los, Multipath, Nlos };
const char* signal_class_name(SignalClass c);  // "LOS", "MULTIPATH", "NLOS"

/// Truth of one tracked satellite of one vehicle epoch, and the terms of its pseudorange:
///   P = geometric_range + extra + c (rx_clock - sat_clock + group_delay) + iono + tropo
///       + multipath + noise
struct SatLabel {
  gnss::SatId sat;
  SignalClass cls = SignalClass::Los;
  int reflections = 0;   // of the path tracked (0 for LOS/MULTIPATH)
  double extra_m = 0.0;  // NLOS: extra length of the tracked path; MULTIPATH: of the shortest reflection
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  double geometric_range_m = 0.0;  // direct path, reception frame, emission-time iterated
  double sat_clock_s = 0.0;        // dt_sv at emission (incl. relativity)
  double group_delay_s = 0.0;
  double iono_m = 0.0, tropo_m = 0.0;
  double multipath_m = 0.0;  // DLL error from the copies of the tracked path
  double noise_m = 0.0;      // code thermal noise
  double cn0_dbhz = 0.0;
};

struct VehicleTruth {
  std::size_t vehicle = 0;
  gnss::GpsTime epoch_time;        // receiver time tag of the epoch (as in the observations)
  gnss::GpsTime reception_time;    // true GPST of reception = epoch_time - clock bias
  gnss::Ecef position_m{0, 0, 0};  // antenna at reception_time
  gnss::Geodetic geodetic;
  Eigen::Vector3d enu_m{0, 0, 0};
  Eigen::Vector3d velocity_enu_mps{0, 0, 0};
  std::uint32_t segment = 0;  // index into CityMap::segments
  double lateral_m = 0.0;
  double clock_bias_s = 0.0, clock_drift_sps = 0.0;
  int satellites_above_mask = 0;  // traced
};

struct VehicleEpoch {
  gnss::ObsEpoch obs;
  VehicleTruth truth;
  gnss::StaticVector<SatLabel, gnss::kMaxSatsPerEpoch> labels;  // aligned with obs.sats
};

class Simulator {
 public:
  /// The map, tracer and store must outlive the simulator. Throws std::invalid_argument for bad
  /// options (rate outside 1..10 Hz, no vehicle, non-positive duration, unknown route segment).
  Simulator(const map::CityMap& map, const RayTracer& tracer, const gnss::NavStore& nav,
            SimulatorOptions options);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  std::size_t epoch_count() const;
  std::size_t epochs_done() const;
  const std::vector<std::string>& vehicle_ids() const;
  const SimulatorOptions& options() const;
  /// The run's truth atmosphere parameters (drawn from the seed), for scenario.json.
  const TruthIonosphere& ionosphere() const;
  const TruthTroposphere& troposphere() const;

  /// The next epoch time for every vehicle (out is resized to the vehicle count; its storage is
  /// reused from call to call). False when the run is over.
  bool next(std::vector<VehicleEpoch>& out);

  /// The road vehicle v has driven so far, at the traffic model's own resolution
  /// (VehicleMotion::driven; times in seconds since options().start, the receiver time tags'
  /// scale): after the last next(), the whole drive up to the last epoch.
  const std::vector<DrivenPiece>& driven(std::size_t vehicle) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Vehicle id of index i (0-based): "sim-0001", ...
std::string vehicle_id(std::size_t i);

}  // namespace urbantoll::sim
