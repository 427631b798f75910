#include "replay/replay_participant.hpp"

#include <urbantollPubSubTypes.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>
#include <thread>

namespace urbantoll::replay {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

eprosima::fastrtps::Duration_t duration(double s) {
  const auto whole = static_cast<std::int32_t>(s);
  return eprosima::fastrtps::Duration_t(whole, static_cast<std::uint32_t>((s - whole) * 1e9));
}

/// Epochs: reliable, keep-all with a bounded writer queue (write() blocks instead of dropping),
/// volatile: an epoch is freed as soon as every reader acknowledged it. (Transient-local kept the
/// acknowledged epochs until their instance's slots were reused, which left the history full of
/// holes: every periodic heartbeat then built a GAP over the whole sequence range, O(history),
/// and tearing the writer down took minutes at 100 % CPU.) The queue holds about kEpochQueue
/// samples in all, split over the vehicles (instances), at least 4 per vehicle.
///
/// A short queue and a 5 ms heartbeat: the cost of Fast DDS 2.9's reliable protocol grows with
/// the samples in flight (each heartbeat and acknowledgment walks them, on both sides), so with
/// 10000 in flight and a 100 ms heartbeat a saturated stream cost the server 450-540 us of CPU
/// per epoch and carried 2-3k epochs/s; 500 in flight and 5 ms carried 28-37k epochs/s to a null
/// subscriber at ~30 us per epoch (bench/e2e_throughput.sh, 50 and 200 vehicles).
constexpr std::int32_t kEpochQueue = 500;
constexpr double kEpochHeartbeat_s = 0.005;

/// Vehicles (partitions) per epoch writer: ~16-40 bytes each in the writer's discovery data.
constexpr std::size_t kVehiclesPerEpochWriter = 1000;

fdds::DataWriterQos epoch_writer_qos(const fdds::Publisher& pub, std::size_t vehicles) {
  fdds::DataWriterQos q = pub.get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = duration(10.0);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(kEpochHeartbeat_s);
  q.data_sharing().off();
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  const auto instances = static_cast<std::int32_t>(std::clamp<std::size_t>(vehicles + 16, 1, 1000000));
  const std::int32_t per_instance = std::max<std::int32_t>(4, kEpochQueue / instances);
  q.resource_limits().max_instances = instances;
  q.resource_limits().max_samples_per_instance = per_instance;
  q.resource_limits().max_samples = instances * per_instance;
  // Reserve room for every sample the queue may hold: Fast DDS 2.9 sizes each matched reader's
  // list of changes from allocated_samples and grows it one element at a time beyond that (a
  // reallocation and copy of the whole list per write once the reader lagged by more than 1000
  // samples). Payloads are allocated per sample, at its size, rather than preallocated.
  q.resource_limits().allocated_samples = instances * per_instance;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

/// Ephemerides and ionosphere: reliable, transient-local, the latest sample of every key. Fast DDS
/// 2.9 refuses writes on a keyed topic whose max_instances is unlimited: the limits are finite.
fdds::DataWriterQos ephemeris_writer_qos(const fdds::Publisher& pub) {
  fdds::DataWriterQos q = pub.get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = duration(5.0);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(0.1);
  q.data_sharing().off();
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.resource_limits().max_instances = 20000;
  q.resource_limits().max_samples_per_instance = 1;
  q.resource_limits().max_samples = 20000;
  q.resource_limits().allocated_samples = 100;
  return q;
}

/// Fixes: reliable, volatile (matches any durability the server offers), keep-all; the listener
/// takes every sample at once, the limits only have to be finite and large.
fdds::DataReaderQos fix_reader_qos(const fdds::Subscriber& sub, std::size_t vehicles) {
  fdds::DataReaderQos q = sub.get_default_datareader_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.data_sharing().off();
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  const auto instances = static_cast<std::int32_t>(std::clamp<std::size_t>(vehicles + 16, 1, 1000000));
  const std::int32_t per_instance = std::max<std::int32_t>(100, 100000 / instances);
  q.resource_limits().max_instances = instances;
  q.resource_limits().max_samples_per_instance = per_instance;
  q.resource_limits().max_samples = instances * per_instance;
  q.resource_limits().allocated_samples = 100;
  return q;
}

template <class Status>
bool wait_for(double timeout_s, Status&& matched) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!matched()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

fdds::Topic* make_topic(fdds::DomainParticipant& p, const char* name, fdds::TypeSupport type) {
  if (type.register_type(&p) != ReturnCode::RETCODE_OK)
    throw std::runtime_error(std::string("cannot register the DDS type of ") + name);
  fdds::Topic* t = p.create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error(std::string("cannot create DDS topic ") + name);
  return t;
}

}  // namespace

void ReplayParticipant::Deleter::operator()(fdds::DomainParticipant* p) const {
  if (!p) return;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

ReplayParticipant::ReplayParticipant(int domain, const std::vector<std::string>& vehicle_ids,
                                     fdds::DataReaderListener* fix_listener, const ReplayDdsOptions& options)
    : security_(options.security) {
  const std::size_t vehicles = vehicle_ids.size();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = factory->get_default_participant_qos();
  const std::string transports = service::apply_interfaces(options.interfaces, domain, pq);
  service::apply_security(options.security, pq);
  std::fprintf(stderr, "replay: %s%s\nreplay: DDS transports: %s\n",
               options.security.enabled() ? "" : "warning: ",
               service::security_mode_message(options.security, domain).c_str(), transports.c_str());
  participant_.reset(factory->create_participant(static_cast<fdds::DomainId_t>(domain), pq));
  if (!participant_)
    throw std::runtime_error(
        "cannot create a DDS participant on domain " + std::to_string(domain) +
        (options.security.enabled()
             ? " with identity " + options.security.identity +
                   " (certificate, key, governance or permissions rejected: see the Fast "
                   "DDS SECURITY errors above; docs/security.md)"
             : std::string()));
  auto& p = *participant_;
  // TypeSupport takes ownership of the type object it is given (the Fast DDS API's convention).
  fdds::Topic* epochs = make_topic(p, kEpochTopic, fdds::TypeSupport(new dds::GnssEpochPubSubType()));
  ephemeris_topic_ =
      make_topic(p, kEphemerisTopic, fdds::TypeSupport(new dds::BroadcastEphemerisPubSubType()));
  iono_topic_ =
      make_topic(p, kIonosphereTopic, fdds::TypeSupport(new dds::IonosphereCoefficientsPubSubType()));
  // Epochs: publishers of their own, one partition per vehicle id (or the test override). A
  // writer's partitions travel in its discovery data, which Fast DDS 2.9 does not fragment: one
  // writer with 5000 vehicle partitions (~80 KB) never matched, 2000 did. So the fleet is split
  // over writers of at most kVehiclesPerEpochWriter vehicles each, a publisher per writer.
  std::vector<std::vector<std::string>> groups;
  if (!options.epoch_partitions.empty()) {
    groups.push_back(options.epoch_partitions);
  } else {
    for (std::size_t i = 0; i < vehicle_ids.size(); ++i) {
      if (i % kVehiclesPerEpochWriter == 0) groups.emplace_back();
      groups.back().push_back(vehicle_ids[i]);
      writer_of_.emplace(vehicle_ids[i], groups.size() - 1);
    }
    if (groups.empty()) groups.emplace_back();
  }
  for (const auto& partitions : groups) {
    fdds::PublisherQos epoch_pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
    for (const auto& id : partitions) epoch_pub_qos.partition().push_back(id.c_str());
    fdds::Publisher* epoch_pub = p.create_publisher(epoch_pub_qos);
    if (!epoch_pub) throw std::runtime_error("cannot create the DDS epoch publisher");
    const std::size_t writer_vehicles = groups.size() == 1 ? vehicles : partitions.size();
    // Match counts come from the first writer only: a new server is one match, not one per writer.
    fdds::DataWriter* w =
        epoch_writers_.empty()
            ? epoch_pub->create_datawriter(epochs, epoch_writer_qos(*epoch_pub, writer_vehicles),
                                           &epoch_matches_, fdds::StatusMask::publication_matched())
            : epoch_pub->create_datawriter(epochs, epoch_writer_qos(*epoch_pub, writer_vehicles));
    if (!w) {
      std::string names;
      for (std::size_t i = 0; i < partitions.size() && i < 4; ++i) names += (i ? "," : "") + partitions[i];
      if (partitions.size() > 4) names += ",... (" + std::to_string(partitions.size()) + ")";
      throw std::runtime_error("cannot create the GnssEpoch writer in partition(s) " + names +
                               refused("publish epochs there"));
    }
    epoch_writers_.push_back(w);
  }
  publisher_ = p.create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (!publisher_) throw std::runtime_error("cannot create a DDS publisher");
  if (fix_listener) {
    fdds::Topic* fixes = make_topic(p, kFixTopic, fdds::TypeSupport(new dds::PositionFixPubSubType()));
    fdds::Subscriber* sub = p.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!sub) throw std::runtime_error("cannot create a DDS subscriber");
    fix_reader_ = sub->create_datareader(fixes, fix_reader_qos(*sub, vehicles), fix_listener);
    fix_listener_ = fix_listener;
    if (!fix_reader_)
      throw std::runtime_error(
          "cannot create the PositionFix reader" + refused("read fixes") +
          (security_.enabled() ? " (--wait-fixes 0 without --out does not read them)" : ""));
  }
}

std::string ReplayParticipant::refused(const std::string& what) const {
  if (!security_.enabled()) return "";
  return ": refused by access control, identity " + security_.identity + " may not " + what +
         " (its permissions, " + security_.dir + "/" + security_.identity + ".permissions.p7s)";
}

void ReplayParticipant::ensure_ephemeris_writers() {
  if (ephemeris_writer_ && iono_writer_) return;
  if (!ephemeris_writer_)
    ephemeris_writer_ = publisher_->create_datawriter(ephemeris_topic_, ephemeris_writer_qos(*publisher_));
  if (!ephemeris_writer_)
    throw std::runtime_error("cannot create the BroadcastEphemeris writer" +
                             refused("publish ephemerides (leave out --nav)"));
  if (!iono_writer_)
    iono_writer_ = publisher_->create_datawriter(iono_topic_, ephemeris_writer_qos(*publisher_));
  if (!iono_writer_)
    throw std::runtime_error("cannot create the Ionosphere writer" +
                             refused("publish ionosphere coefficients (leave out --nav)"));
}

ReplayParticipant::~ReplayParticipant() = default;

bool ReplayParticipant::write(dds::GnssEpoch& sample) {
  std::size_t w = 0;
  if (epoch_writers_.size() > 1) {
    const auto it = writer_of_.find(sample.vehicle_id().to_string());
    if (it != writer_of_.end()) w = it->second;  // an id of no vehicle (injected) goes to the first
  }
  return epoch_writers_[w]->write(&sample);
}
bool ReplayParticipant::write(dds::BroadcastEphemeris& sample) {
  ensure_ephemeris_writers();
  return ephemeris_writer_->write(&sample);
}
bool ReplayParticipant::write(dds::IonosphereCoefficients& sample) {
  ensure_ephemeris_writers();
  return iono_writer_->write(&sample);
}

namespace {
bool writer_matched(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  return w->get_publication_matched_status(s) == ReturnCode::RETCODE_OK && s.current_count > 0;
}
}  // namespace

bool ReplayParticipant::wait_epoch_reader(double timeout_s) const {
  return wait_for(timeout_s, [this] {
    for (auto* w : epoch_writers_)
      if (!writer_matched(w)) return false;
    return true;
  });
}

bool ReplayParticipant::wait_ephemeris_reader(double timeout_s) {
  ensure_ephemeris_writers();
  return wait_for(timeout_s, [this] { return writer_matched(ephemeris_writer_); });
}

void ReplayParticipant::poll_fixes() {
  if (fix_reader_ && fix_listener_) fix_listener_->on_data_available(fix_reader_);
}

bool ReplayParticipant::wait_fix_writer(double timeout_s) const {
  if (!fix_reader_) return true;
  return wait_for(timeout_s, [this] {
    fdds::SubscriptionMatchedStatus s;
    return fix_reader_->get_subscription_matched_status(s) == ReturnCode::RETCODE_OK && s.current_count > 0;
  });
}

bool ReplayParticipant::wait_epochs_acknowledged(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (auto* w : epoch_writers_) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (w->wait_for_acknowledgments(duration(std::max(left, 0.0))) != ReturnCode::RETCODE_OK) return false;
  }
  return true;
}

bool ReplayParticipant::wait_ephemerides_acknowledged(double timeout_s) {
  if (!ephemeris_writer_ || !iono_writer_) return true;  // nothing published
  return ephemeris_writer_->wait_for_acknowledgments(duration(timeout_s)) == ReturnCode::RETCODE_OK &&
         iono_writer_->wait_for_acknowledgments(duration(timeout_s)) == ReturnCode::RETCODE_OK;
}

}  // namespace urbantoll::replay
