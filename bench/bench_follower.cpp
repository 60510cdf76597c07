// CPU time of the path followers (follower.hpp): one evaluation of each law on a figure-eight
// (what the ODE right-hand side pays per call), and a whole follower run of the full P3-DX model
// against the `ideal` follower on the same plan.
#include <benchmark/benchmark.h>

#include <memory>
#include <numbers>

#include "ddmr/inputs/follower.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

ddmr::SegmentSpec arc(double radius, double angle) {
  ddmr::SegmentSpec s;
  s.kind = ddmr::SegmentKind::arc;
  s.radius = radius;
  s.angle = angle;
  return s;
}

/// Two tangent circles of radius 2 m at 0.5 m/s (the figure-eight of the tests).
std::shared_ptr<const ddmr::SpeedPlan> figure_eight() {
  const ddmr::Path path =
      ddmr::path_from_segments(ddmr::Pose2{}, {arc(2.0, 2.0 * kPi), arc(2.0, -2.0 * kPi)});
  ddmr::SpeedLimits L;
  L.max_speed = 0.5;
  ddmr::apply_pure_pursuit_regulation(ddmr::PurePursuitParams{}, L);
  return std::make_shared<const ddmr::SpeedPlan>(ddmr::plan_speed(path, L, {0.095, 0.165}));
}

void bm_follower_law(benchmark::State& state) {
  ddmr::FollowerMotion f{figure_eight(), {}, {0.095, 0.165}};
  f.params.type = static_cast<ddmr::FollowerType>(state.range(0));
  const double T = f.plan->duration();
  double t = 0.0;
  for (auto _ : state) {
    // a pose 1 cm off the plan, a new time each call (the plan's phase search included)
    ddmr::Pose2 p = f.plan->at(t).pose;
    p.y += 0.01;
    benchmark::DoNotOptimize(ddmr::follower_wheel_motion(f, p, 0.5, t));
    t += 0.013;
    if (t > T) t = 0.0;
  }
}
BENCHMARK(bm_follower_law)->Arg(0)->Arg(1)->Arg(2)->ArgNames({"type"});

void bm_follower_run(benchmark::State& state) {
  ddmr::Scenario s = ddmr::default_scenario(*ddmr::find_preset("p3dx"));
  const auto plan = figure_eight();
  ddmr::FollowerParams params;
  params.type = static_cast<ddmr::FollowerType>(state.range(0));
  s.motion = ddmr::MotionSpec{ddmr::FollowerMotion{plan, params, {}}, std::nullopt, {}};
  s.simulation.duration = plan->duration();
  s.simulation.output_interval = 0.01;
  for (auto _ : state) benchmark::DoNotOptimize(ddmr::simulate(s).energy.net_J);
  state.counters["sim_s"] = s.simulation.duration;
}
BENCHMARK(bm_follower_run)->Arg(0)->Arg(1)->Arg(2)->ArgNames({"type"})->Unit(benchmark::kMillisecond);

}  // namespace
