// maglev-design on multi-channel rigs, end to end: the shipped example design files through the
// real binary, the written controller loaded as controller_node loads it, its coupled sampled
// loop recomputed here from the file (and, for hinf_dia, from the registry's synthesis) and
// compared with the poles the tool printed, then flown on the rig's nonlinear simulator: lift-off
// (servo) and a small reference step whose response must follow the linear loop of those poles.
// A design that fails a condition writes nothing.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "config/amb_rotor_type.h"
#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/hinf_dia_controller.h"
#include "config/linear_controllers.h"
#include "config/magnet_plate_type.h"
#include "config/rig_config.h"
#include "core/design/c2d.h"
#include "core/flexible_plate/flexible_plate_plant.h"
#include "core/rigid_plants/amb_rotor.h"
#include "core/rigid_plants/magnet_plate_plant.h"
#include "tests/tools/design_tool_run.h"

namespace {

namespace fs = std::filesystem;
namespace des = maglev::core::design;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using maglev::design_tool::testing::run_tool;
using maglev::design_tool::testing::scratch_dir;
using maglev::design_tool::testing::ToolRun;

fs::path source(const std::string& relative) { return fs::path(MAGLEV_SOURCE_DIR) / relative; }

struct Designed {
  ToolRun run;
  fs::path out;
  maglev::config::ControllerConfig config;
  maglev::config::RigConfig rig;
  std::unique_ptr<maglev::core::Controller> law;
};

/// Runs the tool on a shipped rig and design file and loads what it wrote, as controller_node
/// does (load_controller → load_design_rig → make_controller).
Designed design(const std::string& rig_file, const fs::path& design_file) {
  Designed d;
  d.out = scratch_dir() / "controller.yaml";
  d.run = run_tool("--rig " + source(rig_file).string() + " --design " + design_file.string() +
                   " --out " + d.out.string());
  EXPECT_EQ(d.run.exit_code, 0) << d.run.out << d.run.err;
  if (d.run.exit_code != 0) return d;
  d.config = maglev::config::load_controller(d.out);
  d.rig = maglev::config::load_design_rig(d.config);
  d.law = maglev::config::make_controller(d.config, d.rig);
  return d;
}

/// The poles the tool printed on its "coupled sampled loop" line [rad/s].
std::vector<std::complex<double>> printed_coupled_poles(const std::string& report) {
  const std::string tag = "coupled sampled loop (";
  const auto at = report.find(tag);
  EXPECT_NE(at, std::string::npos) << report;
  if (at == std::string::npos) return {};
  const auto colon = report.find("Ts:", at);
  std::istringstream line(report.substr(colon + 3, report.find('\n', colon) - colon - 3));
  std::vector<std::complex<double>> poles;
  for (std::string token; line >> token;) {
    // "re", or "re+imj" / "re-imj"; the sign of the imaginary part is the last + or - that is
    // not at the start and not an exponent's.
    std::size_t split = std::string::npos;
    for (std::size_t i = 1; i < token.size(); ++i) {
      if ((token[i] == '+' || token[i] == '-') && token[i - 1] != 'e') split = i;
    }
    if (split == std::string::npos) {
      poles.emplace_back(std::stod(token), 0.0);
    } else {
      poles.emplace_back(std::stod(token.substr(0, split)),
                         std::stod(token.substr(split, token.size() - split - 1)));
    }
  }
  return poles;
}

/// The rig's loop as this test derives it: ZOH plant x⁺ = Φx + Γd, the law on the measured
/// deviations (its first m inputs the gap errors y − r), the delayed command d⁺ = u.
struct LinearLoop {
  MatrixXd A;      ///< [x; law state; d]
  MatrixXd B_ref;  ///< per metre of reference on each channel
  MatrixXd C_gap;  ///< gap deviations
  double ts = 0.0;
};

LinearLoop linear_loop(const maglev::core::LinearModel& plant, const MatrixXd& measure,
                       const MatrixXd& ad, const MatrixXd& bd, const MatrixXd& cd,
                       const MatrixXd& dd, double ts) {
  const des::DiscreteStateSpace p = des::c2d_zoh(
      des::StateSpace(plant.A, plant.B, measure, MatrixXd::Zero(measure.rows(), plant.B.cols())),
      ts);
  const Eigen::Index n = p.Ad.rows(), nk = ad.rows(), m = plant.B.cols();
  LinearLoop loop;
  loop.ts = ts;
  loop.A = MatrixXd::Zero(n + nk + m, n + nk + m);
  loop.A.block(0, 0, n, n) = p.Ad;
  loop.A.block(0, n + nk, n, m) = p.Bd;
  loop.A.block(n, 0, nk, n) = bd * p.Cd;
  loop.A.block(n, n, nk, nk) = ad;
  loop.A.block(n + nk, 0, m, n) = dd * p.Cd;
  loop.A.block(n + nk, n, m, nk) = cd;
  loop.B_ref = MatrixXd::Zero(n + nk + m, m);
  loop.B_ref.middleRows(n, nk) = -bd.leftCols(m);
  loop.B_ref.bottomRows(m) = -dd.leftCols(m);
  loop.C_gap = MatrixXd::Zero(m, n + nk + m);
  loop.C_gap.leftCols(n) = plant.C;
  return loop;
}

/// s_p − s with the imaginary part taken modulo 2π/Ts: a real negative z is s = ln|z|/Ts ± jπ/Ts,
/// and which sign the eigen solver's rounding gives is immaterial.
std::complex<double> alias_free_difference(std::complex<double> p, std::complex<double> s,
                                           double ts) {
  const double period = 2.0 * std::acos(-1.0) / ts;
  const std::complex<double> d = p - s;
  return {d.real(), d.imag() - period * std::round(d.imag() / period)};
}

/// Every pole of the loop is one the tool printed (to its 6 digits), and as many.
void expect_printed_poles(const LinearLoop& loop, const std::string& report) {
  std::vector<std::complex<double>> printed = printed_coupled_poles(report);
  const Eigen::VectorXcd z = loop.A.eigenvalues();
  ASSERT_EQ(static_cast<Eigen::Index>(printed.size()), z.size()) << report;
  double slowest = -1e300, worst = 0.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const std::complex<double> s = std::log(z[i]) / loop.ts;
    auto nearest = std::min_element(printed.begin(), printed.end(), [&](auto a, auto b) {
      return std::abs(alias_free_difference(a, s, loop.ts)) <
             std::abs(alias_free_difference(b, s, loop.ts));
    });
    const double error =
        std::abs(alias_free_difference(*nearest, s, loop.ts)) / std::max(1.0, std::abs(s));
    worst = std::max(worst, error);
    EXPECT_LT(error, 2e-5) << "pole " << s.real() << "+" << s.imag() << "j not printed";
    printed.erase(nearest);
    // Held integrator modes (the tool's note) sit at z = 1 to rounding; every other pole inside.
    if (std::abs(z[i] - 1.0) > 1e-8) {
      EXPECT_LT(std::abs(z[i]), 1.0);
    }
    slowest = std::max(slowest, s.real());
  }
  std::printf(
      "  %td coupled poles match the printed ones (worst relative error %.2g), slowest "
      "real part %.4g rad/s\n",
      z.size(), worst, slowest);
}

