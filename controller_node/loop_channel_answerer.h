// controller_node's end of the rig's loop channel (transport/loop_channel.h).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "transport/loop_channel.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {

/// Answers the plant's samples through the rig's loop channel when the plant runs on this
/// host: a thread of its own waits on the channel's futex for each sample, hands it to
/// `answer` as a wire::PlantSample (the same callback the DDS reader would call), and posts
/// the command it returns straight into the plant's command slot. Until a plant's channel
/// exists it looks for one every 0.2 s; when it attaches it calls `on_attached` once (the
/// process then drops its DDS sample reader, so the plant's DDS write has no reader to wake).
/// When the plant exits or is replaced it detaches and looks again. Nothing it touches can
/// block: a dead plant only means no more samples.
class LoopChannelAnswerer {
 public:
  /// The command to post for `sample` (received at `received_ns`, CLOCK_MONOTONIC), or null.
  using Answer = std::function<const ::maglev::msg::VoltageCommand*(
      const ::maglev::msg::PlantSample& sample, std::int64_t received_ns)>;
  /// Tries to attach at once (attached() says whether it did), then starts the thread.
  /// `slice_ns` > 0: the answering thread asks for that time slice (transport::set_thread_slice).
  /// `origin`: this process's DDS participant (GUID prefix), written into every command: the
  /// plant takes a key's commands only from the participant that owns the key.
  LoopChannelAnswerer(int domain, std::string rig, Answer answer, std::function<void()> on_attached,
                      std::int64_t slice_ns = 0, std::array<std::uint8_t, 12> origin = {});
  ~LoopChannelAnswerer();
  LoopChannelAnswerer(const LoopChannelAnswerer&) = delete;
  LoopChannelAnswerer& operator=(const LoopChannelAnswerer&) = delete;

  /// Stops the thread (no more answers after it returns). Idempotent.
  void stop();
  bool attached() const { return attached_.load(std::memory_order_acquire); }
  /// Answers the plant's slots had no room for (more controller keys than slots).
  std::uint64_t post_failures() const { return post_failures_.load(std::memory_order_relaxed); }
  std::uint64_t attachments() const { return attachments_.load(std::memory_order_relaxed); }

 private:
  bool try_attach();
  void run();

  const int domain_;
  const std::string rig_;
  Answer answer_;
  std::function<void()> on_attached_;
  std::int64_t slice_ns_ = 0;
  std::array<std::uint8_t, 12> origin_{};
  std::unique_ptr<transport::LoopChannelClient> client_;  // the answerer thread's, once started
  std::atomic<bool> attached_{false};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> post_failures_{0};
  std::atomic<std::uint64_t> attachments_{0};
  bool announced_ = false;
  std::thread thread_;
};

}  // namespace maglev::controller_node
