// report.html of a mission folder (`ddmr mission --plot`, `ddmr plot DIR`, docs/mission.md): one
// self-contained page in the style of the run reports (report/report.hpp) with the mission's
// warnings and path notes at the top, its totals, the legs table (legs.csv as written), the
// planned legs, the figures inline and the robot as resolved. Drawn from the folder's files alone.
//
// (DIR/summary.json, legs.csv, path.csv, timeseries.csv, scenario.toml) => DIR/figures/, DIR/report.html
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "ddmr/report/plot.hpp"
#include "ddmr/report/report.hpp"

namespace ddmr {

/// The warnings of a mission's summary.json, in this order: "saturation" when totals.saturated_s
/// > 0 (the motors sat at the voltage available: the robot did not follow the plans there),
/// "current_limit" when a leg's current_limited_s > 0, then each of its `warnings` as written
/// (kind "mission").
std::vector<RunWarning> mission_warnings(const nlohmann::json& summary);

/// Reads DIR (read_mission_folder), draws its figures (write_mission_figures) and writes
/// DIR/report.html atomically; returns its path. Throws InputError for a missing or malformed
/// folder, or one written with --summary-only (no timeseries.csv); PlotError if gnuplot is
/// missing or fails. Nothing is written when the folder is refused.
std::filesystem::path write_mission_report(const std::filesystem::path& dir,
                                           const PlotOptions& options = {});

}  // namespace ddmr
