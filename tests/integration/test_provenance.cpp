// Provenance without DDS Security (issue "authority", part 1): a participant that was never part
// of the rig, on the same domain and partition with the project's own profiles and IDL, tries to
// drive the levitating ball the two ways that worked before: a SupervisorDirective with a larger
// directive_seq that turns the coils off, and an answer to every plant/sample under the live
// servo's key. The plant must refuse both, count them in LoopStats naming the forger, and the
// supervisor must report them; the ball flies on as if nothing happened.
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "loop_fixture.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/topics.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;
namespace topics = transport::topics;
using transport::QosRole;

const std::uint32_t kServo = transport::controller_key("servo");
constexpr std::uint64_t kSettleTicks = 5000;
constexpr std::uint64_t kForgeTicks = 10000;  // 1 s of plant time under forged traffic
constexpr double kFlyingToleranceM = 0.05 * 1.6e-3;
// The forger's voltage: what no levitating controller outputs, and what drops the ball.
constexpr double kForgedVoltageV = 0.0;

class Provenance : public LoopTest {
 protected:
  void TearDown() override {
    stats_.reset();
    LoopTest::TearDown();
  }
  wire::LoopStats latest_stats() const { return stats_->latest(); }
  std::unique_ptr<LoopStatsWatch> stats_;
};

