// server::EpochProcessor alone: epochs of the real Hong Kong 2019 drive through validation,
// admission, the per-vehicle time and order checks, the writer rule, the vehicle limit, the
// check of sender-supplied satellite positions, the store, and eviction. The store and the fix
// output are fakes; the writer directory, ephemeris book, metrics and logs are the real ones.
#include "server/epoch_processor.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "server/fix_record.hpp"
#include "service_test_support.hpp"

namespace urbantoll::server {
namespace {

using service::EpochRejection;
using test::drive_epochs;
using test::drive_sample;
using test::writer;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

class EpochProcessorTest : public ::testing::Test {
 protected:
  test::ProcessorRig rig;
};

TEST_F(EpochProcessorTest, AcceptedEpochsAppendOneRowEach) {
  constexpr std::size_t kEpochs = 20;
  for (std::size_t i = 0; i < kEpochs; ++i)
    ASSERT_EQ(rig.send(drive_sample("veh-a", i + 1, i)), EpochRejection::None);
  ASSERT_EQ(rig.store.rows.size(), kEpochs);
  std::size_t positioned = 0;
  for (std::size_t i = 0; i < kEpochs; ++i) {
    const store::FixRecord& r = rig.store.rows[i];
    EXPECT_EQ(r.vehicle, "veh-a");
    EXPECT_EQ(r.seq, i + 1);
    EXPECT_EQ(r.time_ns, store_time_ns(drive_epochs()[i])) << i;
    EXPECT_EQ(r.week, drive_epochs()[i].time.week());
    EXPECT_NE(r.status, "rejected");
    if (r.status != "none") ++positioned;
  }
  EXPECT_GE(positioned, kEpochs * 3 / 4) << "the drive's epochs are positioned with its ephemerides";
  EXPECT_EQ(rig.metrics.rejected_total(), 0u);
  EXPECT_EQ(rig.metrics.epochs_late.load(), 0u);
  EXPECT_EQ(rig.metrics.sequence_restarts.load(), 0u);
}

TEST_F(EpochProcessorTest, VehicleCountRisesOnlyWithTheFirstAcceptedEpoch) {
  dds::GnssEpoch bad = drive_sample("veh-a", 1, 0);
  bad.sats()[0].pseudorange_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(rig.send(bad), EpochRejection::BadRange);
  EXPECT_EQ(rig.tracked.load(), 0u);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1)), EpochRejection::None);
  EXPECT_EQ(rig.tracked.load(), 1u);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 3, 2)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 4, 3)), EpochRejection::None);
  EXPECT_EQ(rig.tracked.load(), 1u);
  EXPECT_EQ(rig.proc().vehicles().size(), 1u);
  EXPECT_EQ(rig.send(drive_sample("veh-b", 1, 0)), EpochRejection::None);
  EXPECT_EQ(rig.tracked.load(), 2u);
}

TEST_F(EpochProcessorTest, RejectedEpochCreatesNoVehicleAndStoresNothing) {
  dds::GnssEpoch bad_id = drive_sample("veh-a", 1, 0);
  bad_id.vehicle_id("veh a");
  dds::GnssEpoch nan_range = drive_sample("veh-b", 1, 0);
  nan_range.sats()[3].pseudorange_m(std::numeric_limits<double>::quiet_NaN());
  dds::GnssEpoch week0 = drive_sample("veh-c", 1, 0);
  week0.gps_week(0);

  EXPECT_EQ(rig.send(bad_id), EpochRejection::BadVehicleId);
  EXPECT_EQ(rig.send(nan_range), EpochRejection::BadRange);
  EXPECT_EQ(rig.send(week0), EpochRejection::BadTime);
  EXPECT_EQ(rig.rejected(EpochRejection::BadVehicleId), 1u);
  EXPECT_EQ(rig.rejected(EpochRejection::BadRange), 1u);
  EXPECT_EQ(rig.rejected(EpochRejection::BadTime), 1u);
  EXPECT_EQ(rig.metrics.rejected_total(), 3u);
  EXPECT_TRUE(rig.store.rows.empty());
  EXPECT_EQ(rig.proc().vehicles().size(), 0u);
  EXPECT_EQ(rig.tracked.load(), 0u);
}

