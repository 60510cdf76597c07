// One forward simulation of a scenario: the robot's motion from its motor voltages, the motors'
// currents and power, and the energy accounting (docs/models.md sections 2 to 5).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/inputs/profile.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One output row; the member names are the CSV columns of timeseries.csv.
struct Sample {
  double time_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
  double wheel_speed_right_radps = 0.0;
  double wheel_speed_left_radps = 0.0;
  double voltage_right_V = 0.0;
  double voltage_left_V = 0.0;
  double current_right_A = 0.0;
  double current_left_A = 0.0;
  double power_right_W = 0.0;
  double power_left_W = 0.0;
  double power_W = 0.0;
  double energy_J = 0.0;
};

/// Receives the output rows of a run, in time order.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void on_sample(const Sample& s) = 0;
  /// True if the sink wants each row's exact wheel motion too (costs a Jacobian per row).
  virtual bool wants_motion() const { return false; }
  /// Called instead of on_sample when wants_motion() (open-loop runs only).
  virtual void on_sample_with_motion(const Sample& s, const WheelMotion&) { on_sample(s); }
};

/// The energy accounting of a run, in J (docs/models.md section 5).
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
  double copper_loss_J = 0.0;     ///< int R (i_R^2 + i_L^2) dt
  double friction_loss_J = 0.0;   ///< int B_m' (w_R^2 + w_L^2) dt
  double kinetic_initial_J = 0.0; ///< kinetic energy at t = 0 (0: the robot starts at rest)
  double kinetic_final_J = 0.0;   ///< kinetic energy at the end
  double magnetic_final_J = 0.0;  ///< 1/2 L (i_R^2 + i_L^2) at the end
  double conversion_mismatch_J = 0.0;  ///< int (K_e' - K_t') i w dt; 0 when K_t = K_e
  double source_J = 0.0;          ///< drawn - regen_efficiency * returned: what the source gives
  /// net - (copper + friction + mismatch + kinetic change + magnetic change): an integration check
  double balance_residual_J = 0.0;
};

/// The state at the end of a run.
struct FinalState {
  double time_s = 0.0;
  double x_m = 0.0, y_m = 0.0, heading_rad = 0.0;
  double speed_mps = 0.0, yaw_rate_radps = 0.0;
  double wheel_speed_right_radps = 0.0, wheel_speed_left_radps = 0.0;
  double current_right_A = 0.0, current_left_A = 0.0;
};

/// Extremes over the run, taken at every accepted step and every output sample.
struct Peaks {
  double current_A = 0.0;         ///< max |i_j| over both motors
  double current_right_A = 0.0;   ///< max |i_R|
  double current_left_A = 0.0;    ///< max |i_L|
  double power_W = 0.0;           ///< max of the bus power P (drawn)
  double regen_power_W = 0.0;     ///< max of -P, the largest power returned (>= 0)
  double speed_mps = 0.0;         ///< max |v|
};

/// The solver's settings and work.
struct SolverReport {
  /// true: the closed-form solution of the linear case solved the run (docs/exact.md); `method`
  /// is then the stepper `auto` would have used, and steps count the input intervals
  bool exact = false;
  IntegratorMethod method = IntegratorMethod::dopri5;  ///< the method actually used
  double rtol = 0.0, atol = 0.0;
  IntegratorStats stats;
  std::uint64_t samples = 0;  ///< output rows
};

/// How well the speed-controlled full model followed a velocity profile.
struct TrackingReport {
  double max_wheel_speed_error_radps = 0.0;  ///< max |w_ref - w| over the samples, both wheels
  double rms_wheel_speed_error_radps = 0.0;  ///< RMS of w_ref - w over the samples, both wheels
  double final_position_error_m = 0.0;       ///< |(x, y) - (x_ref, y_ref)| at the end
  double final_heading_error_rad = 0.0;      ///< heading - reference heading at the end
  double peak_reference_wheel_speed_radps = 0.0;  ///< the profile's top wheel speed
  double saturated_time_s = 0.0;             ///< time either motor sat at the supply voltage
  double kp = 0.0, ki = 0.0, supply_voltage = 0.0;  ///< the controller used
  bool saturated() const { return saturated_time_s > 0.0; }
};

