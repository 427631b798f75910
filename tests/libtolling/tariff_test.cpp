// Tests of tariffs: the shipped London example (parses, zone id matches the zones file), bands and
// their boundaries, the EU DST switch days of 2026 in London, midnight, holidays, unknown zones and
// exempt classes, exempt roads, validation errors located by JSON pointer, and money rounding.
#include "tolling/tariff/tariff.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <string>

#include "tolling/tariff/money.hpp"
#include "tolling/zones/zone_set.hpp"

namespace {

using urbantoll::tariff::Tariff;
using urbantoll::tariff::TariffError;

const std::string kExample =
    std::string(URBANTOLL_TEST_DATA) + "/../../deploy/examples/london-ccz-tariff.json";
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

/// ns since the epoch of a UTC civil time.
std::int64_t utc(int y, unsigned mo, unsigned d, int h, int mi = 0, int s = 0) {
  using namespace std::chrono;
  const sys_days day{year{y} / month{mo} / std::chrono::day{d}};
  return duration_cast<nanoseconds>(day.time_since_epoch() + hours{h} + minutes{mi} + seconds{s}).count();
}

class LondonExample : public ::testing::Test {
 protected:
  Tariff t = Tariff::load(kExample);
};

TEST_F(LondonExample, ParsesAndMatchesTheZonesFile) {
  EXPECT_EQ(t.currency(), "GBP");
  EXPECT_EQ(t.minor_unit_exponent(), 2);
  EXPECT_EQ(t.default_vehicle_class(), "car");
  const auto zones =
      urbantoll::zones::ZoneSet::load(std::string(URBANTOLL_TEST_DATA) + "/zones/london-ccz/london-ccz.json");
  ASSERT_EQ(t.zone_ids(), std::vector<std::string>{"london-ccz"});
  EXPECT_EQ(zones.find(t.zone_ids()[0]), 0);
  EXPECT_EQ(t.daily_cap_minor("london-ccz", "car"), 1500);
  EXPECT_EQ(t.daily_cap_minor("london-ccz", "van"), 1500);
  EXPECT_EQ(t.entry_fee_minor("london-ccz", "car", utc(2026, 3, 10, 9)), 0);
}

TEST_F(LondonExample, WeekdayBandBoundaries) {
  // Tuesday 2026-03-10, GMT (local = UTC).
  auto b = t.band_at("london-ccz", "car", utc(2026, 3, 10, 6, 59, 59));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 10, 7));
  b = t.band_at("london-ccz", "car", utc(2026, 3, 10, 7));
  EXPECT_TRUE(b.charged);
  EXPECT_EQ(b.band, "weekday-day");
  EXPECT_EQ(b.minor_per_km, 250);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 10, 18));
  b = t.band_at("london-ccz", "car", utc(2026, 3, 10, 18));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 11, 0));  // local midnight
}

TEST_F(LondonExample, SpringDstSwitch) {
  // Sunday 2026-03-29: BST from 01:00 UTC.
  auto b = t.band_at("london-ccz", "car", utc(2026, 3, 29, 0, 30));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 29, 1));  // the switch comes before 12:00
  b = t.band_at("london-ccz", "car", utc(2026, 3, 29, 1));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 29, 11));  // 12:00 BST
  b = t.band_at("london-ccz", "car", utc(2026, 3, 29, 11));
  EXPECT_EQ(b.band, "weekend-day");
  EXPECT_EQ(b.until_utc_ns, utc(2026, 3, 29, 17));                                // 18:00 BST
  EXPECT_FALSE(t.band_at("london-ccz", "car", utc(2026, 3, 30, 5, 59)).charged);  // Monday 06:59 BST
  EXPECT_TRUE(t.band_at("london-ccz", "car", utc(2026, 3, 30, 6)).charged);       // 07:00 BST
  EXPECT_EQ(t.local_day(utc(2026, 3, 29, 23, 30)), "2026-03-30");
}