TEST_F(EpochProcessorTest, SameTimeIsDuplicateOrOutOfOrderBySequence) {
  ASSERT_EQ(rig.send(drive_sample("veh-a", 5, 0)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 5, 0)), EpochRejection::Duplicate);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 6, 0)), EpochRejection::Duplicate);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 4, 0)), EpochRejection::OutOfOrder);
  EXPECT_EQ(rig.store.rows.size(), 1u);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 6, 1)), EpochRejection::None);  // time moved on
}

TEST_F(EpochProcessorTest, SequenceRestartWithTimeMovingOnIsAccepted) {
  ASSERT_EQ(rig.send(drive_sample("veh-a", 41, 0)), EpochRejection::None);
  ASSERT_EQ(rig.send(drive_sample("veh-a", 42, 1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 2)), EpochRejection::None);  // the unit rebooted
  EXPECT_EQ(rig.metrics.sequence_restarts.load(), 1u);
  EXPECT_EQ(rig.store.rows.back().seq, 1u);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 3)), EpochRejection::None);
  EXPECT_EQ(rig.metrics.sequence_restarts.load(), 1u);
  EXPECT_EQ(rig.metrics.epochs_late.load(), 0u);
}

TEST_F(EpochProcessorTest, OlderEpochIsStoredAsLateAndTheNextNewerOneStillPasses) {
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0)), EpochRejection::None);
  ASSERT_EQ(rig.send(drive_sample("veh-a", 3, 2)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1)), EpochRejection::None);  // re-sent after a restart
  EXPECT_EQ(rig.metrics.epochs_late.load(), 1u);
  EXPECT_EQ(rig.store.rows.back().time_ns, store_time_ns(drive_epochs()[1]));
  EXPECT_EQ(rig.store.rows.back().seq, 2u);
  // The late epoch did not move the vehicle's newest time: epoch 2 is still its newest.
  EXPECT_EQ(rig.send(drive_sample("veh-a", 3, 2)), EpochRejection::Duplicate);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 4, 3)), EpochRejection::None);
  EXPECT_EQ(rig.metrics.epochs_late.load(), 1u);
  EXPECT_EQ(rig.metrics.sequence_restarts.load(), 0u);
  EXPECT_EQ(rig.store.rows.size(), 4u);
}

TEST_F(EpochProcessorTest, EpochJumpingAheadOfItsVehicleBeyondTheWindowIsRefused) {
  rig.ctx.time_window_s = 60;
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), {}, t0), EpochRejection::None);
  // 100 s of server time later: up to 100 + 60 s ahead of the vehicle's last epoch is accepted.
  const Clock::time_point t1 = t0 + 100s;
  EXPECT_EQ(rig.send(test::shifted(drive_sample("veh-a", 2, 0), 170), {}, t1),
            EpochRejection::TimeOutOfWindow);
  EXPECT_EQ(rig.send(test::shifted(drive_sample("veh-a", 2, 0), 150), {}, t1), EpochRejection::None);
  // Older than the vehicle's newest by more than the window: refused as well.
  EXPECT_EQ(rig.send(test::shifted(drive_sample("veh-a", 3, 0), -61), {}, t1),
            EpochRejection::TimeOutOfWindow);
  EXPECT_EQ(rig.rejected(EpochRejection::TimeOutOfWindow), 2u);
}

TEST_F(EpochProcessorTest, OneVehiclesTimeDoesNotShutOutAnother) {
  rig.ctx.time_window_s = 60;
  // veh-a claims the server's present (allowed: within the clock + window), veh-b replays 2019.
  dds::GnssEpoch now = drive_sample("veh-a", 1, 0);
  {
    gnss::ObsEpoch e = drive_epochs()[0];
    e.time = service::from_gps_seconds(std::floor(test::gps_now_s()));
    service::to_dds("veh-a", 1, e, 0.0, now);
  }
  ASSERT_EQ(rig.send(now), EpochRejection::None);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ(rig.send(drive_sample("veh-b", i + 1, i)), EpochRejection::None) << i;
  // veh-a jumping far ahead of its own epochs does not affect veh-b either.
  EXPECT_EQ(rig.send(test::shifted(now, 3600), {}), EpochRejection::TimeOutOfWindow);
  EXPECT_EQ(rig.send(drive_sample("veh-b", 6, 5)), EpochRejection::None);
}

