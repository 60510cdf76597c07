// Figures of an output folder, assembled (docs/figures.md): which figures its columns allow, one
// pass over timeseries.csv that reduces every series (two threads for a large file), a second pass
// for the path, then gnuplot and index.json.
//   (timeseries.csv, summary.json) => (DIR/figures/NAME.{svg,png,dat,gp}, index.json)
// The CSV reader is csv_reader.*, the figure set and scripts figure_specs.*, gnuplot gnuplot.*.
#include "ddmr/report/plot.hpp"

#include <unistd.h>

#include <algorithm>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "csv_reader.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/io/output.hpp"
#include "figure_specs.hpp"
#include "gnuplot.hpp"

namespace ddmr {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace plot_detail;

RunKind detect_run_kind(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    input_error(dir, 0, 0, "", "not an output folder", "a folder written by ddmr",
                fs::exists(dir, ec) ? "not a folder" : "does not exist");
  }
  if (fs::exists(dir / "checks.json", ec)) return RunKind::reproduce;
  if (fs::exists(dir / "endurance.json", ec) && fs::exists(dir / "cycles.csv", ec))
    return RunKind::endurance;
  // a mission's timeseries.csv has the run's columns too, but its figures are the mission's
  if (fs::exists(dir / "legs.csv", ec)) {
    throw InputError(SourcePos{dir.string()}, "", "holds the outputs of ddmr mission",
                     "a folder of ddmr simulate, compare, reproduce or endurance", "",
                     "write_mission_report (ddmr/mission/mission_report.hpp) draws it, as ddmr plot does");
  }
  const fs::path csv_path = dir / "timeseries.csv";
  if (!fs::exists(csv_path, ec)) {
    input_error(dir, 0, 0, "", "not an output folder",
                "timeseries.csv (simulate, compare) or checks.json (reproduce)", "neither");
  }
  const Csv csv(csv_path);
  if (!csv.has("time_s")) {
    input_error(csv_path, 1, 1, "time_s", "missing column", "a time_s column", "");
  }
  return compare_models(csv.columns()).empty() ? RunKind::simulate : RunKind::compare;
}

