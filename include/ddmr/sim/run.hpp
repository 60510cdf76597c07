// The run's shared contract: output rows and their columns, the result of a run, its options, and
// the one run accumulator that both solver paths (the ODE steppers in simulate.cpp, the exact
// solver in exact_run.cpp) feed (docs/design.md).
//
// (drive state at steps and samples) => (rows to the sink, peaks, final state, energy summary,
//                                         failure description)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/inputs/profile.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/power_terms.hpp"
#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/sim/drive_terms.hpp"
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
  double battery_voltage_V = 0.0;  ///< terminal voltage V_t (a run with a battery)
  double battery_current_A = 0.0;  ///< battery current I, > 0 discharge (a run with a battery)
  double soc = 0.0;                ///< state of charge (a run with a battery)
};

/// One column of timeseries.csv: its header name (unit in the name), unit and field of Sample.
/// The CSV header, the row formatting and the row guard iterate kSampleColumns; a new column is a
/// member of Sample, an entry here and its value in make_sample (src/sim/run.cpp).
struct SampleColumn {
  std::string_view name;   ///< CSV header name, e.g. "current_right_A"
  std::string_view unit;   ///< SI unit, e.g. "A"
  double Sample::*field;   ///< the value in a row
};

/// The columns of timeseries.csv, in file order.
inline constexpr std::array kSampleColumns = {
    SampleColumn{"time_s", "s", &Sample::time_s},
    SampleColumn{"x_m", "m", &Sample::x_m},
    SampleColumn{"y_m", "m", &Sample::y_m},
    SampleColumn{"heading_rad", "rad", &Sample::heading_rad},
    SampleColumn{"speed_mps", "m/s", &Sample::speed_mps},
    SampleColumn{"yaw_rate_radps", "rad/s", &Sample::yaw_rate_radps},
    SampleColumn{"wheel_speed_right_radps", "rad/s", &Sample::wheel_speed_right_radps},
    SampleColumn{"wheel_speed_left_radps", "rad/s", &Sample::wheel_speed_left_radps},
    SampleColumn{"voltage_right_V", "V", &Sample::voltage_right_V},
    SampleColumn{"voltage_left_V", "V", &Sample::voltage_left_V},
    SampleColumn{"current_right_A", "A", &Sample::current_right_A},
    SampleColumn{"current_left_A", "A", &Sample::current_left_A},
    SampleColumn{"power_right_W", "W", &Sample::power_right_W},
    SampleColumn{"power_left_W", "W", &Sample::power_left_W},
    SampleColumn{"power_W", "W", &Sample::power_W},
    SampleColumn{"energy_J", "J", &Sample::energy_J},
};

/// The columns timeseries.csv adds after kSampleColumns for a run with a battery.
inline constexpr std::array kBatteryColumns = {
    SampleColumn{"battery_voltage_V", "V", &Sample::battery_voltage_V},
    SampleColumn{"battery_current_A", "A", &Sample::battery_current_A},
    SampleColumn{"soc", "–", &Sample::soc},
};

/// The column of that header name, or nullptr (for plots and readers of timeseries.csv).
const SampleColumn* find_sample_column(std::string_view name);

/// True if every column of the row is finite: the one row guard of both solver paths.
bool row_finite(const Sample& s);

/// The row of the drive's state at time t (SI: m, rad, m/s, rad/s, V, A, W, J). Speed and powers
/// are passed in (each path computes them in its own exact form); the yaw rate and the bus power
/// are derived here, once for both paths.
Sample make_sample(const DriveModel& c, double t, double x, double y, double heading,
                   double speed, double wR, double wL, double VR, double VL, double iR, double iL,
                   double PR, double PL, double energy);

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
  /// With method auto, why the closed form did not solve the run (the terms or conditions that
  /// declined it, by their scenario keys: summary.json solver.declined_by); empty when it did, or
  /// when a method was chosen.
  SolverDecline declined;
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
  /// A path follower's distance to its path (follower_projection) over the samples, m; 0 for a
  /// velocity profile.
  double max_cross_track_m = 0.0;
  double rms_cross_track_m = 0.0;
  bool saturated() const { return saturated_time_s > 0.0; }
};

/// What the power train's modes did in a run (docs/models.md, "The power train").
struct PowerTrainReport {
  double current_limited_s = 0.0;  ///< time either driver held its current at driver.current_limit
  std::uint64_t events = 0;        ///< mode changes located (stick, slip, gear, current limit)
  bool limited() const { return current_limited_s > 0.0; }
};

/// The battery over a run (docs/models.md, "Battery"); summary.json battery.*.
struct BatteryReport {
  double initial_soc = 0.0;         ///< s at the start
  double soc_final = 0.0;           ///< s at the end
  double charge_Ah = 0.0;           ///< int I dt / 3600, > 0 discharged
  double chemical_energy_J = 0.0;   ///< int OCV I_chem dt
  double terminal_energy_J = 0.0;   ///< int V_t I dt
  double r0_loss_J = 0.0;           ///< int R0 I^2 dt
  double rc_loss_J = 0.0;           ///< int sum v_k^2 / R_k dt
  double coulombic_loss_J = 0.0;    ///< int (1 - eta_c) OCV |I| dt on charge
  double rc_stored_J = 0.0;         ///< sum 1/2 C_k v_k^2 at the end (0 at the start)
  double loss_J = 0.0;              ///< r0 + rc + coulombic
  double charge_limited_J = 0.0;    ///< regenerated energy the battery could not take (brake)
  double min_voltage_V = 0.0;       ///< the lowest terminal voltage at the steps and rows
  std::optional<double> cutoff_time_s;  ///< when V_t reached the cutoff or s reached 0
  bool emptied = false;  ///< the cut came from s reaching 0, not from the cutoff voltage
  /// chemical - (terminal + losses + rc_stored): the battery's own energy check, J
  double balance_residual_J = 0.0;
  /// terminal - bus: the loop V_t I = P closed against the drive's own integrals, J
  double bus_residual_J = 0.0;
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
  std::optional<PowerTrainReport> power_train;  ///< for a drive with modes (DriveModel::is_hybrid)
  std::optional<BatteryReport> battery;         ///< for a run with a [battery]
  /// Path length of the axle midpoint, int |v| dt, m (the ODE path integrates it; the exact path
  /// leaves it unset)
  std::optional<double> distance_m;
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
  /// Polled between steps (ODE) and intervals (exact); true stops the run as `interrupted`.
  /// The default stops on a SIGINT or SIGTERM recorded by an InterruptScope (base/interrupt.hpp);
  /// nullptr never stops. A plain function pointer: no allocation, no capture.
  bool (*stop)() = &interrupt_requested;
};

