// Every numeric key of the registry (sim/keys.hpp), moved away from the preset on the paper run:
// the exact path (docs/exact.md) either declines or agrees with the ODE path. A key the exact
// solver silently ignored would fail here; a registry key without a case below fails too, so a
// new key cannot be left out.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/inputs/speed_plan.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sim/simulate.hpp"
#include "ddmr/sim/validate.hpp"
#include "key_moves.hpp"

namespace ddmr {
namespace {

using testing::give_battery;
using testing::plus;
using testing::times;
using testing::to;
using Move = testing::KeyMove;
const std::map<std::string, Move>& moves() { return testing::key_moves(); }

/// The signal level keys, on a signal type that has them.
const std::map<std::string, Move>& level_moves() {
  static const std::map<std::string, Move> m = {
      {"amplitude", {times(1.3)}},  // the paper trapezoid
      {"offset", {plus(0.5)}},
      {"value",
       {times(1.3),
        [](Scenario& s) {
          s.input_right = ConstantSignal{12.0};
          s.input_left = ConstantSignal{6.0};
        }}},
      {"height",
       {times(1.3),
        [](Scenario& s) {
          s.input_right = StepSignal{12.0, 0.0, 1.0};
          s.input_left = StepSignal{-6.0, 2.0, 3.0};
        }}},
  };
  return m;
}

/// The ODE run of the same scenario: dopri5, or rosenbrock4 for an inductive motor, at tight
/// tolerances so that its error (~1e-11 of the energy) is far below the 1e-8 compared.
/// With a gear loss, rosenbrock4 too: on the paper trapezoid T_m = K_t' i - B_m' w decays to 0 on
/// the hold (the viscous friction is before the gear), the gear's event function hovers at
/// rounding level, and dopri5 at rtol 1e-12 stalls there (an ODE-path issue, docs/exact.md).
SimulationResult ode(Scenario s) {
  const DriveModel c = make_drive_model(s.robot);
  s.simulation.method = s.robot.motor.inductance > 0.0 || c.has_gear_loss()
                            ? IntegratorMethod::rosenbrock4
                            : IntegratorMethod::dopri5;
  s.simulation.rtol = 1e-12;
  s.simulation.atol = 1e-12;
  return simulate(s, nullptr, RunOptions{.output_clock = false});
}

/// Exact declines, or agrees with the ODE path to 1e-8 of the energy drawn. Returns whether the
/// exact path ran.
bool expect_exact_declines_or_agrees(const Scenario& s, const std::string& what) {
  EXPECT_FALSE(validate_scenario(s).has_value()) << what << ": the moved run must stay valid";
  const auto exact = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
  if (!exact && std::getenv("DDMR_EXACT_VERBOSE") != nullptr)
    std::printf("%s: declined: %s\n", what.c_str(), simulate(s).solver.declined.reason().c_str());
  if (!exact) return false;  // the exact path declines: simulate takes the ODE path
  EXPECT_TRUE(exact->ok()) << what << ": " << exact->failure_cause;
  const SimulationResult r = ode(s);
  EXPECT_TRUE(r.ok()) << what << ": " << r.failure_cause;
  if (std::getenv("DDMR_EXACT_VERBOSE") != nullptr) {
    std::printf("%s: events exact %llu ode %llu, drawn diff %.2e, net diff %.2e of drawn\n",
                what.c_str(), static_cast<unsigned long long>(exact->solver.stats.events),
                static_cast<unsigned long long>(r.solver.stats.events),
                (exact->energy.drawn_J - r.energy.drawn_J) / r.energy.drawn_J,
                (exact->energy.net_J - r.energy.net_J) / r.energy.drawn_J);
  }
  EXPECT_GT(r.solver.stats.steps, 100u) << what << ": the ODE side must have integrated";
  EXPECT_GT(r.energy.drawn_J, 1.0) << what;
  const double tol = 1e-8 * r.energy.drawn_J;
  EXPECT_NEAR(exact->energy.drawn_J, r.energy.drawn_J, tol) << what;
  EXPECT_NEAR(exact->energy.returned_J, r.energy.returned_J, tol) << what;
  EXPECT_NEAR(exact->energy.net_J, r.energy.net_J, tol) << what;
  EXPECT_NEAR(exact->energy.source_J, r.energy.source_J, tol) << what;
  EXPECT_EQ(exact->battery.has_value(), r.battery.has_value()) << what;
  if (exact->battery && r.battery) {
    // the pack beside the closed form against the ODE's coupled pack
    EXPECT_NEAR(exact->battery->chemical_energy_J, r.battery->chemical_energy_J,
                1e-8 * r.battery->chemical_energy_J)
        << what;
    EXPECT_NEAR(exact->battery->soc_final, r.battery->soc_final, 1e-11) << what;
  }
  return true;
}

Scenario paper() { return default_scenario(presets().front()); }

TEST(ExactVsOde, TheMoveOfEveryKeyChangesTheScenario) {
  // a move that changed nothing would test nothing
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::optional_number) continue;
    const auto it = moves().find(std::string(k.key));
    ASSERT_NE(it, moves().end()) << k.key << " is a registry number key without a case here";
    Scenario s = paper();
    it->second.context(s);
    const double before = k.get(s);
    k.set(s, it->second.value(before));
    EXPECT_NE(k.get(s), before) << k.key;
    EXPECT_TRUE(in_domain(k.get(s), k.domain)) << k.key;
  }
}

