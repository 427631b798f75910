#include "gnss/time/gnss_time.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace urbantoll::gnss {
namespace {

constexpr std::int64_t kSecondsPerDay = 86400;
constexpr std::int64_t kSecondsPerWeek = 604800;
// Days from 1970-01-01 to the GPS epoch 1980-01-06.
constexpr std::int64_t kGpsEpochDays = 3657;

struct LeapEntry {
  int year, month, day;  // UTC date from which GPS-UTC = value
  int gps_minus_utc_s;
};
// IERS Bulletin C history since the GPS epoch (no leap second announced after 2017-01-01).
constexpr std::array<LeapEntry, 18> kLeapTable{{
    {1981, 7, 1, 1},
    {1982, 7, 1, 2},
    {1983, 7, 1, 3},
    {1985, 7, 1, 4},
    {1988, 1, 1, 5},
    {1990, 1, 1, 6},
    {1991, 1, 1, 7},
    {1992, 7, 1, 8},
    {1993, 7, 1, 9},
    {1994, 7, 1, 10},
    {1996, 1, 1, 11},
    {1997, 7, 1, 12},
    {1999, 1, 1, 13},
    {2006, 1, 1, 14},
    {2009, 1, 1, 15},
    {2012, 7, 1, 16},
    {2015, 7, 1, 17},
    {2017, 1, 1, 18},
}};

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

void civil_from_days(std::int64_t z, int& y, int& m, int& d) {
  // Howard Hinnant's days-to-civil algorithm.
  z += 719468;
  const std::int64_t era = floor_div(z, 146097);
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t yy = static_cast<std::int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yy + (m <= 2 ? 1 : 0));
}

// Seconds since the GPS epoch of a calendar time read in a scale aligned to GPST's calendar.
GpsTime seconds_from_civil(const CivilTime& c) {
  const std::int64_t days = days_from_civil(c.year, c.month, c.day) - kGpsEpochDays;
  const double whole = std::floor(c.second);
  const std::int64_t s =
      days * kSecondsPerDay + c.hour * 3600 + c.minute * 60 + static_cast<std::int64_t>(whole);
  return GpsTime::from_seconds(s, c.second - whole);
}

}  // namespace

