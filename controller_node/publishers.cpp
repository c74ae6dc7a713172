#include "controller_node/publishers.h"

#include <spdlog/spdlog.h>

#include <condition_variable>
#include <mutex>

#include "controller_node/status_report.h"

namespace maglev::controller_node {
namespace {

/// Sleeps for `period` or until stop is requested.
void sleep_for(std::stop_token stop, std::chrono::milliseconds period) {
  std::mutex mutex;
  std::condition_variable_any wake;
  std::unique_lock lock(mutex);
  wake.wait_for(lock, stop, period, [] { return false; });
}

}  // namespace

TracePublisher::TracePublisher(CommandTrace& trace,
                               transport::Writer<wire::ControllerTracePubSubType>& writer)
    : trace_(trace), writer_(writer) {
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

void TracePublisher::publish(const wire::ControllerTrace& message) {
  if (writer_.write(message)) {
    ++published_;
    return;
  }
  if (failures_++ % 100 == 0) {
    spdlog::warn("controller/trace: write refused ({} so far); readers too slow?", failures_);
  }
}

void TracePublisher::run(std::stop_token stop) {
  const CommandTrace::Publish publish = [this](const wire::ControllerTrace& m) {
    this->publish(m);
  };
  while (!stop.stop_requested()) {
    // At 10 kHz every pump finds commands; an empty one means the plant went quiet.
    const std::size_t taken = trace_.pump(publish, false);
    if (taken == 0) trace_.pump(publish, true);
    sleep_for(stop, std::chrono::milliseconds(10));
  }
  trace_.pump(publish, true);
}

void TracePublisher::stop() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
  if (!writer_.wait_for_acknowledgments(std::chrono::milliseconds(2000))) {
    spdlog::warn("controller/trace: not every reader acknowledged the last messages");
  }
}

StatusPublisher::StatusPublisher(ControllerHost& host, std::string description, IdClaim& claim,
                                 transport::Writer<wire::ControllerStatusPubSubType>& writer,
                                 std::chrono::milliseconds period)
    : host_(host),
      description_(std::move(description)),
      claim_(claim),
      writer_(writer),
      period_(period) {
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

void StatusPublisher::run(std::stop_token stop) {
  HostSnapshot snapshot;
  snapshot.channel_count = host_.controller().channel_count();
  wire::ControllerStatus status;
  status.origin(claim_.origin());
  while (!stop.stop_requested()) {
    // Events first, then the state: whatever an event refers to is in the snapshot.
    const std::uint32_t events = host_.take_events();
    host_.collect(snapshot);  // compute times: the last window handed over
    if (const auto claim_since = claim_.on_publish(wall_now_ns())) {
      fill_status(host_, description_, snapshot, status);
      status.claim_since_wall_ns(*claim_since);
      writer_.write(status);
    }
    if (events != 0) spdlog::warn("{}", describe_events(events, snapshot));
    sleep_for(stop, period_);
  }
}

void StatusPublisher::stop() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
}

void StatusPublisher::publish_yield() {
  HostSnapshot snapshot;
  snapshot.channel_count = host_.controller().channel_count();
  host_.collect(snapshot);
  wire::ControllerStatus status;
  fill_status(host_, description_, snapshot, status);
  status.state(wire::CONTROLLER_STATE_FAULT);
  status.origin(claim_.origin());
  status.claim_since_wall_ns(claim_.claim_since_wall_ns());
  // It may yield before the supervisor's reader has even matched this young writer, and a late
  // reader gets nothing of a volatile topic: repeat it for a second, as the status would come.
  for (int i = 0; i < 10; ++i) {
    writer_.write(status);
    std::this_thread::sleep_for(period_);
  }
  writer_.wait_for_acknowledgments(std::chrono::milliseconds(500));
}

}  // namespace maglev::controller_node
