// maglev-gateway serving a real rig's recording for review over real HTTP: the lockstep ball
// levitates under the supervisor's recorder, the supervisor stops (the file is closed), and a
// gateway started with --recordings lists the file and sends its decimated series as a plot
// frame, to a viewer's token only. Without --recordings the endpoints say how to get them.
#include "dashboard/gateway/frame_codec.h"
#include "gateway_fixture.h"

namespace maglev::testing {
namespace {

using nlohmann::json;

class GatewayRecordings : public GatewayTest {};

TEST_F(GatewayRecordings, AViewerListsARealRecordingAndGetsItsSeriesDecimated) {
  levitate_and_settle();  // up the ramp and held at the operating gap
  ASSERT_FALSE(HasFailure());
  const std::filesystem::path recording = stop_and_get_recording();
  ASSERT_FALSE(recording.empty()) << logs();
  const std::string name = recording.filename().string();

  start_gateway({"--recordings", recording.parent_path().string()});
  ASSERT_FALSE(HasFailure());
  EXPECT_EQ(http_get("/api/recordings").status, 401) << "no token";
  const std::string token = "token=" + viewer_token_;
  const Response list = http_get("/api/recordings?" + token);
  ASSERT_EQ(list.status, 200) << list.body;
  EXPECT_EQ(list.content_type, "application/json");
  const json rows = json::parse(list.body)["recordings"];
  ASSERT_EQ(rows.size(), 1u) << list.body;
  EXPECT_EQ(rows[0]["name"], name);
  EXPECT_FALSE(rows[0].contains("error")) << rows[0].dump();
  EXPECT_EQ(rows[0]["rig"], "ball");
  EXPECT_GT(rows[0]["ticks"].get<std::uint64_t>(), 2000u);

  const Response meta = http_get("/api/recordings/" + name + "?" + token);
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

  const Response series = http_get("/api/recordings/" + name + "/series?width=200&" + token);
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
  EXPECT_EQ(http_get("/api/recordings/absent.mcap?" + token).status, 404);
  EXPECT_EQ(http_get("/api/recordings/" + name + "/series?t0=x&" + token).status, 400);

  // A gateway without --recordings says how to get them.
  start_gateway({}, "gateway-plain");  // now the gateway http_get() asks
  const Response none = http_get("/api/recordings?token=" + viewer_token_);
  EXPECT_EQ(none.status, 404);
  EXPECT_NE(none.body.find("--recordings DIR"), std::string::npos) << none.body;
}

}  // namespace
}  // namespace maglev::testing
