// (DriveModel, wheel motion) => (currents, voltages, powers of the motor and mixed models)
#include "ddmr/sim/energy_models.hpp"


#include <array>

namespace ddmr {

void dynamic_load(const DriveModel& c, const WheelMotion& w, double& tau_right,
                  double& tau_left, double& rate_right, double& rate_left) {
  // tau_dyn from the inverse body law (model/drive_model.hpp)
  body_load_torques(c, w.w_right, w.w_left, w.a_right, w.a_left, w.j_right, w.j_left, tau_right,
                    tau_left, rate_right, rate_left);
}

ModelElectrical evaluate_energy_model(EnergyModel model, const DriveModel& c,
                                      const WheelMotion& w) {
  double tR = 0.0, tL = 0.0, rR = 0.0, rL = 0.0;
  if (model == EnergyModel::mixed) dynamic_load(c, w, tR, tL, rR, rL);
  ModelElectrical m;
  // i = (J_m' w' + B_m' w + tau_dyn) / K_t', and its rate (the inverse motor law)
  m.e.current_right = motor_current_for(c, w.a_right, w.w_right, tR);
  m.e.current_left = motor_current_for(c, w.a_left, w.w_left, tL);
  m.didt_right = motor_current_for(c, w.j_right, w.a_right, rR);
  m.didt_left = motor_current_for(c, w.j_left, w.a_left, rL);
  // V = R i + K_e' w + L di/dt
  m.e.voltage_right = motor_voltage(c, m.e.current_right, w.w_right, m.didt_right);
  m.e.voltage_left = motor_voltage(c, m.e.current_left, w.w_left, m.didt_left);
  return m;
}

WheelMotion wheel_motion_of(const DriveSystem& sys, const StateArray& x, double t) {
  StateArray f{}, dfdt{};
  sys(x, f, t);
  std::array<std::array<double, kStateSize>, kStateSize> J{};
  struct Ref {
    std::array<std::array<double, kStateSize>, kStateSize>& a;
    double& operator()(std::size_t i, std::size_t j) { return a[i][j]; }
  } ref{J};
  sys.jacobian(x, ref, t, dfdt);
  // w'' = d/dt f_w(x, t) = (df_w/dx) f + df_w/dt
  auto jerk = [&](std::size_t row) {
    double s = dfdt[row];
    for (std::size_t k = 0; k < kStateSize; ++k) s += J[row][k] * f[k];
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