TEST(ExactVsOde, ABatteryRunsBesideTheOpenLoop) {
  // the pack integrated beside the open loop's closed form (docs/exact.md, "The battery beside
  // the closed form"): no decline, and the pack's report as the tight ODE's on the coupled system
  Scenario s = paper();
  give_battery(s);
  EXPECT_EQ(exact_not_applicable_reason(s), "");
  const auto ex = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
  ASSERT_TRUE(ex.has_value());
  ASSERT_TRUE(ex->battery.has_value());
  const SimulationResult r = ode(s);
  ASSERT_TRUE(r.ok() && r.battery.has_value());
  const double scale = r.battery->chemical_energy_J;
  EXPECT_NEAR(ex->battery->chemical_energy_J, r.battery->chemical_energy_J, 1e-9 * scale);
  EXPECT_NEAR(ex->battery->terminal_energy_J, r.battery->terminal_energy_J, 1e-9 * scale);
  EXPECT_NEAR(ex->battery->r0_loss_J, r.battery->r0_loss_J, 1e-9 * scale);
  EXPECT_NEAR(ex->battery->soc_final, r.battery->soc_final, 1e-12);
  EXPECT_NEAR(ex->battery->min_voltage_V, r.battery->min_voltage_V, 1e-7 * r.battery->min_voltage_V);
  EXPECT_LT(std::abs(ex->battery->bus_residual_J), 1e-9 * scale);
  const SimulationResult via = simulate(s, nullptr, RunOptions{.output_clock = false});
  EXPECT_TRUE(via.solver.exact);
}

TEST(ExactVsOde, TheBaseRunAgrees) {
  EXPECT_TRUE(expect_exact_declines_or_agrees(paper(), "the paper run")) << "exact must run";
}

TEST(ExactVsOde, EveryNumberKeyDeclinesOrAgrees) {
  std::size_t covered = 0;
  std::set<std::string> declined;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::optional_number) continue;
    const auto it = moves().find(std::string(k.key));
    ASSERT_NE(it, moves().end()) << k.key << " is a registry number key without a case here";
    Scenario s = paper();
    it->second.context(s);
    k.set(s, it->second.value(k.get(s)));
    if (!expect_exact_declines_or_agrees(s, std::string(k.key)))
      declined.insert(std::string(k.key));
    ++covered;
  }
  EXPECT_EQ(covered, moves().size()) << "a case here names no registry key";
  // a centre of mass off the axle makes the planar model nonlinear (k != 0, docs/exact.md) and a
  // Stribeck curve is not piecewise linear: those go to the ODE path; every other key, the power
  // train's piecewise-linear modes, the current limit, a slope on this straight run and the
  // battery's keys (the pack beside the closed form) included, is solved in closed form and
  // compared above, but battery.initial_soc: at 0.8 the 3-cell pack's 11.9 V is below the paper's
  // 12 V inputs, the driver clamps, and the closed form declines it by name (battery)
  const std::set<std::string> expected = {"chassis.com_offset", "payload.offset",
                                          "motor.stribeck_speed", "battery.initial_soc"};
  EXPECT_EQ(declined, expected);
}

TEST(ExactVsOde, EverySignalLevelKeyDeclinesOrAgrees) {
  for (const std::string& level : signal_level_names()) {
    const auto it = level_moves().find(level);
    ASSERT_NE(it, level_moves().end()) << level << " is a signal level without a case here";
    for (const bool right : {true, false}) {
      Scenario s = paper();
      it->second.context(s);
      Signal& sig = right ? s.input_right : s.input_left;
      const auto before = signal_level(sig, level);
      ASSERT_TRUE(before.has_value()) << level;
      ASSERT_TRUE(set_signal_level(sig, level, it->second.value(*before)));
      EXPECT_TRUE(
          expect_exact_declines_or_agrees(s, (right ? "input.right." : "input.left.") + level))
          << level << ": the exact path solves every signal type";
    }
  }
  EXPECT_EQ(level_moves().size(), signal_level_names().size());
}

