// maglev-review compare and list, and what the review tool says of bad input: runs built in
// memory with a known step response (first order, time constant tau: 2 % settling at
// tau * ln 50, no overshoot), files written with the MCAP writer.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tools/review/compare.h"
#include "tools/review/recording.h"
#include "tools/review/recording_index.h"
#include "tools/review/recover.h"
#include "transport/mcap/mcap_writer.h"

namespace maglev::review {
namespace {

namespace wire = transport::wire;
namespace fs = std::filesystem;

constexpr double kTs = 1e-4;
constexpr double kFrom = 1.6e-3, kTo = 2.1e-3;

/// 1 s of levitation at 10 kHz starting at plant time `t_start_s`, a reference step of
/// +0.5 mm at `step_at_s` after the start, the gap following with time constant `tau_s`.
Recording run(const std::string& name, double tau_s, double t_start_s = 0.0, double step_at_s = 0.2,
              const std::string& rig = "ball") {
  Recording r;
  r.path = name;
  wire::PlantInfo info;
  info.rig(rig);
  info.mode("lockstep");
  r.info = info;
  r.controller_ids[7] = "pd";
  PlantSeries& p = r.plant;
  p.channel_count = 1;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * kTs;
    const bool stepped = t >= step_at_s - 1e-12;
    const double reference = stepped ? kTo : kFrom;
    const double gap = stepped ? kTo + (kFrom - kTo) * std::exp(-(t - step_at_s) / tau_s) : kFrom;
    p.seq.push_back(static_cast<std::uint64_t>(k) + 1000);
    p.t_s.push_back(t_start_s + t);
    p.gap_m.push_back(gap);
    p.reference_m.push_back(reference);
    p.coil_current_a.push_back(1.0 + 200.0 * (reference - gap));
    p.applied_voltage_v.push_back(12.0 + 4000.0 * (reference - gap));
    p.active_key.push_back(7);
    p.plant_mode.push_back(wire::PLANT_MODE_LEVITATE);
    p.flags.push_back(0);
  }
  r.metadata["software"] = {{"name", "maglev-hil supervisor"}, {"version", "v1"}};
  return r;
}

const SignalComparison& signal(const RunComparison& rc, const std::string& name) {
  for (const auto& s : rc.signals) {
    if (s.name == name) return s;
  }
  throw std::runtime_error("no signal " + name);
}
const MetricComparison& metric(const RunComparison& rc, const std::string& name) {
  for (const auto& m : rc.metrics) {
    if (m.name == name) return m;
  }
  throw std::runtime_error("no metric " + name);
}

TEST(Compare, TheSameResponseAtAnotherTimeAgreesOnceAlignedOnTheStep) {
  // The second run starts 3.7 s later and steps 0.1 s later after its start.
  const std::vector<Recording> runs{run("a", 0.02), run("b", 0.02, 3.7, 0.3)};
  const Comparison c = compare_runs(runs, {});
  ASSERT_EQ(c.against_baseline.size(), 1u);
  const RunComparison& rc = c.against_baseline.front();
  EXPECT_TRUE(c.agree) << format_comparison_text(c);
  EXPECT_NEAR(rc.window_start_s, 0.0, 1e-9);
  EXPECT_NEAR(rc.window_end_s, 0.7 - kTs, 1e-6);  // b has 0.7 s after its step, a 0.8 s
  EXPECT_LT(signal(rc, "gap_m_0").max_abs_diff, 1e-12);
  EXPECT_GT(signal(rc, "gap_m_0").points, 6900u);
  // The step figures are those of a first-order lag: settling tau * ln 50, no overshoot.
  EXPECT_NEAR(c.runs[0].settling_time_s, 0.02 * std::log(50.0), 2 * kTs);
  EXPECT_NEAR(c.runs[0].overshoot_fraction, 0.0, 1e-12);
  EXPECT_NEAR(c.runs[0].rise_time_s, 0.02 * std::log(9.0), 2 * kTs);
  EXPECT_TRUE(rc.metadata.empty());
}

TEST(Compare, ASlowerResponseFailsNamingTheSignalAndTheMetric) {
  std::vector<Recording> runs{run("a", 0.02), run("b", 0.03)};
  runs[1].metadata["software"]["version"] = "v2";
  const Comparison c = compare_runs(runs, {});
  EXPECT_FALSE(c.agree);
  const RunComparison& rc = c.against_baseline.front();
  const SignalComparison& gap = signal(rc, "gap_m_0");
  EXPECT_FALSE(gap.pass);
  // max over t of 0.5 mm (e^-t/0.03 - e^-t/0.02): at t = 0.06 ln 1.5, 0.5 mm * 4/27.
  EXPECT_NEAR(gap.max_abs_diff, 0.5e-3 * 4.0 / 27.0, 1e-7);
  EXPECT_NEAR(gap.worst_at_s, 0.06 * std::log(1.5), 2 * kTs);
  EXPECT_TRUE(signal(rc, "reference_m_0").pass);
  EXPECT_FALSE(metric(rc, "settling_time_s").pass);
  EXPECT_NEAR(metric(rc, "settling_time_s").b, 0.03 * std::log(50.0), 2 * kTs);
  EXPECT_TRUE(metric(rc, "overshoot_fraction").pass);
  ASSERT_EQ(rc.metadata.size(), 1u);
  EXPECT_EQ(rc.metadata[0].record + "." + rc.metadata[0].key, "software.version");
  const std::string text = format_comparison_text(c);
  EXPECT_NE(text.find("FAIL gap_m_0"), std::string::npos) << text;
  EXPECT_NE(text.find("FAIL settling_time_s"), std::string::npos) << text;
  EXPECT_NE(text.find("runs DIFFER"), std::string::npos) << text;
  // A wide enough tolerance lets the trace pass; the metric still fails.
  CompareOptions loose;
  parse_tolerance("gap=1e-4", loose.tolerances);
  parse_tolerance("current=1", loose.tolerances);
  parse_tolerance("voltage=1", loose.tolerances);
  const Comparison c2 = compare_runs(runs, loose);
  EXPECT_TRUE(signal(c2.against_baseline[0], "gap_m_0").pass);
  EXPECT_FALSE(c2.agree);
}

TEST(Compare, AnOffsetShiftsTheRunAndAWindowBoundsTheComparison) {
  // b steps 1 ms late; with --offset 0.001 ... the same as aligning it by hand.
  const std::vector<Recording> runs{run("a", 0.02), run("b", 0.02)};
  CompareOptions shifted;
  shifted.offsets_s = {0.001};
  const Comparison c = compare_runs(runs, shifted);
  EXPECT_FALSE(signal(c.against_baseline[0], "gap_m_0").pass);
  CompareOptions window;
  window.window_s = 0.1;
  window.pre_s = 0.05;
  const Comparison w = compare_runs(runs, window);
  EXPECT_NEAR(w.against_baseline[0].window_start_s, -0.05, 1e-9);
  EXPECT_NEAR(w.against_baseline[0].window_end_s, 0.1, 1e-9);
  EXPECT_NEAR(static_cast<double>(signal(w.against_baseline[0], "gap_m_0").points), 1501, 1);
}

TEST(Compare, RunsThatCannotBeComparedAreRefusedInOneLine) {
  EXPECT_THROW(compare_runs({run("a", 0.02)}, {}), NotARecording);
  try {
    compare_runs({run("a", 0.02), run("plate.mcap", 0.02, 0, 0.2, "plate")}, {});
    FAIL() << "different rigs compared";
  } catch (const NotARecording& e) {
    EXPECT_NE(std::string(e.what()).find("different rigs"), std::string::npos) << e.what();
  }
  CompareOptions on_switch;
  on_switch.align = AlignOn::kSwitch;
  try {
    compare_runs({run("a", 0.02), run("b", 0.02)}, on_switch);
    FAIL() << "aligned on a switch that is not there";
  } catch (const NotARecording& e) {
    EXPECT_NE(std::string(e.what()).find("a: has no controller switch to align on"),
              std::string::npos)
        << e.what();
  }
  std::map<std::string, Tolerance> t = default_tolerances();
  EXPECT_THROW(parse_tolerance("gap", t), std::invalid_argument);
  EXPECT_THROW(parse_tolerance("speed=1", t), std::invalid_argument);
  EXPECT_THROW(parse_tolerance("gap=-1", t), std::invalid_argument);
  EXPECT_THROW(parse_tolerance("gap=1x", t), std::invalid_argument);
  parse_tolerance("voltage=0.05,0.01", t);
  EXPECT_EQ(t.at("applied_voltage_v").abs, 0.05);
  EXPECT_EQ(t.at("applied_voltage_v").rel, 0.01);
  EXPECT_THROW(parse_align("middle"), std::invalid_argument);
  EXPECT_EQ(parse_align("levitate"), AlignOn::kLevitate);
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("maglev-badinput-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  static std::string error_of(const std::string& file) {
    try {
      load_recording(file);
    } catch (const NotARecording& e) {
      return e.what();
    }
    return "(no NotARecording)";
  }
  fs::path dir_;
};

TEST_F(BadInput, EmptyNotMcapForeignAndMissingFilesAreNamedAndNothingIsWritten) {
  std::ofstream(path("empty.mcap")).close();
  std::ofstream(path("text.mcap")) << "not a recording\n";
  {
    mcap::Writer w;
    w.open(path("foreign.mcap"), "ros2");
    const auto s = w.add_schema("sensor_msgs/Image", "ros2msg", "uint8[] data");
    const auto ch = w.add_channel("camera/image", "cdr", s, {});
    w.write_message(ch, 1, 10, 10, std::vector<std::uint8_t>{1, 2, 3});
    w.close();
  }
  EXPECT_EQ(error_of(path("empty.mcap")), path("empty.mcap") + ": an empty file");
  EXPECT_NE(error_of(path("text.mcap")).find("not an MCAP file"), std::string::npos);
  EXPECT_NE(error_of(path("foreign.mcap")).find("not a maglev-hil recording"), std::string::npos)
      << error_of(path("foreign.mcap"));
  EXPECT_EQ(error_of(path("absent.mcap")), path("absent.mcap") + ": no such file");
  for (const auto* s : {"empty.mcap", "text.mcap", "foreign.mcap", "absent.mcap"}) {
    EXPECT_EQ(error_of(path(s)).find('\n'), std::string::npos) << "more than one line";
  }
  EXPECT_THROW(recover_recording(path("text.mcap"), path("out.mcap")), NotARecording);
  EXPECT_THROW(recover_recording(path("empty.mcap"), path("out.mcap")), NotARecording);
  EXPECT_FALSE(fs::exists(path("out.mcap")));
  EXPECT_FALSE(fs::exists(path("out.mcap.partial")));

  // list keeps a row for each, with its error, and goes on.
  const auto entries = index_directory(dir_);
  ASSERT_EQ(entries.size(), 3u);
  for (const auto& e : entries) EXPECT_FALSE(e.error.empty()) << e.file;
  EXPECT_EQ(entries[0].file, "empty.mcap");
  const std::string json = format_index_json(entries);
  EXPECT_NE(json.find("\"error\""), std::string::npos) << json;
  EXPECT_THROW(index_directory(dir_ / "empty.mcap"), std::runtime_error);
}

}  // namespace
}  // namespace maglev::review
