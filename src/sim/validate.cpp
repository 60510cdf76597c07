// The cross-key rules of a scenario (validate.hpp).
#include "ddmr/sim/validate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <variant>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/sim/keys.hpp"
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

/// A path follower (follower.hpp): a plan, and each gain in its domain (a scenario built in code
/// is checked here; a file's keys by the loader, with their positions).
std::optional<ValidationIssue> check_follower(const Scenario& s) {
  const FollowerMotion* f = s.motion ? std::get_if<FollowerMotion>(&s.motion->profile) : nullptr;
  if (f == nullptr) return std::nullopt;
  if (!f->plan) {
    return ValidationIssue{ValidationRule::follower, "follower", "has no speed plan",
                           "a plan (plan_speed)", "none", ""};
  }
  auto positive = [](const char* key, double v) -> std::optional<ValidationIssue> {
    if (std::isfinite(v) && v > 0.0) return std::nullopt;
    return ValidationIssue{ValidationRule::follower, std::string("follower.") + key,
                           "out of its domain", "a finite value > 0", num_text(v), ""};
  };
  auto non_negative = [](const char* key, double v) -> std::optional<ValidationIssue> {
    if (std::isfinite(v) && v >= 0.0) return std::nullopt;
    return ValidationIssue{ValidationRule::follower, std::string("follower.") + key,
                           "out of its domain", "a finite value >= 0", num_text(v), ""};
  };
  const PurePursuitParams& pp = f->params.pure_pursuit;
  const RamseteParams& rs = f->params.ramsete;
  for (auto issue :
       {positive("lookahead_dist", pp.lookahead_dist),
        positive("min_lookahead_dist", pp.min_lookahead_dist),
        positive("max_lookahead_dist", pp.max_lookahead_dist),
        positive("lookahead_time", pp.lookahead_time),
        positive("rotate_to_heading_angular_vel", pp.rotate_to_heading_angular_vel),
        positive("rotate_to_heading_min_angle", pp.rotate_to_heading_min_angle),
        non_negative("regulated_linear_scaling_min_radius", pp.regulated_linear_scaling_min_radius),
        non_negative("regulated_linear_scaling_min_speed", pp.regulated_linear_scaling_min_speed),
        non_negative("approach_velocity_scaling_dist", pp.approach_velocity_scaling_dist),
        non_negative("min_approach_linear_velocity", pp.min_approach_linear_velocity),
        non_negative("turn_heading_gain", pp.turn_heading_gain),
        positive("progress_time_constant", pp.progress_time_constant), positive("b", rs.b),
        positive("zeta", rs.zeta),
        non_negative("controller_frequency", f->params.controller_frequency)}) {
    if (issue) return issue;
  }
  if (!(f->params.controller_frequency <= FollowerParams::kMaxControllerFrequency)) {
    return ValidationIssue{ValidationRule::follower, "follower.controller_frequency",
                           "too high: every sample is a segment of the run",
                           "<= " + num_text(FollowerParams::kMaxControllerFrequency) + " Hz",
                           num_text(f->params.controller_frequency), ""};
  }
  if (pp.max_lookahead_dist < pp.min_lookahead_dist) {
    return ValidationIssue{ValidationRule::follower, "follower.max_lookahead_dist",
                           "below follower.min_lookahead_dist",
                           ">= " + num_text(pp.min_lookahead_dist), num_text(pp.max_lookahead_dist),
                           ""};
  }
  return std::nullopt;
}

std::optional<ValidationIssue> check_battery(const Scenario& s) {
  return s.battery ? validate_battery(*s.battery) : std::nullopt;
}

/// A battery value outside its domain (the words of the loader's check_domain).
std::optional<ValidationIssue> battery_domain(const std::string& key, double v, KeyDomain d) {
  if (in_domain(v, d)) return std::nullopt;
  auto issue = [&](std::string problem, std::string expected) {
    return ValidationIssue{ValidationRule::battery, key, std::move(problem), std::move(expected),
                           num_text(v), ""};
  };
  if (!std::isfinite(v)) return issue("must be finite", "a finite number");
  switch (d) {
    case KeyDomain::positive: return issue("must be > 0", "> 0");
    case KeyDomain::nonnegative: return issue("must be >= 0", ">= 0");
    case KeyDomain::unit_interval: return issue("must be in [0, 1]", "0 <= value <= 1");
    case KeyDomain::efficiency: return issue("must be in (0, 1]", "0 < value <= 1");
    case KeyDomain::count:
      return issue("must be an integer in [1, 10000]", "an integer in [1, 10000]");
    default: return issue("out of its domain", "a value in its domain");
  }
}

const char* const kOcvForms =
    "either battery.ocv (a table) or battery.ocv_full with battery.ocv_empty (linear)";

