// `ddmr optimize` as a library (src/optimize/optimize_run.cpp): the scenario's objective and
// limits, the refusals, the trapezoid comparison and the re-simulation, the located key.
#include "ddmr/optimize/optimize_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

/// The example's move built in code: 2 m in 4 s, a quarter of the time accelerating.
Scenario straight_scenario() {
  Scenario s = testing::make_scenario(ConstantSignal{}, ConstantSignal{}, 4.0);
  TrapezoidRequest q;
  q.path = PathKind::straight;
  q.target = 2.0;
  q.duration = 4.0;
  q.accel_fraction = 0.25;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  MotionSpec m;
  m.trapezoid = q;
  m.profile = make_trapezoid_motion(q);
  s.motion = m;
  s.simulation.duration_given = false;
  return s;
}

TEST(OptimizeRun, TheObjectiveSetsTheCreditOfReturnedEnergy) {
  Scenario s = straight_scenario();
  EXPECT_EQ(min_energy_options(s).eta, 1.0);
  s.optimize.objective = OptimizeObjective::drawn;
  EXPECT_EQ(min_energy_options(s).eta, 0.0);
  s.optimize.objective = OptimizeObjective::source;
  s.supply.regen_efficiency = 0.3;
  EXPECT_EQ(min_energy_options(s).eta, 0.3);
  s.robot.driver.regeneration = false;  // a brake resistor: the source gets nothing back
  EXPECT_EQ(min_energy_options(s).eta, 0.0);
  s.supply.voltage = 9.0;
  s.robot.driver.current_limit = 2.5;
  const MinEnergyOptions o = min_energy_options(s);
  EXPECT_EQ(o.voltage_limit, 9.0);
  EXPECT_EQ(o.current_limit, 2.5);
  EXPECT_EQ(o.max_speed, 0.0);  // not given: no limit
}

TEST(OptimizeRun, TheScenariosTrapezoidIsTheFullModelsRunOfIt) {
  const Scenario s = straight_scenario();
  const OptimizeRun r = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  const SimulationResult direct = simulate(s);
  ASSERT_TRUE(direct.ok());
  EXPECT_NEAR(r.trapezoid.net_J, direct.energy.net_J, 1e-12 * direct.energy.net_J);  // same run
  EXPECT_NEAR(r.saving_trapezoid_percent,
              100.0 * (r.trapezoid.objective_J - r.optimal.objective_J) / r.trapezoid.objective_J,
              1e-12);
  EXPECT_LT(std::abs(r.resimulated_relative_difference), 1e-3);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_GT(r.best_accel_fraction, 0.0);
  EXPECT_LE(r.best_trapezoid.objective_J, r.trapezoid.objective_J * (1 + 1e-9));
  // profile.csv: the wheel speeds at the rows, both equal on a straight line, 0 at both ends
  ASSERT_GE(r.time_s.size(), 1001u);
  EXPECT_EQ(r.wheel_right_radps.front(), 0.0);
  EXPECT_EQ(r.wheel_right_radps.back(), 0.0);
  EXPECT_EQ(r.wheel_right_radps[500], r.wheel_left_radps[500]);
  EXPECT_EQ(optimize_profile_csv(r).rfind("time_s,wheel_speed_right_radps,wheel_speed_left_radps\n", 0),
            0u);
}

TEST(OptimizeRun, RefusesWhatItDoesNotModel) {
  Scenario s = straight_scenario();
  s.robot.terrain.slope = 0.1;
  EXPECT_NO_THROW(scenario_move(s, SourcePos{}));  // a straight move on a slope: taken
  s.motion->trapezoid->path = PathKind::rotate;      // a turn on it: the heading would vary
  s.motion->profile = make_trapezoid_motion(*s.motion->trapezoid);
  EXPECT_THROW(scenario_move(s, SourcePos{}), InputError);
  s = straight_scenario();
  s.robot.gear_efficiency = 0.9;
  EXPECT_NO_THROW(scenario_move(s, SourcePos{}));
  s.robot.motor.stribeck_speed = 5.0;
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.motor.static_friction = 0.02;
  EXPECT_THROW(scenario_move(s, SourcePos{}), InputError);
  s = straight_scenario();
  s.motion.reset();
  EXPECT_THROW(scenario_move(s, SourcePos{}), InputError);
  s = straight_scenario();
  s.motion->trapezoid->duration = std::numeric_limits<double>::quiet_NaN();  // limits only
  EXPECT_THROW(scenario_move(s, SourcePos{}), InputError);
  s = straight_scenario();
  s.optimize.free_duration = true;  // and no electronics
  EXPECT_THROW(optimize_scenario(s, SourcePos{}, SourcePos{}), InputError);
}

