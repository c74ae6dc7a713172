// maglev-gateway against the real rig (lockstep ball, supervisor, servo and PD over DDS) and a
// real WebSocket client (Boost.Beast): no token and another site's Origin are turned away; a
// viewer gets the hello, the supervisor's state and decimated plot frames of the levitating
// ball, with each controller's own command beside the applied voltage, and may not change
// anything; an operator's request reaches the supervisor, which answers it.
#include <cmath>
#include <map>

#include "dashboard/gateway/frame_codec.h"
#include "dashboard/gateway/live_feed.h"
#include "gateway_fixture.h"

namespace maglev::testing {
namespace {

using nlohmann::json;

class Gateway : public GatewayTest {};

TEST_F(Gateway, ViewersWatchOperatorsAskTheSupervisorAndStrangersAreTurnedAway) {
  start_all();
  start_gateway();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(http_status("/api/status"), 401) << "no token";
  EXPECT_EQ(http_status("/api/status?token=" + std::string(32, '0')), 401) << "a wrong token";
  EXPECT_EQ(http_status("/api/status?token=" + viewer_token_), 200);
  EXPECT_EQ(http_status("/api/status?token=" + viewer_token_, "http://evil.example"), 403)
      << "another site's page";
  EXPECT_EQ(http_status("/api/status?token=" + viewer_token_, "http://127.0.0.1:" + port_), 200);

  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 3000));

  Client viewer;
  viewer.open(port_, viewer_token_);
  const json hello = viewer.next();
  ASSERT_EQ(hello.value("type", ""), "hello") << hello.dump();
  EXPECT_EQ(hello["role"], "viewer");
  EXPECT_EQ(hello["signals"][0], "gap_m[0]") << hello.dump();
  const json state = viewer.until([](const json& m) { return m.value("type", "") == "state"; });
  EXPECT_EQ(state.value("state", ""), "LEVITATING") << state.dump();
  const json servo = viewer.until([](const json& m) {
    return m.value("type", "") == "controller" && m.value("id", "") == "servo";
  });
  EXPECT_EQ(servo.value("state", ""), "active") << servo.dump();
  EXPECT_GT(servo.value("compute_p99_us", 0.0), 0.0) << servo.dump();
  const json loop = viewer.until([](const json& m) { return m.value("type", "") == "loop"; });
  EXPECT_GT(loop.value("ticks", 0), 0) << loop.dump();
  // 1 s over 100 px: 10 ms buckets of 100 ticks.
  viewer.send({{"type", "view"}, {"window_s", 1.0}, {"width_px", 100}});
  std::vector<std::uint8_t> bytes;
  dashboard::PlotFrame frame;
  std::size_t signals = 0;
  for (int frames = 0; frames < 10;) {
    const json m = viewer.until([](const json& m) { return m.contains("binary"); }, 2000, &bytes);
    ASSERT_TRUE(m.contains("binary")) << "no plot frame";
    frame = dashboard::decode_plot_frame(bytes, signals);
    if (!frame.buckets.empty() && frame.buckets.front().t0_s > 0) ++frames;
  }
  // Gap, reference, current and applied voltage of the ball's one channel, then the commands of
  // the four controller slots.
  ASSERT_EQ(signals, 4u + dashboard::LiveFeed::kCommandSlots);
  const auto& b = frame.buckets.back();
  EXPECT_NEAR(b.max[0], 1.6e-3, 5e-5) << "the levitating ball's gap";
  EXPECT_LE(b.min[0], b.max[0]);
  EXPECT_NEAR(b.last[1], 1.6e-3, 1e-9) << "the reference";
  EXPECT_GE(frame.last_tick, frame.first_tick);
  // Which slot plots which controller (a browser that connects now is told at once); the active
  // servo's command is what the plant applies, the standby pd's is its own (it computes in
  // shadow).
  Client late;
  late.open(port_, viewer_token_);
  const json slots =
      late.until([](const json& m) { return m.value("type", "") == "command_slots"; });
  std::map<std::string, std::size_t> slot_of;
  for (const auto& s : slots["slots"]) slot_of[s.value("controller", "")] = s["slot"];
  ASSERT_TRUE(slot_of.count("servo") && slot_of.count("pd")) << slots.dump();
  const float servo_v = b.last[4 + slot_of["servo"]], pd_v = b.last[4 + slot_of["pd"]];
  EXPECT_NEAR(servo_v, b.last[3], 0.2) << "the active controller's command against the applied";
  EXPECT_TRUE(std::isfinite(pd_v)) << "the shadow's command";

  viewer.send({{"type", "request"}, {"action", "land"}});
  const json refused = viewer.until([](const json& m) { return m.value("type", "") == "refused"; });
  EXPECT_NE(refused.value("reason", "").find("viewer"), std::string::npos) << refused.dump();

