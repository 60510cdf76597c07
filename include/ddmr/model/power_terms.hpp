// The power-term ledger: every energy term of the model declared once (docs/models.md 5,
// docs/design.md, "Adding a physics term"). The quadrature states of the forward model, the exact solver's
// integrals, the energy.* fields of summary.json, the human summary, the breakdown figure, the
// report caption and the one balance residual are all generated from kPowerTerms.
//
// (DriveModel, wheel speeds, currents, voltages) => (term powers, W; term energies, J; residual, J)
//
//   balance:   E_net = sum over dissipated terms of int p_k dt + sum over stored terms of dE_k
//   copper:    p = R (i_R^2 + i_L^2)
//   viscous:   p = B_m' (w_R^2 + w_L^2)
//   mismatch:  p = (K_e' - K_t') (i_R w_R + i_L w_L)      (0 for a consistent motor, K_t = K_e)
//   coulomb:   p = tau_c'(|w_j|) |w_j|, summed over the wheels   (docs/models.md, "The power train")
//   gear:      p = T_m,j w_j - T_g,j w_j >= 0, T_m = K_t' i - B_m' w - F
//   rolling:   p = tau_rr |w_j|
//   driver:    p = R_d (i_R^2 + i_L^2)
//   kinetic:   E = 1/2 J_d (w_R^2 + w_L^2) + 1/2 m v^2 + 1/2 I phi'^2   (model/drive_model.hpp)
//   potential: E = g sin(theta) [m (x cos psi + y sin psi) + md cos(phi - psi)] - (the same at
//              the start pose): what the robot gained on the slope
//   magnetic:  E = 1/2 L (i_R^2 + i_L^2)
//   bus side (balance_sign 0, outside E_net): electronics p = P_e; brake p = max(-P_bus, 0)
//   without regeneration, P_bus = P_R + P_L + P_e
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>

#include "ddmr/model/drive_model.hpp"

