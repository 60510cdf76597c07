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
  const SimulationResult r =
      simulate(testing::make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1.0));
  const std::string text = human_summary(r, 1.0);
  for (const PowerTerm& t : kPowerTerms) {
    if (!t.human.empty()) {
      EXPECT_NE(text.find(std::string(t.human) + " "), std::string::npos) << t.id;
    }
  }
  EXPECT_NE(text.find("losses  copper "), std::string::npos);
}

}  // namespace
}  // namespace ddmr
