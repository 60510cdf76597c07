#include "ddmr/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "csv_reader.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/base/version.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/model/power_terms.hpp"

namespace ddmr {
namespace fs = std::filesystem;
using nlohmann::json;

std::string base64_encode(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += rest == 2 ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

/// A whole file (a figure's PNG, scenario.toml) through the one bounded reader.
std::string read_bytes(const fs::path& path) {
  std::string why;
  std::optional<std::string> bytes = text::read_file(path, why);
  if (!bytes) throw InputError(SourcePos{path.string(), 0, 0}, "", "cannot read file", "", why);
  return std::move(*bytes);
}

/// The unit a key ends with (energy_J -> J), and the key without it, spaced for reading.
std::pair<std::string, std::string> split_unit(const std::string& key) {
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_radps", "rad/s"}, {"_mps", "m/s"},   {"_kgm2", "kg·m²"}, {"_NmpA", "N·m/A"},
      {"_Vspr", "V·s/rad"}, {"_percent", "%"}, {"_rad", "rad"},    {"_kg", "kg"},
      {"_J", "J"},         {"_W", "W"},       {"_A", "A"},        {"_V", "V"},
      {"_m", "m"},         {"_s", "s"}};
  for (const auto& [suffix, unit] : kUnits) {
    const std::size_t n = std::strlen(suffix);
    if (key.size() > n && key.compare(key.size() - n, n, suffix) == 0) {
      std::string name = key.substr(0, key.size() - n);
      std::replace(name.begin(), name.end(), '_', ' ');
      return {name, unit};
    }
  }
  std::string name = key;
  std::replace(name.begin(), name.end(), '_', ' ');
  return {name, ""};
}

std::string format_value(const json& v) {
  if (v.is_null()) return "–";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    return std::abs(d) < 1e-3 && d != 0.0 ? fmt::format("{:.4e}", d) : fmt::format("{:.8g}", d);
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}

/// The leaves of a JSON object as (dotted key, value), in the object's order.
void flatten(const json& j, const std::string& prefix, std::vector<std::pair<std::string, json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      flatten(*it, key, out);
    } else {
      out.emplace_back(key, *it);
    }
  }
}

/// A table of one JSON object's values: quantity, value, unit.
std::string object_table(const std::string& id, const std::string& caption, const json& obj) {
  if (!obj.is_object() || obj.empty()) return {};
  std::string s = fmt::format("<table data-table=\"{}\"><caption>{}</caption>\n"
                              "<tr><th>quantity</th><th>value</th><th>unit</th><th>key</th></tr>\n",
                              html_escape(id), html_escape(caption));
  std::vector<std::pair<std::string, json>> rows;
  flatten(obj, "", rows);
  for (const auto& [key, value] : rows) {
    const auto [name, unit] = split_unit(key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1));
    s += fmt::format("<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td><td><code>{}</code></td></tr>\n",
                     html_escape(name), html_escape(format_value(value)), html_escape(unit),
                     html_escape(id + "." + key));
  }
  return s + "</table>\n";
}

/// The resolved parameters (summary.json "parameters"), one row per scenario key.
std::string parameters_table(const std::string& id, const json& params) {
  if (!params.is_object()) return {};
  std::string s = fmt::format("<table data-table=\"{}\"><caption>Resolved parameters</caption>\n"
                              "<tr><th>scenario key</th><th>value</th></tr>\n", html_escape(id));
  std::vector<std::pair<std::string, json>> rows;
  flatten(params, "", rows);
  for (const auto& [key, value] : rows) {
    s += fmt::format("<tr><td><code>{}</code></td><td class=\"num\">{}</td></tr>\n",
                     html_escape(key), html_escape(format_value(value)));
  }
  return s + "</table>\n";
}

