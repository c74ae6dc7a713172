// Answering a plant sample as idl/PROTOCOL.md ("Answering a sample") says, without any DDS:
// seq rules, the sample checks, track before step, the command's fields, and the figures the
// status heartbeat reports.
#pragma once

#include <maglev.h>

#include <array>
#include <cstdint>
#include <mutex>
#include <string>

#include "ball_pd_law.h"

namespace raw_dds {

/// What the status heartbeat reports of the answering path (a copy, taken under a mutex).
struct AnswerFigures {
  std::uint32_t state = maglev::msg::CONTROLLER_STATE_STANDBY;
  bool tracking = false;
  bool shadow_ok = false;
  std::uint64_t samples_received = 0;
  std::uint64_t last_sample_seq = 0;
  std::uint64_t commands_sent = 0;  ///< written on controller/command
  std::uint64_t samples_skipped = 0;
  std::uint64_t samples_rejected = 0;
  std::uint64_t commands_withheld = 0;
  double last_voltage_v = 0.0;
  // compute_ns of the commands since the last take_figures()
  double compute_p50_ns = 0.0, compute_p99_ns = 0.0, compute_max_ns = 0.0;
};

/// One channel (the ball). answer() runs on the thread that delivers samples (a Fast DDS
/// listener); take_figures() on the status thread. The mutex between them is held for a few
/// stores per sample and one copy per status: no thread waits on it for long, and an example
/// gains more from being obviously right than from being lock-free.
class Answerer {
 public:
  Answerer(std::string id, const BallPdParameters& parameters);

  /// Fills `command` with the answer to `sample`, received at `received_ns` (CLOCK_MONOTONIC);
  /// false when none may be sent: a repeated seq, a sample this law cannot use, a non-finite
  /// result.
  bool answer(const maglev::msg::PlantSample& sample, std::int64_t received_ns,
              maglev::msg::VoltageCommand& command);
  /// The command of the last answer() was written (commands_sent counts only those).
  void sent();
  /// The figures now; the compute-time percentiles cover the commands since the last call.
  AnswerFigures take_figures();
  /// The figures now, the compute-time window left as it is.
  AnswerFigures figures() const;

  std::uint32_t key() const { return key_; }
  const std::string& id() const { return id_; }
  const BallPdLaw& law() const { return law_; }

 private:
  bool accept_seq(std::uint64_t seq);
  void reject();

  std::string id_;
  std::uint32_t key_;
  BallPdLaw law_;
  bool have_seq_ = false;

  mutable std::mutex mutex_;
  AnswerFigures figures_;
  static constexpr std::size_t kComputeWindow = 4096;  // > one status period at 10 kHz
  std::array<std::int64_t, kComputeWindow> compute_ns_{};
  std::size_t compute_count_ = 0;
};

/// CLOCK_MONOTONIC [ns]: compute_ns is measured on it.
std::int64_t monotonic_ns();

}  // namespace raw_dds
