// (MissionFolder, DIR/figures/) => DIR/report.html
#include "ddmr/mission/mission_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/atomic_file.hpp"
#include "ddmr/mission/mission_folder.hpp"
#include "ddmr/mission/mission_plot.hpp"

namespace ddmr {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double number_or(const json& j, const char* key, double otherwise) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : otherwise;
}

/// "leg[1] round 1 (0.52 s), leg[3] round 1 (1.1 s)": the leg runs where `key` > 0.
std::string legs_where(const json& legs, const char* key) {
  std::string s;
  for (const json& l : legs) {
    const double v = number_or(l, key, 0.0);
    if (!(v > 0.0)) continue;
    if (!s.empty()) s += ", ";
    s += fmt::format("leg[{}] round {} ({:.4g} s)", l.value("leg", 0), l.value("round", 1), v);
  }
  return s;
}

/// One row of a table of numbers: quantity, value (data-value: the file's text), unit, key.
std::string number_row(const std::string& label, const json& value, const std::string& unit,
                       const std::string& key) {
  return fmt::format("<tr><td>{}</td><td class=\"num\" data-key=\"{}\" data-value=\"{}\">{}</td>"
                     "<td>{}</td><td><code>{}</code></td></tr>\n",
                     html_escape(label), html_escape(key), html_escape(value.dump()),
                     html_escape(report_value_text(value)), html_escape(unit), html_escape(key));
}

/// summary.json `totals`, in reading order; the battery's rows only with a battery.
std::string totals_table(const json& totals) {
  struct Row {
    const char* key;
    const char* label;
    const char* unit;
  };
  static constexpr Row kRows[] = {
      {"distance_m", "distance driven", "m"},
      {"duration_s", "duration", "s"},
      {"net_J", "net energy of the motors", "J"},
      {"drawn_J", "energy the motors drew", "J"},
      {"returned_J", "energy the motors returned", "J"},
      {"electronics_J", "electronics", "J"},
      {"bus_J", "bus energy (motors, driver, electronics, brake)", "J"},
      {"source_J", "energy from the source", "J"},
      {"energy_per_m_J", "bus energy per metre driven", "J/m"},
      {"peak_current_A", "peak motor current", "A"},
      {"saturated_s", "time the motors sat at the voltage available", "s"},
      {"cross_track_rms_m", "cross-track error, RMS over the rows", "m"},
      {"cross_track_max_m", "cross-track error, largest", "m"},
      {"soc_start", "state of charge at the start", "–"},
      {"soc_end", "state of charge at the end", "–"},
      {"cutoff_reached", "the battery reached its cutoff", ""},
      {"rounds", "rounds begun", ""},
      {"legs_run", "leg runs", ""}};
  const bool battery = totals.contains("soc_end") && !totals["soc_end"].is_null();
  std::string s = "<table data-table=\"totals\"><caption>Totals</caption>\n"
                  "<tr><th>quantity</th><th>value</th><th>unit</th><th>key</th></tr>\n";
  for (const Row& r : kRows) {
    const std::string key = r.key;
    if (!totals.contains(key)) continue;
    if (!battery && (key == "soc_start" || key == "soc_end" || key == "cutoff_reached")) continue;
    s += number_row(r.label, totals[key], r.unit, "totals." + key);
  }
  return s + "</table>\n";
}

/// A column header of legs.csv: "distance (m)"; energy_per_m_J is "energy per m (J/m)".
std::string leg_header(const std::string& column) {
  if (column == "energy_per_m_J") return "energy per m (J/m)";
  const auto [name, unit] = report_quantity_unit(column);
  return unit.empty() ? name : name + " (" + unit + ")";
}

/// legs.csv as written, with each run's name and round from summary.json beside its leg.
std::string legs_table(const MissionFolder& f) {
  const json& legs = f.summary["legs"];
  std::string s =
      "<div class=\"wide\"><table data-table=\"legs\"><caption>Legs (<code>legs.csv</code>)</caption>\n<tr>";
  for (std::size_t c = 0; c < f.leg_columns.size(); ++c) {
    s += "<th>" + html_escape(leg_header(f.leg_columns[c])) + "</th>";
    if (c == 0) s += "<th>name</th><th>round</th>";
  }
  s += "</tr>\n";
  for (std::size_t i = 0; i < f.leg_rows.size(); ++i) {
    const std::vector<std::string>& row = f.leg_rows[i];
    s += "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c) {
      double v = 0.0;
      const std::string shown =
          row[c].empty() || !text::parse_double(row[c], v) ? "–" : report_value_text(json(v));
      s += fmt::format("<td class=\"num\" data-column=\"{}\" data-value=\"{}\">{}</td>",
                       html_escape(f.leg_columns[c]), html_escape(row[c]),
                       c == 0 ? html_escape(row[c]) : html_escape(shown));
      if (c == 0)
        s += fmt::format("<td data-column=\"name\">{}</td><td class=\"num\">{}</td>",
                         html_escape(legs[i].value("name", "")), legs[i].value("round", 1));
    }
    s += "</tr>\n";
  }
  return s + "</table></div>\n";
}

