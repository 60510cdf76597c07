// Driving gnuplot (docs/design.md, "Figures"): each figure's reduced data and script are written
// under temporary names, gnuplot draws its SVG and PNG, a few processes at a time, and the files
// are renamed into place only when both images exist.
//   (scripts, data) => (NAME.svg, NAME.png, NAME.dat, NAME.gp, index entries)
// Internal to the report layer.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ddmr/report/plot.hpp"

namespace ddmr::plot_detail {

namespace fs = std::filesystem;
using nlohmann::json;

/// A gnuplot double-quoted string (backslash and quote escaped).
std::string gp_quote(const std::string& s);

/// Where the files of one figure are written before they are renamed into place.
struct FigureFiles {
  std::string name, title;
  fs::path dir;
  std::string tmp_suffix;
  fs::path final_path(const std::string& ext) const { return dir / (name + ext); }
  std::string tmp_name(const std::string& ext) const { return "." + name + ext + tmp_suffix; }
  fs::path tmp_path(const std::string& ext) const { return dir / tmp_name(ext); }
};

/// A figure ready to run: its script and data, and the files it will produce.
struct PendingFigure {
  FigureFiles files;
  std::string script, data;
};

/// Runs gnuplot on every pending figure, `o.jobs` at a time; returns their index.json entries in
/// order. Throws PlotError if gnuplot is missing or fails, and leaves no temporary file behind.
std::vector<json> run_all(const PlotOptions& o, std::vector<PendingFigure>& figs);

}  // namespace ddmr::plot_detail
