// The plant's provenance rule: one participant per controller key, one supervisor.
#include <gtest/gtest.h>

#include "plant_server/command_provenance.h"

namespace maglev::plant_server {
namespace {

using Verdict = CommandProvenance::Verdict;
constexpr std::int64_t kMs = 1'000'000;

CommandProvenance::Origin origin(std::uint8_t id) {
  CommandProvenance::Origin o{};
  o[0] = 0x01;
  o[11] = id;
  return o;
}

TEST(CommandProvenance, TheFirstAnnouncementBindsAKeyAndOnlyItsOwnerIsAdmitted) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  EXPECT_EQ(p.on_controller_status(7, origin(1), 0), Verdict::kBound);
  EXPECT_EQ(p.on_dds_command(7, origin(1), 1 * kMs), Verdict::kOwner);
  EXPECT_EQ(p.on_loop_command(7, origin(1), 10, 1 * kMs), Verdict::kOwner);
  EXPECT_EQ(p.on_dds_command(7, origin(2), 2 * kMs), Verdict::kRefused);
  EXPECT_EQ(p.on_controller_status(7, origin(2), 3 * kMs), Verdict::kRefused);
  EXPECT_EQ(p.commands_refused(), 1u);
  EXPECT_EQ(p.claims_refused(), 1u);
  EXPECT_EQ(p.last_refusal().key, 7u);
  EXPECT_EQ(p.last_refusal().origin, origin(2));
  CommandProvenance::Origin owner{};
  ASSERT_TRUE(p.owner_of(7, owner));
  EXPECT_EQ(owner, origin(1));
}

TEST(CommandProvenance, ALoopChannelRefusalIsCountedOncePerCommandHoweverOftenItIsRead) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  ASSERT_EQ(p.on_controller_status(7, origin(1), 0), Verdict::kBound);
  for (int read = 0; read < 5; ++read) {
    EXPECT_EQ(p.on_loop_command(7, origin(2), 41, 1 * kMs), Verdict::kRefused);
  }
  EXPECT_EQ(p.commands_refused(), 1u);
  EXPECT_EQ(p.on_loop_command(7, origin(2), 42, 1 * kMs), Verdict::kRefused);
  EXPECT_EQ(p.commands_refused(), 2u);
}

TEST(CommandProvenance, AKeyPassesToAnotherClaimantOnlyAfterItsOwnerWasSilentForTheLostTimeout) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  ASSERT_EQ(p.on_controller_status(7, origin(1), 0), Verdict::kBound);
  EXPECT_EQ(p.on_controller_status(7, origin(1), 400 * kMs), Verdict::kOwner);
  EXPECT_EQ(p.on_controller_status(7, origin(2), 800 * kMs), Verdict::kRefused);  // heard 400 ms
  EXPECT_EQ(p.on_controller_status(7, origin(2), 901 * kMs), Verdict::kBound);
  EXPECT_EQ(p.on_dds_command(7, origin(1), 902 * kMs), Verdict::kRefused);  // the old owner now
}

TEST(CommandProvenance, AParticipantThatLeftReleasesItsKeysAndItsSupervisorBinding) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  ASSERT_EQ(p.on_controller_status(7, origin(1), 0), Verdict::kBound);
  ASSERT_EQ(p.on_controller_status(8, origin(1), 0), Verdict::kBound);
  ASSERT_EQ(p.on_supervisor(origin(1), 0), Verdict::kBound);
  p.on_participant_lost(origin(1));
  EXPECT_EQ(p.on_loop_command(7, origin(3), 1, 1 * kMs), Verdict::kBound);
  EXPECT_EQ(p.on_dds_command(8, origin(3), 1 * kMs), Verdict::kBound);
  EXPECT_EQ(p.on_supervisor(origin(3), 1 * kMs), Verdict::kBound);
  EXPECT_EQ(p.commands_refused() + p.claims_refused() + p.directives_refused(), 0u);
}

