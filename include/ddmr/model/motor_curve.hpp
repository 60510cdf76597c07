// A motor's steady characteristic at a fixed voltage, at its shaft (motor side of the gear):
// what `ddmr motor` prints and draws, and the datasheet a set of motor constants implies.
//
//   shaft:  K_t i = tau + tau_c + B_m w        (tau: the torque the shaft gives, w >= 0)
//   volts:  V = R i + K_e w
//   so      w = (V - R (tau + tau_c) / K_t) / (K_e + R B_m / K_t)
//
// (MotorParams, V, tau) => (i, w, power out, power in, efficiency)
#pragma once

#include "ddmr/model/params.hpp"

namespace ddmr {

/// A motor's steady operating point at voltage V delivering shaft torque tau, motor side.
struct MotorOperatingPoint {
  double torque = 0.0;      ///< tau, N*m
  double current = 0.0;     ///< i, A
  double speed = 0.0;       ///< w, rad/s
  double power_out = 0.0;   ///< tau w, W
  double power_in = 0.0;    ///< V i, W
  double efficiency = 0.0;  ///< tau w / (V i); 0 where either is <= 0
};

/// The steady operating point of motor `m` at V (V) delivering tau (N*m) at w >= 0.
MotorOperatingPoint motor_operating_point(const MotorParams& m, double voltage, double torque);

/// The datasheet motor `m` implies at V: stall (w = 0, i = V / R, tau_s = K_t V / R - tau_c) and
/// free run (tau = 0). For a motor derived from a datasheet (B_m = 0) it gives that datasheet back.
MotorDatasheet equivalent_datasheet(const MotorParams& m, double voltage);

}  // namespace ddmr
