// Parameters: the preset, derived inertias, and the wheel-side constants.
#include "ddmr/model/params.hpp"
#include "ddmr/model/drive_model.hpp"

#include <gtest/gtest.h>

namespace ddmr {
namespace {

TEST(Params, P3dxPresetHasThePapersTables) {
  const Preset* p = find_preset("p3dx");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(presets().front().name, "p3dx");
  EXPECT_EQ(find_preset("nope"), nullptr);
  const RobotParams& r = p->robot;
  EXPECT_EQ(r.motor.resistance, 0.7);
  EXPECT_EQ(r.motor.torque_constant, 0.88);
  EXPECT_EQ(r.motor.back_emf_constant, 0.88);
  EXPECT_EQ(r.motor.rotor_inertia, 0.0713);
  EXPECT_EQ(r.motor.viscous_friction, 0.035);
  EXPECT_EQ(r.wheel_radius, 0.095);
  EXPECT_EQ(r.wheel_separation, 0.33);
  EXPECT_EQ(r.chassis_mass, 6.04);
  EXPECT_EQ(r.wheel_mass, 1.48);
  EXPECT_EQ(r.motor.inductance, 0.0);
  EXPECT_EQ(r.dynamics, DynamicsModel::planar);
}

TEST(Params, DerivedInertiasFollowTheMassesUnlessGiven) {
  RobotParams r = find_preset("p3dx")->robot;
  EXPECT_DOUBLE_EQ(derived_wheel_inertia(r), 1.48 * 0.095 * 0.095 / 2.0);
  EXPECT_DOUBLE_EQ(derived_wheel_inertia_diameter(r), 1.48 * 0.095 * 0.095 / 4.0);
  EXPECT_DOUBLE_EQ(derived_chassis_inertia(r), 6.04 * (0.44 * 0.44 + 0.38 * 0.38) / 12.0);
  EXPECT_DOUBLE_EQ(total_mass(r), 9.0);
  EXPECT_DOUBLE_EQ(derived_side_mass(r), 4.5);
  r.wheel_mass = 2.0;  // the derived value follows
  EXPECT_DOUBLE_EQ(derived_wheel_inertia(r), 2.0 * 0.095 * 0.095 / 2.0);
  r.wheel_inertia = 0.01;  // a given value wins
  EXPECT_EQ(derived_wheel_inertia(r), 0.01);
  r.side_mass = 3.0;
  EXPECT_EQ(derived_side_mass(r), 3.0);
}

TEST(Params, DriveConstantsReferTheMotorToTheWheel) {
  RobotParams r = find_preset("p3dx")->robot;
  r.gear_ratio = 38.3;
  r.motor.torque_constant = 0.023;
  r.motor.back_emf_constant = 0.023;
  r.motor.rotor_inertia = 2e-5;
  r.motor.viscous_friction = 1e-5;
  const DriveModel c = make_drive_model(r);
  EXPECT_DOUBLE_EQ(c.Kt, 38.3 * 0.023);
  EXPECT_DOUBLE_EQ(c.Ke, 38.3 * 0.023);
  EXPECT_DOUBLE_EQ(c.Jm, 38.3 * 38.3 * 2e-5);
  EXPECT_DOUBLE_EQ(c.Bm, 38.3 * 38.3 * 1e-5);
  EXPECT_DOUBLE_EQ(c.Jd, c.Iw + c.Jm);
  EXPECT_DOUBLE_EQ(c.b, 0.165);
}

// M11 + M12 = m r^2 / 2 and M11 - M12 = I r^2 / (2 b^2) (Dhaouadi & Hatab 2013).
TEST(Params, MassMatrixAndYawInertia) {
  RobotParams r = find_preset("p3dx")->robot;
  r.chassis_com_offset = 0.05;
  r.payload_mass = 4.0;
  r.payload_offset = -0.1;
  const DriveModel c = make_drive_model(r);
  EXPECT_DOUBLE_EQ(c.m, 13.0);
  const double I = derived_chassis_inertia(r) + 6.04 * 0.05 * 0.05 + 4.0 * 0.01 +
                   2.0 * 1.48 * 0.165 * 0.165 + 2.0 * derived_wheel_inertia_diameter(r);
  EXPECT_NEAR(c.I, I, 1e-15);
  EXPECT_NEAR(c.M11 + c.M12, c.m * 0.095 * 0.095 / 2.0, 1e-15);
  EXPECT_NEAR(c.M11 - c.M12, c.I * 0.095 * 0.095 / (2.0 * 0.165 * 0.165), 1e-15);
  EXPECT_NEAR(c.md, 6.04 * 0.05 - 0.4, 1e-15);
  EXPECT_NEAR(c.k, 0.095 * 0.095 * c.md / (2.0 * 0.165), 1e-15);
}

}  // namespace
}  // namespace ddmr
