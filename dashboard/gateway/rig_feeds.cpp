#include "dashboard/gateway/rig_feeds.h"

#include <spdlog/spdlog.h>

#include "transport/topics.h"

namespace maglev::dashboard {

RigFeeds::RigFeeds(transport::ParticipantConfig base, RigSet& rigs)
    : base_(std::move(base)), rigs_(rigs) {}

RigFeeds::~RigFeeds() {
  if (watch_handle_ >= 0) watcher_->unwatch_writers(watch_handle_);
  {
    std::lock_guard lock(queue_mutex_);
    stop_ = true;
  }
  queue_wake_.notify_all();
  if (adder_.joinable()) adder_.join();
  std::lock_guard lock(feeds_mutex_);
  while (!feeds_.empty()) feeds_.pop_back();  // each node before its participant
}

bool RigFeeds::add(const std::string& name) {
  std::lock_guard lock(feeds_mutex_);
  if (rigs_.contains(name)) return false;
  transport::ParticipantConfig config = base_;
  config.rig = name;
  Feed feed;
  feed.participant = std::make_unique<transport::Participant>(config);
  auto rig = std::make_shared<LiveRig>(name);
  feed.node = std::make_unique<GatewayNode>(*feed.participant, rig->feed);
  rig->on_message = [node = feed.node.get()](const LiveFeed::Client& c, const std::string& text) {
    node->on_client_message(c, text);
  };
  feeds_.push_back(std::move(feed));
  rigs_.add(std::move(rig));
  return true;
}

void RigFeeds::discover(std::function<void(const std::string&)> on_new) {
  on_new_ = std::move(on_new);
  if (feeds_.empty()) {
    transport::ParticipantConfig config = base_;
    config.rig = "";  // partition "rig/": no rig's, so it matches nothing
    config.name = base_.name + "-discovery";
    discovery_only_ = std::make_unique<transport::Participant>(config);
  }
  watcher_ = discovery_only_ ? discovery_only_.get() : feeds_.front().participant.get();
  adder_ = std::thread([this] { add_discovered(); });
  watch_handle_ = watcher_->watch_writers([this](const transport::WriterSeen& w) {
    if (w.topic != transport::topics::kPlantInfo) return;
    for (const auto& partition : w.partitions) {
      if (auto name = RigSet::rig_of_partition(partition); name && !rigs_.contains(*name)) {
        {
          std::lock_guard lock(queue_mutex_);
          queue_.push_back(*name);
        }
        queue_wake_.notify_one();
      }
    }
  });
}

void RigFeeds::add_discovered() {
  std::unique_lock lock(queue_mutex_);
  for (;;) {
    queue_wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    const std::string name = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    try {
      if (add(name)) on_new_(name);
    } catch (const std::exception& e) {
      // One rig the gateway cannot subscribe to costs that rig only, not the others.
      spdlog::error("rig '{}' discovered, but cannot be served: {}", name, e.what());
    }
    lock.lock();
  }
}

}  // namespace maglev::dashboard
