// (DriveModel, wheel motion) => (currents, voltages, powers of the motor and mixed models)
#include "ddmr/sim/energy_models.hpp"


#include <array>
#include <cmath>

namespace ddmr {

void dynamic_load(const DriveModel& c, const WheelMotion& w, double& tau_right,
                  double& tau_left, double& rate_right, double& rate_left) {
  // tau_dyn from the inverse body law (model/drive_model.hpp)
  body_load_torques(c, w.w_right, w.w_left, w.a_right, w.a_left, w.j_right, w.j_left, tau_right,
                    tau_left, rate_right, rate_left);
}

namespace {

/// The direction of slip of a wheel at speed w and acceleration a; at rest, the one it starts in.
double slip_direction(double w, double a) {
  return w > 0.0 ? 1.0 : w < 0.0 ? -1.0 : a > 0.0 ? 1.0 : a < 0.0 ? -1.0 : 0.0;
}

/// One wheel of the power-train inverse: the current (A) and its rate (A/s) that give the gear
/// output T_g (N*m, with its rate) at wheel speed w and acceleration a, slipping in sigma.
void power_train_current(const DriveModel& c, double Tg, double Tg_rate, double w, double a,
                         double sigma, double& i, double& didt) {
  // T_m = T_g / eta_f or eta_b T_g, in the forward law's direction: the motor drives while
  // T_g sigma >= 0 (at rest, sigma is the direction the wheel starts in); i = (T_m + B_m' w + F)
  // / K_t', with the breakaway friction tau_s' at rest (the forward law's breakaway torque)
  const double factor = gear_input_factor(c, Tg, sigma);
  const double Tm = factor * Tg;
  const double speed = std::abs(w);
  const double F = sigma * (speed == 0.0 ? c.tau_s : coulomb_magnitude(c, speed));
  i = (Tm + c.Bm * w + F) / c.Kt;
  // d/dt: dT_m = factor dT_g, dF = tau_c''(|w|) w' (d|w|/dt = sigma w')
  didt = (factor * Tg_rate + c.Bm * a + coulomb_magnitude_slope(c, speed) * a) / c.Kt;
}

}  // namespace

ModelElectrical evaluate_energy_model(EnergyModel model, const DriveModel& c, const WheelMotion& w,
                                      InverseTerms terms, double heading) {
  double tR = 0.0, tL = 0.0, rR = 0.0, rL = 0.0;
  if (model == EnergyModel::mixed) dynamic_load(c, w, tR, tL, rR, rL);
  ModelElectrical m;
  if (terms == InverseTerms::paper) {
    // i = (J_m' w' + B_m' w + tau_dyn) / K_t', and its rate (the inverse motor law)
    m.e.current_right = motor_current_for(c, w.a_right, w.w_right, tR);
    m.e.current_left = motor_current_for(c, w.a_left, w.w_left, tL);
    m.didt_right = motor_current_for(c, w.j_right, w.a_right, rR);
    m.didt_left = motor_current_for(c, w.j_left, w.a_left, rL);
  } else {
    // T_g = tau_dyn + J_m' w' + sigma tau_rr - Q_g(phi): the wheel side of the forward chain
    double QR = 0.0, QL = 0.0, dQR = 0.0, dQL = 0.0;
    gravity_torques(c, heading, QR, QL);
    gravity_torque_rates(c, heading, body_yaw_rate(c, w.w_right, w.w_left), dQR, dQL);
    const double sR = slip_direction(w.w_right, w.a_right), sL = slip_direction(w.w_left, w.a_left);
    const double TgR = tR + c.Jm * w.a_right + sR * c.tau_rr - QR;
    const double TgL = tL + c.Jm * w.a_left + sL * c.tau_rr - QL;
    power_train_current(c, TgR, rR + c.Jm * w.j_right - dQR, w.w_right, w.a_right, sR,
                        m.e.current_right, m.didt_right);
    power_train_current(c, TgL, rL + c.Jm * w.j_left - dQL, w.w_left, w.a_left, sL,
                        m.e.current_left, m.didt_left);
  }
  // V = R i + K_e' w + L di/dt
  m.e.voltage_right = motor_voltage(c, m.e.current_right, w.w_right, m.didt_right);
  m.e.voltage_left = motor_voltage(c, m.e.current_left, w.w_left, m.didt_left);
  return m;
}

}  // namespace ddmr
