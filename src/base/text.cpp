#include "ddmr/base/text.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

namespace ddmr::text {

/// Shortest text that reads back to the same double ("0.7", "1e-08", "inf", "nan").
std::string num_text(double v) { return fmt::format("{}", v); }

/// User text for a message: control characters escaped, so that a message stays one line.
std::string printable(std::string_view s) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02X}", static_cast<unsigned>(c));
    } else {
      out += ch;
    }
  }
  return out;
}

std::string in_quotes(std::string_view s) { return "\"" + printable(s) + "\""; }

std::string toml_quote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) out += sep;
    out += v[i];
  }
  return out;
}

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

/// The candidate closest to `word`, if it is close enough to be a likely typo; else empty.
std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(1, (word.size() + 2) / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best;
}


/// Reads a whole regular file of at most kMaxInputFileBytes, or nullopt with a reason.
std::optional<std::string> read_file(const std::filesystem::path& p, std::string& why) {
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) {
    why = "no such file";
    return std::nullopt;
  }
  if (std::filesystem::is_directory(p, ec)) {
    why = "is a directory";
    return std::nullopt;
  }
  // A device or a pipe could be endless (/dev/zero) or block forever (/dev/stdin).
  if (!std::filesystem::is_regular_file(p, ec)) {
    why = "not a regular file";
    return std::nullopt;
  }
  if (const auto size = std::filesystem::file_size(p, ec); !ec && size > kMaxInputFileBytes) {
    why = fmt::format("larger than {} MiB", kMaxInputFileBytes >> 20);
    return std::nullopt;
  }
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    why = "cannot be read";
    return std::nullopt;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    why = "cannot be read";
    return std::nullopt;
  }
  return ss.str();
}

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

std::vector<std::pair<std::string_view, std::uint32_t>> split_csv_fields(std::string_view line) {
  std::vector<std::pair<std::string_view, std::uint32_t>> fields;
  std::size_t f0 = 0;
  while (true) {
    const auto comma = line.find(',', f0);
    const std::string_view raw =
        line.substr(f0, comma == std::string_view::npos ? line.size() - f0 : comma - f0);
    const auto lead = raw.find_first_not_of(" \t");
    const std::size_t col = f0 + (lead == std::string_view::npos ? 0 : lead) + 1;
    fields.emplace_back(trim(raw), static_cast<std::uint32_t>(col));
    if (comma == std::string_view::npos) break;
    f0 = comma + 1;
  }
  return fields;
}

}  // namespace ddmr::text
