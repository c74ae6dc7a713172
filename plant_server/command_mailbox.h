// Newest command per controller, from the DDS listener or the loop channel to the 10 kHz loop.
#pragma once

#include <cstdint>
#include <memory>
#include <type_traits>

#include "core/signals.h"
#include "plant_server/command_provenance.h"
#include "transport/loop_channel.h"

namespace maglev::plant_server {

/// One controller's newest command as the loop sees it.
using ReceivedCommand = transport::LoopCommand;
static_assert(std::is_same_v<decltype(ReceivedCommand::voltage_v), core::ChannelArray>,
              "the loop channel carries as many channels as the core");

/// The loop's view of the controllers' answers: transport::CommandSlots (one lock-free
/// Seqlock slot per controller key, a futex doorbell for lockstep waits), either the plant's
/// own or those of its loop channel, where controllers of this host post their answers
/// themselves. The DDS listener posts the answers that came over the network into the same
/// slots, so the loop reads one place whichever way a command came, and never waits on
/// anything a peer holds: a read that keeps overlapping writes gives up after a few attempts
/// (the command is then not in yet).
class CommandMailbox {
 public:
  static constexpr int kSlots = transport::CommandSlots::kSlots;

  /// Slots of its own (commands over DDS only).
  CommandMailbox() : owned_(std::make_unique<transport::CommandSlots>()), slots_(owned_.get()) {}
  /// The slots of a loop channel, shared with the controllers of this host.
  explicit CommandMailbox(transport::CommandSlots& slots) : slots_(&slots) {}

  /// Reads take a key's command only from the participant `provenance` bound it to (the loop
  /// channel's commands say who posted them); without one, from anyone.
  void set_provenance(CommandProvenance* provenance) { provenance_ = provenance; }

  /// Listener side. `now_ns` is the receipt time, `origin` the writer's participant.
  void post(std::uint32_t key, std::uint64_t sample_seq, int channel_count, const double* voltage_v,
            std::int64_t now_ns, const CommandProvenance::Origin& origin = {}) {
    ReceivedCommand command;
    command.controller_key = key;
    command.origin = origin;
    command.sample_seq = sample_seq;
    command.received_ns = now_ns;
    command.channel_count = channel_count;
    for (int c = 0; c < core::kMaxChannels; ++c) {
      command.voltage_v[c] = c < channel_count ? voltage_v[c] : 0.0;
    }
    slots_->post(command);
  }

  /// Loop side: the newest command of `key`; false if it never sent one (or, rarely, a write
  /// kept overlapping the read: the newest command is then not in yet).
  bool read(std::uint32_t key, ReceivedCommand& out) const {
    if (!slots_->read(key, out)) return false;
    if (provenance_ == nullptr) return true;
    const auto verdict =
        provenance_->on_loop_command(key, out.origin, out.sample_seq, out.received_ns);
    return verdict == CommandProvenance::Verdict::kOwner ||
           verdict == CommandProvenance::Verdict::kBound;
  }

  /// Newest sample_seq answered by `key` (0 if none).
  std::uint64_t answered_seq(std::uint32_t key) const {
    ReceivedCommand c;
    return read(key, c) ? c.sample_seq : 0;
  }

  /// Lockstep and paced: waits until `done()` holds or `timeout_ns` passes. Polls `done` for
  /// up to `poll_ns` first (no system call, no wake-up), then parks until a post; `done` is
  /// re-evaluated on every post. Returns done() at exit.
  template <class Predicate>
  bool wait_for(Predicate done, std::int64_t timeout_ns, std::int64_t poll_ns = 0) {
    return slots_->wait_for(done, timeout_ns, poll_ns);
  }

  std::uint64_t overflow_count() const { return slots_->overflow_count(); }

 private:
  std::unique_ptr<transport::CommandSlots> owned_;
  transport::CommandSlots* slots_;
  CommandProvenance* provenance_ = nullptr;
};

}  // namespace maglev::plant_server
