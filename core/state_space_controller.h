#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "core/controller.h"
#include "core/signals.h"

namespace maglev::core {

/// Largest controller order StateSpaceController holds: its matrices have this fixed capacity,
/// so step() and track() run on stack storage only. 24 covers maglev-design's decentralised
/// observer servo on the five-unit plate (per unit: gap, rate, coil current and an integrator:
/// 5 × 4 = 20 states), the plate's four magnets (16) and any H∞ DIA law (3 per magnet).
inline constexpr int kMaxControllerStates = 24;

/// Configuration of StateSpaceController: a discrete law designed off-line (c2d of a continuous
/// controller, an observer-based state feedback, an H∞ controller). Design-time matrices are
/// dynamic; the controller copies them into fixed-capacity storage. SI units: the input y' is in
/// metres, the output in volts.
struct StateSpaceControllerConfig {
  double sample_period_s = 1e-4;
  Eigen::MatrixXd Ad;    ///< n×n
  Eigen::MatrixXd Bd;    ///< n×p, p = channel count
  Eigen::MatrixXd Cd;    ///< p×n
  Eigen::MatrixXd Dd;    ///< p×p
  Eigen::VectorXd u_op;  ///< operating-point voltage per channel [V], size p
  VoltageLimits voltage_limits{};

  int state_count() const { return static_cast<int>(Ad.rows()); }
  int channel_count() const { return static_cast<int>(Cd.rows()); }
  /// Throws std::invalid_argument naming the offending field (shapes, sizes, finiteness).
  void validate() const;
};

/// Discrete state-space law x_{k+1} = Ad·x_k + Bd·y'_k, u_k = clamp(Cd·x_k + Dd·y'_k + u_op),
/// with y'_k = y_k − r_k per channel (gap minus reference, the PID's sign: a gain that raises the
/// voltage when the body falls away is positive). Order n ≤ kMaxControllerStates and up to
/// kMaxChannels channels, on fixed-capacity storage: nothing allocates after construction.
///
/// track(s_k) makes the switch-over bumpless and is the anti-windup: with ũ_{k−1} the unclamped
/// output answered to sample k−1 and Δ = u_k − ũ_{k−1} the difference to what was applied
/// (0 for an active law that was not clamped), it corrects the past state by the δ that solves
/// [Cd; Cd·Ad; …; Cd·Ad^{n−1}]·δ = [Δ; …; Δ] in the least-squares, minimum-norm sense, and
/// re-advances: x_k += Ad·δ. The single-row version (δ = Cd⁺·Δ) would also reproduce the applied
/// output once, but it loads the correction onto whichever state has the largest output gain —
/// typically a fast filter state that forgets it within a few samples, so the law would drift
/// off the applied voltage right after a switch. Asking the correction to persist over the next
/// n outputs (with y' frozen) puts it into the law's integrating modes instead; for a law with
/// an integrator on every output the system has an exact solution, so the previous output equals
/// the applied one to rounding, as core/controller.h demands. For a law without integrators the
/// match is least squares over the horizon. The n×p map Ad·O⁺·[I; …; I] is precomputed. Without
/// a step() for sample k−1 (cold start, lost sample) the state is first put at rest for the
/// present y' (the least-squares x = (I − Ad)⁺·Bd·y': filters and delays settled, integrators at
/// zero, so the next step() has no derivative kick), then corrected by the same solve so that
/// this sample's output equals the applied voltage.
class StateSpaceController final : public Controller {
 public:
  explicit StateSpaceController(const StateSpaceControllerConfig& config);

  std::string_view kind() const override { return "state_space"; }
  int channel_count() const override { return channels_; }
  double sample_period_s() const override { return sample_period_s_; }
  const VoltageLimits& voltage_limits() const override { return voltage_limits_; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  int state_count() const { return states_; }
  /// Controller state x_k that the next step() uses.
  double state(int i) const { return x_[static_cast<std::size_t>(i)]; }

 private:
  using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                    kMaxControllerStates, kMaxControllerStates>;
  using InputMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                    kMaxControllerStates, kMaxChannels>;
  using OutputMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                     kMaxChannels, kMaxControllerStates>;
  using FeedthroughMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                          kMaxChannels, kMaxChannels>;

  /// Adds gain·Δ to the state (gain n×p, Δ per channel).
  void correct_state(const InputMatrix& gain, const ChannelArray& delta_v);

  double sample_period_s_;
  int states_;
  int channels_;
  VoltageLimits voltage_limits_;
  StateMatrix ad_;
  InputMatrix bd_;
  OutputMatrix cd_;
  FeedthroughMatrix dd_;
  ChannelArray u_op_v_{};
  InputMatrix tracking_gain_;    ///< Ad·O⁺·[I; …; I]: correction of x_k per volt of Δ
  InputMatrix cold_start_gain_;  ///< O⁺·[I; …; I]: state per volt, from rest
  InputMatrix rest_gain_;        ///< (I − Ad)⁺·Bd: state at rest per metre of constant y'

  std::array<double, kMaxControllerStates> x_{};
  bool has_last_step_ = false;
  std::uint64_t last_seq_ = 0;
  ChannelArray last_unclamped_v_{};
};

}  // namespace maglev::core
