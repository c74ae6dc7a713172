// maglev-gateway against the real rig (lockstep ball, supervisor, servo and PD over DDS) and a
// real WebSocket client (Boost.Beast): no token and another site's Origin are turned away; a
// viewer gets the hello, the supervisor's state and decimated plot frames of the levitating
// ball, and may not change anything; an operator's request reaches the supervisor, which
// answers it.
#include <nlohmann/json.hpp>
#include <regex>

#include "dashboard/gateway/beast.h"
#include "dashboard/gateway/frame_codec.h"
#include "loop_fixture.h"

namespace maglev::testing {
namespace {

using namespace dashboard::web;
using nlohmann::json;

class Gateway : public LoopTest {
 protected:
  /// Starts maglev-gateway on a free port and reads its address and tokens from its output.
  void start_gateway() {
    processes_["gateway"] = std::make_unique<Process>(
        "gateway", std::vector<std::string>{binary("maglev-gateway"), "--rig", rig_, "--port", "0"},
        work_dir_.string(), (work_dir_ / "gateway.log").string());
    const std::regex line(R"(operator: http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+))");
    const std::regex viewer_line(R"(viewer: +http://127\.0\.0\.1:\d+/\?token=([0-9a-f]+))");
    ASSERT_TRUE(wait_until(
        [&] {
          const std::string log = processes_.at("gateway")->log();
          std::smatch m, v;
          if (!std::regex_search(log, m, line) || !std::regex_search(log, v, viewer_line)) {
            return false;
          }
          port_ = m[1];
          operator_token_ = m[2];
          viewer_token_ = v[1];
          return true;
        },
        20))
        << processes_.at("gateway")->log();
  }

  /// An HTTP GET's status, with `origin` when given.
  int http_status(const std::string& target, const std::string& origin = "") {
    net::io_context io;
    tcp::resolver resolver(io);
    beast::tcp_stream stream(io);
    stream.connect(resolver.resolve("127.0.0.1", port_));
    http::request<http::empty_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1");
    if (!origin.empty()) req.set(http::field::origin, origin);
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    return static_cast<int>(res.result_int());
  }

  struct Client {
    net::io_context io;
    websocket::stream<tcp::socket> ws{io};
    void open(const std::string& port, const std::string& token) {
      tcp::resolver resolver(io);
      net::connect(ws.next_layer(), resolver.resolve("127.0.0.1", port));
      ws.handshake("127.0.0.1:" + port, "/ws?token=" + token);
    }
    /// The next message: text as JSON (binary: an object {"binary": size}), into `frame`.
    json next(std::vector<std::uint8_t>* frame = nullptr) {
      beast::flat_buffer buffer;
      ws.read(buffer);
      if (ws.got_text()) return json::parse(beast::buffers_to_string(buffer.data()));
      const auto* p = static_cast<const std::uint8_t*>(buffer.data().data());
      if (frame) frame->assign(p, p + buffer.size());
      return json{{"binary", buffer.size()}};
    }
    /// Reads until `want(message)` or `limit` messages.
    json until(const std::function<bool(const json&)>& want, int limit = 2000,
               std::vector<std::uint8_t>* frame = nullptr) {
      for (int i = 0; i < limit; ++i) {
        json m = next(frame);
        if (want(m)) return m;
      }
      return json();
    }
    void send(const json& m) {
      ws.text(true);
      ws.write(net::buffer(m.dump()));
    }
  };

  std::string port_, operator_token_, viewer_token_;
};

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
  ASSERT_EQ(signals, 4u);  // gap, reference, current, voltage of the ball's one channel
  const auto& b = frame.buckets.back();
  EXPECT_NEAR(b.max[0], 1.6e-3, 5e-5) << "the levitating ball's gap";
  EXPECT_LE(b.min[0], b.max[0]);
  EXPECT_NEAR(b.last[1], 1.6e-3, 1e-9) << "the reference";
  EXPECT_GE(frame.last_tick, frame.first_tick);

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

}  // namespace
}  // namespace maglev::testing
