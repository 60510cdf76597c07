// Minimum-energy motion (docs/models.md, "Minimum-energy motion"): the wheel-speed profile that
// moves the robot along a straight line, a rotation in place or an arc, from rest to rest in a
// given (or chosen) duration, at the least energy.
//
// (scenario's [motion] move, [optimize]) => (optimal path-rate profile, its energies, the
//                                            shortest feasible duration)
//
// The path is fixed by the move, so both wheel speeds are proportional to one path rate
// v = ds/dt (m/s along a line or an arc, rad/s for a rotation): w_j = g_j v. With L = 0 the model
// is flat in v: every current, voltage and power is an explicit function of (v, v'):
//
//   i_j = alpha_j v' + kappa_j v^2 + mu_j v + f_j      (motor law + body law, slip friction f_j)
//   V_j = R i_j + K_e' g_j v,   P = V_R i_R + V_L i_L
//
// Linear case (no friction, k = 0 or a straight line, no active limit, objective `net`):
//   E = int (A2 v'^2 + C2 v^2) dt,  A2 = R sum alpha_j^2,  C2 = sum (R mu_j^2 + K_e' g_j mu_j)
//   v(t) = A (1 - cosh(lambda (t - T/2)) / cosh(lambda T/2)),  lambda = sqrt(C2 / A2),
//   A = S / (T - (2/lambda) tanh(lambda T/2)),  E* = C2 A S.
// Otherwise: direct collocation on cubic Hermite elements (v, v' at the nodes) with Ipopt.
//
// A library function, so that a later mission leg can call it on one move.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One move from rest to rest along a fixed path, in a path coordinate s.
struct Move {
  PathKind path = PathKind::straight;
  double target = 0.0;    ///< distance (m) or angle (rad); the sign gives the direction
  double radius = 0.0;    ///< arc radius, m (arc only; > 0 turns left)
  double duration = 0.0;  ///< s; (0, inf)
  double heading = 0.0;   ///< heading at the start, rad (orients a slope)
};

/// Why the optimizer cannot take this drive on this move, as (key, reason), or an empty key if
/// it can (docs/models.md, "Refused").
std::pair<std::string, std::string> optimizer_obstacle(const DriveModel& c, const Move& move);

/// The move's path reduced to one degree of freedom: w_j = g_j v and the flat model's
/// coefficients (SI; v in m/s or rad/s). Built by make_path_model.
struct PathModel {
  double S = 0.0;               ///< |target|, m or rad
  double g[2] = {0.0, 0.0};     ///< wheel speed per unit path rate, right and left, rad per m (or rad/rad)
  double alpha[2] = {0.0, 0.0}; ///< current per unit path acceleration, A s^2 / m
  double kappa[2] = {0.0, 0.0}; ///< Coriolis current per v^2, A s^2 / m^2
  double mu[2] = {0.0, 0.0};    ///< viscous current per unit path rate, A s / m
  double load[2] = {0.0, 0.0};  ///< wheel-side load while moving (rolling, gravity), as current, A
  double coulomb[2] = {0.0, 0.0};  ///< motor-side Coulomb friction current while moving, A
  double sigma[2] = {0.0, 0.0};    ///< direction of each wheel along the path, sign g_j
  double eta_f = 1.0, eta_b = 1.0; ///< gear efficiencies: the motor drives, the wheel drives
  double R = 0.0;               ///< motor circuit resistance R_m + R_d, ohm
  double Ke = 0.0;              ///< referred back-EMF constant, V s / rad
  bool has_gear_loss() const { return eta_f < 1.0 || eta_b < 1.0; }
};

/// The gear's input for an output y (in current units) of wheel j: y / eta_f where the motor
/// drives (sigma y >= 0), eta_b y where the wheel drives (docs/models.md, "The power train in
/// the optimizer").
double gear_input(const PathModel& m, int j, double y);

/// Its inverse: the output y whose input is z.
double gear_output_for(const PathModel& m, int j, double z);

