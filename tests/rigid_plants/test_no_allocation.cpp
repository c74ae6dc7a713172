// The 10 kHz path of the rigid plants must not allocate: advance() and measure() run under
// LimitMalloc (malloc and operator new) through free flight and every contact case.
#include <gtest/gtest.h>

#include <array>

#include "core/rigid_plants/magnet_plate_plant.h"
#include "tests/common/limit_malloc.h"

namespace maglev::core {
namespace {

void exercise(MagnetPlatePlant& plant, int ticks_per_phase) {
  PlantSignals s;
  const std::array<double, 4> lift_all{30.0, 30.0, 30.0, 30.0};  // up to the faces
  const std::array<double, 4> one_corner{30.0, 0.0, 0.0, 0.0};   // pivots on one corner
  const std::array<double, 4> zero{};                            // falls and lands
  const std::array<double, 4> disturbance{0.1, -0.2, 0.3, 0.0};
  plant.set_disturbance_force_n(disturbance);
  for (const auto* command : {&lift_all, &zero, &one_corner, &zero}) {
    for (int k = 0; k < ticks_per_phase; ++k) {
      plant.advance(*command, 1e-4);
      plant.measure(s);
    }
  }
}

TEST(RigidPlantsRealTimePath, MagnetPlateAllocatesNothing) {
  MagnetPlatePlant voltage(MagnetPlateParameters::plate1());
  CoilDriveParameters drive;
  drive.kind = DriveKind::kCurrentAmplifier;
  MagnetPlatePlant amplifier(MagnetPlateParameters::plate2(), drive);
  {
    maglev::testing::LimitMalloc guard;
    exercise(voltage, 3000);
    exercise(amplifier, 3000);
  }
  EXPECT_TRUE(voltage.is_landed());  // the phases did reach the stops
}

}  // namespace
}  // namespace maglev::core
