// The exact path with the power train's piecewise-linear modes (docs/exact.md, "The power
// train"): Coulomb and static friction with stick-slip, gear efficiency by the direction of power
// flow, rolling resistance, the driver's resistance and the electronics load, against the ODE path
// at rtol 1e-12 on every summary field; the closed forms of a stop and of a breakaway; what it
// still declines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "ddmr/model/drive_model.hpp"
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
      // one motor driven, the other at 0 V: the idle wheel stays held by static friction while
      // the driven one slips, alone in the planar body's row of inertia M11 + J_d
      Scenario s = power_train(L);
      s.robot.motor.static_friction = 0.03;
      s.input_left = ConstantSignal{0.0};
      out.push_back({"one_wheel_held" + sfx, s});
      // the idle motor's voltage ramps up: its wheel breaks away while the other slips, the
      // breakaway coupled to the other wheel's torque through M12
      // (the driven one held at 12 V, so that both gears stay forward: two directions on the
      // planar body decline the open loop's closed form)
      RampSignal ramp;
      ramp.height = 12.0;
      ramp.duration = 8.0;
      s.input_right = ConstantSignal{12.0};
      s.input_left = ramp;
      s.simulation.duration = 8.0;
      out.push_back({"coupled_breakaway" + sfx, s});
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
    {
      // climbing a slope along its steepest ascent, straight: gravity constant, potential stored
      Scenario s = power_train(L);
      s.robot.motor.static_friction = 0.02;
      s.robot.terrain.slope = 0.05;
      s.robot.terrain.slope_heading = 0.3;
      s.initial.heading = 0.3;
      s.simulation.duration = 12.0;
      out.push_back({"climb" + sfx, s});
    }
    {
      // on a steeper slope at rest with 0 V: held by the static friction, then pushed up and
      // released, it rolls back down (a breakaway backward under gravity, backdriving the gear)
      Scenario s = power_train(L);
      s.robot.motor.static_friction = 0.05;
      s.robot.terrain.slope = 0.08;
      s.input_right = trapezoid(12.0, 1.0, 1.0, 1.0, 0.0, 1.0);
      s.input_left = trapezoid(12.0, 1.0, 1.0, 1.0, 0.0, 1.0);
      s.simulation.duration = 8.0;
      s.robot.dynamics = DynamicsModel::per_wheel;
      out.push_back({"roll_back_per_wheel" + sfx, s});
    }
    {
      // the driver's current limit: held on the start and on the fall (the current hits -I)
      Scenario s = power_train(L);
      s.robot.driver.current_limit = 1.5;
      s.input_right = StepSignal{-10.0, 12.0, 5.0};
      s.input_left = StepSignal{-10.0, 12.0, 5.0};
      s.simulation.duration = 8.0;
      out.push_back({"current_limit" + sfx, s});
      // per wheel, with static friction and unequal inputs
      s.robot.dynamics = DynamicsModel::per_wheel;
      s.robot.motor.static_friction = 0.015;
      s.input_right = trapezoid(12.0, 0.5, 3.0, 0.5);
      s.input_left = trapezoid(8.0, 1.0, 2.0, 1.0, -4.0, 0.5);
      out.push_back({"current_limit_per_wheel" + sfx, s});
    }
    {
      // no regeneration: the brake resistor takes the bus's negative part, P + P_e < 0
      Scenario s = power_train(L);
      s.robot.driver.regeneration = false;
      s.input_right = StepSignal{-10.0, 12.0, 4.0};
      s.input_left = StepSignal{-10.0, 12.0, 4.0};
      s.simulation.duration = 6.0;
      out.push_back({"brake_resistor" + sfx, s});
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
  if (GetParam().name.starts_with("roll_back")) {
    EXPECT_LT(o.final.wheel_speed_right_radps, 0.0);  // it does roll back down
  }
  if (!s.robot.driver.regeneration) {
    EXPECT_GT(o.energy.brake_loss_J, 1.0);
  }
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
                "electronics %.4f driver %.4f brake %.4f, worst %.2e (%s), residual %.1e\n",
                GetParam().name.c_str(), drawn,
                static_cast<unsigned long long>(ex->solver.stats.events),
                static_cast<unsigned long long>(o.solver.stats.events), ex->energy.coulomb_loss_J,
                ex->energy.gear_loss_J, ex->energy.rolling_loss_J, ex->energy.electronics_J,
                ex->energy.driver_loss_J, ex->energy.brake_loss_J, worst, worst_key.c_str(),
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

/// A straight run of the P3-DX at a constant voltage with Coulomb friction and rolling resistance,
/// no gear loss (eta = 1), L = 0.
Scenario coulomb_straight(double V, double duration) {
  Scenario s = make_scenario(ConstantSignal{V}, ConstantSignal{V}, duration);
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.rolling_resistance = 0.02;
  return s;
}

TEST(ExactPowerTrainClosedForm, SteadyStateWithCoulombFriction) {
  // K_t' (V - K_e' w)/R - B_m' w - tau_c' - tau_rr / eta_f = 0 at the steady state
  Scenario s = coulomb_straight(12.0, 40.0);
  s.robot.gear_efficiency = 0.8;
  const DriveModel c = make_drive_model(s.robot);
  const double w_ss = (c.Kt * 12.0 / c.R - c.tau_c - c.tau_rr / c.eta_f) / (c.Bm + c.Kt * c.Ke / c.R);
  const auto r = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
  ASSERT_TRUE(r && r->ok());
  EXPECT_NEAR(r->final.wheel_speed_right_radps, w_ss, 1e-12 * w_ss);
  EXPECT_NEAR(r->final.wheel_speed_left_radps, w_ss, 1e-12 * w_ss);
}

TEST(ExactPowerTrainClosedForm, BreakawayVoltageKeepsTheRobotExactlyStill) {
  // L = 0 at rest: i = V / R; it breaks away where K_t' V / R = tau_s' + tau_rr / eta_f
  Scenario s = coulomb_straight(0.0, 3.0);
  s.robot.motor.static_friction = 0.02;
  s.robot.gear_efficiency = 0.8;
  const DriveModel c = make_drive_model(s.robot);
  const double V_break = c.R * (c.tau_s + c.tau_rr / c.eta_f) / c.Kt;
  for (const double f : {1.0 - 1e-9, 1.0 + 1e-6}) {
    s.input_right = ConstantSignal{V_break * f};
    s.input_left = ConstantSignal{V_break * f};
    const auto r = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
    ASSERT_TRUE(r && r->ok());
    if (f < 1.0) {
      EXPECT_EQ(r->final.wheel_speed_right_radps, 0.0);
      EXPECT_EQ(r->final.x_m, 0.0);
      EXPECT_EQ(r->energy.kinetic_final_J, 0.0);
      EXPECT_EQ(r->solver.stats.events, 0u);
    } else {
      EXPECT_GT(r->final.wheel_speed_right_radps, 0.0);
      EXPECT_GT(r->final.x_m, 0.0);  // slipping from the start (select_mode's stick test fails)
    }
  }
}

TEST(ExactPowerTrainClosedForm, StoppingTimeAfterTheVoltageIsRemoved) {
  // 12 V until t1 (steady by then), 0 V after: J_s w_s' = -a w_s - 2 (tau_c' + tau_rr),
  // a = B_m' + K_t' K_e' / R, so w_s = (w0 + 2c/a) e^{-a t / J_s} - 2c/a stops at
  // t_s = (J_s / a) ln(1 + a w0 / (2c))
  const double t1 = 40.0;
  Scenario s = coulomb_straight(12.0, t1);
  s.input_right = StepSignal{-12.0, 12.0, t1};
  s.input_left = StepSignal{-12.0, 12.0, t1};
  const DriveModel c = make_drive_model(s.robot);
  const double a = c.Bm + c.Kt * c.Ke / c.R, cc = c.tau_c + c.tau_rr, J = c.mode_inertia[0];
  const double w0 = 2.0 * (c.Kt * 12.0 / c.R - cc) / a;  // w_s at the steady state
  const double ts = J / a * std::log1p(a * w0 / (2.0 * cc));
  auto run_until = [&](double t_end) {
    s.simulation.duration = t_end;
    const auto r = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
    EXPECT_TRUE(r && r->ok());
    return *r;
  };
  const SimulationResult half = run_until(t1 + 0.5 * ts);
  const double w_half = (w0 + 2.0 * cc / a) * std::exp(-a * 0.5 * ts / J) - 2.0 * cc / a;
  EXPECT_NEAR(half.final.wheel_speed_right_radps, 0.5 * w_half, 1e-12 * w0);
  const SimulationResult before = run_until(t1 + ts - 1e-9);
  EXPECT_GT(before.final.wheel_speed_right_radps, 0.0);
  EXPECT_LT(before.final.wheel_speed_right_radps, 1e-7);
  const SimulationResult after = run_until(t1 + ts + 1e-9);
  EXPECT_EQ(after.final.wheel_speed_right_radps, 0.0);  // stuck: exactly at rest
  EXPECT_EQ(after.final.wheel_speed_left_radps, 0.0);
  EXPECT_EQ(after.solver.stats.events, 1u);
}

TEST(ExactPowerTrainClosedForm, GearLossIsOneMinusEtaOfTheMotorsPowerBothWays) {
  // motoring on the rise, backdriven after the voltage drops: gear loss = (1 - g) int T_m w,
  // with the ODE path's integral of the same power (rtol 1e-12) as the check
  Scenario s = make_scenario(StepSignal{-12.0, 12.0, 3.0}, StepSignal{-12.0, 12.0, 3.0}, 4.0);
  s.robot.gear_efficiency = 0.9;
  s.robot.gear_backdrive_efficiency = 0.5;
  const auto r = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
  ASSERT_TRUE(r && r->ok());
  const SimulationResult o = ode(s);
  ASSERT_TRUE(o.ok());
  EXPECT_GT(r->energy.gear_loss_J, 0.0);
  EXPECT_NEAR(r->energy.gear_loss_J, o.energy.gear_loss_J, 1e-9 * o.energy.drawn_J);
  EXPECT_LE(std::abs(r->energy.balance_residual_J), 1e-12 * r->energy.drawn_J);
}

TEST(ExactPowerTrainDeclines, EachCaseItDoesNotCoverHasItsReason) {
  auto reason = [](const Scenario& s) { return std::string(exact_not_applicable_reason(s)); };
  Scenario s = power_train(0.0);
  ASSERT_EQ(reason(s), "");
  Scenario st = s;
  st.robot.motor.static_friction = 0.02;
  st.robot.motor.stribeck_speed = 1.0;
  EXPECT_NE(reason(st).find("Stribeck"), std::string::npos);
  Scenario cl = s;
  cl.robot.driver.current_limit = 2.0;
  cl.robot.motor.viscous_friction = 0.0;  // the held mode's closed form needs B_m' > 0
  EXPECT_NE(reason(cl).find("current limit"), std::string::npos);
  for (const Scenario& d : {st, cl}) {
    EXPECT_FALSE(simulate_exact(d).has_value());
    EXPECT_TRUE(simulate(d).ok());  // the ODE path runs it
  }
}

TEST(ExactPowerTrainDeclines, TwoGearDirectionsOnThePlanarBody) {
  // the right motor drives on, the left one's voltage drops at 2 s: its wheel backdrives its gear
  // while the right one's motor drives, and the planar body couples the two gear factors; the
  // run is declined as it happens, with or without a sink, and the ODE path gives the result
  Scenario s = power_train(0.0);
  s.input_right = ConstantSignal{12.0};
  s.input_left = StepSignal{-12.0, 12.0, 2.0};
  s.simulation.duration = 4.0;
  EXPECT_TRUE(exact_applicable(s));  // no static reason ...
  SolverDecline why;
  EXPECT_FALSE(simulate_exact(s, make_drive_model(s.robot), nullptr,
                              RunOptions{.output_clock = false}, &why).has_value());
  EXPECT_NE(why.reason().find("the two gears in different directions of power flow"),
            std::string::npos)
      << why.reason();
  CollectSink sink;
  EXPECT_FALSE(simulate_exact(s, &sink).has_value());  // ... and no row reached the sink
  EXPECT_TRUE(sink.rows.empty());
  const SimulationResult r = simulate(s, nullptr);
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r.solver.exact);
  // per wheel the same inputs decouple: solved in closed form
  s.robot.dynamics = DynamicsModel::per_wheel;
  EXPECT_TRUE(simulate_exact(s, nullptr, RunOptions{.output_clock = false}).has_value());
}

