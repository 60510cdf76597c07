// CPU time of the speed planner (ddmr::plan_speed) and of SpeedPlan::at on a waypoint path of 100
// rounded corners (201 segments in one run), as fast as allowed, with a given duration (the
// bisection on the common speed scale) and with a jerk limit.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "ddmr/inputs/speed_plan.hpp"

namespace {

ddmr::Path zigzag() {
  std::vector<std::array<double, 2>> pts;
  for (int i = 1; i <= 101; ++i) pts.push_back({1.0 * i, (i % 2) ? 0.6 : -0.6});
  return ddmr::path_from_waypoints(ddmr::Pose2{0.0, 0.0, std::atan2(0.6, 1.0)}, pts, 0.3);
}

ddmr::SpeedLimits limits() {
  ddmr::SpeedLimits L;
  L.max_speed = 0.8;
  L.max_accel = 0.5;
  L.max_decel = 0.7;
  L.max_yaw_rate = 1.5;
  L.max_lateral_accel = 0.6;
  L.max_wheel_speed = 10.0;
  return L;
}

void bm_plan_fastest(benchmark::State& state) {
  const ddmr::Path path = zigzag();
  const ddmr::SpeedLimits L = limits();
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::plan_speed(path, L, {}).duration());
  state.counters["segments"] = static_cast<double>(path.segments().size());
}
BENCHMARK(bm_plan_fastest)->Unit(benchmark::kMicrosecond);

void bm_plan_given_duration(benchmark::State& state) {
  const ddmr::Path path = zigzag();
  ddmr::SpeedLimits L = limits();
  L.duration = 1.5 * ddmr::plan_speed(path, L, {}).duration();
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::plan_speed(path, L, {}).duration());
}
BENCHMARK(bm_plan_given_duration)->Unit(benchmark::kMicrosecond);

void bm_plan_jerk(benchmark::State& state) {
  const ddmr::Path path = zigzag();
  ddmr::SpeedLimits L = limits();
  L.max_jerk = 2.0;
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::plan_speed(path, L, {}).duration());
}
BENCHMARK(bm_plan_jerk)->Unit(benchmark::kMicrosecond);

void bm_plan_at(benchmark::State& state) {
  const ddmr::SpeedPlan plan = ddmr::plan_speed(zigzag(), limits(), {});
  double t = 0.0;
  const double dt = plan.duration() / 997.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(plan.at(t).pose.x);
    t = t + dt > plan.duration() ? 0.0 : t + dt;
  }
}
BENCHMARK(bm_plan_at);

}  // namespace
