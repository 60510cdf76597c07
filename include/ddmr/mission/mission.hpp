// Missions: a robot driving legs one after another, each a path with its limits, a payload that
// changes at a leg's start and a dwell at its end, repeated for a number of rounds or until the
// battery's cutoff (docs/mission.md).
//
// Planning depends on the file only: leg k's path starts at leg k-1's planned end pose (the first
// at the scenario's initial pose) and is planned under the leg's limits (inputs/speed_plan.hpp).
// Running: each leg is one simulate() of the robot with its follower driving the plan
// (inputs/follower.hpp), from the previous leg's actual end pose and state of charge.
//
// (mission file, --set flags) => MissionSpec => (rows to the sink, legs, totals, warnings)
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/inputs/follower.hpp"
#include "ddmr/inputs/path.hpp"
#include "ddmr/inputs/speed_plan.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One leg as planned.
struct MissionLeg {
  std::string name;                         ///< the file's name, or "leg[N]"
  std::shared_ptr<const SpeedPlan> plan;    ///< its path and the motion along it
  FollowerParams follower;                  ///< [follower] with the leg's overrides
  SpeedLimits limits;                       ///< [limits] with the leg's overrides, as planned
  std::optional<double> payload_mass;       ///< kg, from this leg on; nullopt = as carried
  double dwell_s = 0.0;                     ///< s standing still at the leg's end
  SourcePos where;                          ///< the leg's [[leg]] header, for messages
};

/// A mission as resolved: the robot and its planned legs.
struct MissionSpec {
  Scenario robot;                 ///< the scenario every leg runs (its motion is replaced)
  std::vector<MissionLeg> legs;   ///< in order, at least one
  int repeat = 1;                 ///< rounds of the legs, >= 1
  bool until_cutoff = false;      ///< rounds until the battery's cutoff (needs robot.battery)
  /// Rounds an `until = "cutoff"` mission runs at most (a battery that never empties).
  static constexpr int kMaxCutoffRounds = 10000;
  std::string source;             ///< the mission file as given
  /// The wheel speed the plans were limited to, rad/s (max_wheel_speed_for).
  double max_wheel_speed_radps = 0.0;
};

/// The wheel speed a robot can hold on a straight line: the steady state's wheel speed at which
/// the motor needs kWheelSpeedVoltageShare of the voltage available (supply.voltage, or the
/// battery's open-circuit voltage at its initial state of charge), the rest a margin for the
/// speed controller. rad/s.
double max_wheel_speed_for(const Scenario& robot);
/// The share of the available voltage the planned wheel speeds may need at steady state.
inline constexpr double kWheelSpeedVoltageShare = 0.9;

/// A mission file (and --set flags) parsed once, resolved many times with more --set flags (as
/// ScenarioTemplate): what a sweep over a mission does. A flag sets a mission key
/// (limits.max_speed, leg[2].payload_mass, follower.lookahead_dist, repeat, until) or a robot
/// key (motor.resistance). Thread-safe: resolve is const.
class MissionTemplate {
 public:
  /// Reads and resolves the base; throws InputError at the offending value.
  explicit MissionTemplate(const std::filesystem::path& file,
                           const std::vector<std::string>& base_sets = {});
  /// The base with `sets` applied after it (numbered after the base flags).
  MissionSpec resolve(const std::vector<std::string>& sets = {}) const;

 private:
  std::shared_ptr<const void> impl_;  // src/mission/load.cpp
};

/// MissionTemplate(file, sets).resolve().
MissionSpec load_mission(const std::filesystem::path& file,
                         const std::vector<std::string>& sets = {});

/// The same from the file's text; `display` names it in messages and relative paths (robot,
/// path_file) are relative to its folder.
MissionSpec load_mission_text(const std::string& text, const std::string& display,
                              const std::vector<std::string>& sets = {});

/// One row of a mission's timeseries.csv: the run's row (time and energy running on across the
/// legs) and the path's view of it.
struct MissionRow {
  Sample sample;              ///< time_s and energy_J from the mission's start
  int leg = 0;                ///< the leg's index in the file, from 0
  double s_m = 0.0;           ///< arc length along the mission's paths (the legs' lengths summed)
  double cross_track_m = 0.0; ///< signed distance to the path, m (> 0: left of it)
  double heading_error_rad = 0.0;  ///< heading - the path's heading there, (-pi, pi]
};

/// Receives a mission's rows in time order.
class MissionSink {
 public:
  virtual ~MissionSink() = default;
  virtual void on_row(const MissionRow& row) = 0;
};