/// The flight: the rig's simulator with the loaded law, one-sample delay, track() and step()
/// every tick as controller_node runs them.
class Flight {
 public:
  Flight(maglev::core::PlantModel& plant, maglev::core::Controller& law, double ts,
         std::span<const double> applied_v)
      : plant_(plant), law_(law), ts_(ts) {
    std::copy(applied_v.begin(), applied_v.end(), applied_.begin());
  }
  /// Runs `ticks` ticks with reference `reference(t, c)`; records the gaps of each tick.
  template <class Reference>
  void run(int ticks, Reference reference) {
    const int n = plant_.channel_count();
    for (int k = 0; k < ticks; ++k, ++seq_) {
      maglev::core::PlantSignals s;
      plant_.measure(s);
      s.seq = seq_;
      s.t_s = static_cast<double>(seq_) * ts_;
      for (int c = 0; c < n; ++c) {
        const auto cu = static_cast<std::size_t>(c);
        s.reference_m[cu] = reference(s.t_s, c);
        s.applied_voltage_v[cu] = applied_[cu];
      }
      gaps.emplace_back(s.gap_m.begin(), s.gap_m.begin() + n);
      law_.track(s);
      std::array<double, maglev::core::kMaxChannels> command{};
      law_.step(s, std::span<double>(command.data(), static_cast<std::size_t>(n)));
      plant_.advance(std::span<const double>(applied_.data(), static_cast<std::size_t>(n)), ts_);
      applied_ = command;
    }
  }
  std::vector<std::vector<double>> gaps;

