// What happens at one tick of the plant: which voltage is applied, the local guard, the
// reference, live switching and landing. No DDS here: plant_node.h wires it to topics.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

#include "config/guard_config.h"
#include "core/controller.h"
#include "core/injection.h"
#include "core/signals.h"
#include "plant_server/command_mailbox.h"
#include "plant_server/rig_backend.h"
#include "transport/wire_types.h"

namespace maglev::plant_server {

namespace wire = transport::wire;

/// Plant modes, as the wire's PLANT_MODE_* (the same numbers by construction).
enum class PlantMode : std::uint32_t {
  kOff = wire::PLANT_MODE_OFF,
  kArmed = wire::PLANT_MODE_ARMED,
  kLevitate = wire::PLANT_MODE_LEVITATE,
  kLand = wire::PLANT_MODE_LAND,
  kFallback = wire::PLANT_MODE_FALLBACK,
  kEstop = wire::PLANT_MODE_ESTOP
};

/// The selected controller's command drives the coils (levitating or landing under it).
constexpr bool controller_drives(PlantMode mode) {
  return mode == PlantMode::kLevitate || mode == PlantMode::kLand;
}
/// Someone drives the coils: the selected controller or the guard's fallback.
constexpr bool drives_coils(PlantMode mode) {
  return controller_drives(mode) || mode == PlantMode::kFallback;
}
/// The coils are energised (ARMED holds them at 0 V while the controllers track in shadow).
constexpr bool energised(PlantMode mode) { return mode == PlantMode::kArmed || drives_coils(mode); }

/// Flag bits of a tick: the wire's SAMPLE_FLAG_*.
namespace tick_flags {
inline constexpr std::uint32_t kEnergised = wire::SAMPLE_FLAG_ENERGISED,
                               kHolding = wire::SAMPLE_FLAG_HOLDING,
                               kGuardActive = wire::SAMPLE_FLAG_GUARD_ACTIVE,
                               kClamped = wire::SAMPLE_FLAG_CLAMPED,
                               kLanded = wire::SAMPLE_FLAG_LANDED,
                               kLockstep = wire::SAMPLE_FLAG_LOCKSTEP;
}

/// The supervisor's directive as the loop needs it (a plain copy of the wire type).
struct Directive {
  std::uint64_t directive_seq = 0;
  PlantMode mode = PlantMode::kOff;
  std::uint32_t active_key = 0;
  std::uint64_t switch_at_seq = 0;
  core::ChannelArray reference_target_m{};
  double reference_rate_m_s = 0.0;  // 0: jump to the target
  int wait_key_count = 0;
  std::array<std::uint32_t, wire::MAX_LOCKSTEP_WAIT_KEYS> wait_keys{};
};

/// Rig limits and guard settings, from the rig file (plant_server/plant_setup.h: loop_settings).
struct LoopSettings {
  double sample_period_s = 1e-4;  ///< Ts [s]
  config::GuardConfig guard;      ///< hold, heartbeat, landing and touchdown parameters
  core::VoltageLimits voltage_limits;
  double current_max_a = 3.0;          ///< drive that would raise |i| beyond this is cut [A]
  core::ChannelArray support_gap_m{};  ///< where the object rests, per channel [m]
};

/// Everything the node publishes about one tick.
struct TickRecord {
  core::PlantSignals signals;    // y_k, r_k, u_k
  std::uint32_t active_key = 0;  // whose command is u_k
  PlantMode mode = PlantMode::kOff;
  std::uint32_t flags = 0;
  bool deadline_miss = false;    // the active controller's answer to k-1 was missing
  bool command_applied = false;  // u_k is the active controller's fresh answer
  std::int64_t command_received_ns = 0;
  bool switched = false;       // the active controller changed at this tick
  bool guard_engaged = false;  // the guard took over at this tick
  bool sample_valid = true;    // y_k was measured at this tick (false: y_{k-1} held)
  double injection_v = 0.0;    // the scenario's test voltage added to u_k on its channel [V]
};

/// The plant's per-tick logic. prepare(k) decides u_k and samples y_k; the caller then
/// publishes the record and calls apply(), which drives the rig over [t_k, t_k+Ts). The
/// local guard lives here because it must work with no network at all: voltage clamp,
/// NaN/Inf rejection, a current limit, hold-then-fallback on missing commands, and a
/// landing when the supervisor is lost. The fallback is a controller run inside the plant
/// that tracks the applied voltage every tick, so its takeover is bumpless; it lands the
/// object by ramping the reference to the support and then de-energises. Allocation-free.
class PlantLoop {
 public:
  PlantLoop(RigBackend& rig, std::unique_ptr<core::Controller> fallback,
            const LoopSettings& settings);

