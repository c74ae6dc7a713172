// The 10 kHz path allocates nothing: ControllerHost::on_sample (with the real controllers) and
// CommandTrace::push run under LimitMalloc, which sees malloc (Eigen) as well as operator new.
#include <gtest/gtest.h>

#include <cmath>

#include "controller_node/command_trace.h"
#include "host_test_util.h"
#include "tests/common/limit_malloc.h"

namespace maglev::controller_node {
namespace {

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
    {
      SCOPED_TRACE(file);
      maglev::testing::LimitMalloc guard;
      for (const auto& s : samples) {
        if (const auto* c = host.on_sample(s, 0)) trace->push(*c);
      }
    }
    EXPECT_GT(host.counters().commands_sent, 190u);
  }
}

}  // namespace
}  // namespace maglev::controller_node
