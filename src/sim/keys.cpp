// The scenario key registry (keys.hpp): the one table of keys.
#include "ddmr/base/overloaded.hpp"
#include "ddmr/sim/keys.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/sim/control.hpp"

namespace ddmr {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

// A plain number field of Scenario: get and set it as it is.
#define DDMR_NUMBER(FIELD)                                   \
  KeyKind::number, [](const Scenario& s) { return FIELD; }, \
      [](Scenario& s, double v) { FIELD = v; }
// A number field that is derived when not given: get the value a run uses.
#define DDMR_DERIVED(FIELD, DERIVED)                                    \
  KeyKind::optional_number, [](const Scenario& s) { return DERIVED; }, \
      [](Scenario& s, double v) { FIELD = v; }

// A field of the scenario's battery: get it (BatteryParams' default without a battery), set it
// (making the battery if there is none). _INT for a count, _OPT for an optional value.
#define DDMR_BATTERY(FIELD)                                           \
  KeyKind::number, [](const Scenario& s) { return bat(s).FIELD; }, \
      [](Scenario& s, double v) { battery_of(s).FIELD = v; }
#define DDMR_BATTERY_INT(FIELD)                                                              \
  KeyKind::number, [](const Scenario& s) { return static_cast<double>(bat(s).FIELD); }, \
      [](Scenario& s, double v) { battery_of(s).FIELD = static_cast<int>(v); }
#define DDMR_BATTERY_OPT(FIELD)                                                        \
  KeyKind::number, [](const Scenario& s) { return bat(s).FIELD.value_or(0.0); }, \
      [](Scenario& s, double v) { battery_of(s).FIELD = v; }

/// The scenario's battery, or the defaults of BatteryParams when it has none.
const BatteryParams& bat(const Scenario& s) {
  static const BatteryParams none{};
  return s.battery ? *s.battery : none;
}

/// The scenario's battery, made (with the defaults of BatteryParams) if it has none.
BatteryParams& battery_of(Scenario& s) {
  if (!s.battery) s.battery.emplace();
  return *s.battery;
}

double default_gain(const Scenario& s, bool proportional) {
  const SpeedControl c = default_speed_control(make_drive_model(s.robot), s.supply.voltage);
  return proportional ? c.kp : c.ki;
}

// The table itself: one entry per key, in documentation order. Longer than 80 lines because it
// is the list (a new key is one more entry), not logic.
std::vector<ScenarioKey> make_registry() {
  using D = KeyDomain;
  std::vector<ScenarioKey> k;
  auto add = [&](ScenarioKey key) { k.push_back(std::move(key)); };
  // ---- robot (docs/scenario.md "Robot")
  add({"motor.resistance", "R", "ohm", "> 0", D::positive, "0.7", false, "R, ohm (> 0)",
       DDMR_NUMBER(s.robot.motor.resistance)});
  {
    ScenarioKey l{"motor.inductance", "L", "H", "0, or L/R >= 1e-9 s", D::nonnegative, "0", false,
                  "L, H (>= 0; 0 = current follows the voltage at once)",
                  DDMR_NUMBER(s.robot.motor.inductance)};
    l.neutral = 0.0;
    add(std::move(l));
  }
  add({"motor.torque_constant", "K_t", "N·m/A", "> 0", D::positive, "0.88", false,
       "K_t, N*m/A (> 0)", DDMR_NUMBER(s.robot.motor.torque_constant)});
  add({"motor.back_emf_constant", "K_e", "V·s/rad", "> 0", D::positive, "0.88", false,
       "K_e, V*s/rad (> 0)", DDMR_NUMBER(s.robot.motor.back_emf_constant)});
  add({"motor.rotor_inertia", "J_m", "kg·m²", ">= 0", D::nonnegative, "0.0713", false,
       "J_m, kg*m^2 (>= 0)", DDMR_NUMBER(s.robot.motor.rotor_inertia)});
  {
    ScenarioKey b{"motor.viscous_friction", "B_m", "N·m·s/rad", ">= 0", D::nonnegative, "0.035",
                  false, "B_m, N*m*s/rad (>= 0)", DDMR_NUMBER(s.robot.motor.viscous_friction)};
    b.neutral = 0.0;
    add(std::move(b));
  }
  add({"gear.ratio", "n", "–", "> 0", D::positive, "1", false,
       "n, motor speed / wheel speed (> 0)", DDMR_NUMBER(s.robot.gear_ratio)});
  add({"wheel.radius", "r", "m", "> 0", D::positive, "0.095", false, "r, m (> 0)",
       DDMR_NUMBER(s.robot.wheel_radius)});
  add({"wheel.mass", "m_w", "kg", ">= 0", D::nonnegative, "1.48", false,
       "m_w, kg, one wheel with its motor (>= 0)", DDMR_NUMBER(s.robot.wheel_mass)});
  {
    ScenarioKey w{"wheel.inertia", "I_w", "kg·m²", ">= 0", D::nonnegative, "derived", true,
                  "I_w, kg*m^2, about the axle (>= 0)",
                  DDMR_DERIVED(s.robot.wheel_inertia, derived_wheel_inertia(s.robot))};
    w.given = [](const Scenario& s) { return s.robot.wheel_inertia.has_value(); };
    w.derivation = "m_w r^2 / 2, a uniform disc about its axle";
    add(std::move(w));
  }
  {
    ScenarioKey w{"wheel.inertia_diameter", "I_m", "kg·m²", ">= 0", D::nonnegative, "derived", true,
                  "I_m, kg*m^2, about a diameter (>= 0)",
                  DDMR_DERIVED(s.robot.wheel_inertia_diameter,
                               derived_wheel_inertia_diameter(s.robot))};
    w.given = [](const Scenario& s) { return s.robot.wheel_inertia_diameter.has_value(); };
    w.derivation = "m_w r^2 / 4, a uniform disc about a diameter";
    add(std::move(w));
  }
  add({"chassis.mass", "m_c", "kg", ">= 0", D::nonnegative, "6.04", false,
       "m_c, kg, without the wheels (>= 0)", DDMR_NUMBER(s.robot.chassis_mass)});
  {
    ScenarioKey c{"chassis.inertia", "I_c", "kg·m²", ">= 0", D::nonnegative, "derived", true,
                  "I_c, kg*m^2, yaw, about its centre of mass (>= 0)",
                  DDMR_DERIVED(s.robot.chassis_inertia, derived_chassis_inertia(s.robot))};
    c.given = [](const Scenario& s) { return s.robot.chassis_inertia.has_value(); };
    c.derivation = "m_c (0.44^2 + 0.38^2) / 12, the P3-DX's 0.44 m x 0.38 m box, uniform";
    add(std::move(c));
  }
  {
    ScenarioKey d{"chassis.com_offset", "d", "m", "any finite", D::any, "0", false,
                  "d, m, centre of mass ahead of the axle centre",
                  DDMR_NUMBER(s.robot.chassis_com_offset)};
    d.neutral = 0.0;
    add(std::move(d));
  }
  {
    ScenarioKey m{"payload.mass", "m_p", "kg", ">= 0", D::nonnegative, "0", false,
                  "m_p, kg (>= 0)", DDMR_NUMBER(s.robot.payload_mass)};
    m.neutral = 0.0;
    add(std::move(m));
  }
  add({"payload.offset", "d_p", "m", "any finite", D::any, "0", false,
       "d_p, m, ahead of the axle centre", DDMR_NUMBER(s.robot.payload_offset)});
  add({"geometry.wheel_separation", "W = 2b", "m", "> 0", D::positive, "0.33", false,
       "W, m, track (> 0)", DDMR_NUMBER(s.robot.wheel_separation)});
  {
    ScenarioKey m{"dynamics.model", "–", "string", "`\"planar\"`, `\"per_wheel\"`", D::any,
                  "`\"planar\"`", false, "\"planar\" or \"per_wheel\"", KeyKind::choice};
    m.choices = {"planar", "per_wheel"};
    m.get_choice = [](const Scenario& s) -> std::size_t {
      return s.robot.dynamics == DynamicsModel::planar ? 0 : 1;
    };
    m.set_choice = [](Scenario& s, std::size_t i) {
      s.robot.dynamics = i == 0 ? DynamicsModel::planar : DynamicsModel::per_wheel;
    };
    add(std::move(m));
  }
  {
    ScenarioKey m{"dynamics.side_mass", "m_s", "kg", ">= 0; only with `model = \"per_wheel\"`",
                  D::nonnegative, "derived", true, "m_s, kg, mass one drive pushes (>= 0)",
                  DDMR_DERIVED(s.robot.side_mass, derived_side_mass(s.robot))};
    m.written = [](const Scenario& s) { return s.robot.dynamics == DynamicsModel::per_wheel; };
    m.given = [](const Scenario& s) { return s.robot.side_mass.has_value(); };
    m.derivation = "(m_c + 2 m_w + m_p) / 2, half the robot's mass";
    add(std::move(m));
  }
  // ---- power train (docs/models.md, "The power train")
  {
    ScenarioKey f{"motor.coulomb_friction", "τ_c", "N·m", ">= 0", D::nonnegative, "0", false,
                  "tau_c, N*m, Coulomb friction, motor side (>= 0)",
                  DDMR_NUMBER(s.robot.motor.coulomb_friction)};
    f.neutral = 0.0;
    add(std::move(f));
  }
  {
    ScenarioKey f{"motor.static_friction", "τ_s", "N·m", ">= motor.coulomb_friction",
                  D::nonnegative, "derived", true, "tau_s, N*m, breakaway friction (>= tau_c)",
                  DDMR_DERIVED(s.robot.motor.static_friction, derived_static_friction(s.robot))};
    f.given = [](const Scenario& s) { return s.robot.motor.static_friction.has_value(); };
    f.derivation = "motor.coulomb_friction: no separate breakaway";
    add(std::move(f));
  }
  {
    ScenarioKey f{"motor.stribeck_speed", "ω_s", "rad/s", ">= 0; 0 = no Stribeck curve",
                  D::nonnegative, "0", false,
                  "omega_s, rad/s of the motor shaft (>= 0; 0 = friction jumps from tau_s to tau_c)",
                  DDMR_NUMBER(s.robot.motor.stribeck_speed)};
    f.neutral = 0.0;
    add(std::move(f));
  }
  {
    ScenarioKey g{"gear.efficiency", "η_f", "–", "(0, 1]", D::efficiency, "1", false,
                  "eta_f, motor drives the wheel, (0, 1]", DDMR_NUMBER(s.robot.gear_efficiency)};
    g.neutral = 1.0;
    add(std::move(g));
  }
  {
    ScenarioKey g{"gear.backdrive_efficiency", "η_b", "–", "(0, 1]", D::efficiency, "derived", true,
                  "eta_b, the wheel drives the motor, (0, 1]",
                  DDMR_DERIVED(s.robot.gear_backdrive_efficiency,
                               derived_backdrive_efficiency(s.robot))};
    g.given = [](const Scenario& s) { return s.robot.gear_backdrive_efficiency.has_value(); };
    g.derivation = "gear.efficiency, the same both ways";
    add(std::move(g));
  }
  {
    ScenarioKey w{"wheel.rolling_resistance", "C_rr", "–", ">= 0", D::nonnegative, "0", false,
                  "C_rr, rolling force / normal force of the drive wheels (>= 0)",
                  DDMR_NUMBER(s.robot.rolling_resistance)};
    w.neutral = 0.0;
    add(std::move(w));
  }
  add({"wheel.load_share", "f", "–", "[0, 1]", D::unit_interval, "1", false,
       "f, share of the weight on the two drive wheels (the rest: caster), [0, 1]",
       DDMR_NUMBER(s.robot.load_share)});
  {
    ScenarioKey t{"terrain.slope", "θ", "rad", "(−π/2, π/2)", D::slope, "0", false,
                  "theta, rad, slope of the ground plane", DDMR_NUMBER(s.robot.terrain.slope)};
    t.neutral = 0.0;
    add(std::move(t));
  }
  add({"terrain.slope_heading", "ψ", "rad", "any finite", D::any, "0", false,
       "psi, rad, direction of steepest ascent, world frame",
       DDMR_NUMBER(s.robot.terrain.slope_heading)});
  {
    ScenarioKey d{"driver.resistance", "R_d", "ohm", ">= 0", D::nonnegative, "0", false,
                  "R_d, ohm, H-bridge conduction, in series with each motor (>= 0)",
                  DDMR_NUMBER(s.robot.driver.resistance)};
    d.neutral = 0.0;
    add(std::move(d));
  }
  {
    ScenarioKey d{"driver.current_limit", "I_max", "A", ">= 0; 0 = none", D::nonnegative, "0",
                  false, "I_max, A per motor (>= 0; 0 = not limited)",
                  DDMR_NUMBER(s.robot.driver.current_limit)};
    d.neutral = 0.0;
    add(std::move(d));
  }
  {
    ScenarioKey d{"driver.regeneration", "", "bool", "`true`, `false`", D::any, "`true`", false,
                  "true: braking power goes back to the bus; false: a brake resistor burns it",
                  KeyKind::boolean};
    d.choices = {"false", "true"};
    d.get_choice = [](const Scenario& s) -> std::size_t {
      return s.robot.driver.regeneration ? 1 : 0;
    };
    d.set_choice = [](Scenario& s, std::size_t i) { s.robot.driver.regeneration = i == 1; };
    add(std::move(d));
  }
  {
    ScenarioKey e{"electronics.power", "P_e", "W", ">= 0", D::nonnegative, "0", false,
                  "P_e, W, constant load on the bus, also at rest (>= 0)",
                  DDMR_NUMBER(s.robot.electronics_power)};
    e.neutral = 0.0;
    add(std::move(e));
  }
  // ---- simulation
  {
    ScenarioKey d{"simulation.duration", "", "s", "> 0", D::positive, "10", true, "s (> 0)",
                  KeyKind::number, [](const Scenario& s) { return s.simulation.duration; },
                  [](Scenario& s, double v) {
                    s.simulation.duration = v;
                    s.simulation.duration_given = true;
                  }};
    // given, or a value that is not the derived one (a scenario built in code)
    d.given = [](const Scenario& s) {
      return s.simulation.duration_given || s.simulation.duration != derived_duration(s);
    };
    d.derivation = "the end of the [motion] profile, or 10 s with [input] voltages";
    add(std::move(d));
  }
  add({"simulation.output_interval", "", "s", "> 0, and duration / output_interval <= 1e8 rows",
       D::positive, "0.001", false, "s between output rows (> 0)",
       DDMR_NUMBER(s.simulation.output_interval)});
  add({"simulation.rtol", "", "–", "0 < rtol < 0.1", D::rtol, "1e-8", false,
       "relative tolerance, (0, 0.1)", DDMR_NUMBER(s.simulation.rtol)});
  add({"simulation.atol", "", "SI unit of each state", "> 0", D::positive, "1e-9", false,
       "absolute tolerance, SI unit of each state (> 0)", DDMR_NUMBER(s.simulation.atol)});
  {
    ScenarioKey m{"simulation.method", "", "string", "`\"auto\"`, `\"dopri5\"`, `\"rosenbrock4\"`",
                  D::any, "`\"auto\"`", false, "\"auto\", \"dopri5\" or \"rosenbrock4\"",
                  KeyKind::choice};
    m.choices = {"auto", "dopri5", "rosenbrock4"};
    m.get_choice = [](const Scenario& s) -> std::size_t {
      switch (s.simulation.method) {
        case IntegratorMethod::automatic: return 0;
        case IntegratorMethod::dopri5: return 1;
        case IntegratorMethod::rosenbrock4: return 2;
      }
      return 0;
    };
    m.set_choice = [](Scenario& s, std::size_t i) {
      s.simulation.method = i == 0   ? IntegratorMethod::automatic
                            : i == 1 ? IntegratorMethod::dopri5
                                     : IntegratorMethod::rosenbrock4;
    };
    add(std::move(m));
  }
  {
    ScenarioKey b{"simulation.stop_at_cutoff", "", "bool", "`true`, `false`", D::any, "`false`",
                  false, "true: the run ends when the battery reaches its cutoff or is empty",
                  KeyKind::boolean};
    b.choices = {"false", "true"};
    b.get_choice = [](const Scenario& s) -> std::size_t { return s.simulation.stop_at_cutoff ? 1 : 0; };
    b.set_choice = [](Scenario& s, std::size_t i) { s.simulation.stop_at_cutoff = i == 1; };
    add(std::move(b));
  }
  // ---- initial pose
  add({"initial.x", "", "m", "any finite", D::any, "0", false, "m", DDMR_NUMBER(s.initial.x)});
  add({"initial.y", "", "m", "any finite", D::any, "0", false, "m", DDMR_NUMBER(s.initial.y)});
  add({"initial.heading", "", "rad", "any finite", D::any, "0", false,
       "rad, counter-clockwise from the x axis", DDMR_NUMBER(s.initial.heading)});
  // ---- inputs (their keys per signal type: signal_types())
  add({"input.right", "", "V", "a signal table", D::any, "the paper trapezoid", false,
       "right motor voltage", KeyKind::signal});
  add({"input.left", "", "V", "a signal table", D::any, "the paper trapezoid", false,
       "left motor voltage", KeyKind::signal});
  // ---- supply and speed control
  add({"supply.voltage", "", "V", "> 0", D::positive, "12", false,
       "V, the speed controller saturates at +-voltage (> 0)", DDMR_NUMBER(s.supply.voltage)});
  add({"supply.regen_efficiency", "", "–", "[0, 1]", D::unit_interval, "1", false,
       "share of the returned energy the source takes back, [0, 1]",
       DDMR_NUMBER(s.supply.regen_efficiency)});
  // ---- battery (docs/scenario.md "Battery"; [battery] is read as a whole by
  // src/scenario/battery.cpp and checked by validate_battery). Per-cell values; absent: an ideal
  // supply.
  {
    auto has = [](const Scenario& s) { return s.battery.has_value(); };
    auto battery_key = [&](ScenarioKey key, bool (*written)(const Scenario&)) {
      key.written = written;
      add(std::move(key));
    };
    battery_key({"battery.capacity", "Q", "Ah", "> 0", D::positive, "required", false,
                 "Q, Ah per cell (> 0)", DDMR_BATTERY(capacity_Ah)},
                has);
    battery_key({"battery.initial_soc", "s_0", "–", "[0, 1]", D::unit_interval, "1", false,
                 "state of charge at the start, [0, 1]", DDMR_BATTERY(initial_soc)},
                has);
    battery_key({"battery.ocv", "OCV", "V",
                 "`soc` from 0 to 1, increasing; `voltage` > 0, non-decreasing", D::any, "none",
                 false,
                 "OCV(soc) per cell: { soc, voltage = V }, linear between points",
                 KeyKind::table_list},
                [](const Scenario& s) { return s.battery && !s.battery->ocv.empty(); });
    battery_key({"battery.ocv_full", "", "V", "> 0, >= ocv_empty", D::positive, "none", false,
                 "V per cell at soc = 1 (linear OCV, with ocv_empty)", DDMR_BATTERY_OPT(ocv_full)},
                [](const Scenario& s) { return s.battery && s.battery->ocv_full.has_value(); });
    battery_key({"battery.ocv_empty", "", "V", "> 0", D::positive, "none", false,
                 "V per cell at soc = 0 (linear OCV, with ocv_full)", DDMR_BATTERY_OPT(ocv_empty)},
                [](const Scenario& s) { return s.battery && s.battery->ocv_empty.has_value(); });
    battery_key({"battery.resistance", "R_0", "ohm", ">= 0", D::nonnegative, "0", false,
                 "R0, ohm per cell, in series (>= 0)", DDMR_BATTERY(resistance)},
                has);
    battery_key({"battery.rc", "R_k, C_k", "ohm, F", "at most 3 pairs; each value > 0", D::any,
                 "none", false, "Thevenin pairs per cell: { resistance = ohm, capacitance = F }",
                 KeyKind::table_list},
                [](const Scenario& s) { return s.battery && !s.battery->rc.empty(); });
    battery_key({"battery.cutoff_voltage", "V_cut", "V", ">= 0, below the OCV at initial_soc",
                 D::nonnegative, "0", false,
                 "V per cell, the supply ends at or below it (0 = none)",
                 DDMR_BATTERY(cutoff_voltage)},
                has);
    battery_key({"battery.cells_series", "N_s", "–", "integer in [1, 10000]", D::count, "1",
                 false, "N_s, cells in series: OCV, cutoff x N_s", DDMR_BATTERY_INT(cells_series)},
                has);
    battery_key({"battery.cells_parallel", "N_p", "–", "integer in [1, 10000]", D::count, "1",
                 false, "N_p, strings in parallel: capacity x N_p",
                 DDMR_BATTERY_INT(cells_parallel)},
                has);
    battery_key({"battery.charge_efficiency", "η_c", "–", "(0, 1]", D::efficiency, "1", false,
                 "coulombic efficiency on charge, (0, 1]", DDMR_BATTERY(charge_efficiency)},
                has);
    battery_key({"battery.max_charge_current", "I_max", "A", "> 0", D::positive, "none", false,
                 "A per cell; regeneration above it goes to the brake resistor",
                 DDMR_BATTERY_OPT(max_charge_current)},
                [](const Scenario& s) {
                  return s.battery && s.battery->max_charge_current.has_value();
                });
  }
  // ---- speed control
  {
    ScenarioKey g{"control.kp", "", "V per rad/s", "≥ 0", D::nonnegative, "derived", true,
                  "V per rad/s (>= 0)",
                  DDMR_DERIVED(s.control.kp, s.control.kp.value_or(default_gain(s, true)))};
    g.given = [](const Scenario& s) { return s.control.kp.has_value(); };
    g.derivation = "a double pole at ten times the open loop's rate (docs/scenario.md)";
    add(std::move(g));
  }
  {
    ScenarioKey g{"control.ki", "", "V per rad", "≥ 0", D::nonnegative, "derived", true,
                  "V per rad (>= 0)",
                  DDMR_DERIVED(s.control.ki, s.control.ki.value_or(default_gain(s, false)))};
    g.given = [](const Scenario& s) { return s.control.ki.has_value(); };
    g.derivation = "a double pole at ten times the open loop's rate (docs/scenario.md)";
    add(std::move(g));
  }
  // ---- optimize (`ddmr optimize`, docs/scenario.md "Optimize")
  {
    ScenarioKey o{"optimize.objective", "", "–", "`net`, `drawn`, `source`", D::any, "`net`",
                  false,
                  "net: regeneration credited; drawn: braking lost; source: supply.regen_efficiency, "
                  "or the battery's chemical energy",
                  KeyKind::choice};
    o.choices = {"net", "drawn", "source"};
    o.get_choice = [](const Scenario& s) -> std::size_t {
      return static_cast<std::size_t>(s.optimize.objective);
    };
    o.set_choice = [](Scenario& s, std::size_t i) {
      s.optimize.objective = static_cast<OptimizeObjective>(i);
    };
    add(std::move(o));
    ScenarioKey d{"optimize.duration", "", "–", "`fixed`, `free`", D::any, "`fixed`", false,
                  "fixed: motion.duration; free: minimise energy + electronics.power x duration",
                  KeyKind::choice};
    d.choices = {"fixed", "free"};
    d.get_choice = [](const Scenario& s) -> std::size_t { return s.optimize.free_duration ? 1 : 0; };
    d.set_choice = [](Scenario& s, std::size_t i) { s.optimize.free_duration = i == 1; };
    add(std::move(d));
  }
  // ---- end optimize
  // ---- motor datasheet (docs/models.md, "Motors from datasheets"): motor.datasheet derives R,
  // K_t, K_e and tau_c; those four are then not written, and setting one of them drops it
  {
    auto motor_key = [&](std::string_view key) {
      return std::find_if(k.begin(), k.end(), [&](const ScenarioKey& e) { return e.key == key; });
    };
    auto from_datasheet = [](const Scenario& s) { return !s.robot.motor_datasheet.has_value(); };
    motor_key("motor.resistance")->set = [](Scenario& s, double v) {
      s.robot.motor.resistance = v;
      s.robot.motor_datasheet.reset();
    };
    motor_key("motor.torque_constant")->set = [](Scenario& s, double v) {
      s.robot.motor.torque_constant = v;
      s.robot.motor_datasheet.reset();
    };
    motor_key("motor.back_emf_constant")->set = [](Scenario& s, double v) {
      s.robot.motor.back_emf_constant = v;
      s.robot.motor_datasheet.reset();
    };
    motor_key("motor.coulomb_friction")->set = [](Scenario& s, double v) {
      s.robot.motor.coulomb_friction = v;
      s.robot.motor_datasheet.reset();
    };
    for (const char* name : {"motor.resistance", "motor.torque_constant", "motor.back_emf_constant",
                             "motor.coulomb_friction"})
      motor_key(name)->written = from_datasheet;
    ScenarioKey d{"motor.datasheet", "", "V, N·m, A, rad/s",
                  "`{ voltage, stall_torque, stall_current, free_speed or free_speed_rpm, "
                  "free_current }`, motor shaft; not with the constants it derives",
                  D::any, "none", false,
                  "motor shaft: R, K_t, K_e, tau_c derived (ddmr motor prints them)",
                  KeyKind::inline_table};
    d.written = [](const Scenario& s) { return s.robot.motor_datasheet.has_value(); };
    k.insert(std::next(motor_key("motor.stribeck_speed")), std::move(d));
  }
  return k;
}

#undef DDMR_NUMBER
#undef DDMR_DERIVED
#undef DDMR_BATTERY
#undef DDMR_BATTERY_INT
#undef DDMR_BATTERY_OPT

}  // namespace