/// The three models of a comparison side by side.
std::string models_table(const json& summary) {
  const json& models = summary["models"];
  if (!models.is_object() || models.empty()) return {};
  std::vector<std::string> keys;
  for (auto it = models.begin().value().begin(); it != models.begin().value().end(); ++it) {
    keys.push_back(it.key());
  }
  std::string s = "<table data-table=\"models\"><caption>Energy of the three models (the paper's "
                  "Fig. 11, 12)</caption>\n<tr><th>model</th>";
  for (const std::string& k : keys) {
    const auto [name, unit] = split_unit(k);
    s += fmt::format("<th>{} ({})</th>", html_escape(name), html_escape(unit));
  }
  s += "</tr>\n";
  for (auto it = models.begin(); it != models.end(); ++it) {
    s += fmt::format("<tr><td>{}</td>", html_escape(it.key()));
    for (const std::string& k : keys) {
      s += fmt::format("<td class=\"num\">{}</td>",
                       it->contains(k) ? html_escape(format_value((*it)[k])) : std::string("–"));
    }
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

/// The battery's energy chain (summary.json battery.*): chemical = terminal + R0 + RC +
/// coulombic + the energy left in the RC pairs, each with its share of the chemical energy.
std::string battery_chain_table(const json& summary) {
  if (!summary.contains("battery") || !summary["battery"].is_object()) return {};
  const json& b = summary["battery"];
  auto v = [&](const char* key) {
    return b.contains(key) && b[key].is_number() ? b[key].get<double>() : 0.0;
  };
  const double chem = v("chemical_energy_J");
  std::string s =
      "<table data-table=\"battery_chain\"><caption>Battery energy chain: chemical = terminal + "
      "R0 + RC + coulombic + ΔE_RC</caption>\n<tr><th>term</th><th>energy (J)</th>"
      "<th>share of the chemical energy</th><th>key</th></tr>\n";
  const std::pair<const char*, const char*> rows[] = {
      {"chemical_energy_J", "chemical, ∫ OCV I_chem dt"},
      {"terminal_energy_J", "at the terminals, ∫ V_t I dt"},
      {"r0_loss_J", "R0 loss"},
      {"rc_loss_J", "RC pair loss"},
      {"coulombic_loss_J", "coulombic loss"},
      {"rc_stored_J", "left in the RC pairs, ΔE_RC"},
      {"balance_residual_J", "residual"}};
  for (const auto& [key, label] : rows) {
    const double e = v(key);
    s += fmt::format("<tr><td>{}</td><td class=\"num\">{:.6g}</td><td class=\"num\">{}</td>"
                     "<td><code>battery.{}</code></td></tr>\n",
                     html_escape(label), e,
                     chem != 0.0 ? fmt::format("{:.2f} %", 100.0 * e / chem) : std::string("–"),
                     key);
  }
  return s + "</table>\n";
}

/// The balance residual relative to the energy drawn, as a one-row table.
std::string balance_table(const json& summary) {
  const json& e = summary.value("energy", json::object());
  if (!e.contains("balance_residual_J") || !e.contains("drawn_J")) return {};
  const double residual = e["balance_residual_J"].get<double>();
  const double drawn = e["drawn_J"].get<double>();
  return fmt::format(
      "<table data-table=\"balance\"><caption>Energy balance: {}</caption>\n<tr><th>residual (J)</th>"
      "<th>relative to the energy drawn</th></tr>\n"
      "<tr><td class=\"num\">{:.4e}</td><td class=\"num\">{:.3e}</td></tr>\n</table>\n",
      html_escape(balance_equation()), residual, drawn != 0.0 ? std::abs(residual / drawn) : 0.0);
}

/// The warnings of one summary.json (simulate or compare).
std::vector<RunWarning> warnings_of(const json& file_summary) {
  const json& summary = file_summary.contains("full_run") ? file_summary["full_run"] : file_summary;
  auto number = [&](const char* pointer) { return plot_detail::number_at(summary, pointer); };
  std::vector<RunWarning> out;
  // saturation: the speed controller asked more than the supply gives
  const json* tracking = summary.contains("tracking") ? &summary["tracking"] : nullptr;
  const std::optional<double> sat = number("/tracking/saturated_time_s");
  if (tracking != nullptr && (tracking->value("saturated", false) || (sat && *sat > 0.0))) {
    out.push_back({"saturation",
                   fmt::format("The motors sat at the supply voltage ({} V) for {} s of the run: the "
                               "robot did not follow the motion (max wheel-speed error {} rad/s, "
                               "final position error {} m). The energies are those of the motion "
                               "it made, not of the one asked.",
                               fmt::format("{:g}", number("/supply/voltage_V").value_or(0.0)),
                               fmt::format("{:.4g}", sat.value_or(0.0)),
                               fmt::format("{:.3g}", number("/tracking/max_wheel_speed_error_radps").value_or(0.0)),
                               fmt::format("{:.3g}", number("/tracking/final_position_error_m").value_or(0.0)))});
  }
  // the driver's current limit held a motor: less torque than asked
  const std::optional<double> limited = number("/power_train/current_limited_s");
  if (limited && *limited > 0.0) {
    out.push_back({"current_limit",
                   fmt::format("The driver held a motor current at driver.current_limit for {} s: the "
                               "motors gave less torque than the inputs ask. The energies are those "
                               "of the motion the robot made.",
                               fmt::format("{:.4g}", *limited))});
  }
  // an unachievable profile: its top wheel speed is above the no-load speed V / K_e, which no
  // controller reaches at this supply (friction and load only lower it)
  const std::optional<double> peak = number("/tracking/peak_reference_wheel_speed_radps");
  const std::optional<double> volts = number("/supply/voltage_V");
  const std::optional<double> ke = number("/derived/back_emf_constant_wheel_Vspr");
  if (peak && volts && ke && *ke > 0.0 && *peak > *volts / *ke) {
    out.push_back({"unachievable",
                   fmt::format("The profile cannot be driven at this supply: its top wheel speed "
                               "{:.4g} rad/s is above the no-load speed V / K_e = {:g} V / {:.4g} "
                               "V·s/rad = {:.4g} rad/s.",
                               *peak, *volts, *ke, *volts / *ke)});
  }
  // balance trouble: the ledger does not close to the energy drawn
  const std::optional<double> residual = number("/energy/balance_residual_J");
  const std::optional<double> drawn = number("/energy/drawn_J");
  if (residual && drawn) {
    const double rel = *drawn > 0.0 ? std::abs(*residual) / *drawn : std::abs(*residual);
    if (!(rel <= kReportBalanceRelative)) {
      out.push_back({"balance",
                     fmt::format("The energy balance does not close: residual {:.4g} J, {:.3g} of "
                                 "the energy drawn (more than {:g}); the numbers may be wrong. "
                                 "Tighten solver.rtol and solver.atol.",
                                 *residual, rel, kReportBalanceRelative)});
    }
  }
  return out;
}

/// The warnings of a run as a list at the top of the page; empty when there are none.
std::string warnings_html(const std::vector<std::pair<std::string, RunWarning>>& warnings) {
  if (warnings.empty()) return {};
  std::string s = fmt::format("<div class=\"warnings\" data-warnings=\"{}\">\n<p><strong>Warning{}</strong></p>\n<ul>\n",
                              warnings.size(), warnings.size() == 1 ? "" : "s");
  for (const auto& [run, w] : warnings) {
    s += fmt::format("<li data-warning=\"{}\">{}{}</li>\n", html_escape(w.kind),
                     run.empty() ? std::string() : "<code>" + html_escape(run) + "</code>: ",
                     html_escape(w.text));
  }
  return s + "</ul>\n</div>\n";
}

/// Every figure of a run folder, the PNG inline as a data: URI.
std::string figures_html(const fs::path& run_dir, const std::string& run_name) {
  std::string s = "<div class=\"figures\">\n";
  for (const Figure& f : read_figure_index(run_dir)) {
    const std::string png = read_bytes(f.png);
    s += fmt::format(
        "<figure id=\"fig-{0}-{1}\"><img data-figure=\"{0}/{1}\" alt=\"{2}\" width=\"1200\" "
        "src=\"data:image/png;base64,{3}\"><figcaption>{2} <code>{4}</code></figcaption></figure>\n",
        html_escape(run_name), html_escape(f.name), html_escape(f.title), base64_encode(png),
        html_escape("figures/" + f.name + ".svg"));
  }
  return s + "</div>\n";
}

/// The sections of one simulate or compare folder.
std::string run_html(const fs::path& run_dir, const std::string& run_name, const std::string& title,
                     int level) {
  const json file_summary = plot_detail::read_json_file(run_dir / "summary.json");
  const bool compare = file_summary.contains("full_run");
  const json& summary = compare ? file_summary["full_run"] : file_summary;
  const std::string h = fmt::format("h{}", level);
  std::string s = fmt::format("<section class=\"run\" data-run=\"{}\">\n<{}>{}</{}>\n",
                              html_escape(run_name), h, html_escape(title), h);
  const std::string hh = fmt::format("h{}", level + 1);
  s += fmt::format("<{0}>Summary</{0}>\n", hh);
  if (compare) {
    s += models_table(file_summary);
    s += object_table("differences", "Differences between the models", file_summary["differences"]);
  }
  s += object_table("energy", "Energies and losses", summary.value("energy", json::object()));
  s += balance_table(summary);
  s += battery_chain_table(summary);
  if (summary.contains("battery")) s += object_table("battery", "Battery", summary["battery"]);
  s += object_table("peak", "Peaks", summary.value("peak", json::object()));
  s += object_table("final", "Final state", summary.value("final", json::object()));
  s += object_table("solver", "Solver statistics", summary.value("solver", json::object()));
  s += object_table("derived", "Derived constants", summary.value("derived", json::object()));
  if (summary.contains("tracking")) {
    s += object_table("tracking", "Speed control", summary["tracking"]);
  }
  s += fmt::format("<{0}>Figures</{0}>\n", hh);
  s += figures_html(run_dir, run_name);
  s += fmt::format("<{0}>Scenario</{0}>\n", hh);
  const fs::path scenario = run_dir / "scenario.toml";
  std::error_code ec;
  if (fs::exists(scenario, ec)) {
    s += "<p>The resolved scenario (<code>scenario.toml</code>); <code>ddmr simulate "
         "scenario.toml</code> reruns it.</p>\n";
    s += "<pre data-scenario>" + html_escape(read_bytes(scenario)) + "</pre>\n";
  }
  s += parameters_table("parameters", summary.value("parameters", json::object()));
  return s + "</section>\n";
}

/// How the paper's statement of a check relates to ddmr's result: "differs: reason", "agrees".
std::string paper_verdict_cell(const json& c) {
  const std::string verdict = c.value("paper_verdict", "");
  const std::string reason = c.value("paper_reason", "");
  return reason.empty() ? verdict : verdict + ": " + reason;
}

/// Every check of a reproduce folder beside the paper's statement.
std::string checks_html(const json& checks) {
  std::string s = "<table data-table=\"checks\"><caption>Checks of the paper's tests</caption>\n"
                  "<tr><th>test</th><th>check</th><th>computed</th><th>expected</th><th>unit</th>"
                  "<th>verdict</th><th>reference</th><th>the paper says</th>"
                  "<th>the paper's statement against ddmr</th></tr>\n";
  for (const json& c : checks.value("checks", json::array())) {
    const std::string relation = c.value("relation", "");
    const double expected = c.value("expected", 0.0);
    std::string expect;
    if (relation == "equal") {
      expect = fmt::format("{:.10g} ± {:.2g}", expected, c.value("tolerance", 0.0));
    } else {
      expect = fmt::format("{} {:.6g}", relation == "less" ? "<" : ">", expected);
    }
    const bool pass = c.value("pass", false);
    s += fmt::format(
        "<tr><td>{}</td><td>{}</td><td class=\"num\">{:.10g}</td><td class=\"num\">{}</td>"
        "<td>{}</td><td class=\"{}\">{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        html_escape(c.value("test", "")), html_escape(c.value("name", "")),
        c.value("computed", 0.0), html_escape(expect), html_escape(c.value("unit", "")),
        pass ? "pass" : "fail", pass ? "PASS" : "FAIL", html_escape(c.value("reference", "")),
        html_escape(c.value("paper", "")), html_escape(paper_verdict_cell(c)));
  }
  s += "</table>\n";
  const json notes = checks.value("notes", json::array());
  if (!notes.empty()) {
    s += "<h3>The paper's statements reported, not checked</h3>\n<ul>\n";
    for (const json& n : notes) {
      if (n.is_string()) s += "<li>" + html_escape(n.get<std::string>()) + "</li>\n";
    }
    s += "</ul>\n";
  }
  return s;
}

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", "Liberation Sans", Arial, sans-serif; margin: 2em auto;
       max-width: 1260px; color: #222; line-height: 1.4; }
h1 { font-size: 1.7em; } h2 { border-bottom: 2px solid #0072B2; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.8em 0 1.4em; font-size: 0.92em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; vertical-align: top; }
th { background: #eef3f8; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.pass { background: #d9f2e3; color: #0b5d2a; font-weight: bold; }
td.fail { background: #f9dcdc; color: #8a1010; font-weight: bold; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; }
div.warnings { background: #fff4d6; border: 2px solid #d59b00; padding: 0.4em 1em; margin: 1em 0; }
div.wide { overflow-x: auto; }
div.notes { background: #eef3f8; border: 1px solid #9db3c8; padding: 0.4em 1em; margin: 1em 0; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
nav ul { columns: 2; }
)";

}  // namespace

std::vector<RunWarning> run_warnings(const fs::path& run_dir) {
  return warnings_of(plot_detail::read_json_file(run_dir / "summary.json"));
}

fs::path write_report(const fs::path& dir, const PlotOptions& options) {
  const RunKind kind = detect_run_kind(dir);
  write_figures(dir, options);
  std::string body;
  std::string title;
  std::vector<std::pair<std::string, RunWarning>> warnings;  // (run folder, warning)
  if (kind == RunKind::reproduce) {
    const json checks = plot_detail::read_json_file(dir / "checks.json");
    for (const json& run : checks.value("runs", json::array())) {
      const std::string name = run.value("dir", "");
      for (RunWarning& w : run_warnings(dir / name)) {
        warnings.emplace_back(name, std::move(w));
      }
    }
    const bool all = checks.value("all_passed", false);
    title = "ddmr: the paper's three tests reproduced";
    body += fmt::format("<p class=\"verdict\" data-all-passed=\"{}\">{}</p>\n", all ? "true" : "false",
                        all ? "Every check passes." : "At least one check FAILS.");
    body += "<nav><ul>\n";
    for (const json& run : checks.value("runs", json::array())) {
      body += fmt::format("<li><a href=\"#run-{0}\">{1}</a></li>\n",
                          html_escape(run.value("dir", "")), html_escape(run.value("title", "")));
    }
    body += "</ul></nav>\n<h2>Checks</h2>\n";
    body += checks_html(checks);
    for (const json& run : checks.value("runs", json::array())) {
      const std::string name = run.value("dir", "");
      body += fmt::format("<div id=\"run-{}\">\n", html_escape(name));
      body += run_html(dir / name, name, run.value("title", name), 2);
      body += "</div>\n";
    }
  } else if (kind == RunKind::endurance) {
    title = "ddmr endurance";
    json e = plot_detail::read_json_file(dir / "endurance.json");
    json battery = e.contains("battery") ? e["battery"] : json::object();
    e.erase("battery");
    body += "<section class=\"run\" data-run=\"" + html_escape(dir.filename().string()) + "\">\n";
    body += "<h2>Summary</h2>\n";
    body += object_table("endurance", "Endurance (endurance.json)", e);
    body += object_table("battery", "Battery parameters", battery);
    body += "<h2>Figures</h2>\n";
    body += figures_html(dir, dir.filename().string());
    body += "</section>\n";
  } else {
    title = kind == RunKind::compare ? "ddmr compare: full, mixed and motor energy models"
                                     : "ddmr simulate";
    for (RunWarning& w : run_warnings(dir)) {
      warnings.emplace_back("", std::move(w));
    }
    body += run_html(dir, dir.filename().string(), "Run " + dir.filename().string(), 2);
  }
  const fs::path out = dir / "report.html";
  write_file_atomic(out, report_page(title, dir, warnings_html(warnings), body));
  return out;
}

std::pair<std::string, std::string> report_quantity_unit(const std::string& key) {
  return split_unit(key);
}

std::string report_value_text(const json& value) { return format_value(value); }

std::string report_warnings_html(const std::vector<std::pair<std::string, RunWarning>>& warnings) {
  return warnings_html(warnings);
}

std::string report_figures_html(const fs::path& run_dir, const std::string& run_name) {
  return figures_html(run_dir, run_name);
}

std::string report_page(const std::string& title, const fs::path& dir, const std::string& top,
                        const std::string& body) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  // No network: the page may load nothing but its own inline data.
  html += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
          "img-src data:; style-src 'unsafe-inline'\">\n";
  html += fmt::format("<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
                      html_escape(title), kStyle, html_escape(title));
  html += fmt::format("<p>Written by ddmr {} from the output folder <code>{}</code>. The figures "
                      "are also in each run's <code>figures/</code> folder as SVG and PNG.</p>\n",
                      kVersion, html_escape(dir.filename().string()));
  return html + top + body + "</body>\n</html>\n";
}

json read_output_json(const fs::path& path) { return plot_detail::read_json_file(path); }

}  // namespace ddmr