TEST_F(LondonExample, AutumnDstSwitch) {
  // Sunday 2026-10-25: GMT again from 01:00 UTC.
  auto b = t.band_at("london-ccz", "car", utc(2026, 10, 25, 0, 30));  // 01:30 BST
  EXPECT_EQ(b.until_utc_ns, utc(2026, 10, 25, 1));
  b = t.band_at("london-ccz", "car", utc(2026, 10, 25, 11, 30));  // 11:30 GMT
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 10, 25, 12));
  b = t.band_at("london-ccz", "car", utc(2026, 10, 24, 11));  // Saturday 12:00 BST
  EXPECT_TRUE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 10, 24, 17));
  EXPECT_EQ(t.local_day(utc(2026, 10, 24, 23, 30)), "2026-10-25");  // 00:30 BST
  EXPECT_EQ(t.local_day(utc(2026, 10, 25, 23, 30)), "2026-10-25");  // 23:30 GMT
}

TEST_F(LondonExample, MidnightAndHolidays) {
  auto b = t.band_at("london-ccz", "car", utc(2026, 6, 30, 20));  // Tuesday 21:00 BST
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 6, 30, 23));  // local midnight
  EXPECT_EQ(t.local_day(utc(2026, 6, 30, 23, 30)), "2026-07-01");
  // Monday 2026-05-04 is a bank holiday: weekend hours.
  b = t.band_at("london-ccz", "car", utc(2026, 5, 4, 8));  // 09:00 BST
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, utc(2026, 5, 4, 11));
  b = t.band_at("london-ccz", "car", utc(2026, 5, 4, 11, 30));
  EXPECT_EQ(b.band, "weekend-day");
  EXPECT_TRUE(t.band_at("london-ccz", "car", utc(2026, 5, 5, 8)).charged);  // the Tuesday after
}

TEST_F(LondonExample, UnknownZoneExemptAndUnknownClass) {
  auto b = t.band_at("paris-zfe", "car", utc(2026, 3, 10, 9));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, kNever);
  b = t.band_at("london-ccz", "taxi", utc(2026, 3, 10, 9));
  EXPECT_FALSE(b.charged);
  EXPECT_EQ(b.until_utc_ns, kNever);
  EXPECT_EQ(t.daily_cap_minor("london-ccz", "taxi"), std::nullopt);
  EXPECT_TRUE(t.band_at("london-ccz", "lorry", utc(2026, 3, 10, 9)).charged);  // as the default class
  EXPECT_TRUE(t.band_at("london-ccz", "", utc(2026, 3, 10, 9)).charged);
  EXPECT_TRUE(t.band_at("london-ccz", "van", utc(2026, 3, 10, 9)).charged);
}

std::string tariff_text(const std::string& zone_classes, const std::string& extra = "") {
  return R"({"currency": "EUR", "time": {"utc_offset_min": 60, "dst": "eu"}, "default_vehicle_class": "car",
    "vehicle_classes": {"car": {}, "bus": {"exempt": true}},)" +
         extra + R"("zones": {"z": {"classes": )" + zone_classes + "}}}";
}

TEST(Tariff, EntryFeeInChargingHoursAndExemptRoads) {
  const Tariff t = Tariff::parse(
      tariff_text(R"({"car": {"entry_fee_minor": 500, "bands": [{"id": "d", "days": ["weekday", "saturday"],
        "from": "08:00", "to": "20:00", "minor_per_km": 0}]}})",
                  R"("exempt_roads": {"segment_ids": ["1:0"], "highway": ["motorway"], "names": ["Quai"]},)"),
      "t.json");
  EXPECT_EQ(t.entry_fee_minor("z", "car", utc(2026, 1, 6, 8)), 500);  // 09:00 CET
  EXPECT_EQ(t.entry_fee_minor("z", "car", utc(2026, 1, 6, 6)), 0);    // 07:00 CET
  EXPECT_EQ(t.entry_fee_minor("z", "bus", utc(2026, 1, 6, 8)), 0);
  EXPECT_EQ(t.daily_cap_minor("z", "car"), std::nullopt);
  urbantoll::map::RoadSegment s;
  s.id = "1:0";
  EXPECT_TRUE(t.exempt(s));
  s.id = "1:1";
  EXPECT_FALSE(t.exempt(s));
  s.highway = "motorway";
  EXPECT_TRUE(t.exempt(s));
  s.highway = "primary";
  s.name = "Quai";
  EXPECT_TRUE(t.exempt(s));
  const Tariff copy = t;  // deep copy
  EXPECT_EQ(copy.entry_fee_minor("z", "car", utc(2026, 1, 6, 8)), 500);
}

