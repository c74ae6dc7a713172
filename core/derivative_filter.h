#pragma once

namespace maglev::core {

/// Filtered ("dirty") derivative v = s/(τ·s + 1)·y discretised with Tustin at period Ts:
/// v_k = a·v_{k−1} + b·(y_k − y_{k−1}), a = (2τ − Ts)/(2τ + Ts), b = 2/(2τ + Ts). Tustin keeps the
/// phase lag at the outer-loop frequencies at that of the continuous filter; requiring τ ≥ Ts
/// keeps a > 0, so the estimate never alternates sign from tick to tick. The first sample after
/// reset() only primes y_{k−1} (v = 0), so a cold start does not produce a derivative kick.
class DerivativeFilter {
 public:
  DerivativeFilter(double time_constant_s, double sample_period_s)
      : a_((2.0 * time_constant_s - sample_period_s) / (2.0 * time_constant_s + sample_period_s)),
        b_(2.0 / (2.0 * time_constant_s + sample_period_s)) {}

  void reset() { primed_ = false; }
  bool primed() const { return primed_; }

  /// Feeds y_k; returns the derivative estimate v_k [units of y per second].
  double update(double y) {
    if (!primed_) {
      primed_ = true;
      previous_input_ = y;
      output_ = 0.0;
      return output_;
    }
    output_ = a_ * output_ + b_ * (y - previous_input_);
    previous_input_ = y;
    return output_;
  }

  double output() const { return output_; }

 private:
  double a_;
  double b_;
  bool primed_ = false;
  double previous_input_ = 0.0;
  double output_ = 0.0;
};

}  // namespace maglev::core
