// Wall time of one ddmr::simulate run per scenario and integrator, with the solver's work as
// counters. "solver" runs sample only at the end (output_interval = duration), so they time the
// integration alone; "sampled_1ms" runs keep the default 1 ms output clock (dense output and one
// sample per ms, but no sink, so no rows are kept).
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

using ddmr::IntegratorMethod;

/// One benchmarked configuration.
struct BenchCase {
  std::string name;
  double inductance_H;
  IntegratorMethod method;
  bool solver_only;
};

/// Times simulate() on the paper trapezoid for one configuration and reports the solver's work.
void bm_simulate(benchmark::State& state, const BenchCase& c) {
  ddmr::Scenario s = ddmr::bench::trapezoid_scenario(c.inductance_H);
  s.simulation.method = c.method;
  s.simulation.rtol = 1e-8;
  if (c.solver_only) s.simulation.output_interval = s.simulation.duration;
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr);
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok()) state.SkipWithError(r.failure_cause.c_str());
  const auto& st = r.solver.stats;
  state.counters["steps"] = static_cast<double>(st.steps);
  state.counters["rejected"] = static_cast<double>(st.rejected_steps);
  state.counters["rhs_evaluations"] = static_cast<double>(st.rhs_evaluations);
  state.counters["jacobian_evaluations"] = static_cast<double>(st.jacobian_evaluations);
  state.counters["samples"] = static_cast<double>(r.solver.samples);
}

/// Every combination of inductance, method and sampling.
std::vector<BenchCase> bench_cases() {
  struct Inductance {
    const char* name;
    double value;
  };
  const Inductance inductances[] = {{"L=0", 0.0},
                                    {"L=0.66mH", ddmr::bench::kPaperInductance_H},
                                    {"L=1e-6H", ddmr::bench::kTinyInductance_H}};
  const IntegratorMethod methods[] = {IntegratorMethod::dopri5, IntegratorMethod::rosenbrock4};
  std::vector<BenchCase> out;
  for (bool solver_only : {true, false}) {
    for (const auto& l : inductances) {
      for (IntegratorMethod m : methods) {
        std::string name = std::string("trapezoid/") + l.name + "/" +
                           ddmr::bench::method_name(m) +
                           (solver_only ? "/solver" : "/sampled_1ms");
        out.push_back({std::move(name), l.value, m, solver_only});
      }
    }
  }
  return out;
}

/// Registers bm_simulate once per case (before benchmark_main runs them).
bool register_benchmarks() {
  for (const BenchCase& c : bench_cases()) {
    benchmark::RegisterBenchmark(c.name.c_str(), bm_simulate, c)->Unit(benchmark::kMicrosecond);
  }
  return true;
}

[[maybe_unused]] const bool registered = register_benchmarks();

}  // namespace
