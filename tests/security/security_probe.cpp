// DDS Security test peer (tests/cli/e2e_security.sh): one Fast DDS participant, with or without
// the security files of an identity (services/common/dds_security), that tries one thing a vehicle
// or an outsider should not be able to do and reports what DDS let it do:
//   security_probe --domain D [--security DIR --identity ID] [--interfaces A] [--wait S] ACTION
//   write-fix VEHICLE   create a PositionFix writer, wait for a reader, write 5 forged fixes
//   read-fix            create a PositionFix reader, count the fixes received within --wait s
// Prints one line "probe: ACTION: refused|matched N|received N ..." and exits 0 when the entity
// was created, 2 when the participant or the entity was refused, 1 on a usage error.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <stdexcept>
#include <string>
#include <thread>

#include "common/dds_security.hpp"
#include "urbantollPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using RC = eprosima::fastrtps::types::ReturnCode_t;

namespace {

struct Counter : fdds::DataReaderListener {
  void on_data_available(fdds::DataReader* r) override {
    urbantoll::dds::PositionFix fix;
    fdds::SampleInfo info;
    while (r->take_next_sample(&fix, &info) == RC::RETCODE_OK)
      if (info.valid_data) received.fetch_add(1);
  }
  std::atomic<int> received{0};
};

int usage() {
  std::fprintf(stderr,
               "usage: security_probe --domain D [--security DIR --identity ID] [--interfaces A] [--wait S] "
               "write-fix VEHICLE | read-fix\n");
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  double wait_s = 5.0;
  urbantoll::service::SecurityOptions security;
  std::string interfaces, action, vehicle;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--domain" && has_value)
      domain = std::atoi(argv[++i]);
    else if (a == "--security" && has_value)
      security.dir = argv[++i];
    else if (a == "--identity" && has_value)
      security.identity = argv[++i];
    else if (a == "--interfaces" && has_value)
      interfaces = argv[++i];
    else if (a == "--wait" && has_value)
      wait_s = std::atof(argv[++i]);
    else if (action.empty())
      action = a;
    else if (vehicle.empty())
      vehicle = a;
    else
      return usage();
  }
  if (action != "read-fix" && !(action == "write-fix" && !vehicle.empty())) return usage();

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = factory->get_default_participant_qos();
  pq.name("urbantoll-security-probe");
  try {
    urbantoll::service::apply_interfaces(interfaces, domain, pq);
    urbantoll::service::apply_security(security, pq);
  } catch (const std::exception& e) {
    std::printf("probe: %s: refused: %s\n", action.c_str(), e.what());
    return 2;
  }
  fdds::DomainParticipant* p = factory->create_participant(static_cast<fdds::DomainId_t>(domain), pq);
  if (!p) {
    std::printf("probe: %s: refused: participant not created\n", action.c_str());
    return 2;
  }
  fdds::TypeSupport type(new urbantoll::dds::PositionFixPubSubType());
  type.register_type(p);
  fdds::Topic* topic =
      p->create_topic("urbantoll/PositionFix", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  int rc = 0;
  Counter counter;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  if (action == "write-fix") {
    fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    fdds::DataWriter* w = topic && pub ? pub->create_datawriter(topic, q) : nullptr;
    if (!w) {
      std::printf("probe: write-fix: refused: no PositionFix writer (access control)\n");
      rc = 2;
    } else {
      fdds::PublicationMatchedStatus s;
      while (std::chrono::steady_clock::now() < deadline &&
             (w->get_publication_matched_status(s) != RC::RETCODE_OK || s.current_count == 0))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      int written = 0;
      for (unsigned long long seq = 1; seq <= 5; ++seq) {
        urbantoll::dds::PositionFix fix;
        fix.vehicle_id(vehicle);
        fix.sequence_number(seq);
        if (w->write(&fix)) ++written;
      }
      w->get_publication_matched_status(s);
      std::printf("probe: write-fix: created, matched %d reader(s), wrote %d forged fixes for %s\n",
                  s.current_count, written, vehicle.c_str());
    }
  } else {
    fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_instances = 1000;
    q.resource_limits().max_samples_per_instance = 10000;
    q.resource_limits().max_samples = 1000 * 10000;
    fdds::DataReader* r = topic && sub ? sub->create_datareader(topic, q, &counter) : nullptr;
    if (!r) {
      std::printf("probe: read-fix: refused: no PositionFix reader (access control)\n");
      rc = 2;
    } else {
      int matched = 0;
      while (std::chrono::steady_clock::now() < deadline) {
        fdds::SubscriptionMatchedStatus s;
        if (r->get_subscription_matched_status(s) == RC::RETCODE_OK)
          matched = std::max(matched, s.total_count);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      std::printf("probe: read-fix: created, matched %d writer(s), received %d fixes\n", matched,
                  counter.received.load());
    }
  }
  std::fflush(stdout);
  p->delete_contained_entities();
  factory->delete_participant(p);
  return rc;
}