const std::vector<ScenarioKey>& scenario_key_registry() {
  static const std::vector<ScenarioKey> all = make_registry();
  return all;
}

const std::vector<KeySection>& scenario_sections() {
  static const std::vector<KeySection> all = {
      {"motor", "DC motor, motor side of the gear"},
      {"gear", ""},
      {"wheel", ""},
      {"chassis", ""},
      {"payload", ""},
      {"geometry", ""},
      {"dynamics", ""},
      {"terrain", "the ground plane; positions are in the plane"},
      {"driver", "motor driver (H-bridge) between the bus and each motor"},
      {"electronics", ""},
      {"simulation", ""},
      {"initial", "pose of the axle midpoint; the robot starts at rest"},
      {"input", "motor voltages in V; times in s"},
      {"supply", ""},
      {"battery", "per cell; the stack is cells_series x cells_parallel cells"},
      {"control", "PI speed controller (motion scenarios); omitted gains are derived"},
      {"optimize", "ddmr optimize: the objective and the duration"},
  };
  return all;
}

const ScenarioKey* find_scenario_key(std::string_view key) {
  for (const ScenarioKey& k : scenario_key_registry())
    if (k.key == key) return &k;
  return nullptr;
}

std::vector<std::string> section_key_names(std::string_view section) {
  std::vector<std::string> names;
  for (const ScenarioKey& k : scenario_key_registry()) {
    const auto dot = k.key.find('.');
    if (k.key.substr(0, dot) == section) names.emplace_back(k.key.substr(dot + 1));
  }
  return names;
}

