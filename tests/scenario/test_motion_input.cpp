// The [motion] inputs of issue 10 item 13: a motion table read from a CSV file (`file`, columns
// named like timeseries.csv) and a chained sequence of trapezoid moves (`type = "sequence"`):
// what they resolve to, their located errors, and their round trip through scenario_to_toml.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/load.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

/// Loads `text` written to DIR/NAME.
Scenario load_in(const testing::ScratchDir& dir, const std::string& name, const std::string& text) {
  testing::write_text(dir / name, text);
  return load_scenario(dir / name, std::nullopt, {});
}

/// The message of loading `text` (as DIR/bad.toml), without the folder, or "(accepted)".
std::string refusal(const testing::ScratchDir& dir, const std::string& text) {
  try {
    (void)load_in(dir, "bad.toml", text);
  } catch (const InputError& e) {
    std::string m = e.what();
    const std::string prefix = dir.path().string() + "/";
    for (auto p = m.find(prefix); p != std::string::npos; p = m.find(prefix))
      m.erase(p, prefix.size());
    return m;
  }
  return "(accepted)";
}

TrapezoidRequest move(PathKind path, double target, double duration, double fraction,
                      double start_time = 0.0) {
  TrapezoidRequest q;
  q.path = path;
  q.target = target;
  q.duration = duration;
  q.accel_fraction = fraction;
  q.max_speed = std::nan("");
  q.max_accel = std::nan("");
  q.start_time = start_time;
  return q;
}

const char* kSequence =
    "[motion]\ntype = \"sequence\"\nmoves = [\n"
    "  { distance = 2.0, duration = 4.0, accel_fraction = 0.25 },\n"
    "  { angle = 1.5708, duration = 2.0, accel_fraction = 0.3, start_time = 0.5 },\n"
    "  { distance = 1.0, radius = -2.0, max_speed = 0.5, max_accel = 1.0 },\n"
    "]\n";

TEST(MotionSequence, IsTheMovesOfMakeSequenceMotion) {
  testing::ScratchDir dir;
  const Scenario s = load_in(dir, "s.toml", kSequence);
  ASSERT_TRUE(s.motion.has_value());
  const auto* q = std::get_if<SequenceMotion>(&s.motion->profile);
  ASSERT_NE(q, nullptr);
  TrapezoidRequest arc = move(PathKind::arc, 1.0, std::nan(""), std::nan(""));
  arc.radius = -2.0;
  arc.max_speed = 0.5;
  arc.max_accel = 1.0;
  const SequenceMotion expected = make_sequence_motion(
      {move(PathKind::straight, 2.0, 4.0, 0.25), move(PathKind::rotate, 1.5708, 2.0, 0.3, 0.5), arc});
  ASSERT_EQ(q->moves.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(q->moves[k].path, expected.moves[k].path) << k;
    EXPECT_EQ(q->moves[k].start_time, expected.moves[k].start_time) << k;
    EXPECT_EQ(q->moves[k].t_total, expected.moves[k].t_total) << k;
    EXPECT_EQ(q->moves[k].peak_rate, expected.moves[k].peak_rate) << k;
  }
  // the second move rests 0.5 s after the first one's end (4 s); the run lasts to the last end
  EXPECT_EQ(q->moves[1].start_time, 4.5);
  EXPECT_EQ(s.simulation.duration, motion_end_time(s.motion->profile));
  EXPECT_FALSE(s.simulation.duration_given);
}

TEST(MotionSequence, RoundTripsThroughScenarioToToml) {
  testing::ScratchDir dir;
  const Scenario s = load_in(dir, "s.toml", kSequence);
  const std::string text = scenario_to_toml(s);
  EXPECT_NE(text.find("type = \"sequence\""), std::string::npos) << text;
  Scenario back = load_in(dir, "back.toml", text);
  back.source = s.source;
  EXPECT_EQ(scenario_to_toml(back), text);
  const auto& a = std::get<SequenceMotion>(s.motion->profile);
  const auto& b = std::get<SequenceMotion>(back.motion->profile);
  ASSERT_EQ(a.moves.size(), b.moves.size());
  for (std::size_t k = 0; k < a.moves.size(); ++k) {
    EXPECT_EQ(a.moves[k].start_time, b.moves[k].start_time);
    EXPECT_EQ(a.moves[k].t_accel, b.moves[k].t_accel);
    EXPECT_EQ(a.moves[k].peak_rate, b.moves[k].peak_rate);
  }
}

