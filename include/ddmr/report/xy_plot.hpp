// Figures of y against x (not time): the motor's characteristic (`ddmr motor --plot`) and a fit's
// measured-against-fitted and residual plots (`ddmr fit --plot`), drawn by gnuplot in the style
// of the run figures (docs/figures.md) into DIR/figures/, with DIR/figures/index.json.
//
// (named series of (x, y) points) => (DIR/figures/NAME.{svg,png,dat,gp}, index.json)
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ddmr/report/plot.hpp"

namespace ddmr {

/// One curve or point set of an xy figure.
struct XySeries {
  std::string title;                            ///< legend entry (gnuplot enhanced text)
  std::vector<std::pair<double, double>> points;  ///< (x, y), drawn in this order
  bool y2 = false;                              ///< against the right-hand axis
  bool points_only = false;                     ///< markers, not a line (measured data)
  bool boxes = false;                           ///< bars centred on x (energy per leg)
  /// gnuplot line type (colour); 0 = the series' number. When given, the line is solid, or
  /// dashed with `dashed` (a plan beside what was driven).
  int line_type = 0;
  bool dashed = false;
};

/// One xy figure.
struct XyFigure {
  std::string name;    ///< file name stem, e.g. "motor_speed_current"
  std::string title;   ///< caption line
  std::string xlabel, ylabel, y2label;
  std::vector<XySeries> series;
  bool equal_scale = false;  ///< one unit as long on both axes (a map)
};

/// Draws the figures into DIR/figures/ and writes its index.json (each figure's files all appear,
/// or none do). Throws PlotError if gnuplot is missing or fails.
std::vector<Figure> write_xy_figures(const std::filesystem::path& dir,
                                     const std::vector<XyFigure>& figures,
                                     const PlotOptions& options = {});

}  // namespace ddmr
