#include "core/current_command_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core {

void CurrentCommandStage::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("CurrentCommandStage." + what);
  };
  if (drive.kind == DriveKind::kCurrentAmplifier) {
    if (!(drive.transconductance_a_per_v > 0.0) || !(drive.current_limit_a > 0.0)) {
      fail("drive: transconductance_a_per_v and current_limit_a must be > 0");
    }
  } else if (!(coil_resistance_ohm >= 0.0) || !(current_loop_gain_v_per_a >= 0.0) ||
             !(coil_resistance_ohm + current_loop_gain_v_per_a > 0.0)) {
    fail("coil_resistance_ohm and current_loop_gain_v_per_a must be >= 0, not both 0");
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) fail("voltage_limits: min_v must be < max_v");
}

CurrentCommandController::CurrentCommandController(const StateSpaceControllerConfig& law,
                                                   const CurrentCommandStage& stage,
                                                   std::string_view kind)
    : law_(law),
      stage_((stage.validate(), stage)),
      current_loop_(stage.coil_resistance_ohm, stage.current_loop_gain_v_per_a),
      kind_(kind) {}

void CurrentCommandController::reset() {
  law_.reset();
  current_a_.fill(0.0);
  primed_ = false;
}

double CurrentCommandController::command_for(double current_a, double coil_current_a) const {
  if (stage_.drive.kind == DriveKind::kCurrentAmplifier) {
    return current_a / stage_.drive.transconductance_a_per_v;
  }
  return current_loop_.voltage_v(current_a, coil_current_a);
}

double CurrentCommandController::current_for(double command_v, double coil_current_a) const {
  if (stage_.drive.kind == DriveKind::kCurrentAmplifier) {
    // The stage clamps its reference: tracking what it really commands is the anti-windup.
    return std::clamp(stage_.drive.transconductance_a_per_v * command_v,
                      -stage_.drive.current_limit_a, stage_.drive.current_limit_a);
  }
  return current_loop_.current_command_a(command_v, coil_current_a);
}

void CurrentCommandController::step(const PlantSignals& s, std::span<double> voltage_v) {
  const int channels = law_.channel_count();
  std::array<double, kMaxChannels> current{};
  law_.step(s, std::span<double>(current.data(), static_cast<std::size_t>(channels)));
  for (int c = 0; c < channels; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    current_a_[cu] = current[cu];
    last_coil_a_[cu] = s.coil_current_a[cu];
    const double command_v =
        stage_.voltage_limits.clamp(command_for(current[cu], s.coil_current_a[cu]));
    if (cu < voltage_v.size()) voltage_v[cu] = command_v;
  }
  primed_ = true;
}

void CurrentCommandController::track(const PlantSignals& s) {
  shifted_ = s;
  for (int c = 0; c < law_.channel_count(); ++c) {
    const auto cu = static_cast<std::size_t>(c);
    // The applied command answered the previous sample, at that sample's coil current (a cold
    // start has only this one).
    const double coil_a = primed_ ? last_coil_a_[cu] : s.coil_current_a[cu];
    shifted_.applied_voltage_v[cu] = current_for(s.applied_voltage_v[cu], coil_a);
  }
  law_.track(shifted_);
}

}  // namespace maglev::core