/// The pack as the optimizer takes it over one move (docs/models.md, "A battery in the
/// optimizer"): quasi-static at its open-circuit voltage.
struct PackModel {
  double E = 0.0;            ///< OCV at the initial state of charge, V
  double R_energy = 0.0;     ///< R0 + sum R_k phi(T / tau_k), ohm
  double R_voltage = 0.0;    ///< R0 + sum R_k, ohm (the terminal voltage bound)
  double electronics_W = 0.0;
  double cutoff_V = 0.0;     ///< the pack's cutoff voltage: the terminal voltage's lower limit, V
  double eta_c = 1.0;        ///< coulombic efficiency on charge
  bool regeneration = true;  ///< braking power returns to the bus
  /// The pack current at bus power P, A; NaN beyond the maximum power E^2 / (4 R).
  double current(double bus_W, double R) const;
  /// The chemical power at motor power P (the bus adds the electronics), W.
  double chemical_power(double motor_W) const;
  /// The lowest terminal voltage the driver may use at motor power P, V.
  double terminal_voltage(double motor_W) const;
  /// The bus power at motor power P, W: P + P_e (without regeneration, its positive part).
  double bus_power(double motor_W) const;
};

/// The pack model of a battery for a move of duration T (s).
PackModel make_pack_model(const BatteryModel& b, double T, double electronics_W, bool regeneration);

/// The path model of the move on that drive (the sign of the target folded into g).
PathModel make_path_model(const DriveModel& c, const Move& move);

/// Currents (A), voltages (V) and motor powers (W) of both wheels at path rate v and
/// acceleration a (the flat model, L = 0).
struct PathInstant {
  double i[2] = {0.0, 0.0};
  double V[2] = {0.0, 0.0};
  double P = 0.0;  ///< P_R + P_L, W
};

/// The flat model at (v, a).
PathInstant path_instant(const PathModel& m, double v, double a);

/// The energies of a profile on the motors' bus (electronics excluded), J.
struct MoveEnergy {
  double net_J = 0.0;       ///< int P dt
  double drawn_J = 0.0;     ///< int max(P, 0) dt
  double returned_J = 0.0;  ///< int max(-P, 0) dt
  double peak_current_A = 0.0;
  double peak_voltage_V = 0.0;
  double chemical_J = 0.0;  ///< the pack's chemical energy (with a pack model), J
  /// with a pack: min over the profile of V_t - max |V_j| and of V_t - the cutoff, V
  double min_headroom_V = 0.0;
};

/// The objective minimised: drawn - eta returned, J, with eta = 1 (net), 0 (drawn) or the
/// supply's regen_efficiency (source).
double objective_value(const MoveEnergy& e, double eta);

/// The closed form of the linear case (see the header comment).
struct ClosedFormMove {
  double lambda = 0.0;  ///< 1/s
  double A = 0.0;       ///< the plateau the rate tends to, m/s (rad/s)
  double A2 = 0.0, C2 = 0.0;  ///< the energy functional's coefficients
  double T = 0.0, S = 0.0;
  double energy_J = 0.0;  ///< E* = C2 A S (12 A2 S^2 / T^3 when lambda = 0)
  /// Path rate v(t), m/s or rad/s (0 outside [0, T]).
  double rate(double t) const;
  /// Path acceleration v'(t).
  double accel(double t) const;
};

/// The closed-form minimum of int (A2 v'^2 + C2 v^2) dt with int v = S, v(0) = v(T) = 0.
ClosedFormMove closed_form_move(const PathModel& m, double T);

/// The extremes of Q(t) = c1 v'(t) + c2 v(t) over [0, T] on the closed form: the ends and the
/// one interior stationary point (c1 lambda cosh + c2 sinh = 0), exactly; returns max |Q|.
double closed_form_peak(const ClosedFormMove& f, double c1, double c2);

/// The energies of the closed-form profile: net exact (C2 A S), drawn by locating the sign
/// changes of P and Gauss quadrature of high order between them; peaks exact.
MoveEnergy closed_form_energy(const PathModel& m, const ClosedFormMove& f);

/// Why the closed form does not apply to this drive and move, or empty if it does (limits are
/// checked on its profile separately).
std::string closed_form_obstacle(const DriveModel& c, const PathModel& m);

