// Conversions between libgnss values and the DDS types of proto/urbantoll.idl, shared by the
// server and the replay; incoming samples are validated here and rejected with a reason.
#pragma once

#include <urbantoll.h>

#include <string>
#include <string_view>

#include "gnss/ephemeris/broadcast_records.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/solver/position_engine.hpp"

namespace urbantoll::service {

/// Why an incoming epoch is refused (one Prometheus counter label each).
enum class EpochRejection {
  None,
  BadVehicleId,          // empty, too long, or characters outside [A-Za-z0-9._:-]
  BadSatellite,          // unknown system, PRN out of range, duplicate satellite
  BadRange,              // NaN / infinite / absurd pseudorange or satellite position
  BadTime,               // NaN time, week out of range
  Duplicate,             // sequence number already seen for this vehicle
  OutOfOrder,            // sequence number older than the last one
  TimeOutOfWindow,       // epoch far in the future or past of the server clock window
  UnknownVehicle,        // vehicle not admitted (when an allow-list is configured)
  WriterMismatch,        // the DDS writer may not speak for this vehicle (partition / binding rule)
  VehicleLimit,          // a new vehicle while the server already tracks --max-vehicles
  ImplausibleSatellite,  // a sender-supplied satellite position off its orbit or its ephemeris
};
inline constexpr int kEpochRejectionCount = static_cast<int>(EpochRejection::ImplausibleSatellite) + 1;

/// GPS week 1024 (1999-08-22, the first week rollover): no receiver of this service is older.
inline constexpr int kMinGpsWeek = 1024;
const char* to_string(EpochRejection r);

bool valid_vehicle_id(const std::string& id);

/// Fills `out` (DDS) from a libgnss epoch.
void to_dds(const std::string& vehicle_id, unsigned long long sequence, const gnss::ObsEpoch& epoch,
            double sent_time_s, dds::GnssEpoch& out);
/// Validates a DDS epoch and converts it; returns the rejection reason (None = accepted).
EpochRejection from_dds(const dds::GnssEpoch& in, gnss::ObsEpoch& out);

void to_dds(const gnss::KeplerEphemeris& e, dds::BroadcastEphemeris& out);
void to_dds(const gnss::GlonassEphemeris& e, dds::BroadcastEphemeris& out);
/// Converts and validates an ephemeris sample; false (and `error`) if it is malformed.
bool from_dds(const dds::BroadcastEphemeris& in, gnss::KeplerEphemeris& kepler,
              gnss::GlonassEphemeris& glonass, bool& is_glonass, std::string& error);

void to_dds(const gnss::KlobucharCoefficients& k, gnss::GnssSystem system, int leap_seconds,
            dds::IonosphereCoefficients& out);
bool from_dds(const dds::IonosphereCoefficients& in, gnss::KlobucharCoefficients& k,
              gnss::GnssSystem& system);

/// Fills a PositionFix from an engine fix; `segment_id` names the matched road segment (the
/// fix's road.key), empty without roads. Ids longer than the IDL bound (48) are cut.
void to_dds(const std::string& vehicle_id, unsigned long long sequence, const gnss::Fix& fix,
            double epoch_sent_time_s, dds::PositionFix& out, std::string_view segment_id = {});

/// Absolute GPS time as seconds since 1980-01-06 and back (for ephemeris reference times).
double gps_seconds(const gnss::GpsTime& t);
gnss::GpsTime from_gps_seconds(double s);

}  // namespace urbantoll::service
