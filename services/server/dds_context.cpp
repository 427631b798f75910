#include "server/dds_context.hpp"

#include <spdlog/spdlog.h>
#include <urbantollPubSubTypes.h>

#include <algorithm>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <stdexcept>

namespace urbantoll::server {

namespace fdds = eprosima::fastdds::dds;
using RC = eprosima::fastrtps::types::ReturnCode_t;

fdds::DataReaderQos epoch_reader_qos(std::size_t max_vehicles) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // Deep per-vehicle history: a keep-last 100 history lost samples during a 37 ms stall at 20k
  // epochs/s (issue 3). Instances are vehicles: the default of 10 would cap the fleet at 10.
  // Fast DDS wants max_samples unlimited or >= max_instances * max_samples_per_instance.
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 2000;
  q.resource_limits().max_samples = fdds::LENGTH_UNLIMITED;
  q.resource_limits().max_instances =
      static_cast<std::int32_t>(std::min<std::size_t>(max_vehicles * kReaderInstancesPerVehicle, 10000000));
  q.resource_limits().max_samples_per_instance = 2000;
  q.resource_limits().allocated_samples = 1000;
  return q;
}

fdds::DataReaderQos ephemeris_reader_qos() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;  // late joiners get the current set
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = fdds::LENGTH_UNLIMITED;
  q.resource_limits().max_instances = 20000;  // instances are (system, prn, issue of data)
  q.resource_limits().max_samples_per_instance = 16;
  q.resource_limits().allocated_samples = 256;
  // No data sharing: with it, a replay's keep-last-1 ephemeris writer failed write() after a few
  // records against this keep-all reader (same host, Fast DDS 2.9.1); over SHM/UDP it works.
  q.data_sharing().off();
  return q;
}

