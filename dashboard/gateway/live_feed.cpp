#include "dashboard/gateway/live_feed.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "dashboard/gateway/frame_codec.h"

namespace maglev::dashboard {
namespace {
constexpr double kDefaultWindowS = 10.0;
constexpr int kDefaultWidthPx = 1000;
/// A slot's controller silent for this many ticks (2 s at 10 kHz) may give it to another.
constexpr std::uint64_t kSlotIdleTicks = 20000;
constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
}  // namespace

LiveFeed::LiveFeed(std::string rig, double hold_s)
    : rig_(std::move(rig)),
      hold_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(std::max(hold_s, 0.0)))),
      ring_(kHoldTicks) {
  ring_values_.assign(kHoldTicks * signals(), kNone);
}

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

std::vector<std::string> LiveFeed::live_signal_names(std::size_t channels) {
  std::vector<std::string> names = signal_names(channels);
  for (std::size_t s = 0; s < kCommandSlots; ++s) {
    for (std::size_t c = 0; c < channels; ++c) {
      names.push_back("command_v.slot" + std::to_string(s) + "[" + std::to_string(c) + "]");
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
                      {"signals", live_signal_names(channels_)}};
  return j.dump();
}

std::shared_ptr<LiveFeed::Client> LiveFeed::connect(Role role, std::vector<std::string> rigs) {
  auto c = std::make_shared<Client>();
  c->rigs = std::move(rigs);
  std::lock_guard lock(mutex_);
  c->id = next_id_++;
  c->role = role;
  c->decimator = std::make_unique<DisplayDecimator>(signals(), kDefaultWindowS / kDefaultWidthPx);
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
  it->second->decimator = std::make_unique<DisplayDecimator>(signals(), bucket_s);
}

void LiveFeed::set_channels(std::size_t channels) {
  // A rig with another channel count (the first trace, or a new plant): new signals for all.
  channels_ = channels;
  std::fill(ring_.begin(), ring_.end(), Held{});
  ring_values_.assign(kHoldTicks * signals(), kNone);
  ring_started_ = false;
  arrivals_.clear();
  for (auto& [id, c] : clients_) {
    c->decimator = std::make_unique<DisplayDecimator>(signals(), c->decimator->bucket_s());
    c->carried.clear();  // of the old signals
    c->outbox.put_control(hello(*c));
  }
}

float* LiveFeed::hold(std::uint64_t seq, Held*& entry) {
  if (!ring_started_) {
    ring_started_ = true;
    // Room for commands of ticks a little older than the first one seen.
    release_next_ = seq > kHoldTicks / 2 ? seq - kHoldTicks / 2 : 0;
  }
  if (seq < release_next_) return nullptr;
  if (seq >= release_next_ + kHoldTicks) release_until(seq - kHoldTicks + 1);
  const std::size_t i = seq % kHoldTicks;
  float* values = &ring_values_[i * signals()];
  if (!ring_[i].used) {
    ring_[i] = Held{seq, 0.0, true, false};
    std::fill(values, values + signals(), kNone);
  }
  entry = &ring_[i];
  return values;
}

void LiveFeed::release_until(std::uint64_t end_seq) {
  if (end_seq <= release_next_) return;
  // Past a jump of more than the ring, every held tick is older than end_seq.
  const std::uint64_t last = std::min(end_seq, release_next_ + kHoldTicks);
  for (std::uint64_t seq = release_next_; seq < last; ++seq) {
    Held& e = ring_[seq % kHoldTicks];
    if (!e.used || e.seq != seq) continue;
    if (e.has_plant) {
      const float* values = &ring_values_[(seq % kHoldTicks) * signals()];
      for (auto& [id, c] : clients_) c->decimator->add(seq, e.t_s, values);
    }
    e.used = false;
  }
  release_next_ = end_seq;
}

void LiveFeed::release_due(std::chrono::steady_clock::time_point now) {
  while (!arrivals_.empty() && now - arrivals_.front().second >= hold_) {
    release_until(arrivals_.front().first);
    arrivals_.pop_front();
  }
}

void LiveFeed::add_ticks(const std::vector<LiveTick>& ticks,
                         std::chrono::steady_clock::time_point now) {
  if (ticks.empty()) return;
  std::lock_guard lock(mutex_);
  if (ticks.back().channels != channels_) set_channels(ticks.back().channels);
  std::uint64_t end_seq = 0;
  for (const LiveTick& t : ticks) {
    if (t.channels != channels_) continue;
    if (ring_started_ && t.seq < release_next_) {
      // A restarted plant (its ticks count from 0 again): what is held goes out, then the ring
      // starts over at the new ticks.
      release_until(release_next_ + kHoldTicks);
      arrivals_.clear();
      ring_started_ = false;
    }
    Held* entry = nullptr;
    float* v = hold(t.seq, entry);
    if (v == nullptr) continue;
    entry->t_s = t.t_s;
    entry->has_plant = true;
    for (std::size_t ch = 0; ch < channels_; ++ch) {
      v[4 * ch + 0] = static_cast<float>(t.gap_m[ch]);
      v[4 * ch + 1] = static_cast<float>(t.reference_m[ch]);
      v[4 * ch + 2] = static_cast<float>(t.coil_current_a[ch]);
      v[4 * ch + 3] = static_cast<float>(t.applied_voltage_v[ch]);
    }
    end_seq = std::max(end_seq, t.seq + 1);
    newest_plant_seq_ = t.seq;
  }
  if (end_seq > 0) arrivals_.emplace_back(end_seq, now);
  release_due(now);
}

void LiveFeed::add_commands(const std::vector<LiveCommand>& commands) {
  if (commands.empty()) return;
  std::lock_guard lock(mutex_);
  for (const LiveCommand& c : commands) {
    // Before the first tick there is no plot; a command far ahead of the plant's trace is of a
    // plant that restarted under it (it would flush every held tick).
    if (!ring_started_ || channels_ == 0 || c.sample_seq > newest_plant_seq_ + kHoldTicks / 2) {
      ++commands_unplotted_;
      continue;
    }
    const int slot = slot_of(c.controller_key, c.sample_seq);
    Held* entry = nullptr;
    float* v = slot < 0 ? nullptr : hold(c.sample_seq, entry);
    if (v == nullptr) {
      ++commands_unplotted_;
      continue;
    }
    const std::size_t first = 4 * channels_ + static_cast<std::size_t>(slot) * channels_;
    for (std::size_t ch = 0; ch < std::min(c.channels, channels_); ++ch) {
      v[first + ch] = static_cast<float>(c.voltage_v[ch]);
    }
  }
}

int LiveFeed::slot_of(std::uint32_t key, std::uint64_t seq) {
  for (std::size_t s = 0; s < kCommandSlots; ++s) {
    if (slots_[s].bound && slots_[s].key == key) {
      slots_[s].last_seq = std::max(slots_[s].last_seq, seq);
      return static_cast<int>(s);
    }
  }
  // A free slot, or else the one whose controller has been silent longest, if long enough.
  std::size_t pick = 0;
  for (std::size_t s = 0; s < kCommandSlots; ++s) {
    if (!slots_[s].bound) {
      pick = s;
      break;
    }
    if (slots_[s].last_seq < slots_[pick].last_seq) pick = s;
  }
  if (slots_[pick].bound && slots_[pick].last_seq + kSlotIdleTicks >= seq) return -1;
  slots_[pick] = Slot{key, true, seq};
  announce_slots();
  return static_cast<int>(pick);
}

void LiveFeed::announce_slots() {
  nlohmann::json slots = nlohmann::json::array();
  for (std::size_t s = 0; s < kCommandSlots; ++s) {
    if (!slots_[s].bound) continue;
    const auto id = controller_ids_.find(slots_[s].key);
    slots.push_back({{"slot", s},
                     {"key", slots_[s].key},
                     {"controller", id == controller_ids_.end() ? "" : id->second}});
  }
  const std::string json = nlohmann::json{{"type", "command_slots"}, {"slots", slots}}.dump();
  latest_["command_slots"] = json;
  for (auto& [id, c] : clients_) c->outbox.put_control(json);
}

void LiveFeed::name_controller(std::uint32_t key, const std::string& id) {
  std::lock_guard lock(mutex_);
  auto& known = controller_ids_[key];
  if (known == id) return;
  known = id;
  for (const Slot& s : slots_) {
    if (s.bound && s.key == key) {
      announce_slots();
      return;
    }
  }
}

std::uint64_t LiveFeed::commands_unplotted() const {
  std::lock_guard lock(mutex_);
  return commands_unplotted_;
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

std::vector<std::shared_ptr<LiveFeed::Client>> LiveFeed::make_frames(
    std::chrono::steady_clock::time_point now) {
  std::vector<std::shared_ptr<Client>> ready;
  std::lock_guard lock(mutex_);
  release_due(now);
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
