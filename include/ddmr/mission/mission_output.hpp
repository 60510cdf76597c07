// Outputs of a mission: timeseries.csv (the run's columns, then leg, s_m, cross_track_m,
// heading_error_rad, then the battery's), legs.csv (one row per leg run), path.csv (the planned
// paths), summary.json (totals, legs, warnings, path notes) and scenario.toml (the robot as
// resolved), each written whole or not at all (io/atomic_file.hpp).
//
// (MissionSpec, MissionResult) => (files in DIR)
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ddmr/io/atomic_file.hpp"
#include "ddmr/mission/mission.hpp"

namespace ddmr {

/// The columns timeseries.csv of a mission adds after kSampleColumns (before the battery's).
inline constexpr std::array<std::string_view, 4> kMissionPathColumns = {
    "leg", "s_m", "cross_track_m", "heading_error_rad"};

/// The columns of legs.csv, in file order (soc_end only with a battery).
inline constexpr std::array<std::string_view, 12> kLegColumns = {
    "leg",           "distance_m",     "duration_s",        "net_J",
    "drawn_J",       "returned_J",     "energy_per_m_J",    "cross_track_rms_m",
    "cross_track_max_m", "peak_current_A", "saturated_s",   "soc_end"};

/// The columns of path.csv: each leg's planned path as points (the leg's index in the file, from 0).
inline constexpr std::array<std::string_view, 3> kPathColumns = {"leg", "x_m", "y_m"};

/// The arc length between two points of a leg in path.csv, at most, m (a pixel of the map of a
/// 20 m mission is about 2 cm).
inline constexpr double kPathCsvSpacing = 0.02;

/// path.csv: every leg of the file once (the rounds repeat the same plans), its planned path from
/// its start to its end at points at most kPathCsvSpacing apart along it, both ends included.
std::string path_csv(const MissionSpec& mission);

/// The header line of a mission's timeseries.csv.
std::string mission_timeseries_header(bool with_battery);

/// Streams a mission's rows into PATH (timeseries.csv); the file appears on commit().
class MissionCsvWriter final : public MissionSink {
 public:
  MissionCsvWriter(const std::filesystem::path& path, bool with_battery);
  void on_row(const MissionRow& row) override;
  void commit();

 private:
  void flush_buffer();
  AtomicFile file_;
  std::string buffer_;
  bool with_battery_ = false;
};

/// A leg's energy per metre, J/m: the bus energy (motors, driver, electronics, brake) over the
/// distance driven; nullopt for a leg that drove less than 1 mm (a turn in place, a stop).
std::optional<double> energy_per_m(const LegResult& leg);

/// legs.csv: one row per leg run, kLegColumns.
std::string legs_csv(const MissionResult& result, bool with_battery);

/// summary.json: ddmr_version, mission (file, legs, repeat, until), totals, legs, warnings,
/// path_notes, and the robot as resolved.
nlohmann::json mission_summary_json(const MissionSpec& mission, const MissionResult& result);

/// Writes DIR/legs.csv, DIR/path.csv, DIR/summary.json and DIR/scenario.toml (the robot)
/// atomically, and commits `timeseries` (if given) with them.
void write_mission_outputs(const MissionSpec& mission, const MissionResult& result,
                           const std::filesystem::path& dir, MissionCsvWriter* timeseries = nullptr);

/// Runs the mission and writes its outputs to DIR (timeseries.csv unless !write_timeseries). A run
/// that fails or is interrupted writes nothing (earlier outputs stay) and is returned as it is.
MissionResult run_mission_to_dir(const MissionSpec& mission, const std::filesystem::path& dir,
                                 bool write_timeseries = true);

/// A few lines for the terminal: the totals and one line per leg.
std::string mission_human_summary(const MissionSpec& mission, const MissionResult& result);

}  // namespace ddmr