/// summary.json mission.planned: each leg of the file as planned.
std::string planned_table(const json& mission) {
  if (!mission.contains("planned") || !mission["planned"].is_array()) return {};
  std::string s =
      "<table data-table=\"planned\"><caption>The legs as planned</caption>\n<tr><th>leg</th>"
      "<th>name</th><th>follower</th><th>path length (m)</th><th>planned motion (s)</th>"
      "<th>dwell (s)</th><th>peak speed (m/s)</th><th>payload (kg)</th></tr>\n";
  std::size_t i = 0;
  for (const json& p : mission["planned"]) {
    const json payload = p.value("payload_mass_kg", json());
    s += fmt::format(
        "<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td>"
        "<td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
        i++, html_escape(p.value("name", "")), html_escape(p.value("follower", "")),
        html_escape(report_value_text(p.value("path_length_m", json()))),
        html_escape(report_value_text(p.value("planned_s", json()))),
        html_escape(report_value_text(p.value("dwell_s", json()))),
        html_escape(report_value_text(p.value("peak_speed_mps", json()))),
        payload.is_null() ? std::string("as carried") : html_escape(report_value_text(payload)));
  }
  return s + "</table>\n";
}

/// The path notes (where a path needed a turn in place), at the top beside the warnings.
std::string notes_html(const json& notes) {
  if (notes.empty()) return {};
  std::string s = fmt::format("<div class=\"notes\" data-notes=\"{}\">\n<p><strong>Path notes</strong> "
                              "(<code>path_notes</code>)</p>\n<ul>\n", notes.size());
  for (const json& n : notes)
    if (n.is_string()) s += "<li data-note>" + html_escape(n.get<std::string>()) + "</li>\n";
  return s + "</ul>\n</div>\n";
}

/// The run's outline: its file, legs, rounds and the wheel-speed limit of the plans.
std::string outline_html(const json& summary) {
  const json& m = summary["mission"];
  const json until = m.value("until", json());
  return fmt::format(
      "<p data-status=\"{}\">Mission file <code>{}</code>: {} leg{}, {}; the plans are limited to "
      "the wheel speed {} rad/s (<code>mission.max_wheel_speed_radps</code>). Status: {}.</p>\n",
      html_escape(summary.value("status", "")), html_escape(m.value("file", "")), m.value("legs", 0),
      m.value("legs", 0) == 1 ? "" : "s",
      until.is_string() ? "rounds until the battery's cutoff"
                        : fmt::format("{} round(s)", m.value("repeat", 1)),
      html_escape(report_value_text(m.value("max_wheel_speed_radps", json()))),
      html_escape(summary.value("status", "")));
}

/// The robot as resolved (scenario.toml), when the folder holds it.
std::string scenario_html(const fs::path& dir) {
  std::string why;
  const std::optional<std::string> toml = text::read_file(dir / "scenario.toml", why);
  if (!toml) return {};
  return "<h2>Robot</h2>\n<p>The robot as resolved (<code>scenario.toml</code>); every leg ran it "
         "with its own motion, payload and start.</p>\n<pre data-scenario>" +
         html_escape(*toml) + "</pre>\n";
}

}  // namespace

std::vector<RunWarning> mission_warnings(const json& summary) {
  std::vector<RunWarning> out;
  const json& totals = summary.value("totals", json::object());
  const json& legs = summary.value("legs", json::array());
  const double saturated = number_or(totals, "saturated_s", 0.0);
  if (saturated > 0.0) {
    double worst = 0.0;
    for (const json& l : legs)
      if (number_or(l, "saturated_s", 0.0) > 0.0)
        worst = std::max(worst, number_or(l, "end_position_error_m", 0.0));
    out.push_back({"saturation",
                   fmt::format("The motors sat at the voltage available for {:.4g} s of the mission, "
                               "in {}: the plans ask more than the motors give, so the robot did not "
                               "follow them there (largest end position error of those legs {:.3g} m). "
                               "The energies are those of the motion it made, not of the one planned.",
                               saturated, legs_where(legs, "saturated_s"), worst)});
  }
  const std::string limited = legs_where(legs, "current_limited_s");
  if (!limited.empty()) {
    out.push_back({"current_limit",
                   "The driver held a motor current at driver.current_limit in " + limited +
                       ": the motors gave less torque than the follower asked. The energies are "
                       "those of the motion the robot made."});
  }
  for (const json& w : summary.value("warnings", json::array()))
    if (w.is_string()) out.push_back({"mission", w.get<std::string>()});
  return out;
}

fs::path write_mission_report(const fs::path& dir, const PlotOptions& options) {
  const MissionFolder f = read_mission_folder(dir);
  write_xy_figures(dir, mission_figures(f), options);
  std::vector<std::pair<std::string, RunWarning>> warnings;
  for (RunWarning& w : mission_warnings(f.summary)) warnings.emplace_back("", std::move(w));
  const std::string name = dir.filename().string();
  std::string body = fmt::format("<section class=\"run mission\" data-run=\"{}\">\n", html_escape(name));
  body += outline_html(f.summary);
  body += "<h2>Summary</h2>\n" + totals_table(f.summary["totals"]);
  body += legs_table(f);
  body += planned_table(f.summary["mission"]);
  body += "<h2>Figures</h2>\n" + report_figures_html(dir, name);
  body += scenario_html(dir);
  body += "</section>\n";
  const std::string title =
      "ddmr mission " + fs::path(f.summary["mission"].value("file", name)).filename().string();
  const fs::path out = dir / "report.html";
  write_file_atomic(out, report_page(title, dir, report_warnings_html(warnings) +
                                                     notes_html(f.summary["path_notes"]), body));
  return out;
}

}  // namespace ddmr
