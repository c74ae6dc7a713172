// The power stage between a controller's command and a coil: what a rig YAML's `actuator:` block
// describes. Models call terminal_voltage_v() and keep their own electrical equation
// L·di/dt + R·i = e, so the actuator kind is configuration, never model code.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <span>
#include <string_view>
#include <utility>

#include "core/linear_model.h"

namespace maglev::core {

/// How a command reaches a coil. kVoltage: the command is the coil terminal voltage e [V] (a
/// voltage amplifier; paper 000 §2). kCurrentAmplifier: the command is the input of a
/// transconductance stage [V] whose current loop drives the coil towards i_ref = G·command with a
/// first-order bandwidth ω_a, within a current limit and the stage's supply (compliance) voltage;
/// papers 000 §3, 001 and 002 design for such current-driven coils.
enum class DriveKind { kVoltage, kCurrentAmplifier };

/// Parameters of the power stage, one set for every coil of a rig. Only kind matters for
/// kVoltage (the guard's voltage limits bound the command there).
struct CoilDriveParameters {
  DriveKind kind = DriveKind::kVoltage;
  double transconductance_a_per_v = 0.1;  ///< G: commanded current per volt of input [A/V]
  double bandwidth_rad_s = 2000.0;        ///< ω_a: closed current-loop bandwidth [rad/s]
  double current_limit_a = 3.0;           ///< |i_ref| never exceeds this [A]
  double supply_voltage_v = 30.0;         ///< |e| the stage can put across the coil [V]

  /// Terminal voltage e [V] that the stage applies to a coil of inductance L [H] and resistance
  /// R [Ω] carrying `current_a` when commanded with `command_v`. For a current amplifier this is
  /// the ideal first-order current loop e = L·ω_a·(i_ref − i) + R·i, saturated at the supply, so
  /// a large step is slew-limited exactly as a real stage is.
  double terminal_voltage_v(double command_v, double current_a, double inductance_h,
                            double resistance_ohm) const {
    if (kind == DriveKind::kVoltage) return command_v;
    const double reference_a =
        std::clamp(transconductance_a_per_v * command_v, -current_limit_a, current_limit_a);
    const double e_v =
        inductance_h * bandwidth_rad_s * (reference_a - current_a) + resistance_ohm * current_a;
    return std::clamp(e_v, -supply_voltage_v, supply_voltage_v);
  }
};

/// A model linearised with voltage input (coil currents are states with L·di/dt + R·i = e and
/// input c drives current state current_state[c]), re-expressed with `drive`'s command as input:
/// unchanged for kVoltage; for a current amplifier each current row becomes di/dt = ω_a·(G·u − i)
/// (the unsaturated stage) and u_op = I_op/G. Shared by every model so that the drive's
/// linearisation is written once.
inline LinearModel command_linearization(LinearModel voltage_model,
                                         std::span<const int> current_state,
                                         const CoilDriveParameters& drive) {
  if (drive.kind == DriveKind::kVoltage) return voltage_model;
  const double w = drive.bandwidth_rad_s;
  const double g = drive.transconductance_a_per_v;
  for (std::size_t c = 0; c < current_state.size(); ++c) {
    const int row = current_state[c];
    voltage_model.A.row(row).setZero();
    voltage_model.A(row, row) = -w;
    voltage_model.B.row(row).setZero();
    voltage_model.B(row, static_cast<Eigen::Index>(c)) = w * g;
    voltage_model.u_op[static_cast<Eigen::Index>(c)] = voltage_model.x_op[row] / g;
  }
  return voltage_model;
}

/// One channel of a rig as a decentralised design sees it: a single-input current-input model
/// (state x, input the coil current, u_op the operating current I) with the channel's coil
/// L·di/dt + R·i = e appended as the last state (x_op = I, u_op = R·I), then with `drive`'s
/// command as input (command_linearization). Throws nothing; the caller gives a 1-input model.
inline LinearModel coil_channel_model(const LinearModel& current_input, double resistance_ohm,
                                      double inductance_h, const CoilDriveParameters& drive) {
  const Eigen::Index n = current_input.A.rows();
  const double current_a = current_input.u_op[0];
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(n + 1, n + 1);
  model.A.topLeftCorner(n, n) = current_input.A;
  model.A.block(0, n, n, 1) = current_input.B;
  model.A(n, n) = -resistance_ohm / inductance_h;
  model.B = Eigen::MatrixXd::Zero(n + 1, 1);
  model.B(n, 0) = 1.0 / inductance_h;
  model.C = Eigen::MatrixXd::Zero(current_input.C.rows(), n + 1);
  model.C.leftCols(n) = current_input.C;
  model.D = Eigen::MatrixXd::Zero(current_input.C.rows(), 1);
  model.x_op = Eigen::VectorXd::Zero(n + 1);
  model.x_op.head(n) = current_input.x_op;
  model.x_op[n] = current_a;
  model.u_op = Eigen::VectorXd::Constant(1, resistance_ohm * current_a);
  const int current_state = static_cast<int>(n);
  return command_linearization(std::move(model), std::span<const int>(&current_state, 1), drive);
}

/// "voltage" or "current_amplifier", the names a rig YAML uses.
inline std::string_view drive_kind_name(DriveKind kind) {
  return kind == DriveKind::kVoltage ? "voltage" : "current_amplifier";
}

}  // namespace maglev::core
