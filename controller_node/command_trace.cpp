#include "controller_node/command_trace.h"

namespace maglev::controller_node {

CommandTrace::CommandTrace(std::uint32_t controller_key) {
  batch_.controller_key(controller_key);
  batch_.commands().reserve(kBatch);
}

void CommandTrace::push(const wire::VoltageCommand& command) {
  staging_.command = command;
  staging_.dropped_before = pending_drops_;
  if (ring_.push(staging_)) {
    pending_drops_ = 0;
  } else {
    ++pending_drops_;
    dropped_total_.fetch_add(1, std::memory_order_relaxed);
  }
}

void CommandTrace::publish_batch(const Publish& publish) {
  if (batch_.commands().empty()) return;
  publish(batch_);
  batch_.commands().clear();
  batch_.dropped_before(0);
}

std::size_t CommandTrace::pump(const Publish& publish, bool flush) {
  std::size_t taken = 0;
  while (ring_.pop(popped_)) {
    ++taken;
    // A loss must sit right before a message's first command, or it could not be located.
    if (popped_.dropped_before > 0) publish_batch(publish);
    if (batch_.commands().empty()) batch_.dropped_before(popped_.dropped_before);
    batch_.commands().push_back(popped_.command);
    if (batch_.commands().size() == kBatch) publish_batch(publish);
  }
  if (flush) publish_batch(publish);
  return taken;
}

}  // namespace maglev::controller_node
