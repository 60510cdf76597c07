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