TEST(CommandProvenance, DirectivesComeFromTheFirstSupervisorUntilItIsLost) {
  CommandProvenance p(500 * kMs, 250 * kMs);
  ASSERT_EQ(p.on_supervisor(origin(1), 0), Verdict::kBound);
  EXPECT_EQ(p.on_supervisor(origin(1), 100 * kMs), Verdict::kOwner);
  EXPECT_EQ(p.on_supervisor(origin(2), 200 * kMs), Verdict::kRefused);
  EXPECT_EQ(p.directives_refused(), 1u);
  EXPECT_EQ(p.last_refusal().key, 0u);
  EXPECT_EQ(p.last_refusal().origin, origin(2));
  EXPECT_EQ(p.on_supervisor(origin(2), 351 * kMs), Verdict::kBound);  // 251 ms of silence
  CommandProvenance::Origin bound{};
  ASSERT_TRUE(p.supervisor(bound));
  EXPECT_EQ(bound, origin(2));
}

TEST(CommandProvenance, AReplayedDirectiveIsNeverTakenAgainWhoeverSendsIt) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  ASSERT_EQ(p.on_directive(origin(1), 100, 0), Verdict::kBound);
  ASSERT_EQ(p.on_directive(origin(1), 101, 1 * kMs), Verdict::kOwner);
  // The bound supervisor's own seq, replayed: an older one is refused and counted, the last one
  // again is a duplicate (a re-sent latched sample) and only ignored.
  EXPECT_EQ(p.on_directive(origin(1), 100, 2 * kMs), Verdict::kStale);
  EXPECT_EQ(p.directives_refused(), 1u);
  EXPECT_EQ(p.on_directive(origin(1), 101, 3 * kMs), Verdict::kStale);
  EXPECT_EQ(p.directives_refused(), 1u);
  // Another participant, while the supervisor lives: refused for who it is.
  EXPECT_EQ(p.on_directive(origin(2), 500, 4 * kMs), Verdict::kRefused);
  EXPECT_EQ(p.directives_refused(), 2u);
  // Once the supervisor is lost, a replay still wins nothing: not taken and not bound.
  EXPECT_EQ(p.on_directive(origin(2), 101, 600 * kMs), Verdict::kStale);
  EXPECT_EQ(p.on_directive(origin(2), 100, 601 * kMs), Verdict::kStale);
  EXPECT_EQ(p.directives_refused(), 3u);
  EXPECT_EQ(p.last_refusal().origin, origin(2));
  CommandProvenance::Origin bound{};
  ASSERT_TRUE(p.supervisor(bound));
  EXPECT_EQ(bound, origin(1));
  // A restarted supervisor seeds its seq from the wall clock: newer, so it takes over.
  EXPECT_EQ(p.on_directive(origin(3), 90'000, 602 * kMs), Verdict::kBound);
  EXPECT_EQ(p.on_directive(origin(3), 90'001, 603 * kMs), Verdict::kOwner);
}

TEST(CommandProvenance, AParticipantThatMayNotDirectIsCountedAsRefused) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  p.refuse_directive(origin(4));
  EXPECT_EQ(p.directives_refused(), 1u);
  EXPECT_EQ(p.last_refusal().origin, origin(4));
  EXPECT_EQ(p.last_refusal().key, 0u);
  CommandProvenance::Origin bound{};
  EXPECT_FALSE(p.supervisor(bound)) << "a refused participant was bound";
}

TEST(CommandProvenance, KeyZeroNamesNoControllerAndATableFullOfKeysRefusesTheNext) {
  CommandProvenance p(500 * kMs, 500 * kMs);
  EXPECT_EQ(p.on_dds_command(0, origin(1), 0), Verdict::kRefused);
  for (std::uint32_t key = 1; key <= CommandProvenance::kKeys; ++key) {
    ASSERT_EQ(p.on_controller_status(key, origin(1), 0), Verdict::kBound);
  }
  EXPECT_EQ(p.on_dds_command(CommandProvenance::kKeys + 1, origin(1), 0), Verdict::kFull);
  EXPECT_EQ(p.commands_refused(), 2u);
}

}  // namespace
}  // namespace maglev::plant_server
