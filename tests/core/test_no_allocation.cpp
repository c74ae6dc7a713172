// The 10 kHz path must not allocate: advance(), measure(), step() and track() run under
// LimitMalloc, which sees malloc (Eigen) as well as operator new.
#include <gtest/gtest.h>

#include <array>
#include <span>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/pid_controller.h"
#include "core/servo_state_feedback.h"
#include "core/state_space_controller.h"
#include "tests/common/limit_malloc.h"
#include "tests/core/pid_test_design.h"

namespace maglev::core {
namespace {

/// Pulls the ball up from its support to 1.6 mm and holds it for 2 s under the last of
/// `controllers` (the others compute in shadow, tracking it), every tick under LimitMalloc.
void levitate_under_guard(std::span<Controller* const> controllers) {
  BallPlant plant;
  plant.reset_to_rest();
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
      applied = command;  // the last controller is active
    }
  }
  EXPECT_FALSE(plant.is_landed());
}

TEST(RealTimePath, AllocatesNothing) {
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  PdController pd(design_ball_pd(BallParameters{}));
  const std::array<Controller*, 2> controllers{&pd, &servo};
  levitate_under_guard(controllers);
}

TEST(RealTimePath, PidAndStateSpaceAllocateNothing) {
  PidController pid(testing::ball_pid_config(BallParameters{}));
  StateSpaceController ss(testing::pid_as_state_space(testing::ball_pid_config(BallParameters{})));
  const std::array<Controller*, 2> controllers{&ss, &pid};  // the state-space law tracks the PID
  levitate_under_guard(controllers);
}

}  // namespace
}  // namespace maglev::core