  /// Tick k. `directive` is the newest directive; `supervisor_alive` whether its heartbeat
  /// is fresh; `stop_requested` asks for a guarded landing (Ctrl-C).
  const TickRecord& prepare(std::uint64_t k, const Directive& directive,
                            const CommandMailbox& mailbox, bool supervisor_alive,
                            bool stop_requested);
  void apply();
  /// A scenario's test voltage (ISO 14839-3 sensitivity). Where it enters, and why there:
  ///  1. u_k is chosen (the active controller's answer, or the hold) and the guard clamps it
  ///     (voltage limits, current cut): u_k is what PlantSignals::applied_voltage_v, plant/sample
  ///     and the recording report, and what every controller's track() sees.
  ///  2. Only in LEVITATE (never ARMED, LAND or under the guard's fallback) and inside the
  ///     injection's window, d_k is added on its channel: drive = u_k + d_k.
  ///  3. The guard clamps the drive again with the same limits (kClamped when it clips), so the
  ///     injection can never take a coil beyond what the guard allows.
  ///  4. The rig's write() gets the drive; a ScenarioRig clips it to the actuator rails there.
  /// d_k stays out of applied_voltage_v on purpose: the laws' track() reads a difference between
  /// the applied voltage and their own last output as saturation and would re-solve their
  /// integrators to absorb d — the loop would no longer be the one under test. The voltage at the
  /// coil is therefore applied_voltage_v + d_k, which the review tool rebuilds exactly from the
  /// recorded scenario text (tools/review/sensitivity.h). Set before the loop starts; throws
  /// std::invalid_argument for a channel the rig does not have or another sample period.
  void set_injection(core::Multisine injection);
  const core::Multisine& injection() const { return injection_; }
  /// The drive of this tick, u_k plus the injection, after the guard (what apply() writes).
  const core::ChannelArray& drive_v() const { return drive_v_; }
  /// Sets the drive to 0 V at once (process exit, e-stop without a loop).
  void de_energise();

  PlantMode mode() const { return mode_; }
  std::uint32_t active_key() const { return active_key_; }
  std::uint64_t guard_engagements() const { return guard_engagements_; }
  /// LEVITATE directives refused because the guard had landed the object and no OFF, ARMED or
  /// ESTOP directive has come since. Read from any thread.
  std::uint64_t levitate_refused_after_guard() const {
    return levitate_refused_after_guard_.load(std::memory_order_relaxed);
  }
  std::uint64_t commands_rejected_invalid() const { return rejected_invalid_; }
  /// Ticks whose rig read() had no valid measurement.
  std::uint64_t invalid_samples() const { return invalid_samples_; }
  const LoopSettings& settings() const { return settings_; }

 private:
  // The steps of prepare(), in their order within a tick.
  bool read_sample(std::uint64_t k);
  void take_directive(const Directive& directive);
  void switch_if_due(std::uint64_t k);
  void land_without_supervisor(bool supervisor_alive, bool stop_requested);
  /// u_k while the selected controller drives: its fresh answer to y_{k-1}, else the held u_{k-1}.
  void choose_controller_command(std::uint64_t k, const CommandMailbox& mailbox,
                                 core::ChannelArray& u, std::uint32_t& flags);
  /// u_k while the guard drives: the fallback law's answer to y_{k-1}, else a decaying hold.
  void choose_fallback_command(core::ChannelArray& u) const;
  bool check_touchdown();
  void apply_local_limits(core::ChannelArray& u, std::uint32_t& flags) const;
  /// The guard's limits on one channel's voltage: range, then the current cut.
  double guard_limit(int c, double voltage_v, std::uint32_t& flags) const;
  void add_injection(std::uint64_t k, std::uint32_t& flags);
  void shadow_fallback();
  std::uint32_t state_flags(bool on_support) const;

  void accept_directive(const Directive& directive);
  void enter_fallback();
  void set_landing_target();
  void update_reference();

  RigBackend& rig_;
  std::unique_ptr<core::Controller> fallback_;
  LoopSettings settings_;
  int channels_ = 0;  // the rig's channel count
  TickRecord record_;

  PlantMode mode_ = PlantMode::kOff;
  std::uint64_t last_directive_seq_ = 0;
  std::uint32_t active_key_ = 0;
  std::uint32_t pending_key_ = 0;
  std::uint64_t pending_at_seq_ = 0;
  bool switch_pending_ = false;
  core::ChannelArray reference_m_{};
  core::ChannelArray reference_target_m_{};
  double reference_rate_m_s_ = 0.0;
  bool reference_follows_gap_ = true;
  core::ChannelArray applied_v_{};
  core::ChannelArray drive_v_{};  // applied_v_ plus the injection, what the rig gets
  core::Multisine injection_;
  core::ChannelArray fallback_next_v_{};
  int consecutive_misses_ = 0;
  int landed_ticks_ = 0;
  bool resting_ = false;             // landing, reference at its target: the gaps are watched
  core::ChannelArray rest_gap_m_{};  // the gaps the current resting window started at
  std::uint64_t guard_engagements_ = 0;
  // Set when the guard takes over; cleared by the supervisor's next OFF, ARMED or ESTOP.
  bool guard_latched_ = false;
  std::atomic<std::uint64_t> levitate_refused_after_guard_{0};
  std::uint64_t rejected_invalid_ = 0;
  std::uint64_t invalid_samples_ = 0;
  bool previous_sample_valid_ = true;
};

}  // namespace maglev::plant_server