/// Outcome of a run: ok, or the integration failure with time, cause and hint.
struct SimulationResult {
  IntegrationStatus status = IntegrationStatus::ok;
  double failure_time_s = 0.0;
  std::string failure_cause;  ///< empty when ok
  std::string failure_hint;   ///< empty when ok
  EnergySummary energy;
  FinalState final;
  Peaks peak;
  SolverReport solver;
  std::optional<TrackingReport> tracking;  ///< for a motion scenario (speed control)
  bool ok() const { return status == IntegrationStatus::ok; }
};

/// The bound the energy balance residual must keep at every accepted step, else the run stops
/// with energy_balance_violated: |residual| <= relative * E_drawn + absolute_J.
struct BalanceBound {
  double relative = 0.0;    ///< share of the energy drawn so far
  double absolute_J = 0.0;  ///< J, for runs that draw almost nothing
};

/// The smallest relative balance bound (a default run closes its balance to about 1e-10).
inline constexpr double kBalanceRelativeFloor = 1e-6;

/// max(1e-6, rtol) of the energy drawn (or settings.balance_relative if set), plus 100 atol
/// joules: atol is the absolute tolerance of each energy state; the residual sums six of them and
/// the kinetic and magnetic energies, and the factor leaves room for rounding early in a run.
BalanceBound balance_bound(const SimulationSettings& settings);


/// How a run is carried out, beyond its scenario.
struct RunOptions {
  /// false: summary only. No rows on the output clock (samples at t = 0 and at the end only), so
  /// peaks come from the solver's steps and the inputs' corners. The trajectory, energies and
  /// final state are the same as with the clock: dense output does not change the steps.
  bool output_clock = true;
};

/// Simulates the scenario; each output row goes to `sink` (if any) as it is produced.
/// A scenario that breaks a cross-key rule (validate_scenario, validate.hpp) is not run: the result
/// has status invalid_input and the rule's message as failure_cause. Never throws for numerical
/// trouble: a failure is reported in the result, and no row with a non-finite value reaches the
/// sink.
/// A SIGINT or SIGTERM caught by an InterruptScope (interrupt.hpp) stops it as `interrupted`.
/// After a thread's first run, a run on the explicit method allocates no memory unless it fails.
SimulationResult simulate(const Scenario& scenario, SampleSink* sink = nullptr,
                          const RunOptions& options = {});

/// Explicit steps (duration R / (3.3 L), dopri5 held at its stability limit) above which
/// `automatic` takes the stiff method; measured in docs/integrators.md.
inline constexpr double kStiffStepThreshold = 5000.0;

/// The method `automatic` resolves to: dopri5 when L = 0, or when L > 0 but the run would take
/// dopri5 at most kStiffStepThreshold stability-limited steps; rosenbrock4 otherwise (stiff).
IntegratorMethod resolve_method(IntegratorMethod requested, const RobotParams& robot,
                                double duration);

/// The hint printed with a failed run: what the cause usually means and what to change.
/// `peak_current_A` is the largest current reached before the failure (0 if unknown).
std::string failure_hint(IntegrationStatus status, const DriveConstants& c, double peak_current_A);

/// The sorted, de-duplicated breakpoints of both inputs, bracketed by 0 and the duration.
std::vector<double> segment_bounds(const Scenario& scenario);

/// The same into `bounds`, with `scratch` for the raw corners (reused buffers: no allocation once
/// their capacity suffices).
void segment_bounds(const Scenario& scenario, std::vector<double>& bounds,
                    std::vector<double>& scratch);

}  // namespace ddmr
