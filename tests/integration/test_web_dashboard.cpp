// The dashboard in a real browser: Debian's chromium, headless, driven by playwright-core
// (dashboard/web/e2e/dashboard.e2e.mjs) against maglev-gateway on the real lockstep rig. The
// viewer sees the rig and cannot change it; the operator levitates, sees the gap reach 1.6 mm,
// steps, records a second run, switches live to PD, steps again, stops with Esc, then reviews
// the PD run (zoomed) and compares it with the servo run, and finally looks at another rig the
// gateway serves. The DDS observer checks that what the
// browser did happened on the rig. Screenshots land in build/test-artifacts/dashboard/.
#include <cstdlib>

#include "gateway_fixture.h"

namespace maglev::testing {
namespace {

class WebDashboard : public GatewayTest {};

TEST_F(WebDashboard, AnOperatorFliesTheBallFromTheBrowserAndReviewsTheRuns) {
  start_all();
  // A second rig with no processes: the page offers both, and the other one shows nothing of
  // the ball.
  start_gateway({"--rig", "ghost", "--web-root", MAGLEV_WEB_ROOT, "--recordings",
                 (work_dir_ / "recordings").string()});
  ASSERT_FALSE(HasFatalFailure());
  const std::string base = "http://127.0.0.1:" + port_ + "/?token=";
  const std::string out = MAGLEV_WEB_ARTIFACTS;
  const CommandResult e2e =
      run_command({MAGLEV_NODE, source_file("dashboard/web/e2e/dashboard.e2e.mjs"), "--operator",
                   base + operator_token_, "--viewer", base + viewer_token_, "--out", out},
                  work_dir_.string(), 240);
  std::cout << e2e.output;
  ASSERT_EQ(e2e.exit_code, 0) << e2e.output << "\n(screenshots in " << out << ")";

  // What the browser asked for happened on the rig.
  const auto ticks = observer_->ticks();
  ASSERT_FALSE(ticks.empty());
  bool levitated_at_1_6 = false, stepped_to_2_1 = false;
  for (const auto& t : ticks) {
    levitated_at_1_6 |=
        std::abs(t.reference_m - 1.6e-3) < 1e-9 && std::abs(t.gap_m - 1.6e-3) < 2e-5;
    stepped_to_2_1 |= std::abs(t.reference_m - 2.1e-3) < 1e-9 && std::abs(t.gap_m - 2.1e-3) < 3e-5;
  }
  EXPECT_TRUE(levitated_at_1_6);
  EXPECT_TRUE(stepped_to_2_1);
  EXPECT_EQ(observer_->state().state(), transport::wire::SUPERVISOR_STATE_ESTOP);
  bool switched_to_pd = false, noted = false;
  for (const auto& e : observer_->events()) {
    switched_to_pd |= e.kind() == transport::wire::EVENT_SWITCH &&
                      e.text().to_string().find("pd") != std::string::npos;
    noted |= e.kind() == transport::wire::EVENT_NOTE && e.text().to_string() == "pd step done";
  }
  EXPECT_TRUE(switched_to_pd);
  EXPECT_TRUE(noted);
  for (const char* shot : {"live.png", "estop.png", "review.png", "compare.png"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / shot)) << shot;
  }
}

}  // namespace
}  // namespace maglev::testing
