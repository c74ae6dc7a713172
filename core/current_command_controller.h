#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "core/coil_drive.h"
#include "core/controller.h"
#include "core/current_loop.h"
#include "core/state_space_controller.h"

namespace maglev::core {

/// How CurrentCommandController turns a current command into the rig's command, SI units.
struct CurrentCommandStage {
  /// kCurrentAmplifier: command = i_ref/G; kVoltage: a software CurrentLoop
  /// e = R̂·i_ref + Kc·(i_ref − i) on the measured coil current.
  CoilDriveParameters drive{};
  double coil_resistance_ohm = 10.0;       ///< R̂ (kVoltage only)
  double current_loop_gain_v_per_a = 0.0;  ///< Kc (kVoltage only)
  VoltageLimits voltage_limits{};          ///< the command's range [V]

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// A discrete law designed for current-driven coils (paper 001's H∞ DIA controller: input the gap
/// error, output the coil current) run on a rig's power stage. The law is a
/// StateSpaceController whose "voltages" are amperes (its u_op is the operating current, its
/// limits a current range); this class converts each current command into the command the stage
/// takes — i_ref/G for a current amplifier, the CurrentLoop voltage for a voltage-driven coil —
/// and, in track(), converts the applied command back into the current command it stands for (at
/// the coil current of the sample it answered) before the law's own track(), so bumpless
/// takeover and anti-windup work in amperes exactly as StateSpaceController documents. A clamp
/// of the command by the voltage limits is seen the same way: the law tracks the current that
/// the clamped command really asked for. Nothing allocates after construction.
class CurrentCommandController final : public Controller {
 public:
  /// `law` outputs current commands [A]; its channel count and period are this controller's.
  CurrentCommandController(const StateSpaceControllerConfig& law, const CurrentCommandStage& stage,
                           std::string_view kind);

  std::string_view kind() const override { return kind_; }
  int channel_count() const override { return law_.channel_count(); }
  double sample_period_s() const override { return law_.sample_period_s(); }
  const VoltageLimits& voltage_limits() const override { return stage_.voltage_limits; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  /// The current command of the last step() [A] per channel.
  double current_command_a(int channel) const {
    return current_a_[static_cast<std::size_t>(channel)];
  }
  const StateSpaceController& law() const { return law_; }

 private:
  double command_for(double current_a, double coil_current_a) const;
  double current_for(double command_v, double coil_current_a) const;

  StateSpaceController law_;
  CurrentCommandStage stage_;
  CurrentLoop current_loop_;
  std::string_view kind_;
  PlantSignals shifted_{};      ///< s with applied commands re-expressed as currents
  ChannelArray current_a_{};    ///< last current commands [A]
  ChannelArray last_coil_a_{};  ///< coil currents of the sample the last step() answered
  bool primed_ = false;
};

}  // namespace maglev::core
