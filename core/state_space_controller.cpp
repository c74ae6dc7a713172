#include "core/state_space_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/design/checks.h"

namespace maglev::core {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("StateSpaceControllerConfig." + what);
}

void check_shape(const char* name, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    fail(std::string(name) + " must be " + std::to_string(rows) + "x" + std::to_string(cols) +
         ", got " + design::detail::shape(m));
  }
  if (!m.allFinite()) fail(std::string(name) + " has non-finite entries");
}

/// O⁺·[I; …; I] for O = [Cd; Cd·Ad; …; Cd·Ad^{n−1}] (see the class comment), n×p.
Eigen::MatrixXd persistent_output_solve(const Eigen::MatrixXd& ad, const Eigen::MatrixXd& cd) {
  const Eigen::Index n = ad.rows();
  const Eigen::Index p = cd.rows();
  Eigen::MatrixXd observability(n * p, n);
  Eigen::MatrixXd row_block = cd;
  for (Eigen::Index j = 0; j < n; ++j) {
    observability.middleRows(j * p, p) = row_block;
    row_block = row_block * ad;
  }
  Eigen::MatrixXd stacked_identity(n * p, p);
  for (Eigen::Index j = 0; j < n; ++j) {
    stacked_identity.middleRows(j * p, p).setIdentity();
  }
  // Complete orthogonal decomposition: the minimum-norm least-squares solution, also when O is
  // rank deficient (unobservable controller modes, e.g. the PID's filter/delay pair).
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(observability);
  return cod.solve(stacked_identity);
}

}  // namespace

void StateSpaceControllerConfig::validate() const {
  if (!(sample_period_s > 0.0) || !std::isfinite(sample_period_s)) {
    fail("sample_period_s must be finite and > 0");
  }
  const Eigen::Index n = Ad.rows();
  const Eigen::Index p = Cd.rows();
  if (n > kMaxControllerStates) {
    fail("Ad: at most " + std::to_string(kMaxControllerStates) + " states, got " +
         std::to_string(n));
  }
  if (p < 1 || p > kMaxChannels) {
    fail("Cd: the channel count (rows) must be in 1.." + std::to_string(kMaxChannels) + ", got " +
         std::to_string(p));
  }
  check_shape("Ad", Ad, n, n);
  check_shape("Bd", Bd, n, p);
  check_shape("Cd", Cd, p, n);
  check_shape("Dd", Dd, p, p);
  if (u_op.size() != p || !u_op.allFinite()) {
    fail("u_op must have " + std::to_string(p) + " finite entries, got " +
         std::to_string(u_op.size()));
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) {
    fail("voltage_limits: min_v must be < max_v");
  }
}

StateSpaceController::StateSpaceController(const StateSpaceControllerConfig& config)
    : sample_period_s_((config.validate(), config.sample_period_s)),
      states_(config.state_count()),
      channels_(config.channel_count()),
      voltage_limits_(config.voltage_limits),
      ad_(config.Ad),
      bd_(config.Bd),
      cd_(config.Cd),
      dd_(config.Dd) {
  for (int c = 0; c < channels_; ++c) u_op_v_[static_cast<std::size_t>(c)] = config.u_op[c];
  if (states_ > 0) {
    const Eigen::MatrixXd solve = persistent_output_solve(config.Ad, config.Cd);
    cold_start_gain_ = solve;
    tracking_gain_ = config.Ad * solve;
    const Eigen::MatrixXd lag = Eigen::MatrixXd::Identity(states_, states_) - config.Ad;
    rest_gain_ = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(lag).solve(config.Bd);
  } else {
    cold_start_gain_.resize(0, channels_);
    tracking_gain_.resize(0, channels_);
    rest_gain_.resize(0, channels_);
  }
}

void StateSpaceController::reset() {
  x_.fill(0.0);
  has_last_step_ = false;
}

void StateSpaceController::correct_state(const InputMatrix& gain, const ChannelArray& delta_v) {
  for (int i = 0; i < states_; ++i) {
    double sum = 0.0;
    for (int c = 0; c < channels_; ++c) sum += gain(i, c) * delta_v[static_cast<std::size_t>(c)];
    x_[static_cast<std::size_t>(i)] += sum;
  }
}

void StateSpaceController::step(const PlantSignals& s, std::span<double> voltage_v) {
  // Plain loops over the runtime size: with n ≈ 3 they beat Eigen's dynamic-size kernels, and
  // they obviously touch no heap.
  ChannelArray y{};
  for (int c = 0; c < channels_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    y[cu] = s.gap_m[cu] - s.reference_m[cu];
  }
  for (int c = 0; c < channels_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    double u = u_op_v_[cu];
    for (int i = 0; i < states_; ++i) u += cd_(c, i) * x_[static_cast<std::size_t>(i)];
    for (int j = 0; j < channels_; ++j) u += dd_(c, j) * y[static_cast<std::size_t>(j)];
    last_unclamped_v_[cu] = u;
    if (cu < voltage_v.size()) voltage_v[cu] = voltage_limits_.clamp(u);
  }
  std::array<double, kMaxControllerStates> next{};
  for (int i = 0; i < states_; ++i) {
    double sum = 0.0;
    for (int j = 0; j < states_; ++j) sum += ad_(i, j) * x_[static_cast<std::size_t>(j)];
    for (int c = 0; c < channels_; ++c) sum += bd_(i, c) * y[static_cast<std::size_t>(c)];
    next[static_cast<std::size_t>(i)] = sum;
  }
  x_ = next;
  has_last_step_ = true;
  last_seq_ = s.seq;
}

void StateSpaceController::track(const PlantSignals& s) {
  if (states_ == 0) return;  // a static gain has nothing to align
  for (int c = 0; c < channels_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    if (!std::isfinite(s.applied_voltage_v[cu]) || !std::isfinite(s.gap_m[cu]) ||
        !std::isfinite(s.reference_m[cu])) {
      return;  // nothing trustworthy to align with; keep the own state
    }
  }
  ChannelArray delta_v{};
  if (has_last_step_ && s.seq == last_seq_ + 1) {
    bool any = false;
    for (int c = 0; c < channels_; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      delta_v[cu] = s.applied_voltage_v[cu] - last_unclamped_v_[cu];
      any = any || delta_v[cu] != 0.0;
    }
    if (any) correct_state(tracking_gain_, delta_v);
    return;
  }
  // Cold start: at rest for this y', then the state whose output here is the applied voltage.
  ChannelArray y{};
  for (int c = 0; c < channels_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    y[cu] = s.gap_m[cu] - s.reference_m[cu];
  }
  x_.fill(0.0);
  correct_state(rest_gain_, y);
  for (int c = 0; c < channels_; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    double output_v = u_op_v_[cu];
    for (int i = 0; i < states_; ++i) output_v += cd_(c, i) * x_[static_cast<std::size_t>(i)];
    for (int j = 0; j < channels_; ++j) output_v += dd_(c, j) * y[static_cast<std::size_t>(j)];
    delta_v[cu] = s.applied_voltage_v[cu] - output_v;
  }
  correct_state(cold_start_gain_, delta_v);
}

}  // namespace maglev::core
