// The gateway's per-client view: a hello first, the newest state for a late client, plots in
// the client's own resolution, and a new hello when the rig's channel count changes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dashboard/gateway/frame_codec.h"
#include "dashboard/gateway/live_feed.h"

namespace maglev::dashboard {
namespace {

using nlohmann::json;

std::vector<LiveTick> ticks_of(std::uint64_t first, std::size_t n, std::size_t channels,
                               std::vector<double>& storage) {
  storage.assign(n * channels, 0.0);
  std::vector<LiveTick> out;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c) storage[i * channels + c] = 1e-3 * (c + 1);
    LiveTick t;
    t.seq = first + i;
    t.t_s = static_cast<double>(first + i) * 1e-4;
    t.channels = channels;
    t.gap_m = t.reference_m = t.coil_current_a = t.applied_voltage_v = &storage[i * channels];
    out.push_back(t);
  }
  return out;
}

json next_control(LiveFeed::Client& c) {
  auto n = c.outbox.take();
  return n.control ? json::parse(*n.control) : json();
}

TEST(LiveFeed, ALateClientStartsWithHelloAndTheNewestStateOnly) {
  LiveFeed feed;
  feed.broadcast(R"({"type":"state","state":"IDLE"})", "state");
  feed.broadcast(R"({"type":"state","state":"ARMED"})", "state");
  feed.broadcast(R"({"type":"event","text":"before you came"})");
  auto c = feed.connect(Role::kViewer);
  EXPECT_EQ(next_control(*c)["type"], "hello");
  const json state = next_control(*c);
  EXPECT_EQ(state["state"], "ARMED");
  EXPECT_TRUE(next_control(*c).is_null()) << "an old event replayed";
}

TEST(LiveFeed, EachClientGetsFramesInTheResolutionItAskedFor) {
  LiveFeed feed;
  auto coarse = feed.connect(Role::kViewer);
  auto fine = feed.connect(Role::kOperator);
  std::vector<double> storage;
  feed.add_ticks(ticks_of(0, 10, 2, storage));  // the first ticks: 2 channels, a new hello
  feed.set_view(coarse->id, 1.0, 10);           // 100 ms buckets
  feed.set_view(fine->id, 1.0, 1000);           // 1 ms buckets
  feed.add_ticks(ticks_of(10, 2000, 2, storage));
  feed.make_frames();
  const auto frame_of = [](LiveFeed::Client& c) {
    for (;;) {
      auto n = c.outbox.take();
      if (n.frame) {
        std::size_t signals = 0;
        auto f = decode_plot_frame(*n.frame, signals);
        EXPECT_EQ(signals, 8u);
        return f;
      }
      if (!n.control) return PlotFrame{};
    }
  };
  const PlotFrame a = frame_of(*coarse), b = frame_of(*fine);
  EXPECT_EQ(a.buckets.size(), 2u);    // [0, 0.1) s done, [0.1, 0.2) open
  EXPECT_EQ(b.buckets.size(), 199u);  // 1 ms buckets from 1 ms to 200 ms, but the open one
  EXPECT_FLOAT_EQ(b.buckets.back().max[4], 2e-3f) << "channel 1's gap";
}

TEST(LiveFeed, ARigWithAnotherChannelCountSaysHelloAgain) {
  LiveFeed feed;
  auto c = feed.connect(Role::kViewer);
  EXPECT_EQ(next_control(*c)["signals"].size(), 0u) << "no tick yet: no signals";
  std::vector<double> storage;
  feed.add_ticks(ticks_of(0, 10, 5, storage));
  const json again = next_control(*c);
  EXPECT_EQ(again["type"], "hello");
  EXPECT_EQ(again["signals"].size(), 20u);
  EXPECT_EQ(again["signals"][16], "gap_m[4]");
  feed.disconnect(c->id);
  EXPECT_EQ(feed.clients(), 0u);
}

}  // namespace
}  // namespace maglev::dashboard
