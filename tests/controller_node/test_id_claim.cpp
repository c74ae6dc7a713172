// Two controller_nodes with one id settle who keeps it from each other's statuses alone, the
// same way round on both sides: exactly one yields, and it is the one that must. A process
// answers nothing until it has listened, and nothing once its claim lapsed.
#include <gtest/gtest.h>
#include <unistd.h>

#include "controller_node/id_claim.h"

namespace maglev::controller_node {
namespace {

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'700'000'000 * kS;

wire::ControllerStatus status_of(const IdClaim& claim, std::int64_t claim_since_ns) {
  wire::ControllerStatus s;
  s.controller_id(claim.id());
  s.origin(claim.origin());
  s.claim_since_wall_ns(claim_since_ns);
  return s;
}

/// The status thread's turns every 100 ms from `from` to `to` (inclusive); the last claim.
std::optional<std::int64_t> publish_until(IdClaim& claim, std::int64_t from, std::int64_t to) {
  std::optional<std::int64_t> last;
  for (std::int64_t t = from; t <= to; t += 100 * kMs) last = claim.on_publish(t);
  return last;
}

TEST(IdClaim, ItListensSilentlyBeforeItClaimsAndAnswers) {
  IdClaim claim("servo", "rig-pc:100", kT0, 1.0);
  EXPECT_FALSE(claim.on_publish(kT0));
  EXPECT_FALSE(claim.may_answer(kT0 + kMs));
  EXPECT_FALSE(publish_until(claim, kT0 + 100 * kMs, kT0 + 900 * kMs));
  EXPECT_FALSE(claim.may_answer(kT0 + 950 * kMs));
  EXPECT_EQ(claim.on_publish(kT0 + kS), kT0);
  EXPECT_TRUE(claim.may_answer(kT0 + kS + kMs));
}

TEST(IdClaim, AProcessStartedWhileTheIdIsHeldYieldsAndTheHolderKeepsIt) {
  IdClaim holder("servo", "rig-pc:100", kT0);
  const auto holder_claim = publish_until(holder, kT0, kT0 + 60 * kS);
  ASSERT_EQ(holder_claim, kT0);
  IdClaim second("servo", "ws-7:200", kT0 + 60 * kS);
  const auto why = second.on_status(status_of(holder, *holder_claim), kT0 + 60 * kS + kS / 10);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("in use by the process at rig-pc:100"), std::string::npos) << *why;
  EXPECT_NE(why->find("this process at ws-7:200"), std::string::npos) << *why;
  // Its one last status (the supervisor names both from it) does not shake the holder.
  EXPECT_FALSE(
      holder.on_status(status_of(second, second.claim_since_wall_ns()), kT0 + 60 * kS + kS / 5));
  EXPECT_TRUE(holder.may_answer(kT0 + 60 * kS + kS / 5));
  EXPECT_FALSE(second.may_answer(kT0 + 62 * kS));
}

TEST(IdClaim, OfTwoStartedTogetherTheLaterYieldsAndATieGoesByOrigin) {
  IdClaim a("servo", "host:1", kT0);
  IdClaim b("servo", "host:2", kT0 + 1);
  // Within the lost timeout of their start: neither has lapsed.
  EXPECT_TRUE(b.on_status(status_of(a, kT0), kT0 + 100 * kMs));
  EXPECT_FALSE(a.on_status(status_of(b, kT0 + 1), kT0 + 100 * kMs));
  IdClaim c("servo", "host:3", kT0);
  EXPECT_TRUE(c.on_status(status_of(a, kT0), kT0 + 100 * kMs));
  EXPECT_FALSE(a.on_status(status_of(c, kT0), kT0 + 100 * kMs));
}

TEST(IdClaim, AProcessBackFromAStopPastTheLostTimeoutIsSilentThenYieldsToTheOneThatTookOver) {
  IdClaim old_one("servo", "host:1", kT0);
  ASSERT_EQ(publish_until(old_one, kT0, kT0 + 10 * kS), kT0);  // then SIGSTOPped for 5 s
  IdClaim new_one("servo", "host:2", kT0 + 11 * kS);
  const auto new_claim = publish_until(new_one, kT0 + 11 * kS, kT0 + 15 * kS);
  ASSERT_EQ(new_claim, kT0 + 11 * kS);
  // Back at +15 s: the sample path may run before the status thread notices the stop.
  EXPECT_FALSE(old_one.may_answer(kT0 + 15 * kS)) << "answered with a lapsed claim";
  EXPECT_FALSE(old_one.on_publish(kT0 + 15 * kS + kMs)) << "claimed at once after the stop";
  EXPECT_FALSE(old_one.may_answer(kT0 + 15 * kS + 2 * kMs));
  EXPECT_TRUE(old_one.on_status(status_of(new_one, *new_claim), kT0 + 15 * kS + 50 * kMs));
  EXPECT_FALSE(new_one.on_status(status_of(old_one, old_one.claim_since_wall_ns()),
                                 kT0 + 15 * kS + 60 * kMs));
}

TEST(IdClaim, AStopShorterThanTheLostTimeoutKeepsTheClaimAndTheAnswers) {
  IdClaim claim("servo", "host:1", kT0);
  ASSERT_EQ(publish_until(claim, kT0, kT0 + kS), kT0);
  EXPECT_TRUE(claim.may_answer(kT0 + kS + 3 * kS / 10));  // 0.3 s of SIGSTOP
  EXPECT_EQ(claim.on_publish(kT0 + kS + 3 * kS / 10), kT0);
}

TEST(IdClaim, AStoppedProcessNobodyReplacedClaimsAgainAfterListening) {
  IdClaim claim("pd", "host:1", kT0);
  ASSERT_EQ(publish_until(claim, kT0, kT0 + 2 * kS), kT0);
  const std::int64_t back = kT0 + 7 * kS;
  EXPECT_FALSE(publish_until(claim, back, back + 900 * kMs));
  EXPECT_EQ(claim.on_publish(back + kS), back);
  EXPECT_TRUE(claim.may_answer(back + kS + kMs));
}

TEST(IdClaim, OtherIdsAndItsOwnStatusesAreNoClaim) {
  IdClaim claim("servo", "host:1", kT0 + kS);
  auto other_id = status_of(claim, kT0);
  other_id.controller_id("pd");
  other_id.origin("host:2");
  EXPECT_FALSE(claim.on_status(other_id, kT0 + kS));
  EXPECT_FALSE(claim.on_status(status_of(claim, kT0), kT0 + kS));  // itself, echoed
  auto no_origin = status_of(claim, kT0);
  no_origin.origin("");
  EXPECT_FALSE(claim.on_status(no_origin, kT0 + kS));
}

TEST(IdClaim, TheOriginIsHostAndPidWithinTheWireBound) {
  const std::string origin = process_origin();
  EXPECT_LE(origin.size(), wire::MAX_ORIGIN_LENGTH);
  EXPECT_NE(origin.find(':' + std::to_string(::getpid())), std::string::npos) << origin;
}

}  // namespace
}  // namespace maglev::controller_node
