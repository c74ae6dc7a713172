// Issue 16, item 4: the layout maglev-layout writes is flown. The best W_Z = W_D = 0.5 layout of
// the study's 50 mm row goes into a rig (--write-rig); paper 003's experiment (0-20 Hz noise
// through unit No. 5, lockstep, real processes over DDS) runs on it and on the reference rig, each
// under the repo's PID (bias from its own rig's equilibrium) and under maglev-design's servo
// designed on its own rig. The displacement standard deviations must be finite, with no trip and
// nothing lost; the four are printed side by side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/common/test_domain.h"
#include "tools/process/child_process.h"

namespace maglev::experiment {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not found";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct Flight {
  int exit_code = -1;
  std::string output;
  nlohmann::json report;
  std::vector<double> std_um;  // per unit
};

class LayoutFlight : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("maglev_layout_flight_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  Flight fly(const fs::path& experiment, const std::string& name) {
    Flight f;
    const auto result = process::run_command(
        {MAGLEV_EXPERIMENT_BIN, "run", experiment.string(), "--out", (dir_ / name).string(),
         "--domain", std::to_string(test_support::process_test_domain())},
        MAGLEV_SOURCE_DIR, 240);
    f.exit_code = result.exit_code;
    f.output = result.output;
    std::ifstream in(dir_ / name / "report.json");
    if (in) f.report = nlohmann::json::parse(in);
    for (int unit = 1; unit <= 5; ++unit) {
      const std::string prefix = "unit " + std::to_string(unit) + " displacement std";
      double value = NAN;
      for (const auto& row : f.report["rows"]) {
        if (row["name"].get<std::string>().rfind(prefix, 0) == 0 && row["ours"].is_number()) {
          value = row["ours"].get<double>();
        }
      }
      f.std_um.push_back(value);
    }
    return f;
  }

  // Paper 003's experiment file with another rig, supervisor and controller (absolute paths, so
  // it can live in the test's directory), the same noise and window, but 8 s under the noise
  // before the window instead of 1 s: the plate's first modes (2.5 Hz) decay with a time constant
  // of about 4 s, so after 1 s the levitation's ring-down was still in the window and the
  // reference's deviations moved by ±30 % (servo: ±50 %) from run to run; after 8 s by < 1 %.
  fs::path experiment_for(const std::string& name, const fs::path& rig, const fs::path& supervisor,
                          const fs::path& controller) {
    const fs::path source(MAGLEV_SOURCE_DIR);
    std::string e = read(source / "experiments/003_flexible_plate_noise.yaml");
    e = replaced(e, "name: paper003_flexible_plate_noise", "name: paper003_noise_" + name);
    e = replaced(e, "rig: ../config/rigs/flexible_plate.yaml", "rig: " + rig.string());
    e = replaced(e, "supervisor: ../config/supervisor/flexible_plate.yaml",
                 "supervisor: " + supervisor.string());
    e = replaced(
        e, "scenario: scenarios/flexible_plate_noise.yaml",
        "scenario: " + (source / "experiments/scenarios/flexible_plate_noise.yaml").string());
    e = replaced(e, "  - ../config/controllers/flexible_plate_pid.yaml",
                 "  - " + controller.string());
    e = replaced(e, "{do: hold, for_s: 1.0, label: noise}", "{do: hold, for_s: 8.0, label: noise}");
    const fs::path file = dir_ / ("experiment_" + name + ".yaml");
    std::ofstream(file) << e;
    return file;
  }

  // maglev-design's example servo (the same poles on every unit's channel model) for a rig.
  fs::path servo_for(const std::string& name, const fs::path& rig) {
    const fs::path out = dir_ / (name + "_servo.yaml");
    const auto design = process::run_command(
        {MAGLEV_DESIGN_BIN, "--rig", rig.string(), "--design",
         std::string(MAGLEV_SOURCE_DIR) + "/tools/design/flexible_plate_place_design.yaml", "--out",
         out.string()},
        MAGLEV_SOURCE_DIR, 120);
    EXPECT_EQ(design.exit_code, 0) << design.output;
    return out;
  }

  fs::path dir_;
};

