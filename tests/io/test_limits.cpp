// Numerical guards and extreme but valid inputs: each either runs correctly (checked against a
// closed form or the energy balance) or is refused up front with its exact message.
#include <gtest/gtest.h>

#include <csignal>
#include <cmath>
#include <optional>

#include "ddmr/base/error.hpp"
#include "ddmr/base/interrupt.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

std::string refusal(const std::vector<std::string>& sets) {
  try {
    (void)load_scenario(std::nullopt, std::nullopt, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

/// The straight run at L = 0 from rest under V on both motors (docs/models.md section 8, test 1):
/// w = w_ss (1 - e^{-t/tau}), E = 2 V / R (V t - K_e int w dt).
struct StraightClosedForm {
  StraightClosedForm(const RobotParams& p, double volts) : c(make_drive_model(p)), V(volts) {
    const double Jeq = c.Jd + c.m * c.r * c.r / 2.0;
    const double den = c.R * c.Bm + c.Kt * c.Ke;
    tau = Jeq * c.R / den;
    wss = c.Kt * V / den;
  }
  double w(double t) const { return wss * (1.0 - std::exp(-t / tau)); }
  double angle(double t) const { return wss * (t - tau * (1.0 - std::exp(-t / tau))); }
  double energy(double t) const { return 2.0 * V / c.R * (V * t - c.Ke * angle(t)); }
  DriveModel c;
  double V, tau = 0.0, wss = 0.0;
};

// ---- inductance

TEST(LimitsInductance, OneNanohenryRunsAndClosesItsBalance) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  const SimulationResult r0 = simulate(s);
  s.robot.motor.inductance = 1e-9;  // L/R = 1.4 ns, 7e7 times shorter than the mechanics
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_EQ(r.solver.method, IntegratorMethod::rosenbrock4);
  // rtol 1e-8 per step; a default run closes its balance to ~1e-10 of the energy drawn
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-8 * r.energy.drawn_J);
  // the inductance changes the energy by O(L/R / tau_mech) ~ 1e-8; integration adds ~1e-8
  EXPECT_NEAR(r.energy.net_J, r0.energy.net_J, 1e-6 * r0.energy.net_J);
}

TEST(LimitsInductance, BelowOneNanosecondIsRefusedWithAHint) {
  EXPECT_EQ(refusal({"motor.inductance=1e-12"}),
            "--set #1:1:18: motor.inductance: the electrical time constant L/R = 1.43e-12 s is "
            "below 1 ns; expected 0, or L >= 7e-10 H (L/R >= 1e-9 s), got 1e-12 [hint: "
            "inductance 1e-12 H makes the electrical time constant 1.43e-12 s; use 0 to neglect "
            "it]");
  // subnormal: R / L would overflow to inf
  EXPECT_NE(refusal({"motor.inductance=5e-324"}).find("--set #1:1:18: motor.inductance: the "
                                                      "electrical time constant"),
            std::string::npos);
}

TEST(LimitsInductance, ExplicitMethodOnAStiffMotorIsRefused) {
  EXPECT_EQ(refusal({"motor.inductance=1e-9", "simulation.method=dopri5"}),
            "--set #2:1:19: simulation.method: dopri5 would exceed the step budget: the "
            "electrical time constant L/R = 1.43e-09 s holds its step near 3.3 L/R; expected at "
            "most 1e8 steps, got about 2.1e+09 steps [hint: use \"rosenbrock4\" or \"auto\" for a "
            "stiff motor, or motor.inductance = 0 to neglect the inductance]");
  // the same motor with the stiff method, or for a run short enough, is accepted
  EXPECT_EQ(refusal({"motor.inductance=1e-9", "simulation.method=rosenbrock4"}), "(accepted)");
  EXPECT_EQ(refusal({"motor.inductance=1e-6", "simulation.method=dopri5"}), "(accepted)");
}

// ---- duration and output interval

TEST(LimitsDuration, HundredThousandSecondsAfterThePulseKeepsItsEnergy) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0);
  const SimulationResult r10 = simulate(s);
  s.simulation.duration = 1e5;
  s.simulation.output_interval = 10.0;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_EQ(rows.rows.size(), 10001u);
  EXPECT_EQ(r.final.time_s, 1e5);
  // After 10 s both voltages are exactly 0, so P = V i = 0 and the net energy stops changing;
  // the first 10 s take the same steps (the same corners, the same first step).
  EXPECT_DOUBLE_EQ(r.energy.net_J, r10.energy.net_J);
  // the kinetic energy left at 10 s is dissipated: tau ~ 0.1 s, so e^{-1e6} of it remains
  EXPECT_LT(r.energy.kinetic_final_J, 1e-20);
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-8 * r.energy.drawn_J);
  // At rest dopri5 is still held at its stability limit, about 3.3 tau_mech (the decay of the
  // wheel speed is the system's fastest mode): ~3e5 steps for 1e5 s. 1.2x leaves room for the
  // rejected-step pattern; far below the budget of 1e8.
  const StraightClosedForm cf(s.robot, 12.0);
  EXPECT_LT(static_cast<double>(r.solver.stats.steps), 1.2 * 1e5 / (3.3 * cf.tau));
}

