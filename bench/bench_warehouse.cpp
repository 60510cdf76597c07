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
#include "ddmr/mission/mission.hpp"
#include "ddmr/sim/batch.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

ddmr::Scenario speed_controlled(double inductance_H, bool battery) {
  return ddmr::bench::warehouse_move(inductance_H, battery);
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

/// The warehouse robot's two-leg pure-pursuit mission of issue 24 (about 50 s): out 6 m and 3 m
/// across (a rounded corner), a 10 s dwell, back with a 20 kg box picked up at the leg's start,
/// a 5 s dwell. The robot's values are those of warehouse_robot (bench_cases.hpp), as inline
/// robot keys; the battery's too. Summary only; the label counts the legs solved in closed form.
std::string warehouse_mission(bool battery) {
  std::string t =
      "[motor]\nresistance = 0.6\ntorque_constant = 0.0302\nback_emf_constant = 0.0302\n"
      "rotor_inertia = 1.2e-5\nviscous_friction = 2e-6\ncoulomb_friction = 0.004\n"
      "static_friction = 0.005\n[gear]\nratio = 24.0\nefficiency = 0.82\n"
      "backdrive_efficiency = 0.7\n[wheel]\nradius = 0.075\nmass = 1.0\n"
      "rolling_resistance = 0.012\n[geometry]\nwheel_separation = 0.42\n[chassis]\nmass = 38.0\n"
      "[driver]\nresistance = 0.05\ncurrent_limit = 12.0\n[electronics]\npower = 5.0\n"
      "[supply]\nvoltage = 24.0\n"
      "[limits]\nmax_speed = 0.8\nmax_accel = 0.5\nmax_decel = 0.5\ncorner_radius = 0.5\n"
      "[follower]\ntype = \"pure_pursuit\"\n"
      "[[leg]]\nwaypoints = [[6.0, 0.0], [6.0, 3.0]]\ndwell = 10.0\n"
      "[[leg]]\npayload_mass = 20.0\nwaypoints = [[0.0, 3.0], [0.0, 0.0]]\ndwell = 5.0\n";
  if (battery) {
    t += "[battery]\ncapacity = 3.0\ninitial_soc = 0.9\nocv = [{ soc = 0.0, voltage = 3.0 }, "
         "{ soc = 1.0, voltage = 4.15 }]\nresistance = 0.03\n"
         "rc = [{ resistance = 0.015, capacitance = 2000.0 }]\ncutoff_voltage = 3.0\n"
         "cells_series = 7\ncells_parallel = 2\n";
  }
  return t;
}

void bm_mission(benchmark::State& state, bool battery) {
  const ddmr::MissionSpec m = ddmr::load_mission_text(warehouse_mission(battery), "bench.toml");
  ddmr::MissionResult r;
  for (auto _ : state) {
    r = ddmr::run_mission(m);
    benchmark::DoNotOptimize(r.legs.data());
  }
  if (!r.ok()) state.SkipWithError(r.failure.c_str());
  int exact = 0;
  std::string declined;
  for (const ddmr::LegResult& l : r.legs) {
    if (l.exact) {
      ++exact;
    } else {
      for (const std::string& k : l.declined_by) declined += (declined.empty() ? "" : ",") + k;
    }
  }
  state.SetLabel(std::to_string(exact) + "/" + std::to_string(r.legs.size()) + " legs exact" +
                 (declined.empty() ? "" : " declined_by=" + declined));
  state.counters["mission_s"] = r.duration_s();
}

}  // namespace

BENCHMARK_CAPTURE(bm_mission, battery, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_mission, ideal, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_speed_control, battery_L0, 0.0, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, battery_L0.4mH, 0.4e-3, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, ideal_L0, 0.0, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_speed_control, ideal_L0.4mH, 0.4e-3, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_voltage, battery, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_voltage, ideal, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_batch, battery_2threads, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(bm_batch, ideal_2threads, false)->Unit(benchmark::kMillisecond)->UseRealTime();
