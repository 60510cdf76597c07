#include "ddmr/model/params.hpp"

#include <cassert>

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

DriveConstants make_drive_constants(const RobotParams& p) {
  DriveConstants c;
  const double n = p.gear_ratio;
  // Refer the motor to the wheel: K' = n K, J' = n^2 J, B' = n^2 B
  c.R = p.motor.resistance;
  c.L = p.motor.inductance;
  c.Kt = n * p.motor.torque_constant;
  c.Ke = n * p.motor.back_emf_constant;
  c.Jm = n * n * p.motor.rotor_inertia;
  c.Bm = n * n * p.motor.viscous_friction;
  c.Iw = derived_wheel_inertia(p);
  c.Jd = c.Iw + c.Jm;
  c.r = p.wheel_radius;
  c.b = 0.5 * p.wheel_separation;
  c.m = total_mass(p);
  // I = I_c + m_c d^2 + m_p d_p^2 + 2 m_w b^2 + 2 I_m, about the axle midpoint
  const double d = p.chassis_com_offset, dp = p.payload_offset;
  c.I = derived_chassis_inertia(p) + p.chassis_mass * d * d + p.payload_mass * dp * dp +
        2.0 * p.wheel_mass * c.b * c.b + 2.0 * derived_wheel_inertia_diameter(p);
  c.md = p.chassis_mass * d + p.payload_mass * dp;
  // M11 = r^2 (m b^2 + I) / (4 b^2), M12 = r^2 (m b^2 - I) / (4 b^2), k = r^2 m_c d / (2 b)
  const double r2 = c.r * c.r, b2 = c.b * c.b;
  c.M11 = r2 * (c.m * b2 + c.I) / (4.0 * b2);
  c.M12 = r2 * (c.m * b2 - c.I) / (4.0 * b2);
  c.k = r2 * c.md / (2.0 * c.b);
  c.ms = derived_side_mass(p);
  c.dynamics = p.dynamics;
  assert(c.R > 0.0 && c.r > 0.0 && c.b > 0.0);
  return c;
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

}  // namespace

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all = {
      {"p3dx", "Pioneer 3-DX, the paper's Tables 1 and 2 (Said, Nabila, Hafid 2021; Kim & Kim 2008)",
       p3dx_robot()},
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
