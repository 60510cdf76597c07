// The steady state of a straight drive at constant speed, from the drive model's own laws
// (model/drive_model.hpp, the gear and friction laws there): no acceleration, both wheels alike.
//
//   gear:   T_g = tau_rr (+ the slope's share)      T_m = T_g / eta_f  (the motor drives)
//   motor:  T_m = K_t' i - B_m' w - tau_c'          V = R i + K_e' w   (R = R_m + R_d)
//   bus:    P = 2 V i + P_e
//
// (DriveModel, v) => (w, i, V, P)
#pragma once

#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/power_terms.hpp"

namespace ddmr {

/// One wheel's steady state on a straight line at a forward speed.
struct SteadyStraight {
  double speed_mps = 0.0;          ///< v, m/s
  double wheel_speed_radps = 0.0;  ///< w = v / r, rad/s
  double current_A = 0.0;          ///< i per motor, A
  double voltage_V = 0.0;          ///< V per motor, V
  double power_W = 0.0;            ///< bus power of both motors and the electronics, W
};

/// The steady straight drive at v >= 0 m/s on level ground (no slope: the model must have none).
inline SteadyStraight steady_straight(const DriveModel& c, double speed_mps) {
  SteadyStraight s;
  s.speed_mps = speed_mps;
  s.wheel_speed_radps = speed_mps / c.r;
  const double w = s.wheel_speed_radps;
  // the gear passes the rolling resistance: T_m = tau_rr / eta_f (motor drives the wheel)
  const double Tm = w > 0.0 ? c.tau_rr / gear_factor(c, true) : 0.0;
  // T_m = K_t' i + T_m(i = 0): the delivered torque is affine in the current
  s.current_A = (Tm - power_terms::delivered_torque(c, 0.0, w)) / c.Kt;
  s.voltage_V = motor_voltage(c, s.current_A, w, 0.0);
  s.power_W = 2.0 * s.voltage_V * s.current_A + c.electronics;
  return s;
}

}  // namespace ddmr
