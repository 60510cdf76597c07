// The TOML writer (src/scenario/write.cpp) on a path follower: a follower's plan is no [motion]
// table, so the writer leaves a comment and neither [motion] nor [input], and the rest of the
// scenario is written as for any other run.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "ddmr/scenario/load.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

TEST(WriteFollower, WritesACommentInsteadOfAMotionTable) {
  Scenario s = default_scenario(*find_preset("p3dx"));
  SegmentSpec line;
  line.kind = SegmentKind::line;
  line.length = 2.0;
  SpeedLimits lim;
  auto plan = std::make_shared<const SpeedPlan>(
      plan_speed(path_from_segments(Pose2{}, {line}), lim, WheelGeometry{}));
  s.motion = MotionSpec{FollowerMotion{plan, FollowerParams{}, WheelGeometry{}}, std::nullopt, {}};
  const std::string text = scenario_to_toml(s);
  EXPECT_NE(text.find("# [motion]: none; a path follower drives a planned path"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("\n[motion]"), std::string::npos) << text;
  EXPECT_EQ(text.find("\n[input]"), std::string::npos) << text;
  // the sections before it are the ordinary ones, up to [simulation] (whose duration, against a
  // plan's end time, is given here)
  const Scenario plain = default_scenario(*find_preset("p3dx"));
  const std::string head = scenario_to_toml(plain);
  const std::string cut = "\n[simulation]";
  EXPECT_EQ(text.substr(0, text.find(cut)), head.substr(0, head.find(cut)));
  EXPECT_NE(text.find("\n[control]"), std::string::npos);
}

}  // namespace
}  // namespace ddmr