const std::vector<TypedKeys>& signal_types() {
  // name, unit, required, level, domain
  static const std::vector<TypedKeys> all = {
      {"constant",
       {{"type", "", true, false, KeyDomain::any}, {"value", "V", true, true, KeyDomain::any}},
       {"value"}},
      {"step",
       {{"type", "", true, false, KeyDomain::any},
        {"height", "V", true, true, KeyDomain::any},
        {"offset", "V", false, true, KeyDomain::any},
        {"start_time", "s", false, false, KeyDomain::nonnegative}},
       {"height"}},
      {"ramp",
       {{"type", "", true, false, KeyDomain::any},
        {"height", "V", true, true, KeyDomain::any},
        {"duration", "s", true, false, KeyDomain::nonnegative},
        {"offset", "V", false, true, KeyDomain::any},
        {"start_time", "s", false, false, KeyDomain::nonnegative}},
       {"height", "duration"}},
      {"trapezoid",
       {{"type", "", true, false, KeyDomain::any},
        {"amplitude", "V", true, true, KeyDomain::any},
        {"rising", "s", true, false, KeyDomain::nonnegative},
        {"width", "s", true, false, KeyDomain::nonnegative},
        {"falling", "s", true, false, KeyDomain::nonnegative},
        {"period", "s", false, false, KeyDomain::positive},
        {"nperiod", "–", false, false, KeyDomain::any},
        {"offset", "V", false, true, KeyDomain::any},
        {"start_time", "s", false, false, KeyDomain::nonnegative}},
       {"amplitude", "rising", "width", "falling"}},
      {"table",
       {{"type", "", true, false, KeyDomain::any},
        {"points", "", false, false, KeyDomain::any},
        {"file", "", false, false, KeyDomain::any},
        {"offset", "V", false, true, KeyDomain::any},
        {"start_time", "s", false, false, KeyDomain::nonnegative}},
       {"points or file"}},
  };
  return all;
}

