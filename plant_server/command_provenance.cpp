#include "plant_server/command_provenance.h"

namespace maglev::plant_server {

CommandProvenance::CommandProvenance(std::int64_t controller_lost_after_ns,
                                     std::int64_t supervisor_lost_after_ns)
    : controller_lost_after_ns_(controller_lost_after_ns),
      supervisor_lost_after_ns_(supervisor_lost_after_ns) {}

CommandProvenance::Slot* CommandProvenance::find(std::uint32_t key) noexcept {
  for (auto& slot : slots_) {
    if (slot.key.load(std::memory_order_acquire) == key) return &slot;
  }
  return nullptr;
}

const CommandProvenance::Slot* CommandProvenance::find(std::uint32_t key) const noexcept {
  for (const auto& slot : slots_) {
    if (slot.key.load(std::memory_order_acquire) == key) return &slot;
  }
  return nullptr;
}

void CommandProvenance::refused(std::atomic<std::uint64_t>& counter, std::uint32_t key,
                                const Origin& from) noexcept {
  // Always under mutex_: last_refusal_ has one writer at a time.
  counter.fetch_add(1, std::memory_order_relaxed);
  last_refusal_.store(Refusal{from, key});
}

CommandProvenance::Verdict CommandProvenance::claim_locked(std::uint32_t key, const Origin& from,
                                                           std::int64_t now_ns) {
  if (key == 0) return Verdict::kRefused;  // 0 names no controller (PlantSample: "none")
  Slot* slot = find(key);
  if (slot == nullptr) {
    slot = find(0);
    if (slot == nullptr) return Verdict::kFull;
    slot->binding.store(Binding{from, true});
    slot->last_heard_ns = now_ns;
    slot->key.store(key, std::memory_order_release);  // last: a lock-free reader finds it bound
    return Verdict::kBound;
  }
  Binding binding;
  slot->binding.load(binding);
  if (binding.bound && binding.origin == from) {
    slot->last_heard_ns = now_ns;
    return Verdict::kOwner;
  }
  if (!binding.bound || now_ns - slot->last_heard_ns > controller_lost_after_ns_) {
    slot->binding.store(Binding{from, true});
    slot->last_heard_ns = now_ns;
    return Verdict::kBound;
  }
  return Verdict::kRefused;
}

CommandProvenance::Verdict CommandProvenance::on_controller_status(std::uint32_t key,
                                                                   const Origin& from,
                                                                   std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  const Verdict verdict = claim_locked(key, from, now_ns);
  if (verdict == Verdict::kRefused || verdict == Verdict::kFull)
    refused(claims_refused_, key, from);
  return verdict;
}

CommandProvenance::Verdict CommandProvenance::on_dds_command(std::uint32_t key, const Origin& from,
                                                             std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  const Verdict verdict = claim_locked(key, from, now_ns);
  if (verdict == Verdict::kRefused || verdict == Verdict::kFull) {
    refused(commands_refused_, key, from);
  }
  return verdict;
}

CommandProvenance::Verdict CommandProvenance::on_loop_command(std::uint32_t key, const Origin& from,
                                                              std::uint64_t sample_seq,
                                                              std::int64_t now_ns) noexcept {
  if (const Slot* slot = find(key); slot != nullptr && key != 0) {
    Binding binding;
    if (slot->binding.try_load(binding) && binding.bound && binding.origin == from) {
      return Verdict::kOwner;  // the path of every tick: no lock, no write
    }
  }
  // Unbound, another participant's, or being written: decide under the mutex, if it is free.
  if (!mutex_.try_lock()) return Verdict::kBusy;
  std::lock_guard lock(mutex_, std::adopt_lock);
  const Verdict verdict = claim_locked(key, from, now_ns);
  if (verdict == Verdict::kRefused || verdict == Verdict::kFull) {
    Slot* slot = find(key);
    const bool counted = slot != nullptr && slot->last_refused_seq == sample_seq + 1;
    if (!counted) {
      if (slot != nullptr) slot->last_refused_seq = sample_seq + 1;  // +1: seq 0 counts too
      refused(commands_refused_, key, from);
    }
  }
  return verdict;
}

CommandProvenance::Verdict CommandProvenance::supervisor_locked(const Origin& from,
                                                                std::int64_t now_ns) {
  if (supervisor_.bound && supervisor_.origin == from) {
    supervisor_heard_ns_ = now_ns;
    return Verdict::kOwner;
  }
  if (!supervisor_.bound || now_ns - supervisor_heard_ns_ > supervisor_lost_after_ns_) {
    supervisor_ = Binding{from, true};
    supervisor_heard_ns_ = now_ns;
    return Verdict::kBound;
  }
  refused(directives_refused_, 0, from);
  return Verdict::kRefused;
}

CommandProvenance::Verdict CommandProvenance::on_supervisor(const Origin& from,
                                                            std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  return supervisor_locked(from, now_ns);
}

CommandProvenance::Verdict CommandProvenance::on_directive(const Origin& from,
                                                           std::uint64_t directive_seq,
                                                           std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  const bool owner = supervisor_.bound && supervisor_.origin == from;
  const bool may_bind =
      !supervisor_.bound || now_ns - supervisor_heard_ns_ > supervisor_lost_after_ns_;
  if (owner || may_bind) {
    // Judged before binding: a stale directive must not win the binding for its sender.
    if (directive_seq <= last_directive_seq_) {
      if (directive_seq < last_directive_seq_) refused(directives_refused_, 0, from);
      return Verdict::kStale;
    }
  }
  const Verdict verdict = supervisor_locked(from, now_ns);
  if (verdict != Verdict::kRefused) last_directive_seq_ = directive_seq;
  return verdict;
}

void CommandProvenance::refuse_directive(const Origin& from) {
  std::lock_guard lock(mutex_);
  refused(directives_refused_, 0, from);
}

void CommandProvenance::on_participant_lost(const Origin& who) {
  std::lock_guard lock(mutex_);
  for (auto& slot : slots_) {
    if (slot.key.load(std::memory_order_relaxed) == 0) continue;
    Binding binding;
    slot.binding.load(binding);
    if (binding.bound && binding.origin == who) slot.binding.store(Binding{});
  }
  if (supervisor_.bound && supervisor_.origin == who) supervisor_ = Binding{};
}

CommandProvenance::Refusal CommandProvenance::last_refusal() const {
  Refusal refusal;
  last_refusal_.load(refusal);
  return refusal;
}

bool CommandProvenance::try_last_refusal(Refusal& out) const noexcept {
  for (int attempt = 0; attempt < 4; ++attempt) {
    if (last_refusal_.try_load(out)) return true;
  }
  return false;
}

bool CommandProvenance::owner_of(std::uint32_t key, Origin& out) const {
  const Slot* slot = find(key);
  if (slot == nullptr || key == 0) return false;
  Binding binding;
  slot->binding.load(binding);
  if (binding.bound) out = binding.origin;
  return binding.bound;
}

bool CommandProvenance::supervisor(Origin& out) const {
  std::lock_guard lock(mutex_);
  if (supervisor_.bound) out = supervisor_.origin;
  return supervisor_.bound;
}

}  // namespace maglev::plant_server
