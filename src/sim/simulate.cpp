// (scenario, options) => (rows, energy ledger, final state): the ODE path, or the exact path for
// linear wheel dynamics (exact.hpp)
#include "ddmr/sim/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "ddmr/sim/control.hpp"
#include "ddmr/sim/energy_models.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/numerics/integrator.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/sim/powered_system.hpp"
#include "ddmr/sim/validate.hpp"
#include "drive_integrators.hpp"

namespace ddmr {
namespace {

/// Whether System is a PoweredSystem (a battery supplies it).
template <class System>
struct IsPowered : std::false_type {};
template <class Inner, std::size_t N>
struct IsPowered<PoweredSystem<Inner, N>> : std::true_type {};

/// The speed-controlled system inside System, or null.
template <class System>
const ControlledDriveSystem* controlled_of(const System& sys) {
  if constexpr (std::is_same_v<System, ControlledDriveSystem>) {
    return &sys;
  } else if constexpr (IsPowered<System>::value) {
    return controlled_of(sys.inner());
  } else {
    return nullptr;
  }
}

/// Turns integrator states into output rows and guards the run through the run accumulator: it
/// stops it on the stop predicate, a non-finite output value or an energy balance out of its
/// bound. System is DriveSystem or ControlledDriveSystem; for the latter it also tracks the speed
/// error.
template <class System, std::size_t N>
class RunObserver final : public internal::StateObserver<N> {
 public:
  RunObserver(const System& sys, SampleSink* sink, const BalanceBound& bound, bool (*stop_predicate)())
      : sys_(sys), sink_(sink), bound_(bound), stop_predicate_(stop_predicate), acc_(sys.model()) {}

