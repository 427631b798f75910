// RINEX 3.03 observation writer: header and epochs of the primary L1-band signal per system
// (code, carrier, Doppler, C/N0), in GPST, in the form RTKLIB and our own reader read.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gnss/obs/observation.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::gnss {

/// What goes into the header. Everything is given by the caller (no wall-clock date is read),
/// so the same input always gives the same bytes.
struct RinexObsWriterHeader {
  std::string program = "urbantoll";
  std::string run_by;
  std::string date;  // PGM / RUN BY / DATE date field as given (e.g. "20190428 124433 GPS")
  std::string marker_name = "UNKNOWN";
  std::string marker_type = "NON_GEODETIC";
  std::string observer = "urbantoll";
  std::string agency = "urbantoll";
  std::string receiver_number = "0", receiver_type = "SIMULATED", receiver_version = "0";
  std::string antenna_number = "0", antenna_type = "SIMULATED";
  Eigen::Vector3d approx_position_m{0, 0, 0};
  double interval_s = 0.0;                    // 0 = no INTERVAL record
  std::optional<GpsTime> first_obs;           // default: the time of the first epoch written
  int leap_seconds = -1;                      // -1 = no LEAP SECONDS record
  std::string systems = "G";                  // letters of the systems declared, in this order (G R E C J S)
  std::map<int, int> glonass_slot_frequency;  // slot -> k, for GLONASS SLOT / FRQ #
  std::vector<std::string> comments;          // each at most 60 characters (longer ones are cut)
};

/// Observation codes written for a system: C1C L1C D1C S1C (GPS, GLONASS, Galileo, QZSS, SBAS),
/// C2I L2I D2I S2I for BeiDou B1I (band 2 from RINEX 3.03 on).
std::vector<std::string> rinex3_primary_codes(char system_letter);

/// Appends RINEX text to a string (the caller writes it out when it likes: file writing stays
/// out of the per-epoch path). The header goes out with the first epoch (or finish()).
class RinexObsWriter {
 public:
  explicit RinexObsWriter(RinexObsWriterHeader header);

  /// Appends one epoch: "> yyyy mm dd hh mm ss.sssssss  f nn" then one line per satellite of a
  /// declared system. Absent values (0) are written blank. LLI is written on the carrier.
  /// Throws std::invalid_argument for a satellite of an undeclared system or a value that does
  /// not fit its F14.3 field, and for an epoch time before the previous one.
  void write(const ObsEpoch& epoch);
  /// Writes the header if no epoch was written yet.
  void finish();

  /// Text produced so far and not yet taken; take() moves it out and clears the buffer.
  const std::string& text() const { return out_; }
  std::string take();
  std::size_t epochs_written() const { return epochs_; }

 private:
  void write_header(const GpsTime& first);
  void header_line(const std::string& content, const char* label);

  RinexObsWriterHeader header_;
  std::string out_;
  bool header_written_ = false;
  std::size_t epochs_ = 0;
  std::optional<GpsTime> last_;
};

}  // namespace urbantoll::gnss
