// The sensitivity estimate and its model (tools/review/sensitivity*.h): the line estimator on a
// known discrete transfer function, the controller's response measured by exciting it against a
// state-space law whose K(z) is known in closed form, and measurement against model on an
// in-process closed loop — the rig's nonlinear simulator, the controller as the registry builds
// it, the one-sample delay, the shipped injection scenario — for the ball and the AMB.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <stdexcept>
#include <vector>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "config/scenario.h"
#include "core/design/lti.h"
#include "core/injection.h"
#include "core/state_space_controller.h"
#include "tools/review/sensitivity.h"
#include "tools/review/sensitivity_model.h"

namespace maglev::review {
namespace {

using Complex = std::complex<double>;
namespace wire = transport::wire;

std::string source(const std::string& relative) {
  if (!relative.empty() && relative.front() == '/') return relative;  // already absolute
  return std::string(MAGLEV_SOURCE_DIR) + "/" + relative;
}

TEST(LineRatios, RecoverAKnownDiscreteTransferFunction) {
  core::MultisineInjection spec;
  spec.amplitude_v = 1.0;
  spec.period_s = 0.02;  // 200 samples
  spec.harmonics = {1, 2, 5, 13, 40, 99};
  const core::Multisine x(spec, 1e-4);
  // y = H(z)·x with H(z) = (0.5 − 0.3 z⁻¹)/(1 − 0.9 z⁻¹), run from rest for 10 periods; the last
  // 3 are in steady state (0.9^1400 ≈ 1e-64).
  std::vector<double> xs, ys;
  double x_prev = 0.0, y_prev = 0.0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const double xk = x.value_v(k);
    const double yk = 0.5 * xk - 0.3 * x_prev + 0.9 * y_prev;
    if (k >= 1400) {
      xs.push_back(xk);
      ys.push_back(yk);
    }
    x_prev = xk;
    y_prev = yk;
  }
  const std::vector<Complex> h = line_ratios(ys, xs, 200, spec.harmonics);
  for (std::size_t i = 0; i < spec.harmonics.size(); ++i) {
    const Complex z_inv = std::polar(1.0, -2.0 * std::numbers::pi * spec.harmonics[i] / 200.0);
    const Complex expected = (0.5 - 0.3 * z_inv) / (1.0 - 0.9 * z_inv);
    EXPECT_LT(std::abs(h[i] - expected), 1e-12 * std::abs(expected)) << "line " << i;
  }
  EXPECT_THROW(line_ratios(std::vector<double>(ys.begin(), ys.end() - 1),
                           std::vector<double>(xs.begin(), xs.end() - 1), 200, spec.harmonics),
               std::invalid_argument);
}

TEST(ControllerResponse, MatchesAStateSpaceLawInClosedForm) {
  // A discrete PID-like law with an integrator (pole at z = 1) and a filter pole: K(z) =
  // Cd·(zI − Ad)⁻¹·Bd + Dd on y − r, and nothing from the coil current.
  core::StateSpaceControllerConfig config;
  config.sample_period_s = 1e-4;
  config.Ad = Eigen::MatrixXd(2, 2);
  config.Ad << 1.0, 0.0, 0.0, 0.74;
  config.Bd = Eigen::MatrixXd(2, 1);
  config.Bd << 1e-4, 0.26;
  config.Cd = Eigen::MatrixXd(1, 2);
  config.Cd << 5e4, -2e5;
  config.Dd = Eigen::MatrixXd(1, 1);
  config.Dd << 2.2e5;
  config.u_op = Eigen::VectorXd::Constant(1, 9.3);
  config.voltage_limits = {-30.0, 30.0};
  core::PlantSignals op;
  op.channel_count = 1;
  op.gap_m[0] = op.reference_m[0] = 1.6e-3;
  op.coil_current_a[0] = 0.93;
  op.applied_voltage_v[0] = 9.3;
  const ControllerResponse k([&] { return std::make_unique<core::StateSpaceController>(config); },
                             op);
  EXPECT_FALSE(k.uses_current());
  const core::design::DiscreteStateSpace law(config.Ad, config.Bd, config.Cd, config.Dd, 1e-4);
  for (const double f_hz : {0.5, 3.0, 17.0, 150.0, 1200.0, 4900.0}) {
    const double w = 2.0 * std::numbers::pi * f_hz;
    const Complex expected = core::design::frequency_response(law, w)(0, 0);
    const Complex got = k.at(w)(0, 0);
    EXPECT_LT(std::abs(got - expected), 1e-6 * std::abs(expected)) << f_hz << " Hz";
    EXPECT_EQ(k.at(w)(0, 1), Complex(0.0, 0.0));
  }
}

/// The plant as plant_server runs it, without DDS: the rig's simulator, sample k, the active
/// controller's answer to it applied over tick k+1, the injection added to the coil only (the
/// controller's track() sees its own command), a reference ramp to the operating gaps as the
/// supervisor's LEVITATE asks. The run is recorded into a Recording, so the review tool's own
/// window selection and estimate run on it.
Recording run_in_process(const std::string& rig_file, const std::string& controller_file,
                         const std::string& scenario_file, double seconds) {
  const config::RigConfig rig = config::load_rig(source(rig_file));
  const config::Scenario scenario =
      config::load_scenario(source(scenario_file), rig.channel_count(), rig.sample_period_s);
  const core::Multisine d = scenario.make_injection();
  auto plant = config::make_plant(rig);
  plant->reset_to_rest();
  auto law = config::make_controller(config::load_controller(source(controller_file)), rig);
  Recording rec;
  wire::PlantInfo info;
  info.sample_period_s(rig.sample_period_s);
  info.voltage_min_v(rig.limits.voltage_min_v);
  info.voltage_max_v(rig.limits.voltage_max_v);
  info.current_max_a(rig.limits.current_max_a);
  info.scenario_name(scenario.name);
  info.scenario_yaml(scenario.yaml_text);
  rec.info = info;
  const int m = rig.channel_count();
  PlantSeries& p = rec.plant;
  p.channel_count = m;
  core::PlantSignals s;
  std::array<double, core::kMaxChannels> answer{}, applied{}, drive{};
  const auto ticks = static_cast<std::uint64_t>(seconds / rig.sample_period_s);
  core::ChannelArray reference{};
  plant->measure(s);
  for (int c = 0; c < m; ++c) reference[c] = s.gap_m[c];
  const double step_m = rig.reference_rate_m_s * rig.sample_period_s;
  for (std::uint64_t k = 0; k < ticks; ++k) {
    plant->measure(s);
    s.seq = k;
    s.t_s = static_cast<double>(k) * rig.sample_period_s;
    for (int c = 0; c < m; ++c) {
      const double target = rig.travel[c].operating_gap_m, error = target - reference[c];
      reference[c] =
          std::abs(error) <= step_m ? target : reference[c] + std::copysign(step_m, error);
      s.reference_m[c] = reference[c];
      s.applied_voltage_v[c] = applied[c];
      drive[c] = applied[c] + (c == d.channel() ? d.value_v(k) : 0.0);
    }
    p.seq.push_back(k);
    p.t_s.push_back(s.t_s);
    for (int c = 0; c < m; ++c) {
      p.gap_m.push_back(s.gap_m[c]);
      p.reference_m.push_back(s.reference_m[c]);
      p.coil_current_a.push_back(s.coil_current_a[c]);
      p.applied_voltage_v.push_back(applied[c]);
    }
    p.active_key.push_back(1);
    p.plant_mode.push_back(wire::PLANT_MODE_LEVITATE);
    p.flags.push_back(0);
    law->track(s);
    law->step(s, std::span<double>(answer.data(), static_cast<std::size_t>(m)));
    plant->advance(std::span<const double>(drive.data(), static_cast<std::size_t>(m)),
                   rig.sample_period_s);
    applied = answer;
  }
  return rec;
}

struct LoopCase {
  const char* rig;
  const char* controller;
  const char* scenario;
  double seconds;
};

class InProcessSensitivity : public ::testing::TestWithParam<LoopCase> {};

TEST_P(InProcessSensitivity, MeasuredOnTheSimulatorMatchesTheSampledLoopModel) {
  const LoopCase& c = GetParam();
  const Recording rec = run_in_process(c.rig, c.controller, c.scenario, c.seconds);
  const SensitivityEstimate e = estimate_sensitivity(rec, {});
  ASSERT_GE(e.periods_used, 2u);
  const SensitivityPrediction model = predict_sensitivity(
      config::load_rig(source(c.rig)), config::load_controller(source(c.controller)),
      e.injected_channel, e.frequency_hz);
  std::printf("%s", sensitivity_report(e, &model).c_str());
  // Each line agrees with the linear sampled-loop model to the small-signal nonlinearity.
  double worst = 0.0;
  for (std::size_t i = 0; i < e.s.size(); ++i) {
    worst = std::max(worst, std::abs(e.s[i] - model.lines[i].s) / std::abs(model.lines[i].s));
  }
  std::printf("worst line difference %.3f %%, spread %.2e\n", 100.0 * worst, e.period_spread);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(e.period_spread, 1e-3) << "not in a periodic steady state";
  // The lines are dense enough around the peak that their maximum is the model's |S|max.
  EXPECT_NEAR(e.peak, model.margins.peak_sensitivity, 0.03 * model.margins.peak_sensitivity);
  EXPECT_EQ(e.zone, model.margins.zone);
}

INSTANTIATE_TEST_SUITE_P(
    ShippedScenarios, InProcessSensitivity,
    ::testing::Values(LoopCase{"config/rigs/ball.yaml", "config/controllers/ball_pd.yaml",
                               "experiments/scenarios/ball_sensitivity.yaml", 3.0},
                      LoopCase{"config/rigs/ball.yaml", "config/controllers/ball_servo.yaml",
                               "experiments/scenarios/ball_sensitivity.yaml", 3.0},
                      LoopCase{"config/rigs/amb_1dof.yaml", "config/controllers/amb_pid.yaml",
                               "experiments/scenarios/amb_sensitivity.yaml", 3.0}),
    [](const auto& info) {
      const std::string name = info.param.controller;
      return name.substr(name.rfind('/') + 1, name.rfind('.') - name.rfind('/') - 1);
    });

TEST(SensitivityEstimate, PlotsTheLinesTheModelAndTheZoneLimits) {
  const Recording rec =
      run_in_process("config/rigs/amb_1dof.yaml", "config/controllers/amb_pid.yaml",
                     "experiments/scenarios/amb_sensitivity.yaml", 2.0);
  const SensitivityEstimate e = estimate_sensitivity(rec, {});
  const SensitivityPrediction model = predict_sensitivity(
      config::load_rig(source("config/rigs/amb_1dof.yaml")),
      config::load_controller(source("config/controllers/amb_pid.yaml")), 0, e.frequency_hz, 1.0);
  const std::string svg = sensitivity_svg(e, &model);
  if (const char* keep = std::getenv("MAGLEV_KEEP_SVG")) std::ofstream(keep) << svg;
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const char* text : {"zone A/B 9.5 dB", "zone B/C 12.0 dB", "zone C/D 14.0 dB",
                           "measured lines", "model: sampled loop"}) {
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  }
  // One marker per measured line.
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos;
       at = svg.find("<circle", at + 1))
    ++circles;
  EXPECT_EQ(circles, e.s.size());
  // Without the model, no model curve.
  EXPECT_EQ(sensitivity_svg(e).find("model: sampled loop"), std::string::npos);
}

