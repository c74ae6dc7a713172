#include "plant_server/rig_emulator/rig_device.h"

#include <algorithm>
#include <cmath>

namespace maglev::plant_server {

namespace rf = rig_frames;

namespace {
// Longest stretch of lost commands the emulator integrates in one go (10 s at 10 kHz): the
// watchdog has de-energised long before, and the bound keeps one late frame cheap.
constexpr std::uint64_t kMaxCatchUpTicks = 100'000;
}  // namespace

RigDevice::RigDevice(std::unique_ptr<core::PlantModel> plant, double sample_period_s,
                     std::int64_t watchdog_ns)
    : plant_(std::move(plant)),
      sample_period_s_(sample_period_s),
      watchdog_ns_(watchdog_ns),
      // Rounded, not truncated: 5 ms / 100 us must be 50 ticks, not 49.
      watchdog_ticks_(static_cast<std::uint64_t>(std::max<long long>(
          1, std::llround(static_cast<double>(watchdog_ns) * 1e-9 / sample_period_s)))) {
  plant_->reset_to_rest();
}

void RigDevice::trip_watchdog() {
  if (!watchdog_latched_) ++counters_.watchdog_trips;
  watchdog_latched_ = true;
  energised_ = false;
  drive_v_.fill(0.0);
}

void RigDevice::poll(std::int64_t now_ns) {
  if (energised_ && now_ns - last_command_ns_ > watchdog_ns_) trip_watchdog();
}

std::size_t RigDevice::answer(std::uint64_t seq, std::span<std::uint8_t> reply) {
  core::PlantSignals measured;
  plant_->measure(measured);
  rf::Sample s;
  s.seq = seq;
  s.device_time_ns = std::llround(plant_->time_s() * 1e9);
  s.channel_count = plant_->channel_count();
  for (int c = 0; c < s.channel_count; ++c) {
    s.gap_m[c] = static_cast<float>(measured.gap_m[c]);
    s.current_a[c] = static_cast<float>(measured.coil_current_a[c]);
  }
  s.status = (energised_ ? rf::status_bits::kEnergised : 0) |
             (watchdog_latched_ ? rf::status_bits::kWatchdogTripped : 0) |
             (estop_latched_ ? rf::status_bits::kEstopLatched : 0) |
             (command_gap_ ? rf::status_bits::kCommandGap : 0);
  command_gap_ = false;
  return rf::encode_sample(s, reply);
}

std::size_t RigDevice::handle(std::span<const std::uint8_t> datagram, std::int64_t now_ns,
                              std::span<std::uint8_t> reply) {
  poll(now_ns);  // the watchdog may have expired before this frame came in
  rf::Command c;
  const rf::DecodeError e = rf::decode_command(datagram, plant_->channel_count(), c);
  if (e == rf::DecodeError::kBadCrc) {
    ++counters_.crc_errors;
    return 0;
  }
  if (e != rf::DecodeError::kOk) {
    ++counters_.malformed;
    return 0;
  }
  if (c.flags & rf::command_flags::kEstop) {
    // Whatever its seq: an emergency stop is never "stale".
    ++counters_.estops;
    estop_latched_ = true;
    energised_ = false;
    drive_v_.fill(0.0);
    last_command_ns_ = now_ns;
    return 0;
  }
  if (c.flags & rf::command_flags::kSync) {
    ++counters_.syncs;
    expected_seq_ = c.seq;
    synced_ = true;
    last_command_ns_ = now_ns;
    return answer(c.seq, reply);
  }
  if (!synced_) {
    expected_seq_ = c.seq;  // a host that skipped SYNC: start from its numbering
    synced_ = true;
  }
  if (c.seq < expected_seq_) {
    ++counters_.stale;  // replayed or duplicated: the tick has been driven already
    return 0;
  }
  // Lost commands: their ticks passed with the held drive, until the watchdog's length of
  // plant time, then de-energised (the same rule as the wall-clock watchdog).
  const std::uint64_t missed = c.seq - expected_seq_;
  if (missed > 0) {
    counters_.missed_ticks += missed;
    command_gap_ = true;
    const std::uint64_t run = std::min(missed, kMaxCatchUpTicks);
    for (std::uint64_t i = 0; i < run; ++i) {
      if (i >= watchdog_ticks_ && energised_) trip_watchdog();
      plant_->advance(drive_v_, sample_period_s_);
    }
  }
  last_command_ns_ = now_ns;
  const bool energise = (c.flags & rf::command_flags::kEnergise) != 0;
  // A de-energised command is the host's acknowledgement that the coils are off: only then
  // may a latched trip clear, so the drive never comes back by itself.
  if (!energise) watchdog_latched_ = estop_latched_ = false;
  energised_ = energise && !watchdog_latched_ && !estop_latched_;
  for (int ch = 0; ch < core::kMaxChannels; ++ch)
    drive_v_[ch] = energised_ && ch < c.channel_count ? static_cast<double>(c.voltage_v[ch]) : 0.0;
  plant_->advance(drive_v_, sample_period_s_);
  ++counters_.commands_applied;
  expected_seq_ = c.seq + 1;
  return answer(c.seq + 1, reply);
}

}  // namespace maglev::plant_server
