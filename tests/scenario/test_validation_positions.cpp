// The loader reports a broken cross-key rule (sim/validate.hpp) at the key that caused it: the
// cases that tests/scenario/test_scenario.cpp does not reach (a [motion] profile's own duration,
// the issue-9 pair of --set flags, a rule broken by a later --set).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/load.hpp"

namespace ddmr {
namespace {

std::string refusal(const std::vector<std::string>& sets) {
  try {
    (void)load_scenario(std::nullopt, std::nullopt, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ValidationPositions, TheProfileDurationMakesTooManyRows) {
  // the profile sets the duration (2e6 s): the rows are the profile's, at its table
  EXPECT_EQ(refusal({"motion={ type = \"trapezoid\", distance = 1, duration = 2e6, "
                     "accel_fraction = 0.25 }"}),
            "--set #1:1:8: motion: too many output rows for the profile's duration; expected "
            "duration / output_interval <= 1e8, got 2000000000 rows");
  // a duration given with the profile: the rows are the duration's
  EXPECT_EQ(refusal({"motion={ type = \"trapezoid\", distance = 1, duration = 2, "
                     "accel_fraction = 0.25 }",
                     "simulation.duration=1e6"}),
            "--set #2:1:21: simulation.duration: too many output rows; expected duration / "
            "output_interval <= 1e8, got 1000000000 rows");
}

TEST(ValidationPositions, TheIssueNinePairIsRefusedAtTheInductance) {
  EXPECT_EQ(refusal({"motor.inductance=1e-6", "motor.resistance=2000"}),
            "--set #1:1:18: motor.inductance: the electrical time constant L/R = 5e-10 s is below "
            "1 ns; expected 0, or L >= 2e-06 H (L/R >= 1e-9 s), got 1e-06 [hint: inductance 1e-06 "
            "H makes the electrical time constant 5e-10 s; use 0 to neglect it]");
  EXPECT_EQ(refusal({"motor.inductance=1e-6"}), "(accepted)");
  EXPECT_EQ(refusal({"motor.resistance=2000"}), "(accepted)");
}

TEST(ValidationPositions, ARuleBrokenByALaterSetPointsAtTheKeyItNames) {
  // the method makes the stiff motor too costly: the message names the method's --set
  EXPECT_EQ(refusal({"simulation.method=dopri5", "motor.inductance=1e-9"})
                .rfind("--set #1:1:19: simulation.method: dopri5 would exceed the step budget", 0),
            0u);
  // the side mass was fine per wheel; a later planar model makes it wrong, at its key
  EXPECT_EQ(
      refusal({"dynamics.model=per_wheel", "dynamics.side_mass=3", "dynamics.model=planar"})
          .rfind("--set #2:1:10: dynamics.side_mass: only allowed with the per_wheel model", 0),
      0u);
}

}  // namespace
}  // namespace ddmr