TEST(SensitivityEstimate, TheLinesTellTheControllersApart) {
  // |S|max of the ball hardly depends on the outer law (its peak is the current loop's, near
  // 1 kHz), but the lines below 50 Hz do: the servo's integrator and the PD's static stiffness.
  const Recording rec =
      run_in_process("config/rigs/ball.yaml", "config/controllers/ball_servo.yaml",
                     "experiments/scenarios/ball_sensitivity.yaml", 2.0);
  const SensitivityEstimate e = estimate_sensitivity(rec, {});
  const auto worst_line = [&](const char* controller) {
    const SensitivityPrediction model =
        predict_sensitivity(config::load_rig(source("config/rigs/ball.yaml")),
                            config::load_controller(source(controller)), 0, e.frequency_hz);
    double worst = 0.0;
    for (std::size_t i = 0; i < e.s.size(); ++i) {
      worst = std::max(worst, std::abs(e.s[i] - model.lines[i].s) / std::abs(model.lines[i].s));
    }
    return worst;
  };
  const double own = worst_line("config/controllers/ball_servo.yaml");
  const double other = worst_line("config/controllers/ball_pd.yaml");
  std::printf("servo run: worst line vs the servo model %.3f %%, vs the PD model %.1f %%\n",
              100.0 * own, 100.0 * other);
  EXPECT_LT(own, 0.01);
  EXPECT_GT(other, 0.2);
}

