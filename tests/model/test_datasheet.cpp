// Motors from datasheets (model/datasheet.hpp, model/motor_curve.hpp): the derivation closes the
// energy balance, gives the datasheet back at free run and at stall, and refuses a datasheet that
// implies creating energy. The CIM and NEO numbers are the motors' public datasheets (12 V).
#include <gtest/gtest.h>

#include <cmath>

#include "ddmr/model/datasheet.hpp"
#include "ddmr/model/motor_curve.hpp"

namespace ddmr {
namespace {

/// CIM (VEX 217-2000): 12 V, 2.42 N*m and 133 A at stall, 5310 rpm and 2.7 A free.
MotorDatasheet cim() { return {12.0, 2.42, 133.0, rpm_to_radps(5310.0), 2.7}; }
/// NEO (REV-21-1650): 12 V, 2.6 N*m and 105 A at stall, 5676 rpm and 1.8 A free.
MotorDatasheet neo() { return {12.0, 2.6, 105.0, rpm_to_radps(5676.0), 1.8}; }

/// WPILib's DCMotor: K_t = tau_s / I_s (the free current's friction not taken out), K_e from the
/// same free run as ours.
double wpilib_kt_over_ke(const MotorDatasheet& d) {
  const double R = d.voltage / d.stall_current;
  const double Ke = (d.voltage - R * d.free_current) / d.free_speed;
  return (d.stall_torque / d.stall_current) / Ke;
}

MotorParams motor_of(const DerivedMotor& m) {
  MotorParams p;
  p.resistance = m.resistance;
  p.torque_constant = m.torque_constant;
  p.back_emf_constant = m.back_emf_constant;
  p.coulomb_friction = m.coulomb_friction;
  return p;
}

TEST(Datasheet, CimConstantsInClosedForm) {
  const MotorDatasheet d = cim();
  ASSERT_FALSE(datasheet_issue(d).has_value());
  const DerivedMotor m = derive_motor(d);
  // each formula of docs/models.md, to rounding (1e-15 relative: one or two operations)
  EXPECT_NEAR(m.resistance, 12.0 / 133.0, 1e-15);
  EXPECT_NEAR(m.back_emf_constant, (12.0 - 12.0 / 133.0 * 2.7) / d.free_speed, 1e-15);
  EXPECT_NEAR(m.torque_constant, 2.42 / (133.0 - 2.7), 1e-15);
  EXPECT_NEAR(m.coulomb_friction, m.torque_constant * 2.7, 1e-15);
  // K_t / K_e = 0.8785 here; WPILib's tau_s / I_s gives 0.86 (the figure quoted for the CIM,
  // two digits)
  EXPECT_NEAR(m.kt_over_ke(), 0.8785, 5e-5);
  EXPECT_NEAR(wpilib_kt_over_ke(d), 0.86, 0.005);
}

TEST(Datasheet, NeoImpliesCreatingEnergyAndIsRefusedWithTheNumbers) {
  const MotorDatasheet d = neo();
  // WPILib's derivation gives 1.25 for the NEO (two digits)...
  EXPECT_NEAR(wpilib_kt_over_ke(d), 1.25, 0.005);
  // ...and ours, with the free current's friction taken out of the stall torque, 1.27: above 1
  const auto issue = datasheet_issue(d);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->field, "stall_torque");
  EXPECT_EQ(issue->problem, "implies creating energy");
  EXPECT_NE(issue->got.find("K_t / K_e = 1.27"), std::string::npos) << issue->got;
  EXPECT_NE(issue->got.find("2.6 / (105 - 1.8)"), std::string::npos) << issue->got;
}

TEST(Datasheet, FreeCurrentAtOrAboveStallIsRefused) {
  MotorDatasheet d = cim();
  d.free_current = d.stall_current;
  const auto issue = datasheet_issue(d);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->field, "free_current");
}

TEST(Datasheet, RoundTripFreeRunAndStall) {
  for (const MotorDatasheet& d : {cim(), MotorDatasheet{24.0, 0.5, 20.0, 400.0, 0.4}}) {
    const MotorParams m = motor_of(derive_motor(d));
    // free run at V: no shaft torque, the speed and current of the datasheet (1e-12 relative:
    // a handful of rounded operations)
    const MotorOperatingPoint f = motor_operating_point(m, d.voltage, 0.0);
    EXPECT_NEAR(f.speed, d.free_speed, 1e-12 * d.free_speed);
    EXPECT_NEAR(f.current, d.free_current, 1e-12 * d.stall_current);
    // stall: the torque at zero speed and its current
    const MotorDatasheet back = equivalent_datasheet(m, d.voltage);
    EXPECT_NEAR(back.stall_torque, d.stall_torque, 1e-12 * d.stall_torque);
    EXPECT_NEAR(back.stall_current, d.stall_current, 1e-12 * d.stall_current);
    const MotorOperatingPoint s = motor_operating_point(m, d.voltage, d.stall_torque);
    EXPECT_NEAR(s.speed, 0.0, 1e-12 * d.free_speed);
    EXPECT_NEAR(s.current, d.stall_current, 1e-12 * d.stall_current);
  }
}

TEST(Datasheet, EnergyBalanceOfTheCharacteristic) {
  // V i = tau w + R i^2 + tau_c w + (K_e - K_t) i w at every point (the mismatch term of the
  // ledger): the derivation closes the balance (1e-12 relative to V i)
  const DerivedMotor dm = derive_motor(cim());
  const MotorParams m = motor_of(dm);
  for (double tau : {0.0, 0.3, 1.2, 2.0, 2.42}) {
    const MotorOperatingPoint p = motor_operating_point(m, 12.0, tau);
    const double losses = m.resistance * p.current * p.current + m.coulomb_friction * p.speed +
                          (m.back_emf_constant - m.torque_constant) * p.current * p.speed;
    EXPECT_NEAR(p.power_in, p.power_out + losses, 1e-12 * p.power_in) << tau;
  }
}

}  // namespace
}  // namespace ddmr
