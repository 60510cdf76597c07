// Data files of `ddmr fit` (src/fit/data.cpp): the kinds told apart by their columns, and bad
// files refused with file:line:column: missing columns, time not increasing, NaN, a column whose
// unit cannot be told, a row of the wrong length.
#include <gtest/gtest.h>

#include <string>

#include "ddmr/base/error.hpp"
#include "ddmr/fit/data.hpp"

namespace ddmr {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_measured_data(text, "log.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FitData, KindsFromTheColumns) {
  const MeasuredData t = parse_measured_data(
      "# a comment\ntime_s,voltage_right_V,voltage_left_V,current_right_A\n0,0,0,0\n0.1,1,1,0.5\n",
      "log.csv");
  EXPECT_EQ(t.kind, DataKind::timeseries);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.output_columns(), std::vector<std::string>{"current_right_A"});
  EXPECT_EQ(t.lines[1], 4u);
  const MeasuredData p = parse_measured_data("speed_mps,power_W\n0.1,1.0\n0.2,1.7\n", "p.csv");
  EXPECT_EQ(p.kind, DataKind::steady_power);
  EXPECT_EQ(p.output_columns(), std::vector<std::string>{"power_W"});
  const MeasuredData c = parse_measured_data("wheel_speed_radps,current_A\n1,0.2\n", "c.csv");
  EXPECT_EQ(c.kind, DataKind::steady_current);
  EXPECT_EQ(c.output_columns(), std::vector<std::string>{"current_A"});
}

TEST(FitData, MissingColumns) {
  EXPECT_EQ(error_of("time_s,voltage_right_V,current_right_A\n0,0,0\n1,1,1\n"),
            "log.csv:1:1: voltage_left_V: missing column; expected time_s, voltage_right_V, "
            "voltage_left_V: the voltages drive the model, got a header without it");
  EXPECT_EQ(error_of("time_s,voltage_right_V,voltage_left_V\n0,0,0\n1,1,1\n"),
            "log.csv:1:1: missing column; expected at least one measured output (current_right_A, "
            "wheel_speed_right_radps, power_W, ...), got only inputs");
  EXPECT_EQ(error_of("speed_mps\n0.1\n"),
            "log.csv:1:1: power_W: missing column; expected speed_mps and power_W (a steady-state "
            "table), got a header without it");
}

TEST(FitData, TimeNotIncreasing) {
  EXPECT_EQ(error_of("time_s,voltage_right_V,voltage_left_V,current_right_A\n0,0,0,0\n0.1,1,1,1\n"
                     "0.1,1,1,1\n"),
            "log.csv:4:1: time_s: time not increasing; expected a time > 0.1 s (the row before), "
            "got 0.1");
}

TEST(FitData, NanAndTextAreRefusedAtTheirColumn) {
  EXPECT_EQ(error_of("time_s,voltage_right_V,voltage_left_V,current_right_A\n0,0,0,0\n0.1, 1, nan,1\n"),
            "log.csv:3:9: voltage_left_V: not a finite number; expected a finite number, got \"nan\"");
  EXPECT_EQ(error_of("time_s,voltage_right_V,voltage_left_V,current_right_A\n0,0,0,0\n0.1,1,1,x\n"),
            "log.csv:3:9: current_right_A: not a finite number; expected a finite number, got \"x\"");
}

TEST(FitData, UnitsThatCannotBeToldApart) {
  EXPECT_EQ(error_of("time_s,voltage_right_V,voltage_left_V,current\n0,0,0,0\n"),
            "log.csv:1:39: unknown column; expected a column of timeseries.csv (time_s, "
            "voltage_right_V, ...) or of a steady-state table (speed_mps, power_W, "
            "wheel_speed_radps, current_A), got \"current\" [hint: the unit cannot be told from the "
            "name; write current_right_A, current_left_A or current_A]");
  EXPECT_NE(error_of("time,voltage_right_V,voltage_left_V\n").find("log.csv:1:1: unknown column"),
            std::string::npos);
  EXPECT_NE(error_of("speed,power_W\n1,2\n").find("write speed_mps (m/s) or wheel_speed_radps"),
            std::string::npos);
  // a steady column in a time series: its unit says one motor, but which?
  EXPECT_NE(error_of("time_s,voltage_right_V,voltage_left_V,current_A\n0,0,0,0\n1,1,1,1\n")
                .find("current_A: a steady-state column in a time series"),
            std::string::npos);
}

TEST(FitData, RowsOfTheWrongLengthAndRepeatedColumns) {
  EXPECT_EQ(error_of("speed_mps,power_W\n0.1,1.0,3\n"),
            "log.csv:2:9: wrong number of values; expected 2 values, one per column of the header "
            "(line 1), got 3");
  EXPECT_NE(error_of("speed_mps,power_W,power_W\n").find("log.csv:1:19: repeated column"),
            std::string::npos);
  EXPECT_NE(error_of("# nothing\n").find("no header"), std::string::npos);
  EXPECT_NE(error_of("speed_mps,power_W\n").find("no data rows"), std::string::npos);
}

}  // namespace
}  // namespace ddmr