/// Runs a command, returns its stdout (and exit code through `status`).
std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  status = pclose(pipe);
  return out;
}

TEST(SensitivityModel, AgreesWithMaglevDesignOnItsObserverServoAndSoDoesTheMeasurement) {
  // An independent reference: maglev-design computes |S|max of the loop it designs from its own
  // state-space law (ZOH plant, one-sample delay, the discrete law), where this model excites
  // the controller the registry builds from the file it writes. The LQR observer servo of
  // tools/design lands in zone B, so the zone check means something here.
  const std::string dir = ::testing::TempDir() + "/sens_lqr_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/ball_lqr.yaml";
  int status = -1;
  const std::string report =
      run(std::string(MAGLEV_DESIGN_BIN) + " --rig " + source("config/rigs/ball.yaml") +
              " --design " + source("tools/design/ball_lqr_design.yaml") + " --out " + file,
          status);
  ASSERT_EQ(status, 0) << report;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(report, m, std::regex(R"(\|S\|max: ([0-9.eE+-]+) at ([0-9.eE+-]+) rad/s)")))
      << report;
  const double design_peak = std::stod(m[1]), design_rad_s = std::stod(m[2]);

  const config::RigConfig rig = config::load_rig(source("config/rigs/ball.yaml"));
  const SensitivityPrediction model =
      predict_sensitivity(rig, config::load_controller(file), 0, {});
  std::printf(
      "ball LQR observer servo: maglev-design |S|max %.5f at %.2f rad/s, this model %.5f "
      "at %.2f rad/s (zone %s)\n",
      design_peak, design_rad_s, model.margins.peak_sensitivity,
      model.margins.peak_sensitivity_rad_s, core::design::to_string(model.margins.zone));
  EXPECT_NEAR(model.margins.peak_sensitivity, design_peak, 1e-3 * design_peak);
  EXPECT_NEAR(model.margins.peak_sensitivity_rad_s, design_rad_s, 0.01 * design_rad_s);
  EXPECT_EQ(model.margins.zone, core::design::SensitivityZone::B);

  // And measured on the simulator under the shipped injection.
  const Recording rec = run_in_process("config/rigs/ball.yaml", file,
                                       "experiments/scenarios/ball_sensitivity.yaml", 3.0);
  const SensitivityEstimate e = estimate_sensitivity(rec, {});
  std::printf("measured %.5f at %.1f Hz (zone %s)\n", e.peak, e.peak_hz,
              core::design::to_string(e.zone));
  EXPECT_NEAR(e.peak, design_peak, 0.02 * design_peak);
  EXPECT_EQ(e.zone, core::design::SensitivityZone::B);
  std::filesystem::remove_all(dir);
}