namespace ddmr {

/// The energy accounting of a run, in J (docs/models.md section 5). Each field is the value of
/// one ledger entry (kPowerTerms, kSourceFields); summary.json's energy.* keys are their keys.
struct EnergySummary {
  double net_J = 0.0;             ///< int (P_R + P_L) dt, regeneration credited
  double drawn_J = 0.0;           ///< int max(P, 0) dt on the bus
  double returned_J = 0.0;        ///< int max(-P, 0) dt on the bus
  double right_J = 0.0;           ///< int P_R dt
  double left_J = 0.0;            ///< int P_L dt
  double drawn_right_J = 0.0;     ///< int max(P_R, 0) dt
  double drawn_left_J = 0.0;      ///< int max(P_L, 0) dt
  double returned_right_J = 0.0;  ///< int max(-P_R, 0) dt
  double returned_left_J = 0.0;   ///< int max(-P_L, 0) dt
  double copper_loss_J = 0.0;     ///< int R_m (i_R^2 + i_L^2) dt
  double friction_loss_J = 0.0;   ///< int B_m' (w_R^2 + w_L^2) dt
  double kinetic_initial_J = 0.0; ///< kinetic energy at t = 0 (0: the robot starts at rest)
  double kinetic_final_J = 0.0;   ///< kinetic energy at the end
  double magnetic_final_J = 0.0;  ///< 1/2 L (i_R^2 + i_L^2) at the end
  double conversion_mismatch_J = 0.0;  ///< int (K_e' - K_t') i w dt; 0 when K_t = K_e
  double coulomb_loss_J = 0.0;    ///< int tau_c'(|w|) |w| dt, both wheels
  double gear_loss_J = 0.0;       ///< int (T_m - T_g) w dt, both wheels
  double rolling_loss_J = 0.0;    ///< int tau_rr |w| dt, both wheels
  double driver_loss_J = 0.0;     ///< int R_d (i_R^2 + i_L^2) dt
  double potential_initial_J = 0.0;  ///< potential energy at t = 0 (reference of the change)
  double potential_final_J = 0.0;    ///< potential energy at the end
  double electronics_J = 0.0;     ///< int P_e dt (bus side)
  double brake_loss_J = 0.0;      ///< int max(-P_bus, 0) dt without regeneration (bus side)
  double bus_J = 0.0;             ///< net + electronics + brake: what the bus takes from the supply
  double source_J = 0.0;          ///< drawn - regen_efficiency * returned: what the source gives
  /// net - (sum of the dissipated and stored terms of kPowerTerms): an integration check
  double balance_residual_J = 0.0;
};

/// The drive's instantaneous state as a dissipated term's power sees it (SI: rad/s, A, V).
struct DriveInstant {
  double wR = 0.0, wL = 0.0;  ///< wheel speeds, rad/s
  double iR = 0.0, iL = 0.0;  ///< currents, A
  double VR = 0.0, VL = 0.0;  ///< terminal voltages, V
  double Pe = 0.0;            ///< the electronics load drawn now, W (0 once the supply is cut)
};

/// The state a stored term's energy is a function of (SI: rad/s, A, m, rad).
struct StoredInstant {
  double wR = 0.0, wL = 0.0;  ///< wheel speeds, rad/s
  double iR = 0.0, iL = 0.0;  ///< currents, A
  double x = 0.0, y = 0.0, heading = 0.0;  ///< pose of the axle midpoint, m, m, rad
  double x0 = 0.0, y0 = 0.0, heading0 = 0.0;  ///< the pose at the start, m, m, rad
};

/// How the currents depend on the state (for Jacobian rows): d i_j / d w_j, d i_j / d i_j (1 when
/// the current is a state, L > 0; else 0), and d i_j / dt through the input's slope.
struct CurrentPartials {
  double di_dw = 0.0, di_di = 0.0, diR_dt = 0.0, diL_dt = 0.0;
};

/// One row of the forward model's Jacobian: d p / d (w_R, w_L, i_R, i_L) and d p / dt.
struct PowerPartials {
  double wR = 0.0, wL = 0.0, iR = 0.0, iL = 0.0, t = 0.0;
};

/// The closed-form integrals of one exact-solver mode over an interval between events, each
/// already summed over the wheels the mode moves: int i^2, int i w and int w^2 (units A^2 s,
/// A rad, rad^2/s), w_abs = int sum_j |w_j| (rad; |w_j| = sigma_j w_j in slip, 0 stuck), the
/// mode's gear factor g (eta_f or 1 / eta_b, shared by the wheels it moves), the duration (s) and
/// bus_returned = int max(-(P_R + P_L + P_e), 0) (J, from the scan of the bus's sign changes).
/// The open-loop solver passes each mode with duration and bus_returned 0, and the interval once
/// more with only those two set (the bus-side terms), so that every term is counted once; the
/// speed-controlled one passes the run's sums of all of them once (gear factor 1), which is the
/// same because every term is linear in them (PowerTerm::exact).
struct ModeQuadratics {
  double ii = 0.0, iw = 0.0, ww = 0.0;
  double w_abs = 0.0;
  double gear_factor = 1.0;
  double duration = 0.0;
  double bus_returned = 0.0;
};

/// Where a term sits in the balance.
enum class TermKind {
  dissipated,  ///< int p dt, a quadrature state of the forward model; leaves the system
  stored       ///< a function of the state; its change over the run enters the balance
};

/// One energy term of the model: its contract with every solver, summary, figure and caption.
/// A function pointer left null means "not applicable" (see each member).
struct PowerTerm {
  std::string_view id;          ///< short name, e.g. "copper"
  TermKind kind;
  std::string_view key;         ///< summary.json energy.<key> (final value for a stored term)
  std::string_view initial_key; ///< stored: energy.<key> of the value at t = 0, or ""
  std::string_view unit;        ///< "J"
  std::string_view human;       ///< label in the terminal summary's "losses" line, or "" (not shown)
  std::string_view figure_label;   ///< label in the breakdown figure
  std::string_view colour;         ///< the breakdown figure's colour, "#rrggbb"
  bool figure_always;              ///< shown in the figure even when 0
  int figure_rank;                 ///< position in the figure's "where it went" column
  std::string_view balance_symbol; ///< its symbol in the balance equation, e.g. "ΔE_kinetic"
  /// -1: the term is on the consumers' side of the balance (E_net = sum of those terms); 0: a
  /// bus-side term outside E_net (electronics, brake resistor), reported and in bus_J
  int balance_sign;
  double EnergySummary::*field;         ///< the summary field of its (final) value
  double EnergySummary::*initial_field; ///< stored: the field of its value at t = 0, or null
  /// dissipated: the term's power, W
  double (*power)(const DriveModel&, const DriveInstant&);
  /// dissipated: its Jacobian row for the stiff stepper
  PowerPartials (*partials)(const DriveModel&, const DriveInstant&, const CurrentPartials&);
  /// dissipated: its integral over an exact-solver interval from the mode quadratics, J; null:
  /// the exact solver cannot integrate it, so an active term sends the run to the ODE path.
  /// Linear in (ii, iw, ww, w_abs, duration, bus_returned) for a fixed gear_factor: a solver
  /// whose modes all have one gear factor may sum the quadratics of a whole run and call it once
  /// (tests/model: PowerTerms.ExactTermsAreLinearInTheQuadratics).
  double (*exact)(const DriveModel&, const ModeQuadratics&);
  /// stored: its value at a state, J
  double (*stored)(const DriveModel&, const StoredInstant&);
  /// whether the term can be non-zero for this model; null: always
  bool (*active)(const DriveModel&);