namespace {

/// Adds the exact integrals of the positive and negative parts of the linear interpolant of the
/// power between two rows, dt apart, to drawn and returned.
void add_power_parts(double p0, double p1, double dt, double& drawn, double& returned) {
  if (p0 >= 0.0 && p1 >= 0.0) {
    drawn += 0.5 * (p0 + p1) * dt;
  } else if (p0 <= 0.0 && p1 <= 0.0) {
    returned -= 0.5 * (p0 + p1) * dt;
  } else {
    const double f = p0 / (p0 - p1);  // where the line crosses 0, in (0, 1)
    const double a = 0.5 * p0 * f * dt, b = 0.5 * p1 * (1.0 - f) * dt;
    if (p0 > 0.0) {
      drawn += a;
      returned -= b;
    } else {
      returned -= a;
      drawn += b;
    }
  }
}

/// Where each series a figure can draw sits in a row: the CSV's own columns first, then the
/// derived ones (wheel rim speeds r ω, running drawn and returned energies) after them.
struct ColumnSlots {
  int n = 0;                                ///< columns of the CSV
  int count = 0;                            ///< columns of a row with the derived ones
  int time = -1, wr = -1, wl = -1, p = -1;  ///< time_s, the wheel speeds, power_W
  int x = -1, y = -1;                       ///< x_m, y_m
  int lin_right = -1, lin_left = -1, drawn = -1, returned = -1;  ///< derived (or -1)
  std::optional<double> radius;             ///< wheel.radius (m) from summary.json
  std::map<std::string, int> by_name;       ///< every column and derived column by name
  bool plane() const { return x >= 0 && y >= 0; }
};

ColumnSlots column_slots(const Csv& csv, const json& summary) {
  ColumnSlots c;
  c.n = static_cast<int>(csv.columns().size());
  for (int i = 0; i < c.n; ++i) c.by_name[csv.columns()[i]] = i;
  c.time = csv.column("time_s");
  if (c.time < 0) input_error(csv.path(), 1, 1, "time_s", "missing column", "a time_s column", "");
  c.radius = number_at(summary, "/parameters/wheel/radius");
  c.wr = csv.column("wheel_speed_right_radps");
  c.wl = csv.column("wheel_speed_left_radps");
  c.p = csv.column("power_W");
  c.x = csv.column("x_m");
  c.y = csv.column("y_m");
  int next = c.n;
  if (c.radius && c.wr >= 0) c.by_name[kLinRight] = next++;
  if (c.radius && c.wl >= 0) c.by_name[kLinLeft] = next++;
  if (c.p >= 0) {
    c.by_name[kDrawn] = next++;
    c.by_name[kReturned] = next++;
  }
  c.count = next;
  auto slot_of = [&](const char* name) {
    const auto it = c.by_name.find(name);
    return it == c.by_name.end() ? -1 : it->second;
  };
  c.lin_right = slot_of(kLinRight);
  c.lin_left = slot_of(kLinLeft);
  c.drawn = slot_of(kDrawn);
  c.returned = slot_of(kReturned);
  return c;
}

/// A time plot the run's columns allow: the series it has, their slots and reducers.
struct ActiveFigure {
  TimeFigureSpec spec;
  std::vector<int> slots;
  std::vector<MinMaxReducer> reducers;
};

/// The time plots with at least one series in the run, reducing over [t0, t1] into `columns`
/// pixel columns; marks in `wanted` every CSV column a pass must parse.
std::vector<ActiveFigure> active_figures(const ColumnSlots& c, const std::vector<std::string>& models,
                                         double t0, double t1, int columns,
                                         std::vector<char>& wanted) {
  std::vector<ActiveFigure> active;
  wanted.assign(c.n, 0);
  wanted[c.time] = 1;
  for (TimeFigureSpec& spec : time_figure_specs(models)) {
    ActiveFigure a;
    for (const SeriesSpec& s : spec.series) {
      const auto it = c.by_name.find(s.column);
      if (it == c.by_name.end()) continue;
      a.spec.series.push_back(s);
      a.slots.push_back(it->second);
      a.reducers.emplace_back(t0, t1, columns);
    }
    if (a.slots.empty()) continue;
    a.spec.name = spec.name;
    a.spec.title = spec.title;
    a.spec.ylabel = spec.ylabel;
    const bool any_y2 = std::any_of(a.spec.series.begin(), a.spec.series.end(),
                                    [](const SeriesSpec& s) { return s.y2; });
    a.spec.y2label = any_y2 ? spec.y2label : "";
    active.push_back(std::move(a));
  }
  for (const ActiveFigure& a : active) {
    for (int s : a.slots) {
      if (s < c.n) wanted[s] = 1;
    }
  }
  if (c.radius && c.wr >= 0) wanted[c.wr] = 1;
  if (c.radius && c.wl >= 0) wanted[c.wl] = 1;
  if (c.p >= 0) wanted[c.p] = 1;
  if (c.plane()) wanted[c.x] = wanted[c.y] = 1;
  return active;
}

/// What one pass over a part of the rows found.
struct Scan {
  std::vector<std::vector<MinMaxReducer>> reducers;  // per active figure, per series
  double drawn = 0.0, returned = 0.0;                // from the first row of the part
  double t_first = 0.0, p_first = 0.0, t_last = 0.0, p_last = 0.0;
  std::uint64_t rows = 0;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  std::exception_ptr error;
};

/// Pass 1 over the rows in [begin, end) (the first on line `first_line`): every time series into
/// its reducers, the running energies, the extent of the path. An error is kept in out.error.
void scan_part(const Csv& csv, const ColumnSlots& c, const std::vector<ActiveFigure>& active,
               const std::vector<char>& wanted, const char* begin, const char* end,
               std::uint64_t first_line, Scan& out) {
  try {
    for (const ActiveFigure& a : active) out.reducers.push_back(a.reducers);
    std::vector<double> ext(c.count, 0.0);
    double t_prev = -std::numeric_limits<double>::infinity(), p_prev = 0.0;
    csv.for_each_row(wanted, [&](const double* v, std::uint64_t line) {
      const double t = v[c.time];
      if (t < t_prev) {
        input_error(csv.path(), line, 1, "time_s", "time goes backwards",
                    fmt::format(">= {}", t_prev), fmt::format("{}", t));
      }
      std::copy(v, v + c.n, ext.begin());
      if (c.lin_right >= 0) ext[c.lin_right] = *c.radius * v[c.wr];
      if (c.lin_left >= 0) ext[c.lin_left] = *c.radius * v[c.wl];
      if (c.p >= 0) {
        const double p = v[c.p];
        if (out.rows > 0) add_power_parts(p_prev, p, t - t_prev, out.drawn, out.returned);
        ext[c.drawn] = out.drawn;
        ext[c.returned] = out.returned;
        p_prev = p;
        if (out.rows == 0) out.p_first = p;
        out.p_last = p;
      }
      for (std::size_t f = 0; f < active.size(); ++f) {
        const ActiveFigure& a = active[f];
        for (std::size_t k = 0; k < a.slots.size(); ++k) out.reducers[f][k].add(t, ext[a.slots[k]]);
      }
      if (c.plane()) {
        out.xmin = std::min(out.xmin, v[c.x]);
        out.xmax = std::max(out.xmax, v[c.x]);
        out.ymin = std::min(out.ymin, v[c.y]);
        out.ymax = std::max(out.ymax, v[c.y]);
      }
      if (out.rows == 0) out.t_first = t;
      out.t_last = t;
      t_prev = t;
      ++out.rows;
    }, begin, end, first_line);
  } catch (...) {
    out.error = std::current_exception();
  }
}

/// Pass 1 over every row: the reduced series of each active figure and the extent of the path.
struct Reduced {
  std::vector<std::vector<std::vector<ReducedPoint>>> series;  // per active figure, per series
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
};

/// Runs pass 1, a file of o.split_min_bytes or more in two halves at once, and joins the halves
/// exactly: the tail's running energies start where the head's end, and its rows follow the
/// head's. A pixel column cut by the split keeps up to 8 points instead of 4.
Reduced reduce_rows(const Csv& csv, const ColumnSlots& c, const std::vector<ActiveFigure>& active,
                    const std::vector<char>& wanted, const PlotOptions& o) {
  const char* data_begin = csv.data_begin();
  const char* data_end = csv.data_end();
  const bool split = o.jobs > 1 && static_cast<std::size_t>(data_end - data_begin) >= o.split_min_bytes;
  const char* middle = split ? Csv::split_point(data_begin, data_end) : data_end;
  Scan head, tail;
  {
    // The tail numbers its lines from 1 until its offset is known (only an error needs it).
    std::thread worker;
    if (middle < data_end) {
      worker = std::thread([&] { scan_part(csv, c, active, wanted, middle, data_end, 1, tail); });
    }
    scan_part(csv, c, active, wanted, data_begin, middle, 2, head);
    if (worker.joinable()) worker.join();
  }
  if (head.error) std::rethrow_exception(head.error);
  const std::uint64_t tail_line0 = 2 + static_cast<std::uint64_t>(std::count(data_begin, middle, '\n'));
  if (tail.error) {
    try {
      std::rethrow_exception(tail.error);
    } catch (const InputError& e) {
      const SourcePos& w = e.where();
      throw InputError(SourcePos{w.file, static_cast<std::uint32_t>(w.line + tail_line0 - 1), w.column},
                       e.key(), e.problem(), e.expected(), e.got(), e.hint());
    }
  }
  if (tail.rows > 0 && head.rows > 0 && tail.t_first < head.t_last) {
    input_error(csv.path(), tail_line0, 1, "time_s", "time goes backwards",
                fmt::format(">= {}", head.t_last), fmt::format("{}", tail.t_first));
  }
  double tail_drawn0 = head.drawn, tail_returned0 = head.returned;
  if (tail.rows > 0 && c.p >= 0) {
    add_power_parts(head.p_last, tail.p_first, tail.t_first - head.t_last, tail_drawn0, tail_returned0);
  }
  Reduced r;
  r.series.resize(active.size());
  for (std::size_t f = 0; f < active.size(); ++f) {
    for (std::size_t k = 0; k < active[f].slots.size(); ++k) {
      std::vector<ReducedPoint> pts = head.reducers[f][k].finish();
      if (tail.rows > 0) {
        const int slot_k = active[f].slots[k];
        const double offset = slot_k == c.drawn ? tail_drawn0 : slot_k == c.returned ? tail_returned0 : 0.0;
        for (ReducedPoint q : tail.reducers[f][k].finish()) {
          q.index += head.rows;
          q.y += offset;
          pts.push_back(q);
        }
      }
      r.series[f].push_back(std::move(pts));
    }
  }
  r.xmin = std::min(head.xmin, tail.xmin);
  r.xmax = std::max(head.xmax, tail.xmax);
  r.ymin = std::min(head.ymin, tail.ymin);
  r.ymax = std::max(head.ymax, tail.ymax);
  return r;
}

/// Pass 2: the path, on a grid of half the smallest pixel the equal-scale plot can have.
PendingFigure trajectory_of(const Csv& csv, const ColumnSlots& c, const Reduced& r,
                            const PlotOptions& o, const FigureFiles& ff, double t0, double t1) {
  const PlaneRange range = plane_range(r.xmin, r.xmax, r.ymin, r.ymax, o);
  const double cell = 0.5 * std::max((range.x1 - range.x0) / o.width_px, (range.y1 - range.y0) / o.height_px);
  PathReducer path(cell);
  std::vector<char> xy(c.n, 0);
  xy[c.x] = xy[c.y] = 1;
  csv.for_each_row(xy, [&](const double* v, std::uint64_t) { path.add(v[c.x], v[c.y]); },
                   nullptr, nullptr, 2, false);
  return trajectory_figure(o, ff, path.finish(), range, t0, t1);
}

std::vector<Figure> figures_of_run(const fs::path& dir, const PlotOptions& o) {
  const fs::path csv_path = dir / "timeseries.csv";
  const fs::path summary_path = dir / "summary.json";
  std::error_code ec;
  if (!fs::exists(csv_path, ec)) {
    input_error(dir, 0, 0, "", "not an output folder", "timeseries.csv", "missing");
  }
  const json file_summary =
      fs::exists(summary_path, ec) ? read_json_file(summary_path) : json::object();
  // A compare folder keeps the forward simulation's summary under full_run.
  const json& summary = file_summary.contains("full_run") ? file_summary["full_run"] : file_summary;
  const Csv csv(csv_path);
  const ColumnSlots slots = column_slots(csv, summary);
  const auto [first, last] = csv.first_and_last();
  const double t0 = first[slots.time], t1 = last[slots.time];
  std::vector<char> wanted;
  const std::vector<ActiveFigure> active = active_figures(
      slots, compare_models(csv.columns()), t0, t1, std::max(1, o.width_px), wanted);
  const Reduced reduced = reduce_rows(csv, slots, active, wanted, o);

  const fs::path fig_dir = dir / "figures";
  prepare_output_dir(fig_dir);
  const std::string suffix = fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  std::vector<PendingFigure> pending;
  if (slots.plane()) {
    pending.push_back(trajectory_of(csv, slots, reduced, o,
                                    {"trajectory", "Trajectory of the centre", fig_dir, suffix}, t0, t1));
  }
  for (std::size_t f = 0; f < active.size(); ++f) {
    const ActiveFigure& a = active[f];
    pending.push_back(time_figure(o, {a.spec.name, a.spec.title, fig_dir, suffix}, a.spec,
                                  reduced.series[f], t0, t1));
  }
  if (number_at(summary, "/energy/copper_loss_J")) {
    pending.push_back(breakdown_figure(o, {"energy_breakdown", "Energy breakdown", fig_dir, suffix},
                                       summary));
  }

  std::vector<json> entries = run_all(o, pending);
  json index = {{"run", dir.filename().string()},
                {"rows_start_s", t0},
                {"rows_end_s", t1},
                {"figures", entries}};
  write_file_atomic(fig_dir / "index.json", index.dump(2) + "\n");
  std::vector<Figure> out;
  for (const PendingFigure& p : pending) {
    out.push_back({p.files.name, p.files.title, p.files.final_path(".svg"),
                   p.files.final_path(".png"), p.files.final_path(".dat")});
  }
  return out;
}

/// The figures of an endurance folder (docs/endurance.md): the state of charge, the lowest
/// terminal voltage and the mean battery current of each cycle, over time, from cycles.csv.
std::vector<Figure> figures_of_endurance(const fs::path& dir, const PlotOptions& o) {
  const fs::path csv_path = dir / "cycles.csv";
  const Csv csv(csv_path);
  for (const char* c : {"start_time_s", "soc_start", "soc_end", "min_voltage_V", "mean_current_A"}) {
    if (!csv.has(c)) input_error(csv_path, 1, 1, c, "missing column", c, "");
  }
  const int ct = csv.column("start_time_s"), cs = csv.column("soc_start"),
            ce = csv.column("soc_end"), cv = csv.column("min_voltage_V"),
            ci = csv.column("mean_current_A");
  const json summary = read_json_file(dir / "endurance.json");
  const double t_end = number_at(summary, "/time_to_cutoff_s").value_or(0.0);
  std::vector<std::vector<ReducedPoint>> soc(1), volt(1), cur(1);
  std::vector<char> wanted(csv.columns().size(), 1);
  double last_soc = 0.0;
  csv.for_each_row(wanted, [&](const double* v, std::uint64_t line) {
    const std::uint64_t i = line;
    soc[0].push_back({i, v[ct], v[cs]});
    volt[0].push_back({i, v[ct], v[cv]});
    cur[0].push_back({i, v[ct], v[ci]});
    last_soc = v[ce];
  }, csv.data_begin(), csv.data_end(), 2);
  if (soc[0].empty()) input_error(csv_path, 2, 1, "cycle", "no cycles", "one row a cycle", "none");
  soc[0].push_back({soc[0].back().index + 1, std::max(t_end, soc[0].back().t), last_soc});
  const double t0 = soc[0].front().t, t1 = std::max(soc[0].back().t, t0 + 1e-9);
  const fs::path fig_dir = dir / "figures";
  prepare_output_dir(fig_dir);
  const std::string suffix = fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  const TimeFigureSpec specs[] = {
      {"endurance_soc", "Battery state of charge over the endurance run", "state of charge s", "",
       {{"soc_start", "state of charge at each cycle's start"}}},
      {"endurance_voltage", "Lowest terminal voltage of each cycle", "voltage (V)", "",
       {{"min_voltage_V", "lowest terminal voltage V_{t} in the cycle"}}},
      {"endurance_current", "Mean battery current of each cycle (> 0 discharge)", "current (A)", "",
       {{"mean_current_A", "mean battery current I over the cycle"}}},
  };
  std::vector<PendingFigure> pending;
  const std::vector<std::vector<ReducedPoint>>* data[] = {&soc, &volt, &cur};
  for (std::size_t k = 0; k < std::size(specs); ++k) {
    pending.push_back(time_figure(o, {specs[k].name, specs[k].title, fig_dir, suffix}, specs[k],
                                  *data[k], t0, t1));
  }
  std::vector<json> entries = run_all(o, pending);
  json index = {{"run", dir.filename().string()},
                {"rows_start_s", t0},
                {"rows_end_s", t1},
                {"figures", entries}};
  write_file_atomic(fig_dir / "index.json", index.dump(2) + "\n");
  std::vector<Figure> out;
  for (const PendingFigure& p : pending) {
    out.push_back({p.files.name, p.files.title, p.files.final_path(".svg"),
                   p.files.final_path(".png"), p.files.final_path(".dat")});
  }
  return out;
}

/// The run folders of a reproduce folder, from checks.json (runs[].dir).
std::vector<fs::path> reproduce_runs(const fs::path& dir) {
  const fs::path checks_path = dir / "checks.json";
  const json checks = read_json_file(checks_path);
  std::vector<fs::path> runs;
  if (checks.contains("runs") && checks["runs"].is_array()) {
    for (const json& r : checks["runs"]) {
      if (r.contains("dir") && r["dir"].is_string()) runs.push_back(dir / r["dir"].get<std::string>());
    }
  }
  if (runs.empty()) input_error(checks_path, 0, 0, "runs", "no runs listed", "runs[].dir", "");
  return runs;
}

}  // namespace