TEST_F(LayoutFlight, TheOptimisedLayoutLevitatesUnderPaper003sNoise) {
  const fs::path source(MAGLEV_SOURCE_DIR);
  const fs::path reference_rig = source / "config/rigs/flexible_plate.yaml";
  const fs::path supervisor = source / "config/supervisor/flexible_plate.yaml";
  // The layout: the study's row for W_Z = 0.5 at its best gap (50 mm, tools/layout/README.md),
  // its ten runs, the best written as a rig of the same name, so the shipped supervisor guards it.
  const fs::path rig = dir_ / "flexible_plate_layout.yaml";
  const auto layout = process::run_command(
      {MAGLEV_LAYOUT_BIN, "study", "--weightings", "0.5", "--gaps-mm", "50", "--runs", "10",
       "--seed", "1", "--quiet", "--out", (dir_ / "layout").string(), "--write-rig", rig.string()},
      MAGLEV_SOURCE_DIR, 120);
  ASSERT_EQ(layout.exit_code, 0) << layout.output;

  // Controllers for each layout: the repo's PID with its bias from the rig's own equilibrium (the
  // magnets carry much of the plate: lower currents, lower current gain, same PID gains), and a
  // servo designed on the rig's own channel models with the same poles.
  const fs::path reference_pid = source / "config/controllers/flexible_plate_pid.yaml";
  const fs::path pid = dir_ / "flexible_plate_pid.yaml";
  std::ofstream(pid) << replaced(read(reference_pid), "rig: ../rigs/flexible_plate.yaml",
                                 "rig: " + rig.string());
  const fs::path servo_supervisor = dir_ / "supervisor_servo.yaml";
  std::ofstream(servo_supervisor) << replaced(read(supervisor),
                                              "default_controller: flexible_plate_pid",
                                              "default_controller: flexible_plate_servo");
  const fs::path reference_servo = servo_for("reference", reference_rig);
  const fs::path optimised_servo = servo_for("optimised", rig);

  const Flight reference =
      fly(experiment_for("reference_pid", reference_rig, supervisor, reference_pid), "reference");
  const Flight optimised = fly(experiment_for("optimised_pid", rig, supervisor, pid), "optimised");
  const Flight reference_s =
      fly(experiment_for("reference_servo", reference_rig, servo_supervisor, reference_servo),
          "reference_servo");
  const Flight optimised_s = fly(
      experiment_for("optimised_servo", rig, servo_supervisor, optimised_servo), "optimised_servo");
  for (const Flight* f : {&reference, &optimised, &reference_s, &optimised_s}) {
    ASSERT_EQ(f->exit_code, 0) << f->output;
    EXPECT_EQ(f->report["missing_samples"], 0);
    EXPECT_TRUE(f->report["trips"].empty()) << f->output;
  }
  std::printf(
      "displacement std under 0-20 Hz noise from unit No. 5 [um]; optimised = W_Z = 0.5, 50 mm\n"
      "unit   PID: reference  optimised  ratio   servo: reference  optimised  ratio\n");
  for (int u = 0; u < 5; ++u) {
    for (const Flight* f : {&reference, &optimised, &reference_s, &optimised_s}) {
      EXPECT_TRUE(std::isfinite(f->std_um[u])) << f->output;
      EXPECT_GT(f->std_um[u], 0.0);
    }
    std::printf("%4d %16.3f %10.3f %6.3f %18.3f %10.3f %6.3f\n", u + 1, reference.std_um[u],
                optimised.std_um[u], optimised.std_um[u] / reference.std_um[u],
                reference_s.std_um[u], optimised_s.std_um[u],
                optimised_s.std_um[u] / reference_s.std_um[u]);
  }
}

}  // namespace
}  // namespace maglev::experiment
