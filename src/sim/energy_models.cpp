#include "ddmr/sim/energy_models.hpp"

#include <array>

namespace ddmr {

void dynamic_load(const DriveConstants& c, const WheelMotion& w, double& tau_right,
                  double& tau_left, double& rate_right, double& rate_left) {
  if (c.dynamics == DynamicsModel::per_wheel) {
    // tau_dyn = (I_w + m_s r^2) w'
    const double J = c.Iw + c.ms * c.r * c.r;
    tau_right = J * w.a_right;
    tau_left = J * w.a_left;
    rate_right = J * w.j_right;
    rate_left = J * w.j_left;
    return;
  }
  // tau_dyn = (M + I_w 1) w' + C(w) w, C w = k q (w_R - w_L) [w_L, -w_R], q = r / (2b)
  const double a = c.M11 + c.Iw, off = c.M12, kq = c.k * c.r / (2.0 * c.b);
  const double dw = w.w_right - w.w_left, ddw = w.a_right - w.a_left;
  tau_right = a * w.a_right + off * w.a_left + kq * dw * w.w_left;
  tau_left = off * w.a_right + a * w.a_left - kq * dw * w.w_right;
  rate_right = a * w.j_right + off * w.j_left + kq * (ddw * w.w_left + dw * w.a_left);
  rate_left = off * w.j_right + a * w.j_left - kq * (ddw * w.w_right + dw * w.a_right);
}

ModelElectrical evaluate_energy_model(EnergyModel model, const DriveConstants& c,
                                      const WheelMotion& w) {
  double tR = 0.0, tL = 0.0, rR = 0.0, rL = 0.0;
  if (model == EnergyModel::mixed) dynamic_load(c, w, tR, tL, rR, rL);
  ModelElectrical m;
  // i = (J_m' w' + B_m' w + tau_dyn) / K_t', and its rate
  m.e.current_right = (c.Jm * w.a_right + c.Bm * w.w_right + tR) / c.Kt;
  m.e.current_left = (c.Jm * w.a_left + c.Bm * w.w_left + tL) / c.Kt;
  m.didt_right = (c.Jm * w.j_right + c.Bm * w.a_right + rR) / c.Kt;
  m.didt_left = (c.Jm * w.j_left + c.Bm * w.a_left + rL) / c.Kt;
  // V = R i + K_e' w + L di/dt
  m.e.voltage_right = c.R * m.e.current_right + c.Ke * w.w_right + c.L * m.didt_right;
  m.e.voltage_left = c.R * m.e.current_left + c.Ke * w.w_left + c.L * m.didt_left;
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
