// Energy models driven by wheel motion, without integrating any ODE (docs/models.md section 6).
//
//   motor model:  i_j = (J_m' w_j' + B_m' w_j) / K_t'                      (the motor alone)
//   mixed model:  i_j = (J_m' w_j' + B_m' w_j + tau_dyn,j) / K_t'           (Jaramillo Morales &
//                 tau_dyn = (M + I_w 1) w' + C(w) w   (planar)               Gomez Mendoza 2018)
//                 tau_dyn = (I_w + m_s r^2) w_j'      (per wheel)
//   both:         V_j = R i_j + K_e' w_j + L di_j/dt,   P_j = V_j i_j
//
// Fed the wheel motion of a forward simulation with the same parameters, the mixed model gives back
// that simulation's currents, voltages and power: it is the same physics solved for the input.
#pragma once

#include "ddmr/sim/drive_system.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/inputs/profile.hpp"

namespace ddmr {

/// Which velocity-driven model.
enum class EnergyModel {
  motor,  ///< the motor alone: no robot load
  mixed   ///< the motor loaded by the robot's dynamic model
};

/// Currents, their rates (A/s), voltages and powers of both motors from the wheel motion.
struct ModelElectrical {
  Electrical e;
  double didt_right = 0.0, didt_left = 0.0;
};

/// Evaluates the motor or mixed model at one instant of wheel motion.
ModelElectrical evaluate_energy_model(EnergyModel model, const DriveModel& c,
                                      const WheelMotion& w);

/// The load torque of the robot on each wheel, N*m, and its rate, N*m/s (mixed model's tau_dyn).
void dynamic_load(const DriveModel& c, const WheelMotion& w, double& tau_right,
                  double& tau_left, double& rate_right, double& rate_left);

/// Wheel motion of a forward simulation at state x: speeds from x, accelerations from f(x, t) and
/// jerks from J f + df/dt (the system's own Jacobian), so a model fed it sees the exact motion.
WheelMotion wheel_motion_of(const DriveSystem& sys, const StateArray& x, double t);

}  // namespace ddmr