// Breakaway where the motor's torque is 0: p3dx_measured has static = Coulomb friction, no
// viscous friction and no rolling resistance, so a wheel breaks away where K_t' i = tau_s' and
// slips on with T_m = K_t' i - tau_c' = 0. The located breakaway is the last point with a^+ <= 0,
// T_m there is the root's rounding (-1e-14 N*m); with a gear loss, choosing the gear's direction
// from that sign (backdriven) fired the gear event at once, the wheel at w = 0 was held again, the
// breakaway fired again, and the run ended in "step size underflow" at t = 0.1398 s. The rising
// sigma T_m decides there (drive_modes.hpp, gear_direction): the motor drives.
Scenario measured_ramps(double eta, IntegratorMethod method) {
  Scenario s;
  s.robot = find_preset("p3dx_measured")->robot;
  s.robot.gear_efficiency = eta;
  RampSignal ramp;
  ramp.height = 2.0;
  ramp.duration = 1.0;
  s.input_right = ramp;
  s.input_left = ramp;
  s.simulation.duration = 1.0;
  s.simulation.method = method;
  return s;
}

TEST(ExactVsOde, BreakawayAtZeroMotorTorqueRunsAndAgrees) {
  for (double eta : {0.9, 0.6}) {
    const auto exact = simulate_exact(measured_ramps(eta, IntegratorMethod::dopri5), nullptr,
                                      RunOptions{.output_clock = false});
    ASSERT_TRUE(exact.has_value() && exact->ok()) << eta;
    for (IntegratorMethod m : {IntegratorMethod::dopri5, IntegratorMethod::rosenbrock4}) {
      const std::string what = std::string(integrator_method_name(m)) + " eta " +
                               std::to_string(eta);
      Scenario s = measured_ramps(eta, m);
      s.simulation.rtol = 1e-12;
      s.simulation.atol = 1e-12;
      const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
      ASSERT_TRUE(r.ok()) << what << ": " << r.failure_cause;
      EXPECT_FALSE(r.solver.exact) << what;
      // both wheels break away once, together, and stay slipping with the motor driving: one
      // located event (the two breakaways), no gear switch after it
      EXPECT_EQ(r.solver.stats.events, 1u) << what;
      // the ODE path at rtol 1e-12 agrees with the closed form as on the paper run
      // (expect_exact_declines_or_agrees: 1e-8 of the energy drawn)
      const double tol = 1e-8 * exact->energy.drawn_J;
      EXPECT_NEAR(r.energy.drawn_J, exact->energy.drawn_J, tol) << what;
      EXPECT_NEAR(r.energy.net_J, exact->energy.net_J, tol) << what;
      EXPECT_NEAR(r.energy.gear_loss_J, exact->energy.gear_loss_J, tol) << what;
      EXPECT_NEAR(r.energy.coulomb_loss_J, exact->energy.coulomb_loss_J, tol) << what;
      // the ledger closes on both paths (the step guard's bound is 1e-6; these close to ~1e-12)
      EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << what;
      EXPECT_LE(std::abs(exact->energy.balance_residual_J), 1e-9 * exact->energy.drawn_J) << what;
      // the motor drives the whole way: the gear loses (1 - eta) of the delivered work, > 0
      EXPECT_GT(r.energy.gear_loss_J, 0.0) << what;
    }
  }
}

// The same breakaway under speed control (always the ODE path): a straight trapezoid of
// p3dx_measured with a gear loss from rest, the controller's voltage rising through the
// breakaway of both wheels. (This run also passed before gear_direction; it guards the choice at
// a breakaway under control, where the gear loss must be booked and the ledger close.)
TEST(ExactVsOde, SpeedControlFromRestWithGearLossRuns) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TrapezoidRequest q;
  q.path = PathKind::straight;
  q.target = 1.0;
  q.duration = 4.0;
  q.accel_fraction = 0.25;
  q.max_speed = nan;
  q.max_accel = nan;
  for (double eta : {0.9, 0.6}) {
    Scenario s;
    s.robot = find_preset("p3dx_measured")->robot;
    s.robot.gear_efficiency = eta;
    s.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
    s.simulation.duration = 4.0;
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << eta << ": " << r.failure_cause;
    // default rtol 1e-8: the step guard's own bound is 1e-6 of the drawn energy
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-6 * r.energy.drawn_J) << eta;
    EXPECT_GT(r.energy.gear_loss_J, 0.0) << eta;
    ASSERT_TRUE(r.tracking.has_value());
    std::printf("[breakaway] eta %.1f: net %.9f J, gear %.9f J, events %llu, residual/drawn %.3g\n",
                eta, r.energy.net_J, r.energy.gear_loss_J,
                static_cast<unsigned long long>(r.solver.stats.events),
                std::abs(r.energy.balance_residual_J) / r.energy.drawn_J);
  }
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

