// The rules that join several scenario keys, checked in one place: the loader (ddmr/scenario/),
// simulate, simulate_exact, batch and every sweep row (fast path included) call it, so the same
// scenario gets the same refusal everywhere.
//
// (scenario) => (the first broken rule, or nothing)
#pragma once

#include <optional>
#include <string>

#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// Which cross-key rule a scenario breaks (the loader uses it to point at the right key).
enum class ValidationRule {
  side_mass_needs_per_wheel,  ///< dynamics.side_mass given with a model other than per_wheel
  output_rows,                ///< duration / output_interval > 1e8 rows
  electrical_time_constant,   ///< 0 < L/R < 1 ns
  dopri5_step_budget,         ///< dopri5 on a stiff motor: duration R / (3.3 L) > 1e8 steps
  trapezoid_periods,          ///< a repeating trapezoid with > 1e6 periods in the run
  drive_inertia,              ///< the smallest eigenvalue of the drive's inertia is <= 0
  static_below_coulomb,       ///< motor.static_friction < motor.coulomb_friction
  battery,                    ///< a [battery] value or rule (validate_battery); key names it
  follower,                   ///< a path follower without a plan or with a gain out of its domain
};

/// A broken rule, in the parts of the bad-input message format (docs/errors.md).
struct ValidationIssue {
  ValidationRule rule;
  std::string key;       ///< the key the message names, e.g. "motor.inductance"
  std::string problem;   ///< e.g. "the electrical time constant L/R = 1.43e-12 s is below 1 ns"
  std::string expected;  ///< the constraint; may be empty
  std::string got;       ///< the offending value; may be empty
  std::string hint;      ///< may be empty
};

/// Checks every rule that joins several keys, in a fixed order; the first broken one, or nullopt.
/// The single-key domains (motor.resistance > 0, ...) are the loader's: a Scenario built in code
/// is expected to respect them.
std::optional<ValidationIssue> validate_scenario(const Scenario& s);

/// Checks a battery as a whole: every value's domain (finite included), exactly one OCV form
/// (a table covering [0, 1] with soc strictly increasing and voltage non-decreasing and > 0, or
/// ocv_full >= ocv_empty > 0), at most kMaxRcPairs RC pairs, and a cutoff below the OCV at the
/// initial state of charge. The key of the issue names the value, e.g. "battery.ocv[2].soc".
std::optional<ValidationIssue> validate_battery(const BatteryParams& b);

/// The issue as one message without a position: "key: problem; expected ..., got ... [hint: ...]".
std::string validation_message(const ValidationIssue& issue);

/// The result of a run refused for `issue`: status invalid_input, the message as failure_cause.
SimulationResult invalid_input_result(const ValidationIssue& issue);

}  // namespace ddmr
