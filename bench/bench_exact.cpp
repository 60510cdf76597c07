// Wall time of the closed-form path (ddmr::simulate_exact, summary only, no sink) on the paper
// trapezoid, beside the ODE path (ddmr::simulate with dopri5, the method `auto` picks for these
// cases) on the same scenario, so that one run of the benchmark gives the ratio.
// "exact_power_train/*": the same with the power train's piecewise-linear terms (Coulomb, gear,
// rolling, driver, electronics; bench_cases.hpp), beside the ODE path of the same scenario with
// the method the integrator path resolves to (what simulate ran before the exact path covered it),
// and a batch of such runs (simulate_batch, 2 threads) in runs per second.
// "exact_control/*": speed-controlled [motion] runs (P3-DX, L = 0), summary only: the closed loop
// in closed form (docs/exact.md, "Speed control") beside dopri5 at the scenario's default
// tolerances: the 3-s trapezoid of 1 m, and a 60-s sequence of 10 moves (straight, turn in place).
#include <limits>
#include <optional>
#include <vector>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
#include "ddmr/sim/batch.hpp"
#include "ddmr/inputs/profile.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

/// The paper trapezoid, P3-DX planar, 10 s; samples only at 0 and at the end (no rows kept).
ddmr::Scenario exact_bench_scenario(double inductance_H) {
  ddmr::Scenario s = ddmr::bench::trapezoid_scenario(inductance_H);
  s.simulation.output_interval = s.simulation.duration;
  return s;
}

void bm_exact(benchmark::State& state, double inductance_H) {
  const ddmr::Scenario s = exact_bench_scenario(inductance_H);
  std::optional<ddmr::SimulationResult> r;
  for (auto _ : state) {
    r = ddmr::simulate_exact(s, nullptr);
    benchmark::DoNotOptimize(r->energy.net_J);
  }
  if (!r) state.SkipWithError("not applicable");
  state.counters["intervals"] = static_cast<double>(r->solver.stats.steps);
}

void bm_ode(benchmark::State& state, double inductance_H) {
  ddmr::Scenario s = exact_bench_scenario(inductance_H);
  s.simulation.method = ddmr::IntegratorMethod::dopri5;
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr);
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  state.counters["steps"] = static_cast<double>(r.solver.stats.steps);
}

BENCHMARK_CAPTURE(bm_exact, exact/trapezoid/L=0, 0.0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_exact, exact/trapezoid/L=0.66mH, ddmr::bench::kPaperInductance_H)
    ->Unit(benchmark::kMicrosecond);
/// 12 V right, 0 V left, d = 0 (planar): the robot turns, so the position needs the quadrature.
void bm_exact_turning(benchmark::State& state, double inductance_H) {
  ddmr::Scenario s = exact_bench_scenario(inductance_H);
  s.input_right = ddmr::ConstantSignal{12.0};
  s.input_left = ddmr::ConstantSignal{0.0};
  std::optional<ddmr::SimulationResult> r;
  for (auto _ : state) {
    r = ddmr::simulate_exact(s, nullptr);
    benchmark::DoNotOptimize(r->final.x_m);
  }
  if (!r) state.SkipWithError("not applicable");
}

BENCHMARK_CAPTURE(bm_exact_turning, exact/turning_12V_0V/L=0, 0.0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_exact_turning, exact/turning_12V_0V/L=0.66mH, ddmr::bench::kPaperInductance_H)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode, exact_vs/ode_dopri5/trapezoid/L=0, 0.0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode, exact_vs/ode_dopri5/trapezoid/L=0.66mH, ddmr::bench::kPaperInductance_H)
    ->Unit(benchmark::kMicrosecond);

/// The power-train run, summary only, through the exact path.
void bm_exact_power_train(benchmark::State& state, double inductance_H) {
  ddmr::Scenario s = ddmr::bench::power_train_scenario(inductance_H);
  s.simulation.output_interval = s.simulation.duration;
  std::optional<ddmr::SimulationResult> r;
  for (auto _ : state) {
    r = ddmr::simulate_exact(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r->energy.net_J);
  }
  if (!r) {
    state.SkipWithError("not applicable");
    return;
  }
  state.counters["events"] = static_cast<double>(r->solver.stats.events);
}

/// The same scenario on the ODE path: `method` forced, or (automatic) the method `auto` resolves
/// to for the integrator.
void bm_ode_power_train(benchmark::State& state, double inductance_H,
                        ddmr::IntegratorMethod method) {
  ddmr::Scenario s = ddmr::bench::power_train_scenario(inductance_H);
  s.simulation.method =
      method != ddmr::IntegratorMethod::automatic
          ? method
          : ddmr::resolve_method(method, s.robot, s.simulation.duration);
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok()) state.SkipWithError(r.failure_cause.c_str());
  state.counters["steps"] = static_cast<double>(r.solver.stats.steps);
  state.counters["events"] = static_cast<double>(r.solver.stats.events);
}