TEST(ExactPowerTrainDeclines, ASlopeWithATurningMotion) {
  // gravity then changes with the heading: declined as it happens (no static reason)
  Scenario s = power_train(0.0);
  s.robot.terrain.slope = 0.05;
  s.input_left = trapezoid(6.0, 3.0, 4.0, 3.0);
  EXPECT_TRUE(exact_applicable(s));
  EXPECT_FALSE(simulate_exact(s).has_value());
  s.input_left = s.input_right;  // straight: solved
  EXPECT_TRUE(simulate_exact(s).has_value());
}


/// A random table of `n` points of +-amp volts over [0, duration).
TableSignal random_table(std::mt19937& rng, int n, double amp, double duration) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TableSignal t;
  for (int k = 0; k < n; ++k) t.points.push_back({duration * k / n, amp * u(rng)});
  return t;
}

TEST(ExactPowerTrainSeeded, RandomInputsAndPowerTrainsAgreeOrDecline) {
  // random tables (sign changes, stops, reversals, sticking, gear switches), random power-train
  // constants; planar with the same input on both motors (always decoupled) or per wheel with two
  // inputs; the exact path either declines or agrees with the ODE path to 1e-8 of the energy
  // drawn on every energy field
  const int count = std::getenv("DDMR_EXACT_SEEDS") != nullptr ? std::atoi(std::getenv("DDMR_EXACT_SEEDS")) : 24;
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int ran = 0, ode_failures = 0;
  for (int k = 0; k < count; ++k) {
    const bool per_wheel = k % 2 == 1;
    const double L = (k / 2) % 3 == 0 ? 0.0 : (k / 2) % 3 == 1 ? kPaperL : 5e-3;
    const double duration = 4.0 + 4.0 * u(rng);
    const TableSignal right = random_table(rng, 3 + static_cast<int>(6 * u(rng)), 14.0, duration);
    const TableSignal left =
        per_wheel ? random_table(rng, 3 + static_cast<int>(6 * u(rng)), 14.0, duration) : right;
    Scenario s = make_scenario(right, left, duration);
    s.robot.motor.inductance = L;
    if (per_wheel) s.robot.dynamics = DynamicsModel::per_wheel;
    s.robot.motor.coulomb_friction = u(rng) < 0.8 ? 0.03 * u(rng) : 0.0;
    s.robot.motor.static_friction = s.robot.motor.coulomb_friction * (1.0 + u(rng));
    s.robot.gear_efficiency = u(rng) < 0.8 ? 0.5 + 0.5 * u(rng) : 1.0;
    s.robot.gear_backdrive_efficiency = u(rng) < 0.5 ? 0.4 + 0.6 * u(rng) : s.robot.gear_efficiency;
    s.robot.rolling_resistance = u(rng) < 0.7 ? 0.05 * u(rng) : 0.0;
    s.robot.driver.resistance = 0.2 * u(rng);
    s.robot.electronics_power = 10.0 * u(rng);
    s.robot.driver.regeneration = u(rng) < 0.7;
    if (u(rng) < 0.3) s.robot.terrain.slope = 0.1 * (u(rng) - 0.5);
    if (u(rng) < 0.3) s.robot.driver.current_limit = 0.5 + 3.0 * u(rng);
    const std::string what = "seed case " + std::to_string(k);
    if (std::getenv("DDMR_EXACT_CASE") != nullptr && std::atoi(std::getenv("DDMR_EXACT_CASE")) != k) continue;
    if (std::getenv("DDMR_EXACT_CASE") != nullptr) {
      std::printf("%s: L %.3g per_wheel %d tau_c %.4g tau_s %.4g eta %.3g/%.3g C_rr %.3g slope %.3g "
                  "regen %d I %.3g Rd %.3g Pe %.3g T %.3f; right:",
                  what.c_str(), L, per_wheel, s.robot.motor.coulomb_friction,
                  *s.robot.motor.static_friction, s.robot.gear_efficiency,
                  *s.robot.gear_backdrive_efficiency, s.robot.rolling_resistance,
                  s.robot.terrain.slope, static_cast<int>(s.robot.driver.regeneration),
                  s.robot.driver.current_limit, s.robot.driver.resistance,
                  s.robot.electronics_power, duration);
      for (const TablePoint& p : right.points) std::printf(" (%.17g, %.17g)", p.time, p.value);
      std::printf("\n");
      Scenario d = s;
      for (auto m : {IntegratorMethod::dopri5, IntegratorMethod::rosenbrock4}) {
        d.simulation.method = m;
        d.simulation.rtol = 1e-12;
        d.simulation.atol = 1e-12;
        for (double rt : {1e-12, 1e-13, 1e-14}) {
          d.simulation.rtol = rt;
          d.simulation.atol = rt;
          const SimulationResult q = simulate(d, nullptr, RunOptions{.output_clock = false});
          std::printf("  ode %d rtol %g: ok %d net %.12g drawn_right %.12g events %llu\n",
                      static_cast<int>(m), rt, q.ok(), q.energy.net_J, q.energy.drawn_right_J,
                      static_cast<unsigned long long>(q.solver.stats.events));
        }
      }
      const auto e = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
      if (e) {
        std::printf("  exact: net %.12g drawn_right %.12g events %llu\n", e->energy.net_J,
                    e->energy.drawn_right_J,
                    static_cast<unsigned long long>(e->solver.stats.events));
      }
    }
    const auto ex = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
    if (!ex) continue;
    ++ran;
    ASSERT_TRUE(ex->ok()) << what << ": " << ex->failure_cause;
    // the reference: ode() (dopri5, rosenbrock4 when L > 0); where it disagrees, the other
    // method at the same tolerance as well, and the closest is compared: dopri5's max(P, 0) at a
    // sign change can be off by 1e-8 at rtol 1e-12 on a table with many corners (it converges on
    // the exact value at 1e-13), and rosenbrock4's event handling can break the symmetry of a
    // mirrored run with the current limit (an ODE-path issue, docs/exact.md)
    SimulationResult o = ode(s);
    auto worst_of = [&](const SimulationResult& q) {
      double w = 0.0;
      for (const SourceField& f : kSourceFields) w = std::max(w, std::abs(ex->energy.*f.field - q.energy.*f.field));
      for (const PowerTerm& t : kPowerTerms) w = std::max(w, std::abs(ex->energy.*t.field - q.energy.*t.field));
      return w / std::max(q.energy.drawn_J, 1.0);
    };
    if (o.ok() && worst_of(o) > 1e-8) {
      Scenario d = s;
      d.simulation.method = L > 0.0 ? IntegratorMethod::dopri5 : IntegratorMethod::rosenbrock4;
      d.simulation.rtol = 1e-12;
      d.simulation.atol = 1e-12;
      SimulationResult o2 = simulate(d, nullptr, RunOptions{.output_clock = false});
      if (o2.ok() && worst_of(o2) < worst_of(o)) o = std::move(o2);
    }
    if (!o.ok()) {
      // an ODE-path failure leaves no reference to compare with; it is a defect of its own
      ADD_FAILURE() << what << ": the ODE path failed: " << o.failure_cause;
      ++ode_failures;
      continue;
    }
    const double tol = 1e-8 * std::max(o.energy.drawn_J, 1.0);
    for (const SourceField& f : kSourceFields) {
      EXPECT_NEAR(ex->energy.*f.field, o.energy.*f.field, tol) << what << " " << f.key;
    }
    for (const PowerTerm& t : kPowerTerms) {
      EXPECT_NEAR(ex->energy.*t.field, o.energy.*t.field, tol) << what << " " << t.key;
    }
    EXPECT_LE(std::abs(ex->energy.balance_residual_J), 1e-9 * std::max(o.energy.drawn_J, 1.0))
        << what;
    // two events at one time may be taken together or one after the other (the current limit
    // and a gear switch): the counts may differ by that
    EXPECT_LE(std::abs(static_cast<double>(ex->solver.stats.events) -
                       static_cast<double>(o.solver.stats.events)),
              2.0)
        << what;
    EXPECT_NEAR(ex->final.x_m, o.final.x_m, 1e-8) << what;
    EXPECT_NEAR(ex->final.heading_rad, o.final.heading_rad, 1e-8) << what;
  }
  EXPECT_GE(ran, count / 2) << "most random cases must take the exact path";
  std::printf("[seeded] %d of %d ran exact, %d ODE failures\n", ran, count, ode_failures);
  EXPECT_EQ(ode_failures, 0);
}

