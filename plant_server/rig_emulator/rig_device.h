// The firmware side of plant_server/RIG_PROTOCOL.md, run on a simulated plant: what an I/O
// board does with each COMMAND frame, and its watchdog. No sockets, so the device logic is
// tested as plainly as the frames are; maglev-rig-emulator puts it on UDP.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "core/plant_model.h"
#include "plant_server/rig_frames.h"

namespace maglev::plant_server {

struct RigDeviceCounters {
  std::uint64_t commands_applied = 0;  // COMMANDs that drove one tick
  std::uint64_t syncs = 0;             // SYNC requests answered
  std::uint64_t stale = 0;             // COMMANDs with a seq already applied (ignored)
  std::uint64_t missed_ticks = 0;      // ticks whose COMMAND never came (drive held)
  std::uint64_t crc_errors = 0;        // datagrams with a bad CRC (ignored)
  std::uint64_t malformed = 0;         // other rejected datagrams (ignored)
  std::uint64_t estops = 0;            // ESTOP commands
  std::uint64_t watchdog_trips = 0;    // de-energised for lack of valid commands
};

/// An emulated rig I/O board in lockstep with its host. It owns a simulated plant and the
/// plant's time: each valid COMMAND{seq=k} drives the plant over one tick Ts with its
/// voltages and is answered by SAMPLE{seq=k+1}; a seq beyond the next one means commands
/// were lost, and the board fills those ticks with the drive it was holding, as real
/// hardware would, so plant time stays k·Ts. Stale and duplicate commands never advance
/// the plant twice. The watchdog is the firmware requirement of RIG_PROTOCOL.md: no valid
/// command for `watchdog_ns` of wall-clock time, or a command gap longer than that in
/// ticks, de-energises the coils and latches until the host sends a de-energised command;
/// ESTOP latches likewise. Rejected datagrams are counted and change nothing.
class RigDevice {
 public:
  RigDevice(std::unique_ptr<core::PlantModel> plant, double sample_period_s,
            std::int64_t watchdog_ns);

  /// Handles one received datagram at wall-clock time `now_ns`; writes the reply SAMPLE to
  /// `reply` and returns its length, or 0 when there is nothing to answer.
  std::size_t handle(std::span<const std::uint8_t> datagram, std::int64_t now_ns,
                     std::span<std::uint8_t> reply);
  /// Watchdog check; call at least every millisecond while idle.
  void poll(std::int64_t now_ns);

  const RigDeviceCounters& counters() const { return counters_; }
  bool energised() const { return energised_; }
  bool latched() const { return watchdog_latched_ || estop_latched_; }
  const core::PlantModel& plant() const { return *plant_; }

 private:
  void trip_watchdog();
  std::size_t answer(std::uint64_t seq, std::span<std::uint8_t> reply);

  std::unique_ptr<core::PlantModel> plant_;
  double sample_period_s_;
  std::int64_t watchdog_ns_;
  std::uint64_t watchdog_ticks_;
  std::uint64_t expected_seq_ = 0;
  bool synced_ = false;
  bool energised_ = false;
  bool watchdog_latched_ = false;
  bool estop_latched_ = false;
  bool command_gap_ = false;
  std::int64_t last_command_ns_ = 0;
  core::ChannelArray drive_v_{};
  RigDeviceCounters counters_;
};

}  // namespace maglev::plant_server
