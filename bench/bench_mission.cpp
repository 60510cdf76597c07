// CPU time of a mission (docs/mission.md, "Speed"): 10 legs, about 60 s of driving, pure pursuit
// on the P3-DX, summary only (run_mission without a sink). Loading and planning are timed apart.
#include <benchmark/benchmark.h>

#include <string>

#include "ddmr/mission/mission.hpp"

namespace {

/// Ten legs round a 2 m x 1 m rectangle and back, corners rounded, pure pursuit.
std::string ten_legs() {
  std::string t = "[limits]\nmax_speed = 0.5\n[follower]\ntype = \"pure_pursuit\"\n";
  const char* legs[] = {"[[2.0, 0.0], [2.0, 1.0]]", "[[0.0, 1.0], [0.0, 0.0]]"};
  for (int i = 0; i < 10; ++i) t += std::string("[[leg]]\nwaypoints = ") + legs[i % 2] + "\n";
  return t;
}

void bm_mission_summary(benchmark::State& state) {
  const ddmr::MissionSpec m = ddmr::load_mission_text(ten_legs(), "bench.toml");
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
BENCHMARK(bm_mission_summary)->Unit(benchmark::kMillisecond);

void bm_mission_load(benchmark::State& state) {
  const std::string text = ten_legs();
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::load_mission_text(text, "bench.toml"));
}
BENCHMARK(bm_mission_load)->Unit(benchmark::kMicrosecond);

}  // namespace
