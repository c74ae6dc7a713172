// maglev-layout as a subprocess: a seed is a run (same CSV byte for byte, whatever the thread
// count), the written rig loads with the layout, and bad input exits 2 with a clear message.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/flexible_plate_type.h"
#include "config/rig_config.h"
#include "tools/process/child_process.h"

namespace maglev::layout_tool {
namespace {

namespace fs = std::filesystem;

class MaglevLayout : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("maglev_layout_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  process::CommandResult run(std::vector<std::string> args) {
    args.insert(args.begin(), MAGLEV_LAYOUT_BIN);
    return process::run_command(args, MAGLEV_SOURCE_DIR, 120);
  }
  static std::string read(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  fs::path dir_;
};

// A small study (2 weightings x 2 gaps x 2 runs, 15 generations) on one thread and on two.
TEST_F(MaglevLayout, ASeedIsTheSameStudyOnAnyNumberOfThreads) {
  const std::vector<std::string> study{"study", "--weightings", "0.1",    "0.9", "--gaps-mm",
                                       "45",    "70",           "--runs", "2",   "--generations",
                                       "15",    "--quiet",      "--seed", "7"};
  auto one = study, two = study;
  one.insert(one.end(), {"--threads", "1", "--out", (dir_ / "one").string()});
  two.insert(two.end(), {"--threads", "2", "--out", (dir_ / "two").string()});
  const auto a = run(one);
  const auto b = run(two);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const std::string csv = read(dir_ / "one/runs.csv");
  EXPECT_EQ(csv, read(dir_ / "two/runs.csv"));
  EXPECT_EQ(read(dir_ / "one/history.csv"), read(dir_ / "two/history.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8);
  for (const char* svg : {"layouts.svg", "convergence.svg", "measures.svg"}) {
    EXPECT_NE(read(dir_ / "one" / svg).find("</svg>"), std::string::npos) << svg;
  }
  // A run of the study alone, by its weighting, gap and run number, is the same run.
  const auto alone = run({"optimise", "--wz", "0.9", "--gap", "0.07", "--run", "1", "--generations",
                          "15", "--seed", "7", "--quiet", "--out", (dir_ / "alone").string()});
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  std::istringstream rows(csv);
  std::string row, wanted;
  while (std::getline(rows, row)) {
    if (row.rfind("2,0.9,0.1,0.07,1,", 0) == 0) wanted = row;
  }
  ASSERT_FALSE(wanted.empty()) << csv;
  const std::string alone_csv = read(dir_ / "alone/runs.csv");
  EXPECT_NE(alone_csv.find(wanted.substr(1)), std::string::npos) << alone_csv << "\n" << wanted;
}

TEST_F(MaglevLayout, WriteRigPlacesTheBestLayoutAndTheRigLoads) {
  const fs::path rig = dir_ / "layout_rig.yaml";
  const auto r =
      run({"optimise", "--wz", "0.5", "--gap", "0.06", "--generations", "20", "--quiet", "--out",
           dir_.string(), "--write-rig", rig.string(), "--rig-name", "plate_layout"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const config::RigConfig loaded = config::load_rig(rig);
  EXPECT_EQ(loaded.name, "plate_layout");
  const auto& plate = loaded.plant_as<config::FlexiblePlatePlantParameters>("flexible_plate").plate;
  EXPECT_DOUBLE_EQ(plate.permanent_magnet_gap_m, 0.06);
  EXPECT_GT(plate.permanent_magnets.size(), 10u);
  EXPECT_DOUBLE_EQ(plate.unit_positions[0].x_m, 0.4);
  EXPECT_LE(loaded.yaml_text.size(), config::kMaxRigYamlLength);
  EXPECT_TRUE(fs::is_regular_file(loaded.guard.fallback_controller));
  // The magnets of the rig are those of the CSV's best layout, and the plant built from the rig
  // (Craig-Bampton model, its own statics) needs the unit forces the objective computed.
  const std::string csv = read(dir_ / "runs.csv");
  std::vector<std::string> fields;
  std::stringstream row(csv.substr(csv.find('\n') + 1));
  for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
  ASSERT_EQ(fields.size(), 20u) << csv;
  EXPECT_EQ(fields[12], std::to_string(plate.permanent_magnets.size()));
  std::vector<double> csv_forces;
  std::stringstream forces(fields[15]);
  for (std::string f; std::getline(forces, f, ';');) csv_forces.push_back(std::stod(f));
  ASSERT_EQ(csv_forces.size(), 5u);
  const core::flexible_plate::FlexiblePlatePlant plant(plate);
  const auto current = plant.equilibrium_current_a(plate.unit.operating_gap_m);
  const double x1 = plate.unit.operating_gap_m + plate.unit.gap_offset_m;
  for (int u = 0; u < 5; ++u) {
    const double force = plate.unit.force_constant_n_m2_per_a2() * std::pow(current[u] / x1, 2);
    EXPECT_NEAR(force, csv_forces[u], 1e-6 * csv_forces[u]) << "unit " << u + 1;
  }
}

TEST_F(MaglevLayout, BadInputIsAClearErrorAndExitTwo) {
  const auto zero = run({"optimise", "--wz", "0", "--wd", "0", "--generations", "1", "--quiet",
                         "--out", dir_.string()});
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  EXPECT_NE(zero.output.find("W_Z = W_D = 0"), std::string::npos) << zero.output;
  const auto margin = run({"optimise", "--edge-margin", "0.3", "--generations", "1", "--quiet",
                           "--out", dir_.string()});
  EXPECT_EQ(margin.exit_code, 2) << margin.output;
  EXPECT_NE(margin.output.find("layout constraints are impossible"), std::string::npos)
      << margin.output;
  const auto force = run({"optimise", "--min-unit-force", "2", "--generations", "1", "--quiet",
                          "--out", dir_.string()});
  EXPECT_EQ(force.exit_code, 2) << force.output;
  EXPECT_NE(force.output.find("the plate weighs"), std::string::npos) << force.output;
  // A rig whose units stand on one line: refused where the rig says so.
  std::string text = read(fs::path(MAGLEV_SOURCE_DIR) / "config/rigs/flexible_plate.yaml");
  const std::string units =
      "[[0.400, 0.300], [0.150, 0.120], [0.650, 0.120], [0.150, 0.480], [0.650, 0.480]]";
  text.replace(text.find(units), units.size(),
               "[[0.100, 0.300], [0.250, 0.300], [0.400, 0.300], [0.550, 0.300], [0.700, 0.300]]");
  const std::string fallback = "../controllers/flexible_plate_pid.yaml";
  text.replace(text.find(fallback), fallback.size(),
               std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/flexible_plate_pid.yaml");
  std::ofstream(dir_ / "collinear.yaml") << text;
  const auto collinear = run({"optimise", "--rig", (dir_ / "collinear.yaml").string(),
                              "--generations", "1", "--quiet", "--out", dir_.string()});
  EXPECT_EQ(collinear.exit_code, 2) << collinear.output;
  EXPECT_NE(collinear.output.find("unit_positions_m: the units are collinear"), std::string::npos)
      << collinear.output;
}

}  // namespace
}  // namespace maglev::layout_tool