  /// True if the exact solver handles the term (stored terms are functions of the exact state).
  bool exact_supported() const { return kind == TermKind::stored || exact != nullptr; }
  /// True if the term takes part in a run of this model.
  bool is_active(const DriveModel& c) const { return active == nullptr || active(c); }
};

namespace power_terms {
// Each term's physics, one block each; kPowerTerms below wires them in.

// copper: p = R_m (i_R^2 + i_L^2)
inline double copper_power(const DriveModel& c, const DriveInstant& s) {
  return c.Rm * (s.iR * s.iR + s.iL * s.iL);
}
inline PowerPartials copper_partials(const DriveModel& c, const DriveInstant& s,
                                     const CurrentPartials& d) {
  return {2.0 * c.Rm * s.iR * d.di_dw, 2.0 * c.Rm * s.iL * d.di_dw, 2.0 * c.Rm * s.iR * d.di_di,
          2.0 * c.Rm * s.iL * d.di_di, 2.0 * c.Rm * (s.iR * d.diR_dt + s.iL * d.diL_dt)};
}
inline double copper_exact(const DriveModel& c, const ModeQuadratics& q) { return c.Rm * q.ii; }

// driver: p = R_d (i_R^2 + i_L^2)
inline double driver_power(const DriveModel& c, const DriveInstant& s) {
  return c.Rd * (s.iR * s.iR + s.iL * s.iL);
}
inline PowerPartials driver_partials(const DriveModel& c, const DriveInstant& s,
                                     const CurrentPartials& d) {
  return {2.0 * c.Rd * s.iR * d.di_dw, 2.0 * c.Rd * s.iL * d.di_dw, 2.0 * c.Rd * s.iR * d.di_di,
          2.0 * c.Rd * s.iL * d.di_di, 2.0 * c.Rd * (s.iR * d.diR_dt + s.iL * d.diL_dt)};
}
inline double driver_exact(const DriveModel& c, const ModeQuadratics& q) { return c.Rd * q.ii; }
inline bool driver_active(const DriveModel& c) { return c.Rd > 0.0; }

// Coulomb friction: p = tau_c'(|w|) |w| per wheel
inline double coulomb_power(const DriveModel& c, const DriveInstant& s) {
  const double aR = std::abs(s.wR), aL = std::abs(s.wL);
  return coulomb_magnitude(c, aR) * aR + coulomb_magnitude(c, aL) * aL;
}
inline bool coulomb_active(const DriveModel& c) { return c.tau_c > 0.0 || c.tau_s > 0.0; }
// exact (no Stribeck curve: the exact path declines it): tau_c' int sum_j |w_j|
inline double coulomb_exact(const DriveModel& c, const ModeQuadratics& q) {
  return c.tau_c * q.w_abs;
}

// The torque the motor delivers to the gear, T_m = K_t' i - B_m' w - sign(w) tau_c'(|w|), N*m.
inline double delivered_torque(const DriveModel& c, double i, double w) {
  const double F = w > 0.0 ? coulomb_magnitude(c, w) : w < 0.0 ? -coulomb_magnitude(c, -w) : 0.0;
  return c.Kt * i - c.Bm * w - F;
}
// gear: p = (T_m - T_g) w per wheel, >= 0 both ways
inline double gear_power(const DriveModel& c, const DriveInstant& s) {
  return gear_loss_power(c, delivered_torque(c, s.iR, s.wR), s.wR) +
         gear_loss_power(c, delivered_torque(c, s.iL, s.wL), s.wL);
}
inline bool gear_active(const DriveModel& c) { return c.has_gear_loss(); }
// exact: (1 - g) int T_m w, int T_m w = K_t' int i w - B_m' int w^2 - tau_c' int |w| (in a mode the
// sign of T_m w, hence g, is fixed)
inline double gear_exact(const DriveModel& c, const ModeQuadratics& q) {
  return (1.0 - q.gear_factor) * (c.Kt * q.iw - c.Bm * q.ww - c.tau_c * q.w_abs);
}

// rolling resistance: p = tau_rr |w| per wheel
inline double rolling_power(const DriveModel& c, const DriveInstant& s) {
  return c.tau_rr * (std::abs(s.wR) + std::abs(s.wL));
}
inline bool rolling_active(const DriveModel& c) { return c.tau_rr > 0.0; }
// exact: tau_rr int sum_j |w_j|
inline double rolling_exact(const DriveModel& c, const ModeQuadratics& q) {
  return c.tau_rr * q.w_abs;
}

// electronics: p = P_e (bus side)
inline double electronics_power(const DriveModel&, const DriveInstant& s) { return s.Pe; }
inline bool electronics_active(const DriveModel& c) { return c.electronics > 0.0; }
// exact: P_e times the duration (the ideal supply is never cut)
inline double electronics_exact(const DriveModel& c, const ModeQuadratics& q) {
  return c.electronics * q.duration;
}

// brake resistor: p = max(-(P_R + P_L + P_e), 0) without regeneration (bus side)
inline double brake_power(const DriveModel& c, const DriveInstant& s) {
  if (c.regeneration) return 0.0;
  return std::max(-(s.VR * s.iR + s.VL * s.iL + s.Pe), 0.0);
}
inline bool brake_active(const DriveModel& c) { return !c.regeneration; }
// exact: the negative part of P_bus + P_e, integrated piece by piece between its sign changes
inline double brake_exact(const DriveModel& c, const ModeQuadratics& q) {
  return c.regeneration ? 0.0 : q.bus_returned;
}

// viscous friction: p = B_m' (w_R^2 + w_L^2)
inline double friction_power(const DriveModel& c, const DriveInstant& s) {
  return c.Bm * (s.wR * s.wR + s.wL * s.wL);
}
inline PowerPartials friction_partials(const DriveModel& c, const DriveInstant& s,
                                       const CurrentPartials&) {
  return {2.0 * c.Bm * s.wR, 2.0 * c.Bm * s.wL, 0.0, 0.0, 0.0};
}
inline double friction_exact(const DriveModel& c, const ModeQuadratics& q) { return c.Bm * q.ww; }

// conversion mismatch: p = (K_e' - K_t') (i_R w_R + i_L w_L)
inline double mismatch_power(const DriveModel& c, const DriveInstant& s) {
  return (c.Ke - c.Kt) * (s.iR * s.wR + s.iL * s.wL);
}
inline PowerPartials mismatch_partials(const DriveModel& c, const DriveInstant& s,
                                       const CurrentPartials& d) {
  const double dk = c.Ke - c.Kt;
  return {dk * (s.iR + s.wR * d.di_dw), dk * (s.iL + s.wL * d.di_dw), dk * s.wR * d.di_di,
          dk * s.wL * d.di_di, dk * (s.wR * d.diR_dt + s.wL * d.diL_dt)};
}
inline double mismatch_exact(const DriveModel& c, const ModeQuadratics& q) {
  return (c.Ke - c.Kt) * q.iw;
}

// kinetic: E = 1/2 J_d (w_R^2 + w_L^2) + body (model/drive_model.hpp)
inline double kinetic_stored(const DriveModel& c, const StoredInstant& s) {
  return kinetic_energy(c, s.wR, s.wL);
}
// potential: E = g sin(theta) [m (x cos psi + y sin psi) + md cos(phi - psi)], from the start
inline double potential_stored(const DriveModel& c, const StoredInstant& s) {
  return potential_energy(c, s.x, s.y, s.heading) - potential_energy(c, s.x0, s.y0, s.heading0);
}
inline bool potential_active(const DriveModel& c) { return c.has_slope(); }
// magnetic: E = 1/2 L (i_R^2 + i_L^2)
inline double magnetic_stored(const DriveModel& c, const StoredInstant& s) {
  return magnetic_energy(c, s.iR, s.iL);
}

}  // namespace power_terms

/// The ledger, in the order the balance sums it (the order fixes the residual's rounding).
inline constexpr std::array kPowerTerms = {
    PowerTerm{"copper", TermKind::dissipated, "copper_loss_J", "", "J", "copper",
              "copper loss R i²", "#D55E00", true, 0, "copper", -1, &EnergySummary::copper_loss_J,
              nullptr, power_terms::copper_power, power_terms::copper_partials,
              power_terms::copper_exact, nullptr, nullptr},
    PowerTerm{"friction", TermKind::dissipated, "friction_loss_J", "", "J", "friction",
              "friction loss B ω²", "#E69F00", true, 1, "friction", -1,
              &EnergySummary::friction_loss_J, nullptr, power_terms::friction_power,
              power_terms::friction_partials, power_terms::friction_exact, nullptr, nullptr},
    PowerTerm{"mismatch", TermKind::dissipated, "conversion_mismatch_J", "", "J", "",
              "K_t ≠ K_e mismatch", "#CC79A7", false, 4, "mismatch", -1,
              &EnergySummary::conversion_mismatch_J, nullptr, power_terms::mismatch_power,
              power_terms::mismatch_partials, power_terms::mismatch_exact, nullptr, nullptr},
    PowerTerm{"coulomb", TermKind::dissipated, "coulomb_loss_J", "", "J", "Coulomb",
              "Coulomb friction τ_c |ω|", "#F0E442", false, 5, "coulomb", -1,
              &EnergySummary::coulomb_loss_J, nullptr, power_terms::coulomb_power, nullptr,
              power_terms::coulomb_exact, nullptr, power_terms::coulomb_active},
    PowerTerm{"gear", TermKind::dissipated, "gear_loss_J", "", "J", "gear",
              "gear loss (1 − η) T_m ω", "#999999", false, 6, "gear", -1,
              &EnergySummary::gear_loss_J, nullptr, power_terms::gear_power, nullptr,
              power_terms::gear_exact, nullptr, power_terms::gear_active},
    PowerTerm{"rolling", TermKind::dissipated, "rolling_loss_J", "", "J", "rolling",
              "rolling resistance C_rr N r |ω|", "#8C564B", false, 7, "rolling", -1,
              &EnergySummary::rolling_loss_J, nullptr, power_terms::rolling_power, nullptr,
              power_terms::rolling_exact, nullptr, power_terms::rolling_active},
    PowerTerm{"driver", TermKind::dissipated, "driver_loss_J", "", "J", "driver",
              "driver conduction R_d i²", "#7F3C8D", false, 8, "driver", -1,
              &EnergySummary::driver_loss_J, nullptr, power_terms::driver_power,
              power_terms::driver_partials, power_terms::driver_exact, nullptr,
              power_terms::driver_active},
    PowerTerm{"kinetic", TermKind::stored, "kinetic_final_J", "kinetic_initial_J", "J",
              "kinetic at the end", "kinetic energy at the end", "#0072B2", true, 2, "ΔE_kinetic", -1,
              &EnergySummary::kinetic_final_J, &EnergySummary::kinetic_initial_J, nullptr, nullptr,
              nullptr, power_terms::kinetic_stored, nullptr},
    PowerTerm{"potential", TermKind::stored, "potential_final_J", "potential_initial_J", "J",
              "potential gained", "potential energy gained on the slope", "#009E73", false, 9,
              "ΔE_potential", -1, &EnergySummary::potential_final_J,
              &EnergySummary::potential_initial_J, nullptr, nullptr, nullptr,
              power_terms::potential_stored, power_terms::potential_active},
    PowerTerm{"magnetic", TermKind::stored, "magnetic_final_J", "", "J", "",
              "magnetic energy at the end ½ L i²", "#56B4E9", false, 3, "ΔE_magnetic", -1,
              &EnergySummary::magnetic_final_J, nullptr, nullptr, nullptr, nullptr,
              power_terms::magnetic_stored, nullptr},
    PowerTerm{"electronics", TermKind::dissipated, "electronics_J", "", "J", "electronics",
              "electronics P_e (bus)", "#332288", false, 10, "electronics", 0,
              &EnergySummary::electronics_J, nullptr, power_terms::electronics_power, nullptr,
              power_terms::electronics_exact, nullptr, power_terms::electronics_active},
    PowerTerm{"brake", TermKind::dissipated, "brake_loss_J", "", "J", "brake",
              "brake resistor (no regeneration)", "#AA4499", false, 11, "brake", 0,
              &EnergySummary::brake_loss_J, nullptr, power_terms::brake_power, nullptr,
              power_terms::brake_exact, nullptr, power_terms::brake_active},
};

/// Number of dissipated terms: the forward model integrates one quadrature state for each.
inline constexpr std::size_t kDissipatedTermCount = [] {
  std::size_t n = 0;
  for (const PowerTerm& t : kPowerTerms) n += t.kind == TermKind::dissipated ? 1 : 0;
  return n;
}();

/// The dissipated terms in ledger order (index k is quadrature state slot::first_dissipated + k).
inline constexpr std::array<PowerTerm, kDissipatedTermCount> kDissipatedTerms = [] {
  std::array<PowerTerm, kDissipatedTermCount> a{};
  std::size_t n = 0;
  for (const PowerTerm& t : kPowerTerms) {
    if (t.kind == TermKind::dissipated) a[n++] = t;
  }
  return a;
}();

/// The index in kDissipatedTerms of the term with that id (compile-time; the id must exist).
constexpr std::size_t dissipated_index(std::string_view id) {
  for (std::size_t k = 0; k < kDissipatedTerms.size(); ++k) {
    if (kDissipatedTerms[k].id == id) return k;
  }
  return kDissipatedTermCount;  // not a dissipated term: an out-of-range index fails loudly
}

/// A summary.json energy.* field that is not a term: the source side (per motor, drawn, returned).
struct SourceField {
  std::string_view key;          ///< energy.<key>
  std::string_view label;        ///< a few words for figures and tables
  std::string_view unit;         ///< "J"
  /// +1: the supply side of the balance (E_net); 0: reported, not in the balance
  int balance_sign;
  double EnergySummary::*field;  ///< its summary field
};

/// The source side of the ledger: what the motors take from and give back to the supply, J.
inline constexpr std::array kSourceFields = {
    SourceField{"net_J", "net energy", "J", 1, &EnergySummary::net_J},
    SourceField{"drawn_J", "drawn from the supply", "J", 0, &EnergySummary::drawn_J},
    SourceField{"returned_J", "returned to the supply", "J", 0, &EnergySummary::returned_J},
    SourceField{"right_J", "net, right motor", "J", 0, &EnergySummary::right_J},
    SourceField{"left_J", "net, left motor", "J", 0, &EnergySummary::left_J},
    SourceField{"drawn_right_J", "drawn, right motor", "J", 0, &EnergySummary::drawn_right_J},
    SourceField{"drawn_left_J", "drawn, left motor", "J", 0, &EnergySummary::drawn_left_J},
    SourceField{"returned_right_J", "returned, right motor", "J", 0, &EnergySummary::returned_right_J},
    SourceField{"returned_left_J", "returned, left motor", "J", 0, &EnergySummary::returned_left_J},
    SourceField{"source_J", "what the source gives", "J", 0, &EnergySummary::source_J},
    SourceField{"bus_J", "through the bus: net + electronics + brake", "J", 0, &EnergySummary::bus_J},
};

/// summary.json's key of the balance residual.
inline constexpr std::string_view kBalanceResidualKey = "balance_residual_J";

/// The balance residual E_net - sum of the terms, J, with `change(term)` the term's energy over
/// the run (a dissipated term's integral, a stored term's final minus initial value).
template <class Change>
double balance_residual(double net_J, Change&& change) {
  double consumed = 0.0;
  for (const PowerTerm& t : kPowerTerms) consumed += -t.balance_sign * change(t);
  return net_J - consumed;
}

/// The balance residual of a summary (its terms' fields), J.
double balance_residual(const EnergySummary& e);

/// The balance as text, from the ledger: "net = copper + friction + mismatch + ΔE_kinetic +
/// ΔE_magnetic" (captions, checks).
std::string balance_equation();

/// The first active term of this model that the exact solver cannot integrate, or nullptr.
const PowerTerm* first_term_without_exact(const DriveModel& c);

}  // namespace ddmr
