// Tests of the navigation-data sky check: a merged broadcast file suits Paris, a Hong Kong station
// file used in Paris lacks satellites above the horizon, and a time outside the data is an error.
#include <gtest/gtest.h>

#include "gnss/core/constants.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "sim/simulator/sky_check.hpp"

namespace urbantoll::sim {
namespace {

const std::string kData = URBANTOLL_TEST_DATA;
const gnss::Geodetic kParis{48.8566 * gnss::kDegToRad, 2.3522 * gnss::kDegToRad, 80.0};

struct Nav {
  gnss::NavStore store;
  std::vector<gnss::KeplerEphemeris> kepler;
};

Nav load(const std::string& path) {
  Nav n;
  const auto c = gnss::parse_rinex_nav_file(path);
  for (const auto& e : c.kepler) {
    n.store.add(e);
    n.kepler.push_back(e);
  }
  return n;
}

TEST(SimSkyCheck, MergedFileSuitsAnyCity) {
  const Nav n = load(kData + "/rtklib-static-2005/brdc1820.10n");
  const auto start = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 3, 0, 0.0});
  const SkyReport r = check_sky(n.store, n.kepler, 0x1F, kParis, start, 900.0);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  EXPECT_GE(r.min_visible, 7);
}

TEST(SimSkyCheck, StationFileFarAwayWarns) {
  const Nav n = load(kData + "/urbannav-hk-tst-2019-drive/hksc1180.19n");
  const auto start = gnss::GpsTime::from_civil(gnss::CivilTime{2019, 4, 28, 12, 50, 0.0});
  const SkyReport r = check_sky(n.store, n.kepler, 0x1F, kParis, start, 600.0);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("station"), std::string::npos);
}

TEST(SimSkyCheck, NoSatelliteAtAllIsAnError) {
  const Nav n = load(kData + "/rtklib-static-2005/brdc1820.10n");
  const auto start = gnss::GpsTime::from_civil(gnss::CivilTime{2015, 1, 1, 0, 0, 0.0});
  EXPECT_THROW(check_sky(n.store, n.kepler, 0x1F, kParis, start, 60.0), std::runtime_error);
}

}  // namespace
}  // namespace urbantoll::sim
