// Parameter sweeps: a base scenario, axes of values for any scenario key, every combination (grid)
// or the i-th values together (zip), run in parallel and written as one CSV row per run, in the
// same order whatever the number of threads or MPI ranks (docs/sweep.md).
//
//   base = "paper_trapezoid.toml"      # relative to the sweep file; omitted = the preset's default
//   mode = "grid"                      # or "zip"
//   [axes]
//   "payload.mass" = { from = 0.0, to = 20.0, count = 21 }
//   "input.right.amplitude" = [6.0, 9.0, 12.0]
//   "motor.resistance" = { uniform = [0.6, 0.8], count = 100, seed = 7 }
//
// Or a mission (docs/mission.md) as the base of every run: `mission = "delivery.toml"` instead of
// `base`, and axes of mission keys ("limits.max_speed", "leg[1].payload_mass",
// "limits.corner_radius") or robot keys; each row is then the whole mission.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// One axis: a scenario key and its values.
struct SweepAxis {
  enum class Kind {
    list,     ///< the values as written (numbers or strings)
    linspace, ///< {from, to, count}: count values, both ends included
    step,     ///< {from, to, step}: from, from + step, ... up to to (within 1e-9 of a step)
    uniform   ///< {uniform = [a, b], count, seed}: seeded uniform samples in [a, b)
  };
  std::string key;  ///< as written in the file (the CSV column name)
  Kind kind = Kind::list;
  std::vector<std::string> list;  ///< list: each value as --set text (strings TOML-quoted)
  std::vector<std::string> raw;   ///< list: each value as written (strings unquoted)
  double from = 0.0, to = 0.0, step = 0.0;
  std::uint64_t count = 0;
  std::uint64_t seed = 0;
  SourcePos pos;  ///< where the axis is in the sweep file

  /// Number of values.
  std::uint64_t size() const;
  /// The i-th value (i < size()) as a number, for numeric axes.
  double number(std::uint64_t i) const;
  /// The i-th value as --set text: the shortest decimal that reads back to the same double, or a
  /// TOML string.
  std::string text(std::uint64_t i) const;
  /// The i-th value as written into a CSV cell (strings without their quotes).
  std::string cell(std::uint64_t i) const;
};

/// Grid: every combination, the first axis varying slowest. Zip: the i-th value of every axis.
enum class SweepMode { grid, zip };

/// A sweep file, read and checked.
struct SweepSpec {
  std::string source;                        ///< the sweep file as given
  std::optional<std::filesystem::path> base; ///< the base scenario, resolved against the file
  /// The base mission (`mission = "..."`), resolved against the file; exclusive with `base`.
  std::optional<std::filesystem::path> mission;
  SweepMode mode = SweepMode::grid;
  std::vector<SweepAxis> axes;               ///< in file order
  /// `ddmr sweep --preset NAME`: the preset of the base scenario (wins over its `preset` key).
  std::optional<std::string> preset;
  /// `ddmr sweep --set KEY=VALUE`: applied to the base scenario (or mission) after its file,
  /// before each run's axis values (an axis of the same key wins), as `ddmr simulate --set` (or
  /// `ddmr mission --set`) applies them.
  std::vector<std::string> base_sets;
  /// Identifies the sweep: the file, the base scenario's contents, --preset and --set.
  std::string fingerprint;

  /// Number of runs: the product of the axis sizes (grid) or their common size (zip).
  std::uint64_t runs() const;
  /// The --set flags of run `index` (index < runs()).
  void run_sets(std::uint64_t index, std::vector<std::string>& sets) const;
  /// The values of run `index` as numbers, one per axis (numeric axes only).
  void run_values(std::uint64_t index, std::vector<double>& values) const;
  /// The value cells of run `index`, comma-separated, for its CSV row.
  std::string run_cells(std::uint64_t index) const;
};

/// Reads a sweep file. Throws InputError (file:line:col: key: problem) for a malformed file, an
/// unknown key, an empty axis, zipped axes of different lengths, a value of the wrong type, or a
/// value its scenario key does not accept (each listed value and each range's ends are checked
/// against the base scenario). Runs over 1e12 are refused. `preset` and `sets` (the command's
/// --preset and --set) apply to the base scenario, with load_scenario's messages for a bad one.
SweepSpec load_sweep(const std::filesystem::path& file,
                     const std::optional<std::string>& preset = std::nullopt,
                     const std::vector<std::string>& sets = {});

/// The header of sweep.csv: the axis keys, then the result columns.
std::string sweep_header(const SweepSpec& spec);

