// Path followers driving the full P3-DX model through the PI wheel-speed loops (control.hpp):
// the steady wheel speeds on a circle against the kinematics, the cross-track error on a
// figure-eight, the mirror symmetry, `ideal` against the [motion] trapezoid it replaces, the
// final pose against the plan's goal, the stiff (Rosenbrock) path and the refusal of a follower
// without a plan.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "ddmr/inputs/follower.hpp"
#include "ddmr/inputs/speed_plan.hpp"
#include "ddmr/sim/control.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;

constexpr double kPi = std::numbers::pi;

SegmentSpec line(double length) {
  SegmentSpec s;
  s.kind = SegmentKind::line;
  s.length = length;
  return s;
}

SegmentSpec arc(double radius, double angle) {
  SegmentSpec s;
  s.kind = SegmentKind::arc;
  s.radius = radius;
  s.angle = angle;
  return s;
}

SegmentSpec turn(double angle) {
  SegmentSpec s;
  s.kind = SegmentKind::turn;
  s.angle = angle;
  return s;
}

/// The P3-DX preset's default run (default_scenario), its wheel geometry.
Scenario p3dx_scenario() { return default_scenario(*find_preset("p3dx")); }

WheelGeometry wheels_of(const Scenario& s) {
  const DriveModel c = make_drive_model(s.robot);
  return WheelGeometry{c.r, c.b};
}

/// The time-optimal plan of the path at max_speed v, max_accel = max_decel = 0.5 m/s^2, with
/// pure pursuit's regulation caps when `regulated` (Nav2's defaults).
std::shared_ptr<const SpeedPlan> plan_of(const Path& path, double v, const Scenario& s,
                                         bool regulated) {
  SpeedLimits lim;
  lim.max_speed = v;
  lim.max_accel = lim.max_decel = 0.5;
  if (regulated) apply_pure_pursuit_regulation(PurePursuitParams{}, lim);
  return std::make_shared<const SpeedPlan>(plan_speed(path, lim, wheels_of(s)));
}

/// A follower run of the plan from the path's start, `settle` seconds past the plan's end,
/// rows every 10 ms.
Scenario follower_scenario(std::shared_ptr<const SpeedPlan> plan, FollowerType type,
                           double settle = 1.0) {
  Scenario s = p3dx_scenario();
  FollowerParams params;
  params.type = type;
  s.motion = MotionSpec{FollowerMotion{plan, params, wheels_of(s)}, std::nullopt, {}};
  const Pose2 start = plan->path().start();
  s.initial.x = start.x;
  s.initial.y = start.y;
  s.initial.heading = start.heading;
  s.simulation.duration = plan->duration() + settle;
  s.simulation.output_interval = 0.01;
  return s;
}

const FollowerMotion& follower_of(const Scenario& s) {
  return std::get<FollowerMotion>(s.motion->profile);
}

/// The RMS and the largest |cross-track error| over the rows up to t_end, m.
void cross_track(const Scenario& s, const std::vector<Sample>& rows, double t_end, double& rms,
                 double& max) {
  double sum = 0.0;
  std::size_t n = 0;
  max = 0.0;
  for (const Sample& r : rows) {
    if (r.time_s > t_end) break;
    const double e =
        follower_projection(follower_of(s), Pose2{r.x_m, r.y_m, r.heading_rad}, r.time_s)
            .cross_track;
    sum += e * e;
    max = std::max(max, std::abs(e));
    ++n;
  }
  rms = std::sqrt(sum / static_cast<double>(n));
}

