// The hardware interface of a plant: where gaps and currents come from and where
// voltages go (the ros2_control "hardware interface" split).
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "core/plant_model.h"
#include "core/signals.h"

namespace maglev::plant_server {

/// One rig's I/O as the 10 kHz loop sees it: sample the sensors (read), set the coil drive
/// for the coming tick (write), then let the tick elapse (finish_tick: a simulator
/// integrates its model, real I/O has nothing to do). All three run on the loop thread and
/// must not allocate or block. The simulator is one backend; a real I/O board over UDP or
/// a DAQ card are others, behind the same three calls.
class RigBackend {
 public:
  virtual ~RigBackend() = default;
  virtual std::string_view kind() const = 0;
  virtual int channel_count() const = 0;
  /// Fills gap_m, coil_current_a (and t_s for simulators) of `signals`. Returns false when
  /// this tick has no valid measurement (a lost or corrupt I/O frame): `signals` then holds
  /// the last valid one, and the loop must not trust a command computed from it.
  virtual bool read(core::PlantSignals& signals) = 0;
  /// Drive for [t_k, t_k + Ts).
  virtual void write(std::span<const double> voltage_v) = 0;
  virtual void finish_tick(double dt_s) = 0;
};

/// Backend that runs a core::PlantModel: the simulator. It integrates the nonlinear model
/// over each tick with the written voltages held (zero-order hold of the power stage).
class SimulatedRig final : public RigBackend {
 public:
  explicit SimulatedRig(std::unique_ptr<core::PlantModel> model) : model_(std::move(model)) {
    model_->reset_to_rest();
  }
  std::string_view kind() const override { return model_->kind(); }
  int channel_count() const override { return model_->channel_count(); }
  bool read(core::PlantSignals& signals) override {
    model_->measure(signals);
    return true;  // a simulator always measures
  }
  void write(std::span<const double> voltage_v) override {
    for (std::size_t c = 0; c < voltage_.size(); ++c)
      voltage_[c] = c < voltage_v.size() ? voltage_v[c] : 0.0;
  }
  void finish_tick(double dt_s) override { model_->advance(voltage_, dt_s); }
  const core::PlantModel& model() const { return *model_; }

 private:
  std::unique_ptr<core::PlantModel> model_;
  core::ChannelArray voltage_{};
};

}  // namespace maglev::plant_server
