// The state machine's main path, requests and their replies, e-stop and reset.
#include <gtest/gtest.h>

#include "state_machine_fixture.h"
#include "supervisor/names.h"

namespace maglev::supervisor::test {
namespace {

TEST_F(StateMachineTest, HappyPathIdleArmedLevitatingLandingIdleWithTheRightDirectives) {
  bring_to_idle();
  ASSERT_FALSE(directives_.empty());
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_OFF);

  auto seq_before = sm_->directive().directive_seq();
  const auto arm = request(msg::REQUEST_ARM);
  EXPECT_EQ(arm.kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(arm.request_id(), request_id_);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ARMED);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_ARMED);
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "pd");
  EXPECT_EQ(sm_->directive().active_controller_key(), transport::controller_key("pd"));
  EXPECT_GT(sm_->directive().directive_seq(), seq_before);

  PlantOutput armed{msg::PLANT_MODE_ARMED, msg::SAMPLE_FLAG_ENERGISED | msg::SAMPLE_FLAG_LANDED};
  run_ticks(100, armed);
  seq_before = sm_->directive().directive_seq();
  EXPECT_EQ(request(msg::REQUEST_LEVITATE).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LEVITATE);
  EXPECT_DOUBLE_EQ(sm_->directive().reference_target_m()[0], kOperatingGapM);
  EXPECT_EQ(sm_->directive().directive_seq(), seq_before + 1);

  PlantOutput levitating{msg::PLANT_MODE_LEVITATE, msg::SAMPLE_FLAG_ENERGISED, kOperatingGapM,
                         kOperatingGapM, 0.9};
  run_ticks(2000, levitating);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  EXPECT_TRUE(sm_->latched_trips().empty());

  EXPECT_EQ(request(msg::REQUEST_LAND).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LAND);
  EXPECT_DOUBLE_EQ(sm_->directive().reference_target_m()[0], kSupportGapM);
  run_ticks(100, PlantOutput{msg::PLANT_MODE_LAND, msg::SAMPLE_FLAG_ENERGISED, 0.012, 0.012, 0.5});
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);  // not landed yet
  run_ticks(10, PlantOutput{});                            // OFF + LANDED
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_OFF);

  // Every transition was announced, in order.
  std::vector<std::string> changes;
  for (const auto& e : events_of(msg::EVENT_STATE_CHANGE)) changes.push_back(e.text().to_string());
  ASSERT_EQ(changes.size(), 4u);
  EXPECT_EQ(changes[0].rfind("IDLE -> ARMED", 0), 0u);
  EXPECT_EQ(changes[1].rfind("ARMED -> LEVITATING", 0), 0u);
  EXPECT_EQ(changes[2].rfind("LEVITATING -> LANDING", 0), 0u);
  EXPECT_EQ(changes[3].rfind("LANDING -> IDLE", 0), 0u);
  // Directive seqs strictly increase.
  for (std::size_t i = 1; i < directives_.size(); ++i) {
    EXPECT_GT(directives_[i].directive_seq(), directives_[i - 1].directive_seq());
  }
}

TEST_F(StateMachineTest, RequestsOutOfOrderAreRejectedWithTheReason) {
  bring_to_idle();
  const auto lev = request(msg::REQUEST_LEVITATE);
  EXPECT_EQ(lev.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(lev.text().to_string().find("not ARMED"), std::string::npos) << lev.text().to_string();
  EXPECT_EQ(request(msg::REQUEST_LAND).kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_EQ(request(msg::REQUEST_STEP, {}, 1e-3).kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
}

TEST_F(StateMachineTest, ANoteIsRecordedAsItsOwnEventInAnyStateAndAnEmptyOneIsRejected) {
  bring_to_idle();
  const auto idle = request(msg::REQUEST_NOTE, {}, 0.0, "coil 2 re-shimmed #rig-change");
  EXPECT_EQ(idle.kind(), msg::EVENT_NOTE);
  EXPECT_EQ(idle.text().to_string(), "coil 2 re-shimmed #rig-change");
  EXPECT_EQ(idle.subject().to_string(), "test");
  bring_to_armed();
  EXPECT_EQ(request(msg::REQUEST_NOTE, {}, 0.0, "armed").kind(), msg::EVENT_NOTE);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ARMED) << "a note changed the state";
  const auto empty = request(msg::REQUEST_NOTE);
  EXPECT_EQ(empty.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(empty.text().to_string().find("a note needs a text"), std::string::npos);
  requester_role_ = "viewer";
  EXPECT_EQ(request(msg::REQUEST_NOTE, {}, 0.0, "a viewer's").kind(), msg::EVENT_REQUEST_REJECTED);
}

TEST_F(StateMachineTest, ArmNeedsTheDefaultControllerAliveWithShadowOk) {
  alive_ = {"servo"};
  run_wall(1.0);
  bring_to_idle();
  auto reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("'pd' is not alive"), std::string::npos)
      << reply.text().to_string();
  alive_ = {"pd", "servo"};
  not_ok_ = {"pd"};
  run_ticks(1000);
  reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("shadow"), std::string::npos);
  not_ok_.clear();
  run_ticks(1000);
  EXPECT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION);
}

