#pragma once

#include <chrono>
#include <string>
#include <thread>

#include "controller_node/command_trace.h"
#include "controller_node/controller_host.h"
#include "controller_node/id_claim.h"
#include "transport/dds_writer.h"

namespace maglev::controller_node {

/// The trace thread: drains CommandTrace into ControllerTrace messages on controller/trace. It
/// lives off the loop because the reliable trace writer may block; it wakes every few
/// milliseconds, publishes full batches, and flushes a partial one when the loop has gone quiet
/// (the plant stopped) and when it stops, so the record ends with the last command sent.
class TracePublisher {
 public:
  TracePublisher(CommandTrace& trace, transport::Writer<wire::ControllerTracePubSubType>& writer);
  ~TracePublisher() { stop(); }
  TracePublisher(const TracePublisher&) = delete;
  TracePublisher& operator=(const TracePublisher&) = delete;

  /// Stops the thread after a final flush and waits (bounded) for the readers' acknowledgments.
  void stop();
  std::uint64_t messages_published() const { return published_; }
  std::uint64_t write_failures() const { return failures_; }

 private:
  void run(std::stop_token stop);
  void publish(const wire::ControllerTrace& message);

  CommandTrace& trace_;
  transport::Writer<wire::ControllerTracePubSubType>& writer_;
  std::uint64_t published_ = 0;
  std::uint64_t failures_ = 0;
  std::jthread thread_;
};

/// The status thread: ControllerStatus at ~10 Hz on controller/status (the supervisor's view of
/// liveness, tracking and shadow_ok), built from the host's snapshots, and the only place the
/// loop's events are logged, at most once per period. Each status carries the process's claim
/// on its id; while the claim listens (IdClaim), nothing is published.
class StatusPublisher {
 public:
  StatusPublisher(ControllerHost& host, std::string description, IdClaim& claim,
                  transport::Writer<wire::ControllerStatusPubSubType>& writer,
                  std::chrono::milliseconds period = std::chrono::milliseconds(100));
  ~StatusPublisher() { stop(); }
  StatusPublisher(const StatusPublisher&) = delete;
  StatusPublisher& operator=(const StatusPublisher&) = delete;

  void stop();
  /// After stop(), when this process yields its id: its status in FAULT with its claim, so the
  /// supervisor can name both processes, for ten periods (the supervisor may match it late).
  void publish_yield();

 private:
  void run(std::stop_token stop);

  ControllerHost& host_;
  std::string description_;
  IdClaim& claim_;
  transport::Writer<wire::ControllerStatusPubSubType>& writer_;
  std::chrono::milliseconds period_;
  std::jthread thread_;
};

}  // namespace maglev::controller_node
