// Figures of a mission (`ddmr mission --plot`, `ddmr plot DIR`, docs/mission.md): the planned
// paths and the driven trajectory on one equal-scale map, legs coloured; speed and power along s;
// the energy of each leg as bars; the state of charge with a battery. Drawn by gnuplot
// (report/xy_plot.hpp) into DIR/figures/ with index.json, from the folder's files alone.
//
// (DIR/path.csv, DIR/summary.json, DIR/timeseries.csv) => (DIR/figures/mission_*.{svg,png,dat,gp})
#pragma once

#include <filesystem>
#include <vector>

#include "ddmr/mission/mission_folder.hpp"
#include "ddmr/report/xy_plot.hpp"

namespace ddmr {

/// The figures' data: the planned paths (path.csv), the legs' bus energies (summary.json) and the
/// rows of DIR/timeseries.csv. Throws InputError for a folder without timeseries.csv (written with
/// --summary-only) or a malformed one.
std::vector<XyFigure> mission_figures(const MissionFolder& folder);

/// Reads DIR (read_mission_folder) and draws its figures into DIR/figures/. Throws InputError for
/// a missing or malformed folder, PlotError if gnuplot is missing or fails.
std::vector<Figure> write_mission_figures(const std::filesystem::path& dir,
                                          const PlotOptions& options = {});

}  // namespace ddmr
