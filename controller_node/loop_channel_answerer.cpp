#include "controller_node/loop_channel_answerer.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "transport/loop_clock.h"
#include "transport/loop_wire.h"

namespace maglev::controller_node {

namespace {
constexpr std::int64_t kWaitNs = 50'000'000;           // how often the thread looks at stop_
constexpr std::int64_t kSilenceCheckNs = 500'000'000;  // no sample this long: is the plant gone?
constexpr auto kLookEvery = std::chrono::milliseconds(200);
}  // namespace

LoopChannelAnswerer::LoopChannelAnswerer(int domain, std::string rig, Answer answer,
                                         std::function<void()> on_attached, std::int64_t slice_ns,
                                         std::array<std::uint8_t, 12> origin)
    : domain_(domain),
      rig_(std::move(rig)),
      answer_(std::move(answer)),
      on_attached_(std::move(on_attached)),
      slice_ns_(slice_ns),
      origin_(origin) {
  try_attach();
  thread_ = std::thread([this] { run(); });
}

LoopChannelAnswerer::~LoopChannelAnswerer() { stop(); }

void LoopChannelAnswerer::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

bool LoopChannelAnswerer::try_attach() {
  std::string why;
  client_ = transport::LoopChannelClient::open(domain_, rig_, &why);
  if (!client_) {
    if (!announced_) {
      spdlog::info("loop channel: no plant of this rig on this host yet ({})", why);
      announced_ = true;
    }
    return false;
  }
  spdlog::info("loop channel: answering plant_server pid {} through {}", client_->plant_pid(),
               client_->path());
  attachments_.fetch_add(1, std::memory_order_relaxed);
  const bool first = !attached_.exchange(true, std::memory_order_acq_rel);
  if (first && on_attached_) on_attached_();
  return true;
}

void LoopChannelAnswerer::run() {
  if (slice_ns_ > 0) {
    if (const std::string problem = transport::set_thread_slice(slice_ns_); !problem.empty()) {
      spdlog::warn("loop channel: {}", problem);
    }
  }
  transport::LoopSample in;
  ::maglev::msg::PlantSample sample;
  transport::LoopCommand out;
  bool active = false;  // as the newest sample names this controller (key from its answers)
  std::uint32_t key = 0;
  std::int64_t last_sample_ns = transport::monotonic_ns();
  while (!stop_.load(std::memory_order_acquire)) {
    if (!client_) {
      std::this_thread::sleep_for(kLookEvery);
      if (try_attach()) last_sample_ns = transport::monotonic_ns();
      continue;
    }
    // Whoever waited as the active controller wakes the shadows after answering, also when the
    // sample made another one active (a switch): that one is still among the shadows then.
    const bool waited_as_active = active;
    if (!client_->next_sample(in, kWaitNs, waited_as_active)) {
      if (transport::monotonic_ns() - last_sample_ns > kSilenceCheckNs && client_->plant_gone()) {
        spdlog::warn("loop channel: plant_server pid {} is gone; looking for its successor",
                     client_->plant_pid());
        client_.reset();
        announced_ = true;  // the next attempt's failure needs no second line
      }
      continue;
    }
    const std::int64_t received_ns = transport::monotonic_ns();
    last_sample_ns = received_ns;
    transport::to_wire_sample(in, sample);
    const ::maglev::msg::VoltageCommand* command = answer_(sample, received_ns);
    if (command == nullptr) {
      if (waited_as_active) client_->wake_shadows();
      active = key != 0 && in.active_controller_key == key;
      continue;
    }
    key = command->controller_key();
    active = in.active_controller_key == key;
    out.controller_key = command->controller_key();
    out.channel_count = static_cast<std::int32_t>(command->channel_count());
    out.sample_seq = command->sample_seq();
    out.compute_ns = command->compute_ns();
    out.flags = command->flags();
    out.origin = origin_;
    out.voltage_v = command->voltage_v();
    out.received_ns = transport::monotonic_ns();
    if (!client_->post(out)) post_failures_.fetch_add(1, std::memory_order_relaxed);
    if (waited_as_active) client_->wake_shadows();
  }
}

}  // namespace maglev::controller_node
