#include "answerer.h"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "controller_key.h"

namespace raw_dds {

namespace msg = maglev::msg;

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Answerer::Answerer(std::string id, const BallPdParameters& parameters)
    : id_(std::move(id)), key_(controller_key(id_)), law_(parameters) {}

bool Answerer::accept_seq(std::uint64_t seq) {
  if (have_seq_) {
    const std::uint64_t last = figures_.last_sample_seq;
    if (seq == last) return false;  // answered already: two commands for one sample
    if (seq < last) {
      law_.reset();  // the plant restarted: the law's history is another run's
    } else if (seq > last + 1) {
      figures_.samples_skipped += seq - last - 1;
    }
  }
  have_seq_ = true;
  figures_.last_sample_seq = seq;
  return true;
}

void Answerer::reject() {
  ++figures_.samples_rejected;
  figures_.state = msg::CONTROLLER_STATE_FAULT;
  figures_.tracking = false;
  figures_.shadow_ok = false;
}

bool Answerer::answer(const msg::PlantSample& s, std::int64_t received_ns,
                      msg::VoltageCommand& command) {
  std::lock_guard lock(mutex_);
  ++figures_.samples_received;
  if (!accept_seq(s.seq())) return false;
  const double gap = s.gap_m()[0], reference = s.reference_m()[0], current = s.coil_current_a()[0],
               applied = s.applied_voltage_v()[0];
  if (s.channel_count() != 1 || !std::isfinite(gap) || !std::isfinite(reference) ||
      !std::isfinite(current) || !std::isfinite(applied)) {
    reject();
    return false;
  }
  const bool active = s.active_controller_key() == key_;
  const bool driven =
      s.plant_mode() == msg::PLANT_MODE_LEVITATE || s.plant_mode() == msg::PLANT_MODE_LAND;
  law_.track(applied, driven, active);
  const double voltage = law_.step(gap, reference, current);
  if (!std::isfinite(voltage)) {
    ++figures_.commands_withheld;
    law_.reset();
    reject();
    return false;
  }
  figures_.state = active ? msg::CONTROLLER_STATE_ACTIVE : msg::CONTROLLER_STATE_STANDBY;
  figures_.tracking = true;
  figures_.shadow_ok = voltage >= law_.voltage_min_v() && voltage <= law_.voltage_max_v();
  figures_.last_voltage_v = voltage;

  command.sample_seq(s.seq());
  command.controller_key(key_);
  command.channel_count(1);
  command.voltage_v().fill(0.0);
  command.voltage_v()[0] = voltage;
  command.flags((active ? msg::COMMAND_FLAG_ACTIVE : 0u) | msg::COMMAND_FLAG_TRACKING);
  command.reserved(0);
  const std::int64_t compute_ns = monotonic_ns() - received_ns;
  command.compute_ns(compute_ns);
  if (compute_count_ < kComputeWindow) compute_ns_[compute_count_++] = compute_ns;
  return true;
}

void Answerer::sent() {
  std::lock_guard lock(mutex_);
  ++figures_.commands_sent;
}

AnswerFigures Answerer::take_figures() {
  std::lock_guard lock(mutex_);
  if (compute_count_ > 0) {
    const auto begin = compute_ns_.begin(), end = begin + static_cast<long>(compute_count_);
    auto at = [&](double q) {
      const auto nth = begin + static_cast<long>(q * static_cast<double>(compute_count_ - 1));
      std::nth_element(begin, nth, end);
      return static_cast<double>(*nth);
    };
    figures_.compute_p50_ns = at(0.50);
    figures_.compute_p99_ns = at(0.99);
    figures_.compute_max_ns = static_cast<double>(*std::max_element(begin, end));
    compute_count_ = 0;
  }
  return figures_;
}

AnswerFigures Answerer::figures() const {
  std::lock_guard lock(mutex_);
  return figures_;
}

}  // namespace raw_dds
