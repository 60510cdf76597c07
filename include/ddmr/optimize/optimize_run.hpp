// `ddmr optimize`: the scenario's [motion] move at minimum energy, compared with the scenario's
// own trapezoid and the best trapezoid of the same move, and re-simulated by the full model
// under speed control (docs/models.md, "Minimum-energy motion").
//
// (scenario) => (optimum, trapezoids, re-simulation) => (DIR/profile.csv, DIR/summary.json,
//                                                        DIR/scenario.toml, DIR/figures/)
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/optimize/min_energy.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// The energies of one profile as summary.json reports them (optimal.*, trapezoid.*, ...).
struct ProfileSummary {
  double net_J = 0.0, drawn_J = 0.0, returned_J = 0.0;
  double objective_J = 0.0;  ///< the optimised objective's value for this profile
  double peak_current_A = 0.0, peak_voltage_V = 0.0, duration_s = 0.0;
  /// With a [battery] and objective "source": the pack's chemical energy, J (else 0)
  double chemical_J = 0.0;
  /// Full-model runs: the time either motor sat at the supply voltage, and the time a driver held
  /// its current at driver.current_limit, s (0 for the optimizer's own profile)
  double saturated_s = 0.0, current_limited_s = 0.0;
  /// Full-model runs: the speed controller's largest wheel-speed error, rad/s
  double max_tracking_error_radps = 0.0;
  /// Full-model runs on a [battery]: when the pack reached its cutoff or emptied, s (-1: never)
  double cutoff_s = -1.0;
  /// True if the run kept the limits (neither saturated nor current-limited, the pack never cut
  /// off): only then is its energy that of the move it was asked for
  bool within_limits() const {
    return saturated_s == 0.0 && current_limited_s == 0.0 && cutoff_s < 0.0;
  }
};

/// A SIGINT or SIGTERM stopped one of the command's full-model runs (the CLI exits 128 + signal).
class OptimizeInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Everything `ddmr optimize` computes.
struct OptimizeRun {
  MinEnergyResult optimum;        ///< the first (for a trapezoid: the only) move's optimum
  std::vector<MinEnergyResult> moves;  ///< each move's optimum, in order (a sequence: move by move)
  std::vector<double> rests_s;    ///< the rest before each move, s
  std::vector<double> best_accel_fractions;  ///< each move's best trapezoid fraction (0: none)
  ProfileSummary optimal;         ///< the optimizer's own energies (flat model)
  ProfileSummary trapezoid;       ///< the scenario's trapezoid, simulated by the full model
  ProfileSummary best_trapezoid;  ///< the best accel_fraction, simulated by the full model
  double best_accel_fraction = 0.0;
  ProfileSummary resimulated;     ///< the optimal profile as a wheel table, full model
  double resimulated_relative_difference = 0.0;  ///< (resimulated - optimal) / optimal, objective
  double eta = 1.0;               ///< the objective's credit of returned energy
  double saving_trapezoid_percent = 0.0;       ///< 100 (trapezoid - optimal) / trapezoid
  double saving_best_trapezoid_percent = 0.0;  ///< 100 (best - optimal) / best
  double electronics_J = 0.0;     ///< electronics.power x the optimal duration
  std::vector<std::string> warnings;
  /// The wheel speeds of the optimum at its sample times (rad/s).
  std::vector<double> time_s, wheel_right_radps, wheel_left_radps;
  /// The trapezoid's and the optimum's simulated rows (for the figures).
  std::vector<Sample> trapezoid_rows, optimal_rows;
};

/// Where motion.duration was given (its file position, or "--set #N"), for located errors.
SourcePos locate_scenario_key(const std::optional<std::filesystem::path>& file,
                              const std::vector<std::string>& sets, const std::string& key);

/// Where a scenario key was given (file:line:col, or "--set #N"), for located refusals.
using KeyLocator = std::function<SourcePos(const std::string& key)>;

/// The limits and objective of the scenario as the optimizer takes them.
MinEnergyOptions min_energy_options(const Scenario& s);

/// One move of the scenario as the optimizer takes it.
struct PlannedMove {
  Move move;                  ///< the path, the target, the duration, the heading at its start
  double rest_s = 0.0;        ///< the rest before it (its start_time), s
  TrapezoidRequest request;   ///< as the scenario gave it
  std::string key;            ///< "motion" or "motion.moves[k]", for located errors
};

/// The moves of the scenario's [motion] (one trapezoid, or a sequence move by move, each heading
/// following the turns before it). Throws InputError for a scenario the optimizer does not take
/// (no trapezoid, no duration, inductance, Stribeck friction, a slope on a turn), at the key's
/// position by `locate` (at `where` without one).
std::vector<PlannedMove> scenario_moves(const Scenario& s, const SourcePos& where,
                                        const KeyLocator& locate = {});

/// The first move of scenario_moves.
Move scenario_move(const Scenario& s, const SourcePos& where, const KeyLocator& locate = {});

/// Runs the optimizer, the trapezoids and the re-simulation. Throws InputError at
/// `duration_pos` for an infeasible move (with the shortest feasible duration), and
/// OptimizeInterrupted when a signal stops a full-model run.
OptimizeRun optimize_scenario(const Scenario& s, const SourcePos& scenario_pos,
                              const SourcePos& duration_pos, const KeyLocator& locate = {});

/// summary.json of a run.
nlohmann::json optimize_summary_json(const Scenario& s, const OptimizeRun& r);

/// profile.csv: time_s,wheel_speed_right_radps,wheel_speed_left_radps.
std::string optimize_profile_csv(const OptimizeRun& r);

/// Writes profile.csv, summary.json and scenario.toml into `dir`, all committed together.
void write_optimize_outputs(const Scenario& s, const OptimizeRun& r,
                            const std::filesystem::path& dir);

/// Draws DIR/figures/optimize_{speed,voltage,power}.{svg,png}: the optimum against the
/// trapezoid. Throws PlotError if gnuplot is missing or fails.
void write_optimize_figures(const OptimizeRun& r, const std::filesystem::path& dir,
                            const std::string& gnuplot = "gnuplot");

/// The terminal summary.
std::string optimize_human_summary(const OptimizeRun& r);

}  // namespace ddmr
