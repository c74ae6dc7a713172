// The controller_node process over real Fast DDS (shared memory): it answers every sample with
// the right command, reports status, traces every command, and on SIGINT flushes the trace and
// exits 0. The test plays the plant in lockstep (next sample only after the answer), so it is
// deterministic on a loaded machine.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "tests/common/test_domain.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/topics.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {
namespace {

using namespace std::chrono_literals;
namespace tp = transport;
namespace wire = ::maglev::msg;

int test_domain() { return test_support::process_test_domain(); }

pid_t spawn_node(const std::string& config, const std::string& rig) {
  const std::string domain = std::to_string(test_domain());  // before fork: it uses getpid()
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(CONTROLLER_NODE_BINARY, CONTROLLER_NODE_BINARY, "--config", config.c_str(), "--domain",
            domain.c_str(), "--rig", rig.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(10ms);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Kills the node if a failed assertion leaves the test early.
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

TEST(ControllerNodeProcess, AnswersEverySampleTracesAndStopsCleanly) {
  const std::string rig = "cn_test_" + std::to_string(::getpid());
  tp::ParticipantConfig pc;
  pc.domain_id = test_domain();
  pc.rig = rig;
  pc.name = "fake_plant";
  tp::Participant participant(pc);

  std::atomic<std::uint64_t> last_answered{0};
  std::atomic<int> answers{0};
  std::atomic<bool> all_active{true};
  std::atomic<bool> all_finite{true};
  std::atomic<std::uint64_t> traced{0};
  std::atomic<std::uint64_t> trace_dropped{0};
  std::atomic<bool> status_seen{false};
  std::mutex status_mutex;
  wire::ControllerStatus last_status;

  tp::Reader<wire::VoltageCommandPubSubType> commands(
      participant, tp::topics::kControllerCommand, tp::QosRole::kCommand,
      [&](const wire::VoltageCommand& c, const auto&) {
        if ((c.flags() & wire::COMMAND_FLAG_ACTIVE) == 0) all_active = false;
        if (!std::isfinite(c.voltage_v()[0])) all_finite = false;
        ++answers;
        last_answered = c.sample_seq();
      });
  tp::Reader<wire::ControllerTracePubSubType> trace(
      participant, tp::topics::kControllerTrace, tp::QosRole::kTrace,
      [&](const wire::ControllerTrace& t, const auto&) {
        traced += t.commands().size();
        trace_dropped += t.dropped_before();
      });
  tp::Reader<wire::ControllerStatusPubSubType> status(
      participant, tp::topics::kControllerStatus, tp::QosRole::kStatus,
      [&](const wire::ControllerStatus& s, const auto&) {
        std::lock_guard lock(status_mutex);
        last_status = s;
        status_seen = true;
      });
  tp::Writer<wire::PlantSamplePubSubType> samples(participant, tp::topics::kPlantSample,
                                                  tp::QosRole::kLoop);

  const pid_t node =
      spawn_node(std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/ball_pd.yaml", rig);
  ASSERT_GT(node, 0);
  ChildGuard guard{node};
  ASSERT_TRUE(samples.wait_for_readers(1, 10s));
  ASSERT_TRUE(commands.wait_for_writers(1, 10s));
  ASSERT_TRUE(trace.wait_for_writers(1, 10s));
  ASSERT_TRUE(status.wait_for_writers(1, 10s));
  std::this_thread::sleep_for(200ms);  // the node's reader must have matched our writer too
  // It answers once it has claimed its id (1 s of listening for another "pd"), i.e. from its
  // first status on.
  const auto claimed_by = std::chrono::steady_clock::now() + 10s;
  while (!status_seen.load() && std::chrono::steady_clock::now() < claimed_by) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(status_seen.load()) << "no status within 10 s";

  const std::uint32_t key = tp::controller_key("pd");
  const int ticks = 250;
  for (int k = 1; k <= ticks; ++k) {
    wire::PlantSample s;
    s.seq(static_cast<std::uint64_t>(k));
    s.t_ns(k * 100000LL);
    s.channel_count(1);
    s.gap_m()[0] = 1.6e-3;
    s.coil_current_a()[0] = 0.9326;
    s.reference_m()[0] = 1.6e-3;
    s.applied_voltage_v()[0] = 9.326;
    s.active_controller_key(key);
    s.plant_mode(wire::PLANT_MODE_LEVITATE);
    // Lockstep: resend until answered (best effort may drop the first samples after matching).
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    while (last_answered.load() < static_cast<std::uint64_t>(k) &&
           std::chrono::steady_clock::now() < deadline) {
      samples.write(s);
      const auto resend = std::chrono::steady_clock::now() + 20ms;
      while (last_answered.load() < static_cast<std::uint64_t>(k) &&
             std::chrono::steady_clock::now() < resend) {
        std::this_thread::sleep_for(50us);
      }
    }
    ASSERT_EQ(last_answered.load(), static_cast<std::uint64_t>(k)) << "no answer to sample " << k;
  }
  EXPECT_TRUE(all_active.load());
  EXPECT_TRUE(all_finite.load());

  std::this_thread::sleep_for(300ms);  // a status period or two
  ASSERT_TRUE(status_seen.load());
  {
    std::lock_guard lock(status_mutex);
    EXPECT_EQ(std::string(last_status.controller_id()), "pd");
    EXPECT_EQ(std::string(last_status.kind()), "pd");
    EXPECT_EQ(last_status.controller_key(), key);
    EXPECT_EQ(last_status.state(), wire::CONTROLLER_STATE_ACTIVE);
    EXPECT_TRUE(last_status.tracking());
    EXPECT_TRUE(last_status.shadow_ok());
    EXPECT_EQ(last_status.last_sample_seq(), static_cast<std::uint64_t>(ticks));
    EXPECT_DOUBLE_EQ(last_status.voltage_max_v(), 30.0);
  }

  ::kill(node, SIGINT);
  guard.pid = -1;
  EXPECT_EQ(wait_exit(node, 10s), 0);
  // Every command the node wrote is in the trace (resends answered once each: duplicates are
  // not answered twice), nothing dropped.
  EXPECT_EQ(traced.load(), static_cast<std::uint64_t>(answers.load()));
  EXPECT_EQ(trace_dropped.load(), 0u);
}

TEST(ControllerNodeProcess, BadConfigExitsWithTwo) {
  const pid_t node = spawn_node("/nonexistent/controller.yaml", "unused");
  EXPECT_EQ(wait_exit(node, 10s), 2);
}

}  // namespace
}  // namespace maglev::controller_node
