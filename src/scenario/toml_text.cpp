// TOML input on one path: the text moved out of toml++'s defective range, parsed, moved back.
//
// (TOML text, display name) => (the document, or an InputError at FILE:LINE:COL)
#include "ddmr/scenario/toml_text.hpp"

#include <fmt/format.h>

#include <utility>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr {

namespace toml_text_detail {

using text::in_quotes;

namespace {

constexpr char32_t kPlane16 = 0x100000;

bool is_continuation(unsigned char b) { return (b & 0xC0) == 0x80; }

/// The length of the UTF-8 sequence at s[i] (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF), and its code point; 0 if the bytes there are not UTF-8.
std::size_t decode(std::string_view s, std::size_t i, char32_t& cp) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) {
    cp = b0;
    return 1;
  }
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2;
    cp = b0 & 0x1F;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3;
    cp = b0 & 0x0F;
    if (b0 == 0xE0) lo = 0xA0;  // no overlong form
    if (b0 == 0xED) hi = 0x9F;  // no surrogate
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4;
    cp = b0 & 0x07;
    if (b0 == 0xF0) lo = 0x90;  // no overlong form
    if (b0 == 0xF4) hi = 0x8F;  // at most U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if (!is_continuation(b) || (k == 1 && (b < lo || b > hi))) return 0;
    cp = (cp << 6) | (b & 0x3F);
  }
  return n;
}

void append_utf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

bool is_plane16(char32_t cp) { return cp >= kPlane16 && cp <= 0x10FFFF; }

}  // namespace

PlaneShift shift_to_plane16(std::string_view text) {
  PlaneShift r;
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // a byte order mark
  r.text.reserve(text.size() + text.size() / 8);
  std::uint32_t line = 1, column = 1;
  // A plane-16 character of the text's own, kept for the end: it is ambiguous only if something
  // was moved.
  std::optional<PlaneShift::Error> own_plane16;
  while (i < text.size()) {
    char32_t cp = 0;
    const std::size_t n = decode(text, i, cp);
    if (n == 0) {
      r.error = PlaneShift::Error{
          line, column, "invalid TOML: the text is not UTF-8", "UTF-8 text",
          fmt::format("byte 0x{:02X}", static_cast<unsigned>(static_cast<unsigned char>(text[i])))};
      return r;
    }
    if (cp >= 0x80 && cp < 0x10000) {
      append_utf8(r.text, kPlane16 + cp);
      ++r.moved;
    } else {
      if (!own_plane16 && is_plane16(cp))
        own_plane16 = PlaneShift::Error{line, column,
                                        "invalid TOML: a private-use character of plane 16 beside "
                                        "other non-ASCII text",
                                        "no character U+100000..U+10FFFF", in_quotes(text.substr(i, n))};
      if (!own_plane16 && cp == '\\' && text.substr(i, 6) == "\\U0010")
        own_plane16 = PlaneShift::Error{line, column,
                                        "invalid TOML: an escape of a private-use character of "
                                        "plane 16 beside other non-ASCII text",
                                        "no escape \\U00100000..\\U0010FFFF", in_quotes(text.substr(i, 10))};
      r.text.append(text.substr(i, n));
    }
    if (cp == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += n;
  }
  if (r.moved > 0 && own_plane16) r.error = own_plane16;
  return r;
}

std::string shift_back(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t n = decode(s, i, cp);
    if (n == 4 && is_plane16(cp)) {
      append_utf8(out, cp - kPlane16);
    } else {
      out.append(s.substr(i, n == 0 ? 1 : n));
    }
    i += n == 0 ? 1 : n;
  }
  return out;
}

}  // namespace toml_text_detail

