// The TOML guard: the characters toml++ 3.3 cannot scan safely are refused before it sees them.
//
// (TOML text) => (the first unsafe character, or nothing)
#include <fmt/format.h>

#include <string>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

/// Finds the first non-ASCII character in a place where toml++ 3.3 would classify it as
/// whitespace or not. Its is_non_ascii_horizontal_whitespace reaches __builtin_unreachable for
/// most of U+00A1..U+0499 and U+2C8E..U+3087 (undefined behaviour, found by fuzzing), and it is
/// called on every character toml++ scans outside a string: so non-ASCII text is allowed only in
/// comments and in strings that toml++ will read as strings, and such text is refused before it
/// is parsed. toml++ reads a quote as a string only where a key or a value starts; a bare value
/// (a number, a date, a word) is scanned up to a terminator (blank, newline, ] } , #), quotes and
/// brackets included, so a quote inside one opens nothing. A line-ending backslash in a
/// multi-line basic string makes toml++ test the characters after it too.
// Longer than 80 lines on purpose: it is one scanner, a state machine over the text whose
// states share the position, the container stack and the key/value context; split into
// functions, each would take and return all of that.
std::optional<UnsafeChar> find_unsafe_toml_char(std::string_view t) {
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };
  State st = State::normal;
  // Where we are between strings: in a key or a value, inside which containers ('[' arrays,
  // '{' inline tables), and whether a bare token is being scanned.
  std::vector<char> nest;
  bool value = false;       // a value is expected or being read (else a key)
  bool bare_key = false;    // inside a bare key segment
  bool bare_value = false;  // inside a bare value token
  std::uint32_t line = 1, column = 1;
  std::size_t i = 0;
  if (t.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a UTF-8 byte order mark is allowed
  auto starts = [&](std::string_view what) { return t.substr(i, what.size()) == what; };
  auto is_blank = [&](std::size_t at) {
    return at < t.size() && (t[at] == ' ' || t[at] == '\t' || t[at] == '\r' || t[at] == '\n');
  };
  auto non_ascii = [&](std::size_t at) {
    return at < t.size() && static_cast<unsigned char>(t[at]) >= 0x80;
  };
  auto unsafe = [&](const char* where) {
    const auto lead = static_cast<unsigned char>(t[i]);
    std::size_t n = 1;
    if (lead >= 0xC2 && lead <= 0xF4) n = lead < 0xE0 ? 2 : lead < 0xF0 ? 3 : 4;
    bool utf8 = n > 1 && i + n <= t.size();
    for (std::size_t k = 1; utf8 && k < n; ++k)
      utf8 = (static_cast<unsigned char>(t[i + k]) & 0xC0) == 0x80;
    const std::string text = utf8 ? "'" + std::string(t.substr(i, n)) + "'"
                                  : fmt::format("byte 0x{:02X}", static_cast<unsigned>(lead));
    return UnsafeChar{line, column, text, where};
  };
  // advances n bytes, keeping the position (columns count UTF-8 lead bytes only)
  auto step = [&](std::size_t n = 1) {
    for (; n > 0 && i < t.size(); --n, ++i) {
      const auto c = static_cast<unsigned char>(t[i]);
      if (c == '\n') {
        ++line;
        column = 1;
      } else if ((c & 0xC0) != 0x80) {
        ++column;
      }
    }
  };
  auto is_key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  };
  while (i < t.size()) {
    const char c = t[i];
    switch (st) {
      case State::normal: {
        if (non_ascii(i)) return unsafe("outside a string or comment");
        if (bare_value) {  // scanned to a terminator, whatever it holds
          if (!(is_blank(i) || c == ']' || c == '}' || c == ',' || c == '#')) break;
          bare_value = false;
        }
        if (bare_key && !is_key_char(c)) {
          bare_key = false;
          // a quote right after a key segment is an error for toml++; open nothing there
          if (c == '"' || c == '\'') break;
        }
        if (c == '#') {
          st = State::comment;
        } else if (c == '\n') {
          if (nest.empty()) value = false;
        } else if (c == ' ' || c == '\t' || c == '\r') {
        } else if (!value) {  // a key, a dotted key or a table header
          if (c == '=') {
            value = true;
          } else if (starts("\"\"\"") || starts("'''")) {
            step(2);
            st = c == '"' ? State::ml_basic : State::ml_literal;
          } else if (c == '"') {
            st = State::basic;
          } else if (c == '\'') {
            st = State::literal;
          } else if (c == '}' && !nest.empty() && nest.back() == '{') {
            nest.pop_back();
            value = true;  // the inline table was a value
          } else if (is_key_char(c)) {
            bare_key = true;
          }
        } else {  // a value
          if (starts("\"\"\"") || starts("'''")) {
            step(2);
            st = c == '"' ? State::ml_basic : State::ml_literal;
          } else if (c == '"') {
            st = State::basic;
          } else if (c == '\'') {
            st = State::literal;
          } else if (c == '[') {
            nest.push_back('[');
          } else if (c == '{') {
            nest.push_back('{');
            value = false;
          } else if (c == ']' || c == '}') {
            if (!nest.empty()) nest.pop_back();
          } else if (c == ',') {
            if (!nest.empty() && nest.back() == '{') value = false;
          } else {
            bare_value = true;
          }
        }
        break;
      }
      case State::comment:
        if (c == '\n') {
          st = State::normal;
          if (nest.empty()) value = false;
        }
        break;
      case State::basic:
        if (c == '\\' && i + 1 < t.size() && t[i + 1] != '\n') {
          step();  // the escaped character cannot end the string
        } else if (c == '"' || c == '\n') {
          st = State::normal;
          if (c == '\n' && nest.empty()) value = false;
        }
        break;
      case State::literal:
        if (c == '\'' || c == '\n') {
          st = State::normal;
          if (c == '\n' && nest.empty()) value = false;
        }
        break;
      case State::ml_basic:
        if (c == '\\') {
          step();
          if (non_ascii(i)) return unsafe("right after a backslash in a multi-line string");
          if (is_blank(i)) {
            // a line-ending backslash: toml++ tests each following character for whitespace
            while (is_blank(i)) step();
            if (non_ascii(i)) return unsafe("after a line-ending backslash in a multi-line string");
            continue;
          }
        } else if (starts("\"\"\"")) {
          step(2);
          st = State::normal;
        }
        break;
      case State::ml_literal:
        if (starts("'''")) {
          step(2);
          st = State::normal;
        }
        break;
    }
    step();
  }
  return std::nullopt;
}

}  // namespace ddmr::scenario_detail

namespace ddmr {

void check_toml_text(std::string_view text, const std::string& display) {
  if (const auto bad = scenario_detail::find_unsafe_toml_char(text)) {
    throw InputError(SourcePos{display, bad->line, bad->column}, "",
                     "invalid TOML: unexpected character " + bad->text + " " + bad->where,
                     "non-ASCII text only inside strings and comments");
  }
}

}  // namespace ddmr
