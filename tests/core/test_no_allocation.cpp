// The 10 kHz path must not allocate: advance(), measure(), step() and track() run under
// LimitMalloc, which sees malloc (Eigen) as well as operator new.
#include <gtest/gtest.h>

#include <array>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/servo_state_feedback.h"
#include "tests/common/limit_malloc.h"

namespace maglev::core {
namespace {

TEST(RealTimePath, AllocatesNothing) {
  BallPlant plant;
  plant.reset_to_rest();
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  PdController pd(design_ball_pd(BallParameters{}));
  std::array<Controller*, 2> controllers{&pd, &servo};
  std::array<double, 1> command{0.0};
  std::array<double, 1> applied{0.0};
  PlantSignals s;
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 20000; ++k) {
      plant.measure(s);
      s.seq = static_cast<std::uint64_t>(k);
      s.reference_m[0] = k < 10000 ? 3.0e-3 - 1.4e-3 * k / 10000.0 : 1.6e-3;
      s.applied_voltage_v[0] = applied[0];
      for (Controller* c : controllers) {
        c->track(s);
        c->step(s, command);
      }
      plant.advance(applied, 1e-4);
      applied = command;  // the servo (last) is active
    }
  }
  EXPECT_FALSE(plant.is_landed());
}

}  // namespace
}  // namespace maglev::core
