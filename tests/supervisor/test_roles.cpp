// The role table on the request path (issue "authority", part 3).
#include <gtest/gtest.h>

#include "state_machine_fixture.h"
#include "supervisor/roles.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

TEST(Roles, TheRoleIsTheOrganisationalUnitOfTheCertificateSubjectInEitherNotation) {
  EXPECT_EQ(role_of_subject("/O=maglev-lab/OU=operator/CN=alice"), "operator");
  EXPECT_EQ(role_of_subject("CN=servo,OU=controller,O=maglev-lab"), "controller");
  EXPECT_EQ(role_of_subject("OU=viewer,CN=bob"), "viewer");
  EXPECT_EQ(role_of_subject("/O=maglev-lab/CN=nobody"), "");
  EXPECT_EQ(role_of_subject(""), "");
}

TEST(Roles, ASubjectIsShownMostSpecificFirst) {
  EXPECT_EQ(subject_for_display("/O=maglev-lab/OU=controller/CN=rogue"),
            "CN=rogue,OU=controller,O=maglev-lab");
  EXPECT_EQ(subject_for_display("CN=x,O=y"), "CN=x,O=y");
  EXPECT_EQ(subject_for_display(""), "");
}

TEST(Roles, OperatorsMayAskForAnythingOtherIdentitiesForAnEstopViewersForNothing) {
  for (std::uint32_t action = msg::REQUEST_ARM; action <= msg::REQUEST_DISARM; ++action) {
    EXPECT_TRUE(role_allows("operator", action)) << action;
    EXPECT_FALSE(role_allows("viewer", action)) << action;
    EXPECT_FALSE(role_allows("", action)) << action;
    EXPECT_FALSE(role_allows("intern", action)) << action;  // unknown: as a viewer
    for (const char* role : {"controller", "plant", "supervisor", "recorder"}) {
      EXPECT_EQ(role_allows(role, action), action == msg::REQUEST_ESTOP) << role << " " << action;
    }
  }
}

using RoleTable = test::StateMachineTest;

TEST_F(RoleTable, AViewerIsRefusedWithTheReasonAControllerMayEstopAnOperatorMayLevitate) {
  bring_to_armed();
  requester_role_ = "viewer";
  auto e = request(msg::REQUEST_LEVITATE);
  EXPECT_EQ(e.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(e.text().to_string().find("role 'viewer' may not ask for levitate"), std::string::npos)
      << e.text().to_string();
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ARMED);
  requester_role_ = "controller";
  EXPECT_EQ(request(msg::REQUEST_LEVITATE).kind(), msg::EVENT_REQUEST_REJECTED);
  requester_role_ = "operator";
  EXPECT_EQ(request(msg::REQUEST_LEVITATE).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  requester_role_ = "controller";
  EXPECT_EQ(request(msg::REQUEST_ESTOP).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_ESTOP);
}

}  // namespace
}  // namespace maglev::supervisor
