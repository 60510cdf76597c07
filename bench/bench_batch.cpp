// What one scenario costs inside a planner or a sweep, and what a sweep delivers per second.
//
// "scenario/*": ddmr::simulate, summary only (no output clock, no rows), on the paper trapezoid
// (P3-DX, planar, 10 s, rtol 1e-8), with the method `auto` picks and with each ODE method forced.
// "sweep/straight/threads:N": ddmr::run_sweep of a 100,000-run grid (payload x motor resistance) on
// the same case into a temporary folder: scenario set-up, simulation and the CSV, on N threads.
// "sweep/turning/threads:N": payload x right-motor amplitude, so the robot turns (the position then
// needs a quadrature). "sweep_reparse/...": every run re-resolved from the scenario text.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
#include "ddmr/sim/batch.hpp"
#include "ddmr/sweep/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using ddmr::IntegratorMethod;

void bm_scenario(benchmark::State& state, double inductance, IntegratorMethod method) {
  ddmr::Scenario s = ddmr::bench::trapezoid_scenario(inductance);
  s.simulation.method = method;
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok()) state.SkipWithError(r.failure_cause.c_str());
  state.counters["steps"] = static_cast<double>(r.solver.stats.steps);
  state.SetItemsProcessed(state.iterations());
}

/// A folder holding a sweep of `runs` (= 20 x runs/20) variations of the paper trapezoid: payload
/// times the motor resistance (straight runs) or the right motor's amplitude (turning runs).
fs::path sweep_folder(int runs, bool turning) {
  const fs::path dir = fs::temp_directory_path() / ("ddmr_bench_sweep_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.toml")
      << "[axes]\n\"payload.mass\" = { from = 0.0, to = 20.0, count = 20 }\n"
      << (turning ? "\"input.right.amplitude\" = { from = 6.0, to = 12.0, count = "
                  : "\"motor.resistance\" = { from = 0.6, to = 0.8, count = ")
      << runs / 20 << " }\n";
  return dir;
}

void bm_sweep(benchmark::State& state, bool turning, bool reparse) {
  const int runs = 100000;  // large enough that the per-sweep cost (files, fsync) is amortised
  const fs::path dir = sweep_folder(runs, turning);
  const ddmr::SweepSpec spec = ddmr::load_sweep(dir / "sweep.toml");
  ddmr::SweepOptions opt;
  opt.threads = static_cast<unsigned>(state.range(0));
  opt.force = true;
  opt.handle_signals = false;
  opt.reparse = reparse;
  for (auto _ : state) {
    const ddmr::SweepReport rep = ddmr::run_sweep(spec, dir / "out", opt);
    if (rep.failed != 0) state.SkipWithError("a run failed");
  }
  state.SetItemsProcessed(state.iterations() * runs);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

bool register_all() {
  using ddmr::bench::kPaperInductance_H;
  struct Case {
    const char* name;
    double L;
    IntegratorMethod m;
  };
  for (const Case& c : {Case{"scenario/trapezoid/L=0/auto", 0.0, IntegratorMethod::automatic},
                        Case{"scenario/trapezoid/L=0/dopri5", 0.0, IntegratorMethod::dopri5},
                        Case{"scenario/trapezoid/L=0.66mH/auto", kPaperInductance_H, IntegratorMethod::automatic},
                        Case{"scenario/trapezoid/L=0.66mH/dopri5", kPaperInductance_H, IntegratorMethod::dopri5},
                        Case{"scenario/trapezoid/L=0.66mH/rosenbrock4", kPaperInductance_H,
                             IntegratorMethod::rosenbrock4}}) {
    benchmark::RegisterBenchmark(c.name, bm_scenario, c.L, c.m)->Unit(benchmark::kMicrosecond);
  }
  for (bool turning : {false, true}) {
    for (bool reparse : {false, true}) {
      const std::string name = std::string(reparse ? "sweep_reparse/" : "sweep/") +
                               (turning ? "turning" : "straight") + "/threads";
      benchmark::RegisterBenchmark(name.c_str(), bm_sweep, turning, reparse)
          ->Arg(1)
          ->Arg(2)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  return true;
}

[[maybe_unused]] const bool registered = register_all();

}  // namespace
