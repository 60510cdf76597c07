// The drive model and its laws: closed forms of the motor law, the forward and inverse body laws
// as inverses of each other, and the derived inertias as eigenvalues of the mass matrix.
#include "ddmr/model/drive_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ddmr {
namespace {

RobotParams p3dx() { return find_preset("p3dx")->robot; }

TEST(DriveModel, SteadyStateTorqueIsTheMotorsClosedForm) {
  const DriveModel c = make_drive_model(p3dx());
  const double V = 12.0, w = 3.0;
  // tau = K_t/R (V - K_e w) - B w (MuJoCo's DC-motor check); 1e-12: a few roundings of O(10)
  const double tau = motor_torque(c, motor_current(c, V, w), w);
  EXPECT_NEAR(tau, c.Kt / c.R * (V - c.Ke * w) - c.Bm * w, 1e-12 * std::abs(tau));
  // the inverse motor law at zero acceleration gives the same current back
  EXPECT_NEAR(motor_current_for(c, 0.0, w, tau), motor_current(c, V, w), 1e-12);
  EXPECT_NEAR(motor_voltage(c, motor_current(c, V, w), w, 0.0), V, 1e-12 * V);
}

TEST(DriveModel, InverseBodyLawUndoesTheForwardLaw) {
  RobotParams p = p3dx();
  p.chassis_com_offset = 0.05;  // Coriolis on: k != 0
  const DriveModel c = make_drive_model(p);
  const double wR = 4.0, wL = 1.5, tauR = 2.0, tauL = -0.7;
  double aR = 0.0, aL = 0.0;
  body_accelerations(c, wR, wL, tauR, tauL, aR, aL);
  // forward: (M + J_d 1) w' + C w = tau; inverse gives tau_dyn = (M + I_w 1) w' + C w, so the
  // motor side adds J_m' w' back
  double lR = 0.0, lL = 0.0, rR = 0.0, rL = 0.0;
  body_load_torques(c, wR, wL, aR, aL, 0.0, 0.0, lR, lL, rR, rL);
  EXPECT_NEAR(lR + c.Jm * aR, tauR, 1e-12);
  EXPECT_NEAR(lL + c.Jm * aL, tauL, 1e-12);
}

TEST(DriveModel, MinInertiaIsTheSmallestEigenvalueOfTheDriveInertia) {
  const DriveModel c = make_drive_model(p3dx());
  // eigenvalues of [[M11 + J_d, M12], [M12, M11 + J_d]]: the mode inertias
  EXPECT_NEAR(c.min_inertia(), std::min(c.mode_inertia[0], c.mode_inertia[1]),
              1e-14 * c.mode_inertia[0]);
  RobotParams pw = p3dx();
  pw.dynamics = DynamicsModel::per_wheel;
  const DriveModel d = make_drive_model(pw);
  EXPECT_EQ(d.min_inertia(), d.side_inertia);
  EXPECT_EQ(d.mode_inertia[0], d.side_inertia);
  EXPECT_EQ(d.inv_side * d.side_inertia, 1.0);
  // (M + J_d 1)^-1 times (M + J_d 1) is the identity to rounding
  const double a = c.M11 + c.Jd;
  EXPECT_NEAR(c.inv_a * a + c.inv_c * c.M12, 1.0, 1e-14);
  EXPECT_NEAR(c.inv_c * a + c.inv_a * c.M12, 0.0, 1e-14);
}

TEST(DriveModel, KineticEnergyOfAStraightRunIsHalfJeqW2PerWheel) {
  const DriveModel c = make_drive_model(p3dx());
  const double w = 5.0;
  // straight: 1/2 J_d 2 w^2 + 1/2 m (r w)^2 = J_eq w^2 with J_eq = J_d + m r^2 / 2
  EXPECT_NEAR(kinetic_energy(c, w, w), c.straight_inertia * w * w, 1e-12);
  EXPECT_EQ(magnetic_energy(c, 3.0, 4.0), 0.0);  // L = 0
}

}  // namespace
}  // namespace ddmr
