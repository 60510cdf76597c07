// Figures of a mission (`ddmr mission --plot`, docs/mission.md): the planned paths and the driven
// trajectory on one equal-scale map, legs coloured; speed and power along s; the energy of each
// leg as bars; the state of charge with a battery. Drawn by gnuplot (report/xy_plot.hpp) into
// DIR/figures/ with index.json.
//
// (MissionSpec, MissionResult, DIR/timeseries.csv) => (DIR/figures/mission_*.{svg,png,dat,gp})
#pragma once

#include <filesystem>
#include <vector>

#include "ddmr/mission/mission.hpp"
#include "ddmr/report/xy_plot.hpp"

namespace ddmr {

/// The figures' data: from the plans, the legs and the rows of DIR/timeseries.csv.
std::vector<XyFigure> mission_figures(const MissionSpec& mission, const MissionResult& result,
                                      const std::filesystem::path& dir);

/// Draws them into DIR/figures/. Throws InputError for a missing or malformed timeseries.csv,
/// PlotError if gnuplot is missing or fails.
std::vector<Figure> write_mission_figures(const MissionSpec& mission, const MissionResult& result,
                                          const std::filesystem::path& dir);

}  // namespace ddmr
