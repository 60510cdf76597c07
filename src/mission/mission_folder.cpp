// (DIR/summary.json, DIR/legs.csv, DIR/path.csv) => MissionFolder, each file checked
#include "ddmr/mission/mission_folder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string_view>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/mission/mission_output.hpp"
#include "ddmr/report/report.hpp"

namespace ddmr {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The hint for a file a mission folder lacks: the run writes them all.
std::string rerun_hint(const MissionFolder& f) {
  const std::string mission = f.summary.is_object() && f.summary.contains("mission") &&
                                      f.summary["mission"].is_object()
                                  ? f.summary["mission"].value("file", "MISSION.toml")
                                  : "MISSION.toml";
  return fmt::format("ddmr mission {} --out {} writes it", mission, f.dir.string());
}

/// The lines of a small CSV file (legs.csv, path.csv), with their 1-based numbers; empty lines
/// (the last newline) left out.
std::vector<std::pair<std::uint32_t, std::string>> csv_lines(const MissionFolder& f,
                                                             const fs::path& file) {
  std::string why;
  const std::optional<std::string> text = text::read_file(file, why);
  if (!text) throw InputError(SourcePos{file.string()}, "", "cannot open file", "", why, rerun_hint(f));
  std::vector<std::pair<std::uint32_t, std::string>> lines;
  std::size_t b = 0;
  std::uint32_t n = 0;
  while (b < text->size()) {
    std::size_t e = text->find('\n', b);
    if (e == std::string::npos) e = text->size();
    ++n;
    if (e > b) lines.emplace_back(n, text->substr(b, e - b));
    b = e + 1;
  }
  if (lines.empty()) throw InputError(SourcePos{file.string(), 1, 1}, "", "empty file", "a header line");
  return lines;
}

/// Checks the header line (line `n` of FILE) against the columns expected, in order.
void check_header(const fs::path& file, std::uint32_t n, const std::string& line,
                  const std::vector<std::string>& columns) {
  const auto fields = text::split_csv_fields(line);
  const std::string want = text::join(columns, ",");
  for (std::size_t i = 0; i < std::max(fields.size(), columns.size()); ++i) {
    const std::uint32_t col = i < fields.size() ? fields[i].second : static_cast<std::uint32_t>(line.size() + 1);
    if (i >= fields.size())
      throw InputError(SourcePos{file.string(), n, col}, columns[i], "missing column", want);
    if (i >= columns.size() || fields[i].first != columns[i])
      throw InputError(SourcePos{file.string(), n, col}, "", "unexpected column", want,
                       text::in_quotes(fields[i].first));
  }
}

/// legs.csv: the header is kLegColumns (soc_end only with a battery); every row has as many cells.
void read_legs(MissionFolder& f) {
  const fs::path file = f.dir / "legs.csv";
  const auto lines = csv_lines(f, file);
  const bool battery = text::split_csv_fields(lines[0].second).size() == kLegColumns.size();
  for (std::string_view c : kLegColumns)
    if (battery || c != "soc_end") f.leg_columns.emplace_back(c);
  check_header(file, lines[0].first, lines[0].second, f.leg_columns);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto& [n, line] = lines[i];
    const auto fields = text::split_csv_fields(line);
    if (fields.size() != f.leg_columns.size())
      throw InputError(SourcePos{file.string(), n, fields.back().second}, "",
                       fields.size() < f.leg_columns.size() ? "too few fields" : "too many fields",
                       fmt::format("{} fields", f.leg_columns.size()), fmt::format("{}", fields.size()));
    std::vector<std::string> row;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double v = 0.0;
      // energy_per_m_J is empty for a leg that drove less than 1 mm
      const bool blank_ok = f.leg_columns[k] == "energy_per_m_J" && fields[k].first.empty();
      if (!blank_ok && !(text::parse_double(fields[k].first, v) && std::isfinite(v)))
        throw InputError(SourcePos{file.string(), n, fields[k].second}, f.leg_columns[k],
                         "not a finite number", "a number", text::in_quotes(fields[k].first));
      row.emplace_back(fields[k].first);
    }
    const json& legs = f.summary["legs"];
    const std::size_t k = f.leg_rows.size();
    if (k < legs.size() && row[0] != std::to_string(legs[k]["leg"].get<long long>()))
      throw InputError(SourcePos{file.string(), n, 1}, "leg", "does not match summary.json",
                       fmt::format("{}, the leg of summary.json's legs[{}]",
                                   legs[k]["leg"].get<long long>(), k),
                       text::in_quotes(row[0]));
    f.leg_rows.push_back(std::move(row));
  }
}

