// Path followers (follower.hpp) against their closed forms: pure pursuit's curvature on circles and
// lines, the sign of its correction, its lookahead clamping and its rotate-to-heading switch;
// RAMSETE's law on a straight line and at zero error; `ideal` as the plan itself; the regulation
// caps it puts into a plan. Plans are built by hand (a constant speed on a segment), so that each
// expected value is known in closed form.
#include "ddmr/inputs/follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace ddmr {
namespace {

constexpr double kPi = std::numbers::pi;
// the P3-DX's wheel radius and half track (docs/models.md section 1)
const WheelGeometry kWheels{0.095, 0.165};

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

/// A plan that drives the lines and arcs of the path at the constant speed v from s = 0 (t = 0)
/// to its end, skipping its turns: the law sees the plan's state without any acceleration in it.
SpeedPlan cruise_plan(const Path& path, double v) {
  std::vector<PlanPhase> phases;
  double t = 0.0;
  for (std::size_t k = 0; k < path.segments().size(); ++k) {
    const PathSegment& g = path.segments()[k];
    if (g.kind == SegmentKind::turn) continue;
    PlanPhase q;
    q.t0 = t;
    q.t1 = t + g.length / v;
    q.p0 = g.s_start;
    q.v0 = v;
    q.segment = k;
    phases.push_back(q);
    t = q.t1;
  }
  return SpeedPlan(path, phases);
}

/// The robot exactly where the plan is at t.
Pose2 on_plan(const SpeedPlan& plan, double t) { return plan.at(t).pose; }

TEST(PurePursuit, CurvatureOnACircleIsOneOverRho) {
  // On the circle with a tangent heading, the carrot at chord distance L has y_c = L^2 / (2 rho),
  // so 2 y_c / L^2 = 1/rho whatever L: the circle-line intersection is exact, only rounding is
  // left (1e-12 relative).
  for (double rho : {0.5, 1.0, 2.0, 7.5}) {
    for (double sign : {1.0, -1.0}) {
      const Path path = path_from_segments(Pose2{0.3, -0.2, 0.4}, {arc(rho, sign * 1.5 * kPi)});
      const SpeedPlan plan = cruise_plan(path, 0.5);
      PurePursuitParams pp;
      pp.use_rotate_to_heading = false;
      for (double t : {0.1, 1.0, 2.0}) {
        const PurePursuitPoint q = pure_pursuit(plan, pp, on_plan(plan, t), 0.5, t);
        EXPECT_NEAR(q.curvature, sign / rho, 1e-12 / rho) << "rho " << rho << " t " << t;
        EXPECT_NEAR(q.lookahead, 0.6, 0.0);
        // the command: the plan's speed, omega = k v
        EXPECT_DOUBLE_EQ(q.command.v, 0.5);
        EXPECT_DOUBLE_EQ(q.command.omega, q.curvature * 0.5);
        // the carrot lies on the circle at distance L from the robot
        const Pose2 p = on_plan(plan, t);
        EXPECT_NEAR(std::hypot(q.carrot.x - p.x, q.carrot.y - p.y), 0.6, 1e-12);
      }
    }
  }
}

TEST(PurePursuit, CurvatureOnAStraightLineIsZero) {
  // On the line with its heading, the carrot is straight ahead: y_c = 0 up to rounding of the
  // rotation into the robot's frame (1e-15 m over a few metres).
  const Path path = path_from_segments(Pose2{1.0, 2.0, 0.7}, {line(5.0)});
  const SpeedPlan plan = cruise_plan(path, 0.4);
  for (double t : {0.5, 3.0, 10.0}) {
    const PurePursuitPoint q = pure_pursuit(plan, PurePursuitParams{}, on_plan(plan, t), 0.4, t);
    EXPECT_NEAR(q.curvature, 0.0, 1e-12);
    EXPECT_FALSE(q.rotating);
    // the plan's speed: the robot's projection is the plan's arc length up to rounding (1e-15 m),
    // which the progress term divides by progress_time_constant (0.5 s)
    EXPECT_NEAR(q.command.v, 0.4, 1e-13);
  }
}

TEST(PurePursuit, AnOffsetLeftOfALineSteersRightByTwoDOverLSquared) {
  // Robot d left of the line, parallel to it: the carrot is at (sqrt(L^2 - d^2), -d) in its frame,
  // so k = -2 d / L^2; mirrored for an offset to the right.
  const Path path = path_from_segments(Pose2{0.0, 0.0, 0.0}, {line(10.0)});
  const SpeedPlan plan = cruise_plan(path, 0.5);
  const PurePursuitParams pp;
  for (double d : {0.05, -0.05, 0.2, -0.3}) {
    const Pose2 p{2.0, d, 0.0};
    const PurePursuitPoint q = pure_pursuit(plan, pp, p, 0.5, 4.0);
    EXPECT_NEAR(q.curvature, -2.0 * d / (0.6 * 0.6), 1e-12) << d;
    EXPECT_NEAR(q.carrot.x, 2.0 + std::sqrt(0.36 - d * d), 1e-12);
    // the projection's cross-track error has the offset's sign (left > 0)
    FollowerMotion f{std::make_shared<const SpeedPlan>(plan), FollowerParams{}, kWheels};
    EXPECT_NEAR(follower_projection(f, p, 4.0).cross_track, d, 1e-12);
  }
}

TEST(PurePursuit, TheVelocityScaledLookaheadIsClamped) {
  // L = clamp(|v| lookahead_time, min, max) = clamp(1.5 |v|, 0.3, 0.9) when scaled; 0.6 else
  const Path path = path_from_segments(Pose2{}, {line(10.0)});
  const SpeedPlan plan = cruise_plan(path, 0.5);
  PurePursuitParams pp;
  pp.use_velocity_scaled_lookahead_dist = true;
  const struct {
    double v, lookahead;
  } cases[] = {{0.0, 0.3}, {0.1, 0.3}, {0.4, 0.6}, {-0.4, 0.6}, {0.5, 0.75}, {1.0, 0.9}};
  for (const auto& c : cases) {
    EXPECT_NEAR(pure_pursuit(plan, pp, Pose2{1.0, 0.0, 0.0}, c.v, 2.0).lookahead, c.lookahead,
                1e-15)
        << c.v;
  }
  pp.use_velocity_scaled_lookahead_dist = false;
  EXPECT_EQ(pure_pursuit(plan, pp, Pose2{1.0, 0.0, 0.0}, 1.0, 2.0).lookahead, 0.6);
}

TEST(PurePursuit, PastTheRunsEndTheCarrotGoesOnAlongItsTangent) {
  // 0.2 m before the end of a 3 m line: the end is inside the 0.6 m circle, so the carrot is on
  // the line's continuation, 0.6 m ahead
  const Path path = path_from_segments(Pose2{}, {line(3.0)});
  const SpeedPlan plan = cruise_plan(path, 0.5);
  const PurePursuitPoint q = pure_pursuit(plan, PurePursuitParams{}, Pose2{2.8, 0.0, 0.0}, 0.5, 5.6);
  EXPECT_NEAR(q.carrot_s, 3.4, 1e-12);
  EXPECT_NEAR(q.carrot.x, 3.4, 1e-12);
  // 0.1 m left of it: the carrot at (3 + l, 0) with (0.2 + l)^2 + 0.1^2 = 0.6^2
  const PurePursuitPoint off = pure_pursuit(plan, PurePursuitParams{}, Pose2{2.8, 0.1, 0.0}, 0.5, 5.6);
  const double l = std::sqrt(0.36 - 0.01) - 0.2;
  EXPECT_NEAR(off.carrot.x, 3.0 + l, 1e-12);
  EXPECT_NEAR(off.curvature, -2.0 * 0.1 / 0.36, 1e-12);
  // at the end of an arc: along the end's tangent, not around the circle
  const Path bend = path_from_segments(Pose2{}, {arc(1.0, kPi / 2)});
  const SpeedPlan bp = cruise_plan(bend, 0.5);
  const Pose2 end = bend.end();  // (1, 1) heading pi/2
  const PurePursuitPoint e = pure_pursuit(bp, PurePursuitParams{}, end, 0.5, 10.0);
  EXPECT_NEAR(e.carrot.x, 1.0, 1e-12);
  EXPECT_NEAR(e.carrot.y, 1.6, 1e-12);
  EXPECT_NEAR(e.curvature, 0.0, 1e-12);
  // and never past a turn in place: the run ends at the turn, the next run is not looked at
  const Path cornered = path_from_segments(Pose2{}, {line(3.0), turn(kPi / 2), line(3.0)});
  const SpeedPlan cp = cruise_plan(cornered, 0.5);
  const PurePursuitPoint r = pure_pursuit(cp, PurePursuitParams{}, Pose2{2.8, 0.0, 0.0}, 0.5, 5.6);
  EXPECT_NEAR(r.carrot.x, 3.4, 1e-12);
  EXPECT_NEAR(r.carrot.y, 0.0, 1e-12);
  EXPECT_NEAR(r.curvature, 0.0, 1e-12);
}

TEST(PurePursuit, ARobotAheadOfThePlanSlowsByItsLeadOverTheProgressTimeConstant) {
  // the plan at t = 2 s is at s = 1 m (0.5 m/s from s = 0): a robot on the line at x drives at
  // v_plan - max(0, x - 1) / T, not below 0 (T = progress_time_constant, 0.5 s by default)
  const Path path = path_from_segments(Pose2{}, {line(3.0)});
  const SpeedPlan plan = cruise_plan(path, 0.5);
  const PurePursuitParams pp;
  ASSERT_EQ(pp.progress_time_constant, 0.5);
  const auto v_at = [&](double x, double y) {
    return pure_pursuit(plan, pp, Pose2{x, y, 0.0}, 0.5, 2.0).command;
  };
  EXPECT_NEAR(v_at(1.1, 0.0).v, 0.5 - 0.1 / 0.5, 1e-12);
  EXPECT_EQ(v_at(1.4, 0.0).v, 0.0);  // 0.5 - 0.8 < 0: it waits for the plan
  EXPECT_EQ(v_at(0.9, 0.0).v, 0.5);  // behind: the plan's speed (its caps are never exceeded)
  EXPECT_EQ(v_at(1.0, 0.0).v, 0.5);
  // off the line, the yaw rate is the curvature times the reduced speed: k = -2 y / L^2
  const UnicycleCommand off = v_at(1.1, 0.1);
  EXPECT_NEAR(off.v, 0.3, 1e-12);
  EXPECT_NEAR(off.omega, -2.0 * 0.1 / 0.36 * 0.3, 1e-12);
  // a longer time constant slows it less
  PurePursuitParams slow = pp;
  slow.progress_time_constant = 2.0;
  EXPECT_NEAR(pure_pursuit(plan, slow, Pose2{1.1, 0.0, 0.0}, 0.5, 2.0).command.v, 0.45, 1e-12);
}

TEST(PurePursuit, RotatesInPlaceWhenTheCarrotIsFarOffTheHeading) {
  // On the line with the heading off by e: the carrot is at angle -e. Past
  // rotate_to_heading_min_angle (0.785) it turns in place at rotate_to_heading_angular_vel toward
  // it (v = 0); below, it drives at the plan's speed.
  const Path path = path_from_segments(Pose2{}, {line(10.0)});
  const SpeedPlan plan = cruise_plan(path, 0.5);
  PurePursuitParams pp;
  for (double e : {1.0, -1.0, 2.5}) {
    const PurePursuitPoint q = pure_pursuit(plan, pp, Pose2{2.0, 0.0, e}, 0.0, 4.0);
    EXPECT_TRUE(q.rotating) << e;
    EXPECT_EQ(q.command.v, 0.0);
    EXPECT_EQ(q.command.omega, -std::copysign(1.8, e));
  }
  const PurePursuitPoint below = pure_pursuit(plan, pp, Pose2{2.0, 0.0, 0.7}, 0.5, 4.0);
  EXPECT_FALSE(below.rotating);
  EXPECT_EQ(below.command.v, 0.5);
  // off: pursue whatever the angle
  pp.use_rotate_to_heading = false;
  EXPECT_FALSE(pure_pursuit(plan, pp, Pose2{2.0, 0.0, 1.0}, 0.0, 4.0).rotating);
  // at rest (before the plan starts) nothing moves
  pp.use_rotate_to_heading = true;
  const PurePursuitPoint rest = pure_pursuit(plan, pp, Pose2{0.0, 0.0, 1.0}, 0.0, -1.0);
  EXPECT_FALSE(rest.rotating);
  EXPECT_EQ(rest.command.v, 0.0);
  EXPECT_EQ(rest.command.omega, 0.0);
}

TEST(PurePursuit, FromRestTheRotateSwitchIsTheRightLimitOfThePlan) {
  // A leg that starts from rest with the carrot far off the heading: at t = 0 the plan's speed is
  // 0 but it moves right after, so the law at 0 must be the one at 0+ (else the right-hand side
  // jumps at the start and dopri5's steps from it underflow). Two starts: a constant
  // acceleration (v = 0, v' > 0) and a jerk phase (v = v' = 0, v'' > 0).
  const Path path = path_from_segments(Pose2{}, {line(10.0)});
  PurePursuitParams pp;
  for (const double jerk : {0.0, 1.0}) {
    PlanPhase q;
    q.t0 = 0.0;
    q.t1 = 1.0;
    q.a0 = jerk > 0.0 ? 0.0 : 0.5;
    q.jerk = jerk;
    q.segment = 0;
    const SpeedPlan plan(path, {q});
    const Pose2 off{0.0, 0.0, 1.0};  // the carrot at angle -1 rad, past 0.785
    const PurePursuitPoint at0 = pure_pursuit(plan, pp, off, 0.0, 0.0);
    const PurePursuitPoint after = pure_pursuit(plan, pp, off, 0.0, 1e-9);
    EXPECT_TRUE(after.rotating) << jerk;
    EXPECT_EQ(at0.rotating, after.rotating) << jerk;
    EXPECT_EQ(at0.command.omega, after.command.omega) << jerk;
    EXPECT_EQ(at0.command.v, 0.0) << jerk;
  }
}

TEST(PurePursuit, FollowsAPlannedTurnWithHeadingFeedbackAndRestsAfterThePlan) {
  // a turn in place of +pi/2 at 0.5 rad/s: omega = 0.5 + turn_heading_gain (phi_plan - phi)
  const Path path = path_from_segments(Pose2{}, {turn(kPi / 2)});
  PlanPhase q;
  q.t0 = 0.0;
  q.t1 = kPi;
  q.v0 = 0.5;
  q.segment = 0;
  const SpeedPlan plan(path, {q});
  const PurePursuitParams pp;
  const double t = 1.0;
  ASSERT_TRUE(plan.at(t).turning);
  const Pose2 p{0.0, 0.0, plan.at(t).pose.heading - 0.1};
  const PurePursuitPoint r = pure_pursuit(plan, pp, p, 0.0, t);
  EXPECT_EQ(r.command.v, 0.0);
  EXPECT_NEAR(r.command.omega, 0.5 + pp.turn_heading_gain * 0.1, 1e-12);
  // after the plan's end: at rest, whatever the pose
  const PurePursuitPoint end = pure_pursuit(plan, pp, Pose2{0.1, 0.1, 0.3}, 0.2, 10.0);
  EXPECT_EQ(end.command.v, 0.0);
  EXPECT_EQ(end.command.omega, 0.0);
}

TEST(Ramsete, ClosedFormsOnAStraightLine) {
  // desired: along +x at v_d, w_d = 0; k = 2 zeta sqrt(b) v_d
  const RamseteParams g;  // b = 2, zeta = 0.7
  PlanState d;
  d.pose = Pose2{3.0, 0.0, 0.0};
  d.speed = 0.5;
  const double k = 2.0 * 0.7 * std::sqrt(2.0) * 0.5;
  // at zero error: exactly the plan's command
  const UnicycleCommand zero = ramsete(d, g, d.pose);
  EXPECT_EQ(zero.v, 0.5);
  EXPECT_EQ(zero.omega, 0.0);
  // behind by e_x: v = v_d + k e_x, no turn
  const UnicycleCommand behind = ramsete(d, g, Pose2{2.9, 0.0, 0.0});
  EXPECT_NEAR(behind.v, 0.5 + k * 0.1, 1e-15);
  EXPECT_NEAR(behind.omega, 0.0, 1e-15);
  // right of the path by 0.1 (the plan is at e_y = +0.1 to the left): w = b v_d e_y (sinc 0 = 1)
  const UnicycleCommand right = ramsete(d, g, Pose2{3.0, -0.1, 0.0});
  EXPECT_NEAR(right.v, 0.5, 1e-15);
  EXPECT_NEAR(right.omega, 2.0 * 0.5 * 0.1, 1e-15);
  // a heading error e: v = v_d cos(e), w = k e + 0 (on the point: e_x = e_y = 0)
  const double e = 0.3;
  const UnicycleCommand turned = ramsete(d, g, Pose2{3.0, 0.0, -e});
  EXPECT_NEAR(turned.v, 0.5 * std::cos(e), 1e-15);
  EXPECT_NEAR(turned.omega, k * e, 1e-15);
  // both: the point (dx, dy) in a frame rotated by -e, with sinc(e) = sin(e) / e
  const Pose2 p{2.8, 0.1, -e};
  const double dx = 3.0 - 2.8, dy = -0.1;
  const double ex = std::cos(-e) * dx + std::sin(-e) * dy;
  const double ey = -std::sin(-e) * dx + std::cos(-e) * dy;
  const UnicycleCommand both = ramsete(d, g, p);
  EXPECT_NEAR(both.v, 0.5 * std::cos(e) + k * ex, 1e-15);
  EXPECT_NEAR(both.omega, k * e + 2.0 * 0.5 * std::sin(e) / e * ey, 1e-15);
}

TEST(Ramsete, AtRestItCommandsNothing) {
  // v_d = w_d = 0 makes k = 0: no correction, whatever the error
  PlanState d;
  d.pose = Pose2{1.0, 1.0, 0.5};
  const UnicycleCommand c = ramsete(d, RamseteParams{}, Pose2{0.5, 0.8, -0.2});
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
  // on a circle at zero error: the plan's (v_d, w_d)
  d.speed = 0.4;
  d.yaw_rate = 0.2;
  const UnicycleCommand on = ramsete(d, RamseteParams{}, d.pose);
  EXPECT_EQ(on.v, 0.4);
  EXPECT_EQ(on.omega, 0.2);
}

TEST(Ideal, IsThePlansWheelMotionWhateverThePose) {
  const Path path = path_from_segments(Pose2{}, {line(1.0), arc(1.0, kPi / 2), line(1.0)});
  // accelerate on the line at 0.5 m/s^2 with a jerk on the arc, to see every term
  PlanPhase a;
  a.t0 = 0.0;
  a.t1 = 2.0;
  a.a0 = 0.5;
  a.segment = 0;
  PlanPhase b;
  b.t0 = 2.0;
  b.t1 = 3.0;
  b.p0 = 1.0;
  b.v0 = 1.0;
  b.jerk = -0.2;
  b.segment = 1;
  const SpeedPlan plan(path, {a, b});
  FollowerParams params;
  params.type = FollowerType::ideal;
  const FollowerMotion f{std::make_shared<const SpeedPlan>(plan), params, kWheels};
  for (double t : {-1.0, 0.5, 1.9, 2.5, 2.99, 4.0}) {
    const PlanState st = plan.at(t);
    double wr = 0, wl = 0, ar = 0, al = 0;
    planned_wheel_speeds(st, kWheels, wr, wl, ar, al);
    const WheelMotion w = follower_wheel_motion(f, Pose2{5.0, -3.0, 1.0}, 0.7, t);
    EXPECT_EQ(w.w_right, wr) << t;
    EXPECT_EQ(w.w_left, wl) << t;
    EXPECT_EQ(w.a_right, ar) << t;
    EXPECT_EQ(w.a_left, al) << t;
  }
  // the jerk on the arc (curvature 1): w''_R,L = (J +- b k J) / r
  const WheelMotion w = follower_wheel_motion(f, Pose2{}, 0.0, 2.5);
  EXPECT_NEAR(w.j_right, -0.2 * (1.0 + 0.165) / 0.095, 1e-12);
  EXPECT_NEAR(w.j_left, -0.2 * (1.0 - 0.165) / 0.095, 1e-12);
  EXPECT_EQ(follower_wheel_motion(f, Pose2{}, 0.0, 1.0).j_right, 0.0);
}

// A sampled follower's instants are k T (T = 1 / controller_frequency, as the output clock forms
// its row times), strictly inside the plan; ideal and controller_frequency = 0 have none.
TEST(Sampling, InstantsAreMultiplesOfThePeriodInsideThePlan) {
  FollowerParams p;
  std::vector<double> t;
  append_follower_samples(p, 0.26, t);
  ASSERT_EQ(t.size(), 5u);  // 0.05 .. 0.25
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_EQ(t[k], static_cast<double>(k + 1) * 0.05);
  t.clear();
  append_follower_samples(p, 0.25, t);  // t_end itself is not an interior instant
  EXPECT_EQ(t.size(), 4u);
  FollowerParams continuous = p;
  continuous.controller_frequency = 0.0;
  t.clear();
  append_follower_samples(continuous, 1.0, t);
  EXPECT_TRUE(t.empty());
  EXPECT_FALSE(follower_is_sampled(continuous));
  p.type = FollowerType::ideal;
  EXPECT_FALSE(follower_is_sampled(p));
  t.clear();
  append_follower_samples(p, 1.0, t);
  EXPECT_TRUE(t.empty());
}

// The ramp: from where the reference was at the sample to the command at the next sample (or the
// plan's end), its slope the feedforward acceleration, the command held after it; the first ramp
// starts at rest; at the plan's end the command is rest.
TEST(Sampling, TheReferenceRampsToEachCommandByTheNextSample) {
  const Path path = path_from_segments(Pose2{}, {line(2.0)});
  const auto plan = std::make_shared<const SpeedPlan>(cruise_plan(path, 0.4));  // 5 s at 0.4 m/s
  FollowerParams params;  // pure pursuit, 20 Hz
  const FollowerMotion f{plan, params, kWheels};
  ASSERT_TRUE(follower_samples_at(f, 0.0));
  ASSERT_TRUE(follower_samples_at(f, 0.15));
  ASSERT_FALSE(follower_samples_at(f, 0.17));
  ASSERT_TRUE(follower_samples_at(f, 5.0));  // the plan's end
  SampledReference ref;
  // on the plan: pure pursuit commands the plan's speed at the next sample, v / r on both wheels
  follower_sample(f, on_plan(*plan, 1.0), 0.4, 1.0, ref);
  const double w = 0.4 / kWheels.radius;
  EXPECT_EQ(ref.t0, 1.0);
  EXPECT_EQ(ref.t1, 21.0 * 0.05);
  EXPECT_EQ(ref.r0[0], 0.0);  // the first sample: from rest
  EXPECT_NEAR(ref.r1[0], w, 1e-12);
  EXPECT_NEAR(ref.r1[1], w, 1e-12);
  double r = 0, l = 0, ar = 0, al = 0;
  ref.at(1.025, r, l, ar, al);  // halfway
  EXPECT_NEAR(r, 0.5 * w, 1e-12);
  EXPECT_NEAR(ar, w / (ref.t1 - ref.t0), 1e-9);
  ref.at(1.2, r, l, ar, al);  // past the ramp: the command, no acceleration
  EXPECT_NEAR(r, w, 1e-12);
  EXPECT_EQ(ar, 0.0);
  // the next sample, 1 cm left of the line: its ramp starts where the last one ended and steers
  // right (the left wheel faster)
  Pose2 off = on_plan(*plan, 1.05);
  off.y += 0.01;
  follower_sample(f, off, 0.4, 1.05, ref);
  EXPECT_NEAR(ref.r0[0], w, 1e-12);
  EXPECT_GT(ref.r1[1], ref.r1[0]);
  // a ramp that would pass the plan's end ends there, and the plan's end commands rest
  follower_sample(f, on_plan(*plan, 4.99), 0.4, 4.99, ref);
  EXPECT_EQ(ref.t1, 5.0);
  EXPECT_EQ(ref.r1[0], 0.0);  // pure pursuit at the plan's end: at rest
  follower_sample(f, on_plan(*plan, 5.0), 0.0, 5.0, ref);
  ref.at(6.0, r, l, ar, al);
  EXPECT_EQ(r, 0.0);
  EXPECT_EQ(l, 0.0);
  EXPECT_EQ(ar, 0.0);
}

// pure_pursuit with t_command reads the plan's speed there and its errors at t: on a plan that
// accelerates, the command is the later speed; the lead (progress term) is measured at t.
TEST(Sampling, PurePursuitCommandsThePlansSpeedWhereTheCommandIsDue) {
  const Path path = path_from_segments(Pose2{}, {line(4.0)});
  PlanPhase a;
  a.t0 = 0.0;
  a.t1 = 4.0;
  a.a0 = 0.25;  // v = 0.25 t
  a.segment = 0;
  const SpeedPlan plan(path, {a});
  const PurePursuitParams pp;
  const Pose2 p = plan.at(2.0).pose;
  const PurePursuitPoint now = pure_pursuit(plan, pp, p, 0.5, 2.0);
  const PurePursuitPoint due = pure_pursuit(plan, pp, p, 0.5, 2.0, 2.05);
  EXPECT_NEAR(now.command.v, 0.5, 1e-12);
  // the robot is at the plan's point of t = 2, behind the plan of t = 2.05: no lead, no slowing
  EXPECT_NEAR(due.command.v, 0.25 * 2.05, 1e-12);
  EXPECT_EQ(due.lookahead, now.lookahead);
  EXPECT_EQ(due.carrot_s, now.carrot_s);
}

TEST(Followers, FeedThePlansAccelerationsForward) {
  // pure pursuit and RAMSETE on the plan's point: the plan's wheel speeds and accelerations
  const Path path = path_from_segments(Pose2{}, {arc(2.0, kPi)});
  PlanPhase a;
  a.t0 = 0.0;
  a.t1 = 2.0;
  a.v0 = 0.1;
  a.a0 = 0.2;
  a.segment = 0;
  const auto plan = std::make_shared<const SpeedPlan>(SpeedPlan(path, {a}));
  for (FollowerType type : {FollowerType::pure_pursuit, FollowerType::ramsete}) {
    FollowerParams params;
    params.type = type;
    const FollowerMotion f{plan, params, kWheels};
    const double t = 1.0;
    const PlanState st = plan->at(t);
    double wr = 0, wl = 0, ar = 0, al = 0;
    planned_wheel_speeds(st, kWheels, wr, wl, ar, al);
    const WheelMotion w = follower_wheel_motion(f, st.pose, st.speed, t);
    // pure pursuit's curvature is 1/rho to rounding; RAMSETE at zero error is exact
    EXPECT_NEAR(w.w_right, wr, 1e-12 * wr);
    EXPECT_NEAR(w.w_left, wl, 1e-12 * wr);
    EXPECT_EQ(w.a_right, ar);
    EXPECT_EQ(w.a_left, al);
  }
}

TEST(Regulation, FillsTheCapsNav2sHeuristicsBecome) {
  SpeedLimits lim;
  PurePursuitParams pp;
  apply_pure_pursuit_regulation(pp, lim);
  EXPECT_EQ(lim.regulated_min_radius, 0.9);
  EXPECT_EQ(lim.regulated_min_speed, 0.25);
  EXPECT_EQ(lim.approach_dist, 1.0);
  EXPECT_EQ(lim.approach_min_speed, 0.05);
  pp.use_regulated_linear_velocity_scaling = false;
  pp.approach_velocity_scaling_dist = 0.0;
  apply_pure_pursuit_regulation(pp, lim);
  EXPECT_EQ(lim.regulated_min_radius, 0.0);
  EXPECT_EQ(lim.regulated_min_speed, 0.0);
  EXPECT_EQ(lim.approach_dist, 0.0);
  EXPECT_EQ(lim.approach_min_speed, 0.0);
}

}  // namespace
}  // namespace ddmr