/// How `optimize_move` was asked to work.
struct MinEnergyOptions {
  double eta = 1.0;             ///< share of returned energy credited: 1 net, 0 drawn
  bool free_duration = false;   ///< also choose the duration (minimise E + P_e T)
  double electronics_W = 0.0;   ///< P_e, counted with the duration when it is free
  double voltage_limit = 0.0;   ///< |V_j| <= this (the supply), V; 0: none
  double current_limit = 0.0;   ///< |i_j| <= this, A; 0: none
  double max_speed = 0.0;       ///< |v| <= this, m/s or rad/s; 0: none
  double max_accel = 0.0;       ///< |v'| <= this, m/s^2 or rad/s^2; 0: none
  /// A battery: the pack model is built per duration (make_pack_model); its terminal voltage is
  /// then the voltage limit (voltage_limit is ignored). `chemical`: the objective is the pack's
  /// chemical energy (`source`), else eta's bus energy of the motors.
  std::optional<BatteryModel> battery;
  bool chemical = false;
  bool regeneration = true;     ///< driver.regeneration (with a battery)
  int intervals = 0;            ///< collocation elements; 0: chosen from the duration
  bool force_numerical = false; ///< solve numerically even where the closed form applies
  /// The gear kink's last smoothing width, relative to the move's largest wheel-side current
  /// (the continuation halves it from 0.1 down to this; docs/models.md)
  double gear_smoothing_last = 2.5e-5;
  double tolerance = 1e-10;     ///< Ipopt's tol
  /// Compute the shortest feasible duration even when an optimum shows the move feasible (a
  /// phase-plane integration of ~10 ms); false leaves shortest_duration_s at 0 then.
  bool shortest = true;
  /// Sample the profile on the uniform grid (t, v, a); false leaves them empty.
  bool sample_profile = true;
};

/// The pack model of the options for a duration T, or nullopt on an ideal supply.
std::optional<PackModel> pack_for(const MinEnergyOptions& o, double T);

/// The optimum of one move.
struct MinEnergyResult {
  bool ok = false;
  bool infeasible = false;        ///< the move cannot be made in the duration within the limits
  std::string method;             ///< "closed_form" or "collocation"
  std::string message;            ///< why it failed (empty when ok)
  double duration_s = 0.0;        ///< the (chosen) duration
  double shortest_duration_s = 0.0;  ///< the shortest feasible duration within the limits
  double objective_J = 0.0;       ///< the minimised energy (with P_e T when the duration is free)
  MoveEnergy energy;              ///< of the optimal profile (flat model)
  int intervals = 0;              ///< collocation elements used (0 for the closed form)
  int iterations = 0;             ///< Ipopt iterations (all solves)
  double gear_smoothing_A = 0.0;  ///< the gear kink's last smoothing width eps, A (0: none)
  double gear_smoothing_level = 0.0;  ///< the same relative to the move's largest current
  /// The profile on a uniform grid: time (s), path rate and acceleration.
  std::vector<double> t, v, a;
  PathModel path;
  std::optional<ClosedFormMove> closed_form;
  /// Nodal values of the Hermite solution (collocation): v and v' at t_k = k T / N.
  std::vector<double> node_v, node_a;
  /// Path rate at time t by the solution's own interpolant (closed form or Hermite cubic).
  double rate(double t) const;
  double accel(double t) const;
};

/// The minimum-energy profile of `move` on drive `c` (L = 0 assumed: see docs).
MinEnergyResult optimize_move(const DriveModel& c, const Move& move, const MinEnergyOptions& o);

/// Energies of any profile given as (v, v') functions on [0, T], by 4-point Gauss quadrature on
/// `pieces` equal intervals between consecutive corners `breaks` (net: exact for a piecewise cubic
/// profile on the linear model; drawn: converges as the intervals shrink).
MoveEnergy profile_energy(const PathModel& m, double T, const std::vector<double>& breaks,
                          int pieces, const std::function<double(double)>& rate,
                          const std::function<double(double)>& accel,
                          const PackModel* pack = nullptr);

/// The objective of a profile's energies: the chemical energy with a pack model and `chemical`,
/// else drawn - eta returned.
double move_objective(const MoveEnergy& e, const MinEnergyOptions& o);

/// The shortest duration in which the move can be made within the limits (phase plane, time
/// optimal), s; +inf if the limits never let the robot move.
double shortest_duration(const PathModel& m, const MinEnergyOptions& o);

/// The trapezoid of the same move with acceleration fraction f (0 < f <= 0.5): its energies.
MoveEnergy trapezoid_energy(const PathModel& m, double T, double f,
                            const PackModel* pack = nullptr);

}  // namespace ddmr
