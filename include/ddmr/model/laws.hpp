// The motor law and the body law, each written once; the forward model (sim/drive_system.hpp),
// the inverse energy models (sim/energy_models.hpp), the exact solver (sim/exact_*.hpp) and the
// speed controller's gain design (sim/control.hpp) all call these (docs/models.md 2 to 5).
//
// (DriveModel, V, i, w, w', w'') => (i, di/dt, tau, w', tau_dyn, V, kinetic and magnetic energy)
//
//   motor (paper Eq. 1, 2):  L di/dt = V - R i - K_e' w    (L = 0: i = (V - K_e' w) / R)
//                            tau     = K_t' i - B_m' w
//   body, planar:            (M + J_d 1) w' + C(w) w = tau,  C w = k phi' [w_L, -w_R]
//   body, per wheel:         (J_d + m_s r^2) w_j' = tau_j
//   kinematics:              v = r (w_R + w_L) / 2,  phi' = r (w_R - w_L) / (2b)
#pragma once

#include "ddmr/model/drive_model.hpp"

namespace ddmr {

/// Algebraic armature current (L = 0), A, from the voltage V (V) and wheel speed w (rad/s).
inline double motor_current(const DriveModel& c, double V, double w) {
  // i = (V - K_e' w) / R
  return (V - c.Ke * w) / c.R;
}

/// Armature current rate (L > 0), A/s, from the voltage (V), current (A) and wheel speed (rad/s).
inline double motor_current_rate(const DriveModel& c, double V, double i, double w) {
  // L di/dt = V - R i - K_e' w
  return (V - c.R * i - c.Ke * w) / c.L;
}

/// Torque a motor delivers to its wheel (before the drive's own inertia), N*m.
inline double motor_torque(const DriveModel& c, double i, double w) {
  // tau = K_t' i - B_m' w
  return c.Kt * i - c.Bm * w;
}

/// Inverse motor law: the current (A) that drives the rotor at acceleration a (rad/s^2) and speed
/// w (rad/s) against the load torque tau (N*m). With (jerk, a, tau rate) it gives the current's
/// rate in A/s instead.
inline double motor_current_for(const DriveModel& c, double a, double w, double tau) {
  // i = (J_m' w' + B_m' w + tau) / K_t'
  return (c.Jm * a + c.Bm * w + tau) / c.Kt;
}

/// Inverse motor law: the terminal voltage, V, for current i (A), speed w (rad/s), di/dt (A/s).
inline double motor_voltage(const DriveModel& c, double i, double w, double didt) {
  // V = R i + K_e' w + L di/dt
  return c.R * i + c.Ke * w + c.L * didt;
}

/// Forward body law: wheel accelerations (rad/s^2) from wheel speeds (rad/s) and torques (N*m).
inline void body_accelerations(const DriveModel& c, double wR, double wL, double tauR,
                               double tauL, double& aR, double& aL) {
  if (c.dynamics == DynamicsModel::per_wheel) {
    // (J_d + m_s r^2) w_j' = tau_j
    aR = tauR * c.inv_side;
    aL = tauL * c.inv_side;
    return;
  }
  // (M + J_d 1) w' = tau - C(w) w, C w = k phi' [w_L, -w_R]
  const double kphi = c.k * c.q * (wR - wL);
  const double gR = tauR - kphi * wL;
  const double gL = tauL + kphi * wR;
  aR = c.inv_a * gR + c.inv_c * gL;
  aL = c.inv_c * gR + c.inv_a * gL;
}

/// Inverse body law (the mixed model's tau_dyn): the load torque of the robot on each wheel, N*m,
/// and its rate, N*m/s, from the wheel speeds w, accelerations a and jerks j. The rotor's own
/// inertia J_m' is left to the motor law (motor_current_for).
inline void body_load_torques(const DriveModel& c, double wR, double wL, double aR, double aL,
                              double jR, double jL, double& tau_right, double& tau_left,
                              double& rate_right, double& rate_left) {
  if (c.dynamics == DynamicsModel::per_wheel) {
    // tau_dyn = (I_w + m_s r^2) w'
    const double J = c.load_side_inertia;
    tau_right = J * aR;
    tau_left = J * aL;
    rate_right = J * jR;
    rate_left = J * jL;
    return;
  }
  // tau_dyn = (M + I_w 1) w' + C(w) w, C w = k q (w_R - w_L) [w_L, -w_R], q = r / (2b)
  // (k r / (2b) rather than k q: the same value, kept in the rounding of the earlier releases)
  const double a = c.M11 + c.Iw, off = c.M12, kq = c.k * c.r / (2.0 * c.b);
  const double dw = wR - wL, ddw = aR - aL;
  tau_right = a * aR + off * aL + kq * dw * wL;
  tau_left = off * aR + a * aL - kq * dw * wR;
  rate_right = a * jR + off * jL + kq * (ddw * wL + dw * aL);
  rate_left = off * jR + a * jL - kq * (ddw * wR + dw * aR);
}

/// Forward speed of the axle midpoint, m/s.
inline double body_speed(const DriveModel& c, double wR, double wL) {
  // v = r (w_R + w_L) / 2
  return 0.5 * c.r * (wR + wL);
}

/// Yaw rate, rad/s.
inline double body_yaw_rate(const DriveModel& c, double wR, double wL) {
  // phi' = r (w_R - w_L) / (2b)
  return c.q * (wR - wL);
}

/// Kinetic energy of the robot and both drives, J (docs/models.md section 5).
inline double kinetic_energy(const DriveModel& c, double wR, double wL) {
  // E_kin = 1/2 J_d (w_R^2 + w_L^2) + 1/2 m v^2 + 1/2 I phi'^2      (planar)
  //       = 1/2 J_d (w_R^2 + w_L^2) + 1/2 m_s r^2 (w_R^2 + w_L^2)  (per wheel)
  const double spin = 0.5 * c.Jd * (wR * wR + wL * wL);
  if (c.dynamics == DynamicsModel::per_wheel) {
    return spin + 0.5 * c.ms * c.r * c.r * (wR * wR + wL * wL);
  }
  const double v = 0.5 * c.r * (wR + wL), phid = c.q * (wR - wL);
  return spin + 0.5 * c.m * v * v + 0.5 * c.I * phid * phid;
}

/// Magnetic energy stored in both armatures, J (0 when L = 0).
inline double magnetic_energy(const DriveModel& c, double iR, double iL) {
  // E_mag = 1/2 L (i_R^2 + i_L^2)
  if (!c.has_inductance()) return 0.0;
  return 0.5 * c.L * (iR * iR + iL * iL);
}

}  // namespace ddmr