const std::vector<TypedKeys>& motion_types() {
  static const std::vector<TypedKeys> all = {
      {"trapezoid",
       {{"type", "", true, false, KeyDomain::any},
        {"distance", "m", false, false, KeyDomain::nonzero},
        {"angle", "rad", false, false, KeyDomain::nonzero},
        {"radius", "m", false, false, KeyDomain::nonzero},
        {"duration", "s", false, false, KeyDomain::positive},
        {"accel_fraction", "–", false, false, KeyDomain::accel_fraction},
        {"max_speed", "m/s", false, false, KeyDomain::positive},
        {"max_accel", "m/s²", false, false, KeyDomain::positive},
        {"start_time", "s", false, false, KeyDomain::nonnegative}},
       {"distance or angle"}},
      {"speed_table",
       {{"type", "", true, false, KeyDomain::any},
        {"points", "", false, false, KeyDomain::any},
        {"file", "", false, false, KeyDomain::any}},
       {"points or file"}},
      {"wheel_table",
       {{"type", "", true, false, KeyDomain::any},
        {"points", "", false, false, KeyDomain::any},
        {"file", "", false, false, KeyDomain::any}},
       {"points or file"}},
      // moves = [{ distance = 2, duration = 4, accel_fraction = 0.25 }, ...], each with the
      // trapezoid's keys (its start_time is the rest before it)
      {"sequence",
       {{"type", "", true, false, KeyDomain::any}, {"moves", "", true, false, KeyDomain::any}},
       {"moves"}},
  };
  return all;
}

