#include "ddmr/fit/motor_sheet.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace ddmr {

double motor_sheet_voltage(const Scenario& s) {
  return s.robot.motor_datasheet ? s.robot.motor_datasheet->voltage : s.supply.voltage;
}

std::vector<MotorOperatingPoint> motor_characteristic(const Scenario& s, int n) {
  const double V = motor_sheet_voltage(s);
  const MotorDatasheet d = equivalent_datasheet(s.robot.motor, V);
  std::vector<MotorOperatingPoint> pts;
  for (int k = 0; k < n; ++k) {
    const double tau = d.stall_torque * k / (n - 1);
    pts.push_back(motor_operating_point(s.robot.motor, V, tau));
  }
  return pts;
}

std::string motor_sheet_text(const Scenario& s) {
  const MotorParams& m = s.robot.motor;
  const double V = motor_sheet_voltage(s);
  const MotorDatasheet d = s.robot.motor_datasheet ? *s.robot.motor_datasheet
                                                   : equivalent_datasheet(m, V);
  std::string t;
  t += fmt::format("motor (motor shaft; gear.ratio = {:.6g} applies at the wheel)\n",
                   s.robot.gear_ratio);
  t += s.robot.motor_datasheet ? "datasheet (motor.datasheet):\n"
                               : fmt::format("datasheet implied by the constants at {:.6g} V (the "
                                             "supply's):\n", V);
  t += fmt::format("  voltage       V    = {:.6g} V\n", d.voltage);
  t += fmt::format("  stall torque  τ_s  = {:.6g} N*m\n", d.stall_torque);
  t += fmt::format("  stall current I_s  = {:.6g} A\n", d.stall_current);
  t += fmt::format("  free speed    ω_f  = {:.6g} rad/s ({:.6g} rpm)\n", d.free_speed,
                   d.free_speed * 30.0 / 3.14159265358979323846);
  t += fmt::format("  free current  I_f  = {:.6g} A\n", d.free_current);
  t += s.robot.motor_datasheet ? "constants derived from it:\n" : "constants (scenario keys):\n";
  const bool ds = s.robot.motor_datasheet.has_value();
  t += fmt::format("  motor.resistance        R   = {:.6g} ohm{}\n", m.resistance,
                   ds ? "        V / I_s" : "");
  t += fmt::format("  motor.back_emf_constant K_e = {:.6g} V*s/rad{}\n", m.back_emf_constant,
                   ds ? "    (V - R I_f) / ω_f" : "");
  t += fmt::format("  motor.torque_constant   K_t = {:.6g} N*m/A{}\n", m.torque_constant,
                   ds ? "      τ_s / (I_s - I_f)" : "");
  t += fmt::format("  motor.coulomb_friction  τ_c = {:.6g} N*m{}\n", m.coulomb_friction,
                   ds ? "        K_t I_f, Coulomb friction" : "");
  t += fmt::format("  motor.viscous_friction  B_m = {:.6g} N*m*s/rad\n", m.viscous_friction);
  const double ratio = m.torque_constant / m.back_emf_constant;
  t += fmt::format("K_t / K_e = {:.4g}{}\n", ratio,
                   ratio < 1.0 ? fmt::format(": {:.3g} % of the power converted at the back EMF "
                                             "is lost in the motor besides friction and copper",
                                             100.0 * (1.0 - ratio))
                               : "");
  const auto pts = motor_characteristic(s);
  const auto best_p = std::max_element(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.power_out < b.power_out;
  });
  const auto best_e = std::max_element(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.efficiency < b.efficiency;
  });
  t += fmt::format("peak output power {:.4g} W at {:.4g} N*m, {:.4g} rad/s\n", best_p->power_out,
                   best_p->torque, best_p->speed);
  t += fmt::format("peak efficiency {:.3g} % at {:.4g} N*m, {:.4g} rad/s\n",
                   100.0 * best_e->efficiency, best_e->torque, best_e->speed);
  return t;
}

std::vector<XyFigure> motor_sheet_figures(const Scenario& s) {
  const auto pts = motor_characteristic(s);
  const double V = motor_sheet_voltage(s);
  XyFigure a{"motor_speed_current", fmt::format("Motor at {:.4g} V: speed and current", V),
             "shaft torque τ (N·m)", "speed ω (rad/s)", "current i (A)", {}};
  XyFigure b{"motor_power_efficiency",
             fmt::format("Motor at {:.4g} V: output power and efficiency", V),
             "shaft torque τ (N·m)", "output power τ ω (W)", "efficiency τ ω / (V i) (%)", {}};
  XySeries w{"speed ω (left)", {}}, i{"current i (right)", {}, true};
  XySeries p{"output power (left)", {}}, e{"efficiency (right)", {}, true};
  for (const auto& q : pts) {
    w.points.emplace_back(q.torque, q.speed);
    i.points.emplace_back(q.torque, q.current);
    p.points.emplace_back(q.torque, q.power_out);
    e.points.emplace_back(q.torque, 100.0 * q.efficiency);
  }
  a.series = {w, i};
  b.series = {p, e};
  return {a, b};
}

}  // namespace ddmr
