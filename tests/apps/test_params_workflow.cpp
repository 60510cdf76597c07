// The README's workflow for one's own robot, end to end: `ddmr params > robot.toml`, edit the
// text, run it. Derived values (inertias, side mass, gains, duration) must follow the keys they
// come from, and a duration the user set must not cut a motion short (issue 10, items 1 and 2).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CliRun;

/// `ddmr ARGS`, run in the source folder (testing::run_ddmr).
CliRun ddmr(const std::string& args, bool with_stderr = true) {
  return testing::run_ddmr(args, with_stderr);
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// The text with the first `from` after `section` replaced by `to` (the edit a user makes).
std::string edit(std::string text, const std::string& section, const std::string& from,
                 const std::string& to) {
  const auto sec = text.find(section);
  EXPECT_NE(sec, std::string::npos) << section;
  const auto at = text.find(from, sec);
  EXPECT_NE(at, std::string::npos) << from;
  if (sec == std::string::npos || at == std::string::npos) return text;
  return text.replace(at, from.size(), to);
}

/// The params text with its [input] section (always last) replaced by `motion`.
std::string with_motion(std::string text, const std::string& motion) {
  const auto at = text.find("\n[input]");
  EXPECT_NE(at, std::string::npos);
  return text.substr(0, at) + "\n" + motion;
}

nlohmann::json summary(const std::filesystem::path& dir) {
  return nlohmann::json::parse(testing::read_file(dir / "summary.json"));
}

/// Both runs' energy and final state, as text (bit for bit: doubles in shortest round-trip form).
void expect_same_run(const std::filesystem::path& a, const std::filesystem::path& b) {
  const nlohmann::json ja = summary(a), jb = summary(b);
  EXPECT_EQ(ja.at("energy").dump(), jb.at("energy").dump());
  EXPECT_EQ(ja.at("final").dump(), jb.at("final").dump());
}

const char* kHalfTurn =
    "[motion]\ntype = \"trapezoid\"\nangle = 3.141592653589793\nduration = 6.0\n"
    "accel_fraction = 0.25\n";

TEST(ParamsWorkflow, DerivedValuesAreCommentsThatFollowAnEditedMass) {
  testing::ScratchDir dir;
  const CliRun p = ddmr("params", false);
  ASSERT_EQ(p.code, 0) << p.out;
  // the derived values are shown, with their derivation, and are not inputs
  EXPECT_NE(p.out.find("\n# inertia = 0.17012666666666665"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("0.44 m x 0.38 m box"), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find("\ninertia = "), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("\n# duration = 10.0"), std::string::npos) << p.out;

  // the paper trapezoid on a 44 kg chassis: the edited file equals --set on the preset
  const std::string robot = edit(p.out, "\n[chassis]", "\nmass = 6.04", "\nmass = 44.0");
  testing::write_text(dir / "robot.toml", robot);
  ASSERT_EQ(ddmr("simulate " + quoted(dir / "robot.toml") + " --quiet --out " + quoted(dir / "a"))
                .code,
            0);
  ASSERT_EQ(ddmr("simulate --set chassis.mass=44 --quiet --out " + quoted(dir / "b")).code, 0);
  expect_same_run(dir / "a", dir / "b");

  // a half turn in place in 6 s, on the edited file and on the preset with --set
  testing::write_text(dir / "turn.toml", with_motion(robot, kHalfTurn));
  testing::write_text(dir / "turn_preset.toml", std::string(kHalfTurn));
  ASSERT_EQ(ddmr("simulate " + quoted(dir / "turn.toml") + " --quiet --out " + quoted(dir / "c"))
                .code,
            0);
  ASSERT_EQ(ddmr("simulate " + quoted(dir / "turn_preset.toml") +
                 " --set chassis.mass=44 --quiet --out " + quoted(dir / "d"))
                .code,
            0);
  expect_same_run(dir / "c", dir / "d");
  // measured: 0.7391 J; with the P3-DX's frozen chassis inertia it was 0.4763 J, 36 % too cheap
  // (4 digits as measured: the tolerance is their rounding)
  EXPECT_NEAR(summary(dir / "c").at("energy").at("net_J").get<double>(), 0.7391, 5e-5);
}

TEST(ParamsWorkflow, AGivenDerivedValueStaysAValue) {
  const CliRun p = ddmr("params --set chassis.inertia=0.5 --set simulation.duration=12", false);
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_NE(p.out.find("\ninertia = 0.5 "), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("\nduration = 12.0 "), std::string::npos) << p.out;
}

TEST(ParamsWorkflow, TheDurationFollowsAMotionAddedToTheParamsFile) {
  testing::ScratchDir dir;
  const CliRun p = ddmr("params", false);
  ASSERT_EQ(p.code, 0) << p.out;
  // a 20-s move: before, the written `duration = 10.0` cut it at 10 s with exit 0
  const std::string motion =
      "[motion]\ntype = \"trapezoid\"\ndistance = 5.0\nduration = 20.0\naccel_fraction = 0.25\n";
  testing::write_text(dir / "robot.toml", with_motion(p.out, motion));
  const CliRun r =
      ddmr("simulate " + quoted(dir / "robot.toml") + " --quiet --out " + quoted(dir / "a"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(summary(dir / "a").at("final").at("time_s").get<double>(), 20.0);
  EXPECT_NEAR(summary(dir / "a").at("final").at("x_m").get<double>(), 5.0, 1e-6);

  // a duration set shorter than the motion is refused, naming both, at the duration's value
  const CliRun bad = ddmr("simulate " + quoted(dir / "robot.toml") +
                          " --set simulation.duration=10 --quiet --out " + quoted(dir / "b"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_EQ(bad.out,
            "--set #1:1:21: simulation.duration: shorter than the motion; expected a duration >= "
            "20 s, the end of the [motion] profile, got 10 s [hint: omit simulation.duration to "
            "run until the motion's end]\n");
}

}  // namespace
}  // namespace ddmr
