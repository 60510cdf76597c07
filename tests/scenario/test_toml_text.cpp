// The one TOML path (include/ddmr/scenario/toml_text.hpp): what toml++ is given holds no code
// point its defective whitespace table can see, every line and column stays put, strings and keys
// come back as written, and over the family that reached undefined behaviour the verdicts and
// values agree with python3's tomllib, an independent TOML 1.0 parser.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "test_support.hpp"
#include "toml_family.hpp"

namespace ddmr {
namespace {

using testing::utf8;
using toml_text_detail::shift_back;
using toml_text_detail::shift_to_plane16;

/// The code points of UTF-8 text (the text is valid UTF-8).
std::vector<char32_t> code_points(const std::string& s) {
  std::vector<char32_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const std::size_t n = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
    char32_t cp = n == 1 ? b : b & (0xFF >> (n + 1));
    for (std::size_t k = 1; k < n; ++k) cp = (cp << 6) | (s[i + k] & 0x3F);
    out.push_back(cp);
    i += n;
  }
  return out;
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_toml_text(text, "t.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(TomlText, TheFuzzFindingIsRefusedAtItsPosition) {
  // base64 eCA9ICIiIiAgw6kiIiIiICDDqSIfCg== : x = """  é""""  é"\x1f
  // The string is `  é"` (four closing quotes), then a blank and the letter outside any string.
  const std::string text = "x = \"\"\"  \xc3\xa9\"\"\"\"  \xc3\xa9\"\x1f\n";
  EXPECT_EQ(error_of(text),
            "t.toml:1:17: invalid TOML: Error while parsing key-value pair: expected a comment or "
            "whitespace, saw '\xc3\xa9'; expected non-ASCII text only inside strings and comments");
}

TEST(TomlText, WhatTomlppSeesHasNoBmpNonAsciiCodePoint) {
  // The construction's invariant, over the whole family: every code point of the moved text is
  // ASCII or above U+FFFF, where toml++'s is_non_ascii_horizontal_whitespace returns false at its
  // first comparison (c > U+FEFF).
  std::size_t n = 0;
  for (const std::string& text : testing::toml_family(testing::defective_code_points())) {
    const auto shifted = shift_to_plane16(text);
    ASSERT_FALSE(shifted.error) << text;
    for (const char32_t cp : code_points(shifted.text)) {
      ASSERT_TRUE(cp < 0x80 || cp > 0xFFFF) << text;
    }
    EXPECT_EQ(shift_back(shifted.text), text);  // a bijection: nothing is lost
    ++n;
  }
  EXPECT_EQ(n, 2u * 3u * 7u * 3u * 2035u);
}

TEST(TomlText, LinesAndColumnsStayWhereTheyWere) {
  // One code point for one: an error after non-ASCII text keeps its column (the 1 is column 13,
  // after three two-byte letters and one three-byte one).
  EXPECT_EQ(error_of("s = \"\xc3\xa9\xc3\xa9\xe2\x82\xac\" 1\n"),
            "t.toml:1:11: invalid TOML: Error while parsing key-value pair: expected a comment or "
            "whitespace, saw '1'");
  const toml::table t = parse_toml_text("# \xce\xa9\xce\xa9\nk = 'x\xc3\xa9' \n  v = 1\n", "t.toml");
  EXPECT_EQ(t["v"].node()->source().begin.line, 3u);
  EXPECT_EQ(t["v"].node()->source().begin.column, 7u);
}

TEST(TomlText, StringsAndKeysComeBackAsWritten) {
  const std::string e = "\xc3\xa9", omega = "\xce\xa9", cjk = "\xe3\x80\x80x\xe2\xb2\x8e";
  const toml::table t = parse_toml_text(
      "name = \"K" + e + "che\"\nlit = '" + omega + "'\nml = \"\"\"a\\\n   " + e + "\"\"\"\n" +
          "arr = [\"" + cjk + "\", '" + e + "']\n\"k" + e + "y\" = { \"" + omega + "\" = '" + e +
          "' }\nemoji = \"\xf0\x9f\x99\x82\"\nesc = \"\\u00e9\"\n",
      "t.toml");
  EXPECT_EQ(t["name"].value<std::string>(), "K" + e + "che");
  EXPECT_EQ(t["lit"].value<std::string>(), omega);
  EXPECT_EQ(t["ml"].value<std::string>(), "a" + e);  // the line-ending backslash trims the blanks
  EXPECT_EQ(t["arr"][0].value<std::string>(), cjk);
  EXPECT_EQ(t["arr"][1].value<std::string>(), e);
  ASSERT_TRUE(t["k" + e + "y"].is_table());
  EXPECT_EQ(t["k" + e + "y"][omega].value<std::string>(), e);
  EXPECT_EQ(t["emoji"].value<std::string>(), "\xf0\x9f\x99\x82");  // above the BMP: not moved
  EXPECT_EQ(t["esc"].value<std::string>(), e);
  // a moved key keeps its own position
  EXPECT_EQ(t.find("k" + e + "y")->first.source().begin.line, 6u);  // ml spans lines 3-4
  EXPECT_EQ(t.find("k" + e + "y")->first.source().begin.column, 1u);
}

TEST(TomlText, WhatCannotBeMovedBothWaysIsRefusedWithItsPosition) {
  EXPECT_EQ(error_of("a = 1\nb = '\xff'\n"),
            "t.toml:2:6: invalid TOML: the text is not UTF-8; expected UTF-8 text, got byte 0xFF");
  EXPECT_EQ(error_of("a = '\xed\xa0\x80'\n"),  // a surrogate
            "t.toml:1:6: invalid TOML: the text is not UTF-8; expected UTF-8 text, got byte 0xED");
  EXPECT_EQ(error_of("a = '\xc0\xaf'\n"),  // an overlong '/'
            "t.toml:1:6: invalid TOML: the text is not UTF-8; expected UTF-8 text, got byte 0xC0");
  // A plane-16 character beside moved text would come back as another character.
  EXPECT_EQ(error_of("a = '\xc3\xa9'\nb = \"\\U00100041\"\n"),
            "t.toml:2:6: invalid TOML: an escape of a private-use character of plane 16 beside other "
            "non-ASCII text; expected no escape \\U00100000..\\U0010FFFF, got \"\\U00100041\"");
  EXPECT_NE(error_of("a = '\xc3\xa9 \xf4\x80\x81\x81'\n").find("t.toml:1:8: invalid TOML: a "
                                                              "private-use character of plane 16"),
            std::string::npos);
  // Alone, plane 16 is ordinary text.
  EXPECT_EQ(parse_toml_text("b = \"\\U00100041\"\n", "t.toml")["b"].value<std::string>(),
            utf8(0x100041));
  // The same key as text and as an escape: toml++ saw two keys, the document has one.
  EXPECT_EQ(error_of("\"\xc3\xa9\" = 1\n\"\\u00e9\" = 2\n"),
            "t.toml:1:1: invalid TOML: a key written twice; expected each key once, got "
            "\"\xc3\xa9\"");
}

TEST(TomlText, AByteOrderMarkIsSkipped) {
  const toml::table t = parse_toml_text("\xEF\xBB\xBFv = 1\n", "t.toml");
  EXPECT_EQ(t["v"].value<int>(), 1);
  EXPECT_EQ(error_of("v = 1\n\xEF\xBB\xBFw = 2\n").substr(0, 12), "t.toml:2:1: ");
}

TEST(TomlText, TryParseReturnsNothingForInvalidTomlAndNeverThrows) {
  EXPECT_FALSE(try_parse_toml_text("x = \"\"\"  \xc3\xa9\"\"\"\"  \xc3\xa9\"\x1f\n", "t"));
  EXPECT_FALSE(try_parse_toml_text("x = \xff", "t"));
  EXPECT_FALSE(try_parse_toml_text("\"\xc3\xa9\" = 1\n\"\\u00e9\" = 2\n", "t"));
  ASSERT_TRUE(try_parse_toml_text("x = 'a'", "t"));
}

/// The document as one line a Python script also prints: the value of x (a string, an array of
/// strings, or a table of one string), or "invalid".
std::string verdict(const std::string& text) {
  const std::optional<toml::table> t = try_parse_toml_text(text, "t");
  if (!t) return "invalid";
  const toml::node* x = t->get("x");
  if (!x) return "no x";
  std::ostringstream os;
  auto str = [&](const toml::node* n) {
    if (!n || !n->is_string()) return std::string("?");
    std::string hex;
    for (const char32_t cp : code_points(n->as_string()->get())) hex += std::to_string(cp) + ".";
    return hex;
  };
  if (x->is_string()) os << "s:" << str(x);
  if (const auto* a = x->as_array())
    for (const toml::node& e : *a) os << "a:" << str(&e);
  if (const auto* tb = x->as_table()) os << "t:" << str(tb->get("y"));
  return os.str();
}

TEST(TomlText, AgreesWithPythonTomllibOverTheFamily) {
  // Every 7th code point of the defective ranges (291), in every template: 36,666 texts. tomllib
  // (Python 3.11) implements TOML 1.0; toml++ 3.3 does too. A disagreement fails, naming the text.
  const std::vector<std::string> family = testing::toml_family(testing::defective_code_points(7));
  testing::ScratchDir dir;
  {
    std::ofstream f(dir / "family.txt", std::ios::binary);
    for (const std::string& t : family) {
      for (const char c : t) f << (c == '\n' ? std::string("\\n") : c == '\\' ? "\\\\" : std::string(1, c));
      f << '\n';
    }
  }
  const std::string script = R"(
import sys, tomllib
def s(v):
    return ''.join(str(ord(c)) + '.' for c in v) if isinstance(v, str) else '?'
out = open(sys.argv[2], 'w')
for line in open(sys.argv[1], 'rb').read().decode('utf-8').split('\n')[:-1]:
    text = line.replace('\\\\', '\0').replace('\\n', '\n').replace('\0', '\\')
    try:
        d = tomllib.loads(text)
    except Exception:
        out.write('invalid\n'); continue
    x = d.get('x')
    if x is None: out.write('no x\n')
    elif isinstance(x, str): out.write('s:' + s(x) + '\n')
    elif isinstance(x, list): out.write(''.join('a:' + s(e) for e in x) + '\n')
    else: out.write('t:' + s(x.get('y')) + '\n')
)";
  {
    std::ofstream(dir / "ref.py") << script;
  }
  const std::string cmd = "python3 " + (dir / "ref.py").string() + " " +
                          (dir / "family.txt").string() + " " + (dir / "ref.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream ref(dir / "ref.txt");
  std::size_t n = 0, valid = 0;
  for (const std::string& t : family) {
    std::string expected;
    ASSERT_TRUE(std::getline(ref, expected)) << "tomllib wrote fewer lines than texts";
    const std::string got = verdict(t);
    EXPECT_EQ(got, expected) << "text: " << t;
    if (got != "invalid") ++valid;
    ++n;
  }
  EXPECT_EQ(n, family.size());
  // Both kinds of verdict occur: the family is not all refused (or all accepted) by a guard.
  EXPECT_GT(valid, family.size() / 10);
  EXPECT_LT(valid, family.size() - family.size() / 10);
}

}  // namespace
}  // namespace ddmr