fdds::DataWriterQos fix_writer_qos() {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // 1000 unacknowledged fixes per vehicle (100 s of a 10 Hz receiver) stay resendable: keep-last
  // 100 overwrote fixes a replay at full speed had not acknowledged yet (93-1979 lost per run).
  // A volatile writer frees a fix once every reader acknowledged it, so the depth costs memory
  // only while a reader lags; write() never blocks a worker.
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1000;
  q.resource_limits().max_samples = fdds::LENGTH_UNLIMITED;
  q.resource_limits().max_instances = 200000;
  q.resource_limits().max_samples_per_instance = 1000;
  // Fast DDS 2.9 sizes each matched reader's list of changes from allocated_samples and grows it
  // one element at a time beyond (a copy of the whole list per write while a reader lags): room
  // for 20000 unacknowledged fixes up front; payloads allocated on demand and reused.
  q.resource_limits().allocated_samples = 20000;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

fdds::DataWriterQos charge_writer_qos() {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // A vehicle completes a charge record at most every few seconds (zone exit, band boundary,
  // trip close): 100 unacknowledged per vehicle is minutes of a lagging reader. The store, not
  // DDS, is the record; a reader that missed events reads them through the audit.
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 100;
  q.resource_limits().max_samples = fdds::LENGTH_UNLIMITED;
  q.resource_limits().max_instances = 200000;
  q.resource_limits().max_samples_per_instance = 100;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

namespace {

template <class T>
T* check(T* p, const std::string& what) {
  if (!p) throw std::runtime_error("DDS: cannot create " + what);
  return p;
}

// TypeSupport takes ownership of a raw pointer; hand it over from a unique_ptr at once.
template <class T>
fdds::TypeSupport type_support() {
  auto t = std::make_unique<T>();
  return fdds::TypeSupport(t.release());
}

fdds::Topic* make_topic(fdds::DomainParticipant* p, const char* name, fdds::TypeSupport type) {
  if (type.register_type(p) != RC::RETCODE_OK) throw std::runtime_error("DDS: cannot register type");
  return check(p->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
               std::string("topic ") + name);
}

}  // namespace

DdsContext::DdsContext(const DdsContextOptions& options) {
  const int domain = options.domain;
  const std::string& profile_file = options.profile_file;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const bool profiles = !profile_file.empty();
  if (profiles && factory->load_XML_profiles_file(profile_file) != RC::RETCODE_OK)
    throw std::runtime_error("DDS: cannot load XML profiles " + profile_file);
  // The listener gets discovery events only (those are not masked); no status of the contained
  // entities falls through to it.
  const fdds::StatusMask mask = fdds::StatusMask::none();
  fdds::DomainParticipantQos pq;
  if (profiles) {
    if (factory->get_participant_qos_from_profile(kParticipantProfile, pq) != RC::RETCODE_OK)
      throw std::runtime_error(std::string("DDS: no participant profile ") + kParticipantProfile + " in " +
                               profile_file);
  } else {
    // Start from the factory's default QoS, which honours FASTRTPS_DEFAULT_PROFILES_FILE (copying
    // PARTICIPANT_QOS_DEFAULT would skip it: Cyclone interop on loopback needs that profile).
    pq = factory->get_default_participant_qos();
    pq.name("urbantoll-serve");
    // Vehicles notice a dead server within this lease (Fast DDS's default is 20 s): their
    // reliable writers stop waiting for its acknowledgments and re-send to its successor sooner.
    pq.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(5, 0);
    pq.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
        eprosima::fastrtps::Duration_t(1, 0);
  }
  // Network interfaces (default loopback unless a profile chose the transports) and security
  // are added to the QoS of either branch; the other values stay the profile's or the defaults.
  const std::string transports = service::apply_interfaces(options.interfaces, domain, pq);
  service::apply_security(options.security, pq);
  if (options.security.enabled())
    spdlog::info("{}", service::security_mode_message(options.security, domain));
  else
    spdlog::warn("{}", service::security_mode_message(options.security, domain));
  spdlog::info("DDS transports: {}", transports);
  participant_ =
      factory->create_participant(static_cast<fdds::DomainId_t>(domain), pq, options.listener, mask);
  if (!participant_ && options.security.enabled())
    throw std::runtime_error("DDS: cannot create the secure participant of identity " +
                             options.security.identity +
                             " (certificate, key, governance or permissions rejected: see the Fast DDS "
                             "SECURITY errors above; docs/security.md)");
  check(participant_, "participant");
  try {
    fdds::Topic* epochs = make_topic(participant_, kEpochTopic, type_support<dds::GnssEpochPubSubType>());
    fdds::Topic* ephs =
        make_topic(participant_, kEphemerisTopic, type_support<dds::BroadcastEphemerisPubSubType>());
    fdds::Topic* iono =
        make_topic(participant_, kIonosphereTopic, type_support<dds::IonosphereCoefficientsPubSubType>());
    fdds::Topic* fixes = make_topic(participant_, kFixTopic, type_support<dds::PositionFixPubSubType>());
    fdds::Topic* charges =
        options.charges ? make_topic(participant_, kChargeTopic, type_support<dds::ChargeEventPubSubType>())
                        : nullptr;
    subscriber_ = check(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
    // Epochs come from writers in vehicle partitions (a vehicle's own id, a fleet's ids) and from
    // writers in no partition (the unsecured demo, the Cyclone DDS publisher). Fast DDS 2.9 (EDP
    // partition matching) matches a writer without partitions only to a reader holding the empty
    // partition "", and "*" matches every named partition (fnmatch, both ways) but not the
    // default one: the epoch reader's subscriber has both. The ephemeris and ionosphere readers
    // stay in the default partition (the server's permissions grant them there only).
    fdds::SubscriberQos epoch_sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    epoch_sub_qos.partition().push_back("");
    epoch_sub_qos.partition().push_back("*");
    fdds::Subscriber* epoch_subscriber =
        check(participant_->create_subscriber(epoch_sub_qos), "epoch subscriber");
    publisher_ = check(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
    if (profiles) {
      epoch_reader_ = epoch_subscriber->create_datareader_with_profile(epochs, kEpochReaderProfile);
      ephemeris_reader_ = subscriber_->create_datareader_with_profile(ephs, kEphemerisReaderProfile);
      iono_reader_ = subscriber_->create_datareader_with_profile(iono, kIonosphereReaderProfile);
      fix_writer_ = publisher_->create_datawriter_with_profile(fixes, kFixWriterProfile);
      if (charges) charge_writer_ = publisher_->create_datawriter_with_profile(charges, kChargeWriterProfile);
    } else {
      epoch_reader_ = epoch_subscriber->create_datareader(epochs, epoch_reader_qos(options.max_vehicles));
      ephemeris_reader_ = subscriber_->create_datareader(ephs, ephemeris_reader_qos());
      iono_reader_ = subscriber_->create_datareader(iono, ephemeris_reader_qos());
      fix_writer_ = publisher_->create_datawriter(fixes, fix_writer_qos());
      if (charges) charge_writer_ = publisher_->create_datawriter(charges, charge_writer_qos());
    }
    check(epoch_reader_, "epoch reader");
    check(ephemeris_reader_, "ephemeris reader");
    check(iono_reader_, "ionosphere reader");
    check(fix_writer_, "fix writer");
    if (charges) check(charge_writer_, "charge writer (profile " + std::string(kChargeWriterProfile) + ")");
    const auto& rl = epoch_reader_->get_qos().resource_limits();
    spdlog::info(
        "DDS epoch reader: history depth {}, max_samples {}, max_instances {}, max_samples_per_instance {}",
        epoch_reader_->get_qos().history().depth, rl.max_samples, rl.max_instances,
        rl.max_samples_per_instance);
  } catch (...) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw;
  }
}

DdsContext::~DdsContext() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace urbantoll::server
