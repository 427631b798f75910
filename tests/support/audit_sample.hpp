// A small known audit for the audit's tests: two vehicles, one trip each through a zone east of a
// straight street, fixes every second, charges with their detail_json, in a MemoryAuditReader.
#pragma once

#include <cstdint>
#include <string>

#include "gnss/time/gnss_time.hpp"
#include "memory_audit_reader.hpp"

namespace urbantoll::test {

/// GPS ns of a UTC calendar time.
inline std::int64_t gps_ns_of_utc(int y, int mo, int d, int h, int mi, double s) {
  return gnss::gps_from_utc({y, mo, d, h, mi, s}).to_ns();
}

/// The sample's street: along latitude 51.5, from lon -0.1000 eastwards, one fix per second
/// 1e-4 degrees apart (6.9 m).
constexpr double kSampleLat = 51.5;
constexpr double kSampleLon0 = -0.1;
constexpr double kSampleStepDeg = 1e-4;

struct AuditSample {
  MemoryAuditReader reader;
  std::int64_t t0_ns = 0;  // the first fix of vehicle "car-1"
  int fixes_car1 = 40;
  std::string trip_car1 = "2026-03-02T08:15:00Z";
};

/// car-1: 40 fixes from 08:15:00 UTC; two charges in zone "ccz": fixes 5..19 (good, 100 m,
/// 150 GBP minor) and 20..29 (degraded, lower_bound, 60 m, 50 minor); fixes 0..4 and 30..39 outside.
/// van-7: one entry charge (distance 0, 1000 minor) in zone "lez", day 2026-03-03, 5 fixes.
/// `vehicle1` replaces "car-1" (a hostile id for the escaping tests).
inline void fill_sample(AuditSample& s, const std::string& vehicle1 = "car-1") {
  s.t0_ns = gps_ns_of_utc(2026, 3, 2, 8, 15, 0);
  constexpr std::int64_t kSecond = 1000000000;
  for (int i = 0; i < s.fixes_car1; ++i) {
    store::FixRecord f;
    f.vehicle = vehicle1;
    f.time_ns = s.t0_ns + i * kSecond;
    f.lat = kSampleLat;
    f.lon = kSampleLon0 + i * kSampleStepDeg;
    f.status = "ok";
    f.mode = "map_aided";
    f.hpl = 4.0 + i % 3;
    f.nsat = 9;
    f.segment = i >= 5 && i < 30 ? "w1:0" : "";
    s.reader.add(f);
  }
  const auto charge = [&](int first, int last, charging::Evidence ev, charging::ChargeStatus st, double m,
                          std::int64_t minor, const std::string& detail) {
    charging::ChargeRecord r;
    r.vehicle = vehicle1;
    r.zone = "ccz";
    r.trip = s.trip_car1;
    r.start_ns = s.t0_ns + first * kSecond;
    r.end_ns = s.t0_ns + last * kSecond;
    r.distance_m = m;
    r.amount_minor = minor;
    r.currency = "GBP";
    r.evidence = ev;
    r.status = st;
    r.band = "weekday-day";
    r.vehicle_class = "car";
    r.detail_json = detail;
    s.reader.add(r);
  };
  charge(5, 19, charging::Evidence::Good, charging::ChargeStatus::Charged, 100.0, 150,
         R"({"fixes": 15, "path": [{"segment": "w1:0", "from_m": 20.0, "to_m": 120.0}],
             "crossings": [{"kind": "enter", "t_ns": )" +
             std::to_string(s.t0_ns + 5 * kSecond) + R"(, "lat": 51.5, "lon": -0.0995}],
             "gaps": [], "evidence": {}})");
  charge(20, 29, charging::Evidence::Degraded, charging::ChargeStatus::LowerBound, 60.0, 50,
         R"({"fixes": 10, "path": [{"segment": "w1:0", "from_m": 120.0, "to_m": 180.0}],
             "crossings": [{"kind": "exit", "t_ns": )" +
             std::to_string(s.t0_ns + 29 * kSecond) + R"(, "lat": 51.5, "lon": -0.0971}],
             "gaps": [], "evidence": {"protection_level": 3, "satellites": 1}})");
  const std::int64_t t1 = gps_ns_of_utc(2026, 3, 3, 9, 0, 0);
  for (int i = 0; i < 5; ++i) {
    store::FixRecord f;
    f.vehicle = "van-7";
    f.time_ns = t1 + i * kSecond;
    f.lat = 52.52;
    f.lon = 13.40 + i * kSampleStepDeg;
    s.reader.add(f);
  }
  charging::ChargeRecord e;
  e.vehicle = "van-7";
  e.zone = "lez";
  e.trip = "2026-03-03T09:00:00Z";
  e.start_ns = t1;
  e.end_ns = t1 + 4 * kSecond;
  e.amount_minor = 1000;
  e.currency = "EUR";
  e.evidence = charging::Evidence::Entry;
  e.band = "entry";
  e.detail_json = R"({"fixes": 5})";
  s.reader.add(e);
}

}  // namespace urbantoll::test