TEST(LimitsDuration, HundredThousandSecondsAtConstantVoltageMatchesTheClosedForm) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1e5);
  s.simulation.output_interval = 100.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const StraightClosedForm cf(s.robot, 12.0);
  // 125 km: rtol 1e-8 per step over ~1e3 steps of a steady motion keeps 1e-7 of the distance
  EXPECT_NEAR(r.final.x_m, cf.c.r * cf.angle(1e5), 1e-7 * cf.c.r * cf.angle(1e5));
  EXPECT_NEAR(r.energy.net_J, cf.energy(1e5), 1e-7 * cf.energy(1e5));
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-6 * r.energy.drawn_J);
}

TEST(LimitsOutputInterval, OneMicrosecondOverAShortRunGivesEveryRow) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{6.0}, 0.05);
  const SimulationResult coarse = simulate(s);
  s.simulation.output_interval = 1e-6;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_EQ(rows.rows.size(), 50001u);
  for (std::size_t i = 0; i + 1 < rows.rows.size(); ++i) {
    ASSERT_EQ(rows.rows[i].time_s, static_cast<double>(i) * 1e-6) << i;
    ASSERT_TRUE(std::isfinite(rows.rows[i].energy_J)) << i;
  }
  EXPECT_EQ(rows.rows.back().time_s, 0.05);
  // rows are dense output: they do not change the steps, so the energies are the very same
  EXPECT_EQ(r.energy.net_J, coarse.energy.net_J);
  EXPECT_EQ(r.solver.stats.steps, coarse.solver.stats.steps);
}

// ---- mass and voltage

TEST(LimitsMass, TenTonnesMatchTheClosedForm) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 10.0);
  s.robot.chassis_mass = 1e4;
  s.robot.wheel_mass = 1e4;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const StraightClosedForm cf(s.robot, 12.0);
  ASSERT_GT(cf.tau, 100.0);  // the drive is slow: 10 s is the start of the rise
  // rtol 1e-8 per step on a smooth, stable solution: 1e-7 of the value
  EXPECT_NEAR(r.final.wheel_speed_right_radps, cf.w(10.0), 1e-7 * cf.w(10.0));
  EXPECT_NEAR(r.energy.net_J, cf.energy(10.0), 1e-7 * cf.energy(10.0));
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-8 * r.energy.drawn_J);
}