const TypedKey* find_typed_key(const std::vector<TypedKeys>& types, std::string_view type,
                               std::string_view name) {
  for (const TypedKeys& t : types) {
    if (t.type != type) continue;
    for (const TypedKey& k : t.keys)
      if (k.name == name) return &k;
  }
  return nullptr;
}

std::vector<std::string> typed_key_names(const std::vector<TypedKeys>& types,
                                         std::string_view type) {
  std::vector<std::string> names;
  for (const TypedKeys& t : types) {
    if (t.type != type) continue;
    for (const TypedKey& k : t.keys) names.emplace_back(k.name);
  }
  return names;
}

const std::vector<std::string>& signal_level_names() {
  static const std::vector<std::string> names = {"value", "height", "amplitude", "offset"};
  return names;
}

namespace {

/// The level parameter `name` of a signal, or nullptr when its type has none.
template <class S>
auto* level_field(S& sig, std::string_view name) {
  using D = std::conditional_t<std::is_const_v<S>, const double, double>;
  return std::visit(Overloaded{
                        [&](auto& c) -> D* {
                          using T = std::decay_t<decltype(c)>;
                          if (name == "offset") {
                            if constexpr (!std::is_same_v<T, ConstantSignal>) return &c.offset;
                          }
                          if constexpr (std::is_same_v<T, ConstantSignal>) {
                            if (name == "value") return &c.value;
                          } else if constexpr (std::is_same_v<T, StepSignal> ||
                                               std::is_same_v<T, RampSignal>) {
                            if (name == "height") return &c.height;
                          } else if constexpr (std::is_same_v<T, TrapezoidSignal>) {
                            if (name == "amplitude") return &c.amplitude;
                          }
                          return nullptr;
                        },
                    },
                    sig);
}

}  // namespace

