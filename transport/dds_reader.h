// Typed DataReader bound to a topic role's QoS profile.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "transport/matched_peers.h"
#include "transport/participant.h"
#include "transport/topics.h"

namespace maglev::transport {

/// The participant that wrote a sample (its writer's GUID prefix).
inline PeerOrigin writer_origin(const eprosima::fastdds::dds::SampleInfo& info) {
  PeerOrigin origin{};
  const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), origin.begin());
  return origin;
}

/// A typed reader for one topic. QoS comes from the "<role>_reader" profile. With a
/// callback, every valid sample is handed to it on the Fast DDS listener thread as
/// soon as it arrives (the way the 10 kHz path reads: no polling, no extra thread);
/// the message object is owned by the reader and reused, so the callback must copy
/// what it keeps. Without a callback, take() polls.
template <class PubSubType>
class Reader {
 public:
  using Message = typename PubSubType::type;
  using Callback = std::function<void(const Message&, const eprosima::fastdds::dds::SampleInfo&)>;
  /// Called when the liveliness of matched writers changes: (alive, not_alive) counts.
  using LivelinessCallback = std::function<void(int alive, int not_alive)>;

  Reader(Participant& participant, std::string_view topic_name, QosRole role,
         Callback on_message = {}, LivelinessCallback on_liveliness = {})
      : participant_(participant) {
    listener_.on_message = std::move(on_message);
    listener_.on_liveliness = std::move(on_liveliness);
    auto* topic =
        participant.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    const std::string profile = std::string(role_name(role)) + "_reader";
    reader_ = participant.create_reader(topic, profile, &listener_);
    if (reader_ == nullptr) {
      throw std::runtime_error("could not create DDS reader for " + std::string(topic_name) +
                               " with profile " + profile +
                               (participant.security_enabled()
                                    ? " (DDS Security: the permissions of " +
                                          participant.identity() +
                                          " do not allow reading it, or see above)"
                                    : std::string()));
    }
  }
  ~Reader() {
    reader_->set_listener(nullptr);
    participant_.delete_reader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes the next valid sample into `out`; false when none is waiting.
  bool take(Message& out, eprosima::fastdds::dds::SampleInfo* info_out = nullptr) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        if (info_out) *info_out = info;
        return true;
      }
    }
    return false;
  }

  int matched_writers() const { return listener_.matched.load(std::memory_order_relaxed); }

  bool wait_for_writers(int count, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched_writers() < count) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  /// The participants of the matched writers (e.g. to find which process a supervisor is).
  std::vector<MatchedPeers::GuidPrefix> matched_writer_participants() const {
    return listener_.peers.participants();
  }

  eprosima::fastdds::dds::DataReader* dds() const { return reader_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      if (!on_message) return;
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&message, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) on_message(message, info);
      }
    }
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
      peers.update(status.last_publication_handle, status.current_count_change);
      matched.store(status.current_count, std::memory_order_relaxed);
    }
    void on_liveliness_changed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
      if (on_liveliness) on_liveliness(status.alive_count, status.not_alive_count);
    }
    Callback on_message;
    LivelinessCallback on_liveliness;
    Message message;
    std::atomic<int> matched{0};
    MatchedPeers peers;
  };

  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace maglev::transport
