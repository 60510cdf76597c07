// The figure set (docs/figures.md, "The figure set"): which series each time plot draws, and the
// gnuplot script and data of every figure: time plots, the trajectory on equal scales and the
// energy breakdown.
//   (reduced series, path, summary.json) => (gnuplot script, data) per figure
// Internal to the report layer.
#pragma once

#include <string>
#include <vector>

#include "csv_reader.hpp"
#include "ddmr/report/plot.hpp"
#include "ddmr/report/reduce.hpp"
#include "gnuplot.hpp"

namespace ddmr::plot_detail {

/// One series of a time plot.
struct SeriesSpec {
  std::string column;  ///< a CSV column or a derived one
  std::string title;   ///< its legend entry
  bool y2 = false;     ///< drawn against the right-hand axis
};

/// One time plot: its name, title, axis labels and series.
struct TimeFigureSpec {
  std::string name, title, ylabel, y2label;
  std::vector<SeriesSpec> series;
};

/// The derived columns computed while reading.
constexpr const char* kLinRight = "wheel_linear_speed_right_mps";
constexpr const char* kLinLeft = "wheel_linear_speed_left_mps";
constexpr const char* kDrawn = "energy_drawn_J";
constexpr const char* kReturned = "energy_returned_J";

/// The opening of every figure's script: terminal, colours, grid, key (the run figures' style).
std::string figure_preamble(const PlotOptions& o, const FigureFiles& f);
/// The closing of every figure's script: the PNG redraw and the axes report.
std::string figure_postamble(const PlotOptions& o);

/// The time plots a run can have; `models` are the energy models of a compare run (or none).
std::vector<TimeFigureSpec> time_figure_specs(const std::vector<std::string>& models);

/// A time plot of the reduced series (one per spec.series entry) over [t0, t1] s.
PendingFigure time_figure(const PlotOptions& o, const FigureFiles& ff, const TimeFigureSpec& spec,
                          const std::vector<std::vector<ReducedPoint>>& series, double t0,
                          double t1);

/// Stacked bars from summary.json's energy.*: energy in against where it went, with the balance
/// residual in the title.
PendingFigure breakdown_figure(const PlotOptions& o, const FigureFiles& ff, const json& summary);

/// Padded ranges of the plane with the aspect of the plot area, so equal scales fill the figure.
struct PlaneRange {
  double x0, x1, y0, y1;
};

/// The plane range (m) for a path within [xmin, xmax] x [ymin, ymax].
PlaneRange plane_range(double xmin, double xmax, double ymin, double ymax, const PlotOptions& o);

/// The path of the centre on equal scales over range r, start and end marked (times t0, t1 s).
PendingFigure trajectory_figure(const PlotOptions& o, const FigureFiles& ff,
                                const std::vector<PathPoint>& path, const PlaneRange& r,
                                double t0, double t1);

}  // namespace ddmr::plot_detail