/// One numeric result column of sweep.csv (after the axis columns): the registry entry from which
/// the header, the row formatting and the finiteness check are made.
struct SweepColumn {
  const char* name;     ///< the header cell, its unit as suffix: net_J
  const char* unit;     ///< SI unit of the value: J, A, m, rad
  const char* meaning;  ///< one line for the documentation
  double (*value)(const SimulationResult& r);  ///< the value of an ok run
  /// Whether the run has this value (nullptr: every ok run has it); a run without it gets an
  /// empty cell, as the tracking columns of a voltage-driven run (no speed controller) do.
  bool (*has)(const SimulationResult& r) = nullptr;
};

/// The numeric result columns in CSV order (source_J ... cutoff_time_s after the tracking ones): net_J, drawn_J, returned_J, peak_current_A,
/// final_x_m, final_y_m, final_heading_rad, saturated_s, max_tracking_error_radps. The status
/// column follows them.
std::span<const SweepColumn> sweep_result_columns();

/// The last column: "ok", "saturated" (kSweepSaturatedStatus), or the cause of the failure.
inline constexpr const char* kSweepStatusColumn = "status";

/// The status of a run that finished but whose motors sat at the supply voltage for some time
/// (a motion run whose speed controller saturated, TrackingReport::saturated()): its numbers are
/// written, but the robot may not have followed the motion (see max_tracking_error_radps).
inline constexpr const char* kSweepSaturatedStatus = "saturated";

/// The header cells of the result columns, comma-separated: every numeric column, then status.
std::string sweep_result_header();

/// The result part of one CSV row (after the value cells): the numbers (shortest round-trip
/// decimals) and "ok" or "saturated", or one empty cell per number and the failure's cause. An ok run with a
/// non-finite number is written as failed ("non-finite result: NAME = nan"): never NaN in a row.
std::string sweep_result_cells(const SimulationResult& r);

/// How a sweep runs.
struct SweepOptions {
  unsigned threads = 0;       ///< workers per process; 0 = one per core
  bool resume = false;        ///< continue an interrupted sweep in the folder
  bool force = false;         ///< overwrite what the folder holds
  /// Draw a progress bar on stderr: runs done, percentage, rate and time left, redrawn twice a
  /// second whatever the block size.
  bool progress = false;
  std::uint64_t block = 0;    ///< runs per block (written together); 0 = automatic
  /// Stop cleanly on SIGINT / SIGTERM: no new run starts, and every finished run up to the first
  /// unfinished one is written to sweep.csv.part (what --resume continues after).
  bool handle_signals = true;
  /// Refuse a new sweep (not a resumed one) whose estimated wall time exceeds this (s), before
  /// anything is written: the time of up to 16 sample runs spread over the sweep, timed for at
  /// most 0.5 s, times the runs, over the workers. 0 = no estimate, no limit. `ddmr sweep` sets
  /// 3600 unless --force.
  double max_estimated_s = 0.0;
  /// Resolve every run from the scenario text (ScenarioTemplate), even when every axis is a plain
  /// numeric key that could be set directly (NumericOverride): the reference the fast path is
  /// tested against.
  bool reparse = false;
};

/// What a sweep did.
struct SweepReport {
  std::uint64_t runs = 0;          ///< rows in sweep.csv when done (all of them, if completed)
  std::uint64_t failed = 0;        ///< rows of this session that failed (not ok, not saturated)
  std::uint64_t saturated = 0;     ///< rows of this session whose status is "saturated"
  std::uint64_t resumed_from = 0;  ///< rows that were already there
  double seconds = 0.0;            ///< wall time of this session
  double estimated_s = 0.0;        ///< the estimated wall time (s), if one was made (rank 0)
  bool interrupted = false;        ///< stopped by a signal; sweep.csv.part holds the rows so far
  int signal = 0;                  ///< the signal that stopped it (SIGINT, SIGTERM), or 0
  int processes = 1;               ///< MPI ranks (1 without MPI)
  unsigned threads = 1;            ///< workers per process
};

/// Runs the sweep into DIR: rows stream to DIR/sweep.csv.part, which becomes DIR/sweep.csv when
/// every run is done; DIR/sweep.json records the sweep's fingerprint (for resuming). An existing
/// sweep.csv is refused unless `force`; an interrupted one (sweep.csv.part) is continued with
/// `resume` (after checking it is the same sweep) or refused. Throws InputError for folder
/// problems (exit 2). Under MPI (built with DDMR_MPI and started by mpirun) every rank takes its
/// share of each block and rank 0 writes the same file.
SweepReport run_sweep(const SweepSpec& spec, const std::filesystem::path& dir,
                      const SweepOptions& options);

/// True when this process was started by an MPI launcher with more than one rank and ddmr was
/// built with MPI.
bool sweep_under_mpi();

}  // namespace ddmr
