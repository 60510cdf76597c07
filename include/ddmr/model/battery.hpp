// The battery: an equivalent-circuit (Thevenin) model of a stack of cells, as pure functions over
// a constant model and a state (docs/models.md, "Battery").
//
// (BatteryParams: per cell) => (BatteryModel: the stack, scaled once)
// (BatteryModel, BatteryState, bus power P) => (current, terminal voltage, state rates, losses)
//
// Sources: Modelica.Electrical.Batteries (the stack scaling N_s, N_p and the OCV(SoC) table),
// PyBaMM's Thevenin equivalent-circuit model (R0 in series with RC pairs), WPILib BatterySim
// (V = V_ocv - I R0, the R0-only special case).
//
// Symbols (stack values unless said; I > 0 on discharge, out of the + terminal):
//   s      state of charge, [0, 1]                          BatteryState::soc
//   v_k    voltage over RC pair k, V                        BatteryState::v[k]
//   OCV(s) open-circuit voltage, V: the table x N_s         ocv()
//   R0     series resistance, ohm: cell x N_s / N_p         BatteryModel::R0
//   R_k    RC pair resistance, ohm: cell x N_s / N_p        BatteryModel::R
//   C_k    RC pair capacitance, F: cell x N_p / N_s         BatteryModel::C
//   Q      capacity, A*s: 3600 x cell Ah x N_p              BatteryModel::Q_As
//   eta_c  coulombic efficiency on charge, (0, 1]           BatteryModel::eta_c
//
//   terminal   V_t = OCV(s) - R0 I - sum_k v_k
//   RC pair    C_k v_k' = I - v_k / R_k
//   SoC        s' = -I_chem / Q,  I_chem = I (I >= 0), eta_c I (I < 0)
//   power      V_t I = P:  R0 I^2 - E I + P = 0,  E = OCV(s) - sum_k v_k,
//              I = 2 P / (E + sqrt(E^2 - 4 R0 P))   (no cancellation; R0 = 0 gives I = P / E)
//   chain      p_chem = V_t I + R0 I^2 + sum v_k^2 / R_k + d/dt(sum C_k v_k^2 / 2) + p_coulombic
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace ddmr {

/// The most RC pairs a battery may have.
inline constexpr std::size_t kMaxRcPairs = 3;

/// One point of an OCV table: state of charge ([0, 1]) and open-circuit voltage (V, per cell).
struct OcvPoint {
  double soc = 0.0;      ///< state of charge, [0, 1]
  double voltage = 0.0;  ///< open-circuit voltage, V; > 0

  // written out: this header is also compiled as C++17 (the Rosenbrock translation unit)
  bool operator==(const OcvPoint& o) const { return soc == o.soc && voltage == o.voltage; }
};

/// One Thevenin RC pair, per cell.
struct RcPair {
  double resistance = 0.0;   ///< R_k, ohm; > 0
  double capacitance = 0.0;  ///< C_k, F; > 0

  bool operator==(const RcPair& o) const {
    return resistance == o.resistance && capacitance == o.capacitance;
  }
};

/// The battery as the user gives it: per-cell values and the stack's shape ([battery] keys).
struct BatteryParams {
  double capacity_Ah = 0.0;  ///< Q, Ah per cell; (0, inf)
  double initial_soc = 1.0;  ///< s0; [0, 1]
  /// OCV table: soc strictly increasing from 0 to 1, voltage non-decreasing and > 0 (V per cell);
  /// empty for the linear form.
  std::vector<OcvPoint> ocv;
  std::optional<double> ocv_full;            ///< linear OCV: V per cell at s = 1; >= ocv_empty
  std::optional<double> ocv_empty;           ///< linear OCV: V per cell at s = 0; > 0
  double resistance = 0.0;                   ///< R0, ohm per cell; [0, inf)
  std::vector<RcPair> rc;                    ///< Thevenin pairs, at most kMaxRcPairs
  double cutoff_voltage = 0.0;               ///< V per cell; [0, OCV(s0)); 0 = none
  int cells_series = 1;                      ///< N_s; >= 1
  int cells_parallel = 1;                    ///< N_p; >= 1
  double charge_efficiency = 1.0;            ///< eta_c, coulombic, applied on charge; (0, 1]
  std::optional<double> max_charge_current;  ///< A per cell; (0, inf); absent = unlimited

  bool operator==(const BatteryParams& o) const {
    return capacity_Ah == o.capacity_Ah && initial_soc == o.initial_soc && ocv == o.ocv &&
           ocv_full == o.ocv_full && ocv_empty == o.ocv_empty && resistance == o.resistance &&
           rc == o.rc && cutoff_voltage == o.cutoff_voltage && cells_series == o.cells_series &&
           cells_parallel == o.cells_parallel && charge_efficiency == o.charge_efficiency &&
           max_charge_current == o.max_charge_current;
  }
};

/// The constant model of a battery stack, built once by make_battery_model (stack values, SI).
struct BatteryModel {
  std::vector<double> soc;      ///< OCV knots in state of charge, 0 first, 1 last (>= 2 knots)
  std::vector<double> voltage;  ///< stack OCV at the knots, V (cell x N_s)
  std::vector<double> slope;    ///< dOCV/ds of each piece, V (one fewer than the knots)
  double R0 = 0.0;              ///< series resistance, ohm
  std::size_t pairs = 0;        ///< number of RC pairs in use
  std::array<double, kMaxRcPairs> R{};    ///< RC pair resistances, ohm
  std::array<double, kMaxRcPairs> C{};    ///< RC pair capacitances, F
  std::array<double, kMaxRcPairs> tau{};  ///< RC time constants R_k C_k, s (unchanged by stacking)
  double Q_As = 0.0;                      ///< capacity, A*s (coulombs)
  double cutoff_V = 0.0;                  ///< cutoff voltage of the stack, V; 0 = none
  double eta_c = 1.0;                     ///< coulombic efficiency on charge
  double max_charge_A = 0.0;              ///< the largest charge current, A; +inf when unlimited
  double initial_soc = 1.0;               ///< s0
  int cells_series = 1;                   ///< N_s
  int cells_parallel = 1;                 ///< N_p
};

/// Scales the per-cell values to the stack (Modelica.Electrical.Batteries): OCV and cutoff x N_s,
/// capacity and max charge current x N_p, resistances x N_s / N_p, capacitances x N_p / N_s.
/// The parameters must be valid (validate_battery, sim/validate.hpp).
BatteryModel make_battery_model(const BatteryParams& p);

/// The stack's open-circuit voltage, V, linear between the knots; soc clamped to [0, 1].
double ocv(const BatteryModel& m, double soc);

/// dOCV/ds of the piece holding soc, V (the right piece at a knot; the end pieces outside [0, 1]).
double ocv_slope(const BatteryModel& m, double soc);

/// The state of the battery: state of charge and RC pair voltages.
struct BatteryState {
  double soc = 1.0;                     ///< s, [0, 1] while it supplies
  std::array<double, kMaxRcPairs> v{};  ///< RC pair voltages, V (pairs beyond the model's stay 0)
};

/// The initial state: s = s0, the RC pairs relaxed (v_k = 0).
BatteryState initial_battery_state(const BatteryModel& m);

/// How the battery met the bus's power request.
enum class BatteryDelivery {
  ok,                ///< V_t I = P exactly
  beyond_max_power,  ///< P > E^2 / (4 R0) (or E <= 0): the battery cannot deliver P
  charge_limited,    ///< charging above the max charge current: clamped, the rest to the brake
};

/// The battery's answer to a bus power request.
struct BatteryOperatingPoint {
  double current_A = 0.0;         ///< I, A, > 0 discharge
  double terminal_V = 0.0;        ///< V_t = E - R0 I, V
  double accepted_power_W = 0.0;  ///< V_t I, W, > 0 discharge (what the battery really gives)
  double brake_power_W = 0.0;     ///< >= 0: regenerated power the battery cannot take, burnt in
                                  ///< the brake resistor; bus power = accepted - brake
  BatteryDelivery status = BatteryDelivery::ok;
};

/// Solves V_t I = P for the current (P in W, > 0 discharge). beyond_max_power reports the
/// maximum-power point (I = E / (2 R0), V_t = E / 2; I = 0 when R0 = 0 and E <= 0).
BatteryOperatingPoint battery_operating_point(const BatteryModel& m, const BatteryState& x,
                                              double bus_power_W);

/// The state rates and the power terms at a current I (A, > 0 discharge).
struct BatteryRates {
  double soc_rate = 0.0;                     ///< s', 1/s
  std::array<double, kMaxRcPairs> v_rate{};  ///< v_k', V/s
  double chemical_W = 0.0;                   ///< p_chem = OCV(s) I_chem, W (< 0 while charging)
  double r0_loss_W = 0.0;                    ///< R0 I^2, W
  double rc_loss_W = 0.0;                    ///< sum v_k^2 / R_k, W
  double coulombic_loss_W = 0.0;             ///< (1 - eta_c) OCV |I| while charging, W
  double rc_stored_rate_W = 0.0;  ///< d/dt sum C_k v_k^2 / 2 = sum v_k (I - v_k / R_k), W
};

/// s', v_k' and the power chain at current I (A, > 0 discharge).
BatteryRates battery_rates(const BatteryModel& m, const BatteryState& x, double current_A);

/// The energy stored in the RC capacitors, sum C_k v_k^2 / 2, J.
double rc_stored_energy(const BatteryModel& m, const BatteryState& x);

/// The chemical energy released from soc_from down to soc_to, J: Q int_{soc_to}^{soc_from} OCV ds
/// (exact for the piecewise-linear OCV; > 0 when soc_to < soc_from; OCV held outside [0, 1]).
double chemical_energy_between(const BatteryModel& m, double soc_from, double soc_to);

/// Whether the battery has stopped supplying: V_t <= cutoff (when a cutoff is set), or s <= 0.
bool below_cutoff(const BatteryModel& m, double terminal_V, double soc);

/// The partial derivatives of the current of battery_operating_point (for a stiff stepper).
struct BatteryCurrentPartials {
  double dI_dP = 0.0;                       ///< 1/V
  double dI_dsoc = 0.0;                     ///< A
  std::array<double, kMaxRcPairs> dI_dv{};  ///< A/V
};

/// dI/dP = 1 / sqrt(E^2 - 4 R0 P), dI/dE = -I / sqrt(E^2 - 4 R0 P), with dE/ds = OCV'(s) and
/// dE/dv_k = -1. Zero when the current does not follow P (charge_limited, beyond_max_power).
BatteryCurrentPartials battery_current_partials(const BatteryModel& m, const BatteryState& x,
                                                double bus_power_W);

/// The Jacobian of the battery's state rates at a constant bus power, for a stiff stepper:
/// x = (s, v_0, ..., v_{K-1}), x' = f(x, P) with the current of battery_operating_point.
struct BatteryRatesJacobian {
  /// d x'_i / d x_j: row i, column j; index 0 is s, 1 + k is v_k (rows and columns beyond the
  /// model's pairs are 0).
  std::array<std::array<double, 1 + kMaxRcPairs>, 1 + kMaxRcPairs> dx{};
  std::array<double, 1 + kMaxRcPairs> dP{};  ///< d x'_i / d P
};

/// s' = -I_chem(I) / Q, v_k' = (I - v_k / R_k) / C_k with I = I(s, v, P): chain rule through
/// battery_current_partials (dI_chem/dI = 1 on discharge, eta_c on charge).
BatteryRatesJacobian battery_rates_jacobian(const BatteryModel& m, const BatteryState& x,
                                            double bus_power_W);

}  // namespace ddmr