TEST(MotionSequence, ErrorsNameTheMove) {
  testing::ScratchDir dir;
  const std::string head = "[motion]\ntype = \"sequence\"\nmoves = [\n"
                           "  { distance = 2.0, duration = 4.0, accel_fraction = 0.25 },\n";
  EXPECT_EQ(refusal(dir, head + "  { angle = 1.5, duration = 2.0, accel_fraction = 0.7 },\n]\n"),
            "bad.toml:5:51: motion.moves[1].accel_fraction: must be in (0, 0.5]; expected 0 < "
            "accel_fraction <= 0.5, got 0.7");
  EXPECT_EQ(refusal(dir, head + "  { angle = 1.5, duration = 2.0, speed = 1 },\n]\n"),
            "bad.toml:5:34: motion.moves[1].speed: unknown key; expected one of distance, angle, "
            "radius, duration, accel_fraction, max_speed, max_accel, start_time");
  EXPECT_EQ(refusal(dir, head + "  { distance = 2.0, duration = 2.0, accel_fraction = 0.25, "
                                "max_speed = 1.0 },\n]\n"),
            "bad.toml:5:3: motion.moves[1]: not reachable: moving 2 in 2 s with accel_fraction "
            "0.25 needs a peak speed of 1.3333333333333333, above max_speed 1 [hint: a trapezoid "
            "takes duration and accel_fraction, or max_speed and max_accel]");
  EXPECT_EQ(refusal(dir, head + "  { duration = 2.0, accel_fraction = 0.25 },\n]\n"),
            "bad.toml:5:3: motion.moves[1]: missing required key; expected distance (m) for a "
            "straight line or an arc, or angle (rad) to rotate in place");
  EXPECT_EQ(refusal(dir, "[motion]\ntype = \"sequence\"\nmoves = []\n"),
            "bad.toml:3:9: motion.moves: needs at least one move; expected 1 or more moves, got 0");
  EXPECT_EQ(refusal(dir, "[motion]\ntype = \"sequence\"\nmoves = [3]\n"),
            "bad.toml:3:10: motion.moves[0]: must be a table; expected a move such as { distance "
            "= 2, duration = 4, accel_fraction = 0.25 }, got 3");
  EXPECT_EQ(refusal(dir, "[motion]\ntype = \"sequence\"\n"),
            "bad.toml:1:1: motion.moves: missing required key; expected an array of moves such "
            "as [{ distance = 2, duration = 4, accel_fraction = 0.25 }, { angle = 1.5708, "
            "duration = 2, accel_fraction = 0.3 }]");
}

TEST(MotionFile, ASpeedTableFromCsvEqualsTheSameRowsInline) {
  testing::ScratchDir dir;
  testing::write_text(dir / "runs" / "rows.csv",
                      "# speed and yaw rate, as timeseries.csv names them\n"
                      "time_s,speed_mps,yaw_rate_radps\n0, 0, 0\n1, 0.5, 0\n\n3, 0.5, 0.2\n"
                      "4, 0, 0  # stop\n");
  // relative to the scenario file's folder
  const Scenario f = load_in(dir, "runs/f.toml", "[motion]\ntype = \"speed_table\"\nfile = \"rows.csv\"\n");
  const Scenario p = load_in(dir, "p.toml",
                             "[motion]\ntype = \"speed_table\"\npoints = [[0, 0, 0], [1, 0.5, 0], "
                             "[3, 0.5, 0.2], [4, 0, 0]]\n");
  EXPECT_EQ(f.motion->points, p.motion->points);
  const auto& a = std::get<TableMotion>(f.motion->profile);
  const auto& b = std::get<TableMotion>(p.motion->profile);
  EXPECT_EQ(a.columns, TableColumns::speed_yaw_rate);
  EXPECT_EQ(a.first.d, b.first.d);
  EXPECT_EQ(a.second.d, b.second.d);
  EXPECT_EQ(f.simulation.duration, 4.0);
  // the resolved scenario holds the rows inline, and reruns the same
  const std::string text = scenario_to_toml(f);
  EXPECT_NE(text.find("points = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]"), std::string::npos) << text;
}

