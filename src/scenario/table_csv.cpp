// CSV tables: two columns (time_s, value) for a table signal, or a named header and more columns
// for a motion table; '#' comments, one header line, every value checked with its file, line and
// column.
//
// (CSV text) => (table points)
#include <fmt/format.h>

#include <charconv>
#include <string>
#include <system_error>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

using text::in_quotes;
using text::read_file;

using text::parse_double;
using text::split_csv_fields;

std::vector<CsvRow> parse_csv_rows(std::string_view text, const std::string& display,
                                   const std::vector<std::string>& names,
                                   const std::string& expected_header, bool header_required) {
  const std::size_t ncols = names.size();
  std::vector<CsvRow> rows;
  bool seen_content = false;
  std::uint32_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (trim(line).empty()) continue;

    // the fields, each with its 1-based column (after leading blanks)
    const std::vector<std::pair<std::string_view, std::uint32_t>> fields = split_csv_fields(line);
    std::vector<double> vals(ncols, 0.0);
    bool any_number = false;
    for (std::size_t i = 0; i < fields.size() && i < ncols; ++i)
      any_number = parse_double(fields[i].first, vals[i]) || any_number;
    if (!seen_content && !any_number) {  // the header line, e.g. "time,value"
      seen_content = true;
      if (header_required) {
        // the header names the columns: they must be the expected ones, in order
        bool same = fields.size() == ncols;
        for (std::size_t i = 0; same && i < ncols; ++i) same = fields[i].first == names[i];
        if (!same) {
          std::string got;
          for (std::size_t i = 0; i < fields.size(); ++i)
            got += (i ? "," : "") + std::string(fields[i].first);
          throw InputError(SourcePos{display, line_no, 1}, "", "unexpected column names",
                           expected_header, in_quotes(got));
        }
      }
      continue;
    }
    if (!seen_content && header_required)
      throw InputError(SourcePos{display, line_no, 1}, "", "missing header line",
                       "a first line naming the columns, " + expected_header, {});
    seen_content = true;
    if (fields.size() != ncols)
      throw InputError(SourcePos{display, line_no, 1}, "",
                       fmt::format("must have {} columns", ncols), expected_header,
                       fmt::format("{} columns", fields.size()));
    CsvRow row;
    row.line = line_no;
    for (std::size_t i = 0; i < ncols; ++i) {
      const SourcePos p{display, line_no, fields[i].second};
      if (!parse_double(fields[i].first, vals[i]))
        throw InputError(p, names[i], "must be a number", "a number", in_quotes(fields[i].first));
      check_domain(vals[i], Domain::any, p, names[i]);
      row.columns.push_back(fields[i].second);
    }
    row.values = std::move(vals);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<TablePoint> parse_csv(std::string_view text, const std::string& display) {
  const std::vector<CsvRow> rows = parse_csv_rows(text, display, {"time", "value"}, "time,value",
                                                  false);
  std::vector<TablePoint> pts;
  std::vector<SourcePos> where;
  std::vector<std::string> keys;
  for (const CsvRow& r : rows) {
    pts.push_back({r.values[0], r.values[1]});
    where.push_back(SourcePos{display, r.line, r.columns[0]});
    keys.push_back("");
  }
  check_points(pts, where, keys, SourcePos{display}, "");
  return pts;
}

}  // namespace ddmr::scenario_detail

namespace ddmr {

std::vector<TablePoint> read_table_csv(const std::filesystem::path& path,
                                       const std::string& display_name) {
  std::string why;
  const auto text = text::read_file(path, why);
  if (!text)
    throw InputError(SourcePos{display_name}, "", "cannot open table file (" + why + ")",
                     "a readable CSV file", text::in_quotes(path.string()));
  return scenario_detail::parse_csv(*text, display_name);
}

}  // namespace ddmr
