// The server's DDS entities: one participant, a publisher and a subscriber, the topics and
// their endpoints. QoS from an XML profiles file (deploy/dds/profiles.xml) when one is given,
// else the equivalent programmatic QoS below. Everything is deleted in the destructor.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <string>

#include "common/dds_security.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipantListener;
}

namespace urbantoll::server {

inline constexpr const char* kEpochTopic = "urbantoll/GnssEpoch";
inline constexpr const char* kEphemerisTopic = "urbantoll/BroadcastEphemeris";
inline constexpr const char* kIonosphereTopic = "urbantoll/Ionosphere";
inline constexpr const char* kFixTopic = "urbantoll/PositionFix";
inline constexpr const char* kChargeTopic = "urbantoll/ChargeEvent";

/// Profile names in the XML file.
inline constexpr const char* kParticipantProfile = "urbantoll_participant";
inline constexpr const char* kEpochReaderProfile = "urbantoll_epoch_reader";
inline constexpr const char* kEphemerisReaderProfile = "urbantoll_ephemeris_reader";
inline constexpr const char* kIonosphereReaderProfile = "urbantoll_ionosphere_reader";
inline constexpr const char* kFixWriterProfile = "urbantoll_fix_writer";
inline constexpr const char* kChargeWriterProfile = "urbantoll_charge_writer";

/// Programmatic defaults (the same values as deploy/dds/profiles.xml).
/// max_vehicles: the epoch reader's instance limit is derived from it (kReaderInstancesPerVehicle).
eprosima::fastdds::dds::DataReaderQos epoch_reader_qos(std::size_t max_vehicles = 200000);
eprosima::fastdds::dds::DataReaderQos ephemeris_reader_qos();
eprosima::fastdds::dds::DataWriterQos fix_writer_qos();
eprosima::fastdds::dds::DataWriterQos charge_writer_qos();

/// The epoch reader keeps room for twice the vehicles the server tracks: a sender that fills the
/// server's vehicle limit still leaves the reader able to deliver (and the server to refuse, with
/// a counted reason) the epochs of further vehicles, instead of DDS dropping them silently.
inline constexpr std::size_t kReaderInstancesPerVehicle = 2;

struct DdsContextOptions {
  int domain = 0;
  std::string profile_file;           // Fast DDS XML profiles, empty = programmatic QoS
  service::SecurityOptions security;  // empty dir = unsecured
  std::string interfaces;             // network interfaces for DDS (docs/security.md)
  std::size_t max_vehicles = 200000;  // sizes the epoch reader's instances
  bool charges = false;               // a ChargeEvent writer (serve --zones)
  /// Receives discovery events (writers appearing / leaving); must outlive the context.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
};

class DdsContext {
 public:
  /// Throws std::runtime_error when an entity cannot be created or the profile file not loaded.
  explicit DdsContext(const DdsContextOptions& options);
  ~DdsContext();
  DdsContext(const DdsContext&) = delete;
  DdsContext& operator=(const DdsContext&) = delete;

  eprosima::fastdds::dds::DataReader* epoch_reader() const { return epoch_reader_; }
  eprosima::fastdds::dds::DataReader* ephemeris_reader() const { return ephemeris_reader_; }
  eprosima::fastdds::dds::DataReader* ionosphere_reader() const { return iono_reader_; }
  eprosima::fastdds::dds::DataWriter* fix_writer() const { return fix_writer_; }
  /// Null unless DdsContextOptions::charges.
  eprosima::fastdds::dds::DataWriter* charge_writer() const { return charge_writer_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* epoch_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* ephemeris_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* iono_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* fix_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* charge_writer_ = nullptr;
};

}  // namespace urbantoll::server