TEST(FollowerRun, SteadyWheelSpeedsOnACircleAreTheKinematics) {
  // On a circle of radius rho at speed v, once the start's transient has died out, both laws
  // command (v, v / rho) and the PI loops (integral action) hold the wheels there:
  //   w_R,L = v (1 +- b / rho) / r.
  const double rho = 2.0, v = 0.4;
  for (FollowerType type : {FollowerType::pure_pursuit, FollowerType::ramsete}) {
    Scenario s = p3dx_scenario();
    const auto plan =
        plan_of(path_from_segments(Pose2{}, {arc(rho, 3.0 * kPi)}), v, s, false);
    s = follower_scenario(plan, type);
    CollectSink rows;
    const SimulationResult r = simulate(s, &rows);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const WheelGeometry g = wheels_of(s);
    const double wr = v * (1.0 + g.half_track / rho) / g.radius;
    const double wl = v * (1.0 - g.half_track / rho) / g.radius;
    // the cruise ends ~0.8 s (v / a) before the plan's end; look 10 s before that, 20 s after
    // the start (the lateral transient decays over a few lookahead times L / v = 1.5 s)
    const double t_check = plan->duration() - 10.0;
    ASSERT_GT(t_check, 20.0);
    const Sample* at = nullptr;
    for (const Sample& row : rows.rows) {
      if (row.time_s >= t_check) {
        at = &row;
        break;
      }
    }
    ASSERT_NE(at, nullptr);
    // the integrator's tolerance (rtol 1e-8) and what is left of the transient: 1e-6 relative
    EXPECT_NEAR(at->wheel_speed_right_radps, wr, 1e-6 * wr) << static_cast<int>(type);
    EXPECT_NEAR(at->wheel_speed_left_radps, wl, 1e-6 * wr) << static_cast<int>(type);
  }
}

TEST(FollowerRun, CrossTrackOnAFigureEightIsUnderOneCentimetre) {
  // Two tangent circles of radius 2 m (left, then right: 8 m x 4 m, 25.1 m) at 0.5 m/s on the
  // P3-DX, from rest to rest: the curvature flips from +1/2 to -1/2 at the tangent point, where
  // pure pursuit (Nav2's defaults, lookahead 0.6 m) cuts across; RAMSETE tracks the plan's pose.
  // Measured (sampled at 20 Hz, the default): pure pursuit 5.7 mm RMS, RAMSETE 0.25 mm; with the
  // continuous laws 6.3 mm (9.7 mm at R = 1.5 m, 17.7 mm at R = 1 m: its corner cutting grows as
  // L^2 / R) and 0.07 mm.
  const double R = 2.0;
  for (const double hz : {20.0, 0.0})
  for (FollowerType type : {FollowerType::pure_pursuit, FollowerType::ramsete}) {
    Scenario s = p3dx_scenario();
    const Path path = path_from_segments(Pose2{}, {arc(R, 2.0 * kPi), arc(R, -2.0 * kPi)});
    const auto plan = plan_of(path, 0.5, s, type == FollowerType::pure_pursuit);
    s = follower_scenario(plan, type);
    std::get<FollowerMotion>(s.motion->profile).params.controller_frequency = hz;
    CollectSink rows;
    const SimulationResult r = simulate(s, &rows);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    double rms = 0.0, max = 0.0;
    cross_track(s, rows.rows, plan->duration(), rms, max);
    RecordProperty(std::string(type == FollowerType::ramsete ? "ramsete" : "pure_pursuit") +
                       (hz > 0.0 ? "_sampled_rms_m" : "_continuous_rms_m"),
                   std::to_string(rms));
    std::printf(
        "figure-eight R %.2f, %g Hz: %s cross-track rms %.4g m, max %.4g m, final error %.3g m\n",
        R, hz, type == FollowerType::ramsete ? "ramsete" : "pure_pursuit", rms, max,
        r.tracking->final_position_error_m);
    // the sampled run is solved in closed form, the continuous one by the ODE
    EXPECT_EQ(r.solver.exact, hz > 0.0);
    EXPECT_LT(rms, 0.01);
    // the run's own report measures the same rows (over the settling second too)
    ASSERT_TRUE(r.tracking.has_value());
    EXPECT_GE(r.tracking->max_cross_track_m, max);
  }
}