TEST_F(StateMachineTest, ArmNeedsFreshPlantSamples) {
  bring_to_idle();
  run_wall(1.0);  // the plant went quiet
  const auto reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("not fresh"), std::string::npos);
}

TEST_F(StateMachineTest, DisarmReturnsToIdleWithThePlantOff) {
  bring_to_armed();
  EXPECT_EQ(request(msg::REQUEST_DISARM).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_OFF);
}

TEST_F(StateMachineTest, StepSetsTheReferenceRelativeToTheOperatingGap) {
  bring_to_levitating();
  EXPECT_EQ(request(msg::REQUEST_STEP, {}, -1e-3).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_DOUBLE_EQ(sm_->directive().reference_target_m()[0], kOperatingGapM - 1e-3);
  EXPECT_DOUBLE_EQ(sm_->directive().reference_rate_m_s(), 0.0);  // jump
  EXPECT_EQ(request(msg::REQUEST_STEP, {}, 0.5).kind(),
            msg::EVENT_REQUEST_REJECTED);  // off the rig
}

TEST_F(StateMachineTest, ResetIsRefusedWhileLevitatingAndAcceptedWhenLanded) {
  bring_to_levitating();
  auto reply = request(msg::REQUEST_RESET);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("landed"), std::string::npos);

  // Trip (over-current), the plant lands, then reset clears the latch.
  PlantOutput hot{msg::PLANT_MODE_LEVITATE, msg::SAMPLE_FLAG_ENERGISED, kOperatingGapM,
                  kOperatingGapM, 3.0};
  run_ticks(300, hot);
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
  reply = request(msg::REQUEST_RESET);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);  // still landing, plant not OFF
  run_ticks(10, PlantOutput{});
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  ASSERT_FALSE(sm_->latched_trips().empty());

  reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("latched"), std::string::npos);

  EXPECT_EQ(request(msg::REQUEST_RESET).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_TRUE(sm_->latched_trips().empty());
  EXPECT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION);
}

class EstopFromEveryState : public StateMachineTest,
                            public ::testing::WithParamInterface<std::uint32_t> {};

TEST_P(EstopFromEveryState, GoesToEstopWithThePlantInEstop) {
  const auto from = GetParam();
  bring_to_idle();
  if (from == msg::SUPERVISOR_STATE_ARMED) bring_to_armed();
  if (from == msg::SUPERVISOR_STATE_LEVITATING || from == msg::SUPERVISOR_STATE_LANDING) {
    bring_to_levitating();
  }
  if (from == msg::SUPERVISOR_STATE_LANDING) request(msg::REQUEST_LAND);
  if (from == msg::SUPERVISOR_STATE_ESTOP) request(msg::REQUEST_ESTOP);
  ASSERT_EQ(sm_->state(), from);

  EXPECT_EQ(request(msg::REQUEST_ESTOP).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ESTOP);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_ESTOP);
  EXPECT_TRUE(has_trip(msg::TRIP_ESTOP, "test"));

  // Reset only once the plant reports itself de-energised.
  run_ticks(10, PlantOutput{msg::PLANT_MODE_ESTOP, 0, kSupportGapM, kSupportGapM, 0.0});
  EXPECT_EQ(request(msg::REQUEST_RESET).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_OFF);
}

INSTANTIATE_TEST_SUITE_P(AllStates, EstopFromEveryState,
                         ::testing::Values(msg::SUPERVISOR_STATE_IDLE, msg::SUPERVISOR_STATE_ARMED,
                                           msg::SUPERVISOR_STATE_LEVITATING,
                                           msg::SUPERVISOR_STATE_LANDING,
                                           msg::SUPERVISOR_STATE_ESTOP),
                         [](const auto& info) { return state_name(info.param); });

TEST_F(StateMachineTest, LockstepWaitKeysFollowTheLiveControllers) {
  bring_to_idle();
  auto keys = sm_->directive().lockstep_wait_keys();
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_NE(std::find(keys.begin(), keys.end(), transport::controller_key("servo")), keys.end());
  const auto seq = sm_->directive().directive_seq();
  alive_ = {"pd"};
  run_ticks(10'000);  // 1 s: servo's status times out
  keys = sm_->directive().lockstep_wait_keys();
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys[0], transport::controller_key("pd"));
  EXPECT_GT(sm_->directive().directive_seq(), seq);
}

TEST_F(StateMachineTest, StateMessageCarriesStateActiveControllerAndTrips) {
  bring_to_levitating();
  const auto s = sm_->state_message(42, "recordings/x.mcap");
  EXPECT_EQ(s.heartbeat(), 42u);
  EXPECT_EQ(s.state(), msg::SUPERVISOR_STATE_LEVITATING);
  EXPECT_EQ(s.active_controller_id().to_string(), "pd");
  EXPECT_EQ(s.last_plant_seq(), seq_);
  EXPECT_EQ(s.recording_path().to_string(), "recordings/x.mcap");
}

}  // namespace
}  // namespace maglev::supervisor::test
