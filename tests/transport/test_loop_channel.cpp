// transport/loop_channel: the plant's and the controllers' ends of a rig's loop channel, within
// one process and across real processes (fork), including the cases it exists for: a
// controller killed at any instant costs the plant a missed answer, never a blocked or dead
// thread, and a plant that died is replaced without anyone cleaning up by hand.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "transport/loop_channel.h"

namespace maglev::transport {
namespace {

constexpr int kDomain = 231;  // no DDS here: the domain only names the file

/// A rig name of this test process alone, so parallel test runs never share a segment.
std::string unique_rig(const std::string& what) {
  return "test-" + what + "-" + std::to_string(::getpid());
}

LoopSample sample_of(std::uint64_t seq) {
  LoopSample s;
  s.seq = seq;
  s.t_ns = static_cast<std::int64_t>(seq) * 100'000;
  s.channel_count = 1;
  s.gap_m[0] = 0.01 + 1e-6 * static_cast<double>(seq);
  return s;
}

LoopCommand command_of(std::uint32_t key, std::uint64_t seq) {
  LoopCommand c;
  c.controller_key = key;
  c.sample_seq = seq;
  c.channel_count = 1;
  c.voltage_v[0] = static_cast<double>(seq);
  c.received_ns = monotonic_ns();
  return c;
}

TEST(LoopChannel, PathNamesDomainAndRigAndRefusesOtherCharacters) {
  EXPECT_EQ(loop_channel_path(7, "ball"), "/dev/shm/maglev-loop.d7.ball");
  EXPECT_THROW(loop_channel_path(7, "../etc"), std::invalid_argument);
  EXPECT_THROW(loop_channel_path(7, ""), std::invalid_argument);
}

TEST(LoopChannel, SamplesAndCommandsCrossWithinAProcess) {
  const std::string rig = unique_rig("cross");
  LoopChannelHost host(kDomain, rig);
  struct stat st {};
  ASSERT_EQ(::stat(host.path().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);

  std::string why;
  auto client = LoopChannelClient::open(kDomain, rig, &why);
  ASSERT_NE(client, nullptr) << why;
  EXPECT_EQ(client->plant_pid(), ::getpid());
  EXPECT_FALSE(client->plant_gone());

  LoopSample got;
  EXPECT_FALSE(client->next_sample(got, 1'000'000)) << "nothing published yet: a timeout";
  host.publish(sample_of(1));
  host.publish(sample_of(2));
  ASSERT_TRUE(client->next_sample(got, 1'000'000));
  EXPECT_EQ(got.seq, 2u) << "keep last 1: the newest sample";
  EXPECT_DOUBLE_EQ(got.gap_m[0], sample_of(2).gap_m[0]);
  EXPECT_FALSE(client->next_sample(got, 1'000'000)) << "no sample is returned twice";

  ASSERT_TRUE(client->post(command_of(42, 2)));
  LoopCommand read;
  ASSERT_TRUE(host.commands().read(42, read));
  EXPECT_EQ(read.sample_seq, 2u);
  EXPECT_DOUBLE_EQ(read.voltage_v[0], 2.0);
  EXPECT_FALSE(host.commands().read(43, read));
}

TEST(LoopChannel, ASecondPlantOfTheSameRigIsRefusedWhileTheFirstLives) {
  const std::string rig = unique_rig("second");
  LoopChannelHost first(kDomain, rig);
  try {
    LoopChannelHost second(kDomain, rig);
    FAIL() << "a second plant was allowed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already serves rig '" + rig + "'"), std::string::npos)
        << e.what();
  }
  LoopChannelHost other_domain(kDomain - 1, rig);  // another domain is another rig
}

TEST(LoopChannel, TheSegmentOfADeadPlantIsRefusedByControllersAndReplacedByTheNextPlant) {
  const std::string rig = unique_rig("stale");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LoopChannelHost host(kDomain, rig);
    ::kill(::getpid(), SIGKILL);  // dies with its segment in place, as a crashed plant would
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string path = loop_channel_path(kDomain, rig);
  ASSERT_EQ(::access(path.c_str(), F_OK), 0) << "the dead plant's file is still there";

  std::string why;
  EXPECT_EQ(LoopChannelClient::open(kDomain, rig, &why), nullptr);
  EXPECT_NE(why.find("has exited"), std::string::npos) << why;

  LoopChannelHost next(kDomain, rig);  // replaces it without anyone cleaning up
  auto client = LoopChannelClient::open(kDomain, rig, &why);
  ASSERT_NE(client, nullptr) << why;
  EXPECT_EQ(client->plant_pid(), ::getpid());
}

TEST(LoopChannel, AClientSeesItsPlantGoAndTheDirectoryIsLeftClean) {
  const std::string rig = unique_rig("gone");
  auto host = std::make_unique<LoopChannelHost>(kDomain, rig);
  auto client = LoopChannelClient::open(kDomain, rig);
  ASSERT_NE(client, nullptr);
  const std::string path = host->path();
  host.reset();
  EXPECT_TRUE(client->plant_gone()) << "the path no longer names the segment it mapped";
  EXPECT_NE(::access(path.c_str(), F_OK), 0) << "the plant unlinks its segment";
}

TEST(LoopChannel, AKilledWritersSlotReadsNotInUntilItsSuccessorWrites) {
  // A writer SIGKILLed inside Seqlock::store leaves the version odd. Emulated by setting the
  // version word (the Seqlock's first member) odd: the plant's bounded read says "not in", and the
  // next writer of that key makes the slot whole again.
  Seqlock<LoopCommand> slot;
  slot.store(command_of(9, 1));
  auto* version = reinterpret_cast<std::atomic<std::uint64_t>*>(&slot);
  version->store(version->load() + 1);  // odd: a write that never finished
  LoopCommand out;
  EXPECT_FALSE(slot.try_load(out));
  slot.store(command_of(9, 2));
  ASSERT_TRUE(slot.try_load(out));
  EXPECT_EQ(out.sample_seq, 2u);
  EXPECT_EQ(version->load() % 2, 0u);
  slot.store(command_of(9, 3));
  ASSERT_TRUE(slot.try_load(out));
  EXPECT_EQ(out.sample_seq, 3u);
}

/// A controller in a child process: answers every sample with its seq, as controller_node does.
[[noreturn]] void answer_forever(const std::string& rig, std::uint32_t key) {
  auto client = LoopChannelClient::open(kDomain, rig);
  if (!client) ::_exit(2);
  LoopSample s;
  for (;;) {
    if (client->next_sample(s, 100'000'000)) client->post(command_of(key, s.seq));
  }
}

TEST(LoopChannel, LockstepRoundTripsWithTwoControllerProcessesAndOneKilledMidRun) {
  const std::string rig = unique_rig("lockstep");
  LoopChannelHost host(kDomain, rig);
  constexpr std::uint32_t kServo = 11, kPd = 12;
  const pid_t servo = ::fork();
  if (servo == 0) answer_forever(rig, kServo);
  const pid_t pd = ::fork();
  if (pd == 0) answer_forever(rig, kPd);
  ASSERT_GT(servo, 0);
  ASSERT_GT(pd, 0);

  CommandSlots& slots = host.commands();
  auto answered = [&](std::uint32_t key, std::uint64_t seq) {
    LoopCommand c;
    return slots.read(key, c) && c.sample_seq >= seq;
  };
  // Until both children have mapped the channel and wait on it, publish until answered.
  std::uint64_t k = 1;
  for (int i = 0; i < 200 && !(answered(kServo, k) && answered(kPd, k)); ++i) {
    host.publish(sample_of(k));
    slots.wait_for([&] { return answered(kServo, k) && answered(kPd, k); }, 10'000'000);
  }
  ASSERT_TRUE(answered(kServo, k) && answered(kPd, k)) << "the children never answered";

  constexpr int kTicks = 3000;
  int timeouts = 0;
  for (int i = 0; i < kTicks; ++i) {
    ++k;
    host.publish(sample_of(k));
    // Generous: a lost wake-up would show as a timeout, a slow machine only as a slow test.
    if (!slots.wait_for([&] { return answered(kServo, k) && answered(kPd, k); }, 1'000'000'000)) {
      ++timeouts;
    }
  }
  EXPECT_EQ(timeouts, 0) << "every tick's two answers arrived (no lost wake-up)";

  // SIGKILL one controller at an arbitrary instant of its loop: the plant's waits for it end by
  // their timeout, the other keeps answering, nothing blocks.
  ::kill(pd, SIGKILL);
  ASSERT_EQ(::waitpid(pd, nullptr, 0), pd);
  int pd_missing = 0, servo_missing = 0;
  for (int i = 0; i < 20; ++i) {
    ++k;
    host.publish(sample_of(k));
    const auto start = std::chrono::steady_clock::now();
    slots.wait_for([&] { return answered(kServo, k) && answered(kPd, k); }, 5'000'000);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(500));
    pd_missing += answered(kPd, k) ? 0 : 1;
    // The servo may be a tick behind when the wait ends by the timeout; give it that tick.
    slots.wait_for([&] { return answered(kServo, k); }, 1'000'000'000);
    servo_missing += answered(kServo, k) ? 0 : 1;
  }
  EXPECT_EQ(pd_missing, 20);
  EXPECT_EQ(servo_missing, 0);
  ::kill(servo, SIGKILL);
  ::waitpid(servo, nullptr, 0);
}

TEST(LoopChannel, AnAnswerPostedWhileTheReaderPollsNeedsNoRing) {
  CommandSlots slots;
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    slots.post(command_of(5, 1));
  });
  LoopCommand c;
  EXPECT_TRUE(slots.wait_for([&] { return slots.read(5, c) && c.sample_seq == 1; }, 2'000'000'000,
                             500'000'000));
  writer.join();
}

}  // namespace
}  // namespace maglev::transport
