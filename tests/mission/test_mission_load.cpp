// Mission files: the keys, their defaults and overrides, --set on mission and robot keys, and
// every refusal with its position (docs/mission.md, "Errors").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/mission/mission.hpp"
#include "test_support.hpp"

namespace {

using ddmr::InputError;
using ddmr::load_mission_text;

const char* kLeg = "[[leg]]\nwaypoints = [[2.0, 0.0]]\n";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    (void)load_mission_text(text, "m.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(MissionLoad, DefaultsAreTheDocumentedOnes) {
  const ddmr::MissionSpec m = load_mission_text(kLeg, "m.toml");
  ASSERT_EQ(m.legs.size(), 1u);
  const ddmr::SpeedLimits& l = m.legs[0].limits;
  EXPECT_EQ(l.max_speed, 0.5);
  EXPECT_EQ(l.max_accel, 0.5);
  EXPECT_EQ(l.max_decel, 0.5);
  EXPECT_EQ(l.max_yaw_rate, 1.0);
  EXPECT_EQ(l.max_lateral_accel, 0.5);
  EXPECT_TRUE(std::isinf(l.max_jerk));
  EXPECT_EQ(l.turn_max_yaw_rate, 1.0);
  EXPECT_EQ(l.turn_max_yaw_accel, 2.0);
  EXPECT_EQ(m.legs[0].follower.type, ddmr::FollowerType::pure_pursuit);
  EXPECT_EQ(m.repeat, 1);
  EXPECT_FALSE(m.until_cutoff);
  EXPECT_EQ(m.robot.preset, "p3dx");
  EXPECT_EQ(m.legs[0].name, "leg[0]");
  EXPECT_FALSE(m.legs[0].payload_mass.has_value());
  EXPECT_EQ(m.legs[0].dwell_s, 0.0);
  // the straight leg is 2 m long and starts at the initial pose
  EXPECT_NEAR(m.legs[0].plan->path().length(), 2.0, 1e-12);
}

TEST(MissionLoad, LegKeysOverrideLimitsAndFollower) {
  const ddmr::MissionSpec m = load_mission_text(
      "preset = \"p3dx_measured\"\n"
      "[limits]\nmax_speed = 0.4\n"
      "[follower]\ntype = \"ramsete\"\nzeta = 0.5\n"
      "[[leg]]\nname = \"a\"\nwaypoints = [[2.0, 0.0]]\nmax_speed = 0.3\npayload_mass = 5\ndwell = 3\n"
      "follower = { type = \"ideal\" }\n"
      "[[leg]]\nsegments = [{type = \"line\", length = 1.0}]\n",
      "m.toml");
  ASSERT_EQ(m.legs.size(), 2u);
  EXPECT_EQ(m.robot.preset, "p3dx_measured");
  EXPECT_EQ(m.legs[0].name, "a");
  EXPECT_EQ(m.legs[0].limits.max_speed, 0.3);
  EXPECT_EQ(m.legs[1].limits.max_speed, 0.4);
  EXPECT_EQ(m.legs[0].follower.type, ddmr::FollowerType::ideal);
  EXPECT_EQ(m.legs[1].follower.type, ddmr::FollowerType::ramsete);
  EXPECT_EQ(m.legs[1].follower.ramsete.zeta, 0.5);
  // Nav2's controller rate by default; ddmr's own pure-pursuit constants at theirs
  EXPECT_EQ(m.legs[1].follower.controller_frequency, 20.0);
  EXPECT_EQ(m.legs[1].follower.pure_pursuit.turn_heading_gain, 3.0);
  EXPECT_EQ(m.legs[1].follower.pure_pursuit.progress_time_constant, 0.5);
  EXPECT_EQ(*m.legs[0].payload_mass, 5.0);
  EXPECT_EQ(m.legs[0].dwell_s, 3.0);
  // leg 1 starts where leg 0 was planned to end
  const ddmr::Pose2 end0 = m.legs[0].plan->path().end();
  const ddmr::Pose2 start1 = m.legs[1].plan->path().start();
  EXPECT_EQ(end0.x, start1.x);
  EXPECT_EQ(end0.y, start1.y);
  EXPECT_NEAR(m.legs[1].plan->path().end().x, 3.0, 1e-12);
}

TEST(MissionLoad, SetsReachMissionAndRobotKeys) {
  const std::string text = std::string(kLeg) + "[[leg]]\nwaypoints = [[2.0, 2.0]]\n";
  const ddmr::MissionSpec m = load_mission_text(
      text, "m.toml",
      {"limits.max_speed=0.4", "leg[1].payload_mass=3", "follower.lookahead_dist=0.8",
       "follower.controller_frequency=0", "follower.progress_time_constant=0.25",
       "follower.turn_heading_gain=2",
       "repeat=2", "motor.resistance=0.8", "leg[0].follower.type=ideal"});
  EXPECT_EQ(m.legs[0].limits.max_speed, 0.4);
  EXPECT_EQ(*m.legs[1].payload_mass, 3.0);
  EXPECT_EQ(m.legs[1].follower.pure_pursuit.lookahead_dist, 0.8);
  EXPECT_EQ(m.legs[1].follower.controller_frequency, 0.0);
  EXPECT_EQ(m.legs[1].follower.pure_pursuit.progress_time_constant, 0.25);
  EXPECT_EQ(m.legs[1].follower.pure_pursuit.turn_heading_gain, 2.0);
  EXPECT_EQ(m.legs[0].follower.type, ddmr::FollowerType::ideal);
  EXPECT_EQ(m.repeat, 2);
  EXPECT_EQ(m.robot.robot.motor.resistance, 0.8);
}

TEST(MissionLoad, TemplateResolvesLikeALoad) {
  ddmr::testing::ScratchDir dir;
  const auto file = dir.path() / "m.toml";
  std::ofstream(file) << kLeg;
  const ddmr::MissionTemplate t(file, {"limits.max_speed=0.3"});
  const ddmr::MissionSpec a = t.resolve({"limits.corner_radius=0.1", "motor.resistance=0.9"});
  const ddmr::MissionSpec b = ddmr::load_mission(
      file, {"limits.max_speed=0.3", "limits.corner_radius=0.1", "motor.resistance=0.9"});
  EXPECT_EQ(a.legs[0].limits.max_speed, 0.3);
  EXPECT_EQ(a.legs[0].plan->duration(), b.legs[0].plan->duration());
  EXPECT_EQ(a.robot.robot.motor.resistance, b.robot.robot.motor.resistance);
  // a flag's number continues after the base flags
  try {
    (void)t.resolve({"limits.max_speed=-1"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set #2:1:18: limits.max_speed: must be > 0; expected > 0, got -1");
  }
}

TEST(MissionLoad, RobotFileIsRelativeToTheMission) {
  ddmr::testing::ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "sub");
  std::ofstream(dir.path() / "sub" / "robot.toml") << "preset = \"p3dx_measured\"\n[motor]\nresistance = 0.9\n";
  std::ofstream(dir.path() / "sub" / "m.toml")
      << "robot = \"robot.toml\"\n[motor]\ninductance = 0.0\n" << kLeg;
  const ddmr::MissionSpec m = ddmr::load_mission(dir.path() / "sub" / "m.toml");
  EXPECT_EQ(m.robot.preset, "p3dx_measured");
  EXPECT_EQ(m.robot.robot.motor.resistance, 0.9);
  // a bad value in the robot file is reported in the robot file
  std::ofstream(dir.path() / "sub" / "robot.toml") << "[motor]\nresistance = -1\n";
  try {
    (void)ddmr::load_mission(dir.path() / "sub" / "m.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, (dir.path() / "sub" / "robot.toml").string());
    EXPECT_EQ(e.where().line, 2u);
  }
}

TEST(MissionLoad, MaxWheelSpeedIsTheSteadyStateAtTheVoltageShare) {
  // p3dx: no Coulomb friction, viscous B_m: at steady state V = R i + K_e w with
  // K_t i = B_m w (+ the rolling resistance, 0 by default), so w = 0.9 V / (R B_m / K_t + K_e)
  const ddmr::MissionSpec m = load_mission_text(kLeg, "m.toml");
  const ddmr::MotorParams& mo = m.robot.robot.motor;
  ASSERT_EQ(mo.coulomb_friction, 0.0);
  ASSERT_EQ(m.robot.robot.rolling_resistance, 0.0);
  const double n = m.robot.robot.gear_ratio;
  // wheel side: K_t' = n K_t, K_e' = n K_e, B_m' = n^2 B_m (docs/models.md)
  const double expected = 0.9 * m.robot.supply.voltage /
                          (mo.resistance * n * mo.viscous_friction / mo.torque_constant +
                           n * mo.back_emf_constant);
  // bisection to 1e-12 relative
  EXPECT_NEAR(m.max_wheel_speed_radps, expected, 1e-9 * expected);
}

struct BadCase {
  const char* name;
  std::string text;
  std::vector<std::string> sets;
  std::string message;
};

TEST(MissionLoad, EveryBadValueIsRefusedWithItsPosition) {
  const std::vector<BadCase> cases = {
      {"limit below its domain", std::string("[limits]\nmax_speed = -1\n") + kLeg, {},
       "m.toml:2:13: limits.max_speed: must be > 0; expected > 0, got -1"},
      {"leg limit", std::string(kLeg) + "max_accel = 0\n", {},
       "m.toml:3:13: leg[0].max_accel: must be > 0; expected > 0, got 0"},
      {"limit not a number", std::string("[limits]\ncorner_radius = \"big\"\n") + kLeg, {},
       "m.toml:2:17: limits.corner_radius: must be a number; expected a number, got a string \"big\""},
      {"negative corner radius", std::string("[limits]\ncorner_radius = -0.1\n") + kLeg, {},
       "m.toml:2:17: limits.corner_radius: must be >= 0; expected >= 0, got -0.1"},
      {"unknown leg key", std::string(kLeg) + "max_sped = 1\n", {},
       "m.toml:3:1: leg[0].max_sped: unknown key [hint: did you mean leg[0].max_speed?]"},
      {"unknown top-level key", std::string("[limit]\nmax_speed = 1\n") + kLeg, {},
       "m.toml:1:2: limit: unknown key [hint: did you mean limits?]"},
      {"unknown limits key", std::string("[limits]\nmax_sped = 1\n") + kLeg, {},
       "m.toml:2:1: limits.max_sped: unknown key [hint: did you mean limits.max_speed?]"},
      {"unknown follower", std::string("[follower]\ntype = \"pure_persuit\"\n") + kLeg, {},
       "m.toml:2:8: follower.type: unknown follower; expected one of \"pure_pursuit\", \"ramsete\", "
       "\"ideal\", got \"pure_persuit\" [hint: did you mean \"pure_pursuit\"?]"},
      {"zeta out of (0, 1)", std::string("[follower]\nzeta = 1.5\n") + kLeg, {},
       "m.toml:2:8: follower.zeta: must be in (0, 1); expected 0 < zeta < 1, got 1.5"},
      {"negative controller frequency", std::string("[follower]\ncontroller_frequency = -20\n") + kLeg, {},
       "m.toml:2:24: follower.controller_frequency: must be >= 0; expected >= 0, got -20"},
      {"controller frequency too high", std::string("[follower]\ncontroller_frequency = 1e12\n") + kLeg, {},
       "m.toml:2:24: follower.controller_frequency: too high: every sample is a segment of the run; "
       "expected <= 1000 Hz (0: evaluated continuously), got 1000000000000 Hz"},
      {"leg follower key", std::string(kLeg) + "follower = { lookahead_dist = -1 }\n", {},
       "m.toml:3:31: leg[0].follower.lookahead_dist: must be > 0; expected > 0, got -1"},
      {"lookahead bounds crossed", std::string("[follower]\nmin_lookahead_dist = 2.0\n") + kLeg, {},
       "m.toml:2:22: follower.min_lookahead_dist: min_lookahead_dist is above max_lookahead_dist; "
       "expected min_lookahead_dist <= max_lookahead_dist (0.9 m), got 2 m"},
      {"repeated waypoint", "[[leg]]\nwaypoints = [[1.0, 0.0], [1.0, 0.0]]\n", {},
       "m.toml:2:26: leg[0].waypoints[1]: repeats waypoint 0; expected a point more than 1e-09 m "
       "away, got (1, 0), 0 m away"},
      {"waypoint not a point", "[[leg]]\nwaypoints = [[1.0, 0.0], [2.0]]\n", {},
       "m.toml:2:26: leg[0].waypoints[1]: must be a point [x, y]; expected an array of two numbers "
       "in m, got an array"},
      {"segment radius", "[[leg]]\nsegments = [{type = \"arc\", radius = -1.0, angle = 1.0}]\n", {},
       "m.toml:2:37: leg[0].segments[0].radius: must be > 0; expected > 0, got -1"},
      {"segment type", "[[leg]]\nsegments = [{type = \"circle\", radius = 1.0}]\n", {},
       "m.toml:2:21: leg[0].segments[0].type: unknown segment type; expected \"line\", \"arc\" or "
       "\"turn\", got \"circle\""},
      {"segment key", "[[leg]]\nsegments = [{type = \"line\", lenght = 1.0}]\n", {},
       "m.toml:2:29: leg[0].segments[0].lenght: unknown key [hint: did you mean "
       "leg[0].segments[0].length?]"},
      {"no path", "[[leg]]\ndwell = 1\n", {},
       "m.toml:1:1: leg[0]: has no path; expected exactly one of waypoints, segments, path_file, "
       "got none"},
      {"two paths", "[[leg]]\nwaypoints = [[1.0, 0.0]]\nsegments = [{type = \"line\", length = 1.0}]\n",
       {},
       "m.toml:3:1: leg[0]: has more than one path; expected exactly one of waypoints, segments, "
       "path_file, got 2"},
      {"no legs", "repeat = 1\n", {},
       "m.toml: leg: a mission needs at least one leg; expected [[leg]] entries with waypoints, "
       "segments or path_file, got none"},
      {"repeat zero", std::string("repeat = 0\n") + kLeg, {},
       "m.toml:1:10: repeat: must be a whole number of rounds; expected an integer in [1, 10000], "
       "got 0"},
      {"until without battery", std::string("until = \"cutoff\"\n") + kLeg, {},
       "m.toml:1:9: until: needs a battery; expected a [battery] section (in the robot or the "
       "mission file), got an ideal supply [hint: docs/scenario.md, \"Battery\"]"},
      {"motion table", std::string("[motion]\ntype = \"trapezoid\"\n") + kLeg, {},
       "m.toml:1:2: motion: not a key of a mission file; expected the motion given by the legs "
       "([[leg]] with waypoints, segments or path_file), got [motion] [hint: a mission drives its "
       "legs by a path follower]"},
      {"simulation.duration", std::string("[simulation]\nduration = 5.0\n") + kLeg, {},
       "m.toml:2:12: simulation.duration: not a key of a mission file; expected each leg's "
       "duration: its plan's plus its dwell, got 5 [hint: give a leg's duration (its motion's) or "
       "its dwell]"},
      {"inline robot key", std::string("[motor]\nresistance = -0.7\n") + kLeg, {},
       "m.toml:2:14: motor.resistance: must be > 0; expected > 0, got -0.7"},
      {"inline robot unknown key", std::string("[motor]\nresistanse = 0.7\n") + kLeg, {},
       "m.toml:2:1: motor.resistanse: unknown key [hint: did you mean motor.resistance?]"},
      {"payload negative", std::string(kLeg) + "payload_mass = -5\n", {},
       "m.toml:3:16: leg[0].payload_mass: must be >= 0; expected >= 0, got -5"},
      {"dwell negative", std::string(kLeg) + "dwell = -1\n", {},
       "m.toml:3:9: leg[0].dwell: must be >= 0; expected >= 0, got -1"},
      {"robot and preset", std::string("robot = \"r.toml\"\npreset = \"p3dx\"\n") + kLeg, {},
       "m.toml:2:10: preset: cannot be given together with robot; expected robot = FILE or "
       "preset = NAME, got both [hint: the robot file names its own preset]"},
      {"robot file missing", std::string("robot = \"r.toml\"\n") + kLeg, {},
       "m.toml:1:9: robot: cannot open scenario file (no such file); got \"r.toml\""},
      {"set of the robot", kLeg, {"robot=x.toml"},
       "--set #1:1:1: robot: cannot be set on the command line; expected robot = \"FILE\" in the "
       "mission file [hint: set the robot's keys instead (motor.resistance=0.8)]"},
      {"set of a limit", kLeg, {"limits.max_speed=-0.4"},
       "--set #1:1:18: limits.max_speed: must be > 0; expected > 0, got -0.4"},
      {"set of a missing leg", kLeg, {"leg[3].dwell=1"},
       "--set #1:1:1: leg[3].dwell: no such leg; expected a leg index from 0 to 0, got 3"},
      {"set of an unknown leg key", kLeg, {"leg[0].dwel=1"},
       "--set #1:1:1: leg[0].dwel: unknown key [hint: did you mean leg[0].dwell?]"},
      {"set of a robot key", kLeg, {"limits.max_speed=0.3", "motor.resistance=-1"},
       "--set #2:1:18: motor.resistance: must be > 0; expected > 0, got -1"},
      {"set of until", kLeg, {"until=forever"},
       "--set #1:1:7: until: unknown value; expected \"cutoff\", got \"forever\""},
  };
  for (const BadCase& c : cases) {
    EXPECT_EQ(error_of(c.text, c.sets), c.message) << c.name << "\n" << c.text;
  }
}

TEST(MissionLoad, PlanErrorsGoToTheLegsDuration) {
  const std::string msg = error_of(std::string(kLeg) + "duration = 0.5\n");
  // the fastest plan of 2 m at 0.5 m/s and 0.5 m/s^2 takes 5 s
  EXPECT_EQ(msg.rfind("m.toml:3:12: leg[0].duration: ", 0), 0u) << msg;
}

}  // namespace

namespace {

// A path file gives the same path as the same points written as waypoints; a bad value in it is
// refused at its own line and column.
TEST(MissionLoad, PathFileIsTheWaypointsItHolds) {
  ddmr::testing::ScratchDir dir;
  {
    std::ofstream(dir / "route.csv") << "x_m,y_m\n2.0,0.0\n2.0,2.0\n0.0,2.0\n";
    std::ofstream(dir / "bad.csv") << "x_m,y_m\n2.0,0.0\n2.0,abc\n";
  }
  const std::string display = (dir / "m.toml").string();
  const ddmr::MissionSpec from_file =
      load_mission_text("[[leg]]\npath_file = \"route.csv\"\n", display);
  const ddmr::MissionSpec inline_points =
      load_mission_text("[[leg]]\nwaypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]\n", display);
  const ddmr::Path& a = from_file.legs[0].plan->path();
  const ddmr::Path& b = inline_points.legs[0].plan->path();
  ASSERT_EQ(a.segments().size(), b.segments().size());
  EXPECT_EQ(a.length(), b.length());  // the same doubles through the same builder
  EXPECT_EQ(from_file.legs[0].plan->duration(), inline_points.legs[0].plan->duration());
  try {
    (void)load_mission_text("[[leg]]\npath_file = \"bad.csv\"\n", display);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3:5: y_m: must be a number"), std::string::npos)
        << e.what();
  }
}

}  // namespace