TEST(ExactPowerTrainRows, RowsMatchTheOdeRows) {
  // with a sink: every row of a 10 ms clock agrees with the tight ODE run's rows
  for (double L : {0.0, kPaperL}) {
    Scenario s = power_train(L);
    s.robot.motor.static_friction = 0.02;
    s.simulation.duration = 12.0;
    s.simulation.output_interval = 0.01;
    CollectSink ex_rows, ode_rows;
    const auto r = simulate_exact(s, &ex_rows);
    ASSERT_TRUE(r && r->ok());
    Scenario so = s;
    so.simulation.method = L > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
    so.simulation.rtol = 1e-12;
    so.simulation.atol = 1e-12;
    ASSERT_TRUE(simulate(so, &ode_rows).ok());
    ASSERT_EQ(ex_rows.rows.size(), ode_rows.rows.size());
    double worst_w = 0.0, worst_i = 0.0, worst_x = 0.0;
    for (std::size_t k = 0; k < ex_rows.rows.size(); ++k) {
      const Sample &a = ex_rows.rows[k], &b = ode_rows.rows[k];
      ASSERT_EQ(a.time_s, b.time_s);
      worst_w = std::max(worst_w, std::abs(a.wheel_speed_right_radps - b.wheel_speed_right_radps));
      worst_i = std::max(worst_i, std::abs(a.current_right_A - b.current_right_A));
      worst_x = std::max(worst_x, std::abs(a.x_m - b.x_m));
    }
    EXPECT_LT(worst_w, 1e-8) << L;
    EXPECT_LT(worst_i, 1e-7) << L;
    EXPECT_LT(worst_x, 1e-9) << L;
  }
}

}  // namespace
}  // namespace ddmr
