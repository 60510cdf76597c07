// The battery model (battery.hpp): stack scaling, OCV, the power coupling, the rates and the
// energy chain.
//
// (BatteryParams) => (BatteryModel);  (BatteryModel, BatteryState, P) => (I, V_t, rates, losses)
#include "ddmr/model/battery.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace ddmr {

namespace {

/// The index of the OCV piece holding soc: the largest i with soc_i <= soc, at most n - 2.
std::size_t piece_of(const BatteryModel& m, double soc) {
  const std::size_t n = m.soc.size();
  const auto it = std::upper_bound(m.soc.begin(), m.soc.end(), soc);
  const std::size_t i = it == m.soc.begin() ? 0 : static_cast<std::size_t>(it - m.soc.begin()) - 1;
  return std::min(i, n - 2);
}

/// int_0^s OCV(u) du, V (OCV held at its end values outside [0, 1]).
double ocv_integral(const BatteryModel& m, double s) {
  if (s <= 0.0) return s * m.voltage.front();
  double acc = 0.0;
  for (std::size_t i = 0; i + 1 < m.soc.size(); ++i) {
    const double a = m.soc[i], b = std::min(m.soc[i + 1], s);
    // int_a^b (V_i + k (u - a)) du = (b - a) (V_i + k (b - a) / 2)
    const double h = b - a;
    acc += h * (m.voltage[i] + 0.5 * m.slope[i] * h);
    if (s <= m.soc[i + 1]) return acc;
  }
  return acc + (s - 1.0) * m.voltage.back();
}

/// E = OCV(s) - sum_k v_k, V: the source voltage behind R0.
double source_voltage(const BatteryModel& m, const BatteryState& x) {
  double e = ocv(m, x.soc);
  for (std::size_t k = 0; k < m.pairs; ++k) e -= x.v[k];
  return e;
}

}  // namespace

BatteryModel make_battery_model(const BatteryParams& p) {
  BatteryModel m;
  const double ns = p.cells_series, np = p.cells_parallel;
  // OCV(s) = N_s OCV_cell(s): the table, or linear from ocv_empty (s = 0) to ocv_full (s = 1)
  if (p.ocv.empty()) {
    m.soc = {0.0, 1.0};
    m.voltage = {ns * p.ocv_empty.value_or(0.0), ns * p.ocv_full.value_or(0.0)};
  } else {
    for (const OcvPoint& q : p.ocv) {
      m.soc.push_back(q.soc);
      m.voltage.push_back(ns * q.voltage);
    }
  }
  assert(m.soc.size() >= 2);
  // slope_i = (V_{i+1} - V_i) / (s_{i+1} - s_i)
  for (std::size_t i = 0; i + 1 < m.soc.size(); ++i)
    m.slope.push_back((m.voltage[i + 1] - m.voltage[i]) / (m.soc[i + 1] - m.soc[i]));
  // R x N_s / N_p, C x N_p / N_s, Q x N_p, cutoff x N_s, max charge current x N_p
  m.R0 = p.resistance * ns / np;
  assert(p.rc.size() <= kMaxRcPairs);
  m.pairs = std::min(p.rc.size(), kMaxRcPairs);
  for (std::size_t k = 0; k < m.pairs; ++k) {
    m.R[k] = p.rc[k].resistance * ns / np;
    m.C[k] = p.rc[k].capacitance * np / ns;
    m.tau[k] = m.R[k] * m.C[k];
  }
  m.Q_As = 3600.0 * p.capacity_Ah * np;
  m.cutoff_V = p.cutoff_voltage * ns;
  m.eta_c = p.charge_efficiency;
  m.max_charge_A =
      p.max_charge_current ? *p.max_charge_current * np : std::numeric_limits<double>::infinity();
  m.initial_soc = p.initial_soc;
  m.cells_series = p.cells_series;
  m.cells_parallel = p.cells_parallel;
  return m;
}

double ocv(const BatteryModel& m, double soc) {
  const double s = std::clamp(soc, 0.0, 1.0);
  const std::size_t i = piece_of(m, s);
  // OCV(s) = V_i + slope_i (s - s_i)
  return m.voltage[i] + m.slope[i] * (s - m.soc[i]);
}

double ocv_slope(const BatteryModel& m, double soc) { return m.slope[piece_of(m, soc)]; }

BatteryState initial_battery_state(const BatteryModel& m) {
  BatteryState x;
  x.soc = m.initial_soc;
  return x;
}

BatteryOperatingPoint battery_operating_point(const BatteryModel& m, const BatteryState& x,
                                              double P) {
  BatteryOperatingPoint op;
  const double E = source_voltage(m, x);
  // R0 I^2 - E I + P = 0:  I = 2 P / (E + sqrt(E^2 - 4 R0 P))
  const double disc = E * E - 4.0 * m.R0 * P;
  const double den = E + std::sqrt(std::max(disc, 0.0));
  if (P != 0.0 && (disc < 0.0 || !(den > 0.0))) {
    // beyond the maximum power E^2 / (4 R0): report the maximum-power point I = E / (2 R0)
    op.status = BatteryDelivery::beyond_max_power;
    op.current_A = m.R0 > 0.0 && E > 0.0 ? E / (2.0 * m.R0) : 0.0;
    op.terminal_V = E - m.R0 * op.current_A;
    op.accepted_power_W = op.terminal_V * op.current_A;
    return op;
  }
  op.current_A = P == 0.0 ? 0.0 : 2.0 * P / den;
  if (op.current_A < -m.max_charge_A) {
    // charging above the limit: I = -I_max; the battery absorbs V_t(-I_max) I_max, the brake the
    // rest
    op.status = BatteryDelivery::charge_limited;
    op.current_A = -m.max_charge_A;
    op.terminal_V = E - m.R0 * op.current_A;
    op.accepted_power_W = op.terminal_V * op.current_A;
    op.brake_power_W = op.accepted_power_W - P;
    return op;
  }
  // V_t = E - R0 I
  op.terminal_V = E - m.R0 * op.current_A;
  op.accepted_power_W = P;
  return op;
}

