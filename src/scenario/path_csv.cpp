// Path files: CSV rows of x_m,y_m, an optional header, '#' comments; every value checked with its
// file, line and column.
//
// (CSV text) => (waypoints)
#include "ddmr/scenario/path_csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <utility>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr {

namespace {

constexpr const char* kHeader = "x_m,y_m";
constexpr double kSamePoint = 1e-9;  // m, as path_from_waypoints

}  // namespace

std::vector<std::array<double, 2>> parse_path_csv(std::string_view text,
                                                  const std::string& display) {
  using text::in_quotes;
  using text::num_text;
  std::vector<std::array<double, 2>> pts;
  std::uint32_t prev_line = 0;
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
    if (text::trim(line).empty()) continue;
    const auto fields = text::split_csv_fields(line);
    double v[2] = {0.0, 0.0};
    bool any_number = false;
    for (std::size_t i = 0; i < fields.size() && i < 2; ++i)
      any_number = text::parse_double(fields[i].first, v[i]) || any_number;
    if (!seen_content && !any_number) {
      // the header: if given, it names the columns
      seen_content = true;
      if (fields.size() != 2 || fields[0].first != "x_m" || fields[1].first != "y_m") {
        std::string got;
        for (std::size_t i = 0; i < fields.size(); ++i)
          got += (i ? "," : "") + std::string(fields[i].first);
        throw InputError(SourcePos{display, line_no, 1}, "", "unexpected column names", kHeader,
                         in_quotes(got));
      }
      continue;
    }
    seen_content = true;
    if (fields.size() != 2)
      throw InputError(SourcePos{display, line_no, 1}, "", "must have 2 columns", kHeader,
                       fmt::format("{} columns", fields.size()));
    static const char* const names[2] = {"x_m", "y_m"};
    for (std::size_t i = 0; i < 2; ++i) {
      const SourcePos p{display, line_no, fields[i].second};
      if (!text::parse_double(fields[i].first, v[i]))
        throw InputError(p, names[i], "must be a number", "a number", in_quotes(fields[i].first));
      if (!std::isfinite(v[i]))
        throw InputError(p, names[i], "must be finite", "a finite number", num_text(v[i]));
    }
    if (!pts.empty()) {
      const double d = std::hypot(v[0] - pts.back()[0], v[1] - pts.back()[1]);
      if (d <= kSamePoint)
        throw InputError(
            SourcePos{display, line_no, fields[0].second}, "",
            fmt::format("repeats the point on line {}", prev_line),
            "a point more than 1e-09 m from the one before",
            fmt::format("({}, {}), {} m away", num_text(v[0]), num_text(v[1]), num_text(d)));
    }
    pts.push_back({v[0], v[1]});
    prev_line = line_no;
  }
  if (pts.empty())
    throw InputError(SourcePos{display}, "", "no points", "at least one row x_m,y_m", "none");
  return pts;
}

std::vector<std::array<double, 2>> read_path_csv(const std::filesystem::path& path,
                                                 const std::string& display) {
  std::string why;
  const auto text = text::read_file(path, why);
  if (!text)
    throw InputError(SourcePos{display}, "", "cannot open path file (" + why + ")",
                     "a readable CSV file", text::in_quotes(path.string()));
  return parse_path_csv(*text, display);
}

}  // namespace ddmr
