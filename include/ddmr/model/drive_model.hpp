// The drive model: every constant the equations of motion use, derived once per run from the
// robot's parameters (docs/models.md sections 1 and 3).
//
// (RobotParams) => (DriveModel: referred motor constants, mass matrix, mode inertias, inverses)
// (DriveModel, V, i, w, w', w'') => (i, di/dt, tau, w', tau_dyn, V, kinetic and magnetic energy)
//
// The constants and the laws that use them are in this one header (as MuJoCo keeps its model and
// its passive forces together), so that a new term changes one file of the model, not three.
//
// Every motor constant here is referred to the wheel side of the gear (the primed symbols of
// docs/models.md): K_t' = n K_t, K_e' = n K_e, J_m' = n^2 J_m, B_m' = n^2 B_m. The short paper
// symbols are kept as member names (Kt, Ke, Jm, Bm); their doc comments say "referred".
//
//   planar mass matrix:  M11 = r^2 (m b^2 + I) / (4 b^2),  M12 = r^2 (m b^2 - I) / (4 b^2)
//   Coriolis:            k = r^2 (m_c d + m_p d_p) / (2 b)
//   drive inertia:       J_d = I_w + J_m'
//   modes (k = 0):       sum J_d + M11 + M12, difference J_d + M11 - M12; per wheel J_d + m_s r^2
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>

#include "ddmr/model/params.hpp"

namespace ddmr {

/// The constant model of one robot, built once per run by make_drive_model (immutable after).
struct DriveModel {
  double R = 0.0;      ///< resistance of the motor circuit R_m + R_d (motor law), ohm
  double Rm = 0.0;     ///< armature resistance R_m (the copper loss), ohm
  double Rd = 0.0;     ///< driver conduction resistance R_d in series (the driver loss), ohm
  double L = 0.0;      ///< armature inductance, H
  double Kt = 0.0;     ///< referred torque constant K_t' = n K_t, N*m/A
  double Ke = 0.0;     ///< referred back-EMF constant K_e' = n K_e, V*s/rad
  double Jm = 0.0;     ///< referred rotor inertia J_m' = n^2 J_m, kg*m^2
  double Bm = 0.0;     ///< referred viscous friction B_m' = n^2 B_m, N*m*s/rad
  double Iw = 0.0;     ///< wheel spin inertia I_w, kg*m^2
  double Jd = 0.0;     ///< J_d = I_w + J_m', drive inertia on one wheel axle, kg*m^2
  double r = 0.0;      ///< wheel radius, m
  double b = 0.0;      ///< half track, m
  double m = 0.0;      ///< total mass, kg
  double I = 0.0;      ///< yaw inertia about the axle midpoint, kg*m^2
  double md = 0.0;     ///< first mass moment of the body about the axle midpoint, m_c d + m_p d_p, kg*m
  double M11 = 0.0;    ///< planar mass matrix, diagonal entry, kg*m^2
  double M12 = 0.0;    ///< planar mass matrix, off-diagonal entry, kg*m^2
  double k = 0.0;      ///< Coriolis coefficient r^2 md / (2b), kg*m^2
  double ms = 0.0;     ///< per-wheel side mass m_s, kg
  DynamicsModel dynamics = DynamicsModel::planar;

  double q = 0.0;             ///< r / (2b): yaw rate per unit of wheel-speed difference, m/m
  double inv_a = 0.0;         ///< (M + J_d 1)^-1 diagonal entry, 1/(kg*m^2)
  double inv_c = 0.0;         ///< (M + J_d 1)^-1 off-diagonal entry, 1/(kg*m^2)
  double side_inertia = 0.0;  ///< J_d + m_s r^2, one wheel's inertia (per wheel), kg*m^2
  double inv_side = 0.0;      ///< 1 / (J_d + m_s r^2), 1/(kg*m^2)
  double load_side_inertia = 0.0;  ///< I_w + m_s r^2, the per-wheel load without the rotor, kg*m^2
  double straight_inertia = 0.0;   ///< J_eq = J_d + m r^2 / 2, one wheel on a straight line, kg*m^2
  /// Inertias of the two decoupled modes of the linear cases (docs/exact.md), kg*m^2: planar
  /// {J_d + M11 + M12 (sum), J_d + M11 - M12 (difference)}, per wheel {J_d + m_s r^2} twice.
  double mode_inertia[2] = {0.0, 0.0};

  // The power train (docs/models.md, "The power train"); each default is the paper's model.
  double tau_c = 0.0;        ///< referred Coulomb friction n tau_c, N*m
  double tau_s = 0.0;        ///< referred breakaway friction n tau_s, N*m
  double stribeck = 0.0;     ///< Stribeck speed at the wheel omega_s / n, rad/s; 0: none
  double eta_f = 1.0;        ///< gear efficiency, the motor drives the wheel
  double eta_b = 1.0;        ///< gear efficiency, the wheel drives the motor
  double tau_rr = 0.0;       ///< rolling-resistance torque per drive wheel r C_rr N_j, N*m
  double g_sin = 0.0;        ///< g sin(theta), m/s^2
  double slope_heading = 0.0;  ///< psi, rad
  double current_limit = 0.0;  ///< I_max per motor, A; 0: none
  bool regeneration = true;    ///< braking power returns to the bus (false: brake resistor)
  double electronics = 0.0;    ///< P_e, W

