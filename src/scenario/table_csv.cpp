// Two-column CSV tables (time_s, value): '#' comments, one optional header line, every value
// checked with its file, line and column.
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

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars does not take a leading '+'
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::vector<TablePoint> parse_csv(std::string_view text, const std::string& display) {
  std::vector<TablePoint> pts;
  std::vector<SourcePos> where;
  std::vector<std::string> keys;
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

    // Split on commas, keeping each field's 1-based column (after leading blanks).
    std::vector<std::pair<std::string_view, std::uint32_t>> fields;
    std::size_t f0 = 0;
    while (true) {
      const auto comma = line.find(',', f0);
      const std::string_view raw =
          line.substr(f0, comma == std::string_view::npos ? line.size() - f0 : comma - f0);
      const auto lead = raw.find_first_not_of(" \t");
      const std::size_t col = f0 + (lead == std::string_view::npos ? 0 : lead);
      fields.emplace_back(trim(raw), static_cast<std::uint32_t>(col + 1));
      if (comma == std::string_view::npos) break;
      f0 = comma + 1;
    }
    double vals[2] = {0.0, 0.0};
    bool any_number = false;
    for (std::size_t i = 0; i < fields.size() && i < 2; ++i)
      any_number = parse_double(fields[i].first, vals[i]) || any_number;
    if (!seen_content && !any_number) {  // the optional header line, e.g. "time,value"
      seen_content = true;
      continue;
    }
    seen_content = true;
    if (fields.size() != 2)
      throw InputError(SourcePos{display, line_no, 1}, "", "must have 2 columns", "time,value",
                       fmt::format("{} columns", fields.size()));
    for (std::size_t i = 0; i < 2; ++i) {
      const SourcePos p{display, line_no, fields[i].second};
      const std::string name = i == 0 ? "time" : "value";
      if (!parse_double(fields[i].first, vals[i]))
        throw InputError(p, name, "must be a number", "a number", in_quotes(fields[i].first));
      check_domain(vals[i], Domain::any, p, name);
    }
    pts.push_back({vals[0], vals[1]});
    where.push_back(SourcePos{display, line_no, fields[0].second});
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
