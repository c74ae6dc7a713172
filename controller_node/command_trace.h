#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

#include "transport/spsc_ring.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {

namespace wire = ::maglev::msg;

/// The lossless record of every command this controller wrote (controller/trace), decoupled
/// from the 10 kHz path: the loop pushes each command into a lock-free ring and never waits; a
/// trace thread drains it into ControllerTrace messages of TRACE_BATCH commands, which go out on a
/// reliable writer that may block. If the ring ever overflows (the trace thread starved for
/// ~0.8 s), the loss is not silent: the next command that fits carries the count, and the trace
/// thread starts a new message whose `dropped_before` says how many commands are missing right
/// before its first one.
class CommandTrace {
 public:
  static constexpr std::size_t kRingCapacity = 8192;  ///< 0.8 s of commands at 10 kHz
  static constexpr std::size_t kBatch = wire::TRACE_BATCH;
  using Publish = std::function<void(const wire::ControllerTrace&)>;

  explicit CommandTrace(std::uint32_t controller_key);

  /// Loop thread: queues a copy of `command`; counts it as dropped when the ring is full.
  void push(const wire::VoltageCommand& command);

  /// Trace thread: moves queued commands into batches and publishes every full one; with
  /// `flush` also the partial batch. Returns the number of commands taken from the ring.
  std::size_t pump(const Publish& publish, bool flush);

  /// Commands lost to ring overflow since start (any thread).
  std::uint64_t dropped_total() const { return dropped_total_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    wire::VoltageCommand command;
    std::uint64_t dropped_before = 0;  ///< commands lost immediately before this one
  };

  void publish_batch(const Publish& publish);

  transport::SpscRing<Entry, kRingCapacity> ring_;
  std::uint64_t pending_drops_ = 0;  // loop thread only
  Entry staging_;                    // loop thread only: avoids building an Entry on the stack
  std::atomic<std::uint64_t> dropped_total_{0};
  wire::ControllerTrace batch_;  // trace thread only
  Entry popped_;                 // trace thread only
};

}  // namespace maglev::controller_node