 private:
  maglev::core::PlantModel& plant_;
  maglev::core::Controller& law_;
  double ts_;
  std::array<double, maglev::core::kMaxChannels> applied_{};
  std::uint64_t seq_ = 0;
};

/// From a settled equilibrium, a 20 µm reference step on the channels in `stepped` for 0.4 s, then
/// back to the operating gap for 1 s: the gaps of every channel must follow the linear loop's
/// prediction within 5 % of the step all along, and end within `settle_tolerance_m` of the
/// operating gap. On the rigid plate the stepped channels must be a pattern a rigid plate can take
/// (a tilt: magnets 1 and 4), or the held integrator mode would integrate the inconsistency.
void expect_step_follows_the_poles(Flight& flight, const LinearLoop& loop,
                                   const std::vector<double>& operating_gap_m,
                                   const std::vector<int>& stepped, double settle_tolerance_m) {
  const double step_m = 20e-6;
  const int step_ticks = static_cast<int>(0.4 / loop.ts),
            back_ticks = static_cast<int>(1.0 / loop.ts);
  VectorXd ref = VectorXd::Zero(loop.B_ref.cols());
  for (int c : stepped) ref[c] = step_m;
  const std::size_t first = flight.gaps.size();
  flight.run(step_ticks, [&](double, int c) { return operating_gap_m[c] + ref[c]; });
  flight.run(back_ticks, [&](double, int c) { return operating_gap_m[c]; });
  VectorXd state = VectorXd::Zero(loop.A.rows());
  double worst = 0.0, peak = 0.0, linear_end = 0.0;
  for (int k = 0; k < step_ticks + back_ticks; ++k) {
    const VectorXd y = loop.C_gap * state;
    for (Eigen::Index c = 0; c < y.size(); ++c) {
      const double flown = flight.gaps[first + static_cast<std::size_t>(k)][c] - operating_gap_m[c];
      worst = std::max(worst, std::abs(flown - y[c]));
      peak = std::max(peak, std::abs(y[c]));
      if (k + 1 == step_ticks + back_ticks) linear_end = std::max(linear_end, std::abs(y[c]));
    }
    state = loop.A * state +
            (k < step_ticks ? VectorXd(loop.B_ref * ref) : VectorXd::Zero(state.size()));
  }
  std::printf(
      "  20 um step and back: nonlinear flight vs linear loop of the printed poles: worst %.3g um "
      "(peak of the linear response %.3g um; 1 s after the return the linear loop is %.3g um "
      "off)\n",
      worst * 1e6, peak * 1e6, linear_end * 1e6);
  EXPECT_LT(worst, 0.05 * step_m);
  EXPECT_GT(peak, 0.5 * step_m);  // the comparison saw the step
  for (std::size_t c = 0; c < operating_gap_m.size(); ++c) {
    EXPECT_NEAR(flight.gaps.back()[c], operating_gap_m[c], settle_tolerance_m) << "channel " << c;
  }
}

/// A decentralised servo example: the file is state_space; the poles printed are those of the
/// file's law on the coupled model; it lifts the body off its supports at the rig's reference rate
/// and holds every channel at the operating gap; a step follows the poles.
using PlantFactory =
    std::function<std::unique_ptr<maglev::core::PlantModel>(const maglev::config::RigConfig&)>;

