// Wall time of the closed-form path (ddmr::simulate_exact, summary only, no sink) on the paper
// trapezoid, beside the ODE path (ddmr::simulate with dopri5, the method `auto` picks for these
// cases) on the same scenario, so that one run of the benchmark gives the ratio.
#include <optional>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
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

}  // namespace