  /// True if the armature inductance is modelled (the currents are then states).
  bool has_inductance() const { return L > 0.0; }
  /// True if a wheel has a speed-independent resistance (friction or rolling): it can stick.
  bool has_stiction() const { return tau_s > 0.0 || tau_c > 0.0 || tau_rr > 0.0; }
  /// True if the gear loses power in either direction.
  bool has_gear_loss() const { return eta_f < 1.0 || eta_b < 1.0; }
  /// True if the ground slopes.
  bool has_slope() const { return g_sin != 0.0; }
  /// True if the driver limits the current.
  bool has_current_limit() const { return current_limit > 0.0; }
  /// True if a term makes the wheel dynamics piecewise (modes and events: docs/models.md).
  bool is_hybrid() const {
    return has_stiction() || has_gear_loss() || has_slope() || has_current_limit() ||
           stribeck > 0.0;
  }

  /// The smallest eigenvalue of the drive's inertia, kg*m^2: min(J_d + m r^2 / 2,
  /// J_d + I r^2 / (2 b^2)) planar, J_d + m_s r^2 per wheel. Not positive: no valid model.
  double min_inertia() const;
};

/// Refers the motor constants to the wheel and forms the mass matrix, its inverse and the mode
/// inertias (docs/models.md 1 and 3). The parameters must be valid (R > 0, r > 0, b > 0).
inline DriveModel make_drive_model(const RobotParams& p) {
  DriveModel c;
  const double n = p.gear_ratio;
  // Refer the motor to the wheel: K' = n K, J' = n^2 J, B' = n^2 B
  c.Rm = p.motor.resistance;
  c.Rd = p.driver.resistance;
  c.R = c.Rm + c.Rd;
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
  // the power train: friction referred by n, rolling on N_j, gravity along the slope
  c.tau_c = n * p.motor.coulomb_friction;
  c.tau_s = n * derived_static_friction(p);
  c.stribeck = p.motor.stribeck_speed / n;
  c.eta_f = p.gear_efficiency;
  c.eta_b = derived_backdrive_efficiency(p);
  // N_j = f m g cos(theta) / 2 (planar), f m_s g cos(theta) (per wheel)
  const double wheel_mass_share = c.dynamics == DynamicsModel::per_wheel ? c.ms : c.m / 2.0;
  c.tau_rr = c.r * p.rolling_resistance * p.load_share * wheel_mass_share * kGravity_mps2 *
             std::cos(p.terrain.slope);
  c.g_sin = kGravity_mps2 * std::sin(p.terrain.slope);
  c.slope_heading = p.terrain.slope_heading;
  c.current_limit = p.driver.current_limit;
  c.regeneration = p.driver.regeneration;
  c.electronics = p.electronics_power;
  assert(c.R > 0.0 && c.r > 0.0 && c.b > 0.0);
  return c;
}

inline double DriveModel::min_inertia() const {
  // eigenvalues of M + J_d 1: J_d + m r^2 / 2 (sum), J_d + I r^2 / (2 b^2) (difference)
  const double r2 = r * r;
  return dynamics == DynamicsModel::per_wheel
             ? Jd + ms * r2
             : std::min(Jd + m * r2 / 2.0, Jd + I * r2 / (2.0 * b * b));
}

// ---------------------------------------------------------------------------------------------
// The motor law and the body law, each written once. The forward model (sim/drive_system.hpp), the
// inverse energy models (sim/energy_models.hpp), the exact solver (src/sim/exact_*) and the speed
// controller's gain design (sim/control.hpp) all call these.
//
//   motor (paper Eq. 1, 2):  L di/dt = V - R i - K_e' w    (L = 0: i = (V - K_e' w) / R)
//                            tau     = K_t' i - B_m' w
//   body, planar:            (M + J_d 1) w' + C(w) w = tau,  C w = k phi' [w_L, -w_R]
//   body, per wheel:         (J_d + m_s r^2) w_j' = tau_j
//   kinematics:              v = r (w_R + w_L) / 2,  phi' = r (w_R - w_L) / (2b)
// ---------------------------------------------------------------------------------------------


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

/// d tau / d w at a fixed current, N*m*s/rad (the motor law's partial, for Jacobians).
inline double motor_torque_dw(const DriveModel& c) { return -c.Bm; }
/// d tau / d i at a fixed speed, N*m/A.
inline double motor_torque_di(const DriveModel& c) { return c.Kt; }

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

// ---------------------------------------------------------------------------------------------
// The power train's laws (docs/models.md, "The power train"); wheel side, per wheel.
// ---------------------------------------------------------------------------------------------

/// Magnitude of the friction in slip at wheel speed |w| (rad/s), N*m (referred):
/// tau_c' + (tau_s' - tau_c') exp(-(w / w_s)^2), or tau_c' without a Stribeck speed.
inline double coulomb_magnitude(const DriveModel& c, double speed_abs) {
  if (c.stribeck > 0.0) {
    const double u = speed_abs / c.stribeck;
    return c.tau_c + (c.tau_s - c.tau_c) * std::exp(-u * u);
  }
  return c.tau_c;
}

/// d(coulomb_magnitude)/d|w|, N*m*s/rad.
inline double coulomb_magnitude_slope(const DriveModel& c, double speed_abs) {
  if (!(c.stribeck > 0.0)) return 0.0;
  const double u = speed_abs / c.stribeck;
  return (c.tau_s - c.tau_c) * std::exp(-u * u) * (-2.0 * u / c.stribeck);
}

/// The gear's output torque at the wheel from the torque the motor delivers T_m (N*m, referred):
/// eta_f T_m when the motor drives the wheel, T_m / eta_b when the wheel drives the motor.
inline double gear_output(const DriveModel& c, double Tm, bool motor_drives) {
  return motor_drives ? c.eta_f * Tm : Tm / c.eta_b;
}

/// Inverse gear law: T_m = factor T_g, the torque the motor must deliver (N*m, referred) for the
/// output T_g on a wheel slipping in direction sigma: 1 / eta_f when the motor drives the wheel
/// (T_g sigma >= 0), eta_b when the wheel drives the motor (T_g has the sign of T_m).
inline double gear_input_factor(const DriveModel& c, double Tg, double sigma) {
  return Tg * sigma >= 0.0 ? 1.0 / c.eta_f : c.eta_b;
}

/// The gear's output factor (d T_g / d T_m) in a direction.
inline double gear_factor(const DriveModel& c, bool motor_drives) {
  return motor_drives ? c.eta_f : 1.0 / c.eta_b;
}

/// Power the gear loses, W, from the motor's delivered torque T_m (N*m) and the wheel speed w:
/// T_m w - T_g w, which is >= 0 in both directions of power flow.
inline double gear_loss_power(const DriveModel& c, double Tm, double w) {
  const double p = Tm * w;
  return p > 0.0 ? (1.0 - c.eta_f) * p : p * (1.0 - 1.0 / c.eta_b);
}

/// Generalized gravity torques on the wheels, N*m, at heading phi (docs/models.md, "Slope"):
/// Q_R = -g sin(theta) [m r/2 cos(phi - psi) - md r/(2b) sin(phi - psi)], Q_L likewise with +.
inline void gravity_torques(const DriveModel& c, double phi, double& QR, double& QL) {
  if (c.g_sin == 0.0) {
    QR = QL = 0.0;
    return;
  }
  const double cs = std::cos(phi - c.slope_heading), sn = std::sin(phi - c.slope_heading);
  if (c.dynamics == DynamicsModel::per_wheel) {
    QR = QL = -c.ms * c.g_sin * c.r * cs;
    return;
  }
  const double along = c.m * 0.5 * c.r * cs, turn = c.md * c.q * sn;
  QR = -c.g_sin * (along - turn);
  QL = -c.g_sin * (along + turn);
}

/// The rates of the gravity torques, N*m/s, at heading phi turning at phi_dot (rad/s): the
/// derivatives of gravity_torques along the motion.
inline void gravity_torque_rates(const DriveModel& c, double phi, double phi_dot, double& dQR,
                                 double& dQL) {
  if (c.g_sin == 0.0 || phi_dot == 0.0) {
    dQR = dQL = 0.0;
    return;
  }
  // d/dt cos(phi - psi) = -sin(phi - psi) phi', d/dt sin(phi - psi) = cos(phi - psi) phi'
  const double cs = std::cos(phi - c.slope_heading), sn = std::sin(phi - c.slope_heading);
  if (c.dynamics == DynamicsModel::per_wheel) {
    dQR = dQL = c.ms * c.g_sin * c.r * sn * phi_dot;
    return;
  }
  const double along = -c.m * 0.5 * c.r * sn * phi_dot, turn = c.md * c.q * cs * phi_dot;
  dQR = -c.g_sin * (along - turn);
  dQL = -c.g_sin * (along + turn);
}

/// Potential energy in the gravity of the slope, J, at pose (x, y, phi), up to a constant:
/// g sin(theta) [m (x cos psi + y sin psi) + md cos(phi - psi)] (per wheel: 2 m_s for m, no md).
inline double potential_energy(const DriveModel& c, double x, double y, double phi) {
  if (c.g_sin == 0.0) return 0.0;
  const double along = x * std::cos(c.slope_heading) + y * std::sin(c.slope_heading);
  if (c.dynamics == DynamicsModel::per_wheel) return c.g_sin * 2.0 * c.ms * along;
  return c.g_sin * (c.m * along + c.md * std::cos(phi - c.slope_heading));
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