bool set_signal_level(Signal& sig, std::string_view name, double v) {
  double* f = level_field(sig, name);
  if (f == nullptr) return false;
  *f = v;
  return true;
}

std::optional<double> signal_level(const Signal& sig, std::string_view name) {
  const double* f = level_field(sig, name);
  if (f == nullptr) return std::nullopt;
  return *f;
}

double derived_duration(const Scenario& s) {
  return s.motion ? motion_end_time(s.motion->profile) : SimulationSettings{}.duration;
}

bool in_domain(double v, KeyDomain d) {
  if (!std::isfinite(v)) return false;
  switch (d) {
    case KeyDomain::any: return true;
    case KeyDomain::positive: return v > 0.0;
    case KeyDomain::nonnegative: return v >= 0.0;
    case KeyDomain::rtol: return v > 0.0 && v < 0.1;
    case KeyDomain::unit_interval: return v >= 0.0 && v <= 1.0;
    case KeyDomain::accel_fraction: return v > 0.0 && v <= 0.5;
    case KeyDomain::nonzero: return v != 0.0;
    case KeyDomain::efficiency: return v > 0.0 && v <= 1.0;
    case KeyDomain::slope: return std::abs(v) < kHalfPi;
    case KeyDomain::count: return v >= 1.0 && v <= 10000.0 && v == std::floor(v);
  }
  return false;
}

