#include "ddmr/report/xy_plot.hpp"

#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>

#include "ddmr/io/atomic_file.hpp"
#include "figure_specs.hpp"
#include "gnuplot.hpp"

namespace ddmr {

using plot_detail::FigureFiles;
using plot_detail::PendingFigure;
using plot_detail::gp_quote;

namespace {

PendingFigure xy_pending(const PlotOptions& o, const FigureFiles& ff, const XyFigure& f) {
  PendingFigure pf{ff, {}, {}};
  std::string& s = pf.script;
  s = plot_detail::figure_preamble(o, ff);
  s += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\n", gp_quote(f.title),
                   gp_quote(f.xlabel), gp_quote(f.ylabel));
  bool any_y2 = false;
  for (const XySeries& x : f.series) any_y2 = any_y2 || x.y2;
  if (any_y2) s += fmt::format("set y2label {}\nset y2tics\nset ytics nomirror\n", gp_quote(f.y2label));
  if (f.equal_scale) s += "set size ratio -1\n";
  for (const XySeries& x : f.series)
    if (x.boxes) {
      s += "set boxwidth 0.6\n";
      // bars start at 0 (their length is the value)
      if (std::all_of(x.points.begin(), x.points.end(), [](const auto& p) { return p.second >= 0.0; }))
        s += "set yrange [0:*]\n";
    }
  std::string plot = "plot ";
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const XySeries& x = f.series[i];
    // one gnuplot index block per series (two blank lines apart)
    pf.data += "# " + x.title + "\n";
    for (const auto& [a, b] : x.points) pf.data += fmt::format("{:.10g} {:.10g}\n", a, b);
    pf.data += "\n\n";
    if (i) plot += ", ";
    plot += fmt::format("datafile index {} using 1:2 {} lt {}{} axes {} title {}", i,
                        x.boxes         ? "with boxes fs solid 0.5 border"
                        : x.points_only ? "with points pt 7 ps 0.6"
                                        : "with lines",
                        x.line_type > 0 ? x.line_type : static_cast<int>(i) + 1,
                        x.line_type > 0 ? (x.dashed ? " dt 2" : " dt 1") : "",
                        x.y2 ? "x1y2" : "x1y1", gp_quote(x.title));
  }
  s += plot + "\n";
  s += plot_detail::figure_postamble(o);
  return pf;
}

}  // namespace

std::vector<Figure> write_xy_figures(const std::filesystem::path& dir,
                                     const std::vector<XyFigure>& figures,
                                     const PlotOptions& options) {
  const std::filesystem::path fig_dir = dir / "figures";
  prepare_output_dir(fig_dir);
  const std::string suffix = fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  std::vector<PendingFigure> pending;
  for (const XyFigure& f : figures)
    pending.push_back(xy_pending(options, {f.name, f.title, fig_dir, suffix}, f));
  const std::vector<nlohmann::json> entries = plot_detail::run_all(options, pending);
  const nlohmann::json index = {{"run", dir.filename().string()}, {"figures", entries}};
  write_file_atomic(fig_dir / "index.json", index.dump(2) + "\n");
  std::vector<Figure> out;
  for (const PendingFigure& p : pending) {
    out.push_back({p.files.name, p.files.title, p.files.final_path(".svg"),
                   p.files.final_path(".png"), p.files.final_path(".dat")});
  }
  return out;
}

}  // namespace ddmr
