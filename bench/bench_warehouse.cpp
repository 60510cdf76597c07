// The geared warehouse robot of issue 24 (bench_cases.hpp, warehouse_robot), CPU time per run on
// one thread, summary only, as the targets table asks (docs/performance.md): a 3 m / 5 s
// trapezoid under speed control (L = 0 and L = 0.4 mH), a 6-s voltage-driven run, each on the
// battery and on an ideal 24 V supply, and a batch of 1,000 speed-controlled runs on 2 threads.
// Each run's label says the path it took and, for the ODE, the keys that declined the closed form
// (solver.declined_by), so that a later change of path shows in the output.
#include <limits>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_cases.hpp"
#include "ddmr/inputs/profile.hpp"
#include "ddmr/sim/batch.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

ddmr::Scenario speed_controlled(double inductance_H, bool battery) {
  ddmr::Scenario s = ddmr::bench::warehouse_robot(inductance_H, battery);
  ddmr::TrapezoidRequest q;
  q.path = ddmr::PathKind::straight;
  q.target = 3.0;
  q.duration = 5.0;
  q.accel_fraction = 0.25;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  s.motion = ddmr::MotionSpec{ddmr::make_trapezoid_motion(q), q, {}};
  s.simulation.duration = 5.0;
  return s;
}

ddmr::Scenario voltage_driven(bool battery) {
  ddmr::Scenario s = ddmr::bench::warehouse_robot(0.0, battery);
  ddmr::TrapezoidSignal right;  // 18 V and 14 V trapezoids: a turning run with a braking ramp
  right.amplitude = 18.0;
  right.rising = 1.5;
  right.width = 3.0;
  right.falling = 1.5;
  right.period = 6.0;
  right.nperiod = 1;
  ddmr::TrapezoidSignal left = right;
  left.amplitude = 14.0;
  s.input_right = right;
  s.input_left = left;
  s.simulation.duration = 6.0;
  return s;
}

std::string path_label(const ddmr::SimulationResult& r) {
  if (r.solver.exact) return "exact";
  std::string keys;
  for (std::string_view k : r.solver.declined.keys()) keys += (keys.empty() ? "" : ",") + std::string(k);
  return "ode declined_by=" + keys;
}

void run_one(benchmark::State& state, const ddmr::Scenario& s) {
  ddmr::SimulationResult r;
  for (auto _ : state) {
    r = ddmr::simulate(s, nullptr, ddmr::RunOptions{.output_clock = false});
    benchmark::DoNotOptimize(r.energy.net_J);
  }
  if (!r.ok()) state.SkipWithError(r.failure_cause.c_str());
  state.SetLabel(path_label(r));
  state.counters["steps"] = static_cast<double>(r.solver.stats.steps);
}

void bm_speed_control(benchmark::State& state, double inductance_H, bool battery) {
  run_one(state, speed_controlled(inductance_H, battery));
}
void bm_voltage(benchmark::State& state, bool battery) { run_one(state, voltage_driven(battery)); }

/// 1,000 speed-controlled runs (payload 0 to 20 kg) through simulate_batch on 2 threads;
/// items_per_second is runs per second of wall time.
void bm_batch(benchmark::State& state, bool battery) {
  constexpr int kRuns = 1000;
  std::vector<ddmr::Scenario> scenarios(kRuns, speed_controlled(0.0, battery));
  for (int k = 0; k < kRuns; ++k)
    scenarios[static_cast<std::size_t>(k)].robot.payload_mass = 20.0 * k / (kRuns - 1);
  std::vector<ddmr::SimulationResult> results(kRuns);
  for (auto _ : state) {
    ddmr::simulate_batch(scenarios, results, 2);
    benchmark::DoNotOptimize(results.back().energy.net_J);
  }
  state.SetItemsProcessed(state.iterations() * kRuns);
  state.SetLabel(path_label(results.front()));
}

}  // namespace

BENCHMARK_CAPTURE(bm_speed_control, battery_L0, 0.0, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, battery_L0.4mH, 0.4e-3, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, ideal_L0, 0.0, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, ideal_L0.4mH, 0.4e-3, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_voltage, battery, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_voltage, ideal, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_batch, battery_2threads, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(bm_batch, ideal_2threads, false)->Unit(benchmark::kMillisecond)->UseRealTime();