const std::vector<std::string>& all_scenario_key_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"preset"};
    auto add = [&](std::string key) {
      for (const auto& have : n)
        if (have == key) return;
      n.push_back(std::move(key));
    };
    for (const ScenarioKey& k : scenario_key_registry()) {
      add(std::string(k.key));
      if (k.kind != KeyKind::signal) continue;
      for (const TypedKeys& t : signal_types())
        for (const TypedKey& tk : t.keys) add(std::string(k.key) + "." + std::string(tk.name));
    }
    add("motion");
    for (const TypedKeys& t : motion_types())
      for (const TypedKey& tk : t.keys) add("motion." + std::string(tk.name));
    return n;
  }();
  return names;
}

std::string suggest_key(std::string_view name) {
  return text::closest(name, all_scenario_key_names());
}

namespace {

/// A domain as the docs write it.
std::string_view domain_words(KeyDomain d) {
  switch (d) {
    case KeyDomain::any: return "any finite number";
    case KeyDomain::positive: return "> 0";
    case KeyDomain::nonnegative: return ">= 0";
    case KeyDomain::rtol: return "0 < rtol < 0.1";
    case KeyDomain::unit_interval: return "[0, 1]";
    case KeyDomain::accel_fraction: return "(0, 0.5]";
    case KeyDomain::nonzero: return "!= 0";
    case KeyDomain::efficiency: return "(0, 1]";
    case KeyDomain::slope: return "(-pi/2, pi/2)";
    case KeyDomain::count: return "an integer in [1, 10000]";
  }
  return "";
}

/// One "  label  text" line of the help.
std::string help_line(std::string_view label, std::string_view text) {
  std::string l = "  " + std::string(label);
  l.resize(12, ' ');
  return l + std::string(text) + "\n";
}

/// The help of a registry key.
std::string registry_key_help(const ScenarioKey& k) {
  std::string out(k.key);
  if (!k.symbol.empty() && k.symbol != "–") out += " (" + std::string(k.symbol) + ")";
  out += ": " + std::string(k.doc) + "\n";
  out += help_line("unit", k.unit);
  std::string domain(k.domain_text);  // the docs' text, without its code marks
  domain.erase(std::remove(domain.begin(), domain.end(), '`'), domain.end());
  out += help_line("domain", domain);
  const Scenario p3dx = default_scenario(presets().front());
  std::string dflt(k.default_text);
  if (k.kind == KeyKind::choice) {
    dflt = text::toml_quote(k.choices[k.get_choice(p3dx)]);
  } else if (k.get != nullptr && (k.written == nullptr || k.written(p3dx) ||
                                   k.key.substr(0, k.key.find('.')) != "battery")) {
    dflt = text::num_text(k.get(p3dx));
  }
  out += help_line("default", dflt + " (preset " + p3dx.preset + ")");
  out += help_line("derived", k.derived ? "yes, when not given: " + std::string(k.derivation)
                                        : std::string("no"));
  if (k.kind == KeyKind::signal) {
    std::string types;
    for (const TypedKeys& t : signal_types()) types += (types.empty() ? "" : ", ") + std::string(t.type);
    out += help_line("types", types + " (`ddmr help " + std::string(k.key) + ".KEY`)");
  }
  return out;
}

/// The help of a key of a signal or motion type: its unit, domain and the types that take it.
std::string typed_key_help(const std::string& key, const std::vector<TypedKeys>& types,
                           std::string_view name, std::string_view what) {
  std::string out = key + ": a key of " + std::string(what) + "\n";
  std::string takers, required;
  const TypedKey* any = nullptr;
  for (const TypedKeys& t : types) {
    for (const TypedKey& tk : t.keys) {
      if (tk.name != name) continue;
      any = &tk;
      takers += (takers.empty() ? "" : ", ") + std::string(t.type);
      if (tk.required) required += (required.empty() ? "" : ", ") + std::string(t.type);
    }
  }
  out += help_line("unit", any->unit.empty() ? "– (a string or a table)" : any->unit);
  out += help_line("domain", domain_words(any->domain));
  out += help_line("types", takers);
  out += help_line("required", required.empty() ? "no" : "for " + required);
  out += help_line("derived", "no");
  return out;
}

}  // namespace

