// Figures of a run (docs/figures.md): ddmr reads an output folder (timeseries.csv, summary.json),
// reduces every series to what a pixel column can show, and has gnuplot draw SVG and PNG files
// into DIR/figures/.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ddmr/report/reduce.hpp"

namespace ddmr {

/// Figure size and the gnuplot program to run.
struct PlotOptions {
  int width_px = 1200;              ///< width of every figure, SVG and PNG
  int height_px = 700;              ///< height of every figure, SVG and PNG
  std::string gnuplot = "gnuplot";  ///< the program, looked up on PATH when it has no '/'
  int jobs = 2;                     ///< gnuplot processes run at the same time; > 1 also
                                    ///< reads a large timeseries.csv in two threads
  std::size_t split_min_bytes = 32u << 20;  ///< a CSV at least this large is read in two halves
};

/// gnuplot is missing or failed; the message says which figure and why (the CLI exits 1).
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What kind of output folder a folder is.
enum class RunKind {
  simulate,   ///< timeseries.csv with the columns of `ddmr simulate`
  compare,    ///< timeseries.csv with power_MODEL_W / energy_MODEL_J columns of `ddmr compare`
  reproduce,  ///< checks.json and one simulate folder per paper test
  endurance,  ///< endurance.json and cycles.csv of `ddmr endurance` (docs/endurance.md)
};

/// The kind of the folder, from its files and the CSV header. Throws InputError if it is none.
RunKind detect_run_kind(const std::filesystem::path& dir);

/// One drawn figure.
struct Figure {
  std::string name;            ///< stable name: trajectory, power, compare_energy, ...
  std::string title;           ///< one line for a caption
  std::filesystem::path svg;   ///< DIR/figures/NAME.svg
  std::filesystem::path png;   ///< DIR/figures/NAME.png
  std::filesystem::path data;  ///< DIR/figures/NAME.dat, the reduced data gnuplot drew
};

/// Draws every figure the folder's columns allow into DIR/figures/ (NAME.svg, NAME.png, NAME.dat,
/// NAME.gp and index.json; each figure's files all appear, or none do); for a reproduce folder,
/// into each run's folder. Throws InputError for a missing folder or a malformed CSV or JSON (with
/// file and line), PlotError if gnuplot is missing or fails.
std::vector<Figure> write_figures(const std::filesystem::path& dir, const PlotOptions& options = {});

/// The figures listed in RUN_DIR/figures/index.json (as write_figures left them), in order.
std::vector<Figure> read_figure_index(const std::filesystem::path& run_dir);

}  // namespace ddmr
