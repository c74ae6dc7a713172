#include "plant_server/disturbed_rig.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace maglev::plant_server {

ScenarioRig::ScenarioRig(std::unique_ptr<core::PlantModel> model, core::DisturbanceProgram program,
                         core::SensorModel sensors, core::ActuatorSaturation actuator)
    : model_(model.get()),
      // SimulatedRig owns the model for its whole life and never replaces it: model_ stays valid.
      inner_(model != nullptr ? std::make_unique<SimulatedRig>(std::move(model)) : nullptr),
      program_(std::move(program)),
      sensors_(std::move(sensors)),
      actuator_(actuator) {
  check();
}

ScenarioRig::ScenarioRig(std::unique_ptr<RigBackend> inner, core::PlantModel* model,
                         core::DisturbanceProgram program, core::SensorModel sensors,
                         core::ActuatorSaturation actuator)
    : model_(model),
      inner_(std::move(inner)),
      program_(std::move(program)),
      sensors_(std::move(sensors)),
      actuator_(actuator) {
  check();
}

void ScenarioRig::check() const {
  if (inner_ == nullptr) throw std::invalid_argument("ScenarioRig: no backend or plant model");
  if (!program_.empty() && model_ == nullptr) {
    throw std::invalid_argument(
        "ScenarioRig: disturbance forces act on a simulated plant; this backend has no model "
        "(real rigs take sensor and actuator models only)");
  }
  if (!program_.empty() && program_.channel_count() != inner_->channel_count()) {
    throw std::invalid_argument("ScenarioRig: the program has " +
                                std::to_string(program_.channel_count()) + " channels, the rig " +
                                std::to_string(inner_->channel_count()));
  }
  actuator_.validate();
}

void ScenarioRig::apply_disturbance() {
  if (rotor_ != nullptr && !speed_.empty()) {
    const double t = rotor_->time_s();
    const double speed = speed_.at(t);
    if (speed != rotor_->rotor_speed_rad_s()) {
      rotor_->set_rotor_speed_rad_s(speed);
      for (std::size_t i = 0; i < program_.source_count(); ++i)
        program_.set_unbalance_speed(i, speed, t);
    }
  }
  if (model_ == nullptr || program_.empty()) return;
  force_n_ = program_.force_at(model_->time_s());
  const auto n =
      static_cast<std::size_t>(std::clamp(model_->channel_count(), 0, core::kMaxChannels));
  model_->set_disturbance_force_n(std::span<const double>(force_n_.data(), n));
}

bool ScenarioRig::read(core::PlantSignals& signals) {
  apply_disturbance();  // the force over [t_k, t_k + Ts), fixed before the loop samples y_k
  force_fresh_ = true;
  if (!inner_->read(signals)) {
    signals.gap_m = reading_gap_m_;
    signals.coil_current_a = reading_current_a_;
    return false;
  }
  true_gap_m_ = signals.gap_m;
  true_current_a_ = signals.coil_current_a;
  if (!sensors_.is_ideal()) {
    // The sensor model needs the channel count; a backend may leave it to the loop.
    if (signals.channel_count == 0) signals.channel_count = inner_->channel_count();
    sensors_.apply(signals);
  }
  reading_gap_m_ = signals.gap_m;
  reading_current_a_ = signals.coil_current_a;
  return true;
}

void ScenarioRig::write(std::span<const double> voltage_v) {
  for (std::size_t c = 0; c < drive_v_.size(); ++c) {
    drive_v_[c] = c < voltage_v.size() ? voltage_v[c] : 0.0;
  }
  const auto n =
      static_cast<std::size_t>(std::clamp(inner_->channel_count(), 0, core::kMaxChannels));
  drive_clipped_ = actuator_.apply(std::span<double>(drive_v_.data(), n));
  inner_->write(std::span<const double>(drive_v_.data(), drive_v_.size()));
}

void ScenarioRig::finish_tick(double dt_s) {
  if (!force_fresh_) apply_disturbance();  // a tick without read(): still on schedule
  force_fresh_ = false;
  inner_->finish_tick(dt_s);
}

}  // namespace maglev::plant_server