std::string scenario_key_help(std::string_view key) {
  if (const ScenarioKey* k = find_scenario_key(key)) return registry_key_help(*k);
  const std::string name(key);
  const auto dot = name.rfind('.');
  const std::string head = dot == std::string::npos ? name : name.substr(0, dot);
  const std::string tail = dot == std::string::npos ? "" : name.substr(dot + 1);
  const bool known = std::find(all_scenario_key_names().begin(), all_scenario_key_names().end(),
                               name) != all_scenario_key_names().end();
  if (known && name == "preset")
    return "preset: the robot the scenario starts from\n" + help_line("unit", "string") +
           help_line("default", "\"p3dx\"") + help_line("derived", "no");
  if (known && name == "motion")
    return "motion: a velocity profile instead of [input], driven by speed control\n" +
           help_line("types", "trapezoid, speed_table, wheel_table, sequence (`ddmr help motion.KEY`)");
  if (known && head == "motion") return typed_key_help(name, motion_types(), tail, "[motion]");
  if (known) return typed_key_help(name, signal_types(), tail, "an input signal");
  const std::string guess = suggest_key(key);
  throw InputError(SourcePos{"command line"}, text::printable(key), "unknown key", "", "",
                   guess.empty() ? "`ddmr help` lists the keys" : "did you mean " + guess + "?");
}

std::string scenario_key_list() {
  std::string out = "Scenario keys (`ddmr help KEY` for one; docs/scenario.md for all):\n";
  for (const std::string& name : all_scenario_key_names()) {
    std::string line = "  " + name;
    if (const ScenarioKey* k = find_scenario_key(name)) {
      line.resize(std::max<std::size_t>(32, line.size() + 2), ' ');
      line += std::string(k->unit);
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace ddmr
