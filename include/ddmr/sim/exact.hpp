// Exact (closed-form) solution of the linear cases of the drive model (docs/exact.md).
//
// When the Coriolis coefficient k vanishes (planar dynamics with m_c d + m_p d_p = 0) or the
// dynamics are per wheel, the wheel equations are linear with constant coefficients, and every
// input is affine between breakpoints. They then decouple into two scalar "modes":
//
//   planar, k = 0:  sum mode w_s = w_R + w_L with inertia M11 + M12 + J_d, input V_R + V_L;
//                   difference mode w_d = w_R - w_L with inertia M11 - M12 + J_d, input V_R - V_L
//   per wheel:      each wheel its own mode, inertia J_d + m_s r^2, input V_j
//
// and each mode obeys the motor equations for one inertia J:
//
//   J w' = K_t' i - B_m' w,     L i' = V - R i - K_e' w      (L = 0: i = (V - K_e' w) / R)
//
// On each interval between breakpoints, with V = v0 + v1 tau, the state is an affine particular
// solution plus e^{A tau} z0. Energies are closed-form antiderivatives in terms of that state,
// the sign changes and extremes of the powers, currents and speed are located on each interval,
// and the position is a Gauss-Kronrod quadrature of v cos(phi), v sin(phi) (closed form when the
// heading is constant on the interval).
#pragma once

#include <optional>
#include <string>

#include "ddmr/sim/drive_terms.hpp"
#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/run.hpp"

namespace ddmr {

/// Why the closed form cannot solve the scenario, before any run: the active terms it does not
/// take (sim/drive_terms.hpp: for voltage inputs a Stribeck curve, the Coriolis term, a battery;
/// under speed control every term that is not affine, and the inductance), or the first condition
/// of its own domain that the scenario breaks (a velocity table, a continuous follower, the
/// current limit without viscous friction, constants outside the closed form's domain, ...).
/// Empty if nothing declines it. (Some power-train modes are only seen during a run:
/// simulate_exact then declines as it happens, docs/exact.md.)
SolverDecline exact_decline(const Scenario& scenario, const DriveModel& model);
/// exact_decline's reason, or "" if the closed form takes the scenario.
std::string exact_not_applicable_reason(const Scenario& scenario);
/// The same with the scenario's drive model already built (make_drive_model(scenario.robot)).
std::string exact_not_applicable_reason(const Scenario& scenario, const DriveModel& model);

/// True if no static reason declines the scenario: voltage inputs (no [motion]) and wheel dynamics
/// linear between the power train's events (per_wheel, or planar with Coriolis coefficient k
/// exactly 0), with positive inertias.
bool exact_applicable(const Scenario& scenario);

/// The run summary (and, with a sink, the output rows) of the scenario from the closed-form
/// solution, or nullopt when exact_applicable(scenario) is false or the power train enters a mode
/// the closed form does not cover (a stuck wheel or a held current beside a free one, or two gear
/// directions, on the planar body; a slope with a turning motion; chattering): then no row has
/// reached the sink. Same fields and row times as simulate(); peaks are the true maxima over the
/// run (docs/exact.md); solver.stats.steps holds the number of input intervals,
/// solver.stats.events the power train's events, and rhs_evaluations is 0. A scenario that breaks a cross-key
/// rule (validate_scenario) gets a result with status invalid_input and the rule's message.
/// With options.output_clock false, samples are taken at t = 0 and at the end only (as simulate).
std::optional<SimulationResult> simulate_exact(const Scenario& scenario, SampleSink* sink = nullptr,
                                               const RunOptions& options = {});
/// The same with the scenario's drive model already built (simulate builds it once per run). With
/// `why`, a decline (nullopt) says which terms or conditions declined the run.
std::optional<SimulationResult> simulate_exact(const Scenario& scenario, const DriveModel& model,
                                               SampleSink* sink, const RunOptions& options,
                                               SolverDecline* why = nullptr);

}  // namespace ddmr
