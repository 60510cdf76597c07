// A mission's output folder read back (`ddmr plot DIR`, `ddmr mission --plot`): summary.json,
// legs.csv and path.csv, checked against each other, so that the figures and report.html are
// drawn from the files alone and a rerun of `ddmr plot` draws the same.
//
// (DIR/summary.json, DIR/legs.csv, DIR/path.csv) => MissionFolder
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace ddmr {

/// What a mission folder holds, as written.
struct MissionFolder {
  std::filesystem::path dir;
  nlohmann::json summary;                         ///< summary.json
  std::vector<std::string> leg_columns;           ///< legs.csv's header
  std::vector<std::vector<std::string>> leg_rows; ///< legs.csv's cells as written, one per leg run
  /// path.csv: each leg of the file's planned path, (x, y) in m, indexed by the leg.
  std::vector<std::vector<std::pair<double, double>>> planned;
  bool has_timeseries = false;                    ///< timeseries.csv is there (not --summary-only)
};

/// Reads and checks DIR. Throws InputError (FILE:LINE:COL where a line is at fault) for a missing
/// folder, a missing or malformed summary.json, legs.csv or path.csv, and files that disagree
/// (legs.csv's rows against summary.json's legs, path.csv's legs against mission.legs).
MissionFolder read_mission_folder(const std::filesystem::path& dir);

}  // namespace ddmr
