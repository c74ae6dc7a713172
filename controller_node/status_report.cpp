#include "controller_node/status_report.h"

#include <algorithm>

namespace maglev::controller_node {
namespace {

std::string bounded(const std::string& text, std::size_t max_length) {
  return text.size() <= max_length ? text : text.substr(0, max_length);
}

}  // namespace

void fill_status(const ControllerHost& host, const std::string& description,
                 const HostSnapshot& snapshot, wire::ControllerStatus& status) {
  status.controller_id(bounded(host.id(), 31));
  status.controller_key(host.key());
  status.kind(bounded(std::string(host.controller().kind()), 31));
  status.state(static_cast<std::uint32_t>(snapshot.state));
  status.tracking(snapshot.tracking);
  status.shadow_ok(snapshot.shadow_ok);
  status.last_sample_seq(snapshot.counters.last_sample_seq);
  status.commands_sent(snapshot.counters.commands_sent);
  status.samples_skipped(snapshot.counters.samples_skipped);
  for (std::size_t c = 0; c < core::kMaxChannels; ++c) {
    status.last_voltage_v()[c] = snapshot.last_voltage_v[c];
  }
  status.channel_count(static_cast<std::uint32_t>(host.controller().channel_count()));
  status.compute_p50_ns(snapshot.compute_p50_ns);
  status.compute_p99_ns(snapshot.compute_p99_ns);
  status.compute_max_ns(snapshot.compute_max_ns);
  status.voltage_min_v(host.controller().voltage_limits().min_v);
  status.voltage_max_v(host.controller().voltage_limits().max_v);
  status.description(bounded(description, 255));
}

std::string describe_events(std::uint32_t events, const HostSnapshot& snapshot) {
  const HostCounters& n = snapshot.counters;
  std::string text;
  auto add = [&](std::uint32_t bit, const std::string& what) {
    if ((events & bit) != 0) text += (text.empty() ? "" : "; ") + what;
  };
  add(kEventSeqGap, "samples missing on plant/sample (" + std::to_string(n.samples_skipped) +
                        " skipped in total)");
  add(kEventDuplicate,
      "duplicate samples not answered (" + std::to_string(n.samples_duplicate) + " in total)");
  add(kEventPlantRestart, "plant seq went backwards: controller reset (" +
                              std::to_string(n.plant_restarts) + " restarts)");
  add(kEventInputNotFinite, "samples with non-finite values rejected (" +
                                std::to_string(n.samples_rejected) + " rejected in total)");
  add(kEventOutputNotFinite,
      "controller produced a non-finite voltage: command withheld, "
      "controller reset (" +
          std::to_string(n.commands_withheld) + " withheld in total)");
  add(kEventChannelMismatch, "sample channel count differs from the controller's (" +
                                 std::to_string(n.samples_rejected) + " rejected in total)");
  add(kEventLawThrew, "FAULT: the law threw (" + snapshot.fault_detail +
                          "); this controller answers no more samples, restart it");
  add(kEventOverBudget,
      "FAULT: " + snapshot.fault_detail + "; this controller answers no more samples, restart it");
  add(kEventLawAllocated, "FAULT: " + snapshot.fault_detail +
                              " (--check-allocations); this controller answers no more samples");
  add(kEventLawStuck, "FAULT: a step has been running for " +
                          std::to_string(snapshot.stuck_for_ns / 1'000'000) +
                          " ms; the plant's guard holds and then lands without it");
  return text;
}

}  // namespace maglev::controller_node
