// Every command reaches controller/trace in batches of TRACE_BATCH, and a ring overflow is
// reported in dropped_before right where the commands are missing.
#include <gtest/gtest.h>

#include <vector>

#include "controller_node/command_trace.h"

namespace maglev::controller_node {
namespace {

wire::VoltageCommand command(std::uint64_t seq) {
  wire::VoltageCommand c;
  c.sample_seq(seq);
  c.voltage_v()[0] = 0.001 * static_cast<double>(seq);
  return c;
}

struct Collected {
  std::vector<wire::ControllerTrace> messages;
  CommandTrace::Publish publish() {
    return [this](const wire::ControllerTrace& m) { messages.push_back(m); };
  }
};

TEST(CommandTrace, BatchesEveryCommandInOrder) {
  auto trace = std::make_unique<CommandTrace>(42);
  Collected out;
  for (std::uint64_t k = 1; k <= 250; ++k) trace->push(command(k));
  EXPECT_EQ(trace->pump(out.publish(), false), 250u);
  ASSERT_EQ(out.messages.size(), 2u);  // the partial batch waits
  trace->pump(out.publish(), true);
  ASSERT_EQ(out.messages.size(), 3u);
  std::uint64_t next = 1;
  for (const auto& m : out.messages) {
    EXPECT_EQ(m.controller_key(), 42u);
    EXPECT_EQ(m.dropped_before(), 0u);
    for (const auto& c : m.commands()) EXPECT_EQ(c.sample_seq(), next++);
  }
  EXPECT_EQ(out.messages[0].commands().size(), 100u);
  EXPECT_EQ(out.messages[2].commands().size(), 50u);
  EXPECT_EQ(next, 251u);
}

TEST(CommandTrace, OverflowIsCountedWhereTheGapIs) {
  auto trace = std::make_unique<CommandTrace>(7);
  Collected out;
  const std::uint64_t capacity = CommandTrace::kRingCapacity;
  for (std::uint64_t k = 1; k <= capacity + 10; ++k) trace->push(command(k));
  EXPECT_EQ(trace->dropped_total(), 10u);
  trace->pump(out.publish(), true);
  trace->push(command(capacity + 11));
  trace->pump(out.publish(), true);
  const auto& last = out.messages.back();
  ASSERT_EQ(last.commands().size(), 1u);
  EXPECT_EQ(last.commands()[0].sample_seq(), capacity + 11);
  EXPECT_EQ(last.dropped_before(), 10u);  // seqs capacity+1 … capacity+10 are missing before it
  std::uint64_t total = 0;
  for (const auto& m : out.messages) total += m.commands().size();
  EXPECT_EQ(total, capacity + 1);
}

}  // namespace
}  // namespace maglev::controller_node
