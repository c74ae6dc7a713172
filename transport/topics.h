// Topic names and the QoS role each one uses (roles name profiles in
// deploy/profiles/qos.xml: "<role>_writer" and "<role>_reader").
#pragma once

#include <string_view>

namespace maglev::transport::topics {

inline constexpr std::string_view kPlantSample = "plant/sample";
inline constexpr std::string_view kControllerCommand = "controller/command";
inline constexpr std::string_view kPlantTrace = "plant/trace";
inline constexpr std::string_view kControllerTrace = "controller/trace";
inline constexpr std::string_view kControllerStatus = "controller/status";
inline constexpr std::string_view kControllerInfo = "controller/info";
inline constexpr std::string_view kSupervisorDirective = "supervisor/directive";
inline constexpr std::string_view kSupervisorState = "supervisor/state";
inline constexpr std::string_view kSupervisorEvent = "supervisor/event";
inline constexpr std::string_view kSupervisorRequest = "supervisor/request";
inline constexpr std::string_view kPlantInfo = "plant/info";
inline constexpr std::string_view kPlantStats = "plant/stats";
inline constexpr std::string_view kRecorderControl = "recorder/control";
inline constexpr std::string_view kRecorderStatus = "recorder/status";

}  // namespace maglev::transport::topics

namespace maglev::transport {

/// QoS role of a topic; each maps to a data_writer/data_reader profile pair.
/// kLoop is plant/sample (data sharing on one host: the plant only writes it, so a peer's
/// shared-memory lock can cost the plant a sample in write(), never a thread); kCommand is
/// controller/command, the same QoS without data sharing, so nothing a controller does can hold a
/// lock in memory the plant reads from.
enum class QosRole { kLoop, kCommand, kTrace, kStatus, kLatched, kEvent, kRequest };

/// Whether a writer may use Fast DDS data sharing where its role's profile offers it, or never
/// (then every reader gets the message over the participant's transport, the UDP loopback on one
/// host): a writer in data sharing takes each reader's notification mutex in shared memory, so a
/// reader stopped or killed while it holds it blocks or fails the write.
enum class DataSharing { kAsProfile, kOff };

constexpr std::string_view role_name(QosRole role) {
  switch (role) {
    case QosRole::kLoop:
      return "loop";
    case QosRole::kCommand:
      return "command";
    case QosRole::kTrace:
      return "trace";
    case QosRole::kStatus:
      return "status";
    case QosRole::kLatched:
      return "latched";
    case QosRole::kEvent:
      return "event";
    case QosRole::kRequest:
      return "request";
  }
  return "loop";
}

}  // namespace maglev::transport
