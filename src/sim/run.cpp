// (drive state at rows, integrals at the end) => (rows, peaks, final state, energy summary, failure)
#include "ddmr/sim/run.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>


namespace ddmr {
namespace {

/// Above this a current is no motor's (a kilovolt on the P3-DX draws ~1.4 kA).
constexpr double kPlausibleCurrent_A = 1e6;

}  // namespace

const SampleColumn* find_sample_column(std::string_view name) {
  for (const SampleColumn& c : kSampleColumns) {
    if (c.name == name) return &c;
  }
  for (const SampleColumn& c : kBatteryColumns) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

bool row_finite(const Sample& s) {
  for (const SampleColumn& c : kSampleColumns) {
    if (!std::isfinite(s.*c.field)) return false;
  }
  for (const SampleColumn& c : kBatteryColumns) {
    if (!std::isfinite(s.*c.field)) return false;
  }
  return true;
}

Sample make_sample(const DriveModel& c, double t, double x, double y, double heading,
                   double speed, double wR, double wL, double VR, double VL, double iR, double iL,
                   double PR, double PL, double energy) {
  Sample s;
  s.time_s = t;
  s.x_m = x;
  s.y_m = y;
  s.heading_rad = heading;
  s.speed_mps = speed;
  s.yaw_rate_radps = body_yaw_rate(c, wR, wL);
  s.wheel_speed_right_radps = wR;
  s.wheel_speed_left_radps = wL;
  s.voltage_right_V = VR;
  s.voltage_left_V = VL;
  s.current_right_A = iR;
  s.current_left_A = iL;
  s.power_right_W = PR;
  s.power_left_W = PL;
  // P = P_R + P_L
  s.power_W = PR + PL;
  s.energy_J = energy;
  return s;
}

void RunAccumulator::summarise(const Sample& last, const SourceIntegrals& src,
                               const std::array<double, kDissipatedTermCount>& dissipated,
                               double regen_efficiency, SimulationResult& r) const {
  FinalState& f = r.final;
  f.time_s = last.time_s;
  f.x_m = last.x_m;
  f.y_m = last.y_m;
  f.heading_rad = last.heading_rad;
  f.speed_mps = last.speed_mps;
  f.yaw_rate_radps = last.yaw_rate_radps;
  f.wheel_speed_right_radps = last.wheel_speed_right_radps;
  f.wheel_speed_left_radps = last.wheel_speed_left_radps;
  f.current_right_A = last.current_right_A;
  f.current_left_A = last.current_left_A;

  EnergySummary& e = r.energy;
  e.right_J = src.right_J;
  e.left_J = src.left_J;
  e.net_J = e.right_J + e.left_J;
  e.drawn_J = src.drawn_J;
  e.returned_J = src.returned_J;
  e.drawn_right_J = src.drawn_right_J;
  e.drawn_left_J = src.drawn_left_J;
  e.returned_right_J = src.returned_right_J;
  e.returned_left_J = src.returned_left_J;
  // each ledger term: a dissipated term's integral, a stored term's value at the end (0 at t = 0:
  // the robot starts at rest with no current)
  for (std::size_t k = 0; k < kDissipatedTermCount; ++k) e.*kDissipatedTerms[k].field = dissipated[k];
  for (const PowerTerm& t : kPowerTerms) {
    if (t.kind != TermKind::stored) continue;
    // at the last row, measured from the first (the potential's reference is the start pose)
    e.*t.field = t.stored(c_, StoredInstant{f.wheel_speed_right_radps, f.wheel_speed_left_radps,
                                            f.current_right_A, f.current_left_A, f.x_m, f.y_m,
                                            f.heading_rad, start_.x_m, start_.y_m,
                                            start_.heading_rad});
    // the value at the first row (kinetic: 0, the robot starts at rest; potential: 0 by its
    // reference)
    if (t.initial_field != nullptr) {
      e.*t.initial_field = t.stored(
          c_, StoredInstant{start_.wheel_speed_right_radps, start_.wheel_speed_left_radps,
                            start_.current_right_A, start_.current_left_A, start_.x_m, start_.y_m,
                            start_.heading_rad, start_.x_m, start_.y_m, start_.heading_rad});
    }
  }
  // the bus: the motors' driver, the electronics and the brake resistor
  e.bus_J = e.net_J + e.electronics_J + e.brake_loss_J;
  // E_source = E_drawn - eta_regen E_returned
  // without regeneration (driver.regeneration = false) nothing returns to the supply: eta = 0
  e.source_J = e.drawn_J - (c_.regeneration ? regen_efficiency : 0.0) * e.returned_J;
  e.balance_residual_J = balance_residual(e);
}

bool RunAccumulator::check_balance(const BalanceBound& bound, SimulationResult& r) const {
  const EnergySummary& e = r.energy;
  const double limit = bound.relative * e.drawn_J + bound.absolute_J;
  if (std::abs(e.balance_residual_J) <= limit) return true;
  // the term with the largest change over the run: where to look first
  const PowerTerm* largest = nullptr;
  double largest_J = -1.0;
  for (const PowerTerm& t : kPowerTerms) {
    if (t.balance_sign == 0) continue;  // bus-side terms are outside the residual
    const double change =
        e.*t.field - (t.initial_field != nullptr ? e.*t.initial_field : 0.0);
    if (std::abs(change) > largest_J) {
      largest_J = std::abs(change);
      largest = &t;
    }
  }
  fail(IntegrationStatus::energy_balance_violated, r.final.time_s,
       fmt::format(": residual {:.3g} J exceeds the bound {:.3g} J at the end of the closed form's "
                   "run (its largest ledger term: {}, {:.6g} J)",
                   e.balance_residual_J, limit, largest->id, largest_J),
       r);
  // a closed form has no tolerance to tighten: its sums are exact but for rounding
  r.failure_hint =
      "the closed form's sums lost precision (a run that long or that stiff is beyond its rounding "
      "floor); set simulation.method = \"dopri5\" or \"rosenbrock4\" to run the ODE path";
  return false;
}

void RunAccumulator::fail(IntegrationStatus status, double t, const std::string& detail,
                          SimulationResult& r) const {
  r.status = status;
  r.failure_time_s = t;
  r.failure_cause = fmt::format("{} at t = {:.9g} s", integration_status_name(status), t);
  r.failure_cause += detail;
  r.failure_hint = failure_hint(status, c_, peaks_.current_A);
}

BalanceBound balance_bound(const SimulationSettings& settings) {
  const double relative = settings.balance_relative > 0.0
                             ? settings.balance_relative
                             : std::max(kBalanceRelativeFloor, settings.rtol);
  return BalanceBound{relative, 100.0 * settings.atol};
}

std::string failure_hint(IntegrationStatus status, const DriveModel& c, double peak_current_A) {
  switch (status) {
    case IntegrationStatus::non_finite_output:
      return "a voltage, current or power exceeds the range of a double (about 1.8e308): check "
             "the magnitudes of the input signals";
    case IntegrationStatus::energy_balance_violated:
      return "the integration is not accurate enough for this run: tighten simulation.rtol and "
             "simulation.atol" +
             std::string(c.L > 0.0 ? ", or use simulation.method = \"rosenbrock4\"" : "") +
             "; if that does not help, rounding dominates: the parameters make the dynamics "
             "ill-conditioned (e.g. a centre-of-mass offset far larger than the track)";
    case IntegrationStatus::interrupted:
      return "the run was stopped before its end; nothing was written, and earlier outputs are "
             "unchanged";
    case IntegrationStatus::step_underflow:
    case IntegrationStatus::step_budget_exceeded:
      if (c.L > 0.0) {
        return fmt::format(
            "inductance {} H makes the electrical time constant L/R = {:.3g} s; use "
            "simulation.method = \"rosenbrock4\", or motor.inductance = 0 to neglect it",
            c.L, c.L / c.R);
      }
      if (peak_current_A > kPlausibleCurrent_A) {
        return fmt::format(
            "the current reached {:.3g} A, so the state grows faster than any step can follow: "
            "typically an input voltage or a parameter far out of range",
            peak_current_A);
      }
      return "the tolerances may be too tight for the run's length; loosen simulation.rtol or "
             "simulation.atol";
    case IntegrationStatus::non_finite_state:
      return "typically an indication that a parameter makes the system unstable (a negative or "
             "near-zero inertia or mass, or extreme voltages)";
    case IntegrationStatus::invalid_input:
      return "the scenario was refused before it ran; its cause names the key to change";
    case IntegrationStatus::ok:
      break;
  }
  return {};
}

IntegratorMethod resolve_method(IntegratorMethod requested, const RobotParams& robot,
                                double duration) {
  if (requested != IntegratorMethod::automatic) return requested;
  const double L = robot.motor.inductance, R = robot.motor.resistance;
  if (!(L > 0.0)) return IntegratorMethod::dopri5;
  // dopri5's step is held at its stability limit, about 3.3 L/R, whatever the tolerance; past
  // ~5,000 such steps rosenbrock4 (~400 steps, each ~20x dearer) is faster (docs/integrators.md).
  const double explicit_steps = duration * R / (3.3 * L);
  return explicit_steps > kStiffStepThreshold ? IntegratorMethod::rosenbrock4
                                              : IntegratorMethod::dopri5;
}

void segment_bounds(const Scenario& scenario, std::vector<double>& bounds,
                    std::vector<double>& bps) {
  const double t_end = scenario.simulation.duration;
  bps.clear();
  if (scenario.motion) {
    append_motion_breakpoints(scenario.motion->profile, t_end, bps);
    // a sampled follower's command changes at its samples (follower.hpp)
    if (const auto* f = std::get_if<FollowerMotion>(&scenario.motion->profile))
      append_follower_samples(f->params, std::min(t_end, f->plan->duration()), bps);
  } else {
    append_breakpoints(scenario.input_right, t_end, bps);
    append_breakpoints(scenario.input_left, t_end, bps);
  }
  std::sort(bps.begin(), bps.end());
  // Corners closer than this are one corner: a sliver interval would only cost steps.
  const double merge = 1e-12 * std::max(1.0, t_end);
  bounds.clear();
  bounds.push_back(0.0);
  for (double t : bps) {
    if (t - bounds.back() > merge && t_end - t > merge) bounds.push_back(t);
  }
  bounds.push_back(t_end);
}

std::vector<double> segment_bounds(const Scenario& scenario) {
  std::vector<double> bounds, scratch;
  segment_bounds(scenario, bounds, scratch);
  return bounds;
}

}  // namespace ddmr
