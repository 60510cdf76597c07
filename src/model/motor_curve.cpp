#include "ddmr/model/motor_curve.hpp"

namespace ddmr {

MotorOperatingPoint motor_operating_point(const MotorParams& m, double voltage, double torque) {
  MotorOperatingPoint p;
  p.torque = torque;
  const double R = m.resistance, Kt = m.torque_constant, Ke = m.back_emf_constant;
  // w = (V - R (tau + tau_c) / K_t) / (K_e + R B_m / K_t), then K_t i = tau + tau_c + B_m w
  p.speed = (voltage - R * (torque + m.coulomb_friction) / Kt) / (Ke + R * m.viscous_friction / Kt);
  p.current = (torque + m.coulomb_friction + m.viscous_friction * p.speed) / Kt;
  p.power_out = torque * p.speed;
  p.power_in = voltage * p.current;
  p.efficiency = p.power_in > 0.0 && p.power_out > 0.0 ? p.power_out / p.power_in : 0.0;
  return p;
}

MotorDatasheet equivalent_datasheet(const MotorParams& m, double voltage) {
  MotorDatasheet d;
  d.voltage = voltage;
  // stall: no back EMF, i = V / R; the friction of a shaft about to turn is tau_c
  d.stall_current = voltage / m.resistance;
  d.stall_torque = m.torque_constant * d.stall_current - m.coulomb_friction;
  const MotorOperatingPoint free = motor_operating_point(m, voltage, 0.0);
  d.free_speed = free.speed;
  d.free_current = free.current;
  return d;
}

}  // namespace ddmr
