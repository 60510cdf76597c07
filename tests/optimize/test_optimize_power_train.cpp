// `ddmr optimize` on the realistic robot (docs/models.md, "The power train in the optimizer",
// "A battery in the optimizer"): examples/optimize_warehouse.toml (24:1 gear with losses both
// ways, Coulomb, static and viscous friction, rolling resistance, driver resistance and current
// limit, electronics, a 7s2p pack with an RC pair). The references are independent: the forward
// gear law of the full model, the pack's own operating point, the full model's re-simulation of
// the optimum (its own ODE and battery), a finer mesh, and the work against gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ddmr/model/drive_model.hpp"
#include "ddmr/optimize/min_energy.hpp"
#include "ddmr/optimize/optimize_run.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/run.hpp"

namespace ddmr {
namespace {

Scenario warehouse(bool battery) {
  Scenario s = load_scenario(std::filesystem::path(DDMR_SOURCE_DIR) / "examples/optimize_warehouse.toml",
                              std::nullopt, {});
  if (!battery) {
    s.battery.reset();
    s.supply.voltage = 24.0;
    s.optimize.objective = OptimizeObjective::net;
  }
  return s;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(OptimizerPowerTrain, TheGearLawIsTheInverseOfTheFullModels) {
  // path model: T_m = K_t' G(y) for a wheel-side torque K_t' y; the full model's forward law
  // gear_output(T_m) must give the wheel-side torque back, in both directions of power flow
  const Scenario s = warehouse(false);
  const DriveModel c = make_drive_model(s.robot);
  for (double target : {3.0, -3.0}) {
    const PathModel m = make_path_model(c, Move{PathKind::straight, target, 0.0, 5.0});
    for (double y : {2.5, 0.3, -0.3, -2.5}) {
      const double Tm = c.Kt * gear_input(m, 0, y);
      const bool drives = Tm * m.sigma[0] > 0.0;  // power flows from the motor to the wheel
      EXPECT_NEAR(gear_output(c, Tm, drives), c.Kt * y, 1e-14 * std::abs(c.Kt * y)) << y;
      EXPECT_NEAR(gear_output_for(m, 0, gear_input(m, 0, y)), y, 1e-15 * std::abs(y));
    }
  }
}

TEST(OptimizerPowerTrain, ThePacksCurrentIsItsOperatingPoint) {
  // the quasi-static pack with R_E = R_V = R0 (no RC pair) is the pack at rest: its current at a
  // bus power is battery_operating_point's, a separate solution of V_t I = P
  Scenario s = warehouse(true);
  s.battery->rc.clear();
  const BatteryModel b = make_battery_model(*s.battery);
  const PackModel pk = make_pack_model(b, 5.0, 5.0, true);
  EXPECT_EQ(pk.R_energy, b.R0);
  for (double P : {-150.0, 0.0, 40.0, 600.0}) {
    const BatteryOperatingPoint op = battery_operating_point(b, initial_battery_state(b), P + 5.0);
    EXPECT_NEAR(pk.current(pk.bus_power(P), pk.R_energy), op.current_A, 1e-12 * (1 + std::abs(op.current_A)));
    EXPECT_NEAR(pk.terminal_voltage(P), op.terminal_V, 1e-12 * op.terminal_V);
  }
  // an RC pair adds R_k (1 - (1 - e^-x)/x), x = T/tau: half of R_k for T << tau, all of it for T >> tau
  const BatteryModel b1 = make_battery_model(*warehouse(true).battery);
  const double Rk = b1.R[0], tau = b1.tau[0];
  // (series x/2 - x^2/6 + x^3/24 at x = 1e-3: the rest is 1e-12 of it)
  const double x = 1e-3;
  EXPECT_NEAR(make_pack_model(b1, x * tau, 0, true).R_energy - b1.R0,
              Rk * (x / 2 - x * x / 6 + x * x * x / 24), 1e-9 * Rk * x);
  EXPECT_NEAR(make_pack_model(b1, 1e4 * tau, 0, true).R_energy - b1.R0, Rk * (1 - 1e-4), 1e-12);
  EXPECT_EQ(make_pack_model(b1, 5.0, 0, true).R_voltage, b1.R0 + Rk);
}

TEST(OptimizerPowerTrain, TheGearedRobotsOptimumIsWhatTheFullModelSpends) {
  // ideal 24 V supply, objective net: the optimum re-simulated by the full model under speed
  // control (its own ODE, friction modes, gear events) within the contract's 0.1 %, and cheaper
  // than the scenario's trapezoid and the best trapezoid, both run by the full model
  const Scenario s = warehouse(false);
  const OptimizeRun r = optimize_scenario(s, SourcePos{"w.toml"}, SourcePos{"w.toml", 60, 12});
  EXPECT_EQ(r.optimum.method, "collocation");
  EXPECT_GT(r.optimum.gear_smoothing_A, 0.0);
  EXPECT_LT(std::abs(r.resimulated_relative_difference), 1e-3);
  EXPECT_LT(r.optimal.objective_J, r.trapezoid.objective_J);
  EXPECT_LT(r.optimal.objective_J, r.best_trapezoid.objective_J);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

TEST(OptimizerPowerTrain, MeshAndSmoothingConverge) {
  // the optimum's exact-law energy on the default mesh (60 elements) against a mesh twice as
  // fine: the discretisation's error (measured 7e-7); and the smoothing stopped at 1e-4 instead
  // of 2.5e-5: the optimum coasts on the kink, so the error is first order in eps (measured
  // 1.07e-5 between the two, so about 3.6e-6 left at 2.5e-5; docs/models.md)
  const Scenario s = warehouse(false);
  const DriveModel c = make_drive_model(s.robot);
  const Move mv = scenario_move(s, SourcePos{});
  MinEnergyOptions o = min_energy_options(s);
  o.shortest = false;
  o.sample_profile = false;
  const MinEnergyResult base = optimize_move(c, mv, o);
  ASSERT_TRUE(base.ok) << base.message;
  EXPECT_EQ(base.intervals, 60);
  MinEnergyOptions fine = o;
  fine.intervals = 2 * base.intervals;
  const MinEnergyResult f = optimize_move(c, mv, fine);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.gear_smoothing_A, base.gear_smoothing_A, 1e-12);  // both reached the last eps
  EXPECT_LT(rel(base.objective_J, f.objective_J), 2e-6);
  MinEnergyOptions coarse = o;
  coarse.gear_smoothing_last = 1e-4;
  const MinEnergyResult g = optimize_move(c, mv, coarse);
  ASSERT_TRUE(g.ok) << g.message;
  EXPECT_GT(g.gear_smoothing_A, 3.9 * base.gear_smoothing_A);
  EXPECT_LT(rel(base.objective_J, g.objective_J), 2e-5);
  EXPECT_LE(base.objective_J, g.objective_J);  // the sharper kink is the truer law: less energy
}

TEST(OptimizerPowerTrain, UpASlopeTheOptimumPaysTheLiftAndTheFullModelAgrees) {
  // 3 m straight up a 5 % grade: the optimum's net energy exceeds the level optimum's by at least
  // the work against gravity m g sin(theta) d (gear and copper losses on top), and the full
  // model re-simulates it within 0.1 %
  Scenario s = warehouse(false);
  const OptimizeRun level = optimize_scenario(s, SourcePos{}, SourcePos{});
  s.robot.terrain.slope = std::atan(0.05);
  const OptimizeRun up = optimize_scenario(s, SourcePos{}, SourcePos{});
  const DriveModel c = make_drive_model(s.robot);
  const double lift = c.m * 9.80665 * std::sin(s.robot.terrain.slope) * 3.0;
  EXPECT_GT(up.optimal.net_J - level.optimal.net_J, lift);
  EXPECT_LT(up.optimal.net_J - level.optimal.net_J, lift / (0.82 * 0.82));
  EXPECT_LT(std::abs(up.resimulated_relative_difference), 1e-3);
}

TEST(OptimizerPowerTrain, OnItsPackTheObjectiveIsTheChemicalEnergy) {
  // objective source with a [battery]: the pack's chemical energy, electronics included; the
  // full model's battery (state of charge, RC pair, terminal voltage) re-simulates the optimum
  // within 0.1 %, and the optimum beats the trapezoids on the same pack
  const Scenario s = warehouse(true);
  const OptimizeRun r = optimize_scenario(s, SourcePos{}, SourcePos{});
  EXPECT_GT(r.optimal.chemical_J, r.optimal.net_J);  // electronics and the pack's own losses
  EXPECT_EQ(r.optimal.objective_J, r.optimal.chemical_J);
  EXPECT_EQ(r.resimulated.objective_J, r.resimulated.chemical_J);
  EXPECT_LT(std::abs(r.resimulated_relative_difference), 1e-3);
  EXPECT_LT(r.optimal.objective_J, r.trapezoid.objective_J);
  EXPECT_LT(r.optimal.objective_J, r.best_trapezoid.objective_J);
  // the chemical energy exceeds the bus energy (net + electronics) by the pack's losses, R I^2
  // at the least: a balance, with the current's mean square above its mean's square
  const double bus = r.resimulated.net_J + 5.0 * r.resimulated.duration_s;
  EXPECT_GT(r.resimulated.chemical_J, bus);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

TEST(OptimizerPowerTrain, ASequenceOnThePackMoveByMove) {
  // examples/optimize_sequence.toml: 3 m, a 1 s rest, a quarter turn, a 0.5 s rest, 2 m. The
  // full model's re-simulation exceeds the optimizer by what its speed controller spends in the
  // rests, holding a current against static friction (the optimizer's rests cost the electronics
  // only): without that share the two agree within the contract's 0.1 %, and the warning says so
  const Scenario s = load_scenario(std::filesystem::path(DDMR_SOURCE_DIR) / "examples/optimize_sequence.toml",
                                   std::nullopt, {});
  const OptimizeRun r = optimize_scenario(s, SourcePos{}, SourcePos{});
  ASSERT_EQ(r.moves.size(), 3u);
  EXPECT_EQ(r.rests_s, (std::vector<double>{0.0, 1.0, 0.5}));
  double rest_J = 0.0;
  for (std::size_t i = 1; i < r.optimal_rows.size(); ++i) {
    const Sample& p = r.optimal_rows[i - 1];
    const Sample& q = r.optimal_rows[i];
    const bool in_rest = (p.time_s >= 5.0 && q.time_s <= 6.0) || (p.time_s >= 8.0 && q.time_s <= 8.5);
    if (in_rest) rest_J += 0.5 * (p.power_W + q.power_W) * (q.time_s - p.time_s);
  }
  EXPECT_GT(rest_J, 0.0);
  // the pack's chemical energy of that motor energy: at least the energy itself
  const double gap = r.resimulated.objective_J - r.optimal.objective_J;
  EXPECT_GT(gap, rest_J);
  EXPECT_LT(std::abs(gap - rest_J) / r.optimal.objective_J, 1e-3);
  bool said = false;
  for (const std::string& w : r.warnings) said = said || w.find("during the rests") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_LT(r.optimal.objective_J, r.best_trapezoid.objective_J);
}

}  // namespace
}  // namespace ddmr

#include <cstdio>
#include <set>

#include "ddmr/sim/compare.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sim/simulate.hpp"
#include "key_moves.hpp"

namespace ddmr {
namespace {

/// A 2 m arc of radius 1.5 m in 4 s on the P3-DX (a straight 2 m for the slope's keys: a slope on
/// a turn is refused), a quarter of the time accelerating.
Scenario every_key_base(bool straight) {
  Scenario s = default_scenario(*find_preset("p3dx"));
  TrapezoidRequest q;
  q.path = straight ? PathKind::straight : PathKind::arc;
  q.target = 2.0;
  q.radius = straight ? 0.0 : 1.5;
  q.duration = 4.0;
  q.accel_fraction = 0.25;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  MotionSpec m;
  m.trapezoid = q;
  m.profile = make_trapezoid_motion(q);
  s.motion = m;
  s.simulation.duration = 4.0;
  return s;
}

TEST(OptimizerEveryKey, DeclinesByNameOrItsTrapezoidIsTheMixedAndTheFullModels) {
  // every registry number key, moved from the preset (tests/key_moves.hpp): the optimizer either
  // refuses the scenario naming the key, or its flat model's energy of the trapezoid is
  //  - compare's mixed model's (the inverse of the same laws, energy_models.hpp) on the same
  //    profile, to the mixed model's trapezoid rule over the 1 ms rows (h^2: 7.5e-8 of the energy
  //    drawn measured, 1.3e-7 at 1.3 ms), and with static friction above the Coulomb value to its
  //    first row's breakaway current (2.8e-6 measured);
  //  - the full model's run under speed control: to the ODE's or closed form's rounding (1.1e-9
  //    measured) where the controller tracks exactly (its feedforward, the paper's mixed model,
  //    knows the term), else within its tracking error: the power train's terms are not in the
  //    feedforward, the PI part corrects them (speed errors 1.6e-3 to 9.5e-3 rad/s, energies up
  //    to 3.2e-4 apart, gear.efficiency);
  //  - with a battery, the chemical energy of the mixed model's bus power through the full pack,
  //    to the optimizer's quasi-static pack (1.75e-4 measured).
  std::set<std::string> declined;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::optional_number) continue;
    const std::string key(k.key);
    const auto it = testing::key_moves().find(key);
    ASSERT_NE(it, testing::key_moves().end()) << key;
    Scenario s = every_key_base(key.rfind("terrain.", 0) == 0);
    it->second.context(s);
    k.set(s, it->second.value(k.get(s)));
    if (key == "simulation.duration") s.simulation.duration = 4.0 * 1.3;
    std::vector<PlannedMove> plan;
    try {
      plan = scenario_moves(s, SourcePos{});
    } catch (const InputError& e) {
      EXPECT_FALSE(e.key().empty()) << key;
      declined.insert(e.key());
      continue;
    }
    const MinEnergyOptions o = min_energy_options(s);
    const PathModel m = make_path_model(make_drive_model(s.robot), plan.front().move);
    const std::optional<PackModel> pack = pack_for(o, 4.0);
    const MoveEnergy e = trapezoid_energy(m, 4.0, 0.25, pack ? &*pack : nullptr);
    const SimulationResult r = simulate(s, nullptr, RunOptions{});
    ASSERT_TRUE(r.ok()) << key << ": " << r.failure_cause;
    const CompareResult c = compare_models(s);
    ASSERT_TRUE(c.ok()) << key;
    const double drawn = r.energy.drawn_J;
    const double mixed_tol = key == "motor.static_friction" ? 5e-6 : 2e-7;
    EXPECT_NEAR(e.net_J, c.mixed_model.net_J, mixed_tol * drawn) << key;
    const bool tracks = r.tracking->max_wheel_speed_error_radps < 1e-6;
    EXPECT_NEAR(e.net_J, r.energy.net_J, (tracks ? 3e-9 : 1e-3) * drawn)
        << key << " (tracking error " << r.tracking->max_wheel_speed_error_radps << " rad/s)";
    if (pack) {
      ASSERT_TRUE(c.mixed_model.pack.has_value()) << key;
      EXPECT_NEAR(e.chemical_J, c.mixed_model.pack->chemical_J, 3e-4 * c.mixed_model.pack->chemical_J)
          << key;
    }
  }
  EXPECT_EQ(declined, (std::set<std::string>{"motor.inductance", "motor.stribeck_speed"}));
}

}  // namespace
}  // namespace ddmr
