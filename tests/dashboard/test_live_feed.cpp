// The gateway's per-client view: a hello first, the newest state for a late client, plots in
// the client's own resolution, a new hello when the rig's channel count changes, and each
// controller's own commands joined to the plant's ticks they answer.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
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
        EXPECT_EQ(signals, 16u) << "4 plant signals and 4 command slots, 2 channels";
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
  EXPECT_EQ(again["signals"].size(), 40u);
  EXPECT_EQ(again["signals"][16], "gap_m[4]");
  EXPECT_EQ(again["signals"][20], "command_v.slot0[0]") << "the commands after the plant's";
  EXPECT_EQ(again["signals"][39], "command_v.slot3[4]");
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

std::vector<LiveCommand> commands_of(std::uint32_t key, std::uint64_t first, std::size_t n,
                                     const double* voltage_v) {
  std::vector<LiveCommand> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back({first + i, key, 1, voltage_v});
  return out;
}

std::vector<PlotFrame> frames_of(LiveFeed::Client& c, std::vector<json>* controls = nullptr) {
  std::vector<PlotFrame> frames;
  for (auto n = c.outbox.take(); n.frame || n.control; n = c.outbox.take()) {
    if (n.control && controls) controls->push_back(json::parse(*n.control));
    if (!n.frame) continue;
    std::size_t signals = 0;
    frames.push_back(decode_plot_frame(*n.frame, signals));
  }
  return frames;
}

constexpr std::uint32_t kServo = 0x08ad2ce2, kPd = 0x4d4e53d1;

TEST(LiveFeed, EachControllersCommandIsPlottedBesideTheTickItAnswers) {
  using namespace std::chrono_literals;
  LiveFeed feed("ball", 0.1);
  auto c = feed.connect(Role::kViewer);
  std::vector<double> storage;
  const auto t0 = std::chrono::steady_clock::now();
  feed.add_ticks(ticks_of(0, 300, 1, storage), t0);
  feed.set_view(c->id, 0.1, 10);  // 10 ms buckets of 100 ticks
  const double servo_v = 2.5, pd_v = -1.25;
  feed.name_controller(kServo, "servo");
  feed.add_commands(commands_of(kServo, 0, 300, &servo_v));  // after the ticks, within the hold
  feed.add_commands(commands_of(kPd, 150, 150, &pd_v));      // a controller that came later
  feed.name_controller(kPd, "pd");
  feed.make_frames(t0 + 50ms);
  std::vector<json> controls;
  EXPECT_TRUE(frames_of(*c, &controls).empty()) << "the ticks left before their hold was over";
  std::vector<Bucket> buckets;
  const auto collect = [&] {
    for (const auto& f : frames_of(*c, &controls)) {
      buckets.insert(buckets.end(), f.buckets.begin(), f.buckets.end());
    }
  };
  feed.make_frames(t0 + 150ms);
  collect();
  feed.add_ticks(ticks_of(300, 100, 1, storage), t0 + 150ms);  // closes the bucket of 200..299
  feed.make_frames(t0 + 300ms);
  collect();
  ASSERT_EQ(buckets.size(), 3u);
  const std::size_t slot0 = 4, slot1 = 5;  // 1 channel: the plant's 4 signals, then the slots'
  for (const Bucket& b : buckets) {
    EXPECT_FLOAT_EQ(b.min[slot0], 2.5f) << "servo's command at " << b.t0_s << " s";
    EXPECT_FLOAT_EQ(b.max[slot0], 2.5f);
    EXPECT_FLOAT_EQ(b.last[3], 1e-3f) << "the plant's applied voltage stays where it was";
  }
  EXPECT_TRUE(std::isnan(buckets[0].max[slot1])) << "pd answered nothing before tick 150";
  EXPECT_FLOAT_EQ(buckets[1].min[slot1], -1.25f) << "ticks 100..199: pd from 150 on";
  EXPECT_FLOAT_EQ(buckets[2].last[slot1], -1.25f);
  EXPECT_EQ(feed.commands_unplotted(), 0u);
  // The slots are announced with their controllers' ids, also to a client that comes later.
  json slots;
  for (const auto& m : controls) {
    if (m["type"] == "command_slots") slots = m["slots"];
  }
  ASSERT_EQ(slots.size(), 2u) << slots;
  EXPECT_EQ(slots[0]["controller"], "servo");
  EXPECT_EQ(slots[1]["controller"], "pd");
  EXPECT_EQ(slots[1]["slot"], 1);
  EXPECT_EQ(json::parse(feed.latest("command_slots"))["slots"], slots);
}