/// Explicit steps (duration R / (3.3 L), dopri5 held at its stability limit) above which
/// `automatic` takes the stiff method; measured in docs/integrators.md.
inline constexpr double kStiffStepThreshold = 5000.0;

/// The method `automatic` resolves to: dopri5 when L = 0, or when L > 0 but the run would take
/// dopri5 at most kStiffStepThreshold stability-limited steps; rosenbrock4 otherwise (stiff).
IntegratorMethod resolve_method(IntegratorMethod requested, const RobotParams& robot,
                                double duration);

/// The hint printed with a failed run: what the cause usually means and what to change.
/// `peak_current_A` is the largest current reached before the failure (0 if unknown).
std::string failure_hint(IntegrationStatus status, const DriveModel& c, double peak_current_A);

/// The sorted, de-duplicated breakpoints of both inputs, bracketed by 0 and the duration.
std::vector<double> segment_bounds(const Scenario& scenario);

/// The same into `bounds`, with `scratch` for the raw corners (reused buffers: no allocation once
/// their capacity suffices).
void segment_bounds(const Scenario& scenario, std::vector<double>& bounds,
                    std::vector<double>& scratch);

/// The source side of a run's energy integrals, J (both paths fill it their own way).
struct SourceIntegrals {
  double right_J = 0.0, left_J = 0.0;            ///< int P_R dt, int P_L dt
  double drawn_J = 0.0, drawn_right_J = 0.0, drawn_left_J = 0.0;  ///< int max(P, 0) dt
  double returned_J = 0.0, returned_right_J = 0.0, returned_left_J = 0.0;  ///< int max(-P, 0) dt
};

/// The one run accumulator of both solver paths: guards each row (every column finite), tracks
/// the peaks, forms the final state and the energy summary from the ledger, and describes a
/// failure. Holds no solver state.
class RunAccumulator {
 public:
  explicit RunAccumulator(const DriveModel& c) : c_(c) {}

  /// Takes a row into the peaks; false (and nothing tracked) if a column is not finite.
  bool guard_and_track(const Sample& s) {
    if (!row_finite(s)) return false;
    if (!started_) {  // the first row is the start the stored terms' changes are measured from
      start_ = s;
      started_ = true;
    }
    track(s.current_right_A, s.current_left_A, s.power_W, s.speed_mps);
    return true;
  }
  /// The start pose the stored terms' changes are measured from (the potential energy's
  /// reference), for the closed forms, which pass values to track() rather than rows through
  /// guard_and_track(): the robot at rest, with no current, at this pose.
  void start_at(double x_m, double y_m, double heading_rad) {
    start_ = Sample{};
    start_.x_m = x_m;
    start_.y_m = y_m;
    start_.heading_rad = heading_rad;
    started_ = true;
  }
  /// Takes values into the peaks: currents (A), bus power (W), speed (m/s).
  void track(double iR, double iL, double P, double v) {
    peaks_.current_right_A = std::max(peaks_.current_right_A, std::abs(iR));
    peaks_.current_left_A = std::max(peaks_.current_left_A, std::abs(iL));
    peaks_.current_A = std::max(peaks_.current_right_A, peaks_.current_left_A);
    peaks_.power_W = std::max(peaks_.power_W, P);
    peaks_.regen_power_W = std::max(peaks_.regen_power_W, -P);
    peaks_.speed_mps = std::max(peaks_.speed_mps, std::abs(v));
  }
  const Peaks& peaks() const { return peaks_; }
  /// The drive model of the run.
  const DriveModel& model() const { return c_; }

  /// Fills r.final from the last row, and r.energy from the source integrals, the dissipated
  /// terms' integrals (kDissipatedTerms order, J) and the ledger's stored terms at the last row.
  void summarise(const Sample& last, const SourceIntegrals& src,
                 const std::array<double, kDissipatedTermCount>& dissipated,
                 double regen_efficiency, SimulationResult& r) const;

  /// The closed forms' balance check at the end of a run (the ODE path checks at every step):
  /// over `bound`, r fails with energy_balance_violated, its cause naming the ledger's largest
  /// term. False if it failed.
  bool check_balance(const BalanceBound& bound, SimulationResult& r) const;

  /// Marks r as failed with that status at time t: cause (with `detail` appended if given) and
  /// hint, as every path words them.
  void fail(IntegrationStatus status, double t, const std::string& detail,
            SimulationResult& r) const;

 private:
  DriveModel c_;
  Peaks peaks_;
  Sample start_{};
  bool started_ = false;
};

}  // namespace ddmr