TEST(Tariff, ValidationErrorsAreLocated) {
  const std::string band =
      R"({"id": "b", "days": ["weekday"], "from": "08:00", "to": "10:00", "minor_per_km": 10})";
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {tariff_text(R"({"car": {"bands": [)" + band + ", " + band + "]}}"),
       "t.json: /zones/z/classes/car/bands/1: band 'b' overlaps band 'b' on weekday"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["monday"], "from": "08:00", "to": "10:00", "minor_per_km": 1}]}})"),
       "t.json: /zones/z/classes/car/bands/0/days/0: 'monday' is not weekday"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["weekday"], "from": "08:00", "to": "10:00", "minor_per_km": -1}]}})"),
       "t.json: /zones/z/classes/car/bands/0/minor_per_km: negative amount -1"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["weekday"], "from": "08:00", "to": "25:00", "minor_per_km": 1}]}})"),
       "t.json: /zones/z/classes/car/bands/0/to: '25:00' is not a time HH:MM"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["weekday"], "from": "8:00", "to": "10:00", "minor_per_km": 1}]}})"),
       "t.json: /zones/z/classes/car/bands/0/from: '8:00' is not a time"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["weekday"], "from": "10:00", "to": "08:00", "minor_per_km": 1}]}})"),
       "t.json: /zones/z/classes/car/bands/0/to: not after 'from'"},
      {tariff_text(
           R"({"car": {"bands": [{"id": "b", "days": ["weekday"], "from": "08:00", "to": "10:00", "minor_per_km": 1.5}]}})"),
       "t.json: /zones/z/classes/car/bands/0/minor_per_km: not an integer"},
      {tariff_text(R"({"car": {"bands": [], "colour": "red"}})"),
       "t.json: /zones/z/classes/car/colour: unknown key"},
      {tariff_text(R"({"lorry": {"bands": []}})"),
       "t.json: /zones/z/classes/lorry: 'lorry' is not in vehicle_classes"},
      {tariff_text("{}", R"("holidays": ["2026-02-30"],)"),
       "t.json: /holidays/0: '2026-02-30' is not a date"},
      {tariff_text("{}", R"("tz": "Europe/Paris",)"), "t.json: /tz: unknown key"},
      {R"({"currency": "EURO", "time": {"utc_offset_min": 0, "dst": "none"}})",
       "t.json: /currency: 'EURO' is not an ISO 4217"},
      {R"({"currency": "JPY", "minor_unit_exponent": 2})", "t.json: /minor_unit_exponent: must be 0 for JPY"},
      {R"({"currency": "EUR", "time": {"utc_offset_min": 0, "dst": "us"}})",
       "t.json: /time/dst: 'us' is not"},
      {"{\"currency\":\n \"EUR\",,}", "t.json:2:8: not JSON"},
  };
  for (const auto& c : cases) {
    std::string what;
    try {
      (void)Tariff::parse(c.text, "t.json");
    } catch (const TariffError& e) {
      what = e.what();
    }
    EXPECT_EQ(what.rfind(c.expected, 0), 0u) << "got: " << what << "\nwanted: " << c.expected;
  }
}

TEST(Money, HalfUpRoundingMatchesIntegerArithmetic) {
  for (const std::int64_t rate : {0, 1, 7, 250, 333, 1000, 12345}) {
    for (std::int64_t d = 0; d <= 5000; ++d) {
      ASSERT_EQ(urbantoll::tariff::amount_minor(static_cast<double>(d), rate), (d * rate + 500) / 1000)
          << d << " m at " << rate;
    }
  }
  EXPECT_EQ(urbantoll::tariff::amount_minor(2.0, 250), 1);  // 0.5 -> 1
  EXPECT_EQ(urbantoll::tariff::amount_minor(1.999, 250), 0);
  EXPECT_THROW((void)urbantoll::tariff::amount_minor(-1.0, 250), std::invalid_argument);
}

}  // namespace
