// Path files: the waypoints of a mission path as CSV, one point a line (docs/paths.md, "Path
// files").
//
//   # comments and blank lines are skipped
//   x_m,y_m        <- optional header; if given, exactly these names in this order
//   0.0,0.0
//   2.5,0.0
//
// Every value must be a finite number; two consecutive points closer than 1e-9 m are refused
// (path_from_waypoints would refuse them without a position). Errors are InputError with the
// file, line and column.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ddmr {

/// The points (x, y) in m of path-file text; `display` names the file in messages.
std::vector<std::array<double, 2>> parse_path_csv(std::string_view text,
                                                  const std::string& display);

/// Reads a path file (through text::read_file: a regular file of at most 256 MiB) and parses it.
std::vector<std::array<double, 2>> read_path_csv(const std::filesystem::path& path,
                                                 const std::string& display);

}  // namespace ddmr
