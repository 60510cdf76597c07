#include "ddmr/model/params.hpp"

namespace ddmr {

double derived_wheel_inertia(const RobotParams& p) {
  // I_w = m_w r^2 / 2 (uniform disc about its axle), unless given
  return p.wheel_inertia ? *p.wheel_inertia : 0.5 * p.wheel_mass * p.wheel_radius * p.wheel_radius;
}

double derived_wheel_inertia_diameter(const RobotParams& p) {
  // I_m = m_w r^2 / 4 (thin disc about a diameter), unless given
  return p.wheel_inertia_diameter ? *p.wheel_inertia_diameter
                                  : 0.25 * p.wheel_mass * p.wheel_radius * p.wheel_radius;
}

double derived_chassis_inertia(const RobotParams& p) {
  // I_c = m_c (l^2 + w^2) / 12 (uniform box l x w about its centre), unless given
  constexpr double l = kDefaultChassisLength_m, w = kDefaultChassisWidth_m;
  return p.chassis_inertia ? *p.chassis_inertia : p.chassis_mass * (l * l + w * w) / 12.0;
}

double total_mass(const RobotParams& p) {
  return p.chassis_mass + 2.0 * p.wheel_mass + p.payload_mass;
}

double derived_side_mass(const RobotParams& p) {
  return p.side_mass ? *p.side_mass : 0.5 * total_mass(p);
}

namespace {

RobotParams p3dx_robot() {
  RobotParams p;
  // Paper, Tab. 1 (motor constants already referred to the wheel, so n = 1)
  p.motor.resistance = 0.7;
  p.motor.inductance = 0.0;
  p.motor.torque_constant = 0.88;
  p.motor.back_emf_constant = 0.88;
  p.motor.rotor_inertia = 0.0713;
  p.motor.viscous_friction = 0.035;
  p.gear_ratio = 1.0;
  // Paper, Tab. 2
  p.wheel_radius = 0.095;
  p.wheel_mass = 1.48;
  p.chassis_mass = 6.04;
  p.wheel_separation = 0.33;
  return p;
}

/// The paper's P3-DX with the friction and the speed-independent power fitted to the measured
/// motion power of Mei, Lu, Hu, Lee (IEEE T-RO 22(3), 2006), P = 0.29 + 7.4 v W, at 0.1 to 1.0 m/s
/// (the range is an assumption). Reproduced by `ddmr fit examples/data/mei2006_p3dx_power.csv
/// --fit motor.coulomb_friction,motor.viscous_friction,electronics.power` (docs/fit.md, "The
/// p3dx_measured preset"; tests/fit/test_p3dx_measured.cpp reruns it).
RobotParams p3dx_measured_robot() {
  RobotParams p = p3dx_robot();
  // fitted: the slope 7.4 W/(m/s) = 2 (K_e / K_t) tau_c / r gives tau_c = 7.4 r / 2
  p.motor.coulomb_friction = 0.3515;
  // fitted: the relation is linear in v, so the viscous friction (a v^2 term) ends at its bound 0
  p.motor.viscous_friction = 0.0;
  // fitted: the intercept 0.29 W less the copper loss 2 R (tau_c / K_t)^2 of the friction current
  p.electronics_power = 0.066635912;
  return p;
}

}  // namespace

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all = {
      {"p3dx", "Pioneer 3-DX, the paper's Tables 1 and 2 (Said, Nabila, Hafid 2021; Kim & Kim 2008)",
       p3dx_robot()},
      {"p3dx_measured",
       "Pioneer 3-DX, the paper's robot with friction fitted to its measured motion power "
       "(Mei et al. 2006; docs/fit.md)",
       p3dx_measured_robot()},
  };
  return all;
}

const Preset* find_preset(std::string_view name) {
  for (const auto& p : presets()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace ddmr
