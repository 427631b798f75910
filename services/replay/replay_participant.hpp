// The replay's one DDS participant: epoch and ephemeris writers, the PositionFix reader, their QoS
// (compatible with the server's profiles: reliable; ephemerides transient-local) and match waits.
#pragma once

#include <urbantoll.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/dds_security.hpp"

namespace urbantoll::replay {

inline constexpr const char* kEpochTopic = "urbantoll/GnssEpoch";
inline constexpr const char* kEphemerisTopic = "urbantoll/BroadcastEphemeris";
inline constexpr const char* kIonosphereTopic = "urbantoll/Ionosphere";
inline constexpr const char* kFixTopic = "urbantoll/PositionFix";

/// How the replay's participant joins DDS (docs/security.md).
struct ReplayDdsOptions {
  service::SecurityOptions security;          // empty dir = unsecured (a warning is logged)
  std::string interfaces;                     // service::apply_interfaces: "" = loopback, "all", addresses
  std::vector<std::string> epoch_partitions;  // the epoch publisher's partitions; empty = the vehicle ids
};

class ReplayParticipant {
 public:
  /// Creates the participant on `domain` with the epoch writer, sized for the vehicles, in a
  /// publisher of its own whose partitions are the vehicle ids, one per vehicle (the server
  /// accepts an epoch only from a writer whose partitions name its vehicle; with DDS Security the
  /// permissions say which partitions an identity may use). The fix reader calls `fix_listener`
  /// (which must outlive this object) and is created only if it is not null. The ephemeris and
  /// ionosphere writers are created on first use (wait_ephemeris_reader or write), so an identity
  /// that may not publish them (a vehicle) can still publish epochs. Throws std::runtime_error
  /// when an entity cannot be created, naming the permission that refused it under security.
  ReplayParticipant(int domain, const std::vector<std::string>& vehicle_ids,
                    eprosima::fastdds::dds::DataReaderListener* fix_listener,
                    const ReplayDdsOptions& options = {});
  ~ReplayParticipant();
  ReplayParticipant(const ReplayParticipant&) = delete;
  ReplayParticipant& operator=(const ReplayParticipant&) = delete;

  bool write(dds::GnssEpoch& sample);
  bool write(dds::BroadcastEphemeris& sample);
  bool write(dds::IonosphereCoefficients& sample);

  /// Waits until the epoch / ephemeris writers and the fix reader have a match; false on timeout.
  bool wait_epoch_reader(double timeout_s) const;
  bool wait_ephemeris_reader(double timeout_s);
  bool wait_fix_writer(double timeout_s) const;
  /// Hands the fix reader to its listener once more: a fix whose data-available notification
  /// was missed (it landed while the listener was draining) is taken now.
  void poll_fixes();
  /// Waits until every matched reader acknowledged what was written; false on timeout.
  bool wait_epochs_acknowledged(double timeout_s);
  bool wait_ephemerides_acknowledged(double timeout_s);
  /// Counts the epoch readers that matched so far (a restarted server is a new reader): the replay
  /// re-sends its unanswered epochs when this changes.
  std::uint64_t epoch_readers_matched() const { return epoch_matches_.matched.load(); }
  /// Epoch readers matched now.
  int epoch_readers_current() const { return epoch_matches_.current.load(); }

 private:
  struct Deleter {
    void operator()(eprosima::fastdds::dds::DomainParticipant* p) const;
  };
  struct MatchCounter : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      if (s.current_count_change > 0) matched.fetch_add(static_cast<std::uint64_t>(s.current_count_change));
      current.store(s.current_count);
    }
    std::atomic<std::uint64_t> matched{0};
    std::atomic<int> current{0};
  };
  MatchCounter epoch_matches_;  // declared before the participant: outlives its writers
  std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, Deleter> participant_;
  // Entities below are owned by the participant (deleted with its contained entities).
  std::vector<eprosima::fastdds::dds::DataWriter*> epoch_writers_;  // by groups of vehicles (partitions)
  std::unordered_map<std::string, std::size_t> writer_of_;          // vehicle id -> epoch writer
  /// Creates the ephemeris and ionosphere writers if not yet done.
  void ensure_ephemeris_writers();
  std::string refused(const std::string& what) const;
  service::SecurityOptions security_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;  // ephemerides and ionosphere
  eprosima::fastdds::dds::Topic* ephemeris_topic_ = nullptr;
  eprosima::fastdds::dds::Topic* iono_topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* ephemeris_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* iono_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* fix_reader_ = nullptr;
  eprosima::fastdds::dds::DataReaderListener* fix_listener_ = nullptr;
};

}  // namespace urbantoll::replay
