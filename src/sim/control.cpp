// (DriveModel, supply voltage) => (PI gains)
#include "ddmr/sim/control.hpp"

namespace ddmr {

SpeedControl default_speed_control(const DriveModel& c, double supply_voltage) {
  // one wheel on a straight line: J_eq = J_d + m r^2 / 2 (per wheel: J_d + m_s r^2)
  const double Jeq =
      c.dynamics == DynamicsModel::per_wheel ? c.side_inertia : c.straight_inertia;
  const double damping = c.Kt * c.Ke / c.R + c.Bm;  // open loop: J_eq w' = -damping w + ...
  const double lambda = 10.0 * damping / Jeq;       // ten times the open-loop rate 1/tau
  SpeedControl s;
  s.kp = (2.0 * lambda * Jeq - damping) * c.R / c.Kt;
  s.ki = lambda * lambda * Jeq * c.R / c.Kt;
  s.supply_voltage = supply_voltage;
  return s;
}

}  // namespace ddmr
