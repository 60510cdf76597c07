// Cost of the path queries a follower makes every control step (docs/paths.md): project() in a
// window and circle_intersection() for pure pursuit's carrot, on a 20-corner waypoint path.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "ddmr/inputs/path.hpp"

namespace {

/// A zigzag of 20 rounded corners (sides 2 m, +-60 deg, corner radius 0.3 m): 41 segments.
ddmr::Path zigzag() {
  std::vector<std::array<double, 2>> pts;
  for (int i = 1; i <= 21; ++i) pts.push_back({2.0 * i, (i % 2) ? 1.2 : 0.0});
  return ddmr::path_from_waypoints({0, 0, 0}, pts, 0.3);
}

void BM_path_project_window(benchmark::State& state) {
  const ddmr::Path p = zigzag();
  double s = 0.0;
  for (auto _ : state) {
    // a robot 5 cm off the path, the window 1 m around its last s
    const ddmr::Pose2 q = p.pose_at(s);
    const ddmr::Pose2 r{q.x - 0.05 * std::sin(q.heading), q.y + 0.05 * std::cos(q.heading),
                        q.heading};
    benchmark::DoNotOptimize(p.project(r, s - 0.5, s + 0.5));
    s = s + 0.37 < p.length() ? s + 0.37 : 0.0;
  }
}
BENCHMARK(BM_path_project_window);

void BM_path_circle_intersection(benchmark::State& state) {
  const ddmr::Path p = zigzag();
  double s = 0.0;
  for (auto _ : state) {
    const ddmr::Pose2 q = p.pose_at(s);
    benchmark::DoNotOptimize(p.circle_intersection(q.x, q.y, 0.5, s));
    s = s + 0.37 < p.length() ? s + 0.37 : 0.0;
  }
}
BENCHMARK(BM_path_circle_intersection);

}  // namespace
