// (DIR/path.csv, DIR/summary.json, DIR/timeseries.csv) => XyFigures => DIR/figures/
#include "ddmr/mission/mission_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr {

namespace fs = std::filesystem;

namespace {

/// Points kept per series: more than a figure's pixel columns.
constexpr std::size_t kMaxPoints = 3000;

/// The columns of timeseries.csv the figures need, read whole.
struct Rows {
  std::vector<double> leg, x, y, s, speed, power, time, soc;
};

Rows read_rows(const fs::path& file) {
  std::string why;
  const auto text = text::read_file(file, why);
  if (!text) throw InputError(SourcePos{file.string()}, "", "cannot read the time series (" + why + ")");
  Rows r;
  std::size_t b = 0;
  std::vector<std::string> header;
  std::map<std::string, std::size_t> col;
  std::uint32_t line = 0;
  std::vector<double> vals;
  while (b < text->size()) {
    std::size_t e = text->find('\n', b);
    if (e == std::string::npos) e = text->size();
    const std::string_view ln(text->data() + b, e - b);
    b = e + 1;
    ++line;
    if (ln.empty()) continue;
    const auto fields = text::split_csv_fields(ln);
    if (line == 1) {
      for (std::size_t i = 0; i < fields.size(); ++i) col[std::string(fields[i].first)] = i;
      for (const char* need : {"leg", "x_m", "y_m", "s_m", "speed_mps", "power_W", "time_s"})
        if (!col.count(need))
          throw InputError(SourcePos{file.string(), 1, 1}, need, "missing column",
                           "the columns of a mission's timeseries.csv");
      continue;
    }
    vals.assign(fields.size(), 0.0);
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (!text::parse_double(fields[i].first, vals[i]))
        throw InputError(SourcePos{file.string(), line, fields[i].second}, "", "not a number",
                         "a finite number", text::in_quotes(fields[i].first));
    auto at = [&](const char* name) { return vals.at(col.at(name)); };
    r.leg.push_back(at("leg"));
    r.x.push_back(at("x_m"));
    r.y.push_back(at("y_m"));
    r.s.push_back(at("s_m"));
    r.speed.push_back(at("speed_mps"));
    r.power.push_back(at("power_W"));
    r.time.push_back(at("time_s"));
    if (col.count("soc")) r.soc.push_back(at("soc"));
  }
  return r;
}

/// Every k-th of the indices [lo, hi), at most kMaxPoints, the last one kept.
std::vector<std::size_t> thin(std::size_t lo, std::size_t hi) {
  std::vector<std::size_t> v;
  if (hi <= lo) return v;
  const std::size_t step = std::max<std::size_t>(1, (hi - lo) / kMaxPoints);
  for (std::size_t i = lo; i < hi; i += step) v.push_back(i);
  if (v.back() != hi - 1) v.push_back(hi - 1);
  return v;
}

}  // namespace

std::vector<XyFigure> mission_figures(const MissionFolder& f) {
  if (!f.has_timeseries)
    throw InputError(SourcePos{f.dir.string()}, "", "no timeseries.csv to draw",
                     "a mission folder written without --summary-only",
                     "a folder written with --summary-only",
                     fmt::format("ddmr mission {} --out {} --plot writes the time series, the "
                                 "figures and report.html",
                                 f.summary["mission"].value("file", "MISSION.toml"), f.dir.string()));
  const Rows r = read_rows(f.dir / "timeseries.csv");
  std::vector<XyFigure> figs;
  // the map: each leg's planned path, then the driven trajectory leg by leg
  XyFigure map{"mission_map", "planned path and driven trajectory", "x (m)", "y (m)", "", {}, true};
  for (std::size_t i = 0; i < f.planned.size(); ++i) {
    XySeries s{fmt::format("leg[{}] planned", i), f.planned[i], false, false, false};
    s.line_type = static_cast<int>(i % 8) + 1;
    s.dashed = true;
    map.series.push_back(std::move(s));
  }
  // runs of rows of one leg, in order (a leg repeated in several rounds is one series)
  std::map<int, XySeries> driven;
  std::size_t lo = 0;
  while (lo < r.leg.size()) {
    std::size_t hi = lo;
    while (hi < r.leg.size() && r.leg[hi] == r.leg[lo]) ++hi;
    const int leg = static_cast<int>(r.leg[lo]);
    XySeries& s = driven[leg];
    s.title = fmt::format("leg[{}] driven", leg);
    s.line_type = leg % 8 + 1;
    for (std::size_t i : thin(lo, hi)) s.points.emplace_back(r.x[i], r.y[i]);
    lo = hi;
  }
  for (auto& [leg, s] : driven) map.series.push_back(std::move(s));
  figs.push_back(std::move(map));

  XyFigure sp{"mission_speed_power", "speed and bus power along the path", "s (m)", "speed (m/s)",
              "power (W)", {}, false};
  XySeries speed{"speed", {}, false, false, false}, power{"power", {}, true, false, false};
  for (std::size_t i : thin(0, r.s.size())) {
    speed.points.emplace_back(r.s[i], r.speed[i]);
    power.points.emplace_back(r.s[i], r.power[i]);
  }
  sp.series = {std::move(speed), std::move(power)};
  figs.push_back(std::move(sp));

  XyFigure bars{"mission_energy", "bus energy of each leg run", "leg run", "energy (J)", "", {}, false};
  XySeries b{"bus energy", {}, false, false, true};
  const nlohmann::json& legs = f.summary["legs"];
  for (std::size_t i = 0; i < legs.size(); ++i)
    b.points.emplace_back(static_cast<double>(i), legs[i]["bus_J"].get<double>());
  bars.series.push_back(std::move(b));
  figs.push_back(std::move(bars));

  if (!r.soc.empty()) {
    XyFigure soc{"mission_soc", "state of charge", "time (s)", "SoC", "", {}, false};
    XySeries s{"soc", {}, false, false, false};
    for (std::size_t i : thin(0, r.soc.size())) s.points.emplace_back(r.time[i], r.soc[i]);
    soc.series.push_back(std::move(s));
    figs.push_back(std::move(soc));
  }
  return figs;
}

std::vector<Figure> write_mission_figures(const fs::path& dir, const PlotOptions& options) {
  return write_xy_figures(dir, mission_figures(read_mission_folder(dir)), options);
}

}  // namespace ddmr