TEST(OptimizeRun, SpeedAndAccelerationLimitsHold) {
  // motion.max_speed and motion.max_accel with the duration: limits of the optimum
  Scenario s = straight_scenario();
  s.motion->trapezoid->max_speed = 0.62;
  s.motion->trapezoid->max_accel = 1.0;
  s.motion->trapezoid->accel_fraction = 0.15;  // peak 0.588 m/s, 0.98 m/s^2: within both
  s.motion->profile = make_trapezoid_motion(*s.motion->trapezoid);
  const OptimizeRun r = optimize_scenario(s, SourcePos{}, SourcePos{});
  EXPECT_EQ(r.optimum.method, "collocation");  // the closed form peaks at 0.66 m/s
  for (std::size_t k = 0; k < r.optimum.t.size(); ++k) {
    EXPECT_LE(r.optimum.v[k], 0.62 * (1 + 1e-4));  // between constraint points: the mesh
    EXPECT_LE(std::abs(r.optimum.a[k]), 1.0 * (1 + 1e-4));
  }
  EXPECT_LT(std::abs(r.resimulated_relative_difference), 1e-3);
}

TEST(OptimizeRun, AnInfeasibleMoveNamesTheDurationWhereItWasGiven) {
  Scenario s = straight_scenario();
  s.supply.voltage = 3.0;
  try {
    optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "motion.duration");
    EXPECT_EQ(e.where().line, 5u);
    EXPECT_NE(e.expected().find("the shortest feasible duration"), std::string::npos);
  }
  // the last --set of the key wins over the file
  EXPECT_EQ(locate_scenario_key(std::nullopt, {"motion.duration=3", "motion.duration=5"},
                                "motion.duration")
                .file,
            "--set #2");
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