std::vector<Figure> write_figures(const fs::path& dir, const PlotOptions& options) {
  if (options.width_px < 200 || options.height_px < 150 || options.width_px > 20000 ||
      options.height_px > 20000) {
    throw InputError(SourcePos{}, "plot.size", "figure size out of range",
                     "200..20000 x 150..20000 px",
                     fmt::format("{} x {}", options.width_px, options.height_px));
  }
  const RunKind kind = detect_run_kind(dir);
  if (kind == RunKind::endurance) return figures_of_endurance(dir, options);
  if (kind != RunKind::reproduce) return figures_of_run(dir, options);
  std::vector<Figure> all;
  for (const fs::path& run : reproduce_runs(dir)) {
    std::vector<Figure> f = figures_of_run(run, options);
    all.insert(all.end(), f.begin(), f.end());
  }
  return all;
}

std::vector<Figure> read_figure_index(const fs::path& run_dir) {
  const fs::path fig_dir = run_dir / "figures";
  const fs::path index_path = fig_dir / "index.json";
  const json index = read_json_file(index_path);
  std::vector<Figure> out;
  if (!index.contains("figures") || !index["figures"].is_array()) {
    input_error(index_path, 0, 0, "figures", "missing list", "figures[]", "");
  }
  for (const json& f : index["figures"]) {
    out.push_back({f.value("name", ""), f.value("title", ""), fig_dir / f.value("svg", ""),
                   fig_dir / f.value("png", ""), fig_dir / f.value("data", "")});
  }
  return out;
}

}  // namespace ddmr
