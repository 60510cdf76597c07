// Measured data for `ddmr fit` (docs/fit.md, "Data files"): a CSV file with a header of named
// columns, the unit in each name as in timeseries.csv. Two kinds:
//
//   time series    time_s, voltage_right_V, voltage_left_V and the measured outputs (any of
//                  current_right_A, current_left_A, wheel_speed_right_radps, wheel_speed_left_radps,
//                  power_W, power_right_W, power_left_W, speed_mps, yaw_rate_radps, x_m, y_m,
//                  heading_rad); the voltages drive the model
//   steady state   speed_mps with power_W (bus power of a straight drive, electronics included),
//                  or wheel_speed_radps with current_A (one motor's current)
//
// Every value is checked with its file, line and column: a missing column, a column whose unit
// cannot be told (`current`, `speed`), a repeated column, a value that is not a finite number, a
// row of the wrong length, times not strictly increasing.
//
// (CSV text) => (MeasuredData: named columns of values, with the line of each row)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ddmr {

/// What a data file measures.
enum class DataKind {
  timeseries,      ///< a log driven by its measured voltages
  steady_power,    ///< (speed_mps, power_W) points of a straight drive at constant speed
  steady_current,  ///< (wheel_speed_radps, current_A) points of one motor at constant speed
};

/// One data file, read and checked.
struct MeasuredData {
  std::string file;                          ///< as named in messages
  DataKind kind = DataKind::timeseries;
  std::vector<std::string> columns;          ///< header names, in file order
  std::vector<std::vector<double>> values;   ///< values[c][row]
  std::vector<std::uint32_t> lines;          ///< 1-based line of each row

  /// The index of a column, or -1.
  int column(std::string_view name) const;
  std::size_t rows() const { return lines.size(); }
  /// The columns the fit compares with the model (all but the inputs: time and voltages, or
  /// the steady state's speed).
  std::vector<std::string> output_columns() const;
};

/// The columns a time-series file may hold (timeseries.csv's names), inputs first.
const std::vector<std::string>& timeseries_data_columns();

/// Parses a data file's text; `display` names it in messages. Throws InputError.
MeasuredData parse_measured_data(std::string_view text, const std::string& display);

/// Reads and parses a data file. Throws InputError (a missing file: FILE:0:0).
MeasuredData read_measured_data(const std::filesystem::path& path);

}  // namespace ddmr
