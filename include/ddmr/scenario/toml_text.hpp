#pragma once
// TOML input: every TOML text ddmr reads (scenario files, --set, sweep and mission files, the
// scenario text of Python's load_scenario) is parsed here, on one path.
//
// (TOML text, display name) => (the document, or an InputError at FILE:LINE:COL)
//
// Why a path of its own: toml++ 3.3 classifies every character it scans outside a string with
// is_non_ascii_horizontal_whitespace, whose table reaches __builtin_unreachable for most code
// points of U+00A1..U+0499 and U+2C8E..U+3087 (undefined behaviour, found by fuzzing). That
// function returns false at its first comparison for every code point above U+FEFF. toml++ is
// therefore given a copy of the text in which each non-ASCII code point c of the Basic
// Multilingual Plane is moved to plane 16 (U+100000 + c): one code point for one, so every line
// and column stays where it was, and no code point toml++ can classify lies in the defective
// range, whatever the text. The parsed strings and keys are moved back (docs/design.md, "TOML
// input"). Needs toml++ (the installed ddmr_toml interface).
#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ddmr {

/// Parses TOML text named `display` (a path, or "--set #N"). Throws InputError at the line and
/// column of the first problem: invalid UTF-8, or invalid TOML (toml++'s description, with the
/// text's own characters).
toml::table parse_toml_text(std::string_view text, const std::string& display);

/// As parse_toml_text, but nullopt where the text is not valid TOML (a --set value that is then
/// read as a bare string).
std::optional<toml::table> try_parse_toml_text(std::string_view text, const std::string& display);

namespace toml_text_detail {

/// The copy of `text` that toml++ is given: every non-ASCII BMP code point c as U+100000 + c, the
/// rest byte for byte; a leading UTF-8 byte order mark is dropped. `moved` counts the code points
/// moved. `error` is set (and `text` incomplete) where the text cannot be moved both ways: bytes
/// that are not UTF-8, or, when something was moved, a plane-16 code point of its own (written or
/// as a \U0010xxxx escape), which would come back as another character.
struct PlaneShift {
  std::string text;
  std::size_t moved = 0;
  struct Error {
    std::uint32_t line = 0, column = 0;  ///< 1-based; columns count code points
    std::string problem, expected, got;
  };
  std::optional<Error> error;
};
PlaneShift shift_to_plane16(std::string_view text);

/// `s` with every code point of plane 16 moved back to the BMP (U+100000 + c to c).
std::string shift_back(std::string_view s);

}  // namespace toml_text_detail

}  // namespace ddmr