/// What one leg did.
struct LegResult {
  int leg = 0;           ///< the leg's index in the file, from 0
  int round = 1;         ///< 1-based
  std::string name;
  double start_time_s = 0.0;  ///< from the mission's start
  double distance_m = 0.0;    ///< int |v| dt
  double duration_s = 0.0;    ///< the plan's run and the dwell's (less if the battery cut off)
  double planned_s = 0.0;     ///< the plan's duration
  double path_length_m = 0.0; ///< the planned path's arc length
  double payload_mass = 0.0;  ///< kg carried
  EnergySummary energy;       ///< the leg's run (net_J, drawn_J, returned_J, electronics_J, ...)
  double cross_track_rms_m = 0.0, cross_track_max_m = 0.0;  ///< over the leg's rows, m
  std::size_t cross_track_rows = 0;  ///< the rows the cross-track statistics are taken over
  double peak_current_A = 0.0;
  double saturated_s = 0.0;        ///< time either motor sat at the voltage available
  double current_limited_s = 0.0;  ///< time either driver held its current limit
  double max_tracking_error_radps = 0.0;  ///< largest |reference - actual| wheel speed, rad/s
  std::optional<double> soc_end;   ///< with a battery
  double charge_Ah = 0.0;          ///< charge drawn from the battery (motion and dwell)
  double chemical_J = 0.0;         ///< chemical energy the battery gave (motion and dwell)
  std::optional<double> cutoff_time_s;  ///< when the battery reached its cutoff, s from the mission's start
  bool cutoff = false;             ///< the battery reached its cutoff in this leg
  Pose2 end_pose;                  ///< where the robot ended
  double end_position_error_m = 0.0;  ///< |end position - planned end|, m
  /// the leg's motion run: solved in closed form, or by the integrator with the keys and the
  /// reason that declined the closed form (summary.json legs[].solver, as simulate's solver.*)
  bool exact = false;
  std::vector<std::string> declined_by;
  std::string declined_reason;
};

/// A mission's outcome.
struct MissionResult {
  IntegrationStatus status = IntegrationStatus::ok;
  std::string failure;            ///< "leg[3] (round 1): CAUSE at t = T s" when not ok
  std::vector<LegResult> legs;    ///< in run order
  int rounds = 0;                 ///< rounds begun
  bool cutoff_reached = false;
  std::vector<std::string> warnings;
  bool ok() const { return status == IntegrationStatus::ok; }
  /// Sums over the legs.
  double distance_m() const;
  double duration_s() const;
  EnergySummary energy() const;   ///< the energy terms summed (balance residuals too)
  double peak_current_A() const;
  double saturated_s() const;
  /// The cross-track statistics over every leg's rows, m (the RMS weighted by cross_track_rows).
  double cross_track_rms_m() const;
  double cross_track_max_m() const;
};

/// Rows of the cross-track statistics when no sink asks for the output clock, s: the default
/// controller period (follower.controller_frequency 20 Hz), so that a sampled leg's rows fall on
/// its samples.
inline constexpr double kSummaryRowInterval = 0.05;
/// How far (m) the last leg's planned end may be from the first leg's planned start, with more
/// than one round, before a warning says that the route does not close (every round drives the
/// first round's plans; docs/mission.md).
inline constexpr double kRouteClosureTolerance = 1e-3;

/// Runs the mission. With a sink, every output row (simulation.output_interval) goes to it; without,
/// the legs run on a coarse clock (kSummaryRowInterval, for the cross-track statistics) and
/// nothing is allocated per row. Never throws for a failed run: the result says which leg.
MissionResult run_mission(const MissionSpec& mission, MissionSink* rows = nullptr,
                          const RunOptions& options = {});

/// Runs every mission summary-only (run_mission without a sink) into results[i], `threads`
/// workers (0: one per core) taking one mission at a time; each result depends on its mission
/// only, so the results are the same for any thread count. results.size() == missions.size().
/// The batch API a sweep over a mission's keys uses (MissionTemplate::resolve per run).
void run_mission_batch(std::span<const MissionSpec> missions, std::span<MissionResult> results,
                       unsigned threads = 1, const RunOptions& options = {});

/// The scenario of one leg's motion: the robot with the leg's follower driving its plan, starting
/// at `start` with `payload_kg` carried and the battery at `soc` (if any), for the plan's duration.
Scenario leg_scenario(const MissionSpec& mission, std::size_t leg, const Pose2& start,
                      double payload_kg, std::optional<double> soc);

/// The scenario of one leg's dwell: the robot standing at `at`, both motors at 0 V (so they draw
/// nothing), the electronics on, for the dwell's duration.
Scenario dwell_scenario(const MissionSpec& mission, std::size_t leg, const Pose2& at,
                        double payload_kg, std::optional<double> soc);

}  // namespace ddmr