/// path.csv: leg,x_m,y_m; the legs 0 .. n-1 in order, each with at least one point.
void read_path(MissionFolder& f, std::size_t legs) {
  const fs::path file = f.dir / "path.csv";
  const auto lines = csv_lines(f, file);
  std::vector<std::string> columns(kPathColumns.begin(), kPathColumns.end());
  check_header(file, lines[0].first, lines[0].second, columns);
  f.planned.assign(legs, {});
  std::size_t last = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto& [n, line] = lines[i];
    const auto fields = text::split_csv_fields(line);
    if (fields.size() != columns.size())
      throw InputError(SourcePos{file.string(), n, fields.back().second}, "",
                       fields.size() < columns.size() ? "too few fields" : "too many fields",
                       "3 fields", fmt::format("{}", fields.size()));
    double v[3];
    for (std::size_t k = 0; k < 3; ++k)
      if (!(text::parse_double(fields[k].first, v[k]) && std::isfinite(v[k])))
        throw InputError(SourcePos{file.string(), n, fields[k].second}, columns[k],
                         "not a finite number", "a number", text::in_quotes(fields[k].first));
    const double leg = v[0];
    if (!(leg >= static_cast<double>(last) && leg < static_cast<double>(legs) && leg == std::floor(leg)))
      throw InputError(SourcePos{file.string(), n, fields[0].second}, "leg", "not a leg of the mission",
                       fmt::format("a leg index from {} to {}, in order", last, legs - 1),
                       text::in_quotes(fields[0].first));
    last = static_cast<std::size_t>(leg);
    f.planned[last].emplace_back(v[1], v[2]);
  }
  for (std::size_t k = 0; k < legs; ++k)
    if (f.planned[k].empty())
      throw InputError(SourcePos{file.string()}, fmt::format("leg[{}]", k), "no points",
                       fmt::format("points of each of the {} legs of summary.json", legs));
}

/// The keys of summary.json the figures and the report read.
void check_summary(const MissionFolder& f) {
  const fs::path file = f.dir / "summary.json";
  const json& j = f.summary;
  if (!j.is_object())
    throw InputError(SourcePos{file.string()}, "", "not a mission summary", "a JSON object");
  for (const char* key : {"mission", "totals"})
    if (!j.contains(key) || !j[key].is_object())
      throw InputError(SourcePos{file.string()}, key, "missing", "an object (summary.json of ddmr mission)");
  for (const char* key : {"legs", "warnings", "path_notes"})
    if (!j.contains(key) || !j[key].is_array())
      throw InputError(SourcePos{file.string()}, key, "missing", "an array (summary.json of ddmr mission)");
  if (!j["mission"].contains("legs") || !j["mission"]["legs"].is_number_unsigned() ||
      j["mission"]["legs"].get<std::size_t>() == 0)
    throw InputError(SourcePos{file.string()}, "mission.legs", "missing", "the number of legs");
  for (std::size_t i = 0; i < j["legs"].size(); ++i) {
    const json& l = j["legs"][i];
    if (!l.is_object() || !l.contains("bus_J") || !l["bus_J"].is_number() || !l.contains("name") ||
        !l["name"].is_string() || !l.contains("leg") || !l["leg"].is_number_integer())
      throw InputError(SourcePos{file.string()}, fmt::format("legs[{}]", i), "incomplete",
                       "a leg run with leg, name and bus_J");
  }
}

}  // namespace

MissionFolder read_mission_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(SourcePos{dir.string()}, "", "not an output folder", "a folder written by ddmr",
                     fs::exists(dir, ec) ? "not a folder" : "does not exist");
  MissionFolder f;
  f.dir = dir;
  f.summary = read_output_json(dir / "summary.json");
  check_summary(f);
  read_legs(f);
  const std::size_t runs = f.summary["legs"].size();
  if (f.leg_rows.size() != runs)
    throw InputError(SourcePos{(dir / "legs.csv").string()}, "", "does not match summary.json",
                     fmt::format("one row per leg run of summary.json ({})", runs),
                     fmt::format("{} rows", f.leg_rows.size()));
  read_path(f, f.summary["mission"]["legs"].get<std::size_t>());
  f.has_timeseries = fs::exists(dir / "timeseries.csv", ec);
  return f;
}

}  // namespace ddmr
