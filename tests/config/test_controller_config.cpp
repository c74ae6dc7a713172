// The shipped controllers load and build; the servo built from YAML has exactly the requested
// closed-loop poles; the PD's gains are the file's; mistakes name file, line and key.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <complex>

#include "config/ball_controllers.h"
#include "config/controller_registry.h"
#include "config_test_util.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/servo_state_feedback.h"

namespace maglev::config {
namespace {

using testing::expect_config_error;
using testing::line_containing;
using testing::portable_controller_text;
using testing::replaced;
using testing::TempDir;

std::vector<std::complex<double>> sorted(std::vector<std::complex<double>> poles) {
  std::sort(poles.begin(), poles.end(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return poles;
}

/// Eigenvalues of the servo closed loop A_w + B_w·K_w on the current-input model at `gap_m`,
/// computed here from the gains alone (independently of core's pole placement).
std::vector<std::complex<double>> servo_closed_loop_poles(const core::ServoStateFeedbackConfig& c,
                                                          const core::BallParameters& ball,
                                                          double gap_m) {
  const core::LinearModel model = core::BallPlant(ball).linearize_current_input(gap_m);
  Eigen::Matrix3d a_w = Eigen::Matrix3d::Zero();
  a_w.topLeftCorner<2, 2>() = model.A;
  a_w(2, 0) = -1.0;  // w' = r − y
  Eigen::Vector3d b_w(model.B(0, 0), model.B(1, 0), 0.0);
  const Eigen::RowVector3d k_w(c.gap_gain_a_per_m, c.velocity_gain_a_s_per_m,
                               c.integral_gain_a_per_m_s);
  const Eigen::Matrix3d closed = a_w + b_w * k_w;
  const Eigen::VectorXcd eig = closed.eigenvalues();
  return sorted({eig[0], eig[1], eig[2]});
}

void expect_poles_near(const std::vector<std::complex<double>>& actual,
                       const std::vector<std::complex<double>>& wanted, double tolerance) {
  ASSERT_EQ(actual.size(), wanted.size());
  const auto a = sorted(actual);
  const auto w = sorted(wanted);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(std::abs(a[i] - w[i]), tolerance * std::abs(w[i]))
        << "pole " << i << ": " << a[i] << " vs " << w[i];
  }
}

TEST(ControllerConfig, ShippedControllersLoad) {
  const ControllerConfig pd = load_controller(testing::shipped_controller("ball_pd.yaml"));
  EXPECT_EQ(pd.id, "pd");
  EXPECT_EQ(pd.type, "pd");
  EXPECT_DOUBLE_EQ(pd.sample_period_s, 1e-4);
  EXPECT_DOUBLE_EQ(pd.voltage_limits.min_v, -30);
  EXPECT_DOUBLE_EQ(pd.voltage_limits.max_v, 30);
  EXPECT_EQ(std::filesystem::weakly_canonical(pd.rig_path),
            std::filesystem::weakly_canonical(testing::shipped_rig()));
  EXPECT_FALSE(pd.description.empty());
  const auto& pd_design = dynamic_cast<const PdDesign&>(*pd.design);
  EXPECT_DOUBLE_EQ(pd_design.kp_a_per_m, 738.6);
  EXPECT_DOUBLE_EQ(pd_design.kd_a_s_per_m, 4.758);

  const ControllerConfig servo = load_controller(testing::shipped_controller("ball_servo.yaml"));
  EXPECT_EQ(servo.id, "servo");
  EXPECT_EQ(servo.type, "servo_state_feedback");
  const auto& servo_design = dynamic_cast<const ServoDesign&>(*servo.design);
  expect_poles_near(servo_design.poles, {{-50, 30}, {-50, -30}, {-60, 0}}, 1e-12);
}

TEST(ControllerConfig, MakeControllerBuildsBothTypes) {
  for (const char* name : {"ball_pd.yaml", "ball_servo.yaml"}) {
    const ControllerConfig config = load_controller(testing::shipped_controller(name));
    const auto controller = make_controller(config, load_design_rig(config));
    ASSERT_NE(controller, nullptr) << name;
    EXPECT_EQ(controller->kind(), config.type);
    EXPECT_EQ(controller->channel_count(), 1);
    EXPECT_DOUBLE_EQ(controller->sample_period_s(), 1e-4);
    EXPECT_DOUBLE_EQ(controller->voltage_limits().min_v, -30);
    EXPECT_DOUBLE_EQ(controller->voltage_limits().max_v, 30);
  }
}

TEST(ControllerConfig, ServoFromYamlHasTheRequestedClosedLoopPoles) {
  const ControllerConfig config = load_controller(testing::shipped_controller("ball_servo.yaml"));
  const RigConfig rig = load_design_rig(config);
  const auto controller = make_controller(config, rig);
  const auto& servo = dynamic_cast<const core::ServoStateFeedbackController&>(*controller);
  expect_poles_near(servo_closed_loop_poles(servo.config(), rig.ball, 1.6e-3),
                    {{-50, 30}, {-50, -30}, {-60, 0}}, 1e-6);
  // The current loop reaches the requested bandwidth on the rig's coil.
  EXPECT_NEAR((servo.config().coil_resistance_ohm + servo.config().current_loop_gain_v_per_a) /
                  rig.ball.inductance_h(),
              1500.0, 1e-6);
}

TEST(ControllerConfig, ServoPolesAndGapComeFromTheFile) {
  TempDir dir;
  std::string text =
      replaced(portable_controller_text("ball_servo.yaml"), "[[-50, 30], [-50, -30], [-60, 0]]",
               "[[-40, 0], [-70, 0], [-90, 0]]");
  text = replaced(text, "operating_gap_m: 1.6e-3", "operating_gap_m: 2.0e-3");
  text = replaced(text, "current_loop_bandwidth_rad_s: 1500", "current_loop_gain_v_per_a: 40");
  const auto file = dir.write("servo.yaml", text);
  const ControllerConfig config = load_controller(file);
  const RigConfig rig = load_design_rig(config);
  const auto controller = make_controller(config, rig);
  const auto& servo = dynamic_cast<const core::ServoStateFeedbackController&>(*controller);
  EXPECT_DOUBLE_EQ(servo.config().operating_gap_m, 2.0e-3);
  EXPECT_DOUBLE_EQ(servo.config().current_loop_gain_v_per_a, 40.0);
  core::BallParameters at_gap = rig.ball;
  at_gap.operating_gap_m = 2.0e-3;
  expect_poles_near(servo_closed_loop_poles(servo.config(), at_gap, 2.0e-3),
                    {{-40, 0}, {-70, 0}, {-90, 0}}, 1e-6);
}

TEST(ControllerConfig, PdFromYamlUsesTheFileGainsAndIsStable) {
  const ControllerConfig config = load_controller(testing::shipped_controller("ball_pd.yaml"));
  const RigConfig rig = load_design_rig(config);
  const auto controller = make_controller(config, rig);
  const auto& pd = dynamic_cast<const core::PdController&>(*controller);
  EXPECT_DOUBLE_EQ(pd.config().gains.proportional_a_per_m, 738.6);
  EXPECT_DOUBLE_EQ(pd.config().gains.derivative_a_s_per_m, 4.758);
  EXPECT_DOUBLE_EQ(pd.config().derivative_time_constant_s, 3.333e-4);
  // Closed loop A + B·[Kp Kd] of the current-input model: the file's rounded gains sit within
  // 0.1 % of the poles the file's comment promises.
  const core::LinearModel model = core::BallPlant(rig.ball).linearize_current_input(1.6e-3);
  const Eigen::RowVector2d k(pd.config().gains.proportional_a_per_m,
                             pd.config().gains.derivative_a_s_per_m);
  const Eigen::Matrix2d closed = model.A + model.B * k;
  const Eigen::VectorXcd eig = closed.eigenvalues();
  expect_poles_near({eig[0], eig[1]}, {{-50, 30}, {-50, -30}}, 1e-3);
  // Feedforward from the rig: I_eq(X) = (X + x0)·sqrt(mg/k).
  EXPECT_NEAR((1.6e-3 + pd.config().gap_offset_m) * pd.config().equilibrium_current_per_gap_a_per_m,
              rig.ball.equilibrium_current_a(1.6e-3), 1e-9);
}

TEST(ControllerConfig, RegistryListsBothTypes) {
  EXPECT_NE(find_controller_type("pd"), nullptr);
  EXPECT_NE(find_controller_type("servo_state_feedback"), nullptr);
  EXPECT_EQ(find_controller_type("hinf"), nullptr);
  // Papers 001 and 002 (config/hinf_dia_controller.h, config/amb_controllers.h).
  for (const char* name : {"zero_power", "integral", "unbalance", "hinf_dia"}) {
    EXPECT_NE(find_controller_type(name), nullptr) << name;
  }
  // pd, servo_state_feedback, pid, state_space and those four
  EXPECT_EQ(controller_types().size(), 8u);
}

/// One bad edit of a shipped controller file and the error load_controller must produce.
struct BadController {
  const char* name;
  const char* file;  ///< shipped file to start from
  const char* from;
  const char* to;
  const char* key;
  const char* line_marker;
  const char* what;
};

class BadControllerFile : public ::testing::TestWithParam<BadController> {};

TEST_P(BadControllerFile, NamesFileLineAndKey) {
  const BadController& bad = GetParam();
  TempDir dir;
  const std::string text = replaced(portable_controller_text(bad.file), bad.from, bad.to);
  const auto file = dir.write("controller.yaml", text);
  const int line = line_containing(text, bad.line_marker);
  ASSERT_GT(line, 0);
  // Load-time errors come from load_controller; cross-file ones from make_controller.
  expect_config_error(
      [&] {
        const ControllerConfig config = load_controller(file);
        make_controller(config, load_design_rig(config));
      },
      file, line, bad.key, bad.what);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadControllerFile,
    ::testing::Values(
        BadController{"UnknownType", "ball_pd.yaml", "type: pd", "type: pidd", "type",
                      "type:", "unknown controller type 'pidd'"},
        BadController{"VoltageRangeInverted", "ball_pd.yaml", "voltage_max_v: 30",
                      "voltage_max_v: -30", "limits.voltage_max_v", "voltage_max_v",
                      "> voltage_min_v"},
        BadController{"UnknownDesignKey", "ball_pd.yaml", "  kp_a_per_m: 738.6",
                      "  kp_a_per_m: 738.6\n  ki_a_per_m_s: 1", "design.ki_a_per_m_s",
                      "ki_a_per_m_s", "unknown key"},
        BadController{"NegativeGain", "ball_pd.yaml", "kd_a_s_per_m: 4.758", "kd_a_s_per_m: -4.758",
                      "design.kd_a_s_per_m", "kd_a_s_per_m", "> 0"},
        BadController{"BothCurrentLoopKeys", "ball_pd.yaml", "  current_loop_bandwidth_rad_s: 1500",
                      "  current_loop_bandwidth_rad_s: 1500\n  current_loop_gain_v_per_a: 33",
                      "design.current_loop_bandwidth_rad_s", "current_loop_bandwidth_rad_s",
                      "exactly one"},
        BadController{"MissingRig", "ball_pd.yaml", "rig: /", "rig: /nonexistent", "rig", "rig: /",
                      "no such file"},
        BadController{"BadId", "ball_pd.yaml", "id: pd", "id: pd one", "id",
                      "id:", "letters, digits"},
        BadController{"FilterFasterThanSample", "ball_pd.yaml", "derivative_filter_s: 3.333e-4",
                      "derivative_filter_s: 5.0e-5", "design.derivative_filter_s",
                      "derivative_filter_s", ">= sample_period_s"},
        BadController{"SamplePeriodDiffersFromRig", "ball_servo.yaml", "sample_period_s: 1.0e-4",
                      "sample_period_s: 2.0e-4", "sample_period_s", "sample_period_s", "ticks at"},
        BadController{"LimitsWiderThanRig", "ball_servo.yaml", "voltage_max_v: 30",
                      "voltage_max_v: 48", "limits.voltage_max_v", "voltage_max_v",
                      "above the rig's"},
        BadController{"PolesNotConjugate", "ball_servo.yaml", "[[-50, 30], [-50, -30], [-60, 0]]",
                      "[[-50, 30], [-50, -20], [-60, 0]]", "design.poles[0]",
                      "poles:", "conjugate pairs"},
        BadController{"UnstablePole", "ball_servo.yaml", "[-60, 0]]", "[5, 0]]", "design.poles[2]",
                      "poles:", "negative real part"},
        BadController{"PoleNotAPair", "ball_servo.yaml", "[-60, 0]]", "[-60]]", "design.poles[2]",
                      "poles:", "pair [re, im]"},
        BadController{"WrongPoleCount", "ball_servo.yaml", ", [-60, 0]]", "]", "design.poles",
                      "poles:", "3 closed-loop poles"},
        BadController{"OperatingGapOutsideRig", "ball_servo.yaml", "operating_gap_m: 1.6e-3",
                      "operating_gap_m: 4.0e-3", "design.operating_gap_m", "operating_gap_m",
                      "between the rig's magnet face"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace maglev::config