  void sample(double t, const std::array<double, N>& x) override {
    if (stop_ != IntegrationStatus::ok) return;
    const Sample s = make_sample(t, x);
    track_battery(s);
    if (!acc_.guard_and_track(s)) {  // never hand a non-finite row to a sink
      stop(IntegrationStatus::non_finite_output, t);
      return;
    }
    ++samples_;
    if (const ControlledDriveSystem* ctl = controlled_of(sys_)) {
      const WheelMotion ref = ctl->reference(x, t);
      for (double e : {ref.w_right - s.wheel_speed_right_radps, ref.w_left - s.wheel_speed_left_radps}) {
        max_error_ = std::max(max_error_, std::abs(e));
        sum_sq_error_ += e * e;
      }
      if (const auto* f = std::get_if<FollowerMotion>(&ctl->profile())) {
        const Pose2 pose{x[slot::x], x[slot::y], x[slot::heading]};
        const double e = follower_projection(*f, pose, t).cross_track;
        max_cross_track_ = std::max(max_cross_track_, std::abs(e));
        sum_sq_cross_track_ += e * e;
      }
    }
    if (sink_ == nullptr) return;
    if constexpr (std::is_same_v<System, DriveSystem> ||
                  std::is_same_v<System, PoweredSystem<DriveSystem, kStateSize>>) {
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
    track_battery(s);
    if (!acc_.guard_and_track(s)) {  // the peaks (summary.json) come from the steps too
      stop(IntegrationStatus::non_finite_output, t);
      return;
    }
    if (stop_predicate_ != nullptr && stop_predicate_()) {
      stop(IntegrationStatus::interrupted, t);
      return;
    }
    const double residual = sys_.balance_residual(x);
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

  const RunAccumulator& accumulator() const { return acc_; }
  const System& system() const { return sys_; }
  std::uint64_t samples() const { return samples_; }
  double max_error() const { return max_error_; }
  double rms_error() const {
    return samples_ > 0 ? std::sqrt(sum_sq_error_ / (2.0 * static_cast<double>(samples_))) : 0.0;
  }
  double max_cross_track() const { return max_cross_track_; }
  double rms_cross_track() const {
    return samples_ > 0 ? std::sqrt(sum_sq_cross_track_ / static_cast<double>(samples_)) : 0.0;
  }

  Sample make_sample(double t, const std::array<double, N>& x) const {
    const Electrical e = sys_.electrical(x, t);
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    Sample s = ddmr::make_sample(sys_.model(), t, x[slot::x], x[slot::y], x[slot::heading],
                                 sys_.speed(wR, wL), wR, wL, e.voltage_right, e.voltage_left,
                                 e.current_right, e.current_left, e.power_right(),
                                 e.power_left(), x[slot::energy_right] + x[slot::energy_left]);
    if constexpr (IsPowered<System>::value) {
      const BusPoint p = sys_.bus(x, t);
      s.battery_voltage_V = sys_.cut_off() ? 0.0 : p.terminal_V;
      s.battery_current_A = sys_.cut_off() ? 0.0 : p.current_A;
      s.soc = x[System::kOffset + bslot::soc];
    }
    return s;
  }

  /// The lowest terminal voltage seen at the steps and rows while the battery supplied, V.
  double min_terminal_voltage() const { return min_terminal_V_; }

 private:
  void track_battery(const Sample& s) {
    if constexpr (IsPowered<System>::value) {
      if (!sys_.cut_off()) min_terminal_V_ = std::min(min_terminal_V_, s.battery_voltage_V);
    }
  }
  void stop(IntegrationStatus why, double t) {
    stop_ = why;
    stop_time_ = t;
  }

  const System& sys_;
  SampleSink* sink_;
  BalanceBound bound_;
  bool (*stop_predicate_)();
  RunAccumulator acc_;
  IntegrationStatus stop_ = IntegrationStatus::ok;
  double stop_time_ = 0.0, residual_ = 0.0, residual_bound_ = 0.0;
  std::uint64_t samples_ = 0;
  double max_error_ = 0.0, sum_sq_error_ = 0.0;
  double max_cross_track_ = 0.0, sum_sq_cross_track_ = 0.0;
  double min_terminal_V_ = std::numeric_limits<double>::infinity();
};

/// Fills the failure's time, cause and hint; the observer knows the exact time of its own stops.
template <class Observer>
void describe_failure(const IntegrationOutcome& out, const Observer& obs, SimulationResult& r) {
  const bool by_observer = obs.stop_status() != IntegrationStatus::ok;
  std::string detail;
  if (out.status == IntegrationStatus::energy_balance_violated) {
    detail = fmt::format(": residual {:.3g} J exceeds the bound {:.3g} J", obs.residual(),
                         obs.residual_bound());
  }
  obs.accumulator().fail(out.status, by_observer ? obs.stop_time() : out.time, detail, r);
}

/// Fills the result's final state and energy summary from the end state.
template <class System, std::size_t N, class Observer>
void summarise(const std::array<double, N>& x, double t_end, const Observer& obs,
               double regen_efficiency, SimulationResult& r) {
  SourceIntegrals src;
  src.right_J = x[slot::energy_right];
  src.left_J = x[slot::energy_left];
  src.drawn_J = x[slot::drawn_bus];
  // int max(-P,0) = int max(P,0) - int P; a difference of rounding size when nothing returns
  // can come out just below 0, and an integral of a non-negative function cannot
  src.returned_J = std::max(0.0, src.drawn_J - (src.right_J + src.left_J));
  src.drawn_right_J = x[slot::drawn_right];
  src.drawn_left_J = x[slot::drawn_left];
  src.returned_right_J = std::max(0.0, src.drawn_right_J - src.right_J);
  src.returned_left_J = std::max(0.0, src.drawn_left_J - src.left_J);
  std::array<double, kDissipatedTermCount> dissipated{};
  for (std::size_t k = 0; k < kDissipatedTermCount; ++k) dissipated[k] = x[slot::first_dissipated + k];
  obs.accumulator().summarise(obs.make_sample(t_end, x), src, dissipated, regen_efficiency, r);
  r.distance_m = x[slot::distance];
  if constexpr (IsPowered<System>::value) {
    const System& sys = obs.system();
    constexpr std::size_t o = System::kOffset;
    BatteryReport b;
    b.initial_soc = sys.battery().initial_soc;
    b.soc_final = x[o + bslot::soc];
    b.charge_Ah = x[o + bslot::charge] / 3600.0;
    b.chemical_energy_J = x[o + bslot::chemical];
    b.terminal_energy_J = x[o + bslot::terminal];
    b.r0_loss_J = x[o + bslot::r0_loss];
    b.rc_loss_J = x[o + bslot::rc_loss];
    b.coulombic_loss_J = x[o + bslot::coulombic_loss];
    b.rc_stored_J = rc_stored_energy(sys.battery(), sys.battery_state(x));
    b.loss_J = b.r0_loss_J + b.rc_loss_J + b.coulombic_loss_J;
    b.charge_limited_J = x[o + bslot::charge_brake];
    b.min_voltage_V = obs.min_terminal_voltage();
    if (sys.cut_off()) {
      b.cutoff_time_s = sys.cutoff_time();
      b.emptied = sys.emptied();
    }
    // chemical = terminal + R0 + RC + coulombic + stored in the RC pairs
    b.balance_residual_J = b.chemical_energy_J - (b.terminal_energy_J + b.loss_J + b.rc_stored_J);
    // what the battery could not take goes to the brake resistor, on the bus side
    EnergySummary& e = r.energy;
    e.brake_loss_J += b.charge_limited_J;
    e.bus_J = e.net_J + e.electronics_J + e.brake_loss_J;
    // the terminal energy against the bus's own integrals: the loop V_t I = P
    b.bus_residual_J = b.terminal_energy_J - e.bus_J;
    r.battery = b;
  }
  if (obs.accumulator().model().is_hybrid()) {
    PowerTrainReport pt;
    pt.current_limited_s = x[slot::limited_time];
    pt.events = r.solver.stats.events;
    r.power_train = pt;
  }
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
                                    const IntegratorSettings& set, System& sys, std::array<double, N>& x, Observer& obs,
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
  r.peak = obs.accumulator().peaks();
  if (!r.ok()) {
    describe_failure(out, obs, r);
    return r;
  }
  summarise<System>(x, out.time, obs, scenario.supply.regen_efficiency, r);
  return r;
}

/// The speed controller's report of a finished run (open loop or on a battery): the errors the
/// observer measured at the rows, the final pose against the reference, the saturated time.
/// For a follower the final errors are measured against the plan's pose at the end, exactly (the
/// reference slots integrate the same speeds, to the integrator's tolerance).
template <class Observer, class State>
TrackingReport tracking_report(const Observer& obs, const State& x, const MotionProfile& profile,
                               const DriveModel& c, const SpeedControl& ctl, double t_end) {
  TrackingReport tr;
  tr.max_wheel_speed_error_radps = obs.max_error();
  tr.rms_wheel_speed_error_radps = obs.rms_error();
  tr.max_cross_track_m = obs.max_cross_track();
  tr.rms_cross_track_m = obs.rms_cross_track();
  double ref_x = x[cslot::ref_x], ref_y = x[cslot::ref_y], ref_heading = x[cslot::ref_heading];
  if (const auto* f = std::get_if<FollowerMotion>(&profile)) {
    const Pose2 goal = f->plan->at(t_end).pose;
    ref_x = goal.x;
    ref_y = goal.y;
    ref_heading = goal.heading;
  }
  tr.final_position_error_m = std::hypot(x[slot::x] - ref_x, x[slot::y] - ref_y);
  tr.final_heading_error_rad = x[slot::heading] - ref_heading;
  tr.peak_reference_wheel_speed_radps = peak_wheel_speed(profile, c.r, c.b);
  tr.saturated_time_s = x[cslot::saturated_time];
  tr.kp = ctl.kp;
  tr.ki = ctl.ki;
  tr.supply_voltage = ctl.supply_voltage;
  return tr;
}

/// The speed-controlled full model along the scenario's velocity profile.
SimulationResult simulate_controlled(const Scenario& scenario, SampleSink* sink,
                                     const RunOptions& options) {
  const DriveModel c = make_drive_model(scenario.robot);
  // L = 0, linear wheel dynamics, no power-train mode and no saturation: the closed loop's exact
  // solution (docs/exact.md, "Speed control"); an explicit method keeps the stepper
  SolverDecline declined;
  if (scenario.simulation.method == IntegratorMethod::automatic) {
    if (std::optional<SimulationResult> r = simulate_exact(scenario, c, sink, options, &declined)) {
      return *std::move(r);
    }
  }
  SpeedControl ctl = default_speed_control(c, scenario.supply.voltage);
  if (scenario.control.kp) ctl.kp = *scenario.control.kp;
  if (scenario.control.ki) ctl.ki = *scenario.control.ki;
  const MotionProfile& profile = scenario.motion->profile;
  ControlledDriveSystem sys(c, profile, ctl);
  RunObserver<ControlledDriveSystem, kControlledStateSize> obs(
      sys, sink, balance_bound(scenario.simulation), options.stop);

  ControlledStateArray x{};
  x[slot::x] = x[cslot::ref_x] = scenario.initial.x;
  x[slot::y] = x[cslot::ref_y] = scenario.initial.y;
  x[slot::heading] = x[cslot::ref_heading] = scenario.initial.heading;
  sys.set_initial_state(x);

  const IntegratorSettings set = integrator_settings(scenario);
  SimulationResult r = integrate_scenario(
      scenario, options, set, sys, x, obs,
      [](auto&&... a) { return internal::integrate_controlled_rosenbrock4(a...); });
  if (r.ok()) r.tracking = tracking_report(obs, x, profile, c, ctl, r.final.time_s);
  r.solver.declined = std::move(declined);
  return r;
}

/// A run with a [battery]: the drive (open loop or speed-controlled) powered by it.
SimulationResult simulate_powered(const Scenario& scenario, SampleSink* sink,
                                  const RunOptions& options) {
  const DriveModel c = make_drive_model(scenario.robot);
  const BatteryModel bm = make_battery_model(*scenario.battery);
  const bool stop = scenario.simulation.stop_at_cutoff;
  const IntegratorSettings set = integrator_settings(scenario);
  // the closed form under speed control takes the pack beside it (sim/drive_terms.hpp,
  // kSpeedControlScope); the open loop's declines it: named as its decline
  SolverDecline declined;
  if (scenario.simulation.method == IntegratorMethod::automatic) {
    if (std::optional<SimulationResult> r = simulate_exact(scenario, c, sink, options, &declined)) {
      return *std::move(r);
    }
  }
  if (!scenario.motion) {
    using System = PoweredSystem<DriveSystem, kStateSize>;
    System sys(DriveSystem(c, scenario.input_right, scenario.input_left), bm, stop);
    RunObserver<System, System::kSize> obs(sys, sink, balance_bound(scenario.simulation),
                                           options.stop);
    System::State x{};
    x[slot::x] = scenario.initial.x;
    x[slot::y] = scenario.initial.y;
    x[slot::heading] = scenario.initial.heading;
    sys.set_initial_state(x);
    SimulationResult r = integrate_scenario(scenario, options, set, sys, x, obs, [](auto&&... a) {
      return internal::integrate_powered_rosenbrock4(a...);
    });
    r.solver.declined = std::move(declined);
    return r;
  }
  SpeedControl ctl = default_speed_control(c, scenario.supply.voltage);
  if (scenario.control.kp) ctl.kp = *scenario.control.kp;
  if (scenario.control.ki) ctl.ki = *scenario.control.ki;
  const MotionProfile& profile = scenario.motion->profile;
  using System = PoweredSystem<ControlledDriveSystem, kControlledStateSize>;
  System sys(ControlledDriveSystem(c, profile, ctl), bm, stop);
  RunObserver<System, System::kSize> obs(sys, sink, balance_bound(scenario.simulation),
                                         options.stop);
  System::State x{};
  x[slot::x] = x[cslot::ref_x] = scenario.initial.x;
  x[slot::y] = x[cslot::ref_y] = scenario.initial.y;
  x[slot::heading] = x[cslot::ref_heading] = scenario.initial.heading;
  sys.set_initial_state(x);
  SimulationResult r = integrate_scenario(scenario, options, set, sys, x, obs, [](auto&&... a) {
    return internal::integrate_powered_controlled_rosenbrock4(a...);
  });
  if (r.ok()) r.tracking = tracking_report(obs, x, profile, c, ctl, r.final.time_s);
  r.solver.declined = std::move(declined);
  return r;
}

}  // namespace

SimulationResult simulate(const Scenario& scenario, SampleSink* sink, const RunOptions& options) {
  if (const auto issue = validate_scenario(scenario)) return invalid_input_result(*issue);
  if (scenario.battery) return simulate_powered(scenario, sink, options);
  if (scenario.motion) return simulate_controlled(scenario, sink, options);
  const DriveModel c = make_drive_model(scenario.robot);  // once per run, for either path
  // Linear wheel dynamics (k = 0 or per wheel) and only terms with a closed form: the exact
  // solution, 10 to 200 times faster than the steppers (docs/exact.md). An explicit method keeps
  // the stepper.
  SolverDecline declined;
  if (scenario.simulation.method == IntegratorMethod::automatic) {
    if (std::optional<SimulationResult> r = simulate_exact(scenario, c, sink, options, &declined)) {
      return *std::move(r);
    }
  }
  DriveSystem sys(c, scenario.input_right, scenario.input_left);
  RunObserver<DriveSystem, kStateSize> obs(sys, sink, balance_bound(scenario.simulation),
                                           options.stop);

  StateArray x{};
  x[slot::x] = scenario.initial.x;
  x[slot::y] = scenario.initial.y;
  x[slot::heading] = scenario.initial.heading;
  sys.set_initial_state(x);

  SimulationResult r =
      integrate_scenario(scenario, options, integrator_settings(scenario), sys, x, obs,
                         [](auto&&... a) { return internal::integrate_drive_rosenbrock4(a...); });
  r.solver.declined = std::move(declined);
  return r;
}

}  // namespace ddmr
