// CPU time of a mission (docs/mission.md, "Speed"): 10 legs, 58 s of driving, pure pursuit
// on the P3-DX, summary only (run_mission without a sink). Loading and planning are timed apart.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "ddmr/mission/mission.hpp"

namespace {

/// Ten legs, one side of a 1 m square each (a turn in place at each corner), pure pursuit with
/// Nav2's defaults but a 0.3 m approach (1 m would make each leg's end a 5-s creep): 58 s.
std::string ten_legs() {
  std::string t =
      "[limits]\nmax_speed = 0.5\n[follower]\ntype = \"pure_pursuit\"\n"
      "approach_velocity_scaling_dist = 0.3\n";
  const char* corners[] = {"[[1.0, 0.0]]", "[[1.0, 1.0]]", "[[0.0, 1.0]]", "[[0.0, 0.0]]"};
  for (int i = 0; i < 10; ++i) t += std::string("[[leg]]\nwaypoints = ") + corners[i % 4] + "\n";
  return t;
}

/// Arg: the follower (0 pure_pursuit, the case; 1 ramsete; 2 ideal, which `auto` solves
/// in closed form (docs/exact.md, "Speed control"); 3 ideal on dopri5, the same legs on the ODE).
void bm_mission_summary(benchmark::State& state) {
  const char* types[] = {"pure_pursuit", "ramsete", "ideal", "ideal"};
  std::vector<std::string> set{std::string("follower.type=") + types[state.range(0)]};
  if (state.range(0) == 3) set.push_back("simulation.method=dopri5");
  const ddmr::MissionSpec m = ddmr::load_mission_text(ten_legs(), "bench.toml", set);
  double duration = 0.0;
  for (auto _ : state) {
    const ddmr::MissionResult r = ddmr::run_mission(m);
    if (!r.ok()) state.SkipWithError(r.failure.c_str());
    duration = r.duration_s();
    benchmark::DoNotOptimize(r.legs.data());
  }
  state.counters["mission_s"] = duration;
  state.counters["legs"] = static_cast<double>(m.legs.size());
}
BENCHMARK(bm_mission_summary)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->ArgNames({"follower"})->Unit(benchmark::kMillisecond);

void bm_mission_load(benchmark::State& state) {
  const std::string text = ten_legs();
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::load_mission_text(text, "bench.toml"));
}
BENCHMARK(bm_mission_load)->Unit(benchmark::kMicrosecond);

}  // namespace
