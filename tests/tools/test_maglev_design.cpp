// maglev-design as a program: the real binary in a subprocess, JSON on stdin/stdout, checked
// against closed forms; error answers; YAML mode writes a controller that loads and levitates.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "core/ball/ball_plant.h"
#include "tests/core/closed_loop.h"
#include "tests/tools/design_tool_run.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using maglev::design_tool::testing::read_file;
using maglev::design_tool::testing::run_tool;
using maglev::design_tool::testing::scratch_dir;
using maglev::design_tool::testing::ToolRun;

json run_json(const std::string& op, const json& request, int expected_exit = 0) {
  const ToolRun run = run_tool(op, request.dump());
  EXPECT_EQ(run.exit_code, expected_exit) << run.out << run.err;
  return json::parse(run.out);
}

TEST(MaglevDesignJson, CareDoubleIntegratorClosedForm) {
  // ẍ = u, Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3], poles −(√3 ± j)/2.
  const json answer = run_json(
      "care", {{"A", {{0, 1}, {0, 0}}}, {"B", {{0}, {1}}}, {"Q", {{1, 0}, {0, 1}}}, {"R", {{1}}}});
  const double r3 = std::sqrt(3.0);
  EXPECT_NEAR(answer["K"][0][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(answer["K"][0][1].get<double>(), r3, 1e-12);
  EXPECT_NEAR(answer["X"][0][0].get<double>(), r3, 1e-12);
  EXPECT_NEAR(answer["X"][0][1].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(answer["X"][1][1].get<double>(), r3, 1e-12);
  EXPECT_LT(answer["residual"].get<double>(), 1e-13);
  ASSERT_EQ(answer["closed_loop_poles"].size(), 2u);
  for (const json& p : answer["closed_loop_poles"]) {
    EXPECT_NEAR(p[0].get<double>(), -r3 / 2.0, 1e-12);
    EXPECT_NEAR(std::abs(p[1].get<double>()), 0.5, 1e-12);
  }
}

TEST(MaglevDesignJson, C2dZohMatchesTheExponentialInClosedForm) {
  // Undamped oscillator ẋ1 = ω x2, ẋ2 = −ω x1 + u: e^{AT} is a rotation by ωT, and
  // Bd = ∫ e^{Aτ} dτ·B = [(1 − cos ωT)/ω, sin ωT/ω].
  const double w = 40.0, ts = 0.01;
  const json answer = run_json("c2d", {{"A", {{0, w}, {-w, 0}}},
                                       {"B", {{0}, {1}}},
                                       {"C", {{1, 0}}},
                                       {"D", {{0}}},
                                       {"Ts", ts},
                                       {"method", "zoh"}});
  const double c = std::cos(w * ts), s = std::sin(w * ts);
  EXPECT_NEAR(answer["Ad"][0][0].get<double>(), c, 1e-14);
  EXPECT_NEAR(answer["Ad"][0][1].get<double>(), s, 1e-14);
  EXPECT_NEAR(answer["Ad"][1][0].get<double>(), -s, 1e-14);
  EXPECT_NEAR(answer["Ad"][1][1].get<double>(), c, 1e-14);
  EXPECT_NEAR(answer["Bd"][0][0].get<double>(), (1.0 - c) / w, 1e-15);
  EXPECT_NEAR(answer["Bd"][1][0].get<double>(), s / w, 1e-15);
  EXPECT_EQ(answer["Cd"], json({{1.0, 0.0}}));
}

TEST(MaglevDesignJson, C2dTustinFirstOrderClosedForm) {
  // ẋ = −a x + u: Ad = (1 − aT/2)/(1 + aT/2), Bd = T/(1 + aT/2), Cd = 1/(1 + aT/2),
  // Dd = (T/2)/(1 + aT/2).
  const double a = 30.0, ts = 0.01, m = 1.0 / (1.0 + a * ts / 2.0);
  const json answer = run_json(
      "c2d",
      {{"A", {{-a}}}, {"B", {{1}}}, {"C", {{1}}}, {"D", {{0}}}, {"Ts", ts}, {"method", "tustin"}});
  EXPECT_NEAR(answer["Ad"][0][0].get<double>(), (1.0 - a * ts / 2.0) * m, 1e-15);
  EXPECT_NEAR(answer["Bd"][0][0].get<double>(), ts * m, 1e-15);
  EXPECT_NEAR(answer["Cd"][0][0].get<double>(), m, 1e-15);
  EXPECT_NEAR(answer["Dd"][0][0].get<double>(), ts / 2.0 * m, 1e-15);
}

TEST(MaglevDesignJson, PlacePutsTheBallPolesWhereAsked) {
  // The ball's current-input model at 1.6 mm; poles as pairs and as a plain number.
  const json answer =
      run_json("place", {{"A", {{0, 1}, {12123.7, 0}}},
                         {"B", {{0}, {-21.01}}},
                         {"poles", {json::array({-50, 30}), json::array({-50, -30})}}});
  ASSERT_EQ(answer["K"].size(), 1u);
  ASSERT_EQ(answer["K"][0].size(), 2u);
  for (const json& p : answer["closed_loop_poles"]) {
    EXPECT_NEAR(p[0].get<double>(), -50.0, 1e-8);
    EXPECT_NEAR(std::abs(p[1].get<double>()), 30.0, 1e-8);
  }
  // K of the Ackermann convention eig(A − B·K): k1 = −(c0 + 12123.7)/21.01 with c0 = 3400.
  EXPECT_NEAR(answer["K"][0][0].get<double>(), -(3400.0 + 12123.7) / 21.01, 1e-8);
  const json real =
      run_json("place", {{"A", {{0, 1}, {0, 0}}}, {"B", {{0}, {1}}}, {"poles", {-2, -3}}});
  EXPECT_NEAR(real["K"][0][0].get<double>(), 6.0, 1e-12);
  EXPECT_NEAR(real["K"][0][1].get<double>(), 5.0, 1e-12);
}

TEST(MaglevDesignJson, PlaceTakesSeveralInputs) {
  // Two inputs, three states, a repeated pole (allowed up to rank B = 2 times).
  const Eigen::Matrix3d a{{0, 1, 0}, {2, 0, 1}, {0, 0, -3}};
  const Eigen::Matrix<double, 3, 2> b{{0, 0}, {1, 0}, {0, 1}};
  const json answer = run_json("place", {{"A", {{0, 1, 0}, {2, 0, 1}, {0, 0, -3}}},
                                         {"B", {{0, 0}, {1, 0}, {0, 1}}},
                                         {"poles", {-4, -4, json::array({-1, 0})}}});
  ASSERT_EQ(answer["K"].size(), 2u);
  Eigen::Matrix<double, 2, 3> k;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) k(i, j) = answer["K"][i][j].get<double>();
  }
  Eigen::VectorXd eig = (a - b * k).eigenvalues().real();
  std::sort(eig.data(), eig.data() + 3);
  EXPECT_NEAR(eig[0], -4.0, 1e-8);
  EXPECT_NEAR(eig[1], -4.0, 1e-8);
  EXPECT_NEAR(eig[2], -1.0, 1e-8);
  EXPECT_GE(answer["eigenvector_condition"].get<double>(), 1.0);
}

TEST(MaglevDesignJson, HinfCentralControllerStabilises) {
  // Unstable first-order plant ẋ = x + w1 + u, z = [x; u], y = x + w2.
  const json answer = run_json("hinf", {{"A", {{1}}},
                                        {"B1", {{1, 0}}},
                                        {"B2", {{1}}},
                                        {"C1", {{1}, {0}}},
                                        {"C2", {{1}}},
                                        {"D11", {{0, 0}, {0, 0}}},
                                        {"D12", {{0}, {1}}},
                                        {"D21", {{0, 1}}},
                                        {"D22", {{0}}},
                                        {"gamma", 10.0}});
  ASSERT_TRUE(answer.contains("Ak")) << answer.dump();
  EXPECT_EQ(answer["Ak"].size(), 1u);
  ASSERT_EQ(answer["closed_loop_poles"].size(), 2u);
  for (const json& p : answer["closed_loop_poles"]) EXPECT_LT(p[0].get<double>(), 0.0);
}

TEST(MaglevDesignJson, ErrorsAreJsonObjectsWithNonZeroExit) {
  const json missing =
      run_json("care", {{"A", {{0, 1}, {0, 0}}}, {"B", {{0}, {1}}}, {"Q", {{1, 0}, {0, 1}}}}, 1);
  EXPECT_NE(missing["error"].get<std::string>().find("'R'"), std::string::npos) << missing;
  const json shape = run_json(
      "care",
      {{"A", {{0, 1}, {0, 0}}}, {"B", {{0}, {1}, {2}}}, {"Q", {{1, 0}, {0, 1}}}, {"R", {{1}}}}, 1);
  EXPECT_NE(shape["error"].get<std::string>().find("B must be 2x1, got 3x1"), std::string::npos)
      << shape;
  const json ragged =
      run_json("place", {{"A", {{0, 1}, {0}}}, {"B", {{0}, {1}}}, {"poles", {-1, -2}}}, 1);
  EXPECT_NE(ragged["error"].get<std::string>().find("A[1]: has 1 entries"), std::string::npos)
      << ragged;
  const json count =
      run_json("place", {{"A", {{0, 1}, {0, 0}}}, {"B", {{0}, {1}}}, {"poles", {-1}}}, 1);
  EXPECT_NE(count["error"].get<std::string>().find("poles: need 2"), std::string::npos) << count;
  const json method = run_json(
      "c2d",
      {{"A", {{-1}}}, {"B", {{1}}}, {"C", {{1}}}, {"D", {{0}}}, {"Ts", 0.1}, {"method", "euler"}},
      1);
  EXPECT_NE(method["error"].get<std::string>().find("euler"), std::string::npos) << method;
  const json unsolvable =
      run_json("care", {{"A", {{1}}}, {"B", {{0}}}, {"Q", {{1}}}, {"R", {{1}}}}, 1);
  EXPECT_TRUE(unsolvable.contains("error"));  // (A, B) not stabilisable
  const ToolRun garbage = run_tool("care", "{not json");
  EXPECT_EQ(garbage.exit_code, 1);
  EXPECT_NE(json::parse(garbage.out)["error"].get<std::string>().find("not valid JSON"),
            std::string::npos);
}

/// YAML mode end to end: design, write, load back through the registry, close the loop on the
/// nonlinear ball and reject a constant disturbance with zero static error.
void design_and_fly(const std::string& design_text) {
  const fs::path dir = scratch_dir();
  const fs::path design = dir / "design.yaml";
  const fs::path out = dir / "ctrl.yaml";
  std::ofstream(design) << design_text;
  const fs::path rig_file = fs::path(MAGLEV_SOURCE_DIR) / "config/rigs/ball.yaml";
  const ToolRun run = run_tool("--rig " + rig_file.string() + " --design " + design.string() +
                               " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  std::printf("%s", run.out.c_str());
  EXPECT_NE(run.out.find("|S|max"), std::string::npos);
  EXPECT_NE(run.out.find("zone"), std::string::npos);
  const maglev::config::ControllerConfig config = maglev::config::load_controller(out);
  EXPECT_EQ(config.type, "state_space");
  const maglev::config::RigConfig rig = maglev::config::load_design_rig(config);
  std::unique_ptr<maglev::core::Controller> controller =
      maglev::config::make_controller(config, rig);
  maglev::core::BallPlant plant(rig.ball);
  const double gap_m = rig.ball.operating_gap_m;
  plant.reset_to_equilibrium(gap_m);
  maglev::core::testing::ClosedLoop loop(plant, rig.sample_period_s,
                                         plant.equilibrium_voltage_v(gap_m));
  auto hold = [gap_m](double) { return gap_m; };
  loop.run(2000, hold, {controller.get()}, 0);
  EXPECT_NEAR(plant.state().gap_m, gap_m, 1e-7);  // holds the equilibrium from the start
  const std::array<double, 1> force_n{1.0};
  plant.set_disturbance_force_n(force_n);
  loop.run(15000, hold, {controller.get()}, 0);
  EXPECT_FALSE(plant.is_landed());
  EXPECT_NEAR(plant.state().gap_m, gap_m, 1e-7);  // the integrator removes the static error
}

TEST(MaglevDesignYaml, LqrServoWritesARunnableStateSpaceController) {
  design_and_fly(
      "id: ball_lqr\n"
      "method: lqr\n"
      "Q: [[1.0e8, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1.0e11]]\n"
      "R: [[0.01]]\n"
      "observer_poles: [-400, -450, -500]\n"
      "discretise: tustin\n");
}

TEST(MaglevDesignYaml, PlacedServoWritesARunnableStateSpaceController) {
  design_and_fly(
      "id: ball_place\n"
      "description: servo placed at -50+/-30j, -60, -343\n"
      "method: place\n"
      "poles: [[-50, 30], [-50, -30], -60, -343]\n"
      "observer_poles: [[-400, 0], [-450, 0], [-500, 0]]\n"
      "discretise: zoh\n");
}

TEST(MaglevDesignYaml, BadDesignFileNamesLineAndKey) {
  const fs::path dir = scratch_dir();
  std::ofstream(dir / "design.yaml") << "id: x\nmethod: place\npoles: [-1, -2]\n"
                                        "observer_poles: [-400, -450, -500]\ndiscretise: zoh\n";
  const fs::path rig_file = fs::path(MAGLEV_SOURCE_DIR) / "config/rigs/ball.yaml";
  const ToolRun run =
      run_tool("--rig " + rig_file.string() + " --design " + (dir / "design.yaml").string() +
               " --out " + (dir / "out.yaml").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("design.yaml:3: poles: need 4 poles"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out.yaml"));
}

}  // namespace
