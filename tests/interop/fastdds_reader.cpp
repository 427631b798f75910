// Interoperability test peer: a minimal Fast DDS 2.9 reader of "urbantoll/GnssEpoch" (types from
// fastddsgen, urbantoll::proto) that checks every field of the synthetic samples the Cyclone DDS
// publisher sends (synthetic.h) and, with --echo, answers each epoch with a PositionFix (status 2),
// so the Cyclone side's fix path is exercised too. Exit 0 when N distinct samples arrived, all exact.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <set>
#include <string>
#include <utility>

#include "synthetic.h"
#include "urbantollPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;

namespace {

int errors = 0;

template <typename T>
void expect_eq(const char* what, const T& got, const T& want, const std::string& where) {
  if (got == want) return;
  if (++errors <= 20)
    std::fprintf(stderr, "fastdds_reader: %s: %s = %.17g, expected %.17g\n", where.c_str(), what,
                 static_cast<double>(got), static_cast<double>(want));
}

// Checks one sample against synthetic.h; returns the vehicle index or -1.
long check_sample(const urbantoll::dds::GnssEpoch& s, const std::string& prefix) {
  const std::string id = s.vehicle_id().to_string();
  if (id.compare(0, prefix.size(), prefix) != 0) {
    ++errors;
    std::fprintf(stderr, "fastdds_reader: unexpected vehicle id '%s'\n", id.c_str());
    return -1;
  }
  char* end = nullptr;
  const unsigned long v = std::strtoul(id.c_str() + prefix.size(), &end, 10);
  const uint64_t seq = s.sequence_number();
  const std::string where = id + "#" + std::to_string(seq);
  const synth_epoch e = synth_make_epoch(static_cast<uint32_t>(v), seq);
  expect_eq("gps_week", s.gps_week(), e.gps_week, where);
  expect_eq("gps_tow_s", s.gps_tow_s(), e.gps_tow_s, where);
  expect_eq("stamp_s", s.stamp_s(), e.stamp_s, where);
  expect_eq("sent_time_s", s.sent_time_s(), e.sent_time_s, where);
  expect_eq("sats.size", static_cast<uint32_t>(s.sats().size()), e.nsats, where);
  for (uint32_t j = 0; j < e.nsats && j < s.sats().size(); ++j) {
    const auto& g = s.sats()[j];
    const synth_sat o = synth_make_sat(static_cast<uint32_t>(v), seq, j);
    const std::string w = where + " sat " + std::to_string(j);
    expect_eq("system", g.system(), o.system, w);
    expect_eq("prn", g.prn(), o.prn, w);
    expect_eq("pseudorange_m", g.pseudorange_m(), o.pseudorange_m, w);
    expect_eq("carrier_cycles", g.carrier_cycles(), o.carrier_cycles, w);
    expect_eq("doppler_hz", g.doppler_hz(), o.doppler_hz, w);
    expect_eq("cn0_dbhz", g.cn0_dbhz(), o.cn0_dbhz, w);
    expect_eq("lli", g.lli(), o.lli, w);
    expect_eq("glonass_channel", static_cast<int>(static_cast<signed char>(g.glonass_channel())),
              static_cast<int>(o.glonass_channel), w);
    expect_eq("has_sat_position", static_cast<int>(g.has_sat_position()), o.has_sat_position, w);
    expect_eq("corrected", static_cast<int>(g.corrected()), o.corrected, w);
    expect_eq("sat_x_m", g.sat_x_m(), o.sat_x_m, w);
    expect_eq("sat_y_m", g.sat_y_m(), o.sat_y_m, w);
    expect_eq("sat_z_m", g.sat_z_m(), o.sat_z_m, w);
    expect_eq("range_variance_m2", g.range_variance_m2(), o.range_variance_m2, w);
  }
  expect_eq("odom.valid", static_cast<int>(s.odom().valid()), e.odom_valid, where);
  expect_eq("odom.speed_mps", s.odom().speed_mps(), e.speed_mps, where);
  expect_eq("odom.yaw_rate_radps", s.odom().yaw_rate_radps(), e.yaw_rate_radps, where);
  return static_cast<long>(v);
}

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: fastdds_reader --expect N [--domain D] [--prefix P] [--timeout S] [--echo]\n"
               "         [--dump] (print the samples instead of checking the synthetic values)\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  long expect = 0;
  int domain = 0;
  double timeout_s = 60;
  bool echo = false;
  bool dump = false;
  std::string prefix = "cyc-";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--expect")
      expect = std::atol(value());
    else if (a == "--domain")
      domain = std::atoi(value());
    else if (a == "--prefix")
      prefix = value();
    else if (a == "--timeout")
      timeout_s = std::atof(value());
    else if (a == "--echo")
      echo = true;
    else if (a == "--dump")
      dump = true;
    else
      usage();
  }
  if (expect <= 0) usage();

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
  if (!participant) return 3;
  fdds::TypeSupport epoch_type(new urbantoll::dds::GnssEpochPubSubType());
  fdds::TypeSupport fix_type(new urbantoll::dds::PositionFixPubSubType());
  epoch_type.register_type(participant);
  fix_type.register_type(participant);
  fdds::Topic* epoch_topic =
      participant->create_topic("urbantoll/GnssEpoch", epoch_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* fix_topic =
      participant->create_topic("urbantoll/PositionFix", fix_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::Publisher* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataReader* reader = sub->create_datareader(epoch_topic, rq);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataWriter* writer = echo ? pub->create_datawriter(fix_topic, wq) : nullptr;
  if (!reader || (echo && !writer)) return 3;

  std::set<std::pair<long, uint64_t>> seen;
  long duplicates = 0;
  urbantoll::dds::GnssEpoch sample;
  urbantoll::dds::PositionFix fix;
  fdds::SampleInfo info;
  const auto start = std::chrono::steady_clock::now();
  bool first = true;
  while (static_cast<long>(seen.size()) < expect) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > timeout_s) break;
    reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 200000000));
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (first) {
        first = false;
        std::fprintf(stderr, "fastdds_reader: first sample after %.2f s\n", elapsed);
      }
      long v = 0;
      if (dump) {
        std::printf("epoch %s %llu %d %.7f %zu\n", sample.vehicle_id().c_str(),
                    static_cast<unsigned long long>(sample.sequence_number()), sample.gps_week(),
                    sample.gps_tow_s(), sample.sats().size());
        for (const auto& o : sample.sats())
          std::printf("sat %u %u %.3f %.3f %.3f %.3f %u %d\n", o.system(), o.prn(), o.pseudorange_m(),
                      o.carrier_cycles(), o.doppler_hz(), static_cast<double>(o.cn0_dbhz()), o.lli(),
                      static_cast<int>(static_cast<signed char>(o.glonass_channel())));
        v = std::strtol(sample.vehicle_id().c_str() + std::min(prefix.size(), sample.vehicle_id().size()),
                        nullptr, 10);
      } else {
        v = check_sample(sample, prefix);
      }
      if (v < 0) continue;
      if (!seen.insert({v, sample.sequence_number()}).second) {
        ++duplicates;
        continue;
      }
      if (writer) {
        fix = urbantoll::dds::PositionFix{};
        fix.vehicle_id(sample.vehicle_id());
        fix.sequence_number(sample.sequence_number());
        fix.gps_week(sample.gps_week());
        fix.gps_tow_s(sample.gps_tow_s());
        fix.stamp_s(sample.stamp_s());
        fix.status(2);
        fix.epoch_sent_time_s(sample.sent_time_s());
        writer->write(&fix);
      }
    }
  }
  if (writer) writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(3, 0));
  std::printf("fastdds_reader: received %zu of %ld samples, %d value errors, %ld duplicates\n", seen.size(),
              expect, errors, duplicates);
  std::fflush(stdout);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return static_cast<long>(seen.size()) == expect && errors == 0 ? 0 : 1;
}