TEST(SensitivityEstimate, RefusesARecordingWithoutInjection) {
  Recording rec = run_in_process("config/rigs/ball.yaml", "config/controllers/ball_pd.yaml",
                                 "experiments/scenarios/ball_step_force.yaml", 0.1);
  EXPECT_THROW(estimate_sensitivity(rec, {}), std::runtime_error);
  rec.info->scenario_yaml("");
  EXPECT_THROW(estimate_sensitivity(rec, {}), std::runtime_error);
}

TEST(SensitivityEstimate, UsesOnlyWholeSteadyPeriods) {
  Recording rec = run_in_process("config/rigs/ball.yaml", "config/controllers/ball_pd.yaml",
                                 "experiments/scenarios/ball_sensitivity.yaml", 3.0);
  const SensitivityEstimate all = estimate_sensitivity(rec, {});
  // No settling: the first steady period counts too, one more than by default.
  SensitivityOptions no_settling;
  no_settling.settle_s = 0.0;
  EXPECT_EQ(estimate_sensitivity(rec, no_settling).periods_used, all.periods_used + 1);
  // A clamped tick in the middle of the stretch splits it: the longer part is taken.
  const std::size_t n = all.period_samples;
  const std::size_t mid = static_cast<std::size_t>(all.first_seq) + n + 17;
  rec.plant.flags[mid] = wire::SAMPLE_FLAG_CLAMPED;
  const SensitivityEstimate split = estimate_sensitivity(rec, {});
  EXPECT_TRUE(split.end_seq <= mid - mid % n || split.first_seq > mid);
  // Too long a settling time leaves nothing.
  SensitivityOptions options;
  options.settle_s = 100.0;
  EXPECT_THROW(estimate_sensitivity(rec, options), std::runtime_error);
  options.settle_s = -1.0;
  EXPECT_THROW(estimate_sensitivity(rec, options), std::runtime_error);
}

}  // namespace
}  // namespace maglev::review
