// One maglev-gateway serving several rigs, against the real lockstep ball rig: `--rig ball
// --rig ghost` (ghost: a rig with no processes) lists both in /api/rigs, gives each WebSocket
// its own rig's hello, state and frames, keeps a request on the ghost's socket away from the
// ball's supervisor, and answers a rig it does not serve with 404 naming those it does; with
// `--all-rigs` and no --rig it starts with none and serves the ball once discovery finds its
// plant.
#include "dashboard/gateway/frame_codec.h"
#include "gateway_fixture.h"

namespace maglev::testing {
namespace {

using nlohmann::json;
namespace wire = transport::wire;

class GatewayRigs : public GatewayTest {
 protected:
  /// /api/rigs, once `ready(rigs)` holds (or the last answer after `timeout_s`).
  json rigs_when(const std::function<bool(const json&)>& ready, double timeout_s = 30) {
    json rigs;
    wait_until(
        [&] {
          const Response r = http_get("/api/rigs?token=" + viewer_token_);
          if (r.status != 200) return false;
          rigs = json::parse(r.body);
          return ready(rigs);
        },
        timeout_s);
    return rigs;
  }
};

TEST_F(GatewayRigs, EachBrowserSeesAndAsksOnlyTheRigItChose) {
  start_all();
  start_gateway({}, "gateway", std::vector<std::string>{rig_, "ghost"});
  ASSERT_FALSE(HasFatalFailure());
  const std::string printed = processes_.at("gateway")->log();
  EXPECT_NE(printed.find("  rig 'ghost': http://127.0.0.1:" + port_ +
                         "/?rig=ghost&token=" + viewer_token_ + "\n"),
            std::string::npos)
      << printed;
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 3000));

  const json rigs = rigs_when([](const json& j) {
    return j["rigs"].size() == 2 && j["rigs"][0]["plant_info"].is_object() &&
           j["rigs"][0]["state"].value("state", "") == "LEVITATING";
  });
  ASSERT_EQ(rigs["rigs"].size(), 2u) << rigs.dump();
  const json& ball = rigs["rigs"][0];
  EXPECT_EQ(ball["name"], "ball");
  EXPECT_EQ(ball["plant_info"].value("rig", ""), "ball") << rigs.dump();
  EXPECT_EQ(ball["state"].value("state", ""), "LEVITATING") << rigs.dump();
  const json& ghost = rigs["rigs"][1];
  EXPECT_EQ(ghost["name"], "ghost");
  EXPECT_TRUE(ghost["plant_info"].is_null()) << rigs.dump();
  EXPECT_TRUE(ghost["state"].is_null()) << rigs.dump();
  EXPECT_EQ(ghost["clients"], 0);
  const json status = json::parse(http_get("/api/status?token=" + viewer_token_).body);
  EXPECT_EQ(status["rigs"], (json{"ball", "ghost"})) << status.dump();

  // A rig it does not serve: 404 naming the rigs it does, before any upgrade.
  const Response nope = http_get("/ws?rig=nope&token=" + viewer_token_);
  EXPECT_EQ(nope.status, 404);
  EXPECT_NE(nope.body.find("'nope'"), std::string::npos) << nope.body;
  EXPECT_NE(nope.body.find("'ball', 'ghost'"), std::string::npos) << nope.body;
  {
    Client declined;
    try {
      declined.open(port_, viewer_token_, "nope");
      ADD_FAILURE() << "a WebSocket to a rig the gateway does not serve";
    } catch (const boost::system::system_error& e) {
      EXPECT_EQ(e.code(), dashboard::web::websocket::error::upgrade_declined) << e.what();
    }
  }

  // The ball's socket: its hello, state and the levitating ball's frames.
  Client on_ball;
  on_ball.open(port_, operator_token_, "ball");
  const json hello = on_ball.next();
  ASSERT_EQ(hello.value("type", ""), "hello") << hello.dump();
  EXPECT_EQ(hello["rig"], "ball");
  EXPECT_EQ(hello["rigs"], (json{"ball", "ghost"}));
  const json state =
      on_ball.until([](const json& m) { return m.value("type", "") == "state"; }, 2000);
  EXPECT_EQ(state.value("state", ""), "LEVITATING") << state.dump();
  on_ball.send({{"type", "view"}, {"window_s", 1.0}, {"width_px", 100}});
  std::vector<std::uint8_t> bytes;
  dashboard::PlotFrame frame;
  std::size_t signals = 0;
  // LEVITATING comes with the reference ramp still running (1.4 mm at 4 mm/s): on a loaded
  // machine the first frames can show the ball on its way up. It must reach 1.6 mm within
  // seconds of frames.
  for (int frames = 0, at_gap = 0; at_gap < 5; ++frames) {
    ASSERT_LT(frames, 100) << "the ball never showed at 1.6 mm: last max "
                           << (frame.buckets.empty() ? 0.0 : frame.buckets.back().max[0]);
    const json m = on_ball.until([](const json& m) { return m.contains("binary"); }, 2000, &bytes);
    ASSERT_TRUE(m.contains("binary")) << "no plot frame of the ball";
    frame = dashboard::decode_plot_frame(bytes, signals);
    if (!frame.buckets.empty() && frame.buckets.front().t0_s > 0 &&
        std::abs(frame.buckets.back().max[0] - 1.6e-3) < 5e-5)
      ++at_gap;
  }
  EXPECT_NEAR(frame.buckets.back().max[0], 1.6e-3, 5e-5) << "the levitating ball's gap";

