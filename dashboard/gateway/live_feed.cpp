#include "dashboard/gateway/live_feed.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "dashboard/gateway/frame_codec.h"

namespace maglev::dashboard {
namespace {
constexpr double kDefaultWindowS = 10.0;
constexpr int kDefaultWidthPx = 1000;
}  // namespace

LiveFeed::LiveFeed(std::string rig) : rig_(std::move(rig)) {}

std::vector<std::string> LiveFeed::signal_names(std::size_t channels) {
  std::vector<std::string> names;
  for (std::size_t c = 0; c < channels; ++c) {
    const std::string i = "[" + std::to_string(c) + "]";
    for (const char* what : {"gap_m", "reference_m", "coil_current_a", "applied_voltage_v"}) {
      names.push_back(what + i);
    }
  }
  return names;
}

std::string LiveFeed::hello(const Client& c) const {
  nlohmann::json j = {{"type", "hello"},
                      {"client", c.id},
                      {"role", c.role == Role::kOperator ? "operator" : "viewer"},
                      {"rig", rig_},
                      {"rigs", c.rigs.empty() ? std::vector<std::string>{rig_} : c.rigs},
                      {"signals", signal_names(channels_)}};
  return j.dump();
}

std::shared_ptr<LiveFeed::Client> LiveFeed::connect(Role role, std::vector<std::string> rigs) {
  auto c = std::make_shared<Client>();
  c->rigs = std::move(rigs);
  std::lock_guard lock(mutex_);
  c->id = next_id_++;
  c->role = role;
  c->decimator = std::make_unique<DisplayDecimator>(4 * std::max<std::size_t>(channels_, 1),
                                                    kDefaultWindowS / kDefaultWidthPx);
  c->outbox.put_control(hello(*c));
  for (const auto& [key, json] : latest_) c->outbox.put_control(json);
  clients_[c->id] = c;
  return c;
}

void LiveFeed::disconnect(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  clients_.erase(id);
}

void LiveFeed::set_view(std::uint64_t id, double window_s, int width_px) {
  std::lock_guard lock(mutex_);
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  window_s = std::clamp(window_s, 0.01, 3600.0);
  width_px = std::clamp(width_px, 10, 10000);
  const double bucket_s = window_s / width_px;
  // The same view again (a browser re-announcing after a reconnect or a layout change) keeps
  // the open bucket: a new decimator would drop the ticks gathered in it.
  if (it->second->decimator->bucket_s() == bucket_s) return;
  auto flushed = it->second->decimator->take(true);
  auto& carried = it->second->carried;
  carried.insert(carried.end(), std::make_move_iterator(flushed.begin()),
                 std::make_move_iterator(flushed.end()));
  it->second->decimator =
      std::make_unique<DisplayDecimator>(4 * std::max<std::size_t>(channels_, 1), bucket_s);
}

void LiveFeed::add_ticks(const std::vector<LiveTick>& ticks) {
  if (ticks.empty()) return;
  std::lock_guard lock(mutex_);
  const std::size_t channels = ticks.back().channels;
  if (channels != channels_) {
    // A rig with another channel count (the first trace, or a new plant): new signals for all.
    channels_ = channels;
    for (auto& [id, c] : clients_) {
      c->decimator = std::make_unique<DisplayDecimator>(4 * std::max<std::size_t>(channels_, 1),
                                                        c->decimator->bucket_s());
      c->carried.clear();  // of the old signals
      c->outbox.put_control(hello(*c));
    }
  }
  scratch_.resize(4 * channels_);
  for (const LiveTick& t : ticks) {
    if (t.channels != channels_) continue;
    for (std::size_t ch = 0; ch < channels_; ++ch) {
      scratch_[4 * ch + 0] = static_cast<float>(t.gap_m[ch]);
      scratch_[4 * ch + 1] = static_cast<float>(t.reference_m[ch]);
      scratch_[4 * ch + 2] = static_cast<float>(t.coil_current_a[ch]);
      scratch_[4 * ch + 3] = static_cast<float>(t.applied_voltage_v[ch]);
    }
    for (auto& [id, c] : clients_) c->decimator->add(t.seq, t.t_s, scratch_.data());
  }
}

void LiveFeed::broadcast(const std::string& json, const std::string& latest_key) {
  std::lock_guard lock(mutex_);
  if (!latest_key.empty()) latest_[latest_key] = json;
  for (auto& [id, c] : clients_) c->outbox.put_control(json);
}

void LiveFeed::send_to(std::uint64_t id, const std::string& json) {
  std::lock_guard lock(mutex_);
  if (const auto it = clients_.find(id); it != clients_.end()) it->second->outbox.put_control(json);
}

std::vector<std::shared_ptr<LiveFeed::Client>> LiveFeed::make_frames() {
  std::vector<std::shared_ptr<Client>> ready;
  std::lock_guard lock(mutex_);
  for (auto& [id, c] : clients_) {
    PlotFrame frame;
    frame.buckets = std::move(c->carried);
    c->carried.clear();
    auto fresh = c->decimator->take();
    frame.buckets.insert(frame.buckets.end(), std::make_move_iterator(fresh.begin()),
                         std::make_move_iterator(fresh.end()));
    if (!frame.buckets.empty()) {
      frame.frame_seq = ++c->frames;
      frame.dropped_before = c->outbox.frames_dropped();
      std::vector<std::uint8_t> bytes;
      encode_plot_frame(frame, c->decimator->signals(), bytes);
      c->outbox.put_frame(std::move(bytes));
    }
    ready.push_back(c);
  }
  return ready;
}

std::uint64_t LiveFeed::frames_dropped() const {
  std::lock_guard lock(mutex_);
  std::uint64_t n = 0;
  for (const auto& [id, c] : clients_) n += c->outbox.frames_dropped();
  return n;
}

std::size_t LiveFeed::clients() const {
  std::lock_guard lock(mutex_);
  return clients_.size();
}

std::string LiveFeed::latest(const std::string& latest_key) const {
  std::lock_guard lock(mutex_);
  const auto it = latest_.find(latest_key);
  return it == latest_.end() ? std::string() : it->second;
}

}  // namespace maglev::dashboard