TEST(LiveFeed, ACommandLaterThanItsTicksHoldIsCountedNotPlotted) {
  using namespace std::chrono_literals;
  LiveFeed feed("ball", 0.1);
  auto c = feed.connect(Role::kViewer);
  std::vector<double> storage;
  const auto t0 = std::chrono::steady_clock::now();
  feed.add_ticks(ticks_of(0, 100, 1, storage), t0);
  feed.make_frames(t0 + 100ms);  // released
  const double v = 1.0;
  feed.add_commands(commands_of(kServo, 0, 100, &v));
  EXPECT_EQ(feed.commands_unplotted(), 100u);
  // Without a hold, a command is plotted only if it came before its tick.
  LiveFeed eager;
  eager.add_ticks(ticks_of(0, 10, 1, storage));
  eager.add_commands(commands_of(kServo, 10, 10, &v));
  eager.add_commands(commands_of(kServo, 0, 10, &v));
  EXPECT_EQ(eager.commands_unplotted(), 10u);
}

TEST(LiveFeed, AFifthControllerTakesTheSlotOfOneSilentForTwoSeconds) {
  LiveFeed feed("ball", 0.1);
  auto c = feed.connect(Role::kViewer);
  std::vector<double> storage;
  const auto t0 = std::chrono::steady_clock::now();
  feed.add_ticks(ticks_of(0, 100, 1, storage), t0);
  const double v = 1.0;
  for (std::uint32_t key = 1; key <= 4; ++key) feed.add_commands(commands_of(key, 0, 100, &v));
  feed.add_commands(commands_of(5, 50, 1, &v));
  EXPECT_EQ(feed.commands_unplotted(), 1u) << "four slots, four controllers talking";
  feed.add_commands(commands_of(2, 100, 1, &v));  // key 2 spoke last, at tick 100
  for (std::uint64_t first = 100; first < 20200; first += 100) {
    feed.add_ticks(ticks_of(first, 100, 1, storage), t0);
  }
  feed.add_commands(commands_of(5, 20150, 1, &v));
  EXPECT_EQ(feed.commands_unplotted(), 1u);
  const json slots = json::parse(feed.latest("command_slots"))["slots"];
  ASSERT_EQ(slots.size(), 4u);
  EXPECT_EQ(slots[0]["key"], 5u) << "slot 0's controller (key 1) fell silent first: " << slots;
  EXPECT_EQ(slots[1]["key"], 2u);
}

TEST(LiveFeed, ARestartedPlantIsPlottedFromItsFirstTick) {
  LiveFeed feed("ball", 0.1);
  auto c = feed.connect(Role::kViewer);
  feed.set_view(c->id, 0.1, 10);
  std::vector<double> storage;
  const auto t0 = std::chrono::steady_clock::now();
  feed.add_ticks(ticks_of(50000, 300, 1, storage), t0);
  feed.add_ticks(ticks_of(0, 300, 1, storage), t0);  // the plant restarted: ticks from 0
  feed.make_frames(t0 + std::chrono::seconds(1));
  std::vector<double> starts_s;
  for (const auto& f : frames_of(*c)) {
    for (const auto& b : f.buckets) starts_s.push_back(b.t0_s);
  }
  // The old run's held ticks went out first (5.00 s to 5.03 s), then the new run's.
  ASSERT_EQ(starts_s.size(), 5u);
  const double want_s[] = {5.0, 5.01, 5.02, 0.0, 0.01};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(starts_s[i], want_s[i], 1e-9) << i;
}

}  // namespace
}  // namespace maglev::dashboard
