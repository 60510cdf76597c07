// The scenarios of the benchmarks and of the accuracy table, built in code on the P3-DX preset.
#pragma once

#include <limits>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/sim/scenario.hpp"
#include "ddmr/inputs/signal.hpp"

namespace ddmr::bench {

/// The armature inductance the paper's motor would have, H (docs/models.md).
inline constexpr double kPaperInductance_H = 0.66e-3;
/// A tiny inductance that makes the electrical time constant L/R about 1.4 us: very stiff.
inline constexpr double kTinyInductance_H = 1e-6;

/// The scenario name of a method (integrator_method_name lives in ddmr::scenario, not the core).
inline const char* method_name(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::automatic: return "auto";
    case IntegratorMethod::dopri5: return "dopri5";
    case IntegratorMethod::rosenbrock4: return "rosenbrock4";
  }
  return "unknown";
}

/// The paper trapezoid: 12 V, 3 s rising, 4 s width, 3 s falling, one pulse.
inline Signal paper_trapezoid() {
  TrapezoidSignal t;
  t.amplitude = 12.0;
  t.rising = 3.0;
  t.width = 4.0;
  t.falling = 3.0;
  t.period = 10.0;
  t.nperiod = 1;
  return t;
}

/// The P3-DX (planar dynamics) with the given armature inductance and default solver settings.
inline Scenario p3dx_scenario(double inductance_H) {
  Scenario s;
  s.robot = find_preset("p3dx")->robot;
  s.robot.motor.inductance = inductance_H;
  s.simulation.duration = 10.0;
  return s;
}

/// The paper trapezoid on both motors for 10 s.
inline Scenario trapezoid_scenario(double inductance_H) {
  Scenario s = p3dx_scenario(inductance_H);
  s.input_right = paper_trapezoid();
  s.input_left = paper_trapezoid();
  return s;
}

/// The paper trapezoid with the power train's piecewise-linear terms (issue 11, item 9): Coulomb
/// friction, gear efficiency 0.8 forward and 0.6 backdriven, rolling resistance 0.02, a 0.1 ohm
/// driver and a 5 W electronics load. Between events the drive is linear: the exact path solves
/// it in closed form (docs/exact.md, "The power train").
inline Scenario power_train_scenario(double inductance_H) {
  Scenario s = trapezoid_scenario(inductance_H);
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.gear_efficiency = 0.8;
  s.robot.gear_backdrive_efficiency = 0.6;
  s.robot.rolling_resistance = 0.02;
  s.robot.driver.resistance = 0.1;
  s.robot.electronics_power = 5.0;
  return s;
}

/// 12 V on the right motor, 0 V on the left, 10 s, chassis CoM 5 cm ahead of the axle: the robot
/// turns, so the Coriolis coupling k phi' w is active (a nonlinear, autonomous system).
inline Scenario coriolis_scenario(double inductance_H) {
  Scenario s = p3dx_scenario(inductance_H);
  s.robot.chassis_com_offset = 0.05;
  s.input_right = ConstantSignal{12.0};
  s.input_left = ConstantSignal{0.0};
  return s;
}

/// The "geared warehouse robot" of issue 24's targets (docs/performance.md): a 24 V, 40 kg
/// differential drive with a 24:1 gearhead. Values are of the class, not of one product:
///   motor       R 0.6 ohm, K_t = K_e 0.0302 N*m/A, J_m 1.2e-5 kg*m^2, B_m 2e-6 N*m*s/rad,
///               Coulomb 0.004 N*m and breakaway 0.005 N*m (motor side)
///   gear        n = 24, efficiency 0.82 forward, 0.7 backdriven
///   body        wheels r = 0.075 m of 1 kg, track 0.42 m, chassis 38 kg, rolling C_rr 0.012
///   driver      R_d 0.05 ohm, current limit 12 A per motor; electronics 5 W; supply 24 V
///   battery     (with_battery) Li-ion 7s2p, 3.0 Ah cells, OCV 3.0-4.15 V, R0 0.03 ohm and one RC
///               pair (0.015 ohm, 2000 F) per cell, cutoff 3.0 V per cell
inline Scenario warehouse_robot(double inductance_H, bool with_battery) {
  Scenario s;
  RobotParams& p = s.robot;
  p.motor.resistance = 0.6;
  p.motor.inductance = inductance_H;
  p.motor.torque_constant = 0.0302;
  p.motor.back_emf_constant = 0.0302;
  p.motor.rotor_inertia = 1.2e-5;
  p.motor.viscous_friction = 2e-6;
  p.motor.coulomb_friction = 0.004;
  p.motor.static_friction = 0.005;
  p.gear_ratio = 24.0;
  p.gear_efficiency = 0.82;
  p.gear_backdrive_efficiency = 0.7;
  p.wheel_radius = 0.075;
  p.wheel_mass = 1.0;
  p.wheel_separation = 0.42;
  p.chassis_mass = 38.0;
  p.rolling_resistance = 0.012;
  p.driver.resistance = 0.05;
  p.driver.current_limit = 12.0;
  p.electronics_power = 5.0;
  s.supply.voltage = 24.0;
  if (with_battery) {
    BatteryParams b;
    b.capacity_Ah = 3.0;
    b.initial_soc = 0.9;
    b.ocv_full = 4.15;
    b.ocv_empty = 3.0;
    b.resistance = 0.03;
    b.rc = {RcPair{0.015, 2000.0}};
    b.cutoff_voltage = 3.0;
    b.cells_series = 7;
    b.cells_parallel = 2;
    s.battery = b;
  }
  return s;
}

/// The warehouse robot's bench move: 3 m straight in 5 s, a quarter of the time accelerating,
/// under speed control (bench_warehouse's speed-controlled runs, bench_optimize's optimum).
inline Scenario warehouse_move(double inductance_H, bool with_battery) {
  Scenario s = warehouse_robot(inductance_H, with_battery);
  TrapezoidRequest q;
  q.path = PathKind::straight;
  q.target = 3.0;
  q.duration = 5.0;
  q.accel_fraction = 0.25;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  s.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
  s.simulation.duration = 5.0;
  return s;
}

}  // namespace ddmr::bench