std::int64_t days_from_civil(int year, int month, int day) {
  const std::int64_t y = year - (month <= 2 ? 1 : 0);
  const std::int64_t era = floor_div(y, 400);
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned mp = static_cast<unsigned>(month > 2 ? month - 3 : month + 9);
  const unsigned doy = (153 * mp + 2) / 5 + static_cast<unsigned>(day) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

GpsTime GpsTime::from_ns(std::int64_t ns) {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  std::int64_t whole = ns / kNsPerS, rest = ns % kNsPerS;
  if (rest < 0) {
    rest += kNsPerS;
    --whole;
  }
  return from_seconds(whole, static_cast<double>(rest) * 1e-9);
}

std::int64_t GpsTime::to_ns() const { return whole_s_ * 1'000'000'000 + std::llround(frac_s_ * 1e9); }

GpsTime GpsTime::from_seconds(std::int64_t whole_s, double frac_s) {
  GpsTime t;
  const double fl = std::floor(frac_s);
  t.whole_s_ = whole_s + static_cast<std::int64_t>(fl);
  t.frac_s_ = frac_s - fl;
  if (t.frac_s_ >= 1.0) {  // guards rounding of values just below an integer
    t.frac_s_ -= 1.0;
    ++t.whole_s_;
  }
  return t;
}

GpsTime GpsTime::from_week_tow(int week, double tow_s) {
  const double whole = std::floor(tow_s);
  return from_seconds(static_cast<std::int64_t>(week) * kSecondsPerWeek + static_cast<std::int64_t>(whole),
                      tow_s - whole);
}

GpsTime GpsTime::from_civil(const CivilTime& c) { return seconds_from_civil(c); }

int GpsTime::week() const { return static_cast<int>(floor_div(whole_s_, kSecondsPerWeek)); }

double GpsTime::tow_s() const {
  return static_cast<double>(whole_s_ - floor_div(whole_s_, kSecondsPerWeek) * kSecondsPerWeek) + frac_s_;
}

CivilTime GpsTime::to_civil() const {
  CivilTime c;
  const std::int64_t days = floor_div(whole_s_, kSecondsPerDay);
  const std::int64_t sod = whole_s_ - days * kSecondsPerDay;
  civil_from_days(days + kGpsEpochDays, c.year, c.month, c.day);
  c.hour = static_cast<int>(sod / 3600);
  c.minute = static_cast<int>((sod % 3600) / 60);
  c.second = static_cast<double>(sod % 60) + frac_s_;
  return c;
}

std::string GpsTime::to_iso() const {
  // Round the instant (not just the seconds field) to the millisecond printed.
  auto ms = static_cast<std::int64_t>(std::llround(frac_s_ * 1000.0));
  std::int64_t whole = whole_s_;
  if (ms >= 1000) {
    ++whole;
    ms -= 1000;
  }
  const CivilTime c = from_seconds(whole, static_cast<double>(ms) / 1000.0).to_civil();
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%06.3f", c.year, c.month, c.day, c.hour, c.minute,
                c.second);
  return buf;
}

GpsTime GpsTime::operator+(double dt_s) const {
  const double whole = std::floor(dt_s);
  return from_seconds(whole_s_ + static_cast<std::int64_t>(whole), frac_s_ + (dt_s - whole));
}

int leap_seconds_at_utc(const CivilTime& utc) {
  const std::int64_t day = days_from_civil(utc.year, utc.month, utc.day);
  int leap = 0;
  for (const auto& e : kLeapTable) {
    if (day >= days_from_civil(e.year, e.month, e.day)) leap = e.gps_minus_utc_s;
  }
  return leap;
}

int leap_seconds_at_gps(const GpsTime& t) {
  int leap = 0;
  for (const auto& e : kLeapTable) {
    const GpsTime step = seconds_from_civil(CivilTime{e.year, e.month, e.day, 0, 0, 0.0}) + e.gps_minus_utc_s;
    if (t >= step) leap = e.gps_minus_utc_s;
  }
  return leap;
}

GpsTime gps_from_utc(const CivilTime& utc) { return seconds_from_civil(utc) + leap_seconds_at_utc(utc); }

CivilTime utc_from_gps(const GpsTime& t) {
  // During an inserted leap second (the last GPS second before a table step takes effect) UTC
  // reads 23:59:60.x of the previous day.
  for (const auto& e : kLeapTable) {
    const GpsTime step = seconds_from_civil(CivilTime{e.year, e.month, e.day, 0, 0, 0.0}) + e.gps_minus_utc_s;
    if (t >= step - 1.0 && t < step) {
      CivilTime c = (t - static_cast<double>(e.gps_minus_utc_s)).to_civil();  // 23:59:59.x
      c.second += 1.0;
      return c;
    }
  }
  return (t - leap_seconds_at_gps(t)).to_civil();
}

GpsTime gps_from_glonass(const CivilTime& glonass_time) {
  // UTC(SU) = GLONASS time - 3 h; the leap-second table is indexed by the UTC date. A second field
  // of 60 (inserted leap second) is handled one second earlier, where the date is unambiguous.
  const bool leap_second = glonass_time.second >= 60.0;
  CivilTime g = glonass_time;
  if (leap_second) g.second -= 1.0;
  const GpsTime shifted = seconds_from_civil(g) - 3.0 * 3600.0;
  const CivilTime utc = shifted.to_civil();
  return shifted + (leap_seconds_at_utc(utc) + (leap_second ? 1.0 : 0.0));
}

CivilTime glonass_from_gps(const GpsTime& t) {
  return ((t - leap_seconds_at_gps(t)) + 3.0 * 3600.0).to_civil();
}

GpsTime gps_from_bdt_week_tow(int bdt_week, double bdt_tow_s) {
  return GpsTime::from_week_tow(bdt_week + kBdtWeekOffset, bdt_tow_s) - kBdtMinusGpst_s;
}

GpsTime gps_from_gst_week_tow(int gst_week, double gst_tow_s) {
  return GpsTime::from_week_tow(gst_week + 1024, gst_tow_s);
}

}  // namespace urbantoll::gnss
