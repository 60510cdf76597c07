// How each numeric key of the registry (sim/keys.hpp) is moved away from the preset in the tests
// that put every key through a path (tests/sim/test_exact_vs_ode.cpp, the closed forms against the
// ODE; tests/optimize/test_optimize_power_train.cpp, the optimizer's model against the full
// model). A registry key without a case here fails those tests, so a new key cannot be left out.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "ddmr/sim/scenario.hpp"

namespace ddmr::testing {

/// How one key is moved away from the preset: the value from the preset's, and what else the key
/// needs to matter (e.g. side_mass only counts per wheel).
struct KeyMove {
  std::function<double(double)> value;
  std::function<void(Scenario&)> context = [](Scenario&) {};
};

inline auto times(double f) {
  return [f](double v) { return v * f; };
}
inline auto plus(double d) {
  return [d](double v) { return v + d; };
}
inline auto to(double x) {
  return [x](double) { return x; };
}

/// A valid battery for the battery keys' moves (a 3-cell pack, linear OCV, one RC pair).
inline void give_battery(Scenario& s) {
  BatteryParams b;
  b.capacity_Ah = 7.2;
  b.ocv_full = 4.2;
  b.ocv_empty = 3.0;
  b.resistance = 0.02;
  b.rc = {{0.01, 2000.0}};
  b.cutoff_voltage = 3.1;
  b.cells_series = 3;
  b.max_charge_current = 5.0;
  s.battery = b;
}

/// Every registry number key. Factors keep the run valid and inside the key's domain.
inline const std::map<std::string, KeyMove>& key_moves() {
  static const std::map<std::string, KeyMove> m = {
      {"motor.resistance", {times(1.3)}},
      {"motor.inductance", {to(1e-3)}},  // L/R = 1.4 ms: the ODE side is then rosenbrock4
      {"motor.torque_constant", {times(1.3)}},
      {"motor.back_emf_constant", {times(1.3)}},
      {"motor.rotor_inertia", {times(1.3)}},
      {"motor.viscous_friction", {times(1.3)}},
      {"gear.ratio", {times(1.3)}},
      {"wheel.radius", {times(1.3)}},
      {"wheel.mass", {times(1.3)}},
      {"wheel.inertia", {times(1.3)}},
      {"wheel.inertia_diameter", {times(1.3)}},
      {"chassis.mass", {times(1.3)}},
      {"chassis.inertia", {times(1.3)}},
      {"chassis.com_offset", {plus(0.05)}},  // planar with k != 0: the exact path declines
      {"payload.mass", {to(5.0)}},
      {"payload.offset",
       {plus(0.05), [](Scenario& s) { s.robot.payload_mass = 5.0; }}},  // needs a payload
      {"geometry.wheel_separation", {times(1.3)}},
      {"dynamics.side_mass",
       {times(1.3), [](Scenario& s) { s.robot.dynamics = DynamicsModel::per_wheel; }}},
      // the power train: piecewise linear between events (solved in closed form and compared),
      // except the Stribeck curve (declined)
      {"motor.coulomb_friction", {to(0.05)}},
      {"motor.static_friction",
       {to(0.08), [](Scenario& s) { s.robot.motor.coulomb_friction = 0.05; }}},
      {"motor.stribeck_speed",
       {to(1.0),
        [](Scenario& s) {
          s.robot.motor.coulomb_friction = 0.05;
          s.robot.motor.static_friction = 0.08;
        }}},
      {"gear.efficiency", {to(0.8)}},
      {"gear.backdrive_efficiency", {to(0.7)}},
      {"wheel.rolling_resistance", {to(0.02)}},
      {"wheel.load_share", {to(0.7), [](Scenario& s) { s.robot.rolling_resistance = 0.02; }}},
      {"terrain.slope", {to(0.05)}},
      {"terrain.slope_heading", {plus(0.3), [](Scenario& s) { s.robot.terrain.slope = 0.05; }}},
      {"driver.resistance", {to(0.2)}},
      {"driver.current_limit", {to(2.0)}},
      {"electronics.power", {to(5.0)}},
      {"simulation.duration", {times(1.3)}},
      {"simulation.output_interval", {times(1.3)}},
      {"simulation.rtol", {times(1.3)}},  // the exact side only: the ODE side runs at 1e-12
      {"simulation.atol", {times(1.3)}},
      {"initial.x", {plus(0.05)}},
      {"initial.y", {plus(0.05)}},
      {"initial.heading", {plus(0.3)}},
      {"supply.voltage", {times(1.3)}},
      {"supply.regen_efficiency", {to(0.7)}},
      // with a battery: the pack beside the closed form (compared with the ODE's coupled pack)
      {"battery.capacity", {times(1.3), give_battery}},
      {"battery.initial_soc", {to(0.8), give_battery}},
      {"battery.ocv_full", {plus(0.1), give_battery}},
      {"battery.ocv_empty", {plus(0.1), give_battery}},
      {"battery.resistance", {plus(0.01), give_battery}},
      {"battery.cutoff_voltage", {plus(0.1), give_battery}},
      {"battery.cells_series", {plus(1.0), give_battery}},
      {"battery.cells_parallel", {plus(1.0), give_battery}},
      {"battery.charge_efficiency", {to(0.9), give_battery}},
      {"battery.max_charge_current", {times(1.3), give_battery}},
      {"control.kp", {times(1.3)}},
      {"control.ki", {times(1.3)}},
  };
  return m;
}

}  // namespace ddmr::testing
