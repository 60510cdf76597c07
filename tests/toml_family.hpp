#pragma once
// The family of TOML texts that reached undefined behaviour in toml++ 3.3 (issue "Hardening,
// round two"): multi-line strings, basic or literal, closed by 3 to 5 quotes, with a non-ASCII
// letter of U+00A1..U+0499 or U+2C8E..U+3087 inside, right after or well after them, in a plain
// value, an array or an inline table, and in a comment or a key. Generated, not stored: the
// replay test and the differential test against python3's tomllib both walk it.
#include <cstdint>
#include <string>
#include <vector>

namespace ddmr::testing {

/// One code point as UTF-8.
inline std::string utf8(char32_t cp) {
  std::string s;
  if (cp < 0x80) {
    s += static_cast<char>(cp);
  } else if (cp < 0x800) {
    s += static_cast<char>(0xC0 | (cp >> 6));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    s += static_cast<char>(0xE0 | (cp >> 12));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    s += static_cast<char>(0xF0 | (cp >> 18));
    s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  }
  return s;
}

/// The code points of the defective ranges, every `stride`-th (1: all 2,035 of them).
inline std::vector<char32_t> defective_code_points(std::size_t stride = 1) {
  std::vector<char32_t> out;
  for (char32_t c = 0xA1; c <= 0x499; c += static_cast<char32_t>(stride)) out.push_back(c);
  for (char32_t c = 0x2C8E; c <= 0x3087; c += static_cast<char32_t>(stride)) out.push_back(c);
  return out;
}

/// Where the letter goes in a template.
enum class Slot { key, string_start, string_end, after_close, after_blank, comment, after_escape };
inline constexpr Slot kSlots[] = {Slot::key,         Slot::string_start, Slot::string_end,
                                  Slot::after_close, Slot::after_blank,  Slot::comment,
                                  Slot::after_escape};
/// What holds the string.
enum class Holder { value, array, inline_table };
inline constexpr Holder kHolders[] = {Holder::value, Holder::array, Holder::inline_table};

/// One text of the family: `quote` is '"' or '\'', `closing` 3..5 quotes, the letter `c` in
/// `slot`, the string held by `holder` under the key x. The first member of the family found by
/// fuzzing is (", 4, after_blank, value) with U+00E9 and a stray quote and control character
/// after it; every text here ends in such a tail, so that a scanner that loses the string's end
/// meets the letter outside a string.
inline std::string family_text(char quote, int closing, Slot slot, Holder holder, char32_t c) {
  const std::string q(3, quote), letter = utf8(c);
  std::string body = q;
  if (slot == Slot::string_start) body += letter;
  body += "ab";
  if (slot == Slot::after_escape) body += quote == '"' ? std::string("\\\n  ") + letter : letter;
  if (slot == Slot::string_end) body += letter;
  body += std::string(static_cast<std::size_t>(closing), quote);
  if (slot == Slot::after_close) body += letter;
  std::string after = "  ";
  if (slot == Slot::after_blank) after += letter + std::string(1, quote) + "\x1f";
  std::string value;
  switch (holder) {
    case Holder::value: value = body + after; break;
    case Holder::array: value = "[" + body + ", " + q + "c" + q + "]" + after; break;
    case Holder::inline_table: value = "{ y = " + body + " }" + after; break;
  }
  const std::string key = slot == Slot::key ? "x" + letter : "x";
  std::string text = key + " = " + value;
  if (slot == Slot::comment) text += "# " + letter;
  return text + "\n";
}

/// The whole family over `code_points`.
inline std::vector<std::string> toml_family(const std::vector<char32_t>& code_points) {
  std::vector<std::string> out;
  for (const char quote : {'"', '\''})
    for (int closing = 3; closing <= 5; ++closing)
      for (const Slot slot : kSlots)
        for (const Holder holder : kHolders)
          for (const char32_t c : code_points)
            out.push_back(family_text(quote, closing, slot, holder, c));
  return out;
}

}  // namespace ddmr::testing
