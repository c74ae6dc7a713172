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
  // Each first carries the default view's bucket of the ten ticks before its own view.
  EXPECT_EQ(a.buckets.size(), 1u + 2u);    // [0, 0.1) s done, [0.1, 0.2) open
  EXPECT_EQ(b.buckets.size(), 1u + 199u);  // 1 ms buckets from 1 ms to 200 ms, but the open one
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

TEST(LiveFeed, TheSameViewAnnouncedAgainLosesNoTick) {
  LiveFeed feed;
  auto c = feed.connect(Role::kViewer);
  std::vector<double> storage;
  feed.add_ticks(ticks_of(0, 10, 1, storage));
  feed.set_view(c->id, 1.0, 100);  // 10 ms buckets of 100 ticks
  feed.add_ticks(ticks_of(10, 150, 1, storage));
  feed.set_view(c->id, 1.0, 100);  // again (a reconnect, a layout change): the open bucket stays
  feed.add_ticks(ticks_of(160, 240, 1, storage));
  feed.make_frames();
  std::vector<Bucket> buckets;
  for (auto n = c->outbox.take(); n.frame || n.control; n = c->outbox.take()) {
    if (!n.frame) continue;
    std::size_t signals = 0;
    const auto f = decode_plot_frame(*n.frame, signals);
    buckets.insert(buckets.end(), f.buckets.begin(), f.buckets.end());
  }
  ASSERT_EQ(buckets.size(), 3u);  // ticks 0-99, 100-199, 200-299 done; 300-399 open
  EXPECT_EQ(buckets.front().first_seq, 0u) << "10 ms is also the default view: nothing restarted";
  EXPECT_EQ(buckets.back().last_seq, 299u) << "ticks 100..199 span the re-announcement";
}

TEST(LiveFeed, ANewViewLosesNoTickEither) {
  LiveFeed feed;
  auto c = feed.connect(Role::kViewer);
  std::vector<double> storage;
  feed.add_ticks(ticks_of(0, 150, 1, storage));  // 10 ms buckets (the default view)
  feed.set_view(c->id, 1.0, 50);                 // 20 ms buckets from now on
  feed.add_ticks(ticks_of(150, 250, 1, storage));
  feed.make_frames();
  std::size_t signals = 0;
  PlotFrame frame;
  for (auto n = c->outbox.take(); n.frame || n.control; n = c->outbox.take()) {
    if (n.frame) frame = decode_plot_frame(*n.frame, signals);
  }
  // The old view's buckets (0-99, and 100-149 flushed), then the new one's (150-199).
  ASSERT_EQ(frame.buckets.size(), 3u);
  EXPECT_EQ(frame.first_tick, 0u);
  EXPECT_EQ(frame.last_tick, 199u);
  EXPECT_DOUBLE_EQ(frame.buckets[1].t0_s, 0.01);
}

}  // namespace
}  // namespace maglev::dashboard
