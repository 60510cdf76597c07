#include "ddmr/sim/simulate.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "ddmr/sim/control.hpp"
#include "ddmr/sim/energy_models.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/numerics/integrator.hpp"
#include "ddmr/base/interrupt.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/sim/validate.hpp"
#include "drive_integrators.hpp"

namespace ddmr {
namespace {

bool all_finite(const Sample& s) {
  for (double v : {s.time_s, s.x_m, s.y_m, s.heading_rad, s.speed_mps, s.yaw_rate_radps,
                   s.wheel_speed_right_radps, s.wheel_speed_left_radps, s.voltage_right_V,
                   s.voltage_left_V, s.current_right_A, s.current_left_A, s.power_right_W,
                   s.power_left_W, s.power_W, s.energy_J}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

/// net - (copper + friction + mismatch + kinetic + magnetic) of a state, J (docs/models.md 5).
template <class System, std::size_t N>
double balance_residual(const System& sys, const std::array<double, N>& x) {
  const double net = x[slot::energy_right] + x[slot::energy_left];
  return net - (x[slot::copper_loss] + x[slot::friction_loss] + x[slot::conversion_mismatch] +
                sys.kinetic_energy(x) + sys.magnetic_energy(x));
}

/// Turns integrator states into output rows, tracks the run's extremes and guards the run: it
/// stops it on an interrupt, a non-finite output value or an energy balance out of its bound.
/// System is DriveSystem or ControlledDriveSystem; for the latter it also tracks the speed error.
template <class System, std::size_t N>
class RunObserver final : public internal::StateObserver<N> {
 public:
  RunObserver(const System& sys, SampleSink* sink, const BalanceBound& bound)
      : sys_(sys), sink_(sink), bound_(bound) {}

  void sample(double t, const std::array<double, N>& x) override {
    if (stop_ != IntegrationStatus::ok) return;
    const Sample s = make_sample(t, x);
    if (!all_finite(s)) {  // never hand a non-finite row to a sink
      stop(IntegrationStatus::non_finite_output, t);
      return;
    }
    ++samples_;
    track(s);
    if constexpr (std::is_same_v<System, ControlledDriveSystem>) {
      const WheelMotion ref = sys_.reference(t);
      for (double e : {ref.w_right - s.wheel_speed_right_radps, ref.w_left - s.wheel_speed_left_radps}) {
        max_error_ = std::max(max_error_, std::abs(e));
        sum_sq_error_ += e * e;
      }
    }
    if (sink_ == nullptr) return;
    if constexpr (std::is_same_v<System, DriveSystem>) {
      if (sink_->wants_motion()) {
        sink_->on_sample_with_motion(s, wheel_motion_of(sys_, x, t));
        return;
      }
    }
    sink_->on_sample(s);
  }

  void step(double t, const std::array<double, N>& x) override {
    if (stop_ != IntegrationStatus::ok) return;
    const Sample s = make_sample(t, x);
    if (!all_finite(s)) {  // the peaks (summary.json) come from the steps too
      stop(IntegrationStatus::non_finite_output, t);
      return;
    }
    track(s);
    if (interrupt_signal() != 0) {
      stop(IntegrationStatus::interrupted, t);
      return;
    }
    const double residual = balance_residual(sys_, x);
    const double bound = bound_.relative * x[slot::drawn_bus] + bound_.absolute_J;
    if (!(std::abs(residual) <= bound)) {
      residual_ = residual;
      residual_bound_ = bound;
      stop(IntegrationStatus::energy_balance_violated, t);
    }
  }

  IntegrationStatus stop_status() const override { return stop_; }
  double stop_time() const { return stop_time_; }
  double residual() const { return residual_; }
  double residual_bound() const { return residual_bound_; }

  const Peaks& peaks() const { return peaks_; }
  std::uint64_t samples() const { return samples_; }
  double max_error() const { return max_error_; }
  double rms_error() const {
    return samples_ > 0 ? std::sqrt(sum_sq_error_ / (2.0 * static_cast<double>(samples_))) : 0.0;
  }

  Sample make_sample(double t, const std::array<double, N>& x) const {
    Sample s;
    const Electrical e = sys_.electrical(x, t);
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    s.time_s = t;
    s.x_m = x[slot::x];
    s.y_m = x[slot::y];
    s.heading_rad = x[slot::heading];
    s.speed_mps = sys_.speed(wR, wL);
    s.yaw_rate_radps = sys_.yaw_rate(wR, wL);
    s.wheel_speed_right_radps = wR;
    s.wheel_speed_left_radps = wL;
    s.voltage_right_V = e.voltage_right;
    s.voltage_left_V = e.voltage_left;
    s.current_right_A = e.current_right;
    s.current_left_A = e.current_left;
    s.power_right_W = e.power_right();
    s.power_left_W = e.power_left();
    s.power_W = s.power_right_W + s.power_left_W;
    s.energy_J = x[slot::energy_right] + x[slot::energy_left];
    return s;
  }

 private:
  void track(const Sample& s) {
    peaks_.current_right_A = std::max(peaks_.current_right_A, std::abs(s.current_right_A));
    peaks_.current_left_A = std::max(peaks_.current_left_A, std::abs(s.current_left_A));
    peaks_.current_A = std::max(peaks_.current_right_A, peaks_.current_left_A);
    peaks_.power_W = std::max(peaks_.power_W, s.power_W);
    peaks_.regen_power_W = std::max(peaks_.regen_power_W, -s.power_W);
    peaks_.speed_mps = std::max(peaks_.speed_mps, std::abs(s.speed_mps));
  }

  void stop(IntegrationStatus why, double t) {
    stop_ = why;
    stop_time_ = t;
  }

  const System& sys_;
  SampleSink* sink_;
  BalanceBound bound_;
  IntegrationStatus stop_ = IntegrationStatus::ok;
  double stop_time_ = 0.0, residual_ = 0.0, residual_bound_ = 0.0;
  Peaks peaks_;
  std::uint64_t samples_ = 0;
  double max_error_ = 0.0, sum_sq_error_ = 0.0;
};

/// Above this a current is no motor's (a kilovolt on the P3-DX draws ~1.4 kA).
constexpr double kPlausibleCurrent_A = 1e6;


/// Fills the failure's time, cause and hint; the observer knows the exact time of its own stops.
template <class Observer>
void describe_failure(const IntegrationOutcome& out, const Observer& obs, const DriveConstants& c,
                      SimulationResult& r) {
  const bool by_observer = obs.stop_status() != IntegrationStatus::ok;
  r.failure_time_s = by_observer ? obs.stop_time() : out.time;
  r.failure_cause = fmt::format("{} at t = {:.9g} s", integration_status_name(out.status),
                                r.failure_time_s);
  if (out.status == IntegrationStatus::energy_balance_violated) {
    r.failure_cause += fmt::format(": residual {:.3g} J exceeds the bound {:.3g} J",
                                   obs.residual(), obs.residual_bound());
  }
  r.failure_hint = failure_hint(out.status, c, obs.peaks().current_A);
}

/// Fills the result's final state and energy summary from the end state.
template <class System, std::size_t N, class Observer>
void summarise(const System& sys, const std::array<double, N>& x, double t_end,
               const Observer& obs, double regen_efficiency, SimulationResult& r) {
  const Sample last = obs.make_sample(t_end, x);
  r.final.time_s = t_end;
  r.final.x_m = last.x_m;
  r.final.y_m = last.y_m;
  r.final.heading_rad = last.heading_rad;
  r.final.speed_mps = last.speed_mps;
  r.final.yaw_rate_radps = last.yaw_rate_radps;
  r.final.wheel_speed_right_radps = last.wheel_speed_right_radps;
  r.final.wheel_speed_left_radps = last.wheel_speed_left_radps;
  r.final.current_right_A = last.current_right_A;
  r.final.current_left_A = last.current_left_A;

  EnergySummary& e = r.energy;
  e.right_J = x[slot::energy_right];
  e.left_J = x[slot::energy_left];
  e.net_J = e.right_J + e.left_J;
  e.drawn_J = x[slot::drawn_bus];
  // int max(-P,0) = int max(P,0) - int P; a difference of rounding size when nothing returns
  // can come out just below 0, and an integral of a non-negative function cannot
  e.returned_J = std::max(0.0, e.drawn_J - e.net_J);
  e.drawn_right_J = x[slot::drawn_right];
  e.drawn_left_J = x[slot::drawn_left];
  e.returned_right_J = std::max(0.0, e.drawn_right_J - e.right_J);
  e.returned_left_J = std::max(0.0, e.drawn_left_J - e.left_J);
  e.copper_loss_J = x[slot::copper_loss];
  e.friction_loss_J = x[slot::friction_loss];
  e.conversion_mismatch_J = x[slot::conversion_mismatch];
  e.kinetic_initial_J = 0.0;
  e.kinetic_final_J = sys.kinetic_energy(x);
  e.magnetic_final_J = sys.magnetic_energy(x);
  e.source_J = e.drawn_J - regen_efficiency * e.returned_J;
  // E = E_copper + E_friction + E_mismatch + dE_kinetic + dE_magnetic
  e.balance_residual_J = e.net_J - (e.copper_loss_J + e.friction_loss_J + e.conversion_mismatch_J +
                                    e.kinetic_final_J - e.kinetic_initial_J + e.magnetic_final_J);
}

IntegratorSettings integrator_settings(const Scenario& scenario) {
  IntegratorSettings set;
  set.rtol = scenario.simulation.rtol;
  set.atol = scenario.simulation.atol;
  set.initial_step = std::min(1e-5, scenario.simulation.duration * 1e-3);
  return set;
}

/// Integrates the system from x over the scenario's segments with the method `auto` resolves to
/// (`rosenbrock` for the stiff one), and fills the result: solver work, peaks, and either the
/// failure or the energy summary. Shared by the open-loop and the speed-controlled runs.
template <class System, std::size_t N, class Observer, class Rosenbrock>
SimulationResult integrate_scenario(const Scenario& scenario, const RunOptions& options,
                                    const IntegratorSettings& set, const DriveConstants& c,
                                    System& sys, std::array<double, N>& x, Observer& obs,
                                    Rosenbrock&& rosenbrock) {
  // reused by the thread's next run (parameter sweeps make millions)
  thread_local std::vector<double> bounds, scratch;
  segment_bounds(scenario, bounds, scratch);
  SimulationResult r;
  r.solver.method =
      resolve_method(scenario.simulation.method, scenario.robot, scenario.simulation.duration);
  r.solver.rtol = set.rtol;
  r.solver.atol = set.atol;
  const double dt_out =
      options.output_clock ? scenario.simulation.output_interval : scenario.simulation.duration;
  const IntegrationOutcome out = r.solver.method == IntegratorMethod::rosenbrock4
                                     ? rosenbrock(sys, x, bounds, dt_out, set, obs)
                                     : integrate_dopri5(sys, x, bounds, dt_out, set, obs);
  r.solver.stats = out.stats;
  r.solver.samples = obs.samples();
  r.status = out.status;
  r.peak = obs.peaks();
  if (!r.ok()) {
    describe_failure(out, obs, c, r);
    return r;
  }
  summarise(sys, x, out.time, obs, scenario.supply.regen_efficiency, r);
  return r;
}

/// The speed-controlled full model along the scenario's velocity profile.
SimulationResult simulate_controlled(const Scenario& scenario, SampleSink* sink,
                                     const RunOptions& options) {
  const DriveConstants c = make_drive_constants(scenario.robot);
  SpeedControl ctl = default_speed_control(c, scenario.supply.voltage);
  if (scenario.control.kp) ctl.kp = *scenario.control.kp;
  if (scenario.control.ki) ctl.ki = *scenario.control.ki;
  const MotionProfile& profile = scenario.motion->profile;
  ControlledDriveSystem sys(c, profile, ctl);
  RunObserver<ControlledDriveSystem, kControlledStateSize> obs(sys, sink,
                                                               balance_bound(scenario.simulation));

  ControlledStateArray x{};
  x[slot::x] = x[cslot::ref_x] = scenario.initial.x;
  x[slot::y] = x[cslot::ref_y] = scenario.initial.y;
  x[slot::heading] = x[cslot::ref_heading] = scenario.initial.heading;

  const IntegratorSettings set = integrator_settings(scenario);
  SimulationResult r = integrate_scenario(
      scenario, options, set, c, sys, x, obs,
      [](auto&&... a) { return internal::integrate_controlled_rosenbrock4(a...); });
  if (!r.ok()) return r;
  TrackingReport tr;
  tr.max_wheel_speed_error_radps = obs.max_error();
  tr.rms_wheel_speed_error_radps = obs.rms_error();
  tr.final_position_error_m = std::hypot(x[slot::x] - x[cslot::ref_x], x[slot::y] - x[cslot::ref_y]);
  tr.final_heading_error_rad = x[slot::heading] - x[cslot::ref_heading];
  tr.peak_reference_wheel_speed_radps = peak_wheel_speed(profile, c.r, c.b);
  tr.saturated_time_s = x[cslot::saturated_time];
  tr.kp = ctl.kp;
  tr.ki = ctl.ki;
  tr.supply_voltage = ctl.supply_voltage;
  r.tracking = tr;
  return r;
}

}  // namespace

BalanceBound balance_bound(const SimulationSettings& settings) {
  const double relative = settings.balance_relative > 0.0
                             ? settings.balance_relative
                             : std::max(kBalanceRelativeFloor, settings.rtol);
  return BalanceBound{relative, 100.0 * settings.atol};
}

std::string failure_hint(IntegrationStatus status, const DriveConstants& c, double peak_current_A) {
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

SimulationResult simulate(const Scenario& scenario, SampleSink* sink, const RunOptions& options) {
  if (const auto issue = validate_scenario(scenario)) return invalid_input_result(*issue);
  if (scenario.motion) return simulate_controlled(scenario, sink, options);
  // Linear wheel dynamics (k = 0 or per wheel): the closed-form solution, exact and 10 to 200
  // times faster than the steppers (docs/exact.md). An explicit method keeps the stepper.
  if (scenario.simulation.method == IntegratorMethod::automatic) {
    if (std::optional<SimulationResult> r = simulate_exact(scenario, sink, options)) return *std::move(r);
  }
  const DriveConstants c = make_drive_constants(scenario.robot);
  DriveSystem sys(c, scenario.input_right, scenario.input_left);
  RunObserver<DriveSystem, kStateSize> obs(sys, sink, balance_bound(scenario.simulation));

  StateArray x{};
  x[slot::x] = scenario.initial.x;
  x[slot::y] = scenario.initial.y;
  x[slot::heading] = scenario.initial.heading;

  return integrate_scenario(scenario, options, integrator_settings(scenario), c, sys, x, obs,
                            [](auto&&... a) { return internal::integrate_drive_rosenbrock4(a...); });
}

}  // namespace ddmr
