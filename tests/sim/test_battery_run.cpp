// A run on a battery (sim/powered_system.hpp): the driver applies at most the terminal voltage,
// the loop V_t I = P closes, the cutoff is an event, and the energy chain closes link by link.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

/// A linear-OCV battery, R0 only unless told.
BatteryParams linear_battery(double full, double empty, double R0, double Ah) {
  BatteryParams b;
  b.capacity_Ah = Ah;
  b.ocv_full = full;
  b.ocv_empty = empty;
  b.resistance = R0;
  return b;
}

Scenario tight(Scenario s) {
  s.simulation.rtol = 1e-11;
  s.simulation.atol = 1e-12;
  return s;
}

TEST(BatteryRun, AStiffBatteryBelowTheRequestChangesNothingOfTheMotion) {
  // 100 V, R0 = 0, a huge capacity: the terminal voltage never limits the 12 V trapezoid, so the
  // motion and the motors' energy are the ideal supply's (the same right-hand side, to rounding)
  Scenario ideal = tight(make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0));
  ideal.simulation.method = IntegratorMethod::dopri5;
  Scenario bat = ideal;
  bat.battery = linear_battery(100.0, 100.0, 0.0, 1e6);
  const SimulationResult a = simulate(ideal), b = simulate(bat);
  ASSERT_TRUE(a.ok() && b.ok()) << b.failure_cause;
  ASSERT_TRUE(b.battery.has_value());
  EXPECT_NEAR(b.energy.net_J, a.energy.net_J, 1e-9 * a.energy.drawn_J);
  EXPECT_NEAR(b.final.x_m, a.final.x_m, 1e-9);
  // R0 = 0 and a flat OCV: chemical = terminal = the bus
  EXPECT_NEAR(b.battery->chemical_energy_J, b.energy.bus_J, 1e-9 * a.energy.drawn_J);
  EXPECT_NEAR(b.battery->terminal_energy_J, b.energy.bus_J, 1e-9 * a.energy.drawn_J);
  EXPECT_FALSE(b.battery->cutoff_time_s.has_value());
}

TEST(BatteryRun, TheDriverAppliesAtMostTheTerminalVoltage) {
  // a 12 V request on a 10 V battery with R0: every row's applied voltage is within V_t, and V_t
  // = OCV - R0 I (WPILib's battery, flat OCV) at every row
  Scenario s = tight(make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 3.0));
  s.battery = linear_battery(10.0, 10.0, 0.05, 1e4);
  s.simulation.output_interval = 0.01;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_GT(rows.rows.size(), 100u);
  bool clamped = false;
  for (const Sample& q : rows.rows) {
    EXPECT_LE(std::abs(q.voltage_right_V), q.battery_voltage_V + 1e-9) << q.time_s;
    // V_t = E - R0 I with E = 10 V (flat OCV, no RC pair)
    EXPECT_NEAR(q.battery_voltage_V, 10.0 - 0.05 * q.battery_current_A, 1e-9) << q.time_s;
    // the loop: V_t I = the bus power (the motors; no electronics)
    EXPECT_NEAR(q.battery_voltage_V * q.battery_current_A, q.power_W, 1e-8 * (1.0 + q.power_W))
        << q.time_s;
    if (std::abs(q.voltage_right_V - q.battery_voltage_V) < 1e-9) clamped = true;
  }
  EXPECT_TRUE(clamped) << "the 12 V request must be held at V_t";
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J);
  EXPECT_LT(std::abs(r.battery->balance_residual_J), 1e-9 * r.battery->chemical_energy_J);
}