TEST_F(Provenance, AForgerOnTheDomainCanNeitherDirectThePlantNorAnswerUnderALiveKey) {
  stats_ = std::make_unique<LoopStatsWatch>(*participant_);
  ASSERT_GT(levitate_and_settle(kSettleTicks), 0u) << logs();
  ASSERT_FALSE(HasFatalFailure());

  transport::ParticipantConfig pc;
  pc.domain_id = domain_;
  pc.name = "forger";
  pc.rig = rig_;
  transport::Participant forger(pc);
  transport::Writer<wire::SupervisorDirectivePubSubType> directive_writer(
      forger, topics::kSupervisorDirective, QosRole::kLatched);
  transport::Writer<wire::VoltageCommandPubSubType> command_writer(
      forger, topics::kControllerCommand, QosRole::kCommand);
  ASSERT_TRUE(directive_writer.wait_for_readers(1, std::chrono::seconds(10)));
  ASSERT_TRUE(command_writer.wait_for_readers(1, std::chrono::seconds(10)));
  // Answers every sample, as the servo does, with the coils off.
  std::atomic<std::uint64_t> forged{0};
  const auto answers = answer_every_sample(forger, command_writer, kServo, kForgedVoltageV, forged);
  const std::uint64_t forge_start = observer_->last_seq();
  wire::SupervisorDirective off;
  off.directive_seq(std::numeric_limits<std::uint64_t>::max() / 2);
  off.plant_mode(wire::PLANT_MODE_OFF);
  ASSERT_TRUE(directive_writer.write(off));
  ASSERT_TRUE(wait_for_seq(forge_start + kForgeTicks)) << logs();
  EXPECT_GT(forged.load(), 1000u) << "the forger answered too few samples to mean anything";

  // The ball flew on under the servo: never off, never the forged voltage, within tolerance.
  std::uint64_t checked = 0;
  for (const auto& t : observer_->ticks()) {
    if (t.seq < forge_start || t.seq > forge_start + kForgeTicks) continue;
    ++checked;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << t.seq;
    ASSERT_EQ(t.active_key, kServo) << "tick " << t.seq;
    ASSERT_NE(t.voltage_v, kForgedVoltageV) << "the forged command was applied at tick " << t.seq;
    ASSERT_LT(t.worst_error_m, kFlyingToleranceM) << "tick " << t.seq;
  }
  EXPECT_GT(checked, kForgeTicks * 9 / 10);
  EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING) << describe_trips();
  EXPECT_TRUE(observer_->state().latched_trips().empty()) << describe_trips();

  // Counted by the plant, naming the forger; reported by the supervisor.
  ASSERT_TRUE(wait_until(
      [&] {
        const auto s = latest_stats();
        return s.commands_refused_not_owner() > 1000 && s.directives_refused() >= 1;
      },
      10))
      << "commands refused " << latest_stats().commands_refused_not_owner()
      << ", directives refused " << latest_stats().directives_refused();
  EXPECT_EQ(latest_stats().claims_refused(), 0u);
  EXPECT_EQ(stats_->last_refused_origin(), transport::origin_text(forger.origin()));
  for (const char* subject : {"servo", "supervisor"}) {
    std::string text;
    EXPECT_TRUE(wait_until(
        [&] {
          for (const auto& e : observer_->events()) {
            if (e.kind() == wire::EVENT_REFUSED_BY_PLANT && e.subject() == subject) {
              text = e.text().to_string();
              return true;
            }
          }
          return false;
        },
        10))
        << "no refusal event about " << subject;
    std::cout << "event: " << text << "\n";
    EXPECT_NE(text.find("'forger' " + transport::origin_text(forger.origin())), std::string::npos)
        << text;
  }

  // The rig is still the operator's: it lands on request.
  const CommandResult r = ctl({"land"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(wait_for_landing_after(observer_->last_seq(), 30)) << describe_trips();
}

// A second supervisor started by mistake on the rig's domain and partition: the plant stays with
// the one it bound to (the second's directives, seeded from a later wall clock, would have won
// before), and the second learns from LoopStats that it is refused and says so.
TEST_F(Provenance, ASecondSupervisorIsRefusedAndSaysSoWhileTheFirstKeepsTheRig) {
  stats_ = std::make_unique<LoopStatsWatch>(*participant_);
  ASSERT_GT(levitate_and_settle(kSettleTicks), 0u) << logs();
  ASSERT_FALSE(HasFatalFailure());
  const std::filesystem::path second_dir = work_dir_ / "second";
  std::filesystem::create_directories(second_dir);
  Process second("second supervisor",
                 {binary("supervisor"), "run", "--config", supervisor_config_path(),
                  "--recordings-dir", second_dir.string()},
                 work_dir_.string(), (work_dir_ / "second-supervisor.log").string());
  const std::uint64_t from = observer_->last_seq();
  ASSERT_TRUE(wait_until([&] { return latest_stats().directives_refused() >= 1; }, 20))
      << "the plant never refused the second supervisor";
  ASSERT_TRUE(wait_for_seq(from + kForgeTicks)) << logs();
  std::string said;
  EXPECT_TRUE(wait_until(
      [&] {
        for (const auto& e : observer_->events()) {
          if (e.kind() == wire::EVENT_REFUSED_BY_PLANT &&
              e.text().to_string().find("THIS supervisor is refused") != std::string::npos) {
            said = e.text().to_string();
            return true;
          }
        }
        return false;
      },
      20))
      << "the second supervisor never said it is refused";
  std::cout << "second supervisor: " << said << "\n";
  for (const auto& t : observer_->ticks()) {
    if (t.seq < from || t.seq > from + kForgeTicks) continue;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << t.seq;
    ASSERT_LT(t.worst_error_m, kFlyingToleranceM) << "tick " << t.seq;
  }
  second.signal(SIGINT);
  EXPECT_GE(second.wait(20), 0) << second.log();
  // The first supervisor still has the rig.
  const CommandResult r = ctl({"land"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(wait_for_landing_after(observer_->last_seq(), 30)) << describe_trips();
}

// A participant that captured every directive of the rig's supervisor replays them: first while
// the supervisor lives (refused for who sends them), then after the supervisor was killed and the
// plant's guard landed the ball. By then the binding may pass to the next supervisor; the replay
// must not be it: the captured LEVITATE would lift the ball again with nobody in charge.
TEST_F(Provenance, ReplayedDirectivesAreNeverTakenNotEvenOnceTheSupervisorIsGone) {
  stats_ = std::make_unique<LoopStatsWatch>(*participant_);
  transport::ParticipantConfig pc;
  pc.domain_id = domain_;
  pc.name = "replayer";
  pc.rig = rig_;
  transport::Participant replayer(pc);
  std::mutex captured_mutex;
  std::vector<wire::SupervisorDirective> captured;
  transport::Reader<wire::SupervisorDirectivePubSubType> capture(
      replayer, topics::kSupervisorDirective, QosRole::kLatched,
      [&](const wire::SupervisorDirective& d, const auto&) {
        std::lock_guard lock(captured_mutex);
        captured.push_back(d);
      });
  transport::Writer<wire::SupervisorDirectivePubSubType> directive_writer(
      replayer, topics::kSupervisorDirective, QosRole::kLatched);
  ASSERT_GT(levitate_and_settle(kSettleTicks), 0u) << logs();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(directive_writer.wait_for_readers(1, std::chrono::seconds(10)));
  std::vector<wire::SupervisorDirective> replay;
  {
    std::lock_guard lock(captured_mutex);
    replay = captured;
  }
  ASSERT_GE(replay.size(), 2u) << "captured too few directives to replay";
  ASSERT_EQ(replay.back().plant_mode(), wire::PLANT_MODE_LEVITATE);
  auto replay_all = [&] {
    // One at a time: the latched writer keeps the last sample only.
    for (const auto& d : replay) {
      ASSERT_TRUE(directive_writer.write(d));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  };

  // 1. The supervisor is alive: every replayed directive is refused for its sender.
  const std::uint64_t alive_from = observer_->last_seq();
  replay_all();
  ASSERT_TRUE(wait_until([&] { return latest_stats().directives_refused() >= replay.size(); }, 10))
      << "directives refused " << latest_stats().directives_refused() << " of " << replay.size();
  EXPECT_EQ(stats_->last_refused_origin(), transport::origin_text(replayer.origin()));
  for (const auto& t : observer_->ticks()) {
    if (t.seq < alive_from) continue;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << t.seq;
    ASSERT_LT(t.worst_error_m, kFlyingToleranceM) << "tick " << t.seq;
  }

  // 2. The supervisor is killed; the plant's guard lands the ball. Replayed now, the captured
  // directives are older than (or the same as) the last one the plant took: none is taken.
  const std::uint64_t killed_at = observer_->last_seq();
  processes_.at("supervisor")->signal(SIGKILL);
  ASSERT_GE(processes_.at("supervisor")->wait(10), 0) << "the supervisor did not die";
  ASSERT_TRUE(wait_for_landing_after(killed_at, 60)) << "the guard never landed the ball";
  const std::uint64_t refused_before = latest_stats().directives_refused();
  const std::uint64_t landed_from = observer_->last_seq();
  replay_all();
  ASSERT_TRUE(wait_for_seq(landed_from + kSettleTicks)) << logs();
  ASSERT_TRUE(wait_until(
      [&] { return latest_stats().directives_refused() >= refused_before + replay.size() - 1; },
      10))
      << "directives refused " << latest_stats().directives_refused() - refused_before << " of the "
      << replay.size() - 1 << " older than the last one taken";
  std::uint64_t checked = 0;
  for (const auto& t : observer_->ticks()) {
    if (t.seq < landed_from) continue;
    ++checked;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_OFF)
        << "a replayed directive moved the plant at tick " << t.seq;
    ASSERT_EQ(t.voltage_v, 0.0) << "tick " << t.seq;
  }
  EXPECT_GT(checked, kSettleTicks * 9 / 10);
  std::cout << "replayed " << replay.size() << " directives twice; refused "
            << latest_stats().directives_refused() << "\n";
}

}  // namespace
}  // namespace maglev::testing
