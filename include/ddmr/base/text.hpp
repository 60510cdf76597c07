// Text helpers shared by every layer that reads user input or writes messages: numbers in their
// shortest round-trip form, user text made printable on one line, did-you-mean, and the one
// bounded whole-file reader every input file goes through.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ddmr::text {

/// Shortest text that reads back to the same double ("0.7", "1e-08", "inf", "nan").
std::string num_text(double v);

/// A number as a CSV cell writes it: the double itself, with -0 written as 0 (a zero has no sign
/// a reader should see). Every CSV writer formats through it.
inline double csv_number(double v) { return v == 0.0 ? 0.0 : v; }

/// User text for a message: control characters escaped, so that a message stays one line.
std::string printable(std::string_view s);

/// printable(s) in double quotes.
std::string in_quotes(std::string_view s);

/// `s` as a TOML basic string: in double quotes, with quote and backslash escaped and control
/// characters as \uXXXX, so that the text reads back to `s` and stays on one line.
std::string toml_quote(std::string_view s);

/// The strings joined with `sep` between them.
std::string join(const std::vector<std::string>& v, std::string_view sep);

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word`, if it is close enough to be a likely typo; else empty.
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

/// Scenario, sweep and table files larger than this are refused (docs/errors.md, "Limits").
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{256} << 20;

/// Reads a whole regular file of at most kMaxInputFileBytes, or nullopt with the reason in `why`
/// ("no such file", "is a directory", "not a regular file", "larger than 256 MiB", ...).
std::optional<std::string> read_file(const std::filesystem::path& p, std::string& why);

/// Blanks (space, tab, CR, LF) trimmed from both ends.
std::string_view trim(std::string_view s);

/// The whole of `s` as a double (a leading '+' allowed, nothing after the number); false if it
/// is not one. `out` is unspecified then.
bool parse_double(std::string_view s, double& out);

/// A CSV line's fields split on commas, each trimmed, with its 1-based column (after leading
/// blanks), for FILE:LINE:COL messages.
std::vector<std::pair<std::string_view, std::uint32_t>> split_csv_fields(std::string_view line);

}  // namespace ddmr::text