TEST(FollowerRun, AMirroredPathGivesAMirroredTrajectoryAndTheSameEnergy) {
  // y -> -y about the start frame swaps the wheels; the model is left-right symmetric, so the
  // rows are mirrored and the energy is the same, to rounding and the step control (1e-9).
  const std::vector<SegmentSpec> segs{line(1.0), arc(1.2, kPi / 2), turn(-kPi / 3), line(1.0),
                                      arc(2.0, -kPi / 3)};
  for (FollowerType type :
       {FollowerType::pure_pursuit, FollowerType::ramsete, FollowerType::ideal}) {
    Scenario s = p3dx_scenario();
    const Path path = path_from_segments(Pose2{}, segs);
    const Scenario a = follower_scenario(plan_of(path, 0.5, s, true), type);
    const Scenario b = follower_scenario(plan_of(path.mirrored(), 0.5, s, true), type);
    CollectSink ra, rb;
    const SimulationResult ea = simulate(a, &ra), eb = simulate(b, &rb);
    ASSERT_TRUE(ea.ok() && eb.ok()) << ea.failure_cause << eb.failure_cause;
    ASSERT_EQ(ra.rows.size(), rb.rows.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < ra.rows.size(); ++i) {
      const Sample &p = ra.rows[i], &q = rb.rows[i];
      worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m + q.y_m),
                        std::abs(p.heading_rad + q.heading_rad),
                        std::abs(p.wheel_speed_right_radps - q.wheel_speed_left_radps) * 0.1});
    }
    EXPECT_LT(worst, 1e-9) << static_cast<int>(type);
    EXPECT_NEAR(ea.energy.net_J, eb.energy.net_J, 1e-9 * std::abs(ea.energy.net_J));
    EXPECT_NEAR(ea.energy.drawn_J, eb.energy.drawn_J, 1e-9 * ea.energy.drawn_J);
  }
}

TEST(FollowerRun, IdealOnAStraightLineIsTheMotionTrapezoid) {
  // The plan of a 3 m line at max_speed 0.5 m/s and max_accel = max_decel 0.5 m/s^2 (no
  // regulation) is the trapezoid [motion] makes from the same limits: the same wheel motion, so
  // the same run up to the integrator's tolerance (rtol 1e-8; 1e-6 of the energy).
  Scenario s = p3dx_scenario();
  const auto plan = plan_of(path_from_segments(Pose2{}, {line(3.0)}), 0.5, s, false);
  const Scenario ideal = follower_scenario(plan, FollowerType::ideal);
  TrapezoidRequest q;
  q.target = 3.0;
  q.duration = q.accel_fraction = std::numeric_limits<double>::quiet_NaN();
  q.max_speed = 0.5;
  q.max_accel = 0.5;
  Scenario trap = ideal;
  trap.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
  ASSERT_NEAR(motion_end_time(trap.motion->profile), plan->duration(), 1e-12);
  const SimulationResult a = simulate(ideal), b = simulate(trap);
  ASSERT_TRUE(a.ok() && b.ok()) << a.failure_cause << b.failure_cause;
  EXPECT_NEAR(a.energy.net_J, b.energy.net_J, 1e-6 * std::abs(b.energy.net_J));
  EXPECT_NEAR(a.energy.drawn_J, b.energy.drawn_J, 1e-6 * b.energy.drawn_J);
  EXPECT_NEAR(a.final.x_m, b.final.x_m, 1e-6);
  // the final error is the distance to the planned goal (3, 0)
  EXPECT_NEAR(a.tracking->final_position_error_m, std::hypot(a.final.x_m - 3.0, a.final.y_m),
              1e-12);
  EXPECT_NEAR(a.tracking->final_position_error_m, b.tracking->final_position_error_m, 1e-6);
}