void fly_servo_example(const std::string& rig_file, const std::string& design_file,
                       const std::vector<int>& stepped, bool lift_off = true,
                       double settle_tolerance_m = 1e-7,
                       const PlantFactory& make_plant = maglev::config::make_plant) {
  Designed d = design(rig_file, source("tools/design/" + design_file));
  ASSERT_EQ(d.run.exit_code, 0);
  std::printf("%s", d.run.out.c_str());
  EXPECT_EQ(d.config.type, "state_space");
  const int n = static_cast<int>(d.rig.channels.size());
  EXPECT_EQ(d.law->channel_count(), n);
  const auto& spec = dynamic_cast<const maglev::config::StateSpaceDesign&>(*d.config.design);
  const maglev::core::LinearModel plant = maglev::config::linearize_rig(d.rig);
  const LinearLoop loop =
      linear_loop(plant, plant.C, spec.A, spec.B, spec.C, spec.D, d.rig.sample_period_s);
  expect_printed_poles(loop, d.run.out);

  std::unique_ptr<maglev::core::PlantModel> sim = make_plant(d.rig);
  std::vector<double> operating_m;
  for (const maglev::config::ChannelTravel& t : d.rig.travel) {
    operating_m.push_back(t.operating_gap_m);
  }
  std::array<double, maglev::core::kMaxChannels> applied{};
  if (!lift_off) {
    // Levitated at the operating point with the equilibrium command, as
    // tests/controller_node/test_paper_controller_hosts.cpp starts its rigs.
    auto* plate = dynamic_cast<maglev::core::flexible_plate::FlexiblePlatePlant*>(sim.get());
    ASSERT_NE(plate, nullptr);
    plate->reset_to_equilibrium(operating_m[0]);
    for (int c = 0; c < n; ++c) applied[static_cast<std::size_t>(c)] = plant.u_op[c];
  }
  Flight flight(*sim, *d.law, d.rig.sample_period_s,
                std::span<const double>(applied.data(), static_cast<std::size_t>(n)));
  if (lift_off) {
    // The reference ramps at the rig's rate from where the body rests (on its supports) to the
    // operating gap, as the plant does on levitate.
    maglev::core::PlantSignals at_rest;
    sim->measure(at_rest);
    std::vector<double> rest_m;
    for (int c = 0; c < n; ++c) rest_m.push_back(at_rest.gap_m[static_cast<std::size_t>(c)]);
    const double rate = d.rig.reference_rate_m_s;
    double ramp_s = 0.0;
    for (int c = 0; c < n; ++c) {
      ramp_s = std::max(ramp_s, std::abs(rest_m[c] - operating_m[c]) / rate);
    }
    flight.run(static_cast<int>((ramp_s + 1.0) / d.rig.sample_period_s), [&](double t, int c) {
      const double toward = operating_m[c] - rest_m[c];
      return std::abs(toward) <= rate * t ? operating_m[c]
                                          : rest_m[c] + std::copysign(rate * t, toward);
    });
    EXPECT_FALSE(sim->is_landed());
    for (int c = 0; c < n; ++c) {
      std::printf("  lift-off: channel %s at %.6f mm (operating %.3f mm) after %.2f s\n",
                  d.rig.channels[c].c_str(), flight.gaps.back()[c] * 1e3, operating_m[c] * 1e3,
                  ramp_s + 1.0);
      EXPECT_NEAR(flight.gaps.back()[c], operating_m[c], 1e-7) << d.rig.channels[c];
    }
  } else {
    flight.run(1000, [&](double, int c) { return operating_m[c]; });
    for (int c = 0; c < n; ++c) EXPECT_NEAR(flight.gaps.back()[c], operating_m[c], 1e-9);
  }
  expect_step_follows_the_poles(flight, loop, operating_m, stepped, settle_tolerance_m);
}

TEST(MaglevDesignMultiChannel, PlateFourMagnetsServoLiftsAndFollowsItsPoles) {
  fly_servo_example("config/rigs/plate1.yaml", "plate1_place_design.yaml", {0, 3});
}

TEST(MaglevDesignMultiChannel, FlexiblePlateFiveUnitsServoLiftsAndFollowsItsPoles) {
  // Starts levitated: the example's integrator must stay slower than about -10 rad/s (the
  // tool's coupled check: faster ones undamp the plate's elastic modes, damping ratio 0.02), so a
  // lift-off takes seconds to settle. After the step back the plate's elastic modes still ring
  // (the slowest coupled pole is -0.25 rad/s; the linear loop says the same), hence the wider
  // settling tolerance: the match with the linear loop over the whole 1.4 s is the check here.
  fly_servo_example("config/rigs/flexible_plate.yaml", "flexible_plate_place_design.yaml", {1},
                    false, 5e-6);
}

TEST(MaglevDesignMultiChannel, Amb2DofServoLiftsAndFollowsItsPolesAtSpeed) {
  // At the rig's 314 rad/s, so the gyroscopic coupling the design left out is in the flight, but
  // without the unbalance: its 50 Hz whirl is the unbalance compensator's subject
  // (config/controllers/amb_unbalance_50hz.yaml) and would hide the step response here.
  fly_servo_example("config/rigs/amb_2dof.yaml", "amb_2dof_lqr_design.yaml", {0}, true, 1e-7,
                    [](const maglev::config::RigConfig& rig) {
                      maglev::core::AmbRotorParameters rotor =
                          rig.plant_as<maglev::config::AmbRotorPlantParameters>("amb_rotor").rotor;
                      rotor.eccentricity_m = 0.0;
                      return std::make_unique<maglev::core::AmbRotorPlant>(rotor, rig.actuator);
                    });
}

