// A second process with the id of a live controller is refused by the supervisor: one event
// naming both, its statuses ignored (its FAULT does not make the first unfit), the first kept.
// A process that takes over an id whose holder was lost is accepted and announced.
#include <gtest/gtest.h>

#include "state_machine_fixture.h"

namespace maglev::supervisor::test {
namespace {

class DuplicateControllerTest : public StateMachineTest {
 protected:
  void status_from(const std::string& id, const std::string& origin, std::int64_t claim_since_ns,
                   std::uint32_t state = msg::CONTROLLER_STATE_STANDBY) {
    msg::ControllerStatus s;
    s.controller_id(id);
    s.controller_key(transport::controller_key(id));
    s.tracking(true);
    s.shadow_ok(true);
    s.channel_count(1);
    s.state(state);
    s.origin(origin);
    s.claim_since_wall_ns(claim_since_ns);
    sm_->on_controller_status(s, wall_ns_);
    run_ticks(1);  // collects the outputs
  }
};

TEST_F(DuplicateControllerTest, ASecondProcessIsRefusedOnceNamingBothAndTheFirstIsKept) {
  bring_to_idle();
  for (int i = 0; i < 5; ++i) {
    status_from("pd", "ws-7:4242", wall_ns_, msg::CONTROLLER_STATE_FAULT);
    run_wall(0.1);
  }
  const auto duplicates = events_of(msg::EVENT_DUPLICATE_CONTROLLER);
  ASSERT_EQ(duplicates.size(), 1u);
  const std::string text = duplicates[0].text().to_string();
  EXPECT_EQ(duplicates[0].subject().to_string(), "pd");
  EXPECT_NE(text.find("refused the process at ws-7:4242"), std::string::npos) << text;
  EXPECT_NE(text.find("keeping the one at rig-pc:pd"), std::string::npos) << text;
  EXPECT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION)
      << "the duplicate's FAULT reached the first's record";
}

TEST_F(DuplicateControllerTest, AProcessTakingOverALostIdIsAcceptedAndAnnounced) {
  bring_to_idle();
  alive_ = {"servo"};  // "pd" of rig-pc falls silent
  run_wall(1.0);
  status_from("pd", "ws-7:4242", wall_ns_);
  EXPECT_TRUE(events_of(msg::EVENT_DUPLICATE_CONTROLLER).empty());
  const auto* info = last_event(msg::EVENT_INFO);
  ASSERT_NE(info, nullptr);
  EXPECT_NE(info->text().to_string().find("now the process at ws-7:4242"), std::string::npos)
      << info->text().to_string();
  EXPECT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION);
}

}  // namespace
}  // namespace maglev::supervisor::test
