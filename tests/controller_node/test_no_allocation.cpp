// The 10 kHz path allocates nothing: ControllerHost::on_sample (with the real controllers) and
// CommandTrace::push are run under a global operator new that counts calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "controller_node/command_trace.h"
#include "host_test_util.h"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

// GCC flags free() in a replaced operator delete as mismatched with new; here both are ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace maglev::controller_node {
namespace {

TEST(NoAllocation, CounterSeesAllocations) {
  allocations = 0;
  counting = true;
  auto* p = new std::vector<int>(3);
  counting = false;
  delete p;
  EXPECT_GE(allocations.load(), 2);  // the vector and its storage: the hook is live
}

TEST(NoAllocation, HostAndTracePathDoNotAllocate) {
  for (const char* file : {"ball_pd.yaml", "ball_servo.yaml"}) {
    ControllerHost host(testing::shipped_controller(file), "c");
    auto trace = std::make_unique<CommandTrace>(host.key());
    std::vector<wire::PlantSample> samples;
    for (std::uint64_t k = 0; k < 200; ++k) {
      samples.push_back(testing::sample_at(k == 150 ? k + 3 : k, 1.6e-3 + 1e-7 * double(k % 7),
                                           k < 100 ? host.key() : 0));
    }
    samples[120].gap_m()[0] = std::nan("");  // the fault path too
    HostSnapshot snapshot;
    host.collect(snapshot);  // a pending histogram swap, served on the path under test
    allocations = 0;
    counting = true;
    for (const auto& s : samples) {
      if (const auto* c = host.on_sample(s, 0)) trace->push(*c);
    }
    counting = false;
    EXPECT_EQ(allocations.load(), 0) << file;
    EXPECT_GT(host.counters().commands_sent, 190u);
  }
}

}  // namespace
}  // namespace maglev::controller_node