TEST(BatteryRun, AClampedMotorCountsAsSaturatedAsOnTheSupply) {
  // A 3-m trapezoid in 3 s asks for ~14 rad/s, above what 12.7 V sustains: the PI loops saturate.
  // On a battery with a flat 12.7 V OCV and R0 = 0 the terminal voltage is exactly 12.7 V, so the
  // run is the 12.7 V ideal supply's: the same motion, and the same time saturated. (The battery
  // clamp is found by bisection just below V_t; the saturated time used to compare |V| with V_t
  // and stayed 0 on every battery run.)
  TrapezoidRequest q;
  q.target = 3.0;
  q.duration = 3.0;
  q.accel_fraction = 0.25;
  q.max_speed = std::numeric_limits<double>::quiet_NaN();
  q.max_accel = std::numeric_limits<double>::quiet_NaN();
  Scenario ideal;
  ideal.robot = testing::p3dx();
  ideal.motion = MotionSpec{make_trapezoid_motion(q), std::nullopt, {}};
  ideal.simulation.duration = 3.0;
  ideal.simulation.method = IntegratorMethod::dopri5;
  ideal.supply.voltage = 12.7;
  Scenario bat = ideal;
  bat.battery = linear_battery(12.7, 12.7, 0.0, 1e6);
  const SimulationResult a = simulate(ideal), b = simulate(bat);
  ASSERT_TRUE(a.ok() && b.ok()) << b.failure_cause;
  ASSERT_TRUE(a.tracking.has_value() && b.tracking.has_value());
  ASSERT_GT(a.tracking->saturated_time_s, 0.5) << "the request must exceed 12.7 V for a while";
  EXPECT_TRUE(b.tracking->saturated());
  // the clamp differs from 12.7 V by the bisection's 1e-13 relative width; the saturated-time
  // integrand is a 0/1 switch whose switching times move by that much (the step control differs
  // only in rounding): 1e-6 s
  EXPECT_NEAR(b.tracking->saturated_time_s, a.tracking->saturated_time_s, 1e-6);
  EXPECT_NEAR(b.final.x_m, a.final.x_m, 1e-7);
}

TEST(BatteryRun, ConstantPowerToCutoffMatchesTheClosedForm) {
  // the robot at rest (0 V) with a 20 W electronics load: constant power P on a battery with
  // R0 = 0 and a linear OCV, V_t = OCV(s). The cutoff at V_c is reached when OCV(s) = V_c, after
  // t = 3600 Q int_{s_c}^{s0} OCV ds / P (closed form)
  const double P = 20.0, Q = 0.05, full = 12.6, empty = 10.0, cut = 11.0;
  Scenario s = tight(make_scenario(ConstantSignal{0.0}, ConstantSignal{0.0}, 1000.0));
  s.robot.electronics_power = P;
  BatteryParams b = linear_battery(full, empty, 0.0, Q);
  b.cutoff_voltage = cut;
  s.battery = b;
  s.simulation.stop_at_cutoff = true;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_TRUE(r.battery && r.battery->cutoff_time_s);
  const double s_cut = (cut - empty) / (full - empty);
  // int_{s_c}^{1} (empty + (full - empty) s) ds
  const double integral =
      empty * (1.0 - s_cut) + 0.5 * (full - empty) * (1.0 - s_cut * s_cut);
  const double t_ref = 3600.0 * Q * integral / P;
  // 1e-6 of the time to cutoff (the bound; the event is located to 1e-13 s and the SoC
  // integrated at rtol 1e-11)
  EXPECT_NEAR(*r.battery->cutoff_time_s, t_ref, 1e-6 * t_ref);
  // the run ended there
  EXPECT_NEAR(r.final.time_s, *r.battery->cutoff_time_s, 1e-9 * t_ref);
  EXPECT_NEAR(r.battery->soc_final, s_cut, 1e-9);
  EXPECT_FALSE(r.battery->emptied);  // the cutoff voltage ended it
  // the chemistry gave the electronics' energy
  EXPECT_NEAR(r.battery->chemical_energy_J, P * t_ref, 1e-6 * P * t_ref);
  EXPECT_NEAR(r.energy.electronics_J, P * t_ref, 1e-6 * P * t_ref);
}

