// The 10 kHz path of the AMB rig must not allocate: LimitMalloc (malloc and operator new) around
// AmbRotorPlant::advance/measure and CompensatorController::track/step (2-DOF unbalance law).
#include <gtest/gtest.h>

#include <array>
#include <complex>
#include <vector>

#include "core/control/amb_compensators.h"
#include "core/control/compensator_controller.h"
#include "core/rigid_plants/amb_rotor.h"
#include "tests/common/limit_malloc.h"

namespace maglev::core::control {
namespace {

TEST(AmbRealTimePath, AllocatesNothing) {
  AmbRotorParameters rotor;
  rotor.dof = 2;
  rotor.polar_inertia_kg_m2 = 0.003;
  rotor.transverse_inertia_kg_m2 = 0.01;
  CoilDriveParameters drive;
  drive.kind = DriveKind::kCurrentAmplifier;
  drive.transconductance_a_per_v = 1.0;
  drive.bandwidth_rad_s = 3000.0;
  AmbRotorPlant plant(rotor, drive);
  plant.reset_to_equilibrium();
  plant.set_rotor_speed_rad_s(300.0);
  const CompensatorDesign design =
      design_unbalance(AmbDesignModel::from(rotor, 300.0), 300.0, RegulatedOutput::kDisplacement,
                       StaticRegulation::kIntegral, Properness::kProper,
                       {{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}, {-500, 0}});
  CompensatorControllerConfig config;
  config.drive = drive;
  CompensatorController law(design, 2, config);
  std::array<double, 2> command{0.0, 0.0};
  std::array<double, 2> applied{0.0, 0.0};
  PlantSignals s;
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 5000; ++k) {
      plant.measure(s);
      s.reference_m[0] = s.reference_m[1] = rotor.nominal_gap_m;
      s.applied_voltage_v[0] = applied[0];
      s.applied_voltage_v[1] = applied[1];
      law.track(s);
      law.step(s, command);
      plant.advance(applied, 1e-4);
      if (k == 2500) plant.set_rotor_speed_rad_s(320.0);
      applied = command;
    }
  }
  EXPECT_FALSE(plant.is_landed());
}

}  // namespace
}  // namespace maglev::core::control
