// The run accumulator and the shared run contract: the row guard covers every column, the
// column registry matches Sample, and the stop predicate stops both solver paths.
#include "ddmr/sim/run.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "ddmr/sim/exact.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

TEST(Run, RowGuardCoversEveryColumn) {
  std::set<std::string_view> names;
  auto check = [&](const SampleColumn& c) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    Sample s;
    EXPECT_TRUE(row_finite(s));
    s.*c.field = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(row_finite(s)) << c.name;
    EXPECT_EQ(find_sample_column(c.name), &c);
  };
  for (const SampleColumn& c : kSampleColumns) check(c);
  for (const SampleColumn& c : kBatteryColumns) check(c);  // a run with a battery writes them
  // no member left out
  EXPECT_EQ(sizeof(Sample), (kSampleColumns.size() + kBatteryColumns.size()) * sizeof(double));
  EXPECT_EQ(find_sample_column("nope"), nullptr);
}

bool always_stop() { return true; }

TEST(Run, StopPredicateStopsBothPaths) {
  Scenario s = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  RunOptions o;
  o.stop = &always_stop;
  const std::optional<SimulationResult> exact = simulate_exact(s, nullptr, o);
  ASSERT_TRUE(exact.has_value());
  EXPECT_EQ(exact->status, IntegrationStatus::interrupted);
  s.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult ode = simulate(s, nullptr, o);
  EXPECT_EQ(ode.status, IntegrationStatus::interrupted);
  EXPECT_NE(ode.failure_cause.find("interrupted at t = "), std::string::npos);
  // nullptr never stops, even with an interrupt recorded
  o.stop = nullptr;
  request_interrupt(2);
  const SimulationResult ok = simulate(s, nullptr, o);
  request_interrupt(0);
  EXPECT_TRUE(ok.ok());
}

TEST(Run, BothPathsCloseTheLedgersBalance) {
  const Scenario s = testing::make_scenario(testing::paper_trapezoid(), testing::paper_trapezoid());
  Scenario ode = s;
  ode.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult a = *simulate_exact(s);
  const SimulationResult b = simulate(ode);
  ASSERT_TRUE(a.ok() && b.ok());
  for (const SimulationResult* r : {&a, &b}) {
    // the stored residual is the ledger's residual of the stored fields
    EXPECT_EQ(r->energy.balance_residual_J, balance_residual(r->energy));
    // 1e-8 of the energy drawn: the default tolerances close it to ~1e-10 (docs/exact.md)
    EXPECT_LT(std::abs(r->energy.balance_residual_J), 1e-8 * r->energy.drawn_J);
  }
  // two methods, one ledger: every term agrees to the ODE tolerance (rtol 1e-6 by default)
  for (const PowerTerm& t : kPowerTerms) {
    EXPECT_NEAR(a.energy.*t.field, b.energy.*t.field, 1e-5 * a.energy.drawn_J) << t.id;
  }
}

}  // namespace
}  // namespace ddmr
