// The cross-key rules of a scenario (validate.hpp).
#include "ddmr/sim/validate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <variant>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/numerics/integrator_types.hpp"

namespace ddmr {

namespace {

using text::in_quotes;
using text::num_text;

constexpr double kMaxRows = 1e8;     // output rows of one run
constexpr double kMaxPeriods = 1e6;  // periods of a repeating trapezoid (4 corners each)
// An inductance whose L/R is below a nanosecond changes nothing measurable (the mechanical time
// constant is ~0.1 s) and, when tiny enough, makes R/L overflow: 0 is the same model, exactly.
constexpr double kMinElectricalTimeConstant = 1e-9;

/// The smallest eigenvalue of the drive's inertia (M + J_d 1), from the one drive model.
double drive_inertia(const RobotParams& r) { return make_drive_model(r).min_inertia(); }

std::optional<ValidationIssue> check_side_mass(const Scenario& s) {
  if (!s.robot.side_mass || s.robot.dynamics == DynamicsModel::per_wheel) return std::nullopt;
  return ValidationIssue{
      ValidationRule::side_mass_needs_per_wheel,        "dynamics.side_mass",
      "only allowed with the per_wheel model",          "dynamics.model = \"per_wheel\"",
      in_quotes(dynamics_model_name(s.robot.dynamics)), ""};
}

std::optional<ValidationIssue> check_rows(const Scenario& s) {
  const double rows = s.simulation.duration / s.simulation.output_interval;
  if (rows <= kMaxRows) return std::nullopt;
  return ValidationIssue{ValidationRule::output_rows, "simulation.output_interval",
                         "too many output rows",      "duration / output_interval <= 1e8",
                         num_text(rows) + " rows",    ""};
}

std::optional<ValidationIssue> check_time_constant(const Scenario& s) {
  const double L = s.robot.motor.inductance, R = s.robot.motor.resistance;
  if (!(L > 0.0) || L / R >= kMinElectricalTimeConstant) return std::nullopt;
  return ValidationIssue{
      ValidationRule::electrical_time_constant,
      "motor.inductance",
      fmt::format("the electrical time constant L/R = {:.3g} s is below 1 ns", L / R),
      fmt::format("0, or L >= {:.3g} H (L/R >= 1e-9 s)", kMinElectricalTimeConstant * R),
      num_text(L),
      fmt::format(
          "inductance {} H makes the electrical time constant {:.3g} s; use 0 to neglect it",
          num_text(L), L / R)};
}

// dopri5 is held at its stability limit, about 3.3 L/R, whatever the tolerance.
std::optional<ValidationIssue> check_dopri5_budget(const Scenario& s) {
  const double L = s.robot.motor.inductance, R = s.robot.motor.resistance;
  if (s.simulation.method != IntegratorMethod::dopri5 || !(L > 0.0)) return std::nullopt;
  const double steps = s.simulation.duration * R / (3.3 * L);
  static_assert(IntegratorSettings{}.max_steps == 100000000, "the message says 1e8");
  if (!(steps > static_cast<double>(IntegratorSettings{}.max_steps))) return std::nullopt;
  return ValidationIssue{ValidationRule::dopri5_step_budget,
                         "simulation.method",
                         fmt::format("dopri5 would exceed the step budget: the electrical time "
                                     "constant L/R = {:.3g} s holds its step near 3.3 L/R",
                                     L / R),
                         "at most 1e8 steps",
                         fmt::format("about {:.2g} steps", steps),
                         "use \"rosenbrock4\" or \"auto\" for a stiff motor, or motor.inductance = "
                         "0 to neglect the inductance"};
}

// A repeating trapezoid has four corners a period; the integrator stops at each.
std::optional<ValidationIssue> check_periods(const Scenario& s) {
  for (const auto& [side, sig] :
       {std::pair{"input.right", &s.input_right}, std::pair{"input.left", &s.input_left}}) {
    const auto* t = std::get_if<TrapezoidSignal>(sig);
    if (t == nullptr) continue;
    const double periods = std::max(0.0, s.simulation.duration - t->start_time) / t->period;
    if (periods > kMaxPeriods && (t->nperiod < 0 || t->nperiod > kMaxPeriods)) {
      return ValidationIssue{ValidationRule::trapezoid_periods,
                             std::string(side) + ".period",
                             "too many periods in the run (each has four corners to step onto)",
                             "(duration - start_time) / period <= 1e6",
                             num_text(periods) + " periods",
                             ""};
    }
  }
  return std::nullopt;
}

std::optional<ValidationIssue> check_inertia(const Scenario& s) {
  const double inertia = drive_inertia(s.robot);
  if (inertia > 0.0) return std::nullopt;
  return ValidationIssue{ValidationRule::drive_inertia,
                         "robot",
                         "the drive has no inertia, so its acceleration is undefined",
                         "J_d + m r^2 / 2 > 0",
                         num_text(inertia) + " kg*m^2",
                         "give motor.rotor_inertia, wheel.mass or chassis.mass a value > 0"};
}

std::optional<ValidationIssue> check_static_friction(const Scenario& s) {
  const MotorParams& m = s.robot.motor;
  if (!m.static_friction || *m.static_friction >= m.coulomb_friction) return std::nullopt;
  return ValidationIssue{ValidationRule::static_below_coulomb,
                         "motor.static_friction",
                         "below the Coulomb friction (breakaway needs at least the sliding value)",
                         ">= motor.coulomb_friction = " + num_text(m.coulomb_friction) + " N*m",
                         num_text(*m.static_friction) + " N*m",
                         "omit motor.static_friction to break away at the Coulomb value"};
}

}  // namespace

std::optional<ValidationIssue> validate_scenario(const Scenario& s) {
  for (auto* rule : {check_side_mass, check_rows, check_time_constant, check_dopri5_budget,
                     check_periods, check_inertia, check_static_friction}) {
    if (auto issue = rule(s)) return issue;
  }
  return std::nullopt;
}

std::string validation_message(const ValidationIssue& i) {
  return format_input_error(SourcePos{}, i.key, i.problem, i.expected, i.got, i.hint);
}

SimulationResult invalid_input_result(const ValidationIssue& issue) {
  SimulationResult r;
  r.status = IntegrationStatus::invalid_input;
  r.failure_cause = validation_message(issue);
  return r;
}

}  // namespace ddmr
