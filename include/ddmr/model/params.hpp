// Robot parameters: the user-facing values (scenario keys) and the derived wheel-side model.
//
// Symbols follow docs/models.md (the paper's Tables 1 and 2 and Dhaouadi & Hatab 2013):
//
//   symbol  meaning                                      unit       scenario key
//   R       armature resistance                          ohm        motor.resistance
//   L       armature inductance                          H          motor.inductance
//   K_t     torque constant (motor side)                 N*m/A      motor.torque_constant
//   K_e     back-EMF constant (motor side)               V*s/rad    motor.back_emf_constant
//   J_m     rotor inertia (motor side)                   kg*m^2     motor.rotor_inertia
//   B_m     viscous friction (motor side)                N*m*s/rad  motor.viscous_friction
//   n       gear ratio, motor speed / wheel speed        -          gear.ratio
//   r       wheel radius                                 m          wheel.radius
//   m_w     mass of one wheel with its motor             kg         wheel.mass
//   I_w     wheel inertia about its axle                 kg*m^2     wheel.inertia
//   I_m     wheel inertia about a diameter               kg*m^2     wheel.inertia_diameter
//   m_c     chassis mass without wheels                  kg         chassis.mass
//   I_c     chassis yaw inertia about its centre of mass kg*m^2     chassis.inertia
//   d       chassis CoM forward offset from axle centre  m          chassis.com_offset
//   m_p     payload mass                                 kg         payload.mass
//   d_p     payload forward offset from axle centre      m          payload.offset
//   W = 2b  wheel separation (track)                     m          geometry.wheel_separation
//   m_s     mass carried by one side (per_wheel only)    kg         dynamics.side_mass
//   tau_c   Coulomb friction (motor side)                N*m        motor.coulomb_friction
//   tau_s   static (breakaway) friction (motor side)     N*m        motor.static_friction
//   omega_s Stribeck speed (motor shaft)                 rad/s      motor.stribeck_speed
//   eta_f   gear efficiency, motor drives wheel          -          gear.efficiency
//   eta_b   gear efficiency, wheel drives motor          -          gear.backdrive_efficiency
//   C_rr    rolling resistance of the drive wheels       -          wheel.rolling_resistance
//   f       weight share on the drive wheels             -          wheel.load_share
//   theta   ground slope                                 rad        terrain.slope
//   psi     direction of steepest ascent                 rad        terrain.slope_heading
//   R_d     driver conduction resistance                 ohm        driver.resistance
//   I_max   driver current limit                         A          driver.current_limit
//   P_e     electronics load on the bus                  W          electronics.power
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/model/datasheet.hpp"

