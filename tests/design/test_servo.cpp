// The one servo convention (core/design/servo.h) and the observer-based servo of maglev-design
// (core/design/observer_servo.h): the augmentation, the sign of the gain, and that the designs
// are the same closed loops as those of the convention maglev-design used before (w' = y − r,
// u = −K·[x; w]), so the controller files it writes behave identically.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include "core/ball/ball_plant.h"
#include "core/design/c2d.h"
#include "core/design/care.h"
#include "core/design/observer_servo.h"
#include "core/design/place.h"
#include "core/design/servo.h"
#include "tests/design/design_test_util.h"

namespace maglev::core::design {
namespace {

using Complex = std::complex<double>;
using Eigen::MatrixXd;
using test_util::expect_throws_with;

const std::vector<Complex> kServoPoles{{-50, 30}, {-50, -30}, -60.0, -343.0};
const std::vector<Complex> kObserverPoles{-400.0, -450.0, -500.0};

// The ball rig's voltage-driven model at 1.6 mm (states gap, velocity, current; output gap).
LinearModel ball_model() { return BallPlant{}.linearize(1.6e-3); }

// T = diag(I_n, −1): the integrator of ∫(y − r) is minus the one of ∫(r − y).
MatrixXd flip_integrator(Eigen::Index n) {
  MatrixXd t = MatrixXd::Identity(n + 1, n + 1);
  t(n, n) = -1.0;
  return t;
}

// The former convention of maglev-design, written out as it was: A = [A 0; C 0], B = [B; 0].
MatrixXd former_a(const LinearModel& m) {
  const Eigen::Index n = m.A.rows();
  MatrixXd a = MatrixXd::Zero(n + 1, n + 1);
  a.topLeftCorner(n, n) = m.A;
  a.bottomLeftCorner(1, n) = m.C;
  return a;
}

MatrixXd former_b(const LinearModel& m) {
  MatrixXd b = MatrixXd::Zero(m.A.rows() + 1, 1);
  b.topRows(m.A.rows()) = m.B;
  return b;
}

// The former law on e = y − r, states [x̂; ∫e]: x̂' = (A − B·Kx − L·C)·x̂ − B·Kw·w + L·e,
// w' = e, u = −Kx·x̂ − Kw·w.
StateSpace former_law(const LinearModel& m, const MatrixXd& k, const MatrixXd& l) {
  const Eigen::Index n = m.A.rows();
  const MatrixXd kx = k.leftCols(n), kw = k.rightCols(1);
  MatrixXd a = MatrixXd::Zero(n + 1, n + 1);
  a.topLeftCorner(n, n) = m.A - m.B * kx - l * m.C;
  a.topRightCorner(n, 1) = -m.B * kw;
  MatrixXd b(n + 1, 1);
  b << l, 1.0;
  MatrixXd c(1, n + 1);
  c << -kx, -kw;
  return StateSpace(a, b, c, MatrixXd::Zero(1, 1));
}

double relative(const MatrixXd& a, const MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(ServoConvention, AugmentationIsTheOneOfTheHeader) {
  LinearModel m;  // two inputs, two outputs: one integrator per output
  m.A = MatrixXd{{0, 1, 0}, {2, 0, 1}, {0, 0, -3}};
  m.B = MatrixXd{{0, 0}, {1, 0}, {0, 1}};
  m.C = MatrixXd{{1, 0, 0}, {0, 0, 1}};
  m.D = MatrixXd::Zero(2, 2);
  m.x_op = Eigen::Vector3d(1, 2, 3);
  m.u_op = Eigen::Vector2d(4, 5);
  const LinearModel w = servo_augmented_model(m);
  ASSERT_EQ(w.A.rows(), 5);
  EXPECT_EQ(w.A.topLeftCorner(3, 3), m.A);
  EXPECT_EQ(w.A.bottomLeftCorner(2, 3), -m.C);  // w' = r − y
  EXPECT_TRUE(w.A.rightCols(2).isZero());
  EXPECT_EQ(w.B.topRows(3), m.B);
  EXPECT_TRUE(w.B.bottomRows(2).isZero());
  EXPECT_EQ(w.C.leftCols(3), m.C);
  EXPECT_EQ(w.x_op.head(3), m.x_op);
  EXPECT_EQ(w.u_op, m.u_op);
  LinearModel bad = m;
  bad.C = MatrixXd::Zero(1, 2);
  expect_throws_with<std::invalid_argument>([&] { servo_augmented_model(bad); }, "inconsistent");
}

TEST(ServoConvention, PlacedGainIsTheAppliedSign) {
  const LinearModel m = ball_model();
  const ServoGain gain = place_servo(m, kServoPoles);
  const LinearModel w = servo_augmented_model(m);
  // u − u_op = +K_w·x_w: the closed loop is A_w + B_w·K_w, with the requested poles.
  EXPECT_LE(relative(gain.K_w(), -place(w.A, w.B, kServoPoles).K), 1e-12);
  const Eigen::VectorXcd eig = (w.A + w.B * gain.K_w()).eigenvalues();
  for (const Complex p : kServoPoles) {
    EXPECT_LE((eig.array() - p).abs().minCoeff(), 1e-6 * std::abs(p)) << p;
  }
  EXPECT_EQ(gain.state_gain.cols(), 3);
  EXPECT_EQ(gain.integral_gain.cols(), 1);
  expect_throws_with<std::invalid_argument>([&] { place_servo(m, kObserverPoles); },
                                            "need 4 poles");
}

TEST(ServoConvention, SameClosedLoopAsTheFormerToolConvention) {
  const LinearModel m = ball_model();
  const Eigen::Index n = m.A.rows();
  const MatrixXd t = flip_integrator(n);
  const MatrixXd a_old = former_a(m), b_old = former_b(m);
  // Placement: the former K and the new K_w describe one law, K_w = −K_old·T.
  const MatrixXd k_old = place(a_old, b_old, kServoPoles).K;
  const ServoGain placed = place_servo(m, kServoPoles);
  EXPECT_LE(relative(placed.K_w(), -k_old * t), 1e-9);
  EXPECT_LE(relative(servo_augmented_model(m).A + servo_augmented_model(m).B * placed.K_w(),
                     t * (a_old - b_old * k_old) * t),
            1e-9);
  // LQR with a diagonal Q (the shipped example's): T·Q·T = Q, so the same optimum.
  const MatrixXd q = Eigen::Vector4d(1e8, 0, 0, 1e11).asDiagonal();
  const MatrixXd r = MatrixXd::Constant(1, 1, 0.01);
  const ServoGain lqr = lqr_servo(m, q, r);
  const MatrixXd k_lqr_old = solve_care(a_old, b_old, q, r).K;
  EXPECT_LE(relative(lqr.K_w(), -k_lqr_old * t), 1e-9);
  EXPECT_LT(lqr.care_residual, 1e-10);
  for (const Complex p : lqr.closed_loop_poles) EXPECT_LT(p.real(), 0.0);
}

TEST(ObserverServo, LawIsTheFormerLawUpToTheIntegratorSign) {
  const LinearModel m = ball_model();
  const Eigen::Index n = m.A.rows();
  const MatrixXd t = flip_integrator(n);
  const MatrixXd k_old = place(former_a(m), former_b(m), kServoPoles).K;
  const MatrixXd l = observer_gain(m.A, m.C, kObserverPoles);
  const StateSpace old_law = former_law(m, k_old, l);
  const StateSpace law = observer_servo_law(m, place_servo(m, kServoPoles), l);
  // A state similarity x_new = T·x_old: the same transfer function from y − r to u.
  EXPECT_LE(relative(law.A, t * old_law.A * t), 1e-9);
  EXPECT_LE(relative(law.B, t * old_law.B), 1e-9);
  EXPECT_LE(relative(law.C, old_law.C * t), 1e-9);
  EXPECT_EQ(law.D, old_law.D);
  for (const double w : {0.3, 10.0, 60.0, 400.0, 5000.0}) {
    const Complex g_new = frequency_response(law, w)(0, 0);
    const Complex g_old = frequency_response(old_law, w)(0, 0);
    EXPECT_LE(std::abs(g_new - g_old), 1e-9 * std::abs(g_old)) << "at " << w << " rad/s";
  }
  // Both discretisations commute with the similarity, so the written Ad..Dd run identically.
  for (const bool zoh : {true, false}) {
    const DiscreteStateSpace d_new = zoh ? c2d_zoh(law, 1e-4) : c2d_tustin(law, 1e-4);
    const DiscreteStateSpace d_old = zoh ? c2d_zoh(old_law, 1e-4) : c2d_tustin(old_law, 1e-4);
    EXPECT_LE(relative(d_new.Ad, t * d_old.Ad * t), 1e-9);
    EXPECT_LE(relative(d_new.Bd, t * d_old.Bd), 1e-9);
    EXPECT_LE(relative(d_new.Cd, d_old.Cd * t), 1e-9);
    EXPECT_LE(std::abs(d_new.Dd(0, 0) - d_old.Dd(0, 0)), 1e-9 * std::abs(d_old.Dd(0, 0)));
  }
}

TEST(ObserverServo, SampledLoopOfTheBallIsStableWithTheRequestedPoles) {
  const LinearModel m = ball_model();
  const ObserverServoDesign d = design_observer_servo(m, place_servo(m, kServoPoles),
                                                      kObserverPoles, 1e-4, Discretisation::zoh);
  EXPECT_LT(d.sampled_loop_spectral_radius, 1.0);
  ASSERT_EQ(d.sampled_loop_poles.size(), 3 + 4 + 1);  // plant, law [x̂; w], delayed command
  for (const Complex p : kObserverPoles) {
    EXPECT_LE((d.observer_poles.array() - p).abs().minCoeff(), 1e-6 * std::abs(p));
  }
  // The same sampled loop as with the former law: ZOH plant, one sample of delay, the law.
  const DiscreteStateSpace plant = c2d_zoh(StateSpace(m), 1e-4);
  const DiscreteStateSpace law =
      c2d_zoh(former_law(m, place(former_a(m), former_b(m), kServoPoles).K, d.L), 1e-4);
  MatrixXd loop = MatrixXd::Zero(8, 8);  // [plant x; law x; delayed command]
  loop.block(0, 0, 3, 3) = plant.Ad;
  loop.block(0, 7, 3, 1) = plant.Bd;
  loop.block(3, 0, 4, 3) = law.Bd * plant.Cd;
  loop.block(3, 3, 4, 4) = law.Ad;
  loop.block(7, 0, 1, 3) = law.Dd * plant.Cd;
  loop.block(7, 3, 1, 4) = law.Cd;
  const Eigen::VectorXcd z = loop.eigenvalues();
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const Complex s_former = std::log(z[i]) / 1e-4;
    EXPECT_LE((d.sampled_loop_poles.array() - s_former).abs().minCoeff(), 1e-6 * std::abs(s_former))
        << s_former;
  }
  EXPECT_GT(d.margins.peak_sensitivity, 1.0);
  LinearModel two_outputs = m;
  two_outputs.C = MatrixXd::Identity(3, 3).topRows(2);
  expect_throws_with<std::invalid_argument>(
      [&] {
        design_observer_servo(two_outputs, place_servo(m, kServoPoles), kObserverPoles, 1e-4,
                              Discretisation::zoh);
      },
      "single-input single-output");
}

}  // namespace
}  // namespace maglev::core::design
