// CPU time of the minimum-energy move (ddmr/optimize/min_energy.hpp): the closed form alone, the
// closed-form path of optimize_move (limits checked, energies, the sampled profile), and the
// numerical path (Hermite collocation with Ipopt) on a 10-s move, net and drawn objectives.
#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/optimize/min_energy.hpp"
#include "ddmr/optimize/optimize_run.hpp"

namespace {

ddmr::DriveModel p3dx() { return ddmr::make_drive_model(ddmr::find_preset("p3dx")->robot); }

ddmr::Move move_of(int kind, double T) {
  switch (kind) {
    case 1: return {ddmr::PathKind::rotate, 3.0, 0.0, T};
    case 2: return {ddmr::PathKind::arc, 2.0, 0.8, T};
    default: return {ddmr::PathKind::straight, 2.0, 0.0, T};
  }
}

void bm_closed_form(benchmark::State& state) {
  const ddmr::DriveModel c = p3dx();
  const ddmr::Move mv = move_of(static_cast<int>(state.range(0)), 4.0);
  for (auto _ : state) {
    const ddmr::PathModel m = ddmr::make_path_model(c, mv);
    const ddmr::ClosedFormMove f = ddmr::closed_form_move(m, mv.duration);
    benchmark::DoNotOptimize(f.energy_J);
  }
}

void bm_optimize(benchmark::State& state, bool numerical, double eta, double T) {
  const ddmr::DriveModel c = p3dx();
  const ddmr::Move mv = move_of(static_cast<int>(state.range(0)), T);
  ddmr::MinEnergyOptions o;
  o.voltage_limit = 12.0;
  o.eta = eta;
  o.force_numerical = numerical;
  o.shortest = false;        // the closed form shows the move feasible by itself
  o.sample_profile = false;  // the 1 ms grid for profile.csv is the output's, not the optimum's
  ddmr::MinEnergyResult r;
  for (auto _ : state) {
    r = ddmr::optimize_move(c, mv, o);
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok) state.SkipWithError("no optimum");
  state.counters["intervals"] = r.intervals;
  state.counters["iterations"] = r.iterations;
}

/// The geared warehouse robot of issue 24 (bench_cases.hpp): 3 m in 5 s, the optimizer alone
/// (the smoothing's continuation over the gear kink); on its pack with objective source, or on
/// an ideal 24 V supply with objective net. `ddmr optimize` adds the full model's runs.
void bm_warehouse(benchmark::State& state, bool battery) {
  ddmr::Scenario s = ddmr::bench::warehouse_move(0.0, battery);
  s.optimize.objective = battery ? ddmr::OptimizeObjective::source : ddmr::OptimizeObjective::net;
  const ddmr::DriveModel c = ddmr::make_drive_model(s.robot);
  const ddmr::Move mv = ddmr::scenario_move(s, ddmr::SourcePos{});
  ddmr::MinEnergyOptions o = ddmr::min_energy_options(s);
  ddmr::MinEnergyResult r;
  for (auto _ : state) {
    r = ddmr::optimize_move(c, mv, o);
    benchmark::DoNotOptimize(r.objective_J);
  }
  if (!r.ok) state.SkipWithError("no optimum");
  state.counters["iterations"] = r.iterations;
}

}  // namespace

BENCHMARK_CAPTURE(bm_warehouse, battery_source, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_warehouse, ideal_net, false)->Unit(benchmark::kMillisecond);

// range: 0 straight, 1 rotation, 2 arc
BENCHMARK(bm_closed_form)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_optimize, closed_form_path, false, 1.0, 4.0)
    ->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_optimize, collocation_net_10s, true, 1.0, 10.0)
    ->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_optimize, collocation_drawn_10s, true, 0.0, 10.0)
    ->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);