namespace ddmr {

/// Which robot-body dynamics couple the two drives (docs/models.md section 3).
enum class DynamicsModel {
  planar,    ///< coupled planar rigid body, Dhaouadi & Hatab (2013); the default
  per_wheel  ///< each drive pushes its own share of the mass; the paper's Modelica topology
};

/// DC motor constants as given on the motor side of the gear (SI units).
struct MotorParams {
  double resistance = 0.0;         ///< R in ohm; domain (0, inf)
  double inductance = 0.0;         ///< L in H; domain [0, inf); 0 makes the current algebraic
  double torque_constant = 0.0;    ///< K_t in N*m/A; domain (0, inf)
  double back_emf_constant = 0.0;  ///< K_e in V*s/rad; domain (0, inf)
  double rotor_inertia = 0.0;      ///< J_m in kg*m^2; domain [0, inf)
  double viscous_friction = 0.0;   ///< B_m in N*m*s/rad; domain [0, inf)
  double coulomb_friction = 0.0;   ///< tau_c in N*m; domain [0, inf); 0 = none
  std::optional<double> static_friction;  ///< tau_s (breakaway) in N*m; [tau_c, inf); default tau_c
  double stribeck_speed = 0.0;     ///< omega_s in rad/s (motor shaft); [0, inf); 0 = no Stribeck curve
};

/// The ground plane the robot drives on (docs/models.md, "The power train").
struct TerrainParams {
  double slope = 0.0;          ///< theta in rad; domain (-pi/2, pi/2)
  double slope_heading = 0.0;  ///< psi in rad, direction of steepest ascent in the world frame
};

/// The motor driver between the bus and each motor (docs/models.md, "The power train").
struct DriverParams {
  double resistance = 0.0;              ///< R_d in ohm, in series with each motor; [0, inf)
  double current_limit = 0.0;           ///< I_max in A per motor; [0, inf); 0 = unlimited
  bool regeneration = true;             ///< braking power back to the bus; false: a brake resistor
};

/// The robot as a user describes it: every value a scenario key can set.
/// Optional members are derived from the others when not given (see derived_* functions).
struct RobotParams {
  MotorParams motor;
  double gear_ratio = 1.0;                    ///< n, motor speed / wheel speed; domain (0, inf)
  double wheel_radius = 0.0;                  ///< r in m; domain (0, inf)
  double wheel_mass = 0.0;                    ///< m_w in kg; domain [0, inf)
  std::optional<double> wheel_inertia;        ///< I_w in kg*m^2; default m_w r^2 / 2 (uniform disc)
  std::optional<double> wheel_inertia_diameter;  ///< I_m in kg*m^2; default m_w r^2 / 4 (thin disc)
  double chassis_mass = 0.0;                  ///< m_c in kg; domain [0, inf)
  std::optional<double> chassis_inertia;      ///< I_c in kg*m^2; default m_c (0.44^2 + 0.38^2) / 12
  double chassis_com_offset = 0.0;            ///< d in m; any finite value
  double payload_mass = 0.0;                  ///< m_p in kg; domain [0, inf)
  double payload_offset = 0.0;                ///< d_p in m; any finite value
  double wheel_separation = 0.0;              ///< W = 2b in m; domain (0, inf)
  DynamicsModel dynamics = DynamicsModel::planar;
  std::optional<double> side_mass;            ///< m_s in kg (per_wheel); default m / 2
  double gear_efficiency = 1.0;               ///< eta_f, motor drives the wheel; domain (0, 1]
  std::optional<double> gear_backdrive_efficiency;  ///< eta_b, wheel drives motor; (0, 1]; default eta_f
  double rolling_resistance = 0.0;            ///< C_rr of the drive wheels, -; domain [0, inf)
  double load_share = 1.0;                    ///< f, share of the weight on the drive wheels; [0, 1]
  TerrainParams terrain;                      ///< the ground (kept here: the drive model needs it)
  DriverParams driver;
  double electronics_power = 0.0;             ///< P_e in W on the bus, also at rest; [0, inf)
  /// motor.datasheet, when the motor was given by one: R, K_t, K_e and tau_c of `motor` are then
  /// derived from it (derive_motor); setting any of them by key drops it.
  std::optional<MotorDatasheet> motor_datasheet;
};

/// Standard gravity, m/s^2.
inline constexpr double kGravity_mps2 = 9.80665;
/// tau_s: the given static friction, or tau_c, in N*m (motor side).
inline double derived_static_friction(const RobotParams& p) {
  return p.motor.static_friction.value_or(p.motor.coulomb_friction);
}
/// eta_b: the given backdrive efficiency, or eta_f.
inline double derived_backdrive_efficiency(const RobotParams& p) {
  return p.gear_backdrive_efficiency.value_or(p.gear_efficiency);
}

/// Chassis footprint used for the default chassis yaw inertia (a uniform box), in m.
inline constexpr double kDefaultChassisLength_m = 0.44;
inline constexpr double kDefaultChassisWidth_m = 0.38;

/// I_w: the given wheel inertia, or m_w r^2 / 2, in kg*m^2.
double derived_wheel_inertia(const RobotParams& p);
/// I_m: the given wheel inertia about a diameter, or m_w r^2 / 4, in kg*m^2.
double derived_wheel_inertia_diameter(const RobotParams& p);
/// I_c: the given chassis yaw inertia, or that of a 0.44 m x 0.38 m uniform box, in kg*m^2.
double derived_chassis_inertia(const RobotParams& p);
/// m = m_c + 2 m_w + m_p, the robot's total mass in kg.
double total_mass(const RobotParams& p);
/// m_s: the given side mass, or m / 2, in kg.
double derived_side_mass(const RobotParams& p);

/// The name used in scenarios for a dynamics model: "planar" or "per_wheel".
constexpr std::string_view dynamics_model_name(DynamicsModel m) {
  return m == DynamicsModel::per_wheel ? "per_wheel" : "planar";
}

/// A named robot preset.
struct Preset {
  std::string name;         ///< the name used with --preset
  std::string description;  ///< one line for `ddmr presets`
  RobotParams robot;
};

/// Every built-in preset, the default (p3dx) first.
const std::vector<Preset>& presets();
/// The preset of that name, or nullptr.
const Preset* find_preset(std::string_view name);

}  // namespace ddmr