TEST_F(EpochProcessorTest, EpochPastTheServerClockPlusWindowIsRefused) {
  const double future_s = test::gps_now_s() + 2 * rig.ctx.time_window_s;
  gnss::ObsEpoch e = drive_epochs()[0];
  e.time = service::from_gps_seconds(std::floor(future_s));
  dds::GnssEpoch s;
  service::to_dds("veh-a", 1, e, 0.0, s);
  EXPECT_EQ(rig.send(s), EpochRejection::TimeOutOfWindow);
  // The same with the week of the brief's example: the drive's week + 520 (year 2029).
  dds::GnssEpoch far = drive_sample("veh-b", 1, 0);
  far.gps_week(far.gps_week() + 520);
  if (test::gps_now_s() + rig.ctx.time_window_s < (far.gps_week() * 604800.0)) {
    EXPECT_EQ(rig.send(far), EpochRejection::TimeOutOfWindow);
  }
  // A data-set stamp past the server clock + window is a bad time.
  dds::GnssEpoch stamp = drive_sample("veh-c", 1, 0);
  stamp.gps_week(-1);
  stamp.gps_tow_s(future_s);
  stamp.stamp_s(future_s);
  EXPECT_EQ(rig.send(stamp), EpochRejection::BadTime);
  EXPECT_EQ(rig.proc().vehicles().size(), 0u);
}

TEST_F(EpochProcessorTest, WriterNamingTheVehicleIsAcceptedOneNamingOthersIsNot) {
  rig.writers.record(writer(1), {"veh-a", "veh-b"});
  rig.writers.record(writer(2), {"veh-x"});
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-c", 1, 0), writer(1)), EpochRejection::WriterMismatch);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::WriterMismatch);
  EXPECT_EQ(rig.send(drive_sample("veh-b", 1, 0), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.tracked.load(), 2u);
}

// Secured, partitions come from signed permissions: a second writer naming the vehicle (a restarted
// gateway whose old writer has not left discovery yet) is accepted. Unsecured, anyone may name any
// partition: the vehicle stays bound to the live writer that spoke for it first.
TEST_F(EpochProcessorTest, SecondWriterNamingTheVehicleIsAcceptedOnlyWhenSecured) {
  rig.writers.record(writer(1), {"veh-a"});
  rig.writers.record(writer(2), {"veh-a"});
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::WriterMismatch);
  rig.ctx.secure = true;
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::None);
}

TEST_F(EpochProcessorTest, WriterWithoutPartitionsCannotTakeOverANamedWritersVehicle) {
  rig.writers.record(writer(1), {"veh-a"});
  rig.writers.record(writer(2), {});
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::WriterMismatch);
  rig.writers.remove(writer(1));
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::None);
}

TEST_F(EpochProcessorTest, SecuredWriterWithoutPartitionsIsRefused) {
  rig.ctx.secure = true;
  rig.writers.record(writer(1), {});
  rig.writers.record(writer(2), {"veh-a"});
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::WriterMismatch);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(9)), EpochRejection::WriterMismatch);  // unknown
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(2)), EpochRejection::None);
}