BatteryRates battery_rates(const BatteryModel& m, const BatteryState& x, double I) {
  BatteryRates r;
  const double V = ocv(m, x.soc);
  // I_chem = I (discharge), eta_c I (charge);  s' = -I_chem / Q
  const double I_chem = I >= 0.0 ? I : m.eta_c * I;
  r.soc_rate = -I_chem / m.Q_As;
  // C_k v_k' = I - v_k / R_k
  for (std::size_t k = 0; k < m.pairs; ++k) {
    const double through_R = x.v[k] / m.R[k];
    r.v_rate[k] = (I - through_R) / m.C[k];
    // losses v_k^2 / R_k;  stored rate C_k v_k v_k' = v_k (I - v_k / R_k)
    r.rc_loss_W += x.v[k] * through_R;
    r.rc_stored_rate_W += x.v[k] * (I - through_R);
  }
  // p_chem = OCV(s) I_chem;  R0 I^2;  (1 - eta_c) OCV |I| while charging
  r.chemical_W = V * I_chem;
  r.r0_loss_W = m.R0 * I * I;
  r.coulombic_loss_W = I < 0.0 ? (1.0 - m.eta_c) * V * (-I) : 0.0;
  return r;
}

double rc_stored_energy(const BatteryModel& m, const BatteryState& x) {
  // sum C_k v_k^2 / 2
  double e = 0.0;
  for (std::size_t k = 0; k < m.pairs; ++k) e += 0.5 * m.C[k] * x.v[k] * x.v[k];
  return e;
}

double chemical_energy_between(const BatteryModel& m, double soc_from, double soc_to) {
  // Q int_{s_to}^{s_from} OCV(s) ds, exact on each linear piece
  return m.Q_As * (ocv_integral(m, soc_from) - ocv_integral(m, soc_to));
}

bool below_cutoff(const BatteryModel& m, double terminal_V, double soc) {
  return (m.cutoff_V > 0.0 && terminal_V <= m.cutoff_V) || soc <= 0.0;
}

BatteryCurrentPartials battery_current_partials(const BatteryModel& m, const BatteryState& x,
                                                double P) {
  BatteryCurrentPartials d;
  const BatteryOperatingPoint op = battery_operating_point(m, x, P);
  if (op.status != BatteryDelivery::ok) return d;
  // implicit derivative of R0 I^2 - E I + P = 0: (2 R0 I - E) dI - I dE + dP = 0, and
  // E - 2 R0 I = sqrt(E^2 - 4 R0 P) =: D;  dI/dP = 1 / D, dI/dE = -I / D
  const double D = source_voltage(m, x) - 2.0 * m.R0 * op.current_A;
  d.dI_dP = 1.0 / D;
  const double dI_dE = -op.current_A / D;
  // dE/ds = OCV'(s) inside [0, 1] (OCV is held outside), dE/dv_k = -1
  d.dI_dsoc = x.soc >= 0.0 && x.soc <= 1.0 ? dI_dE * ocv_slope(m, x.soc) : 0.0;
  for (std::size_t k = 0; k < m.pairs; ++k) d.dI_dv[k] = -dI_dE;
  return d;
}

BatteryRatesJacobian battery_rates_jacobian(const BatteryModel& m, const BatteryState& x,
                                            double P) {
  BatteryRatesJacobian J;
  const BatteryOperatingPoint op = battery_operating_point(m, x, P);
  const BatteryCurrentPartials d = battery_current_partials(m, x, P);
  // dI/dx_j, dI/dP (0 when the current does not follow P)
  std::array<double, 1 + kMaxRcPairs> dI{};
  dI[0] = d.dI_dsoc;
  for (std::size_t k = 0; k < m.pairs; ++k) dI[1 + k] = d.dI_dv[k];
  // s' = -I_chem / Q:  ds'/dx = -(dI_chem/dI) dI/dx / Q
  const double chem = op.current_A >= 0.0 ? 1.0 : m.eta_c;
  for (std::size_t j = 0; j <= m.pairs; ++j) J.dx[0][j] = -chem * dI[j] / m.Q_As;
  J.dP[0] = -chem * d.dI_dP / m.Q_As;
  // v_k' = (I - v_k / R_k) / C_k:  dv_k'/dx_j = dI/dx_j / C_k - [j = 1 + k] / (R_k C_k)
  for (std::size_t k = 0; k < m.pairs; ++k) {
    for (std::size_t j = 0; j <= m.pairs; ++j) J.dx[1 + k][j] = dI[j] / m.C[k];
    J.dx[1 + k][1 + k] -= 1.0 / m.tau[k];
    J.dP[1 + k] = d.dI_dP / m.C[k];
  }
  return J;
}

}  // namespace ddmr