/// The paper robot under speed control on an arc (both wheels forward, unequal): the closed form
/// under speed control (docs/exact.md, "Speed control").
Scenario controlled_arc() {
  Scenario s = paper();
  TrapezoidRequest q;
  q.path = PathKind::arc;
  q.target = 1.5;
  q.radius = 1.0;
  q.duration = 4.0;
  q.accel_fraction = 0.3;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  s.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
  s.simulation.duration = 5.0;
  return s;
}

// Every registry number key moved on the speed-controlled arc: the closed form declines, naming
// the keys, or agrees with dopri5 / rosenbrock4 at rtol 1e-12 to 1e-8 of the energy drawn (and
// the pack's chemical energy, with a battery). The keys it declines are exactly the terms it does
// not take (a centre of mass off the axle, a Stribeck curve, the inductance) and a slope, which
// turns with the heading on the arc (declined at run time); the power train's modes, the current
// limit (not reached here), the pack beside it and every other key agree.
TEST(ExactVsOde, EveryNumberKeyDeclinesOrAgreesUnderSpeedControl) {
  std::set<std::string> declined;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::optional_number) continue;
    const auto it = moves().find(std::string(k.key));
    ASSERT_NE(it, moves().end()) << k.key;
    Scenario s = controlled_arc();
    it->second.context(s);
    k.set(s, it->second.value(k.get(s)));
    if (k.key == std::string_view("simulation.duration")) s.simulation.duration = 5.0 * 1.3;
    SolverDecline why;
    const auto ex = simulate_exact(s, make_drive_model(s.robot), nullptr,
                                   RunOptions{.output_clock = false}, &why);
    if (!ex) {
      declined.insert(std::string(k.key));
      EXPECT_FALSE(why.keys().empty()) << k.key << ": a decline names its keys";
      continue;
    }
    const SimulationResult r = ode(s);
    ASSERT_TRUE(r.ok()) << k.key << ": " << r.failure_cause;
    const double tol = 1e-8 * r.energy.drawn_J;
    EXPECT_NEAR(ex->energy.drawn_J, r.energy.drawn_J, tol) << k.key;
    EXPECT_NEAR(ex->energy.returned_J, r.energy.returned_J, tol) << k.key;
    EXPECT_NEAR(ex->energy.net_J, r.energy.net_J, tol) << k.key;
    EXPECT_NEAR(ex->energy.source_J, r.energy.source_J, tol) << k.key;
    EXPECT_NEAR(ex->energy.bus_J, r.energy.bus_J, tol) << k.key;
    EXPECT_NEAR(ex->final.x_m, r.final.x_m, 1e-8) << k.key;
    EXPECT_NEAR(ex->final.y_m, r.final.y_m, 1e-8) << k.key;
    ASSERT_EQ(ex->battery.has_value(), r.battery.has_value()) << k.key;
    if (r.battery) {
      EXPECT_NEAR(ex->battery->chemical_energy_J, r.battery->chemical_energy_J,
                  1e-8 * r.battery->chemical_energy_J)
          << k.key;
      EXPECT_NEAR(ex->battery->soc_final, r.battery->soc_final, 1e-11) << k.key;
    }
  }
  const std::set<std::string> expected = {"chassis.com_offset", "payload.offset",
                                          "motor.stribeck_speed", "motor.inductance",
                                          "terrain.slope", "terrain.slope_heading"};
  EXPECT_EQ(declined, expected);
}

TEST(ExactVsOde, OnASlopeAwayFromTheOriginThePotentialIsMeasuredFromTheStart) {
  // the closed form's stored terms are measured from the initial pose (the potential's
  // reference): off the origin on a slope the run closes its balance, and its potential energy
  // and final pose are the ODE's (a closed form that measured from the origin failed its balance)
  Scenario s = paper();
  s.robot.terrain.slope = 0.05;
  s.robot.terrain.slope_heading = 0.4;
  s.initial = InitialPose{2.0, 1.0, 0.3};
  SolverDecline why;
  const auto ex = simulate_exact(s, make_drive_model(s.robot), nullptr,
                                 RunOptions{.output_clock = false}, &why);
  ASSERT_TRUE(ex.has_value()) << why.reason();
  ASSERT_TRUE(ex->ok()) << ex->failure_cause;
  const SimulationResult r = ode(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_NEAR(ex->energy.potential_final_J, r.energy.potential_final_J,
              1e-8 * std::abs(r.energy.potential_final_J));
  EXPECT_GT(std::abs(r.energy.potential_final_J), 1.0);  // the run climbs (or descends) the plane
  EXPECT_NEAR(ex->final.x_m, r.final.x_m, 1e-8);
  EXPECT_NEAR(ex->energy.net_J, r.energy.net_J, 1e-8 * r.energy.drawn_J);
}

}  // namespace
}  // namespace ddmr