/// The OCV: exactly one form, and the table's or the line's own rules.
std::optional<ValidationIssue> check_ocv(const BatteryParams& b) {
  const auto issue = [](std::string key, std::string problem, std::string expected,
                        std::string got, std::string hint = "") {
    return ValidationIssue{ValidationRule::battery, std::move(key), std::move(problem),
                           std::move(expected), std::move(got), std::move(hint)};
  };
  const bool linear = b.ocv_full || b.ocv_empty;
  if (!b.ocv.empty() && linear)
    return issue("battery.ocv", "given together with a linear OCV", kOcvForms,
                 b.ocv_full ? "both battery.ocv and battery.ocv_full"
                            : "both battery.ocv and battery.ocv_empty");
  if (b.ocv.empty() && !linear)
    return issue("battery.ocv", "missing: the battery has no open-circuit voltage", kOcvForms,
                 "neither", "a linear OCV is ocv_full = 12.7, ocv_empty = 11.5 (V per cell)");
  if (linear) {
    if (!b.ocv_full)
      return issue("battery.ocv_full", "missing: a linear OCV needs both ends",
                   "battery.ocv_full with battery.ocv_empty", "only battery.ocv_empty");
    if (!b.ocv_empty)
      return issue("battery.ocv_empty", "missing: a linear OCV needs both ends",
                   "battery.ocv_empty with battery.ocv_full", "only battery.ocv_full");
    if (auto i = battery_domain("battery.ocv_empty", *b.ocv_empty, KeyDomain::positive)) return i;
    if (auto i = battery_domain("battery.ocv_full", *b.ocv_full, KeyDomain::positive)) return i;
    if (!(*b.ocv_full >= *b.ocv_empty))
      return issue("battery.ocv_full", "below battery.ocv_empty",
                   ">= battery.ocv_empty = " + num_text(*b.ocv_empty) + " V",
                   num_text(*b.ocv_full));
    return std::nullopt;
  }
  if (b.ocv.size() < 2)
    return issue("battery.ocv", "needs at least two points (soc = 0 and soc = 1)",
                 "a table covering soc from 0 to 1", fmt::format("{} point", b.ocv.size()));
  for (std::size_t i = 0; i < b.ocv.size(); ++i) {
    const std::string at = fmt::format("battery.ocv[{}]", i);
    const OcvPoint& q = b.ocv[i];
    if (auto e = battery_domain(at + ".soc", q.soc, KeyDomain::unit_interval)) return e;
    if (auto e = battery_domain(at + ".voltage", q.voltage, KeyDomain::positive)) return e;
    if (i == 0 && q.soc != 0.0)
      return issue(at + ".soc", "the table must start at soc = 0", "0 (the table covers [0, 1])",
                   num_text(q.soc));
    if (i > 0 && !(q.soc > b.ocv[i - 1].soc))
      return issue(at + ".soc", "soc not increasing",
                   "a soc > " + num_text(b.ocv[i - 1].soc) + " (soc strictly increasing)",
                   num_text(q.soc));
    if (i > 0 && !(q.voltage >= b.ocv[i - 1].voltage))
      return issue(at + ".voltage", "voltage decreasing",
                   "a voltage >= " + num_text(b.ocv[i - 1].voltage) +
                       " (OCV non-decreasing in soc)",
                   num_text(q.voltage));
  }
  if (b.ocv.back().soc != 1.0)
    return issue(fmt::format("battery.ocv[{}].soc", b.ocv.size() - 1),
                 "the table must end at soc = 1", "1 (the table covers [0, 1])",
                 num_text(b.ocv.back().soc));
  return std::nullopt;
}

}  // namespace

std::optional<ValidationIssue> validate_battery(const BatteryParams& b) {
  using D = KeyDomain;
  for (const auto& [key, v, d] :
       {std::tuple{"battery.capacity", b.capacity_Ah, D::positive},
        std::tuple{"battery.initial_soc", b.initial_soc, D::unit_interval},
        std::tuple{"battery.resistance", b.resistance, D::nonnegative},
        std::tuple{"battery.cutoff_voltage", b.cutoff_voltage, D::nonnegative},
        std::tuple{"battery.cells_series", static_cast<double>(b.cells_series), D::count},
        std::tuple{"battery.cells_parallel", static_cast<double>(b.cells_parallel), D::count},
        std::tuple{"battery.charge_efficiency", b.charge_efficiency, D::efficiency}}) {
    if (auto issue = battery_domain(key, v, d)) return issue;
  }
  if (b.max_charge_current) {
    if (auto i = battery_domain("battery.max_charge_current", *b.max_charge_current, D::positive))
      return i;
  }
  if (auto issue = check_ocv(b)) return issue;
  if (b.rc.size() > kMaxRcPairs)
    return ValidationIssue{ValidationRule::battery,
                           fmt::format("battery.rc[{}]", kMaxRcPairs),
                           "too many RC pairs",
                           fmt::format("at most {} RC pairs", kMaxRcPairs),
                           fmt::format("{} pairs", b.rc.size()),
                           "three pairs fit time constants from seconds to hours"};
  for (std::size_t k = 0; k < b.rc.size(); ++k) {
    const std::string at = fmt::format("battery.rc[{}]", k);
    if (auto i = battery_domain(at + ".resistance", b.rc[k].resistance, D::positive)) return i;
    if (auto i = battery_domain(at + ".capacitance", b.rc[k].capacitance, D::positive)) return i;
  }
  // the cutoff (per cell) below the OCV per cell at s0
  const BatteryModel m = make_battery_model(b);
  const double v0 = ocv(m, b.initial_soc) / b.cells_series;
  if (b.cutoff_voltage > 0.0 && !(b.cutoff_voltage < v0))
    return ValidationIssue{
        ValidationRule::battery,
        "battery.cutoff_voltage",
        "at or above the open-circuit voltage at the initial state of charge",
        fmt::format("< {} V, the OCV per cell at initial_soc = {}", num_text(v0),
                    num_text(b.initial_soc)),
        num_text(b.cutoff_voltage),
        "the battery would be cut off before it supplies anything: lower "
        "battery.cutoff_voltage or raise battery.initial_soc"};
  return std::nullopt;
}

std::optional<ValidationIssue> validate_scenario(const Scenario& s) {
  for (auto* rule : {check_side_mass, check_rows, check_time_constant, check_dopri5_budget,
                     check_periods, check_inertia, check_static_friction, check_battery,
                     check_follower}) {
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
