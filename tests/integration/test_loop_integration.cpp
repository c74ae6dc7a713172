// The walking skeleton end to end: separate processes over real Fast DDS in lockstep
// mode (deterministic on a loaded machine). Levitation and hold, an exact live switch, and a
// recording with every plant seq. The faults (kills, stops, restarts) are in
// test_fault_matrix.cpp.
#include <cmath>
#include <fstream>
#include <iterator>
#include <regex>

#include "loop_fixture.h"
#include "tools/review/recording.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;

const std::uint32_t kServo = transport::controller_key("servo");
const std::uint32_t kPd = transport::controller_key("pd");

class Loop : public LoopTest {
 protected:
  /// Everything up and levitating, then a live switch servo -> pd: every tick from levitation
  /// to 5000 after the switch present, none held, the servo active before the announced tick
  /// and pd from it, no bump, the ball at 1.6 mm; then a landing and a complete recording.
  void levitate_switch_to_pd_and_land() {
    start_all();
    const std::uint64_t lev = levitate();
    ASSERT_TRUE(wait_for_seq(lev + 5000));
    const CommandResult r = ctl({"activate", "pd"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::uint64_t first_pd = 0;
    ASSERT_TRUE(wait_until(
        [&] {
          for (const auto& t : observer_->ticks()) {
            if (t.active_key == kPd) {
              first_pd = t.seq;
              return true;
            }
          }
          return false;
        },
        20));
    ASSERT_TRUE(wait_for_seq(first_pd + 5000));
    const auto ticks = observer_->ticks();
    for (std::uint64_t k = lev + 100; k <= first_pd + 5000; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "skipped tick " << k;
      ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
      ASSERT_EQ(t->active_key, k < first_pd ? kServo : kPd) << "tick " << k;
    }
    EXPECT_LT(std::abs(find(ticks, first_pd)->voltage_v - find(ticks, first_pd - 1)->voltage_v),
              0.01 * 60.0)
        << "bump at the switch";
    EXPECT_LT(std::abs(find(ticks, first_pd + 5000)->gap_m - 1.6e-3), 0.01 * 1.6e-3);
    EXPECT_TRUE(processes_.at("plant_server")->running());
    land_on_request();
    stop_and_expect_complete_recording();
  }
};

TEST_F(Loop, LevitatesHoldsSwitchesExactlyAndRecordsEverySample) {
  start_all();
  const std::uint64_t lev = levitate();
  // 1.4 mm ramp at 4 mm/s, then settle: 1.5 s; then hold for 2 s of plant time.
  const std::uint64_t hold_from = lev + 15000, hold_to = hold_from + 20000;
  ASSERT_TRUE(wait_for_seq(hold_to));
  {
    const auto ticks = observer_->ticks();
    double worst = 0.0;
    for (std::uint64_t k = hold_from; k <= hold_to; ++k) {
      const auto* t = find(ticks, k);
      ASSERT_NE(t, nullptr) << "tick " << k << " missing from plant/trace";
      ASSERT_EQ(t->plant_mode, wire::PLANT_MODE_LEVITATE);
      ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
      worst = std::max(worst, std::abs(t->gap_m - t->reference_m) / t->reference_m);
    }
    EXPECT_LT(worst, 0.01) << "gap error over 2 s of levitation";
    EXPECT_NEAR(find(ticks, hold_to)->reference_m, 1.6e-3, 1e-9);
  }

  // Live switch servo -> pd at the seq the supervisor announces.
  const CommandResult r = ctl({"activate", "pd"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::uint64_t announced = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& e : observer_->events()) {
          std::smatch m;
          const std::string text = e.text().to_string();
          if (e.kind() == wire::EVENT_SWITCH &&
              std::regex_search(text, m, std::regex("seq[ =]*([0-9]+)"))) {
            announced = std::stoull(m[1]);
            return true;
          }
        }
        return false;
      },
      10));
  ASSERT_TRUE(wait_for_seq(announced + 5000));
  const auto ticks = observer_->ticks();
  std::uint64_t first_pd = 0;
  for (const auto& t : ticks) {
    if (t.active_key == kPd) {
      first_pd = t.seq;
      break;
    }
  }
  EXPECT_EQ(first_pd, announced) << "the plant switched at a different tick than announced";
  const auto* before = find(ticks, announced - 1);
  const auto* at = find(ticks, announced);
  ASSERT_NE(before, nullptr);
  ASSERT_NE(at, nullptr);
  EXPECT_EQ(before->active_key, kServo);
  for (std::uint64_t k = announced - 100; k <= announced + 5000; ++k) {
    const auto* t = find(ticks, k);
    ASSERT_NE(t, nullptr) << "skipped tick " << k;
    ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
  }
  EXPECT_LT(std::abs(at->voltage_v - before->voltage_v), 0.01 * 60.0) << "bump at the switch";
  EXPECT_LT(std::abs(find(ticks, announced + 5000)->gap_m - 1.6e-3), 0.01 * 1.6e-3);

