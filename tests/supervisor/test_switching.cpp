// Live switching: the supervisor refuses controllers that could not take over without
// a bump, schedules accepted switches ahead of the plant, and fails over to the backup.
#include <gtest/gtest.h>

#include "state_machine_fixture.h"

namespace maglev::supervisor::test {
namespace {

TEST_F(StateMachineTest, ActivateRefusesADeadController) {
  bring_to_levitating();
  alive_ = {"pd"};
  run_ticks(10'000);
  const auto reply = request(msg::REQUEST_ACTIVATE, "servo");
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("not alive"), std::string::npos)
      << reply.text().to_string();
  EXPECT_EQ(request(msg::REQUEST_ACTIVATE, "nobody").kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "pd");
}

TEST_F(StateMachineTest, ActivateRefusesAControllerThatIsNotTracking) {
  not_tracking_ = {"servo"};
  bring_to_levitating();
  const auto reply = request(msg::REQUEST_ACTIVATE, "servo");
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("not tracking"), std::string::npos)
      << reply.text().to_string();
}

TEST_F(StateMachineTest, ActivateRefusesAControllerWhoseShadowCommandIsNotOk) {
  not_ok_ = {"servo"};
  bring_to_levitating();
  const auto reply = request(msg::REQUEST_ACTIVATE, "servo");
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("shadow command is not ok"), std::string::npos);
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "pd");
}

TEST_F(StateMachineTest, ActivateSchedulesTheSwitchLeadTicksAhead) {
  bring_to_levitating();
  const auto last = sm_->last_plant_seq();
  const auto seq = sm_->directive().directive_seq();
  const auto reply = request(msg::REQUEST_ACTIVATE, "servo");
  ASSERT_EQ(reply.kind(), msg::EVENT_OPERATOR_ACTION) << reply.text().to_string();
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "servo");
  EXPECT_EQ(sm_->directive().active_controller_key(), transport::controller_key("servo"));
  EXPECT_EQ(sm_->directive().switch_at_seq(), last + 20);
  EXPECT_EQ(sm_->directive().directive_seq(), seq + 1);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LEVITATE);
  const auto* sw = last_event(msg::EVENT_SWITCH);
  ASSERT_NE(sw, nullptr);
  EXPECT_EQ(sw->subject().to_string(), "servo");
  EXPECT_NE(sw->text().to_string().find(std::to_string(last + 20)), std::string::npos)
      << sw->text().to_string();
  EXPECT_EQ(sw->request_id(), reply.request_id());
  // Activating the active one again is refused.
  EXPECT_EQ(request(msg::REQUEST_ACTIVATE, "servo").kind(), msg::EVENT_REQUEST_REJECTED);
}

TEST_F(StateMachineTest, FailoverToTheBackupWhenTheActiveControllerIsLost) {
  reset_machine(test_config(/*with_backup=*/true));
  bring_to_levitating();
  alive_ = {"servo"};  // pd dies
  run_ticks(7000);
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);  // stays up on the backup
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "servo");
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LEVITATE);
  const auto* sw = last_event(msg::EVENT_SWITCH);
  ASSERT_NE(sw, nullptr);
  EXPECT_NE(sw->text().to_string().find("failover"), std::string::npos);
  // The trip stays latched: reset is refused while levitating.
  EXPECT_EQ(request(msg::REQUEST_RESET).kind(), msg::EVENT_REQUEST_REJECTED);
  // Losing the backup too: nothing left, land.
  alive_.clear();
  run_ticks(7000);
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "servo"));
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
}

TEST_F(StateMachineTest, FailoverOnPlantFallbackWaitsForTheSwitchBeforeJudgingAgain) {
  reset_machine(test_config(/*with_backup=*/true));
  bring_to_levitating();
  const PlantOutput fallback{msg::PLANT_MODE_FALLBACK,
                             msg::SAMPLE_FLAG_ENERGISED | msg::SAMPLE_FLAG_GUARD_ACTIVE,
                             kOperatingGapM,
                             kOperatingGapM,
                             0.9,
                             transport::controller_key("pd")};
  run_ticks(5, fallback);
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "servo");
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  // The plant takes the switch and leaves fallback: no second trip.
  PlantOutput on_servo{msg::PLANT_MODE_LEVITATE,
                       msg::SAMPLE_FLAG_ENERGISED,
                       kOperatingGapM,
                       kOperatingGapM,
                       0.9,
                       transport::controller_key("servo")};
  run_ticks(1000, on_servo);
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
}

TEST_F(StateMachineTest, AnActiveControllerReportingFaultFailsOverAtOnce) {
  // A plugin law that threw: its host answers no more and says FAULT. The supervisor acts on
  // the status instead of waiting for the plant's guard.
  reset_machine(test_config(/*with_backup=*/true));
  bring_to_levitating();
  faulted_ = {"pd"};
  run_ticks(1500);  // one status period and a little
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("reports FAULT"), std::string::npos);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  EXPECT_EQ(sm_->directive().active_controller_id().to_string(), "servo");
  // A standby controller in FAULT is no trip, and cannot be activated.
  faulted_ = {"pd"};
  run_ticks(1500);
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
  EXPECT_EQ(request(msg::REQUEST_ACTIVATE, "pd").kind(), msg::EVENT_REQUEST_REJECTED);
}

TEST_F(StateMachineTest, AnActiveControllerReportingFaultWithoutBackupLands) {
  bring_to_levitating();
  faulted_ = {"pd"};
  run_ticks(1500);
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
}

TEST_F(StateMachineTest, AControllerForAnotherChannelCountIsRefused) {
  // A plate's four-channel law on the one-channel ball: neither armed nor activated.
  bring_to_idle();
  status_channels_ = 4;
  run_ticks(1500);
  const auto reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("commands 4 channel(s), the plant has 1"),
            std::string::npos)
      << reply.text().to_string();
}

TEST_F(StateMachineTest, NoFailoverWithoutAFitBackup) {
  reset_machine(test_config(/*with_backup=*/true));
  not_ok_ = {"servo"};
  bring_to_levitating();
  alive_ = {"servo"};
  run_ticks(7000);
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
}

}  // namespace
}  // namespace maglev::supervisor::test