/// A sweep of power-train runs (payload 0 to 20 kg, 1,000 runs) through simulate_batch on
/// state.range(0) threads; `ode` forces the integrator's method (as above). items_per_second is
/// runs per second (wall time).
void bm_batch_power_train(benchmark::State& state, double inductance_H, bool ode) {
  constexpr int kRuns = 1000;
  std::vector<ddmr::Scenario> scenarios(kRuns, ddmr::bench::power_train_scenario(inductance_H));
  for (int k = 0; k < kRuns; ++k) {
    ddmr::Scenario& s = scenarios[static_cast<std::size_t>(k)];
    s.robot.payload_mass = 20.0 * k / (kRuns - 1);
    if (ode) {
      s.simulation.method = ddmr::resolve_method(ddmr::IntegratorMethod::automatic, s.robot,
                                                 s.simulation.duration);
    }
  }
  std::vector<ddmr::SimulationResult> results(kRuns);
  const unsigned threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    ddmr::simulate_batch(scenarios, results, threads);
    benchmark::DoNotOptimize(results.back().energy.net_J);
  }
  for (const ddmr::SimulationResult& r : results) {
    if (!r.ok() || r.solver.exact == ode) {
      state.SkipWithError("a run failed or took the other path");
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * kRuns);
}

BENCHMARK_CAPTURE(bm_exact_power_train, exact_power_train/exact/L=0, 0.0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_exact_power_train, exact_power_train/exact/L=0.66mH,
                  ddmr::bench::kPaperInductance_H)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode_power_train, exact_power_train/ode_auto/L=0, 0.0,
                  ddmr::IntegratorMethod::automatic)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode_power_train, exact_power_train/ode_auto/L=0.66mH,
                  ddmr::bench::kPaperInductance_H, ddmr::IntegratorMethod::automatic)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode_power_train, exact_power_train/ode_rosenbrock4/L=0.66mH,
                  ddmr::bench::kPaperInductance_H, ddmr::IntegratorMethod::rosenbrock4)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_batch_power_train, exact_power_train/batch_exact/L=0, 0.0, false)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(bm_batch_power_train, exact_power_train/batch_exact/L=0.66mH,
                  ddmr::bench::kPaperInductance_H, false)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(bm_batch_power_train, exact_power_train/batch_ode/L=0, 0.0, true)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// A [motion] scenario on the P3-DX (L = 0, planar, d = 0): the 3-s trapezoid of 1 m with a third
/// of the time accelerating, or (legs > 1) a sequence of 6-s slots, each a 0.5-s rest then a
/// 5.5-s move, alternating 1 m straight and a quarter turn in place (10 legs: 60 s).
ddmr::Scenario control_bench_scenario(int legs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto move = [nan](ddmr::PathKind path, double target, double duration, double fraction,
                    double start) {
    ddmr::TrapezoidRequest q;
    q.path = path;
    q.target = target;
    q.duration = duration;
    q.accel_fraction = fraction;
    q.max_speed = nan;
    q.max_accel = nan;
    q.start_time = start;
    return q;
  };
  ddmr::Scenario s;
  s.robot = ddmr::find_preset("p3dx")->robot;
  if (legs <= 1) {
    s.motion = ddmr::MotionSpec{
        ddmr::make_trapezoid_motion(move(ddmr::PathKind::straight, 1.0, 3.0, 0.3333333333, 0.0)),
        std::nullopt,
        {}};
    s.simulation.duration = 3.0;
  } else {
    std::vector<ddmr::TrapezoidRequest> moves;
    for (int k = 0; k < legs; ++k) {
      moves.push_back(k % 2 == 0 ? move(ddmr::PathKind::straight, 1.0, 5.5, 0.3, 0.5)
                                 : move(ddmr::PathKind::rotate, 1.5707963, 5.5, 0.3, 0.5));
    }
    s.motion = ddmr::MotionSpec{ddmr::make_sequence_motion(moves), std::nullopt, {}};
    s.simulation.duration = 6.0 * legs;
  }
  s.simulation.output_interval = s.simulation.duration;
  return s;
}

void bm_exact_control(benchmark::State& state, int legs) {
  const ddmr::Scenario s = control_bench_scenario(legs);
  std::optional<ddmr::SimulationResult> r;
  for (auto _ : state) {
    r = ddmr::simulate_exact(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r->energy.net_J);
  }
  if (!r) {
    state.SkipWithError("not applicable");
    return;
  }
  state.counters["intervals"] = static_cast<double>(r->solver.stats.steps);
}

void bm_ode_control(benchmark::State& state, int legs) {
  ddmr::Scenario s = control_bench_scenario(legs);
  s.simulation.method = ddmr::IntegratorMethod::dopri5;
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok()) state.SkipWithError(r.failure_cause.c_str());
  state.counters["steps"] = static_cast<double>(r.solver.stats.steps);
  state.counters["rejected"] = static_cast<double>(r.solver.stats.rejected_steps);
}

BENCHMARK_CAPTURE(bm_exact_control, exact_control/exact/trapezoid_3s, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode_control, exact_control/ode_dopri5/trapezoid_3s, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_exact_control, exact_control/exact/sequence_10_moves_60s, 10)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_ode_control, exact_control/ode_dopri5/sequence_10_moves_60s, 10)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
