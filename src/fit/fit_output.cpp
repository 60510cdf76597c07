#include "ddmr/fit/fit_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "ddmr/io/atomic_file.hpp"
#include "ddmr/scenario/load.hpp"

namespace ddmr {

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

/// The x column of a file's figures: time, or the steady state's speed.
std::string x_column(const MeasuredData& d) {
  if (d.kind == DataKind::timeseries) return "time_s";
  return d.kind == DataKind::steady_power ? "speed_mps" : "wheel_speed_radps";
}

}  // namespace

std::string fit_json(const FitResult& r) {
  json j;
  j["parameters"] = json::array();
  for (const FitParameter& p : r.parameters) {
    j["parameters"].push_back({{"keys", p.keys},
                               {"initial", num(p.initial)},
                               {"value", num(p.value)},
                               {"std_error", num(p.std_error)},
                               {"at_bound", p.at_bound}});
  }
  json corr = json::array();
  for (const auto& row : r.correlation) {
    json jr = json::array();
    for (double v : row) jr.push_back(num(v));
    corr.push_back(jr);
  }
  j["correlation"] = corr;
  j["columns"] = json::array();
  for (const ColumnFit& c : r.columns) {
    j["columns"].push_back({{"file", c.file},
                            {"column", c.column},
                            {"points", c.points},
                            {"scale", num(c.scale)},
                            {"weight", num(c.weight)},
                            {"rms", num(c.rms)},
                            {"rms_initial", num(c.rms_initial)}});
  }
  j["warnings"] = r.warnings;
  j["condition_number"] = num(r.condition_number);
  j["rank"] = r.rank;
  j["solver"] = {{"iterations", r.iterations},
                 {"initial_cost", num(r.initial_cost)},
                 {"final_cost", num(r.final_cost)},
                 {"converged", r.converged},
                 {"message", r.solver_message},
                 {"residuals", r.residuals}};
  return j.dump(2) + "\n";
}

void write_fit_outputs(const std::filesystem::path& dir, const FitResult& r,
                       const std::vector<MeasuredData>& data) {
  prepare_output_dir(dir);
  std::vector<std::vector<std::vector<double>>> pred;
  predict_outputs(r.fitted, data, pred);
  for (std::size_t f = 0; f < data.size(); ++f) {
    const MeasuredData& d = data[f];
    const auto cols = d.output_columns();
    const std::string xc = x_column(d);
    std::string csv = "# " + d.file + ": measured, fitted (the model at the fitted values), residual = fitted - measured\n";
    csv += xc;
    for (const auto& c : cols) csv += "," + c + "," + c + "_fitted," + c + "_residual";
    csv += "\n";
    const auto& x = d.values[d.column(xc)];
    for (std::size_t k = 0; k < d.rows(); ++k) {
      csv += fmt::format("{:.10g}", x[k]);
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const double m = d.values[d.column(cols[c])][k];
        csv += fmt::format(",{:.10g},{:.10g},{:.6g}", m, pred[f][c][k], pred[f][c][k] - m);
      }
      csv += "\n";
    }
    write_file_atomic(dir / fmt::format("fit_{}.csv", f + 1), csv);
  }
  write_file_atomic(dir / "scenario.toml", scenario_to_toml(r.fitted));
  write_file_atomic(dir / "fit.json", fit_json(r));
}

std::vector<XyFigure> fit_figures(const FitResult& r, const std::vector<MeasuredData>& data) {
  std::vector<std::vector<std::vector<double>>> pred;
  predict_outputs(r.fitted, data, pred);
  std::vector<XyFigure> figs;
  for (std::size_t f = 0; f < data.size(); ++f) {
    const MeasuredData& d = data[f];
    const auto cols = d.output_columns();
    const std::string xc = x_column(d);
    const auto& x = d.values[d.column(xc)];
    const std::string xlabel = xc == "time_s" ? "time t (s)" : xc == "speed_mps" ? "speed v (m/s)" : "wheel speed ω (rad/s)";
    // at most ~2000 points a series: a figure shows no more
    const std::size_t stride = std::max<std::size_t>(1, d.rows() / 2000);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      XyFigure fit{fmt::format("fit_{}_{}", f + 1, cols[c]),
                   fmt::format("{}: {} measured and fitted", d.file, cols[c]), xlabel, cols[c], "", {}};
      XyFigure res{fmt::format("fit_{}_{}_residual", f + 1, cols[c]),
                   fmt::format("{}: {} residual, fitted − measured", d.file, cols[c]), xlabel,
                   cols[c] + " residual", "", {}};
      XySeries meas{"measured", {}, false, true}, model{"fitted model", {}}, resid{"residual", {}, false, true};
      const auto& m = d.values[d.column(cols[c])];
      for (std::size_t k = 0; k < d.rows(); k += stride) {
        meas.points.emplace_back(x[k], m[k]);
        model.points.emplace_back(x[k], pred[f][c][k]);
        resid.points.emplace_back(x[k], pred[f][c][k] - m[k]);
      }
      for (auto& s : {&meas, &model, &resid}) {
        for (char& ch : s->title) if (ch == '_') ch = ' ';
      }
      fit.series = {meas, model};
      res.series = {resid};
      for (auto* g : {&fit, &res}) for (char& ch : g->ylabel) if (ch == '_') ch = ' ';
      for (auto* g : {&fit, &res}) for (char& ch : g->title) if (ch == '_') ch = ' ';
      figs.push_back(std::move(fit));
      figs.push_back(std::move(res));
    }
  }
  return figs;
}

std::filesystem::path write_fit_report(const std::filesystem::path& dir, const FitResult& r,
                                       const std::vector<MeasuredData>& data) {
  const auto figs = write_xy_figures(dir, fit_figures(r, data));
  std::string h = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ddmr fit</title></head><body>\n";
  h += "<section id=\"fit\">\n<h1>Fit</h1>\n<table>\n<tr><th>parameter</th><th>value</th><th>standard error</th><th>start</th></tr>\n";
  for (const FitParameter& p : r.parameters)
    h += fmt::format("<tr><td>{}</td><td>{:.8g}</td><td>{:.3g}</td><td>{:.6g}</td></tr>\n",
                     html(p.name()), p.value, p.std_error, p.initial);
  h += "</table>\n<h2>Correlation</h2>\n<table>\n";
  for (std::size_t a = 0; a < r.correlation.size(); ++a) {
    h += "<tr><th>" + html(r.parameters[a].name()) + "</th>";
    for (double v : r.correlation[a]) h += fmt::format("<td>{:+.3f}</td>", v);
    h += "</tr>\n";
  }
  h += "</table>\n<h2>Residual RMS per column</h2>\n<table>\n<tr><th>file</th><th>column</th><th>points</th><th>RMS fitted</th><th>RMS at the start</th></tr>\n";
  for (const ColumnFit& c : r.columns)
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.4g}</td><td>{:.4g}</td></tr>\n",
                     html(c.file), html(c.column), c.points, c.rms, c.rms_initial);
  h += "</table>\n";
  for (const std::string& w : r.warnings) h += "<p><strong>warning:</strong> " + html(w) + "</p>\n";
  for (const Figure& f : figs)
    h += fmt::format("<figure><img src=\"figures/{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                     f.svg.filename().string(), html(f.title), html(f.title));
  h += "</section>\n</body></html>\n";
  const auto path = dir / "report.html";
  write_file_atomic(path, h);
  return path;
}

}  // namespace ddmr
