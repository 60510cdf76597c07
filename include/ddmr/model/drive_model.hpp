// The drive model: every constant the equations of motion use, derived once per run from the
// robot's parameters (docs/models.md sections 1 and 3).
//
// (RobotParams) => (DriveModel: referred motor constants, mass matrix, mode inertias, inverses)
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

#include "ddmr/model/params.hpp"

namespace ddmr {

/// The constant model of one robot, built once per run by make_drive_model (immutable after).
struct DriveModel {
  double R = 0.0;      ///< armature resistance, ohm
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

  /// True if the armature inductance is modelled (the currents are then states).
  bool has_inductance() const { return L > 0.0; }
  /// The smallest eigenvalue of the drive's inertia, kg*m^2: min(J_d + m r^2 / 2,
  /// J_d + I r^2 / (2 b^2)) planar, J_d + m_s r^2 per wheel. Not positive: no valid model.
  double min_inertia() const;
};

/// Refers the motor constants to the wheel and forms the mass matrix, its inverse and the mode
/// inertias (docs/models.md 1 and 3). The parameters must be valid (R > 0, r > 0, b > 0).
DriveModel make_drive_model(const RobotParams& p);

}  // namespace ddmr