  land_on_request();
  const auto path = stop_and_expect_complete_recording();
  ASSERT_FALSE(path.empty());
  EXPECT_TRUE(review::load_recording(path.string()).info.has_value());

  // The layout shipped for the ball is the one maglev-review makes for this recording (servo
  // and PD on the ball), and every path of it plots something in Foxglove's own readers.
  const auto layout = work_dir_ / "layout.json";
  const CommandResult made =
      run_command({binary("maglev-review"), "layout", path.string(), "-o", layout.string()},
                  work_dir_.string(), 60);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  std::ifstream shipped(source_file("tools/review/foxglove/ball.json")), generated(layout);
  const std::string shipped_text((std::istreambuf_iterator<char>(shipped)), {});
  const std::string generated_text((std::istreambuf_iterator<char>(generated)), {});
  EXPECT_EQ(shipped_text, generated_text)
      << "tools/review/foxglove/ball.json differs from `maglev-review layout` of a ball run";
  expect_foxglove_decodes(path, layout);
}

// plant_server --sample-writer thread: the loop hands each sample to a writer thread of its own
// (the isolation option of plant_server/plant_node.h). Same levitation, no tick lost, a complete
// recording.
TEST_F(Loop, WithItsOwnSampleWriterThreadThePlantLevitatesAndRecordsEverySeq) {
  plant_extra_args_ = {"--sample-writer", "thread"};
  start_all();
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 8000));
  const auto ticks = observer_->ticks();
  for (std::uint64_t k = lev + 100; k <= lev + 8000; ++k) {
    const auto* t = find(ticks, k);
    ASSERT_NE(t, nullptr) << "skipped tick " << k;
    ASSERT_FALSE(t->flags & wire::SAMPLE_FLAG_HOLDING) << "deadline miss at " << k;
  }
  EXPECT_LT(std::abs(find(ticks, lev + 8000)->gap_m - 1.6e-3), 0.01 * 1.6e-3);
  land_on_request();
  stop_and_expect_complete_recording();
  EXPECT_EQ(processes_.at("plant_server")->log().find("writer thread did not end"),
            std::string::npos);
}

// A plant without a loop channel (`--loop-channel off`: every sample and answer over Fast DDS,
// as between hosts), which no test ran before: both controllers answer over DDS; levitation, an
// exact switch, no tick lost, the plant still running at the end. Its default peer isolation
// keeps the command reader off data sharing, with which the plant crashed inside Fast DDS 2.9
// (DataSharingListener::process_new_data) in 2 of 3 realtime runs of 15 s; this lockstep run
// did not crash with data sharing either (4 of 4), so the realtime leg of `make bench-security`
// (`none`, DDS only) is what would show that crash again.
TEST_F(Loop, APlantWithoutALoopChannelLevitatesAndSwitchesOverDdsAlone) {
  plant_extra_args_ = {"--loop-channel", "off"};
  controller_extra_args_ = {{"servo", {"--loop-channel", "dds"}},
                            {"pd", {"--loop-channel", "dds"}}};
  levitate_switch_to_pd_and_land();
  ASSERT_FALSE(HasFatalFailure());
  for (const char* id : {"servo", "pd"}) {
    EXPECT_EQ(processes_.at(id)->log().find("loop channel: answering"), std::string::npos)
        << id << " answered through a loop channel the plant was not to have";
  }
}

// The two ways a sample reaches a controller, in one run: "servo" through the plant's loop
// channel (shared memory of this host), "pd" over DDS only (as a controller on another host or
// in another language would). Both answer every tick, and a live switch between them is exact.
TEST_F(Loop, AControllerOnTheLoopChannelAndOneOverDdsSwitchExactly) {
  controller_extra_args_ = {{"servo", {"--loop-channel", "shm"}},
                            {"pd", {"--loop-channel", "dds"}}};
  levitate_switch_to_pd_and_land();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_NE(processes_.at("servo")->log().find("loop channel: answering plant_server"),
            std::string::npos)
      << "servo did not use the loop channel";
  EXPECT_EQ(processes_.at("pd")->log().find("loop channel"), std::string::npos)
      << "pd was to use DDS only";
}

}  // namespace
}  // namespace maglev::testing