TEST(LimitsVoltage, OneKilovoltMatchesTheClosedForm) {
  Scenario s = make_scenario(ConstantSignal{1e3}, ConstantSignal{1e3}, 1.0);
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const StraightClosedForm cf(s.robot, 1e3);
  EXPECT_NEAR(r.final.wheel_speed_right_radps, cf.w(1.0), 1e-7 * cf.w(1.0));
  EXPECT_NEAR(r.energy.net_J, cf.energy(1.0), 1e-7 * cf.energy(1.0));
  EXPECT_NEAR(r.peak.current_A, 1e3 / s.robot.motor.resistance, 1e-9 * 1e3);  // at t = 0
  // with the paper's inductance too (the current now rises over L/R = 0.94 ms)
  s.robot.motor.inductance = 0.66e-3;
  const SimulationResult rl = simulate(s);
  ASSERT_TRUE(rl.ok()) << rl.failure_cause;
  EXPECT_LT(std::abs(rl.energy.balance_residual_J), 1e-8 * rl.energy.drawn_J);
  EXPECT_NEAR(rl.energy.net_J, r.energy.net_J, 1e-2 * r.energy.net_J);
}

// ---- guards

TEST(Guards, NonFiniteOutputStopsTheRunBeforeAnyRow) {
  // 1e300 V: i = V / R is finite, P = V i overflows at the very first row
  Scenario s = make_scenario(ConstantSignal{1e300}, ConstantSignal{0.0}, 1.0);
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  EXPECT_EQ(r.status, IntegrationStatus::non_finite_output);
  EXPECT_EQ(r.failure_time_s, 0.0);
  EXPECT_EQ(r.failure_cause, "an output value became non-finite at t = 0 s");
  EXPECT_NE(r.failure_hint.find("exceeds the range of a double"), std::string::npos);
  EXPECT_TRUE(rows.rows.empty());
}

TEST(Guards, AbsurdVoltageUnderflowsTheStepAndTheHintSaysWhy) {
  // 1e150 V: P = V i is still finite, but the energy overflows within any step that is tried
  Scenario s = make_scenario(ConstantSignal{1e150}, ConstantSignal{0.0}, 1.0);
  // the exact path of this linear case ends too (its position quadrature has a work budget), and
  // whatever it writes is finite
  CollectSink exact_rows;
  const SimulationResult e = simulate(s, &exact_rows);
  EXPECT_TRUE(e.ok() || e.status == IntegrationStatus::non_finite_output) << e.failure_cause;
  for (const Sample& row : exact_rows.rows) {
    ASSERT_TRUE(std::isfinite(row.energy_J) && std::isfinite(row.x_m) && std::isfinite(row.power_W));
  }
  // the stepper: its step underflows, and the hint says why
  s.simulation.method = IntegratorMethod::dopri5;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  EXPECT_EQ(r.status, IntegrationStatus::step_underflow);
  EXPECT_EQ(r.failure_cause, "step size underflow at t = 0 s");
  EXPECT_EQ(r.failure_hint,
            "the current reached 1.43e+150 A, so the state grows faster than any step can follow: "
            "typically an input voltage or a parameter far out of range");
  for (const Sample& row : rows.rows) ASSERT_TRUE(std::isfinite(row.power_W));
}

TEST(Guards, NoInertiaIsRefusedBeforeAnyRow) {
  // no inertia at all: w' = tau / 0; validate_scenario refuses it before the integrator runs
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1.0);
  s.robot.motor.rotor_inertia = 0.0;
  s.robot.wheel_mass = 0.0;
  s.robot.chassis_mass = 0.0;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  EXPECT_EQ(r.status, IntegrationStatus::invalid_input);
  EXPECT_EQ(r.failure_cause.rfind("robot: the drive has no inertia", 0), 0u) << r.failure_cause;
  EXPECT_TRUE(rows.rows.empty());
}

TEST(Guards, NonFiniteStateLaterInTheRunWritesOnlyFiniteRows) {
  // a viscous friction far out of range makes the state non-finite (docs/errors.md); the
  // zero-inertia drive this test used before is now refused up front (test above)
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1.0);
  s.robot.motor.viscous_friction = 1e300;
  s.simulation.method = IntegratorMethod::dopri5;  // the stepper's row guard
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.failure_cause.find(" at t = "), std::string::npos) << r.failure_cause;
  EXPECT_FALSE(r.failure_hint.empty());
  for (const Sample& row : rows.rows) {
    for (double v : {row.time_s, row.x_m, row.wheel_speed_right_radps, row.current_right_A,
                     row.power_W, row.energy_J}) {
      ASSERT_TRUE(std::isfinite(v));
    }
  }
}

