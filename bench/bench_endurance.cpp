// The endurance of a 10-s cycle over about 3 hours (docs/endurance.md, "Measured"): the CPU time
// of ddmr::run_endurance with stepping, and of simulating every cycle. Summary only (no files).
#include <benchmark/benchmark.h>
#include <cstdio>
#include "ddmr/model/params.hpp"
#include "ddmr/sim/endurance.hpp"

namespace {

/// examples/endurance_p3dx.toml built in code: a 2.5-s 12 V trapezoid, 7.5 s at rest, the P3-DX
/// pack of examples/battery_p3dx.toml at 0.39 Ah per battery, cutoff 11.9 V.
ddmr::Scenario endurance_case() {
  ddmr::Scenario s;
  s.robot = ddmr::find_preset("p3dx")->robot;
  ddmr::TrapezoidSignal t;
  t.amplitude = 12.0;
  t.rising = 0.5;
  t.width = 1.5;
  t.falling = 0.5;
  t.period = 10.0;
  t.nperiod = 1;
  s.input_right = t;
  s.input_left = t;
  s.simulation.duration = 10.0;
  ddmr::BatteryParams b;
  b.capacity_Ah = 0.39;
  b.ocv = {{0.0, 11.8}, {0.25, 12.0}, {0.5, 12.2}, {0.75, 12.4}, {1.0, 12.7}};
  b.resistance = 0.023;
  b.rc = {{0.015, 2000.0}};
  b.cutoff_voltage = 11.9;
  b.cells_parallel = 3;
  b.charge_efficiency = 0.9;
  b.max_charge_current = 2.1;
  s.battery = b;
  return s;
}

void bm_endurance(benchmark::State& state, bool stepping) {
  const ddmr::Scenario s = endurance_case();
  ddmr::EnduranceOptions opt;
  opt.stepping = stepping;
  opt.stop = nullptr;
  ddmr::EnduranceResult r;
  double cutoff_s = 0.0;
  for (auto _ : state) {
    r = ddmr::run_endurance(s, opt);
    cutoff_s = r.time_to_cutoff_s;
    benchmark::ClobberMemory();  // (DoNotOptimize on a double garbles it with this benchmark)
  }
  if (!r.ok()) state.SkipWithError(r.failure.c_str());
  state.counters["cycles"] = r.cycles;
  state.counters["simulated"] = static_cast<double>(r.simulated_cycles);
  state.counters["cycle_runs"] = static_cast<double>(r.cycle_runs);
  char label[64];
  std::snprintf(label, sizeof label, "%.6f h to the cutoff", cutoff_s / 3600.0);
  state.SetLabel(label);
}

BENCHMARK_CAPTURE(bm_endurance, three_hours_of_10s_cycles_stepped, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_endurance, three_hours_of_10s_cycles_every_cycle, false)
    ->Unit(benchmark::kMillisecond);

}  // namespace
