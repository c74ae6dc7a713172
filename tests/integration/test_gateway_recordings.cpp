// maglev-gateway serving a real rig's recording for review over real HTTP: the lockstep ball
// levitates under the supervisor's recorder, the supervisor stops (the file is closed), and a
// gateway started with --recordings lists the file and sends its decimated series as a plot
// frame, to a viewer's token only. Without --recordings the endpoints say how to get them.
#include <nlohmann/json.hpp>
#include <regex>

#include "dashboard/gateway/beast.h"
#include "dashboard/gateway/frame_codec.h"
#include "loop_fixture.h"

namespace maglev::testing {
namespace {

using namespace dashboard::web;
using nlohmann::json;

class GatewayRecordings : public LoopTest {
 protected:
  /// Starts maglev-gateway as `name` with `extra` arguments on a free port; returns the port
  /// and stores the viewer's token, both read from what it prints.
  std::string start_gateway(const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> argv{binary("maglev-gateway"), "--rig", rig_, "--port", "0"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    processes_[name] = std::make_unique<Process>(name, argv, work_dir_.string(),
                                                 (work_dir_ / (name + ".log")).string());
    const std::regex viewer(R"(viewer: +http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+))");
    std::string port;
    EXPECT_TRUE(wait_until(
        [&] {
          const std::string log = processes_.at(name)->log();
          std::smatch m;
          if (!std::regex_search(log, m, viewer)) return false;
          port = m[1];
          viewer_token_ = m[2];
          return true;
        },
        20))
        << processes_.at(name)->log();
    return port;
  }

  struct Response {
    int status = 0;
    std::string content_type, body;
  };
  static Response get(const std::string& port, const std::string& target) {
    net::io_context io;
    tcp::resolver resolver(io);
    beast::tcp_stream stream(io);
    stream.connect(resolver.resolve("127.0.0.1", port));
    http::request<http::empty_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1");
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    const auto type = res[http::field::content_type];
    return {static_cast<int>(res.result_int()), std::string(type.data(), type.size()), res.body()};
  }

  std::string viewer_token_;
};

TEST_F(GatewayRecordings, AViewerListsARealRecordingAndGetsItsSeriesDecimated) {
  levitate_and_settle();  // up the ramp and held at the operating gap
  ASSERT_FALSE(HasFailure());
  const std::filesystem::path recording = stop_and_get_recording();
  ASSERT_FALSE(recording.empty()) << logs();
  const std::string name = recording.filename().string();

  const std::string port =
      start_gateway("gateway", {"--recordings", recording.parent_path().string()});
  ASSERT_FALSE(HasFailure());
  EXPECT_EQ(get(port, "/api/recordings").status, 401) << "no token";
  const std::string token = "token=" + viewer_token_;
  const Response list = get(port, "/api/recordings?" + token);
  ASSERT_EQ(list.status, 200) << list.body;
  EXPECT_EQ(list.content_type, "application/json");
  const json rows = json::parse(list.body)["recordings"];
  ASSERT_EQ(rows.size(), 1u) << list.body;
  EXPECT_EQ(rows[0]["name"], name);
  EXPECT_FALSE(rows[0].contains("error")) << rows[0].dump();
  EXPECT_EQ(rows[0]["rig"], "ball");
  EXPECT_GT(rows[0]["ticks"].get<std::uint64_t>(), 2000u);

  const Response meta = get(port, "/api/recordings/" + name + "?" + token);
  ASSERT_EQ(meta.status, 200) << meta.body;
  const json m = json::parse(meta.body);
  EXPECT_EQ(m["signals"][0], "gap_m[0]");
  EXPECT_LT(m["t0_s"].get<double>(), m["t1_s"].get<double>());
  bool levitating = false;
  for (const auto& e : m["events"]) {
    EXPECT_TRUE(e["t_s"].is_number()) << e.dump();
    levitating =
        levitating || (e["kind_name"] == "state_change" &&
                       e["text"].get<std::string>().find("-> LEVITATING") != std::string::npos);
  }
  EXPECT_TRUE(levitating) << m["events"].dump(2);

  const Response series = get(port, "/api/recordings/" + name + "/series?width=200&" + token);
  ASSERT_EQ(series.status, 200) << series.body;
  EXPECT_EQ(series.content_type, "application/octet-stream");
  std::size_t signals = 0;
  const dashboard::PlotFrame frame = dashboard::decode_plot_frame(
      std::vector<std::uint8_t>(series.body.begin(), series.body.end()), signals);
  EXPECT_EQ(signals, 4u);
  EXPECT_LE(frame.buckets.size(), 200u);
  EXPECT_GT(frame.buckets.size(), 100u);
  EXPECT_TRUE(std::any_of(frame.buckets.begin(), frame.buckets.end(), [](const auto& b) {
    return std::abs(b.last[1] - 1.6e-3) < 1e-9;
  })) << "no bucket of the reference held at the operating gap";
  EXPECT_EQ(get(port, "/api/recordings/absent.mcap?" + token).status, 404);
  EXPECT_EQ(get(port, "/api/recordings/" + name + "/series?t0=x&" + token).status, 400);

  // A gateway without --recordings says how to get them.
  const std::string plain = start_gateway("gateway-plain", {});
  const Response none = get(plain, "/api/recordings?token=" + viewer_token_);
  EXPECT_EQ(none.status, 404);
  EXPECT_NE(none.body.find("--recordings DIR"), std::string::npos) << none.body;
}

}  // namespace
}  // namespace maglev::testing
