// The files of an output folder as the figures read them (docs/figures.md): timeseries.csv,
// memory-mapped and parsed only in the columns a figure needs, and summary.json.
//   (output folder files) => (columns, rows as doubles, summary JSON)
// Internal to the report layer.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr::plot_detail {

namespace fs = std::filesystem;
using nlohmann::json;

/// Throws InputError at FILE:LINE:COL (0 = unknown) with the key, problem, expectation and value.
[[noreturn]] void input_error(const fs::path& file, std::uint64_t line, std::uint64_t col,
                              const std::string& key, const std::string& problem,
                              const std::string& expected = {}, const std::string& got = {});

/// A read-only memory map of a whole file.
class MappedFile {
 public:
  /// Maps the file; throws InputError when it cannot be opened or mapped.
  explicit MappedFile(const fs::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  /// The first byte (nullptr for an empty file).
  const char* begin() const { return data_; }
  /// One past the last byte.
  const char* end() const { return data_ + size_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

/// timeseries.csv: its header, and a parser of its rows.
class Csv {
 public:
  /// Maps the file and reads its header; throws InputError if there is no header line.
  explicit Csv(fs::path path);

  const fs::path& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  /// The index of a column by name, or -1.
  int column(const std::string& name) const {
    const auto it = std::find(columns_.begin(), columns_.end(), name);
    return it == columns_.end() ? -1 : static_cast<int>(it - columns_.begin());
  }
  bool has(const std::string& name) const { return column(name) >= 0; }

  /// The data rows: from the first byte after the header to the end of the file.
  const char* data_begin() const { return data_; }
  const char* data_end() const { return file_.end(); }

  /// Where the row after the middle of [begin, end) starts (end if there is none).
  static const char* split_point(const char* begin, const char* end) {
    const char* mid = begin + (end - begin) / 2;
    const char* nl = static_cast<const char*>(std::memchr(mid, '\n', end - mid));
    return nl == nullptr ? end : nl + 1;
  }

  /// Calls f(values, line) for every data row in [begin, end) (whole rows; the first on line
  /// `first_line`); only the columns with wanted[i] are parsed. With validate false, a row's rest
  /// after its last wanted column is skipped unchecked (for a second pass over a checked file).
  template <class F>
  void for_each_row(const std::vector<char>& wanted, F&& f, const char* begin = nullptr,
                    const char* end = nullptr, std::uint64_t first_line = 2,
                    bool validate = true) const {
    std::vector<double> v(columns_.size(), 0.0);
    const char* p = begin != nullptr ? begin : data_;
    const char* e = end != nullptr ? end : file_.end();
    std::size_t last_wanted = 0;
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      if (wanted[i]) last_wanted = i;
    }
    std::uint64_t line = first_line;
    for (; p < e; ++line) {
      if (*p == '\n' || (*p == '\r' && p + 1 < e && p[1] == '\n')) {  // a blank line
        p += *p == '\r' ? 2 : 1;
        continue;
      }
      p = parse_row(p, e, line, wanted, v.data(), validate ? columns_.size() : last_wanted + 1);
      if (!validate) {
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', e - p));
        p = nl == nullptr ? e : nl + 1;
      }
      f(static_cast<const double*>(v.data()), line);
    }
  }

  /// The values of the first and the last data row (all columns). Throws if there is none.
  std::pair<std::vector<double>, std::vector<double>> first_and_last() const {
    const std::vector<char> all(columns_.size(), 1);
    const char* e = file_.end();
    const char* p = data_;
    while (p < e && (*p == '\n' || *p == '\r')) ++p;
    if (p >= e) input_error(path_, 2, 1, "", "no data rows", "at least one row after the header");
    std::vector<double> first(columns_.size()), last(columns_.size());
    parse_row(p, e, 2, all, first.data());
    const char* q = e;
    while (q > p && (q[-1] == '\n' || q[-1] == '\r')) --q;
    const char* s = q;
    while (s > p && s[-1] != '\n') --s;
    try {
      parse_row(s, e, 0, all, last.data());
    } catch (const InputError&) {
      for_each_row(all, [](const double*, std::uint64_t) {});  // names the line
      throw;
    }
    return {std::move(first), std::move(last)};
  }

 private:
  /// Parses the first `fields` fields of the row at p (all of them: the whole row, checked).
  const char* parse_row(const char* p, const char* e, std::uint64_t line,
                        const std::vector<char>& wanted, double* v,
                        std::size_t fields = static_cast<std::size_t>(-1)) const {
    const char* row = p;
    const std::size_t n = columns_.size();
    const std::size_t stop = std::min(n, fields);
    for (std::size_t i = 0; i < stop; ++i) {
      const char* field = p;
      if (wanted[i]) {
        const auto [q, ec] = std::from_chars(p, e, v[i]);
        const bool ends = q == e || *q == ',' || *q == '\n' || *q == '\r';
        if (ec != std::errc() || !ends || !std::isfinite(v[i])) {
          const char* fe = field;
          while (fe < e && *fe != ',' && *fe != '\n' && *fe != '\r') ++fe;
          std::string got(field, std::min<std::size_t>(fe - field, 40));
          // what the file holds is shown escaped, so that the message stays one line
          input_error(path_, line, field - row + 1, text::printable(columns_[i]),
                      fe == field ? "empty field" : "not a finite number", "a number",
                      "'" + text::printable(got) + "'");
        }
        p = q;
      } else {
        while (p < e && *p != ',' && *p != '\n' && *p != '\r') ++p;
      }
      const bool last_field = i + 1 == n;
      if (i + 1 == stop && !last_field) break;  // the caller skips the rest of the row
      if (!last_field) {
        if (p >= e || *p != ',') {
          input_error(path_, line, p - row + 1, "", "too few fields",
                      fmt::format("{} fields", n), fmt::format("{}", i + 1));
        }
        ++p;
      } else {
        if (p < e && *p == ',') {
          input_error(path_, line, p - row + 1, "", "too many fields", fmt::format("{} fields", n),
                      "more");
        }
        if (p < e && *p == '\r') ++p;
        if (p < e && *p == '\n') ++p;
      }
    }
    return p;
  }

  fs::path path_;
  MappedFile file_;
  std::vector<std::string> columns_;
  const char* data_ = nullptr;
};

/// summary.json or checks.json, parsed; a syntax error names its line.
json read_json_file(const fs::path& path);

/// A number at a JSON pointer, or nullopt.
std::optional<double> number_at(const json& j, const std::string& pointer);

/// Models of a compare run: the MODEL of every power_MODEL_W column other than right and left.
std::vector<std::string> compare_models(const std::vector<std::string>& columns);

}  // namespace ddmr::plot_detail
