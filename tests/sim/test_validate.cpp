// The cross-key rules (sim/validate.hpp): each rule refuses its case with the message the loader
// gives, and simulate, simulate_exact and simulate_batch refuse the same scenario the same way.
#include <gtest/gtest.h>

#include <vector>

#include "ddmr/sim/batch.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/validate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

Scenario paper() { return default_scenario(presets().front()); }

/// The issue case: an inductance that is fine on the p3dx motor (L/R = 1.4 us) with a
/// resistance that puts L/R below a nanosecond.
Scenario tiny_time_constant() {
  Scenario s = paper();
  s.robot.motor.inductance = 1e-6;
  s.robot.motor.resistance = 2000.0;
  return s;
}

TEST(Validate, ThePaperRunIsValid) { EXPECT_FALSE(validate_scenario(paper()).has_value()); }

TEST(Validate, ElectricalTimeConstantBelowOneNanosecond) {
  const auto issue = validate_scenario(tiny_time_constant());
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->rule, ValidationRule::electrical_time_constant);
  EXPECT_EQ(validation_message(*issue),
            "motor.inductance: the electrical time constant L/R = 5e-10 s is below 1 ns; expected "
            "0, or L >= 2e-06 H (L/R >= 1e-9 s), got 1e-06 [hint: inductance 1e-06 H makes the "
            "electrical time constant 5e-10 s; use 0 to neglect it]");
  // each value alone is fine: it is the pair that is refused
  Scenario a = paper();
  a.robot.motor.inductance = 1e-6;
  EXPECT_FALSE(validate_scenario(a).has_value());
  Scenario b = paper();
  b.robot.motor.resistance = 2000.0;
  EXPECT_FALSE(validate_scenario(b).has_value());
}

TEST(Validate, EverySolverEntryRefusesTheSameWay) {
  const Scenario s = tiny_time_constant();
  const std::string expected = validation_message(*validate_scenario(s));
  const SimulationResult r = simulate(s);
  EXPECT_EQ(r.status, IntegrationStatus::invalid_input);
  EXPECT_EQ(r.failure_cause, expected);
  const auto e = simulate_exact(s);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->status, IntegrationStatus::invalid_input);
  EXPECT_EQ(e->failure_cause, expected);
  Scenario dopri = s;
  dopri.simulation.method = IntegratorMethod::dopri5;
  EXPECT_EQ(simulate(dopri).status, IntegrationStatus::invalid_input);
  const std::vector<Scenario> batch = {paper(), s, paper()};
  std::vector<SimulationResult> results(batch.size());
  simulate_batch(batch, results, 2);
  EXPECT_TRUE(results[0].ok());
  EXPECT_EQ(results[1].status, IntegrationStatus::invalid_input);
  EXPECT_EQ(results[1].failure_cause, expected);
  EXPECT_TRUE(results[2].ok());
  EXPECT_EQ(results[0].energy.drawn_J, results[2].energy.drawn_J);
}

TEST(Validate, NothingIsWrittenForARefusedRun) {
  testing::CollectSink rows;
  const SimulationResult r = simulate(tiny_time_constant(), &rows);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(rows.rows.empty());
}

TEST(Validate, EachRuleNamesItsKey) {
  struct Case {
    const char* name;
    void (*change)(Scenario&);
    ValidationRule rule;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"side mass with planar", [](Scenario& s) { s.robot.side_mass = 3.0; },
       ValidationRule::side_mass_needs_per_wheel,
       "dynamics.side_mass: only allowed with the per_wheel model; expected dynamics.model = "
       "\"per_wheel\", got \"planar\""},
      {"too many rows", [](Scenario& s) { s.simulation.output_interval = 1e-8; },
       ValidationRule::output_rows,
       "simulation.output_interval: too many output rows; expected duration / output_interval "
       "<= 1e8, got 1000000000 rows"},
      {"dopri5 on a stiff motor",
       [](Scenario& s) {
         s.robot.motor.inductance = 1e-9;
         s.simulation.method = IntegratorMethod::dopri5;
       },
       ValidationRule::dopri5_step_budget,
       "simulation.method: dopri5 would exceed the step budget: the electrical time constant L/R "
       "= 1.43e-09 s holds its step near 3.3 L/R; expected at most 1e8 steps, got about 2.1e+09 "
       "steps [hint: use \"rosenbrock4\" or \"auto\" for a stiff motor, or motor.inductance = 0 "
       "to neglect the inductance]"},
      {"too many periods",
       [](Scenario& s) {
         auto& t = std::get<TrapezoidSignal>(s.input_left);
         t.rising = t.falling = 0.0;
         t.width = 1e-7;
         t.period = 1e-6;
         t.nperiod = -1;
       },
       ValidationRule::trapezoid_periods,
       "input.left.period: too many periods in the run (each has four corners to step onto); "
       "expected (duration - start_time) / period <= 1e6, got 10000000 periods"},
      {"no inertia",
       [](Scenario& s) {
         s.robot.motor.rotor_inertia = 0.0;
         s.robot.wheel_mass = 0.0;
         s.robot.chassis_mass = 0.0;
       },
       ValidationRule::drive_inertia,
       "robot: the drive has no inertia, so its acceleration is undefined; expected J_d + m r^2 / "
       "2 > 0, got 0 kg*m^2 [hint: give motor.rotor_inertia, wheel.mass or chassis.mass a value "
       "> 0]"},
  };
  for (const Case& c : cases) {
    Scenario s = paper();
    c.change(s);
    const auto issue = validate_scenario(s);
    ASSERT_TRUE(issue.has_value()) << c.name;
    EXPECT_EQ(issue->rule, c.rule) << c.name;
    EXPECT_EQ(validation_message(*issue), c.message) << c.name;
    EXPECT_EQ(simulate(s).failure_cause, c.message) << c.name;
  }
  // side_mass is fine per wheel; a trapezoid repeating a bounded number of times is fine
  Scenario per_wheel = paper();
  per_wheel.robot.dynamics = DynamicsModel::per_wheel;
  per_wheel.robot.side_mass = 3.0;
  EXPECT_FALSE(validate_scenario(per_wheel).has_value());
}

}  // namespace
}  // namespace ddmr
