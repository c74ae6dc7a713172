// A Fast DDS participant for one rig, built from the XML profiles in deploy/profiles.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace maglev::transport {

class DiscoveryHistory;

/// A DDS participant's GUID prefix: who wrote a sample (writer_origin(), dds_reader.h). Without
/// DDS Security it is what the participant says it is; with Security, an authenticated identity.
using PeerOrigin = std::array<std::uint8_t, 12>;
/// "01.0f.3a.…", as Fast DDS prints a GUID prefix.
std::string origin_text(const PeerOrigin& origin);

/// Where a participant comes from: which profile files, which domain, which rig.
struct ParticipantConfig {
  /// Profile files loaded in order; empty means deploy/profiles/qos.xml + local.xml
  /// (or the files named by MAGLEV_DDS_PROFILES, colon-separated; installed, those of
  /// <prefix>/share/maglev_hil/profiles).
  std::vector<std::string> profile_files;
  std::string participant_profile = "maglev_participant";
  /// DDS domain; negative means MAGLEV_DDS_DOMAIN or 0.
  int domain_id = -1;
  /// Rig name; every entity lives in the DDS partition "rig/<rig>".
  std::string rig = "ball";
  /// Participant name shown by discovery tools, e.g. "plant_server".
  std::string name = "maglev";
  /// Watch for stalls of this process and re-announce its endpoints after one (stall_watch.h).
  bool reannounce_after_stall = true;
  /// DDS Security identity "DIR/NAME" (deploy/security/make-lab-pki.sh made DIR/NAME.pem,
  /// DIR/NAME.key, DIR/permissions_NAME.p7s, DIR/ca.pem, DIR/governance.p7s); empty means
  /// MAGLEV_DDS_IDENTITY, and none there means no Security.
  std::string identity;
};

/// A remote writer as discovery announced it, in whatever partition it is: what a process that
/// serves several rigs (maglev-gateway --all-rigs) learns new rigs from.
struct WriterSeen {
  std::string topic;
  std::vector<std::string> partitions;  ///< its publisher's, e.g. {"rig/ball"}
  PeerOrigin origin{};                  ///< the participant that owns it
};

/// What a re-announcement of a participant's endpoints did.
struct Reannounced {
  int writers = 0;
  int readers = 0;
  int failed = 0;  ///< endpoints whose set_qos Fast DDS refused
};

/// Owns one DomainParticipant with one Publisher and one Subscriber, both bound to the
/// rig's partition, and the topics created on it. Writers and readers (dds_writer.h,
/// dds_reader.h) are created through it and must be destroyed before it. Creating a
/// participant spawns Fast DDS threads that inherit the calling thread's scheduling
/// policy (Fast DDS 2.9 has no ThreadSettings), so set SCHED_FIFO before constructing
/// it when the process runs real time. A thread of its own (SCHED_OTHER) wakes every 100 ms
/// and, after this process did not run for a second or more, re-announces its endpoints so
/// peers that dropped it meanwhile match them again (stall_watch.h says why).
class Participant {
 public:
  explicit Participant(const ParticipantConfig& config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` of type `type`, registering the type and creating the topic on
  /// first use. Throws std::runtime_error on failure.
  eprosima::fastdds::dds::Topic* topic(std::string_view name,
                                       eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant* dds() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const std::string& rig() const { return rig_; }
  /// DDS Security is on (authentication, access control, crypto): data sharing is off for every
  /// endpoint (Fast DDS cannot protect it) and nothing should bypass DDS (no loop channel).
  bool security_enabled() const { return !identity_.empty(); }
  /// "DIR/NAME" of the identity in use ("" without Security).
  const std::string& identity() const { return identity_; }
  int domain_id() const { return domain_id_; }

  /// Profile files the default configuration loads (for diagnostics).
  static std::vector<std::string> default_profile_files();

  /// The last 512 discovery events of this participant, oldest first, one line each, e.g.
  /// "12.345 s participant DROPPED 'supervisor' 1.f.…": peers found, dropped at the end of their
  /// lease or removed, and their writers and readers by topic. What to print when a peer did not
  /// come back (a lease lost on one side only, Fast DDS issue #155, leaves its endpoints
  /// unmatched).
  std::vector<std::string> discovery_history() const;

  /// This participant's GUID prefix.
  PeerOrigin origin() const;
  /// The name a participant on the domain gave itself ("" if never discovered): a label for
  /// logs and events, not an identity.
  std::string peer_name(const PeerOrigin& peer) const;
  /// With DDS Security, the subject of the certificate `peer` authenticated with, e.g.
  /// "/O=maglev-lab/OU=operator/CN=alice": an identity the lab CA vouches for ("" without).
  std::string peer_subject(const PeerOrigin& peer) const;
  /// Calls `on_lost` on a Fast DDS discovery thread whenever a remote participant is removed or
  /// dropped at the end of its lease. Returns a handle for unwatch_peers_lost(), which waits for
  /// a call in progress; unwatch before what the callback uses goes away.
  using PeerLost = std::function<void(const PeerOrigin&)>;
  int watch_peers_lost(PeerLost on_lost);
  void unwatch_peers_lost(int handle);
  /// Calls `on_writer` for every writer a remote participant on the domain announces, whatever
  /// its partition (Fast DDS reports every endpoint discovery to the participant's listener;
  /// partitions only decide matching): at once, on this thread, for those already known, then
  /// on a Fast DDS discovery thread for each new one (and each QoS change). Returns a handle for
  /// unwatch_writers(), which waits for a call in progress.
  using WriterDiscovered = std::function<void(const WriterSeen&)>;
  int watch_writers(WriterDiscovered on_writer);
  void unwatch_writers(int handle);

  /// Announces every writer and reader of this participant again (set_qos with its own QoS:
  /// Fast DDS publishes a new endpoint announcement that replaces the previous one). Done by the
  /// stall watch after a stall; harmless to peers that never lost us.
  Reannounced reannounce_endpoints();
  /// Stalls of this process the watch has seen.
  std::size_t stalls_seen() const;

  /// Creating and deleting writers and readers goes through these (dds_writer.h, dds_reader.h),
  /// so a re-announcement never touches an endpoint being deleted.
  eprosima::fastdds::dds::DataWriter* create_writer(
      eprosima::fastdds::dds::Topic* topic, const eprosima::fastdds::dds::DataWriterQos& qos,
      eprosima::fastdds::dds::DataWriterListener* listener);
  eprosima::fastdds::dds::DataReader* create_reader(
      eprosima::fastdds::dds::Topic* topic, const std::string& profile,
      eprosima::fastdds::dds::DataReaderListener* listener);
  void delete_writer(eprosima::fastdds::dds::DataWriter* writer);
  void delete_reader(eprosima::fastdds::dds::DataReader* reader);

 private:
  void watch_for_stalls();

  std::unique_ptr<DiscoveryHistory> discovery_;  // outlives participant_ (its listener)
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*, std::less<>> topics_;
  std::mutex topics_mutex_;
  std::string rig_;
  std::string name_;
  std::string identity_;
  int domain_id_ = 0;
  std::mutex endpoints_mutex_;  // creation, deletion and re-announcement of endpoints
  mutable std::mutex watch_mutex_;
  std::condition_variable watch_wake_;
  bool watch_stop_ = false;
  std::size_t stalls_seen_ = 0;
  std::thread watch_thread_;  // last: started once everything above exists
};

}  // namespace maglev::transport