  // The ghost's socket: its own hello, nothing of the ball's, and an operator's request there
  // goes to the ghost's (absent) supervisor, not the ball's.
  Client on_ghost;
  on_ghost.open(port_, operator_token_, "ghost");
  const json ghost_hello = on_ghost.next();
  ASSERT_EQ(ghost_hello.value("type", ""), "hello") << ghost_hello.dump();
  EXPECT_EQ(ghost_hello["rig"], "ghost");
  EXPECT_EQ(ghost_hello["rigs"], (json{"ball", "ghost"}));
  EXPECT_TRUE(ghost_hello["signals"].empty()) << "a rig without a plant has no signals";
  on_ghost.send({{"type", "request"}, {"action", "land"}, {"ref", 9}});
  const json sent = on_ghost.until([](const json& m) {
    const std::string type = m.value("type", "");
    return type == "sent" || type == "refused";
  });
  ASSERT_EQ(sent.value("type", ""), "sent") << sent.dump();
  EXPECT_EQ(sent.value("ref", 0), 9);
  const std::uint64_t id = sent["request_id"];
  const std::vector<json> after = on_ghost.all_within(std::chrono::milliseconds(2000));
  for (const json& m : after) {
    EXPECT_FALSE(m.contains("binary")) << "a plot frame on the ghost's socket";
    const std::string type = m.value("type", "");
    EXPECT_TRUE(type != "state" && type != "plant_info" && type != "event" && type != "loop" &&
                type != "controller")
        << "the ball's " << m.dump() << " on the ghost's socket";
  }
  EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING)
      << "the ghost's request landed the ball";
  for (const auto& e : observer_->events()) {
    EXPECT_NE(e.request_id(), id) << "the ball's supervisor answered the ghost's request: "
                                  << e.text();
  }
  const std::vector<json> ball_after = on_ball.all_within(std::chrono::milliseconds(300));
  EXPECT_FALSE(ball_after.empty()) << "the ball's socket went quiet";
  for (const json& m : ball_after) {
    EXPECT_NE(m.value("request_id", std::uint64_t{0}), id) << m.dump();
  }
}

TEST_F(GatewayRigs, AllRigsServesARigOnceDiscoveryFindsItsPlant) {
  start_gateway({"--all-rigs"}, "gateway", std::vector<std::string>{});
  ASSERT_FALSE(HasFatalFailure());
  const json none = json::parse(http_get("/api/rigs?token=" + viewer_token_).body);
  EXPECT_TRUE(none["rigs"].empty()) << none.dump();
  const Response before = http_get("/ws?token=" + viewer_token_);
  EXPECT_EQ(before.status, 404) << "no rig to default to yet";
  EXPECT_NE(before.body.find("none yet"), std::string::npos) << before.body;

  start_all();
  ASSERT_FALSE(HasFatalFailure());
  const json rigs = rigs_when([](const json& j) {
    return j["rigs"].size() == 1 && j["rigs"][0]["plant_info"].is_object() &&
           j["rigs"][0]["state"].is_object();
  });
  ASSERT_EQ(rigs["rigs"].size(), 1u) << rigs.dump() << processes_.at("gateway")->log();
  EXPECT_EQ(rigs["rigs"][0]["name"], "ball");
  EXPECT_EQ(rigs["rigs"][0]["plant_info"].value("rig", ""), "ball") << rigs.dump();
  const std::string printed = processes_.at("gateway")->log();
  EXPECT_NE(printed.find("  rig 'ball': http://127.0.0.1:" + port_ + "/?rig=ball&token="),
            std::string::npos)
      << printed;

  Client viewer;
  viewer.open(port_, viewer_token_);  // the default: the first rig found
  const json hello = viewer.next();
  EXPECT_EQ(hello.value("rig", ""), "ball") << hello.dump();
  EXPECT_EQ(hello["rigs"], (json{"ball"}));
  const json state = viewer.until([](const json& m) { return m.value("type", "") == "state"; });
  EXPECT_EQ(state.value("state", ""), "ARMED") << state.dump();
  const json frame = viewer.until([](const json& m) { return m.contains("binary"); });
  EXPECT_TRUE(frame.contains("binary")) << "no plot frame of the discovered rig";
}

}  // namespace
}  // namespace maglev::testing
