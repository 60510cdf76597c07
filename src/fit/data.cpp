#include "ddmr/fit/data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/sim/run.hpp"

namespace ddmr {

namespace {

using text::in_quotes;

using text::parse_double;
using text::trim;

const std::vector<std::string>& steady_columns() {
  static const std::vector<std::string> c = {"speed_mps", "power_W", "wheel_speed_radps",
                                             "current_A"};
  return c;
}

/// Column names without a unit, as a user may write them, and what they may mean.
std::string unit_hint(std::string_view name) {
  static const std::vector<std::pair<std::string, std::string>> bare = {
      {"time", "time_s"},
      {"t", "time_s"},
      {"current", "current_right_A, current_left_A or current_A"},
      {"voltage", "voltage_right_V or voltage_left_V"},
      {"speed", "speed_mps (m/s) or wheel_speed_radps (rad/s)"},
      {"wheel_speed", "wheel_speed_radps (rad/s)"},
      {"power", "power_W"},
      {"heading", "heading_rad"},
      {"x", "x_m"},
      {"y", "y_m"}};
  for (const auto& [b, meaning] : bare) {
    if (name == b) return "the unit cannot be told from the name; write " + meaning;
  }
  return {};
}

}  // namespace

int MeasuredData::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> MeasuredData::output_columns() const {
  std::vector<std::string> out;
  for (const std::string& c : columns) {
    if (c == "time_s" || c == "voltage_right_V" || c == "voltage_left_V" || c == "speed_mps" ||
        c == "wheel_speed_radps") {
      if (!(c == "speed_mps" && kind == DataKind::timeseries)) continue;
    }
    out.push_back(c);
  }
  return out;
}

const std::vector<std::string>& timeseries_data_columns() {
  static const std::vector<std::string> c = [] {
    // the inputs first, then every other column of timeseries.csv (a ddmr run's own file fits)
    std::vector<std::string> v = {"time_s", "voltage_right_V", "voltage_left_V"};
    for (const auto* cols : {&kSampleColumns}) {
      for (const SampleColumn& k : *cols)
        if (std::find(v.begin(), v.end(), k.name) == v.end()) v.emplace_back(k.name);
    }
    for (const SampleColumn& k : kBatteryColumns) v.emplace_back(k.name);
    return v;
  }();
  return c;
}

MeasuredData parse_measured_data(std::string_view text, const std::string& display) {
  MeasuredData d;
  d.file = display;
  std::vector<std::uint32_t> header_cols;
  std::uint32_t header_line = 0;
  std::uint32_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (trim(line).empty()) continue;
    const auto fields = text::split_csv_fields(line);
    if (d.columns.empty()) {
      // the header: every name known, none twice
      header_line = line_no;
      std::vector<std::string> known = timeseries_data_columns();
      for (const auto& c : steady_columns())
        if (std::find(known.begin(), known.end(), c) == known.end()) known.push_back(c);
      for (const auto& [name, col] : fields) {
        const SourcePos at{display, line_no, col};
        const std::string n(name);
        double ignored = 0.0;
        if (parse_double(name, ignored)) {
          throw InputError(at, "", "the first line must be a header of column names",
                           "names such as time_s, voltage_right_V, voltage_left_V, current_right_A",
                           in_quotes(n));
        }
        if (std::find(known.begin(), known.end(), n) == known.end()) {
          std::string hint = unit_hint(n);
          if (hint.empty()) {
            const std::string guess = text::closest(n, known);
            if (!guess.empty()) hint = "did you mean " + in_quotes(guess) + "?";
          }
          throw InputError(at, "", "unknown column",
                           "a column of timeseries.csv (time_s, voltage_right_V, ...) or of a "
                           "steady-state table (speed_mps, power_W, wheel_speed_radps, current_A)",
                           in_quotes(n), hint);
        }
        if (std::find(d.columns.begin(), d.columns.end(), n) != d.columns.end())
          throw InputError(at, "", "repeated column", "each column once", in_quotes(n));
        d.columns.push_back(n);
        header_cols.push_back(col);
      }
      d.values.assign(d.columns.size(), {});
      continue;
    }
    if (fields.size() != d.columns.size()) {
      throw InputError(SourcePos{display, line_no, fields.back().second}, "",
                       "wrong number of values",
                       fmt::format("{} values, one per column of the header (line {})",
                                   d.columns.size(), header_line),
                       fmt::format("{}", fields.size()));
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      double v = 0.0;
      if (!parse_double(fields[c].first, v) || !std::isfinite(v)) {
        throw InputError(SourcePos{display, line_no, fields[c].second}, d.columns[c],
                         "not a finite number", "a finite number",
                         in_quotes(std::string(fields[c].first)));
      }
      d.values[c].push_back(v);
    }
    d.lines.push_back(line_no);
  }
  const SourcePos top{display, header_line ? header_line : 1, 1};
  if (d.columns.empty()) throw InputError(SourcePos{display, 1, 1}, "", "no header", "a header line of column names", "an empty file");
  auto has = [&](const char* n) { return d.column(n) >= 0; };
  auto require = [&](const char* n, const char* why) {
    if (!has(n)) throw InputError(top, n, "missing column", why, "a header without it");
  };
  if (has("time_s")) {
    d.kind = DataKind::timeseries;
    require("voltage_right_V", "time_s, voltage_right_V, voltage_left_V: the voltages drive the model");
    require("voltage_left_V", "time_s, voltage_right_V, voltage_left_V: the voltages drive the model");
    for (const auto& c : steady_columns()) {
      if (c != "speed_mps" && c != "power_W" && has(c.c_str()))
        throw InputError(top, c, "a steady-state column in a time series",
                         "the columns of timeseries.csv", in_quotes(c),
                         c == "current_A" ? "write current_right_A or current_left_A" : "write wheel_speed_right_radps or wheel_speed_left_radps");
    }
    if (d.output_columns().empty())
      throw InputError(top, "", "missing column", "at least one measured output (current_right_A, wheel_speed_right_radps, power_W, ...)", "only inputs");
    const auto& t = d.values[d.column("time_s")];
    for (std::size_t r = 1; r < t.size(); ++r) {
      if (!(t[r] > t[r - 1])) {
        throw InputError(SourcePos{display, d.lines[r], header_cols[d.column("time_s")]}, "time_s",
                         "time not increasing", fmt::format("a time > {} s (the row before)", text::num_text(t[r - 1])),
                         text::num_text(t[r]));
      }
    }
    if (t.size() < 2) throw InputError(top, "time_s", "too few rows", "at least 2 rows", fmt::format("{}", t.size()));
  } else if (has("speed_mps") || has("power_W")) {
    d.kind = DataKind::steady_power;
    require("speed_mps", "speed_mps and power_W (a steady-state table), or time_s (a time series)");
    require("power_W", "speed_mps and power_W (a steady-state table)");
    if (d.columns.size() != 2)
      throw InputError(top, "", "extra columns in a steady-state table", "speed_mps, power_W", fmt::format("{} columns", d.columns.size()));
  } else if (has("wheel_speed_radps") || has("current_A")) {
    d.kind = DataKind::steady_current;
    require("wheel_speed_radps", "wheel_speed_radps and current_A (a steady-state table)");
    require("current_A", "wheel_speed_radps and current_A (a steady-state table)");
    if (d.columns.size() != 2)
      throw InputError(top, "", "extra columns in a steady-state table", "wheel_speed_radps, current_A", fmt::format("{} columns", d.columns.size()));
  } else {
    throw InputError(top, "time_s", "missing column",
                     "time_s (a time series), speed_mps and power_W, or wheel_speed_radps and current_A",
                     "none of them");
  }
  if (d.rows() == 0) throw InputError(top, "", "no data rows", "at least one row below the header", "none");
  return d;
}

MeasuredData read_measured_data(const std::filesystem::path& path) {
  std::string why;
  const auto text = text::read_file(path, why);
  if (!text)
    throw InputError(SourcePos{path.string(), 0, 0}, "", "cannot open data file",
                     "a readable CSV file", why);
  return parse_measured_data(*text, path.string());
}

}  // namespace ddmr
