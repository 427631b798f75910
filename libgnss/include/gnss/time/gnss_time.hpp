// Time scales: GPST as whole seconds since 1980-01-06 plus a fraction (no precision loss over
// decades), with GPS week/TOW, calendar conversions, UTC leap seconds, GLONASS and BeiDou offsets.
#pragma once

#include <cstdint>
#include <string>

namespace urbantoll::gnss {

/// Broken-down calendar time in some time scale (the scale is the caller's to know).
struct CivilTime {
  int year = 1980;
  int month = 1;
  int day = 6;
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

/// An instant in GPS time. Other scales (UTC, GLONASS, BDT, GST) convert to and from it.
class GpsTime {
 public:
  constexpr GpsTime() = default;
  /// seconds since the GPS epoch (1980-01-06 00:00:00 GPST); frac_s in [0, 1) after normalising.
  static GpsTime from_seconds(std::int64_t whole_s, double frac_s);
  static GpsTime from_week_tow(int week, double tow_s);
  /// Calendar date/time read as GPST.
  static GpsTime from_civil(const CivilTime& c);
  /// Integer nanoseconds since the GPS epoch (the store's and the charging's time key), and back
  /// (split towards the past: -1 ns is the last nanosecond of the second before the epoch).
  static GpsTime from_ns(std::int64_t ns);
  std::int64_t to_ns() const;

  std::int64_t whole_seconds() const { return whole_s_; }
  double fraction_s() const { return frac_s_; }
  int week() const;
  double tow_s() const;
  CivilTime to_civil() const;
  /// ISO 8601, e.g. "2019-04-28T12:44:33.997" (in GPST).
  std::string to_iso() const;

  GpsTime operator+(double dt_s) const;
  GpsTime operator-(double dt_s) const { return *this + (-dt_s); }
  GpsTime& operator+=(double dt_s) { return *this = *this + dt_s; }
  /// Difference in seconds (exact to the double precision of the difference itself).
  double operator-(const GpsTime& o) const {
    return static_cast<double>(whole_s_ - o.whole_s_) + (frac_s_ - o.frac_s_);
  }
  friend bool operator==(const GpsTime& a, const GpsTime& b) = default;
  friend bool operator<(const GpsTime& a, const GpsTime& b) {
    return a.whole_s_ < b.whole_s_ || (a.whole_s_ == b.whole_s_ && a.frac_s_ < b.frac_s_);
  }
  friend bool operator>(const GpsTime& a, const GpsTime& b) { return b < a; }
  friend bool operator<=(const GpsTime& a, const GpsTime& b) { return !(b < a); }
  friend bool operator>=(const GpsTime& a, const GpsTime& b) { return !(a < b); }

 private:
  std::int64_t whole_s_ = 0;
  double frac_s_ = 0.0;
};

/// Days since 1970-01-01 for a proleptic Gregorian date (used for all calendar arithmetic).
std::int64_t days_from_civil(int year, int month, int day);

/// GPS - UTC in whole seconds at a UTC instant given as calendar time (table from 1980 on).
int leap_seconds_at_utc(const CivilTime& utc);
/// GPS - UTC in whole seconds at a GPS instant.
int leap_seconds_at_gps(const GpsTime& t);

GpsTime gps_from_utc(const CivilTime& utc);
CivilTime utc_from_gps(const GpsTime& t);

/// GLONASS system time is UTC(SU) + 3 h.
GpsTime gps_from_glonass(const CivilTime& glonass_time);
CivilTime glonass_from_gps(const GpsTime& t);

/// BeiDou time: BDT = GPST - 14 s; BDT week 0 starts 2006-01-01 00:00:00 BDT.
inline constexpr double kBdtMinusGpst_s = -14.0;
inline constexpr int kBdtWeekOffset = 1356;  // GPS week of the BDT epoch
GpsTime gps_from_bdt_week_tow(int bdt_week, double bdt_tow_s);
/// Galileo System Time is steered to GPST (offset broadcast, ignored at the metre level);
/// GST week = GPS week - 1024.
GpsTime gps_from_gst_week_tow(int gst_week, double gst_tow_s);

}  // namespace urbantoll::gnss
