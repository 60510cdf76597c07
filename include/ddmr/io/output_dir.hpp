// The one policy of every command's output folder (--out):
//
//   - an absent or empty folder, or one that holds the same command's outputs, is taken: a rerun
//     replaces that command's files, and after it succeeds the files of the earlier run that this
//     one did not write (the figures folder, report.html, a time series) are removed;
//   - a folder that holds another command's outputs (`ddmr compare`'s in a `ddmr simulate` run's
//     folder, say) is refused, unless `force`: then that command's files are removed once the new
//     run has succeeded, so that the folder never holds a mix of two runs.
//
// Other files (a robot.toml the user keeps there) are left alone. A run that fails leaves the
// folder as it was (the files are written atomically, atomic_file.hpp).
#pragma once

#include <filesystem>
#include <string_view>
#include <vector>

namespace ddmr {

/// The command whose outputs a folder holds.
enum class OutputKind { none, simulate, compare, reproduce, sweep, endurance, optimize, fit,
                        mission };

/// The command's name as the CLI spells it ("simulate", ...; "none").
std::string_view output_kind_name(OutputKind k);

/// What `dir` holds, from its files: checks.json (reproduce), sweep.csv, sweep.csv.part or
/// sweep.json (sweep), endurance.json (endurance), fit.json (fit), legs.csv (mission), summary.json with `models` (compare), with
/// `optimal` (optimize) or without either (simulate); none otherwise.
OutputKind output_kind(const std::filesystem::path& dir);

/// Refuses `dir` (InputError, exit 2) when it holds another command's outputs and `force` is
/// false; creates nothing.
void claim_output_dir(const std::filesystem::path& dir, OutputKind mine, bool force);

/// After a run of `mine` committed its files: removes the outputs of the command that was there
/// `before` (output_kind before the run), the figures folder and report.html, except what `mine`
/// writes (without timeseries.csv when `wrote_timeseries` is false, as --summary-only): an
/// earlier run's figures, a time series a summary-only rerun did not write, or (after --force)
/// another command's files. A fit's tables fit_N.csv go with it (all of them when another command
/// replaces a fit; those above `fit_tables` when a fit of fewer files replaces one of more).
void remove_stale_outputs(const std::filesystem::path& dir, OutputKind before, OutputKind mine,
                          bool wrote_timeseries = true, std::size_t fit_tables = 0);

}  // namespace ddmr