TEST(Guards, EnergyBalanceOutOfItsBoundStopsTheRun) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0);
  // the guard watches the stepper (the exact path of this linear case closes to ~1e-15)
  s.simulation.method = IntegratorMethod::dopri5;
  // the default bound, max(1e-6, rtol) of the energy drawn + 100 atol, holds with room
  const BalanceBound b = balance_bound(s.simulation);
  EXPECT_EQ(b.relative, 1e-6);
  EXPECT_EQ(b.absolute_J, 100.0 * 1e-9);
  const SimulationResult ok = simulate(s);
  ASSERT_TRUE(ok.ok());
  EXPECT_LT(std::abs(ok.energy.balance_residual_J), 1e-2 * (1e-6 * ok.energy.drawn_J));
  // a bound far below the integration's accuracy must stop the run, with its time and values
  s.simulation.balance_relative = 1e-15;
  s.simulation.atol = 1e-15;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_EQ(r.status, IntegrationStatus::energy_balance_violated);
  EXPECT_GT(r.failure_time_s, 0.0);
  EXPECT_LT(r.failure_time_s, 10.0);
  EXPECT_NE(r.failure_cause.find("energy balance not closed at t = "), std::string::npos);
  EXPECT_NE(r.failure_cause.find(" J exceeds the bound "), std::string::npos) << r.failure_cause;
  EXPECT_NE(r.failure_hint.find("tighten simulation.rtol"), std::string::npos);
  ASSERT_FALSE(rows.rows.empty());
  EXPECT_LE(rows.rows.back().time_s, r.failure_time_s);
}

TEST(Guards, LooseToleranceStillClosesWithinItsBound) {
  // rtol 0.05 is allowed; the residual (~0.4 % of the energy drawn, measured) stays inside
  // max(1e-6, rtol) of it, so the run completes and reports its residual
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0);
  s.simulation.rtol = 0.05;
  s.simulation.atol = 0.05;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_LT(std::abs(r.energy.balance_residual_J), 0.05 * r.energy.drawn_J + 0.5);
}

/// Clears the interrupt record at the end of a test.
struct InterruptReset {
  ~InterruptReset() { request_interrupt(0); }
};

TEST(Guards, InterruptStopsTheRunAndWritesNothing) {
  InterruptReset reset;
  testing::ScratchDir dir;
  const Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid(), 10.0);
  ASSERT_TRUE(simulate_to_dir(s, dir.path()).ok());
  const std::string before = testing::read_file(dir / "timeseries.csv");
  request_interrupt(SIGINT);
  CollectSink rows;
  const SimulationResult r = simulate_to_dir(s, dir.path(), &rows);
  EXPECT_EQ(r.status, IntegrationStatus::interrupted);
  EXPECT_EQ(r.failure_time_s, 0.0);
  EXPECT_TRUE(rows.rows.empty());
  EXPECT_EQ(testing::read_file(dir / "timeseries.csv"), before);
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_NE(e.path().filename().string().front(), '.') << "temporary left: " << e.path();
  }
}

TEST(Guards, InterruptScopeRecordsTheSignalAndRestoresTheHandler) {
  InterruptReset reset;
  request_interrupt(0);
  {
    const InterruptScope scope;
    std::raise(SIGTERM);  // recorded, not fatal
    EXPECT_EQ(interrupt_signal(), SIGTERM);
    std::raise(SIGINT);  // the first signal names the cause
    EXPECT_EQ(interrupt_signal(), SIGTERM);
  }
  EXPECT_STREQ(signal_name(SIGINT), "SIGINT");
  EXPECT_STREQ(signal_name(SIGTERM), "SIGTERM");
  struct sigaction now {};
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

}  // namespace
}  // namespace ddmr