TEST(FollowerRun, ReachesThePlannedGoal) {
  // a leg with a turn in place and the approach phase: each law ends within a few millimetres of
  // the plan's end pose (the error the report gives, against the plan's goal exactly)
  const std::vector<SegmentSpec> segs{line(2.0), turn(kPi / 2), line(1.0), arc(1.0, kPi / 2)};
  for (FollowerType type :
       {FollowerType::pure_pursuit, FollowerType::ramsete, FollowerType::ideal}) {
    Scenario s = p3dx_scenario();
    const auto plan = plan_of(path_from_segments(Pose2{}, segs), 0.5, s, true);
    s = follower_scenario(plan, type, 2.0);
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const Pose2 goal = plan->path().end();
    EXPECT_NEAR(r.tracking->final_position_error_m,
                std::hypot(r.final.x_m - goal.x, r.final.y_m - goal.y), 1e-12);
    // measured: pure pursuit 38 mm and 0.12 rad (it cuts the last arc toward the end's tangent;
    // Nav2's goal checker accepts 0.25 m and 0.25 rad), RAMSETE 0.14 mm, ideal (open loop in
    // the pose, only the speed loops' lag) 1.6 mm
    const double pos = type == FollowerType::pure_pursuit ? 0.05 : 0.005;
    const double yaw = type == FollowerType::pure_pursuit ? 0.25 : 0.005;
    EXPECT_LT(r.tracking->final_position_error_m, pos) << static_cast<int>(type);
    EXPECT_LT(std::abs(r.tracking->final_heading_error_rad), yaw) << static_cast<int>(type);
  }
}

TEST(FollowerRun, TheStiffPathAgreesWithTheExplicitOne) {
  // rosenbrock4 takes the controller's Jacobian by central differences, the follower's pose
  // feedback included; with the motor's inductance (the stiff case) it agrees with dopri5 to the
  // tolerances (rtol 1e-8; 1e-5 relative leaves room for the two methods' error control).
  Scenario s = p3dx_scenario();
  const auto plan =
      plan_of(path_from_segments(Pose2{}, {line(1.0), arc(1.0, kPi / 2)}), 0.5, s, true);
  for (FollowerType type : {FollowerType::pure_pursuit, FollowerType::ramsete}) {
    Scenario a = follower_scenario(plan, type);
    a.robot.motor.inductance = 0.66e-3;  // the motor's own, where `auto` may pick rosenbrock4
    a.simulation.method = IntegratorMethod::dopri5;
    Scenario b = a;
    b.simulation.method = IntegratorMethod::rosenbrock4;
    const SimulationResult ra = simulate(a), rb = simulate(b);
    ASSERT_TRUE(ra.ok() && rb.ok()) << ra.failure_cause << rb.failure_cause;
    EXPECT_NEAR(ra.energy.net_J, rb.energy.net_J, 1e-5 * std::abs(ra.energy.net_J));
    EXPECT_NEAR(ra.final.x_m, rb.final.x_m, 1e-5);
    EXPECT_NEAR(ra.final.y_m, rb.final.y_m, 1e-5);
  }
}

TEST(FollowerRun, AFollowerWithoutAPlanIsRefused) {
  Scenario s = p3dx_scenario();
  s.motion = MotionSpec{FollowerMotion{}, std::nullopt, {}};
  const SimulationResult r = simulate(s);
  EXPECT_EQ(r.status, IntegrationStatus::invalid_input);
  EXPECT_NE(r.failure_cause.find("follower: has no speed plan"), std::string::npos)
      << r.failure_cause;
  // and a gain out of its domain is named
  const auto plan = plan_of(path_from_segments(Pose2{}, {line(1.0)}), 0.5, s, false);
  s = follower_scenario(plan, FollowerType::ramsete);
  std::get<FollowerMotion>(s.motion->profile).params.ramsete.zeta = -0.7;
  const SimulationResult z = simulate(s);
  EXPECT_EQ(z.status, IntegrationStatus::invalid_input);
  EXPECT_NE(z.failure_cause.find("follower.zeta"), std::string::npos) << z.failure_cause;
  // a controller rate that would make a segment of every microsecond is refused, not run
  std::get<FollowerMotion>(s.motion->profile).params.ramsete.zeta = 0.7;
  std::get<FollowerMotion>(s.motion->profile).params.controller_frequency = 1e6;
  const SimulationResult hz = simulate(s);
  EXPECT_EQ(hz.status, IntegrationStatus::invalid_input);
  EXPECT_NE(hz.failure_cause.find("follower.controller_frequency"), std::string::npos)
      << hz.failure_cause;
}

}  // namespace
}  // namespace ddmr
