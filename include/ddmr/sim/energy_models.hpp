// Energy models driven by wheel motion, without integrating any ODE (docs/models.md, "Energy
// models driven by wheel motion"): the forward laws of model/drive_model.hpp solved for the input.
//
//   motor model:  i_j = (J_m' w_j' + B_m' w_j) / K_t'                      (the motor alone)
//   mixed model:  i_j = (J_m' w_j' + B_m' w_j + tau_dyn,j) / K_t'           (Jaramillo Morales &
//                 tau_dyn = (M + I_w 1) w' + C(w) w   (planar)               Gomez Mendoza 2018)
//                 tau_dyn = (I_w + m_s r^2) w_j'      (per wheel)
//   both:         V_j = R i_j + K_e' w_j + L di_j/dt,   P_j = V_j i_j
//   power train (InverseTerms::power_train), the forward chain of docs/models.md inverted:
//                 T_g,j = tau_dyn,j + J_m' w_j' + sigma_j tau_rr - Q_g,j(phi)   (motor model: no tau_dyn)
//                 T_m,j = T_g,j / eta_f (T_g sigma_j >= 0),  eta_b T_g,j (else)
//                 i_j   = (T_m,j + B_m' w_j + sigma_j tau_c'(|w_j|)) / K_t'
//
// Fed the wheel motion of a forward simulation with the same parameters, the mixed model gives back
// that simulation's currents, voltages and power wherever the wheels slip (a wheel held by static
// friction has a holding torque the motion does not show): it is the same physics solved for the
// input.
#pragma once

#include <array>
#include <cstddef>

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

/// Which terms the inverse takes: the paper's (the motor and the body, as the speed controller's
/// feedforward does, control.hpp), or with them the power train (friction, Stribeck, gear
/// efficiency, rolling resistance, slope), as `ddmr compare` does.
enum class InverseTerms { paper, power_train };

/// Evaluates the motor or mixed model at one instant of wheel motion; `heading` (rad) orients the
/// slope's gravity (power_train only).
ModelElectrical evaluate_energy_model(EnergyModel model, const DriveModel& c, const WheelMotion& w,
                                      InverseTerms terms = InverseTerms::paper,
                                      double heading = 0.0);

/// The load torque of the robot on each wheel, N*m, and its rate, N*m/s (mixed model's tau_dyn).
void dynamic_load(const DriveModel& c, const WheelMotion& w, double& tau_right,
                  double& tau_left, double& rate_right, double& rate_left);

/// Wheel motion of a forward simulation at state x: speeds from x, accelerations from f(x, t) and
/// jerks from J f + df/dt (the system's own Jacobian: analytic for DriveSystem, so a model fed it
/// sees the exact motion; central differences for a system on a battery, PoweredSystem, where the
/// jerk is then accurate to the differences' error, and enters only L di/dt).
template <class System, std::size_t N>
WheelMotion wheel_motion_of(const System& sys, const std::array<double, N>& x, double t) {
  std::array<double, N> f{}, dfdt{};
  sys(x, f, t);
  std::array<std::array<double, N>, N> J{};
  struct Ref {
    std::array<std::array<double, N>, N>& a;
    double& operator()(std::size_t i, std::size_t j) { return a[i][j]; }
  } ref{J};
  sys.jacobian(x, ref, t, dfdt);
  // w'' = d/dt f_w(x, t) = (df_w/dx) f + df_w/dt
  auto jerk = [&](std::size_t row) {
    double s = dfdt[row];
    for (std::size_t k = 0; k < N; ++k) s += J[row][k] * f[k];
    return s;
  };
  WheelMotion w;
  w.w_right = x[slot::omega_right];
  w.w_left = x[slot::omega_left];
  w.a_right = f[slot::omega_right];
  w.a_left = f[slot::omega_left];
  w.j_right = jerk(slot::omega_right);
  w.j_left = jerk(slot::omega_left);
  return w;
}

}  // namespace ddmr
