// A DC motor from its datasheet: the five numbers a motor's datasheet gives (at the motor shaft)
// turned into the constants of the motor law, closing the energy balance (docs/models.md,
// "Motors from datasheets").
//
//   symbol  meaning                       unit   datasheet field
//   V       rated voltage                 V      voltage
//   tau_s   stall torque                  N*m    stall_torque
//   I_s     stall current                 A      stall_current
//   w_f     free (no-load) speed          rad/s  free_speed (or free_speed_rpm * 2 pi / 60)
//   I_f     free (no-load) current        A      free_current
//
//   R = V / I_s                     (at stall w = 0: V = R I_s)
//   K_e = (V - R I_f) / w_f         (free run: V = R I_f + K_e w_f)
//   K_t = tau_s / (I_s - I_f)       (stall: K_t I_s - tau_c = tau_s, with tau_c = K_t I_f)
//   tau_c = K_t I_f                 (free run: all of K_t I_f is lost to friction, Coulomb)
//
// (MotorDatasheet) => (R, K_t, K_e, tau_c), or the reason the numbers are not a motor
#pragma once

#include <optional>
#include <string>

namespace ddmr {

/// A motor's datasheet, at the motor shaft (before the gear).
struct MotorDatasheet {
  double voltage = 0.0;        ///< V, the voltage the other values are measured at, V; (0, inf)
  double stall_torque = 0.0;   ///< tau_s, torque at zero speed, N*m; (0, inf)
  double stall_current = 0.0;  ///< I_s, current at zero speed, A; (I_f, inf)
  double free_speed = 0.0;     ///< w_f, speed without load, rad/s; (0, inf)
  double free_current = 0.0;   ///< I_f, current without load, A; [0, I_s)
};

/// The motor constants a datasheet implies.
struct DerivedMotor {
  double resistance = 0.0;         ///< R = V / I_s, ohm
  double back_emf_constant = 0.0;  ///< K_e = (V - R I_f) / w_f, V*s/rad
  double torque_constant = 0.0;    ///< K_t = tau_s / (I_s - I_f), N*m/A
  double coulomb_friction = 0.0;   ///< tau_c = K_t I_f, N*m
  /// K_t / K_e: 1 for an ideal motor; above 1 the datasheet implies creating energy.
  double kt_over_ke() const { return torque_constant / back_emf_constant; }
};

/// Why a datasheet is not a motor, for the message: the problem and the numbers that show it.
struct DatasheetIssue {
  std::string field;    ///< the datasheet field to blame ("free_current", "stall_torque", ...)
  std::string problem;  ///< e.g. "implies creating energy"
  std::string expected;
  std::string got;      ///< with the numbers
};

/// Tolerance on K_t / K_e <= 1: a datasheet rounded to three digits can give 1 + 1e-3.
inline constexpr double kDatasheetRounding = 1e-3;

/// The constants of the datasheet, or the issue that refuses it (each field's own domain is
/// checked by the caller; this checks the rules that join them, and the energy balance).
/// The motor makes no energy iff K_t <= K_e: the mechanical power K_t i w it delivers then never
/// exceeds the electrical power K_e w i converted at the back EMF.
std::optional<DatasheetIssue> datasheet_issue(const MotorDatasheet& d);

/// R, K_e, K_t and tau_c of a datasheet that datasheet_issue accepts.
DerivedMotor derive_motor(const MotorDatasheet& d);

/// rad/s from revolutions per minute.
inline constexpr double rpm_to_radps(double rpm) { return rpm * 3.14159265358979323846 / 30.0; }

}  // namespace ddmr
