// The outputs come from the registries: summary.json's energy.* from the power-term ledger, the
// CSV headers from the column registries, the terminal summary's losses from the ledger's labels.
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "ddmr/io/output.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

TEST(Registries, SummaryEnergyHoldsExactlyTheLedgersKeys) {
  const Scenario s = testing::make_scenario(testing::paper_trapezoid(), ConstantSignal{6.0}, 2.0);
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok());
  const nlohmann::json e = summary_json(s, r)["energy"];
  std::set<std::string> expected{std::string(kBalanceResidualKey)};
  for (const SourceField& f : kSourceFields) expected.insert(std::string(f.key));
  for (const PowerTerm& t : kPowerTerms) {
    expected.insert(std::string(t.key));
    if (!t.initial_key.empty()) expected.insert(std::string(t.initial_key));
    EXPECT_EQ(e[std::string(t.key)].get<double>(), r.energy.*t.field) << t.id;
  }
  std::set<std::string> got;
  for (auto it = e.begin(); it != e.end(); ++it) got.insert(it.key());
  EXPECT_EQ(got, expected);
}

TEST(Registries, HeadersAreTheColumnNames) {
  std::string h;
  for (const SampleColumn& c : kSampleColumns) h += std::string(h.empty() ? "" : ",") + std::string(c.name);
  EXPECT_EQ(timeseries_header(), h + "\n");
  EXPECT_EQ(timeseries_header().rfind("time_s,x_m,y_m,", 0), 0u);
  std::string ch;
  for (const CompareColumn& c : kCompareColumns) ch += std::string(ch.empty() ? "" : ",") + std::string(c.name);
  EXPECT_EQ(compare_header(), ch + "\n");
}

TEST(Registries, HumanSummaryListsTheLabelledTerms) {
  // the paper's model shows its terms; a term of the power train shows where it is not 0
  Scenario s = testing::make_scenario(ConstantSignal{12.0}, ConstantSignal{-12.0}, 1.0);
  const std::string paper = human_summary(simulate(s), 1.0);
  s.robot.motor.coulomb_friction = 0.02;
  s.robot.gear_efficiency = 0.9;
  s.robot.rolling_resistance = 0.01;
  s.robot.driver.resistance = 0.1;
  s.robot.driver.regeneration = false;
  s.robot.electronics_power = 2.0;
  s.robot.terrain.slope = 0.1;
  s.robot.terrain.slope_heading = 1.0;  // a turn in place on a slope moves the centre of mass
  s.robot.chassis_com_offset = 0.05;
  const std::string all = human_summary(simulate(s), 1.0);
  for (const PowerTerm& t : kPowerTerms) {
    if (t.human.empty()) continue;
    if (t.figure_always) {
      EXPECT_NE(paper.find(std::string(t.human) + " "), std::string::npos) << t.id;
    } else if (t.id != "brake") {  // the turn never brakes
      EXPECT_EQ(paper.find(std::string(t.human) + " "), std::string::npos) << t.id;
    }
    if (t.id != "brake") {
      EXPECT_NE(all.find(std::string(t.human) + " "), std::string::npos) << t.id << "\n" << all;
    }
  }
  EXPECT_NE(paper.find("losses  copper "), std::string::npos);
  EXPECT_NE(all.find("bus "), std::string::npos) << all;
}

}  // namespace
}  // namespace ddmr
