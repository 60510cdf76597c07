// (RobotParams) => (DriveModel)
#include "ddmr/model/drive_model.hpp"

#include <algorithm>
#include <cassert>

namespace ddmr {

double DriveModel::min_inertia() const {
  // eigenvalues of M + J_d 1: J_d + m r^2 / 2 (sum), J_d + I r^2 / (2 b^2) (difference)
  const double r2 = r * r;
  return dynamics == DynamicsModel::per_wheel
             ? Jd + ms * r2
             : std::min(Jd + m * r2 / 2.0, Jd + I * r2 / (2.0 * b * b));
}

DriveModel make_drive_model(const RobotParams& p) {
  DriveModel c;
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
  // M11 = r^2 (m b^2 + I) / (4 b^2), M12 = r^2 (m b^2 - I) / (4 b^2), k = r^2 (m_c d + m_p d_p) / (2 b)
  const double r2 = c.r * c.r, b2 = c.b * c.b;
  c.M11 = r2 * (c.m * b2 + c.I) / (4.0 * b2);
  c.M12 = r2 * (c.m * b2 - c.I) / (4.0 * b2);
  c.k = r2 * c.md / (2.0 * c.b);
  c.ms = derived_side_mass(p);
  c.dynamics = p.dynamics;

  c.q = c.r / (2.0 * c.b);
  // (M + J_d 1)^-1 = [[a, -off], [-off, a]] / (a^2 - off^2), a = M11 + J_d, off = M12
  const double a = c.M11 + c.Jd, off = c.M12;
  const double det = a * a - off * off;
  c.inv_a = a / det;
  c.inv_c = -off / det;
  c.side_inertia = c.Jd + c.ms * c.r * c.r;
  c.inv_side = 1.0 / c.side_inertia;
  c.load_side_inertia = c.Iw + c.ms * c.r * c.r;
  c.straight_inertia = c.Jd + c.m * c.r * c.r / 2.0;
  if (c.dynamics == DynamicsModel::per_wheel) {
    c.mode_inertia[0] = c.mode_inertia[1] = c.side_inertia;
  } else {
    c.mode_inertia[0] = c.M11 + c.M12 + c.Jd;
    c.mode_inertia[1] = c.M11 - c.M12 + c.Jd;
  }
  assert(c.R > 0.0 && c.r > 0.0 && c.b > 0.0);
  return c;
}

}  // namespace ddmr