TEST(MaglevDesignMultiChannel, HinfDiaByBisectionWritesAHinfDiaFileThatFliesThePlate) {
  Designed d =
      design("config/rigs/plate1.yaml", source("tools/design/plate1_hinf_dia_design.yaml"));
  ASSERT_EQ(d.run.exit_code, 0);
  std::printf("%s", d.run.out.c_str());
  EXPECT_EQ(d.config.type, "hinf_dia");
  for (const char* condition : {"(A1) passed", "(A2) passed", "(A3) passed", "(A4) passed"}) {
    EXPECT_NE(d.run.out.find(condition), std::string::npos) << condition;
  }
  // γ_opt of this plant is about 0.059 (core/design/README.md); the design is at 1.1 × γ_opt.
  const auto& spec = dynamic_cast<const maglev::config::HinfDiaDesign&>(*d.config.design);
  ASSERT_TRUE(spec.gamma.has_value());
  EXPECT_NEAR(*spec.gamma / 1.1, 0.059, 0.003);
  EXPECT_NE(d.run.out.find("found by bisection"), std::string::npos);

  // The loop as this test derives it from the registry's synthesis: per magnet K(s) by ZOH, the
  // software current loop e = R·i_ref + Kc·(i_ref − i) on the measured current.
  const std::vector<maglev::config::HinfDiaChannel> channels =
      maglev::config::design_hinf_dia(d.config, d.rig);
  const maglev::core::MagnetPlateParameters& plate =
      d.rig.plant_as<maglev::config::MagnetPlatePlantParameters>("magnet_plate").plate;
  const double kc =
      *spec.current_loop_bandwidth_rad_s * plate.inductance_h - plate.coil_resistance_ohm;
  const double ts = d.rig.sample_period_s;
  const Eigen::Index m = 4, nk = channels[0].result.Ak.rows();
  MatrixXd ad = MatrixXd::Zero(m * nk, m * nk), bd = MatrixXd::Zero(m * nk, 2 * m),
           cd = MatrixXd::Zero(m, m * nk), dd = MatrixXd::Zero(m, 2 * m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const des::HinfResult& r = channels[static_cast<std::size_t>(c)].result;
    const des::DiscreteStateSpace k = des::c2d_zoh(des::StateSpace(r.Ak, r.Bk, r.Ck, r.Dk), ts);
    ad.block(c * nk, c * nk, nk, nk) = k.Ad;
    bd.block(c * nk, c, nk, 1) = k.Bd;
    cd.block(c, c * nk, 1, nk) = (plate.coil_resistance_ohm + kc) * k.Cd;
    dd(c, c) = (plate.coil_resistance_ohm + kc) * k.Dd(0, 0);
    dd(c, m + c) = -kc;
  }
  const maglev::core::LinearModel plant = maglev::config::linearize_rig(d.rig);
  MatrixXd measure = MatrixXd::Zero(2 * m, plant.A.rows());
  measure.topRows(m) = plant.C;
  measure.bottomRightCorner(m, m).setIdentity();  // the four coil currents are the last states
  const LinearLoop loop = linear_loop(plant, measure, ad, bd, cd, dd, ts);
  expect_printed_poles(loop, d.run.out);

  // Levitated at the operating point (H∞ DIA has no integrator: a lift-off would leave the slow
  // −0.01 rad/s disturbance-model pole to decay for minutes), then the step.
  std::unique_ptr<maglev::core::PlantModel> sim = maglev::config::make_plant(d.rig);
  auto* magnets = dynamic_cast<maglev::core::MagnetPlatePlant*>(sim.get());
  ASSERT_NE(magnets, nullptr);
  magnets->reset_to_equilibrium(plate.operating_gap_m);
  std::array<double, 4> hold_v{};
  const VectorXd u_op = plant.u_op;
  for (int c = 0; c < 4; ++c) hold_v[static_cast<std::size_t>(c)] = u_op[c];
  Flight flight(*sim, *d.law, ts, hold_v);
  const std::vector<double> operating(4, plate.operating_gap_m);
  flight.run(1000, [&](double, int) { return plate.operating_gap_m; });
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(flight.gaps.back()[c], plate.operating_gap_m, 1e-9);
  expect_step_follows_the_poles(flight, loop, operating, {0, 3}, 0.05 * 20e-6);
}

