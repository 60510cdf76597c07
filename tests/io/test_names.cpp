// Names in the outputs that say what they mean (issue 10, item 9; item 3 and 4 of the compare and
// simulate summaries): what ran, where the scenario came from, singular counts, no -0 in a CSV,
// the source energy with the regeneration efficiency it assumed, and a compare table that marks
// the energies of a profile the supply cannot drive.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

Scenario motion(double distance, double duration) {
  Scenario s = testing::make_scenario(ConstantSignal{0.0}, ConstantSignal{0.0});
  TrapezoidRequest q;
  q.target = distance;
  q.duration = duration;
  q.accel_fraction = 0.25;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  MotionSpec m;
  m.profile = make_trapezoid_motion(q);
  m.trapezoid = q;
  s.motion = m;
  s.simulation.duration = duration;
  return s;
}

TEST(OutputNames, SolverMethodSaysWhatRanAndTheStepperIsKept) {
  const Scenario linear = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  nlohmann::json j = summary_json(linear, simulate(linear));
  EXPECT_EQ(j["solver"]["path"], "exact");
  EXPECT_EQ(j["solver"]["method"], "exact");  // was "dopri5" while the closed form ran
  EXPECT_EQ(j["solver"]["stepper"], "dopri5");
  Scenario offset = linear;
  offset.robot.chassis_com_offset = 0.05;
  j = summary_json(offset, simulate(offset));
  EXPECT_EQ(j["solver"]["method"], "dopri5");
  EXPECT_EQ(j["solver"]["stepper"], "dopri5");
}

TEST(OutputNames, TheScenarioFileIsNotCalledSource) {
  Scenario s = testing::make_scenario(ConstantSignal{6.0}, ConstantSignal{6.0}, 1.0);
  s.source = "robot.toml";
  const nlohmann::json j = summary_json(s, simulate(s));
  EXPECT_EQ(j["scenario_file"], "robot.toml");
  EXPECT_FALSE(j.contains("source"));  // read beside energy.source_J as if it were an energy
}

TEST(OutputNames, OneInputIntervalIsSingular) {
  const Scenario s = testing::make_scenario(ConstantSignal{6.0}, ConstantSignal{6.0}, 1.0);
  const std::string text = human_summary(simulate(s), 1.0);
  EXPECT_NE(text.find(": 1 input interval, "), std::string::npos) << text;
  const Scenario t = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  EXPECT_NE(human_summary(simulate(t), 1.0).find(": 3 input intervals, "), std::string::npos);
}

TEST(OutputNames, NoNegativeZeroInTheCsv) {
  // the paper trapezoid wrote -0 in some rows of a zero column (e.g. the yaw rate of a straight
  // run); the rows must read 0
  testing::ScratchDir dir;
  const Scenario s = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  ASSERT_TRUE(simulate_to_dir(s, dir.path()).ok());
  const std::string csv = testing::read_file(dir / "timeseries.csv");
  EXPECT_EQ(csv.find(",-0,"), std::string::npos);
  EXPECT_EQ(csv.find(",-0\n"), std::string::npos);
  EXPECT_NE(csv.find(",0,"), std::string::npos);
  // the one helper every CSV writer (timeseries, compare, sweep) formats through
  EXPECT_FALSE(std::signbit(text::csv_number(-0.0)));
  EXPECT_EQ(text::csv_number(-1.5), -1.5);
}

TEST(OutputNames, HumanSummaryGivesTheSourceEnergyWithItsEfficiency) {
  Scenario s = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  s.supply.regen_efficiency = 0.6;
  const SimulationResult r = simulate(s);
  const std::string text = human_summary(r, s.supply.regen_efficiency);
  // source = drawn - 0.6 returned = 86.0784 - 0.6 * 7.60304 = 81.5166 J (the paper trapezoid)
  EXPECT_NEAR(r.energy.source_J, r.energy.drawn_J - 0.6 * r.energy.returned_J, 1e-12);
  EXPECT_NE(text.find(fmt::format("from the source {:.6g} J: drawn - 0.6 x returned", r.energy.source_J)),
            std::string::npos)
      << text;
}

TEST(OutputNames, CompareMarksTheModelsOfAProfileTheSupplyCannotDrive) {
  // 5 m in 2 s needs about 35 rad/s; the P3-DX's no-load speed at 12 V is 13.6 rad/s
  const Scenario fast = motion(5.0, 2.0);
  const CompareResult r = compare_models(fast);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r.full.tracking && r.full.tracking->saturated());
  const std::string text = compare_human_summary(r, 1.0);
  EXPECT_NE(text.find("\nmixed* "), std::string::npos) << text;
  EXPECT_NE(text.find("\nmotor* "), std::string::npos) << text;
  EXPECT_NE(text.find("* the supply cannot drive this profile"), std::string::npos) << text;
  EXPECT_TRUE(compare_summary_json(fast, r)["models"]["mixed"]["profile_beyond_supply"].get<bool>());
  // 2 m in 4 s is reachable: no marks
  const Scenario slow = motion(2.0, 4.0);
  const CompareResult q = compare_models(slow);
  ASSERT_TRUE(q.ok());
  const std::string t = compare_human_summary(q, 1.0);
  EXPECT_EQ(t.find('*'), std::string::npos) << t;
  EXPECT_FALSE(compare_summary_json(slow, q)["models"]["motor"]["profile_beyond_supply"].get<bool>());
}

}  // namespace
}  // namespace ddmr
