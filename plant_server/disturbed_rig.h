// A rig backend that runs a scenario around another backend: disturbance forces into the
// simulated physics, sensor imperfections onto what is read, the power stage's rails onto what
// is written — with the true values kept so the node can record both.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "core/disturbance.h"
#include "core/plant_model.h"
#include "core/rigid_plants/amb_rotor.h"
#include "core/signals.h"
#include "plant_server/rig_backend.h"

namespace maglev::plant_server {

/// Decorator of a RigBackend (normally the SimulatedRig) that makes a scenario happen, tick by
/// tick and allocation-free: read() first evaluates the DisturbanceProgram at the model's time
/// t_k and hands that force to the plant model (held over [t_k, t_k + Ts), the tick the plant
/// loop is about to drive), then reads the inner backend, keeps the true gaps and currents, and
/// applies the SensorModel to what it returns; write() clips the drive to the ActuatorSaturation
/// (the amplifier's rails, after the plant guard's own clamp) before passing it on. The force
/// and the true values of tick k are available from read(k) until the next read(), so the node
/// can put them into tick k's record. Disturbance forces need a plant model to act on: with real
/// I/O (model == nullptr) only sensors and saturation apply, and a non-empty program is refused.
class ScenarioRig final : public RigBackend {
 public:
  /// The simulator: `model` runs inside a SimulatedRig (which resets it to rest).
  ScenarioRig(std::unique_ptr<core::PlantModel> model, core::DisturbanceProgram program,
              core::SensorModel sensors, core::ActuatorSaturation actuator);
  /// Any backend; `model` is the model `inner` simulates, or nullptr for real I/O. Throws
  /// std::invalid_argument for a disturbance program without a model or whose channel count
  /// differs from the backend's.
  ScenarioRig(std::unique_ptr<RigBackend> inner, core::PlantModel* model,
              core::DisturbanceProgram program, core::SensorModel sensors,
              core::ActuatorSaturation actuator);

  std::string_view kind() const override { return inner_->kind(); }
  int channel_count() const override { return inner_->channel_count(); }
  /// False when the inner backend had no valid measurement: `signals` then repeats the last
  /// valid reading as this rig reported it (not a fresh noise draw on a stale sample).
  bool read(core::PlantSignals& signals) override;
  void write(std::span<const double> voltage_v) override;
  void finish_tick(double dt_s) override;

  /// Disturbance force applied over the current tick, per channel [N] (0 without a model).
  const core::ChannelArray& disturbance_force_n() const { return force_n_; }
  /// Gaps and currents before the sensor model, as of the last read() [m], [A].
  const core::ChannelArray& true_gap_m() const { return true_gap_m_; }
  const core::ChannelArray& true_coil_current_a() const { return true_current_a_; }
  /// The drive after the actuator saturation, as of the last write() [V].
  const core::ChannelArray& drive_v() const { return drive_v_; }
  /// Whether the last write() was clipped by the actuator saturation.
  bool drive_clipped() const { return drive_clipped_; }
  /// Runs the simulated rotor's speed along `profile` in plant time, the program's unbalance
  /// sources with it (a run-up or a speed step during an experiment); `rotor` is the model
  /// inside this rig. Set before the loop starts.
  void set_rotor_speed_profile(core::AmbRotorPlant* rotor, core::RotorSpeedProfile profile) {
    rotor_ = rotor;
    speed_ = std::move(profile);
  }
  /// The program, e.g. to change an unbalance speed at run time (loop thread only).
  core::DisturbanceProgram& program() { return program_; }
  const core::PlantModel* model() const { return model_; }

 private:
  void apply_disturbance();
  void check() const;

  // model_ before inner_: the simulator constructor takes the pointer before moving the model.
  core::PlantModel* model_;  // owned by inner_ (or by the caller), may be null
  std::unique_ptr<RigBackend> inner_;
  core::DisturbanceProgram program_;
  core::SensorModel sensors_;
  core::ActuatorSaturation actuator_;
  core::ChannelArray force_n_{};
  core::ChannelArray true_gap_m_{};
  core::ChannelArray true_current_a_{};
  core::ChannelArray drive_v_{};
  core::ChannelArray reading_gap_m_{};  // the last valid reading, after the sensor model
  core::ChannelArray reading_current_a_{};
  bool drive_clipped_ = false;
  bool force_fresh_ = false;              // read() set this tick's force; finish_tick() need not
  core::AmbRotorPlant* rotor_ = nullptr;  // with a speed profile: the model it drives
  core::RotorSpeedProfile speed_;
};

}  // namespace maglev::plant_server