/// A copy of a shipped design file with one text replaced, in the scratch directory.
fs::path variant(const std::string& design_file, const std::string& from, const std::string& to) {
  std::string text = maglev::design_tool::testing::read_file(source("tools/design/" + design_file));
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const fs::path path = scratch_dir() / design_file;
  std::ofstream(path) << text;
  return path;
}

TEST(MaglevDesignMultiChannel, FailedA4NamesTheConditionAndItsNumbersAndWritesNothing) {
  // N = 1 * I3 is far beyond the largest ν for which the central controller is DIA.
  const fs::path file =
      variant("plate1_hinf_dia_design.yaml", "dia_weight_n: 1.013e-2", "dia_weight_n: 1.0");
  const fs::path out = scratch_dir() / "never.yaml";
  const ToolRun run = run_tool("--rig " + source("config/rigs/plate1.yaml").string() +
                               " --design " + file.string() + " --out " + out.string());
  std::printf("  rejected as expected: %s", run.err.c_str());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(run.err.find(file.string() + ":20: design.dia_weight_n:"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("(A4) fails at gamma = "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("lambda_min(Q + N^-1 - Y^-1) = -"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("N = 1*I"), std::string::npos) << run.err;
}

TEST(MaglevDesignMultiChannel, GammaBelowTheOptimumNamesTheFailedConditionAndWritesNothing) {
  const fs::path file = variant("plate1_hinf_dia_design.yaml", "gamma: bisection", "gamma: 0.01");
  const fs::path out = scratch_dir() / "never.yaml";
  const ToolRun run = run_tool("--rig " + source("config/rigs/plate1.yaml").string() +
                               " --design " + file.string() + " --out " + out.string());
  std::printf("  rejected as expected: %s", run.err.c_str());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(run.err.find(":19: design.gamma: channel 0: no H-infinity controller at gamma = 0.01"),
            std::string::npos)
      << run.err;
  EXPECT_TRUE(run.err.find("(A1)") != std::string::npos ||
              run.err.find("(A2)") != std::string::npos ||
              run.err.find("(A3)") != std::string::npos)
      << run.err;
}

TEST(MaglevDesignMultiChannel, ChannelGroupsMustNameEveryRigChannelOnce) {
  const fs::path out = scratch_dir() / "never.yaml";
  const std::string rig = " --rig " + source("config/rigs/amb_2dof.yaml").string();
  const fs::path unknown = variant("amb_2dof_lqr_design.yaml", "names: [x, y]", "names: [x, z]");
  ToolRun run = run_tool(rig + " --design " + unknown.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("channels[0].names[1]: 'z' is not a channel of the rig (x, y)"),
            std::string::npos)
      << run.err;
  const fs::path missing = variant("amb_2dof_lqr_design.yaml", "names: [x, y]", "names: [x]");
  run = run_tool(rig + " --design " + missing.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("channels: no design for the rig's channel 'y'"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {

TEST(MaglevDesignMultiChannel, StableChannelsUnstableTogetherAreRefusedAndWriteNothing) {
  // The flexible plate with an integrator at -30 rad/s: every unit's own loop is stable, but on
  // the plate it lags the laws' phase at the elastic modes (16-143 rad/s) and undamps them.
  const fs::path file =
      variant("flexible_plate_place_design.yaml", "poles: [[-200, 100], [-200, -100], -5, -1500]",
              "poles: [[-200, 100], [-200, -100], -30, -1500]");
  const fs::path out = scratch_dir() / "never.yaml";
  const ToolRun run = run_tool("--rig " + source("config/rigs/flexible_plate.yaml").string() +
                               " --design " + file.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run.err.find("(UNSTABLE)\nAd"), std::string::npos);  // no channel alone is unstable
  const auto verdict = run.err.find("the coupled sampled loop is unstable: spectral radius 1.");
  ASSERT_NE(verdict, std::string::npos) << run.err;
  std::printf("  rejected as expected: %s", run.err.substr(verdict).c_str());
}

}  // namespace
