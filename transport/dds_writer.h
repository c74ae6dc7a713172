// Typed DataWriter bound to a topic role's QoS profile.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <stdexcept>
#include <string>
#include <thread>

#include "transport/matched_peers.h"
#include "transport/participant.h"
#include "transport/topics.h"

namespace maglev::transport {

/// A typed writer for one topic. QoS comes from the "<role>_writer" profile. For the
/// loop role (best effort, keep last 1) write() never blocks; for reliable roles it
/// may block up to the profile's max_blocking_time when the history is full, so the
/// 10 kHz path only writes loop topics and hands everything else to another thread.
template <class PubSubType>
class Writer {
 public:
  using Message = typename PubSubType::type;

  Writer(Participant& participant, std::string_view topic_name, QosRole role,
         DataSharing sharing = DataSharing::kAsProfile)
      : participant_(participant) {
    auto* topic =
        participant.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    const std::string profile = std::string(role_name(role)) + "_writer";
    eprosima::fastdds::dds::DataWriterQos qos;
    if (participant.publisher()->get_datawriter_qos_from_profile(profile, qos) ==
        ReturnCode_t::RETCODE_OK) {
      if (sharing == DataSharing::kOff) qos.data_sharing().off();
      writer_ = participant.create_writer(topic, qos, &listener_);
    }
    if (writer_ == nullptr) {
      throw std::runtime_error("could not create DDS writer for " + std::string(topic_name) +
                               " with profile " + profile +
                               (participant.security_enabled()
                                    ? " (DDS Security: the permissions of " +
                                          participant.identity() +
                                          " do not allow writing it, or see above)"
                                    : std::string()));
    }
  }
  ~Writer() { participant_.delete_writer(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes `message`; false if Fast DDS refused it (history full, not enabled) or
  /// threw. Fast DDS 2.9's shared-memory paths throw when a peer process died holding one
  /// of their interprocess mutexes (a SIGKILLed controller can do that); a plant must keep
  /// its loop and guard running through that, so the error is counted, never propagated.
  bool write(const Message& message) noexcept {
    bool written = false;
    try {
      written = writer_->write(const_cast<Message*>(&message));
    } catch (...) {
      written = false;
    }
    if (!written) write_errors_.fetch_add(1, std::memory_order_relaxed);
    return written;
  }

  /// Writes that Fast DDS refused or threw on (see write()).
  std::uint64_t write_errors() const { return write_errors_.load(std::memory_order_relaxed); }

  int matched_readers() const { return listener_.matched.load(std::memory_order_relaxed); }

  /// Waits until at least `count` readers matched; false on timeout.
  bool wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched_readers() < count) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  /// Waits until a reader of `participant` matched; false on timeout.
  bool wait_for_reader_of(const MatchedPeers::GuidPrefix& participant,
                          std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!listener_.peers.matched_with(participant)) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  /// Waits until every reliable reader acknowledged what was written (bounded).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    eprosima::fastrtps::Duration_t max_wait(static_cast<double>(timeout.count()) / 1000.0);
    return writer_->wait_for_acknowledgments(max_wait) == ReturnCode_t::RETCODE_OK;
  }

 private:
  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
      peers.update(status.last_subscription_handle, status.current_count_change);
      matched.store(status.current_count, std::memory_order_relaxed);
    }
    std::atomic<int> matched{0};
    MatchedPeers peers;
  };

  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> write_errors_{0};
};

}  // namespace maglev::transport
