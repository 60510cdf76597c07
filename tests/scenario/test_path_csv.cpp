// Path files: points read exactly, the optional header, comments, CRLF, and each refusal with its
// file, line and column.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/path_csv.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

/// The message of parsing `text` as "p.csv", or "(accepted)".
std::string refusal(const std::string& text) {
  try {
    (void)parse_path_csv(text, "p.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PathCsv, ReadsThePointsWithOrWithoutAHeader) {
  const std::string body = "0,0\n2.5,-1e-3\n+3,4 # a comment\n";
  for (const std::string& text :
       std::vector<std::string>{body, "x_m,y_m\n" + body, "# a path\n\n x_m , y_m \r\n" + body,
                                std::string("0,0\r\n2.5,-1e-3\r\n3,4")}) {
    const auto pts = parse_path_csv(text, "p.csv");
    ASSERT_EQ(pts.size(), 3u) << text;
    // the numbers as written (from_chars: correctly rounded, so exact equality)
    EXPECT_EQ(pts[1][0], 2.5);
    EXPECT_EQ(pts[1][1], -1e-3);
    EXPECT_EQ(pts[2][0], 3.0);
    EXPECT_EQ(pts[2][1], 4.0);
  }
}

TEST(PathCsv, RefusalsNameTheFileLineAndColumn) {
  EXPECT_EQ(refusal("x,y\n0,0\n"),
            "p.csv:1:1: unexpected column names; expected x_m,y_m, got \"x,y\"");
  EXPECT_EQ(refusal("y_m,x_m\n0,0\n"),
            "p.csv:1:1: unexpected column names; expected x_m,y_m, got \"y_m,x_m\"");
  EXPECT_EQ(refusal("x_m,y_m\n0,0\n1,2,3\n"),
            "p.csv:3:1: must have 2 columns; expected x_m,y_m, got 3 columns");
  EXPECT_EQ(refusal("0,0\n1, abc\n"),
            "p.csv:2:4: y_m: must be a number; expected a number, got \"abc\"");
  EXPECT_EQ(refusal("0,0\nnan,1\n"),
            "p.csv:2:1: x_m: must be finite; expected a finite number, got nan");
  EXPECT_EQ(refusal("0,0\n1,inf\n"),
            "p.csv:2:3: y_m: must be finite; expected a finite number, got inf");
  EXPECT_EQ(refusal("0,0\n# gap\n0,0\n"),
            "p.csv:3:1: repeats the point on line 1; expected a point more than 1e-09 m from the "
            "one before, got (0, 0), 0 m away");
  EXPECT_EQ(refusal("x_m,y_m\n# nothing\n"),
            "p.csv: no points; expected at least one row x_m,y_m, got none");
  EXPECT_EQ(refusal(""), "p.csv: no points; expected at least one row x_m,y_m, got none");
  // a header after the first row is a bad value, not a header
  EXPECT_EQ(refusal("0,0\nx_m,y_m\n"),
            "p.csv:2:1: x_m: must be a number; expected a number, got \"x_m\"");
}

TEST(PathCsv, ReadsAFileAndRefusesAMissingOne) {
  const testing::ScratchDir dir;
  testing::write_text(dir / "square.csv", "x_m,y_m\n1,0\n1,1\n0,1\n");
  const auto pts = read_path_csv(dir / "square.csv", "square.csv");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[2][0], 0.0);
  EXPECT_EQ(pts[2][1], 1.0);
  try {
    (void)read_path_csv(dir / "none.csv", "none.csv");
    FAIL() << "accepted a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "none.csv");
    EXPECT_NE(std::string(e.what()).find("cannot open path file (no such file)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ddmr
