// The sweep's files (docs/sweep.md, "Output" and "Files, resuming and interrupts"): the rows of
// sweep.csv formatted from the result-column registry, the folder checks that refuse, start over
// or resume, sweep.csv.part written block by block, then synced and renamed to sweep.csv.
//   (rows of a block) => DIR/sweep.csv.part => DIR/sweep.csv, DIR/sweep.json
// Internal to the sweep layer.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "ddmr/sweep/sweep.hpp"
#include "mission_runs.hpp"

namespace ddmr::sweep_detail {

namespace fs = std::filesystem;

/// A whole input file (the sweep file, the base scenario, sweep.json) through text::read_file;
/// throws InputError "cannot open WHAT (why)" naming the file.
std::string read_input(const fs::path& p, const std::string& what);

/// A CSV cell: quoted when it holds a comma, a quote or a line break (a line break becomes a
/// blank, so that a row stays one line).
std::string csv_cell(std::string_view s);

/// The result part of one row and whether its status is ok.
struct ResultCells {
  std::string text;  ///< the cells after the axis cells, comma-separated
  bool ok = false;   ///< status is "ok" or "saturated" (the run finished; its numbers are written)
  bool saturated = false;  ///< status is "saturated"
};

/// One column of a mission sweep after the result columns (docs/sweep.md, "Missions").
struct MissionColumn {
  const char* name;     ///< the header cell: distance_m
  const char* unit;     ///< SI unit of the value
  const char* meaning;  ///< one line for the documentation
  double (*value)(const MissionTotals& m);
  bool (*has)(const MissionTotals& m) = nullptr;  ///< nullptr: every finished mission has it
};

/// The mission columns in CSV order: between the result columns and status.
std::span<const MissionColumn> mission_columns();

/// The result cells of a run, from the registry (sweep_result_columns()): the numbers and "ok"
/// or "saturated", or empty numbers and the cause. An ok run with a non-finite number is written as failed.
/// With `mission` (a mission sweep), its columns come between the numbers and the status.
ResultCells result_cells(const SimulationResult& r, const MissionTotals* mission = nullptr);

/// sweep.csv.part of DIR: opened on rank 0 after the folder checks, appended block by block,
/// then synced and renamed to sweep.csv.
class SweepOutput {
 public:
  /// The files of DIR (nothing is opened yet).
  explicit SweepOutput(const fs::path& dir);
  ~SweepOutput();  ///< closes the file if finish() was not reached (the rows stay in .part)
  SweepOutput(const SweepOutput&) = delete;
  SweepOutput& operator=(const SweepOutput&) = delete;

  /// Checks the folder against the options: an existing sweep.csv is refused unless `force` (or,
  /// with `resume` and the same fingerprint, complete: returns `total`); an existing .part is
  /// refused unless `resume` (same fingerprint and header: continues after its complete rows,
  /// a torn last row cut off) or `force`. Writes sweep.json and opens the .part when runs remain.
  /// Returns the first run to compute. Throws InputError for a refusal or a folder problem.
  std::uint64_t open(const SweepSpec& spec, const SweepOptions& options, std::uint64_t total);

  /// open() in two steps: check() does the folder checks (and, with `force`, removes the old
  /// outputs) and returns the first run to compute; create(start) then writes sweep.json and
  /// opens the .part when runs remain. Between them nothing of the sweep is written yet.
  std::uint64_t check(const SweepSpec& spec, const SweepOptions& options, std::uint64_t total);
  /// The second step of open(): see check().
  void create(const SweepSpec& spec, std::uint64_t start, std::uint64_t total);

  /// Appends rows and flushes them; false if the write failed (the sweep should stop).
  bool append(const std::string& rows);

  /// Syncs and closes the .part, and renames it to sweep.csv when `complete`. Throws InputError
  /// if a write failed (disk full) or the rename does.
  void finish(bool complete);

 private:
  fs::path csv_, part_, meta_;
  std::FILE* out_ = nullptr;
  bool write_failed_ = false;
};

}  // namespace ddmr::sweep_detail