bool has_warning(const OptimizeRun& r, const std::string& part) {
  for (const std::string& w : r.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

TEST(OptimizeRunLimits, AGivenTrapezoidThatSaturatesIsNoReference) {
  // at 6 V the 2 m / 4 s trapezoid (peak 0.667 m/s) saturates the motors, while a smoother
  // profile of the same move fits: the trapezoid's run is not the move, so no saving against it
  Scenario s = straight_scenario();
  s.supply.voltage = 6.0;
  const OptimizeRun r = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  EXPECT_GT(r.trapezoid.saturated_s, 0.0);
  EXPECT_FALSE(r.trapezoid.within_limits());
  EXPECT_TRUE(has_warning(r, "the scenario's trapezoid breaks the limits (saturated")) << r.warnings.size();
  const nlohmann::json j = optimize_summary_json(s, r);
  EXPECT_TRUE(j["saving_percent"]["trapezoid"].is_null());
  EXPECT_GT(j["trapezoid"]["saturated_s"].get<double>(), 0.0);
  // the plain example keeps its limits: a number, and no such warning
  const Scenario ok = straight_scenario();
  const OptimizeRun q = optimize_scenario(ok, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  EXPECT_TRUE(q.trapezoid.within_limits());
  EXPECT_TRUE(optimize_summary_json(ok, q)["saving_percent"]["trapezoid"].is_number());
  EXPECT_FALSE(has_warning(q, "breaks the limits"));
}

TEST(OptimizeRunLimits, TheBestTrapezoidKeepsTheSpeedLimit) {
  // 2 m in 4 s with max_speed 0.6 m/s: a trapezoid of fraction f peaks at 2 / (4 (1 - f)), so
  // f <= 1/6; the unconstrained best fraction (0.207) is beyond it
  Scenario s = straight_scenario();
  s.motion->trapezoid->accel_fraction = 0.1;
  s.motion->trapezoid->max_speed = 0.6;
  s.motion->profile = make_trapezoid_motion(*s.motion->trapezoid);
  const OptimizeRun r = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  ASSERT_GT(r.best_accel_fraction, 0.0);
  EXPECT_LE(2.0 / (4.0 * (1.0 - r.best_accel_fraction)), 0.6 * (1.0 + 1e-12));
  // the energy falls with f up to the bound: the best is the last grid point before it (step 0.005)
  EXPECT_NEAR(r.best_accel_fraction, 1.0 / 6.0, 0.005);
}

TEST(OptimizeRunLimits, NetWithoutRegenerationWarns) {
  Scenario s = straight_scenario();
  s.robot.driver.regeneration = false;
  const OptimizeRun r = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  EXPECT_TRUE(has_warning(r, "driver.regeneration = false"));
  s.optimize.objective = OptimizeObjective::drawn;  // what the supply pays: no warning
  const OptimizeRun d = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  EXPECT_FALSE(has_warning(d, "driver.regeneration"));
}

TEST(OptimizeRunLimits, RefusalsNameTheirKeyWhereItWasGiven) {
  Scenario s = straight_scenario();
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.motor.static_friction = 0.02;
  s.robot.motor.stribeck_speed = 5.0;
  // the locator gives each key its own position: the refusal carries the key's, not the file's
  const KeyLocator at = [](const std::string& key) {
    return key == "motor.stribeck_speed" ? SourcePos{"s.toml", 7, 3} : SourcePos{"s.toml", 1, 1};
  };
  try {
    scenario_move(s, SourcePos{"s.toml"}, at);
    ADD_FAILURE() << "a Stribeck curve was taken";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "motor.stribeck_speed") << e.what();
    EXPECT_EQ(e.where().line, 7u);
    EXPECT_EQ(e.where().column, 3u);
    EXPECT_FALSE(e.hint().empty());
  }
  Scenario t = straight_scenario();
  t.robot.terrain.slope = 0.05;
  t.motion->trapezoid.reset();
  TrapezoidRequest a = *straight_scenario().motion->trapezoid, b = a;
  b.path = PathKind::rotate;
  b.target = 1.0;
  t.motion->moves = {a, b};
  t.motion->profile = make_sequence_motion(t.motion->moves);
  try {
    scenario_moves(t, SourcePos{"s.toml"});
    ADD_FAILURE() << "a turn on a slope was taken";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "terrain.slope") << e.what();
  }
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

/// 2 m in 4 s, a 0.5 s rest, a quarter turn in 2 s, then a 1 m arc of radius 1 m in 2.5 s.
Scenario sequence_scenario() {
  Scenario s = straight_scenario();
  TrapezoidRequest a = *s.motion->trapezoid, b = a, c = a;
  b.path = PathKind::rotate;
  b.target = 1.5707963267948966;
  b.duration = 2.0;
  b.start_time = 0.5;
  c.path = PathKind::arc;
  c.target = 1.0;
  c.radius = 1.0;
  c.duration = 2.5;
  s.motion->trapezoid.reset();
  s.motion->moves = {a, b, c};
  s.motion->profile = make_sequence_motion(s.motion->moves);
  return s;
}

TEST(OptimizeSequence, EachMoveIsItsOwnOptimumAndTheFullModelAgrees) {
  // the moves go from rest to rest, so the sequence's optimum is the moves' optima side by side:
  // each equals optimize_move on that move alone, the energies add up, the rest is at zero speed,
  // and the full model re-simulating the whole profile agrees within the contract's 0.1 %
  const Scenario s = sequence_scenario();
  const OptimizeRun r = optimize_scenario(s, SourcePos{"s.toml"}, SourcePos{"s.toml", 5, 12});
  ASSERT_EQ(r.moves.size(), 3u);
  const DriveModel c = make_drive_model(s.robot);
  const std::vector<PlannedMove> plan = scenario_moves(s, SourcePos{});
  double sum = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    MinEnergyOptions o = min_energy_options(s);
    const MinEnergyResult alone = optimize_move(c, plan[k].move, o);
    EXPECT_EQ(r.moves[k].objective_J, alone.objective_J) << k;
    sum += alone.objective_J;
  }
  EXPECT_NEAR(r.optimal.objective_J, sum, 1e-12 * sum);
  EXPECT_NEAR(r.optimal.duration_s, 4.0 + 0.5 + 2.0 + 2.5, 1e-12);
  EXPECT_EQ(plan[2].move.heading, plan[1].move.target);  // the arc starts after the quarter turn
  // the rest: zero wheel speeds from 4 s to 4.5 s
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    if (r.time_s[k] >= 4.0 && r.time_s[k] <= 4.5) {
      EXPECT_EQ(r.wheel_right_radps[k], 0.0) << r.time_s[k];
      EXPECT_EQ(r.wheel_left_radps[k], 0.0) << r.time_s[k];
    }
  EXPECT_LT(std::abs(r.resimulated_relative_difference), 1e-3);
  EXPECT_LT(r.optimal.objective_J, r.trapezoid.objective_J);
  EXPECT_LT(r.optimal.objective_J, r.best_trapezoid.objective_J);
  EXPECT_EQ(r.best_accel_fractions.size(), 3u);
  const nlohmann::json j = optimize_summary_json(s, r);
  ASSERT_EQ(j["moves"].size(), 3u);
  EXPECT_EQ(j["moves"][1]["rest_s"].get<double>(), 0.5);
}

TEST(OptimizeSequence, AStartTimeIsARestBeforeTheMove) {
  // a trapezoid's start_time: the same optimum, later; the rest's electronics counted only
  // with a free duration (objective net, fixed: the motors' energy alone)
  Scenario s = straight_scenario();
  const OptimizeRun plain = optimize_scenario(s, SourcePos{}, SourcePos{});
  s.motion->trapezoid->start_time = 1.0;
  s.motion->profile = make_trapezoid_motion(*s.motion->trapezoid);
  const OptimizeRun later = optimize_scenario(s, SourcePos{}, SourcePos{});
  EXPECT_EQ(later.optimal.objective_J, plain.optimal.objective_J);
  EXPECT_NEAR(later.optimal.duration_s, plain.optimal.duration_s + 1.0, 1e-12);
  EXPECT_EQ(later.time_s.front(), 0.0);
  EXPECT_EQ(later.wheel_right_radps[1], 0.0);  // still at rest at 1 s
  EXPECT_LT(std::abs(later.resimulated_relative_difference), 1e-3);
  EXPECT_NEAR(later.trapezoid.objective_J, plain.trapezoid.objective_J, 1e-6 * plain.trapezoid.objective_J);
}

}  // namespace
}  // namespace ddmr
