#include "ddmr/model/datasheet.hpp"

#include <fmt/format.h>

namespace ddmr {

DerivedMotor derive_motor(const MotorDatasheet& d) {
  DerivedMotor m;
  // R = V / I_s (stall: no back EMF)
  m.resistance = d.voltage / d.stall_current;
  // K_e = (V - R I_f) / w_f (free run)
  m.back_emf_constant = (d.voltage - m.resistance * d.free_current) / d.free_speed;
  // K_t = tau_s / (I_s - I_f): the stall torque is what is left after the friction K_t I_f
  m.torque_constant = d.stall_torque / (d.stall_current - d.free_current);
  // tau_c = K_t I_f: at free speed the whole torque goes to friction
  m.coulomb_friction = m.torque_constant * d.free_current;
  return m;
}

std::optional<DatasheetIssue> datasheet_issue(const MotorDatasheet& d) {
  if (!(d.free_current < d.stall_current)) {
    return DatasheetIssue{"free_current", "must be below the stall current",
                          fmt::format("< stall_current = {:.6g} A", d.stall_current),
                          fmt::format("{:.6g} A", d.free_current)};
  }
  const DerivedMotor m = derive_motor(d);
  if (!(m.kt_over_ke() <= 1.0 + kDatasheetRounding)) {
    // the shaft would deliver K_t i w while the back EMF converts only K_e i w
    return DatasheetIssue{
        "stall_torque", "implies creating energy",
        "K_t <= K_e (K_t / K_e <= 1: the shaft cannot deliver more than the back EMF converts)",
        fmt::format("K_t = tau_s / (I_s - I_f) = {:.6g} / ({:.6g} - {:.6g}) = {:.6g} N*m/A, K_e = "
                    "(V - R I_f) / w_f = ({:.6g} - {:.6g} * {:.6g}) / {:.6g} = {:.6g} V*s/rad, "
                    "K_t / K_e = {:.4g}",
                    d.stall_torque, d.stall_current, d.free_current, m.torque_constant, d.voltage,
                    m.resistance, d.free_current, d.free_speed, m.back_emf_constant,
                    m.kt_over_ke())};
  }
  return std::nullopt;
}

}  // namespace ddmr