// A replay that exits at once leaves discovery while its epochs still wait in the shard queue
// (cli.e2e_security: 19 of 20 refused writer_mismatch under load): the departed writer's
// partitions judge them for kDepartedGrace, but it no longer binds a vehicle unsecured.
TEST_F(EpochProcessorTest, DepartedWritersEpochsStillInTheQueueAreJudgedByItsPartitions) {
  rig.ctx.secure = true;
  rig.writers.record(writer(1), {"veh-a"});
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::None);
  const auto left = server::WriterDirectory::Clock::now();
  rig.writers.remove(writer(1), left);
  EXPECT_FALSE(rig.writers.alive(writer(1)));
  EXPECT_EQ(rig.writers.size(), 0u);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-b", 1, 0), writer(1)), EpochRejection::WriterMismatch);
  const auto later = left + server::kDepartedGrace + std::chrono::seconds(1);
  EXPECT_EQ(rig.writers.names(writer(1), "veh-a", later), server::WriterDirectory::Partitions::Unknown);
  EXPECT_FALSE(rig.writers.known(writer(1), later));
  // The same writer back in discovery is live again.
  rig.writers.record(writer(1), {"veh-a"});
  EXPECT_TRUE(rig.writers.alive(writer(1)));
  EXPECT_EQ(rig.writers.size(), 1u);
}

TEST(WriterDirectory, DepartedWritersAreForgottenAfterTheGraceOrBeyondTheCap) {
  server::WriterDirectory d{"t"};
  const auto t0 = server::WriterDirectory::Clock::now();
  for (std::size_t i = 0; i < server::kMaxDeparted + 2; ++i) {
    server::WriterKey k{};
    k[0] = static_cast<std::uint8_t>(i & 0xff);
    k[1] = static_cast<std::uint8_t>(i >> 8);
    d.record(k, {"v"});
    d.remove(k, t0 + std::chrono::milliseconds(i));
  }
  server::WriterKey first{};
  EXPECT_FALSE(d.known(first, t0 + std::chrono::seconds(1))) << "the oldest beyond the cap is forgotten";
  server::WriterKey last{};
  last[0] = static_cast<std::uint8_t>((server::kMaxDeparted + 1) & 0xff);
  last[1] = static_cast<std::uint8_t>((server::kMaxDeparted + 1) >> 8);
  EXPECT_TRUE(d.known(last, t0 + std::chrono::seconds(1)));
  EXPECT_EQ(d.size(), 0u);
  // One more departure past the grace sweeps them all.
  server::WriterKey late{};
  late[2] = 1;
  d.record(late, {});
  d.remove(late, t0 + server::kDepartedGrace + std::chrono::seconds(10));
  EXPECT_FALSE(d.known(last, t0 + server::kDepartedGrace + std::chrono::seconds(10)));
  EXPECT_TRUE(d.known(late, t0 + server::kDepartedGrace + std::chrono::seconds(10)));
}

TEST_F(EpochProcessorTest, UnsecuredWriterWithoutPartitionsSpeaksForAnUnboundVehicle) {
  rig.writers.record(writer(1), {});
  rig.writers.record(writer(2), {""});  // the default partition named explicitly: no partition
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), writer(1)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::WriterMismatch)
      << "veh-a is bound to writer 1, which is alive";
  EXPECT_EQ(rig.send(drive_sample("veh-b", 1, 0), writer(2)), EpochRejection::None);
  rig.writers.remove(writer(1));
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1), writer(2)), EpochRejection::None);
  // Now bound to writer 2: writer 1 coming back does not speak for it.
  rig.writers.record(writer(1), {});
  EXPECT_EQ(rig.send(drive_sample("veh-a", 3, 2), writer(1)), EpochRejection::WriterMismatch);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 3, 2), writer(2)), EpochRejection::None);
}

TEST_F(EpochProcessorTest, NewVehicleBeyondTheLimitIsRefused) {
  rig.ctx.max_vehicles = 2;
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-b", 1, 0)), EpochRejection::None);
  EXPECT_EQ(rig.send(drive_sample("veh-c", 1, 0)), EpochRejection::VehicleLimit);
  EXPECT_EQ(rig.send(drive_sample("veh-a", 2, 1)), EpochRejection::None);
  EXPECT_EQ(rig.tracked.load(), 2u);
  EXPECT_EQ(rig.proc().vehicles().size(), 2u);
}

