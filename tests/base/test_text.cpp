// The CSV helpers that the table files (scenario layer) and the data files of `ddmr fit` (fit
// layer) share: trimming, whole-field numbers, fields with their 1-based columns.
#include "ddmr/base/text.hpp"

#include <gtest/gtest.h>

namespace ddmr {
namespace {

TEST(TextCsv, TrimTakesBlanksFromBothEnds) {
  EXPECT_EQ(text::trim("  a b\t\r\n"), "a b");
  EXPECT_EQ(text::trim(" \t "), "");
  EXPECT_EQ(text::trim(""), "");
}

TEST(TextCsv, ParseDoubleTakesTheWholeFieldOnly) {
  double v = 0.0;
  EXPECT_TRUE(text::parse_double("+1.5e-3", v));
  EXPECT_EQ(v, 1.5e-3);
  EXPECT_TRUE(text::parse_double("-2", v));
  EXPECT_EQ(v, -2.0);
  EXPECT_FALSE(text::parse_double("", v));
  EXPECT_FALSE(text::parse_double("1.5x", v));  // trailing text is not a number
  EXPECT_FALSE(text::parse_double("time_s", v));
}

TEST(TextCsv, FieldsKeepTheirColumnAfterLeadingBlanks) {
  const auto f = text::split_csv_fields("0.5,  12 ,x,");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].first, "0.5");
  EXPECT_EQ(f[0].second, 1u);
  EXPECT_EQ(f[1].first, "12");
  EXPECT_EQ(f[1].second, 7u);  // "0.5," is columns 1-4, two blanks, then the field at 7
  EXPECT_EQ(f[2].first, "x");
  EXPECT_EQ(f[2].second, 11u);
  EXPECT_EQ(f[3].first, "");  // an empty last field is a field
  EXPECT_EQ(f[3].second, 13u);  // after the last comma (column 12)
}

}  // namespace
}  // namespace ddmr
