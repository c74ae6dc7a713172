// The controller on DDS: one participant in the rig's partition, the plant/sample reader whose
// listener answers each sample on controller/command, the status heartbeat, ControllerInfo,
// and the check for another process holding the same id (idl/PROTOCOL.md).
#pragma once

#include <maglevPubSubTypes.h>

#include <atomic>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <mutex>
#include <optional>
#include <string>

#include "answerer.h"
#include "match_log.h"

namespace raw_dds {

struct ControllerOptions {
  int domain = 0;
  std::string rig = "ball";
  std::string id = "raw_pd";
  double claim_listen_s = 1.0;          ///< silent listening for another holder of the id [s]
  std::string interface = "127.0.0.1";  ///< UDPv4 interface; "any" for every one (a lab network)
  std::string identity;                 ///< DDS Security "DIR/NAME"; empty: none
};

class DdsController {
 public:
  /// Creates every entity; throws std::runtime_error naming what Fast DDS refused.
  explicit DdsController(const ControllerOptions& options);
  ~DdsController();
  DdsController(const DdsController&) = delete;
  DdsController& operator=(const DdsController&) = delete;

  /// The status thread's turn, every 100 ms: ends the claim's listening, and publishes the
  /// status once a command went out.
  void publish_status();
  /// Why this process must give up its id (another process holds it with an older claim).
  std::optional<std::string> yield_reason() const;
  /// Stops answering (before teardown, so no command leaves a process that is going).
  void stop_answering() {
    stopping_.store(true);
    answering_.store(false);
  }

  const Answerer& answerer() const { return answerer_; }
  std::uint64_t write_failures() const { return write_failures_.load(); }

 private:
  struct SampleListener : eprosima::fastdds::dds::DataReaderListener {
    explicit SampleListener(DdsController& c) : controller(c) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader* reader,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
      log_matched(*reader, status);
    }
    void on_requested_incompatible_qos(
        eprosima::fastdds::dds::DataReader* reader,
        const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& status) override {
      log_incompatible(*reader, status);
    }
    DdsController& controller;
    maglev::msg::PlantSample sample;  // reused: one listener thread delivers
    maglev::msg::VoltageCommand command;
  };
  struct StatusListener : eprosima::fastdds::dds::DataReaderListener {
    explicit StatusListener(DdsController& c) : controller(c) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
    DdsController& controller;
    maglev::msg::ControllerStatus status;
  };

  void on_status(const maglev::msg::ControllerStatus& status);
  void write_info();

  ControllerOptions options_;
  Answerer answerer_;
  std::string origin_;                     // "host:pid"
  std::int64_t claim_since_wall_ns_ = 0;   // the claim on the id
  std::int64_t listen_until_mono_ns_ = 0;  // no status before this
  // Set once the claim has listened: until then samples are tracked, not answered.
  std::atomic<bool> answering_{false};
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> commands_written_{0};
  std::atomic<std::uint64_t> write_failures_{0};
  mutable std::mutex yield_mutex_;
  std::optional<std::string> yield_reason_;

  SampleListener sample_listener_{*this};
  WriterLog writer_log_;
  StatusListener status_listener_{*this};
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::DataReader* sample_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* status_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* command_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* status_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* info_writer_ = nullptr;
  maglev::msg::ControllerStatus status_;  // the status thread's
};

/// CLOCK_REALTIME [ns since the epoch]: claims are compared across hosts.
std::int64_t wall_ns();

}  // namespace raw_dds
