// Figures of `ddmr optimize` (optimize_run.hpp): speed, voltage and power of the optimum against
// the scenario's trapezoid, each drawn by gnuplot into DIR/figures/ (SVG and PNG), written under
// temporary names and renamed into place only when gnuplot succeeded.
//
// (optimal rows, trapezoid rows) => (optimize_speed, optimize_voltage, optimize_power .svg/.png)
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "ddmr/io/atomic_file.hpp"
#include "ddmr/optimize/optimize_run.hpp"
#include "ddmr/report/plot.hpp"

namespace ddmr {

namespace fs = std::filesystem;

namespace {

struct FigureSpec {
  const char* name;
  const char* ylabel;
  double Sample::*right;
  double Sample::*left;  ///< nullptr: one series per profile
};

/// The data file: time, then right and left (or one) column of each profile, one block each.
std::string figure_data(const OptimizeRun& r, const FigureSpec& f) {
  std::string out;
  for (const std::vector<Sample>* rows : {&r.optimal_rows, &r.trapezoid_rows}) {
    // at most ~2000 rows per profile: a figure needs no more
    const std::size_t step = std::max<std::size_t>(1, rows->size() / 2000);
    for (std::size_t k = 0; k < rows->size(); k += step) {
      const Sample& s = (*rows)[k];
      out += fmt::format("{:.9g} {:.9g}", s.time_s, s.*f.right);
      if (f.left) out += fmt::format(" {:.9g}", s.*f.left);
      out += "\n";
    }
    out += "\n\n";
  }
  return out;
}

}  // namespace

void write_optimize_figures(const OptimizeRun& r, const fs::path& dir, const std::string& gnuplot) {
  const fs::path figs = dir / "figures";
  std::error_code ec;
  fs::create_directories(figs, ec);
  if (ec) throw PlotError("cannot create " + figs.string() + ": " + ec.message());
  const FigureSpec specs[] = {
      {"optimize_speed", "wheel speed (rad/s)", &Sample::wheel_speed_right_radps,
       &Sample::wheel_speed_left_radps},
      {"optimize_voltage", "voltage (V)", &Sample::voltage_right_V, &Sample::voltage_left_V},
      {"optimize_power", "bus power P_R + P_L (W)", &Sample::power_W, nullptr},
  };
  for (const FigureSpec& f : specs) {
    const fs::path dat = figs / (std::string(f.name) + ".dat");
    const fs::path tmp_svg = figs / ("." + std::string(f.name) + ".svg.tmp");
    const fs::path tmp_png = figs / ("." + std::string(f.name) + ".png.tmp");
    write_file_atomic(dat, figure_data(r, f));
    std::string gp = fmt::format(
        "set datafile separator whitespace\nset grid\nset key top right\n"
        "set xlabel 'time (s)'\nset ylabel '{}'\n",
        f.ylabel);
    std::string plot;
    if (f.left) {
      plot = fmt::format(
          "plot '{0}' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'optimal, right', "
          "'{0}' index 0 using 1:3 with lines lw 2 dt 2 lc rgb '#1f77b4' title 'optimal, left', "
          "'{0}' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'trapezoid, right', "
          "'{0}' index 1 using 1:3 with lines lw 2 dt 2 lc rgb '#d62728' title 'trapezoid, left'\n",
          dat.string());
    } else {
      plot = fmt::format(
          "plot '{0}' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'optimal', "
          "'{0}' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'trapezoid'\n",
          dat.string());
    }
    const std::string script =
        gp + fmt::format("set terminal svg size 1000,560 dynamic\nset output '{}'\n", tmp_svg.string()) +
        plot + fmt::format("set terminal pngcairo size 1000,560\nset output '{}'\n", tmp_png.string()) +
        plot;
    const fs::path gpf = figs / (std::string(f.name) + ".gp");
    write_file_atomic(gpf, script);
    const std::string cmd = fmt::format("'{}' '{}' 2>/dev/null", gnuplot, gpf.string());
    const int rc = std::system(cmd.c_str());
    if (rc != 0 || !fs::exists(tmp_svg) || !fs::exists(tmp_png)) {
      fs::remove(tmp_svg, ec);
      fs::remove(tmp_png, ec);
      throw PlotError(fmt::format("gnuplot failed on figure {} (exit {}); is gnuplot installed? "
                                  "run scripts/install-deps.sh (Debian package gnuplot-nox)",
                                  f.name, rc));
    }
    fs::rename(tmp_svg, figs / (std::string(f.name) + ".svg"));
    fs::rename(tmp_png, figs / (std::string(f.name) + ".png"));
  }
}

}  // namespace ddmr