/// Epoch 0 of the drive with a position on each GPS satellite: its broadcast one moved by `off_m`.
dds::GnssEpoch with_sender_positions(double off_m) {
  gnss::ObsEpoch e = drive_epochs()[0];
  int positioned = 0;
  for (auto& o : e.sats) {
    if (o.sat.system != gnss::GnssSystem::Gps || o.pseudorange_m <= 0) continue;
    const auto st =
        test::drive_nav().state(o.sat, e.time + (-o.pseudorange_m / gnss::kSpeedOfLight_mps), true);
    if (!st) continue;
    o.has_sat_position = true;
    o.sat_position_m = st->position_m + Eigen::Vector3d(off_m, 0, 0);
    ++positioned;
  }
  EXPECT_GE(positioned, 4);
  dds::GnssEpoch s;
  service::to_dds("veh-a", 1, e, 0.0, s);
  return s;
}

TEST_F(EpochProcessorTest, SenderPositionsFarFromTheEphemeridesAreImplausible) {
  EXPECT_EQ(rig.send(with_sender_positions(5000.0)), EpochRejection::ImplausibleSatellite);
  EXPECT_EQ(rig.proc().vehicles().size(), 0u);
  EXPECT_EQ(rig.send(with_sender_positions(0.0)), EpochRejection::None);  // the broadcast ones pass
}

TEST_F(EpochProcessorTest, IdleVehicleIsEvictedOnlyOnceItsLastRowIsAnswered) {
  rig.ctx.idle_timeout_s = 0.05;
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), {}, t0), EpochRejection::None);        // ticket 1
  ASSERT_EQ(rig.send(drive_sample("veh-b", 1, 0), {}, t0), EpochRejection::None);        // ticket 2
  ASSERT_EQ(rig.send(drive_sample("veh-c", 1, 0), {}, t0 + 10s), EpochRejection::None);  // heard later
  ASSERT_EQ(rig.tracked.load(), 3u);

  rig.store.answered_upto = 1;
  rig.proc().tick(t0 + 2s);
  EXPECT_EQ(rig.output.forgotten, (std::vector<std::string>{"veh-a"}));
  EXPECT_EQ(rig.metrics.vehicles_evicted.load(), 1u);
  EXPECT_EQ(rig.tracked.load(), 2u);
  EXPECT_EQ(rig.proc().vehicles().size(), 2u);

  rig.store.answered_upto = 3;
  rig.proc().tick(t0 + 4s);
  EXPECT_EQ(rig.output.forgotten, (std::vector<std::string>{"veh-a", "veh-b"}));
  EXPECT_EQ(rig.metrics.vehicles_evicted.load(), 2u);
  EXPECT_EQ(rig.tracked.load(), 1u) << "veh-c was heard within the timeout";
  EXPECT_EQ(rig.proc().vehicles().size(), 1u);
}

TEST_F(EpochProcessorTest, EvictedVehicleComesBackAfresh) {
  rig.ctx.idle_timeout_s = 0.05;
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), {}, t0), EpochRejection::None);
  ASSERT_EQ(rig.send(drive_sample("veh-a", 2, 1), {}, t0), EpochRejection::None);
  rig.store.answered_upto = 2;
  rig.proc().tick(t0 + 2s);
  ASSERT_EQ(rig.tracked.load(), 0u);
  // Its first epoch again is a first epoch, not a late one.
  EXPECT_EQ(rig.send(drive_sample("veh-a", 1, 0), {}, t0 + 3s), EpochRejection::None);
  EXPECT_EQ(rig.metrics.epochs_late.load(), 0u);
  EXPECT_EQ(rig.tracked.load(), 1u);
  EXPECT_EQ(rig.output.forgotten.size(), 1u);
}

TEST_F(EpochProcessorTest, NoEvictionWithoutTimeout) {
  rig.ctx.idle_timeout_s = 0;
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(rig.send(drive_sample("veh-a", 1, 0), {}, t0), EpochRejection::None);
  rig.store.answered_upto = 1;
  rig.proc().tick(t0 + 3600s);
  EXPECT_EQ(rig.tracked.load(), 1u);
  EXPECT_TRUE(rig.output.forgotten.empty());
}

}  // namespace
}  // namespace urbantoll::server