  Client op;
  op.open(port_, operator_token_);
  op.send({{"type", "request"}, {"action", "land"}, {"ref", 7}});
  const json sent = op.until([](const json& m) { return m.value("type", "") == "sent"; });
  ASSERT_TRUE(sent.contains("request_id")) << sent.dump();
  EXPECT_EQ(sent.value("ref", 0), 7) << "the browser's tag of its request, echoed";
  const std::uint64_t id = sent["request_id"];
  EXPECT_LT(id, std::uint64_t{1} << 53) << "a browser reads JSON numbers as doubles";
  const json answer = op.until([&](const json& m) {
    return m.value("type", "") == "event" && m.value("request_id", std::uint64_t{0}) == id;
  });
  EXPECT_EQ(answer.value("kind", 99u), transport::wire::EVENT_OPERATOR_ACTION) << answer.dump();
  const CommandResult idle = ctl({"wait", "idle", "--timeout", "60"}, 70);
  EXPECT_EQ(idle.exit_code, 0) << idle.output;
  EXPECT_NE(observer_->events().size(), 0u);
}

// A browser that stops reading (a laptop asleep, a frozen tab) must cost only its own frames:
// the other browser keeps its full frame rate with nothing dropped, the loop keeps its pace,
// and the sleeper, once it reads again, is told how many frames it lost and still has every
// control message.
TEST_F(Gateway, ASlowBrowserLosesItsOwnFramesAndSlowsNeitherTheOthersNorTheLoop) {
  start_all();
  start_gateway();
  ASSERT_FALSE(HasFatalFailure());
  const std::uint64_t lev = levitate();
  ASSERT_TRUE(wait_for_seq(lev + 2000));

  Client slow;
  // A small receive buffer: the gateway's writes to it back up within a few frames.
  slow.ws.next_layer().open(dashboard::web::tcp::v4());
  slow.ws.next_layer().set_option(dashboard::web::net::socket_base::receive_buffer_size(4096));
  slow.open(port_, viewer_token_);
  ASSERT_EQ(slow.next().value("type", ""), "hello");
  // One bucket per tick: ~20 kB frames, far more than the slow socket takes unread.
  slow.send({{"type", "view"}, {"window_s", 1.0}, {"width_px", 10000}});

  Client fast;
  fast.open(port_, viewer_token_);
  fast.send({{"type", "view"}, {"window_s", 1.0}, {"width_px", 10000}});
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t seq0 = observer_->last_seq();
  std::size_t frames = 0, signals = 0;
  std::uint64_t dropped = 0, first_tick = 0, last_tick = 0;
  std::vector<std::uint8_t> bytes;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(4)) {
    const json m = fast.next(&bytes);
    if (!m.contains("binary")) continue;
    const auto f = dashboard::decode_plot_frame(bytes, signals);
    if (f.buckets.empty()) continue;
    if (frames++ == 0) first_tick = f.first_tick;
    dropped = f.dropped_before;
    last_tick = f.last_tick;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(static_cast<double>(frames) / wall_s, 20.0)
      << "the reading browser's frame rate (30 Hz)";
  EXPECT_EQ(dropped, 0u) << "the reading browser lost frames";
  EXPECT_GT(last_tick - first_tick, 5000u) << "its frames cover the ticks that passed";
  EXPECT_GT(static_cast<double>(observer_->last_seq() - seq0) / wall_s, 8000.0)
      << "the lockstep loop slowed down (it runs at ~2x real time)";

  // Its frames pile up in the socket's buffers until the gateway's newest-wins outbox drops
  // them; /api/status counts them (how soon depends on the kernel's buffer sizes, hence a wait
  // rather than a fixed time).
  ASSERT_TRUE(wait_until(
      [&] {
        fast.next();  // the reading browser reads on
        return json::parse(http_get("/api/status?token=" + viewer_token_).body)
                   .value("frames_dropped", 0) > 10;
      },
      60))
      << "no frame was ever dropped for the browser that does not read";
  // The sleeper wakes: its outbox kept the control messages, and its next frame counts the
  // frames it lost.
  ctl({"step", "0.0001"});
  bool saw_state = false, saw_lost_frames = false;
  for (int i = 0; i < 20000 && !(saw_state && saw_lost_frames); ++i) {
    const json m = slow.next(&bytes);
    saw_state = saw_state || m.value("type", "") == "state";
    if (m.contains("binary")) {
      saw_lost_frames =
          saw_lost_frames || dashboard::decode_plot_frame(bytes, signals).dropped_before > 10;
    }
  }
  EXPECT_TRUE(saw_state);
  EXPECT_TRUE(saw_lost_frames) << "the slow browser was not told of the frames it lost";
}

}  // namespace
}  // namespace maglev::testing