namespace {

using toml_text_detail::shift_back;
using text::in_quotes;
using text::printable;

bool has_plane16(std::string_view s) {
  for (const char c : s) {
    if (static_cast<unsigned char>(c) == 0xF4) return true;  // the lead byte of U+100000..U+10FFFF
  }
  return false;
}

void shift_back_in(toml::node& n, const std::string& display);

void shift_back_in(toml::table& t, const std::string& display) {
  std::vector<toml::key> moved_keys;
  for (auto&& [k, v] : t) {
    if (has_plane16(k.str())) moved_keys.push_back(k);
    shift_back_in(v, display);
  }
  // A key cannot change in place: its value moves (with its source region) to the key moved back.
  for (const toml::key& k : moved_keys) {
    const auto it = t.find(k.str());
    toml::key back(shift_back(k.str()), k.source());
    bool inserted = false;
    it->second.visit([&](auto&& value) { inserted = t.insert(back, std::move(value)).second; });
    if (!inserted) {
      // the same key written once as text and once as \u escapes: toml++ saw two keys
      const auto& p = k.source().begin;
      throw InputError(SourcePos{display, static_cast<std::uint32_t>(p.line),
                                 static_cast<std::uint32_t>(p.column)},
                       "", "invalid TOML: a key written twice", "each key once",
                       in_quotes(back.str()));
    }
    t.erase(it);
  }
}

void shift_back_in(toml::node& n, const std::string& display) {
  if (auto* t = n.as_table()) {
    shift_back_in(*t, display);
  } else if (auto* a = n.as_array()) {
    for (toml::node& e : *a) shift_back_in(e, display);
  } else if (auto* s = n.as_string()) {
    if (has_plane16(s->get())) s->get() = shift_back(s->get());
  }
}

/// A toml++ message in the text's own characters: moved code points back, and the escapes toml++
/// writes for some of them (\U0010xxxx, a moved \uxxxx) too.
std::string message_back(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (s.substr(i, 6) == "\\U0010" && i + 10 <= s.size()) {
      out += "\\u";
      out.append(s.substr(i + 6, 4));
      i += 10;
    } else {
      out += s[i++];
    }
  }
  return shift_back(out);
}

/// The code point of `text` at a 1-based line and column (as shift_to_plane16 counts them), or 0.
char32_t code_point_at(std::string_view text, std::uint32_t line, std::uint32_t column) {
  std::uint32_t l = 1, c = 1;
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t n = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
    if (i + n > text.size()) n = text.size() - i;
    if (l == line && c == column) {
      char32_t cp = b;
      if (n > 1) {
        cp = b & (0xFF >> (n + 1));
        for (std::size_t k = 1; k < n; ++k) cp = (cp << 6) | (text[i + k] & 0x3F);
      }
      return cp;
    }
    if (b == '\n') {
      ++l;
      c = 1;
    } else {
      ++c;
    }
    i += n;
  }
  return 0;
}

/// Parses the moved text; on invalid TOML, the error in the text's own characters.
std::optional<toml::table> parse_shifted(std::string_view text, const std::string& display,
                                         std::optional<InputError>* error) {
  toml_text_detail::PlaneShift shifted = toml_text_detail::shift_to_plane16(text);
  if (shifted.error) {
    if (error) {
      const auto& e = *shifted.error;
      error->emplace(SourcePos{display, e.line, e.column}, "", e.problem, e.expected, e.got);
    }
    return std::nullopt;
  }
  try {
    toml::table doc = toml::parse(std::string_view(shifted.text), std::string_view(display));
    if (shifted.moved > 0) shift_back_in(doc, display);
    return doc;
  } catch (const InputError& e) {
    if (error) error->emplace(e);
    return std::nullopt;
  } catch (const toml::parse_error& e) {
    if (error) {
      const auto line = static_cast<std::uint32_t>(e.source().begin.line);
      const auto column = static_cast<std::uint32_t>(e.source().begin.column);
      const bool at_non_ascii = code_point_at(text, line, column) >= 0x80;
      error->emplace(SourcePos{display, line, column}, "",
                     "invalid TOML: " + printable(message_back(e.description())),
                     at_non_ascii ? "non-ASCII text only inside strings and comments" : "");
    }
    return std::nullopt;
  }
}

}  // namespace

toml::table parse_toml_text(std::string_view text, const std::string& display) {
  std::optional<InputError> error;
  std::optional<toml::table> doc = parse_shifted(text, display, &error);
  if (!doc) throw *error;
  return std::move(*doc);
}

std::optional<toml::table> try_parse_toml_text(std::string_view text, const std::string& display) {
  return parse_shifted(text, display, nullptr);
}

}  // namespace ddmr
