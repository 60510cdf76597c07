// The exact path with the power train's piecewise-linear modes (docs/exact.md, "The power
// train"): Coulomb and static friction with stick-slip, gear efficiency by the direction of power
// flow, rolling resistance, the driver's resistance and the electronics load, against the ODE path
// at rtol 1e-12 on every summary field; the closed forms of a stop and of a breakaway; what it
// still declines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ddmr/model/power_terms.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

constexpr double kPaperL = 0.66e-3;  // H

/// The benchmark run: the paper trapezoid with every linear power-train term set.
Scenario power_train(double L) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  s.robot.motor.inductance = L;
  s.robot.motor.coulomb_friction = 0.01;  // N m at the motor (x gear ratio at the wheel)
  s.robot.gear_efficiency = 0.8;
  s.robot.gear_backdrive_efficiency = 0.6;
  s.robot.rolling_resistance = 0.02;
  s.robot.driver.resistance = 0.1;
  s.robot.electronics_power = 5.0;
  return s;
}

SimulationResult ode(Scenario s) {
  s.simulation.method =
      s.robot.motor.inductance > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
  s.simulation.rtol = 1e-12;
  s.simulation.atol = 1e-12;
  return simulate(s, nullptr, RunOptions{.output_clock = false});
}

struct Case {
  std::string name;
  Scenario scenario;
};
std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.name; }

TrapezoidSignal trapezoid(double amplitude, double rising, double width, double falling,
                          double offset = 0.0, double start = 0.0) {
  TrapezoidSignal t;
  t.amplitude = amplitude;
  t.rising = rising;
  t.width = width;
  t.falling = falling;
  t.period = rising + width + falling;
  t.nperiod = 1;
  t.offset = offset;
  t.start_time = start;
  return t;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (double L : {0.0, kPaperL}) {
    const std::string sfx = L > 0.0 ? "_L066mH" : "_L0";
    out.push_back({"bench_run" + sfx, power_train(L)});
    {
      // static friction above Coulomb: a breakaway, then a stop and a stick before the end
      Scenario s = power_train(L);
      s.robot.motor.static_friction = 0.02;
      s.simulation.duration = 12.0;
      out.push_back({"static_stick" + sfx, s});
    }
    {
      // gear loss only (no stiction): the wheel passes through 0 (a reversal)
      Scenario s = make_scenario(StepSignal{-18.0, 6.0, 2.0}, StepSignal{-18.0, 6.0, 2.0}, 5.0);
      s.robot.motor.inductance = L;
      s.robot.gear_efficiency = 0.7;
      out.push_back({"gear_reversal" + sfx, s});
    }
    {
      // per wheel: different inputs, a stuck wheel beside a slipping one, reversal
      Scenario s = power_train(L);
      s.robot.dynamics = DynamicsModel::per_wheel;
      s.robot.motor.static_friction = 0.015;
      s.input_right = trapezoid(12.0, 2.0, 3.0, 2.5);
      s.input_left = trapezoid(8.0, 1.0, 2.0, 4.0, -4.0, 0.5);
      out.push_back({"per_wheel_unequal" + sfx, s});
    }
    {
      // planar, turning on the spot (opposite slip directions, the same gear factor)
      Scenario s = power_train(L);
      s.input_right = trapezoid(12.0, 1.0, 3.0, 1.0);
      s.input_left = trapezoid(-12.0, 1.0, 3.0, 1.0);
      s.simulation.duration = 7.0;
      out.push_back({"spin_in_place" + sfx, s});
    }
  }
  return out;
}

class ExactPowerTrain : public ::testing::TestWithParam<Case> {};

TEST_P(ExactPowerTrain, EverySummaryFieldMatchesTheTightOdeRun) {
  const Scenario& s = GetParam().scenario;
  ASSERT_TRUE(exact_applicable(s)) << exact_not_applicable_reason(s);
  const auto ex = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
  ASSERT_TRUE(ex.has_value()) << "declined on a mode";
  ASSERT_TRUE(ex->ok()) << ex->failure_cause;
  const SimulationResult o = ode(s);
  ASSERT_TRUE(o.ok()) << o.failure_cause;
  EXPECT_GT(o.solver.stats.events, 0u);
  EXPECT_GT(ex->solver.stats.events, 0u);
  const double drawn = o.energy.drawn_J;
  const double tol = 1e-8 * drawn;
  double worst = 0.0;
  std::string worst_key;
  auto check = [&](double a, double b, std::string_view key) {
    EXPECT_NEAR(a, b, tol) << key;
    if (std::abs(a - b) / drawn >= worst) {
      worst = std::abs(a - b) / drawn;
      worst_key = key;
    }
  };
  for (const SourceField& f : kSourceFields) check(ex->energy.*f.field, o.energy.*f.field, f.key);
  for (const PowerTerm& t : kPowerTerms) check(ex->energy.*t.field, o.energy.*t.field, t.key);
  if (std::getenv("DDMR_EXACT_VERBOSE") != nullptr) {
    std::printf("%s: drawn %.6f J, events exact %llu ode %llu, coulomb %.4f gear %.4f rolling %.4f "
                "electronics %.4f driver %.4f, worst %.2e (%s), residual %.1e\n",
                GetParam().name.c_str(), drawn,
                static_cast<unsigned long long>(ex->solver.stats.events),
                static_cast<unsigned long long>(o.solver.stats.events), ex->energy.coulomb_loss_J,
                ex->energy.gear_loss_J, ex->energy.rolling_loss_J, ex->energy.electronics_J,
                ex->energy.driver_loss_J, worst, worst_key.c_str(),
                ex->energy.balance_residual_J / drawn);
  }
  EXPECT_LE(std::abs(ex->energy.balance_residual_J), 1e-9 * drawn);
  EXPECT_NEAR(ex->final.x_m, o.final.x_m, 1e-8);
  EXPECT_NEAR(ex->final.y_m, o.final.y_m, 1e-8);
  EXPECT_NEAR(ex->final.heading_rad, o.final.heading_rad, 1e-8);
  EXPECT_NEAR(ex->final.wheel_speed_right_radps, o.final.wheel_speed_right_radps, 1e-7);
  EXPECT_NEAR(ex->final.wheel_speed_left_radps, o.final.wheel_speed_left_radps, 1e-7);
  EXPECT_NEAR(ex->final.current_right_A, o.final.current_right_A, 1e-7);
  EXPECT_NEAR(ex->final.current_left_A, o.final.current_left_A, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Cases, ExactPowerTrain, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace ddmr