TEST(MotionFile, AWheelTableFromCsv) {
  testing::ScratchDir dir;
  testing::write_text(dir / "w.csv",
                      "time_s,wheel_speed_right_radps,wheel_speed_left_radps\n0,0,0\n2,3,1\n");
  const Scenario s = load_in(dir, "w.toml", "[motion]\ntype = \"wheel_table\"\nfile = \"w.csv\"\n");
  EXPECT_EQ(std::get<TableMotion>(s.motion->profile).columns, TableColumns::wheel_speeds);
  EXPECT_EQ(s.motion->points.back(), (std::array<double, 3>{2.0, 3.0, 1.0}));
}

TEST(MotionFile, ErrorsPointIntoTheCsv) {
  testing::ScratchDir dir;
  auto with = [&](const std::string& csv, const char* type = "speed_table") {
    testing::write_text(dir / "t.csv", csv);
    return refusal(dir, std::string("[motion]\ntype = \"") + type + "\"\nfile = \"t.csv\"\n");
  };
  const std::string header = "time_s,speed_mps,yaw_rate_radps\n";
  EXPECT_EQ(with("time_s,v\n0,0\n"),
            "t.csv:1:1: unexpected column names; expected time_s,speed_mps,yaw_rate_radps, got "
            "\"time_s,v\"");
  EXPECT_EQ(with(header + "0,0,0\n1,0.5,0\n0.5,1x,0\n"),
            "t.csv:4:5: speed_mps: must be a number; expected a number, got \"1x\"");
  EXPECT_EQ(with(header + "0,0,0\n1,0.5,0\n0.5,1,0\n"),
            "t.csv:4:1: time_s: time not increasing; expected a time > 1 (times strictly "
            "increasing), got 0.5");
  EXPECT_EQ(with(header + "-1,0,0\n1,0.5,0\n"), "t.csv:2:1: time_s: must be >= 0; expected >= 0, got -1");
  EXPECT_EQ(with(header + "0,0,0\n1,0.5\n"),
            "t.csv:3:1: must have 3 columns; expected time_s,speed_mps,yaw_rate_radps, got 2 "
            "columns");
  EXPECT_EQ(with(header + "0,0,inf\n1,0.5,0\n"),
            "t.csv:2:5: yaw_rate_radps: must be finite; expected a finite number, got inf");
  EXPECT_EQ(with(header + "0,0,0\n"), "t.csv: needs at least 2 rows; expected 2 or more rows, got 1");
  EXPECT_EQ(with("0,0,0\n1,1,1\n", "wheel_table"),
            "t.csv:1:1: missing header line; expected a first line naming the columns, "
            "time_s,wheel_speed_right_radps,wheel_speed_left_radps");
  EXPECT_EQ(refusal(dir, "[motion]\ntype = \"wheel_table\"\nfile = \"nope.csv\"\n"),
            "bad.toml:3:8: motion.file: cannot open table file (no such file); expected a "
            "readable CSV file, got \"nope.csv\" [hint: looked for " +
                (dir.path() / "nope.csv").string().substr(dir.path().string().size() + 1) +
                " (relative to the scenario file's folder)]");
  EXPECT_EQ(refusal(dir, "[motion]\ntype = \"wheel_table\"\nfile = \"t.csv\"\npoints = [[0, 0, 0]]\n"),
            "bad.toml:3:1: motion.file: conflicts with motion.points; expected exactly one of "
            "points or file, got both");
}

}  // namespace
}  // namespace ddmr