TEST(BatteryRun, WithoutACutoffVoltageTheBatteryRunsToEmpty) {
  // no cutoff voltage: the supply ends when s reaches 0, after t = 3600 Q int_0^1 OCV ds / P
  const double P = 20.0, Q = 0.02, full = 12.6, empty = 10.0;
  Scenario s = tight(make_scenario(ConstantSignal{0.0}, ConstantSignal{0.0}, 1000.0));
  s.robot.electronics_power = P;
  s.battery = linear_battery(full, empty, 0.0, Q);
  s.simulation.stop_at_cutoff = true;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_TRUE(r.battery && r.battery->cutoff_time_s);
  const double t_ref = 3600.0 * Q * 0.5 * (full + empty) / P;
  EXPECT_NEAR(*r.battery->cutoff_time_s, t_ref, 1e-6 * t_ref);
  EXPECT_TRUE(r.battery->emptied);
  EXPECT_NEAR(r.battery->soc_final, 0.0, 1e-9);
}

TEST(BatteryRun, AfterTheCutoffTheSupplyIsCutAndTheRobotCoastsToRest) {
  // a small battery that cuts off in the middle of a 12 V run without stop_at_cutoff: the run
  // goes on, the current is 0 from the cutoff on, and Coulomb friction brings the robot to rest
  Scenario s = tight(make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 60.0));
  s.robot.motor.coulomb_friction = 0.05;
  BatteryParams b = linear_battery(12.6, 10.0, 0.02, 0.01);
  b.cutoff_voltage = 11.5;
  s.battery = b;
  s.simulation.output_interval = 0.01;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_TRUE(r.battery && r.battery->cutoff_time_s);
  const double tc = *r.battery->cutoff_time_s;
  EXPECT_GT(tc, 1.0);
  EXPECT_LT(tc, 50.0);
  for (const Sample& q : rows.rows) {
    if (q.time_s <= tc + 1e-9) continue;
    EXPECT_EQ(q.current_right_A, 0.0) << q.time_s;
    EXPECT_EQ(q.battery_current_A, 0.0) << q.time_s;
  }
  EXPECT_EQ(r.final.speed_mps, 0.0);  // stuck again by its friction
  EXPECT_NEAR(r.final.time_s, 60.0, 1e-12);  // the run was not cut short
  EXPECT_LT(std::abs(r.battery->balance_residual_J), 1e-9 * r.battery->chemical_energy_J);
  EXPECT_GE(r.battery->min_voltage_V, 11.5 - 1e-6);
}

TEST(BatteryRun, TheChainClosesWithEveryTermOnTheExample) {
  // examples/p3dx_power_train.toml's terms on the paper trapezoid, with an RC pair, charge
  // efficiency and a charge limit: each link closes to 1e-9
  Scenario s = tight(make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0));
  s.robot.motor.coulomb_friction = 0.05;
  s.robot.gear_efficiency = 0.9;
  s.robot.rolling_resistance = 0.015;
  s.robot.driver.resistance = 0.1;
  s.robot.electronics_power = 0.5;  // below the regenerated power, so the battery charges
  BatteryParams b = linear_battery(12.7, 11.8, 0.023, 7.2);
  b.rc = {RcPair{0.015, 2000.0}};
  b.charge_efficiency = 0.9;
  b.max_charge_current = 0.05;  // small: part of the regeneration goes to the brake resistor
  s.battery = b;
  for (double L : {0.0, 0.66e-3}) {
    s.robot.motor.inductance = L;
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const BatteryReport& br = *r.battery;
    EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << L;
    EXPECT_LT(std::abs(br.balance_residual_J), 1e-9 * br.chemical_energy_J) << L;
    EXPECT_LT(std::abs(br.bus_residual_J), 1e-9 * br.chemical_energy_J) << L;
    EXPECT_GT(br.charge_limited_J, 0.0) << L;
    EXPECT_GT(br.coulombic_loss_J, 0.0) << L;
    EXPECT_NEAR(r.energy.bus_J, r.energy.net_J + r.energy.electronics_J + r.energy.brake_loss_J,
                1e-12 * r.energy.drawn_J);
  }
}

}  // namespace
}  // namespace ddmr
