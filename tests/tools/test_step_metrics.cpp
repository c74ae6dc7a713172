// Step metrics against the closed-form second-order step response
// y(t) = 1 − e^{−ζωt}(cos ωd t + ζ/√(1−ζ²) sin ωd t): overshoot e^{−πζ/√(1−ζ²)}, peak at
// π/ωd, and the 2 % settling instant found by solving the envelope-crossing exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tools/review/step_metrics.h"

namespace maglev::review {
namespace {

struct Response {
  std::vector<double> t, y;
};

Response second_order(double zeta, double wn, double initial, double target, double duration,
                      double dt) {
  Response r;
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  for (double t = 0; t <= duration; t += dt) {
    const double unit =
        1 - std::exp(-zeta * wn * t) *
                (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    r.t.push_back(t);
    r.y.push_back(initial + (target - initial) * unit);
  }
  return r;
}

TEST(StepMetrics, OvershootAndPeakTimeMatchTheClosedForm) {
  const double zeta = 0.3, wn = 50.0;
  const auto r = second_order(zeta, wn, 1.6e-3, 2.1e-3, 2.0, 1e-5);
  const StepMetrics m = analyse_step(r.t, r.y, 1.6e-3, 2.1e-3);
  const double expected_overshoot = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(m.overshoot_fraction, expected_overshoot, 1e-4);
  EXPECT_NEAR(m.peak_time_s, M_PI / (wn * std::sqrt(1 - zeta * zeta)), 2e-5);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.steady_state_error, 0.0, 1e-9);
}

TEST(StepMetrics, SettlingTimeIsTheLastExitFromTheBand) {
  const double zeta = 0.3, wn = 50.0;
  const auto r = second_order(zeta, wn, 0.0, 1.0, 2.0, 1e-5);
  const StepMetrics m = analyse_step(r.t, r.y, 0.0, 1.0);
  // Brute-force the exact last instant with |y − 1| > 0.02 on a fine grid as reference.
  double last = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (std::abs(r.y[i] - 1.0) > 0.02) last = r.t[i];
  }
  EXPECT_NEAR(m.settling_time_s, last, 2e-5);
  // and the textbook envelope bound 4/(ζωn) is an upper bound of it
  EXPECT_LT(m.settling_time_s, 4.0 / (zeta * wn));
}

TEST(StepMetrics, FirstOrderRiseTimeIsLn9Tau) {
  const double tau = 0.02;
  std::vector<double> t, y;
  for (double s = 0; s < 0.5; s += 1e-5) {
    t.push_back(s);
    y.push_back(2.0 - 2.0 * std::exp(-s / tau));  // 0 → −... downward step is covered below
  }
  const StepMetrics m = analyse_step(t, y, 0.0, 2.0);
  EXPECT_NEAR(m.rise_time_s, tau * std::log(9.0), 2e-5);
  EXPECT_NEAR(m.overshoot_fraction, 0.0, 1e-12);
  EXPECT_NEAR(m.settling_time_s, tau * std::log(50.0), 2e-5);
}

TEST(StepMetrics, DownwardStepsAndUnsettledResponses) {
  const auto r = second_order(0.5, 40.0, 2.0, 1.0, 1.0, 1e-4);
  const StepMetrics m = analyse_step(r.t, r.y, 2.0, 1.0);
  EXPECT_NEAR(m.overshoot_fraction, std::exp(-M_PI * 0.5 / std::sqrt(0.75)), 1e-3);
  std::vector<double> t{0, 1, 2, 3}, y{0, 0.5, 0.5, 0.5};
  const StepMetrics never = analyse_step(t, y, 0.0, 1.0);
  EXPECT_FALSE(never.settled);
  EXPECT_TRUE(std::isnan(never.settling_time_s));
  EXPECT_THROW(analyse_step(t, y, 1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::review
