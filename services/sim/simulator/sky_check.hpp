// Whether the navigation data suit the run's place and time: satellites above the horizon with valid
// records, and those the file knows but has no valid record for then (a station's file holds few).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gnss/ephemeris/broadcast_records.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::sim {

struct SkyReport {
  std::vector<std::string> warnings;
  int min_visible = 0;  // satellites above the horizon with a valid record, over the samples
  int max_visible = 0;
};

/// Samples the run (start, every 300 s, end). all_kepler: every Kepler record read (for the
/// satellites without a valid record, extrapolated from their nearest record to tell whether they
/// would be above the horizon). Throws std::runtime_error when no satellite is above the horizon
/// at any sample (wrong time or wrong file).
SkyReport check_sky(const gnss::NavStore& nav, std::span<const gnss::KeplerEphemeris> all_kepler,
                    std::uint32_t system_mask, const gnss::Geodetic& origin, const gnss::GpsTime& start,
                    double duration_s);

}  // namespace urbantoll::sim
