// Speed planning: each case against its closed form (the trapezoid of [motion], the S-curve, the
// exponential approach), the caps of each limit, turns, a given duration, and on composite paths
// the continuity of s and v, the integral of v against the length, and no limit exceeded.
#include "ddmr/inputs/speed_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ddmr/inputs/profile.hpp"

namespace ddmr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
const WheelGeometry kWheels{0.0975, 0.1655};  // P3-DX (docs/models.md section 1)

/// One relative piece of a test path: a line (length), an arc (length, curvature) or a turn.
struct Rel {
  SegmentKind kind;
  double a;      ///< length (m) of a line or an arc, angle (rad) of a turn
  double k = 0;  ///< arc curvature, 1/m
};

/// The segments placed one after another from the origin (the test's own placement, so that the
/// plan is tested without the path builders).
Path make_path(const std::vector<Rel>& rel) {
  std::vector<PathSegment> segs;
  Pose2 p;
  double s = 0.0;
  for (const Rel& r : rel) {
    PathSegment sg;
    sg.kind = r.kind;
    sg.start = p;
    sg.s_start = s;
    if (r.kind == SegmentKind::turn) {
      sg.angle = r.a;
      p.heading += r.a;
    } else if (r.kind == SegmentKind::line) {
      sg.length = r.a;
      p.x += r.a * std::cos(p.heading);
      p.y += r.a * std::sin(p.heading);
    } else {
      sg.length = r.a;
      sg.curvature = r.k;
      sg.angle = r.k * r.a;
      const double h1 = p.heading + sg.angle;
      p.x += (std::sin(h1) - std::sin(p.heading)) / r.k;
      p.y -= (std::cos(h1) - std::cos(p.heading)) / r.k;
      p.heading = h1;
    }
    s += sg.length;
    segs.push_back(sg);
  }
  return Path(segs, {});
}

SpeedLimits basic(double vmax, double amax, double dmax) {
  SpeedLimits L;
  L.max_speed = vmax;
  L.max_accel = amax;
  L.max_decel = dmax;
  return L;
}

/// The end state of a phase.
void phase_end(const PlanPhase& ph, double& p, double& v, double& a) {
  const double tau = ph.t1 - ph.t0;
  if (ph.decay > 0.0) {
    v = ph.v0 * std::exp(-ph.decay * tau);
    p = ph.p0 + ph.v0 * (1.0 - std::exp(-ph.decay * tau)) / ph.decay;
    a = -ph.decay * v;
    return;
  }
  p = ph.p0 + ph.v0 * tau + ph.a0 * tau * tau / 2 + ph.jerk * tau * tau * tau / 6;
  v = ph.v0 + ph.a0 * tau + ph.jerk * tau * tau / 2;
  a = ph.a0 + ph.jerk * tau;
}

/// Integral of the speed over the run phases by 5-point Gauss-Legendre on 64 sub-intervals of each
/// phase (exact for the polynomial phases, to rounding for the exponential ones): an independent
/// check of the phases' positions.
double integral_of_speed(const SpeedPlan& plan) {
  const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                       0.9061798459386640};
  const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                       0.2369268850561891, 0.2369268850561891};
  double sum = 0.0;
  for (const PlanPhase& ph : plan.phases()) {
    if (plan.path().segments()[ph.segment].kind == SegmentKind::turn) continue;
    const int n = 64;
    const double h = (ph.t1 - ph.t0) / n;
    for (int i = 0; i < n; ++i) {
      const double mid = ph.t0 + (i + 0.5) * h;
      for (int q = 0; q < 5; ++q) sum += 0.5 * h * w[q] * plan.at(mid + 0.5 * h * x[q]).speed;
    }
  }
  return sum;
}

/// Checks the phases join up: each starts where (and as fast as) the one before ends, in time
/// and in position, runs and turns start and end at rest, the last ends at the path's end.
void expect_continuous(const SpeedPlan& plan) {
  const auto& ph = plan.phases();
  const auto& segs = plan.path().segments();
  ASSERT_FALSE(ph.empty());
  EXPECT_EQ(ph.front().t0, 0.0);
  EXPECT_NEAR(ph.front().v0, 0.0, 1e-15);  // from rest
  for (std::size_t i = 0; i + 1 < ph.size(); ++i) {
    double p = 0, v = 0, a = 0;
    phase_end(ph[i], p, v, a);
    EXPECT_EQ(ph[i].t1, ph[i + 1].t0) << "phase " << i;
    const bool same_kind = (segs[ph[i].segment].kind == SegmentKind::turn) ==
                           (segs[ph[i + 1].segment].kind == SegmentKind::turn);
    if (same_kind && ph[i].segment == ph[i + 1].segment) {
      // position and rate continuous; 1e-12: rounding of the closed forms over a few metres
      EXPECT_NEAR(p, ph[i + 1].p0, 1e-12) << "phase " << i;
      EXPECT_NEAR(v, ph[i + 1].v0, 1e-12) << "phase " << i;
    } else if (segs[ph[i].segment].kind != SegmentKind::turn &&
               segs[ph[i + 1].segment].kind != SegmentKind::turn) {
      EXPECT_NEAR(p, ph[i + 1].p0, 1e-12) << "phase " << i;  // a segment boundary inside a run
      EXPECT_NEAR(v, ph[i + 1].v0, 1e-12) << "phase " << i;
    } else {
      EXPECT_NEAR(v, 0.0, 1e-12) << "phase " << i;  // a turn begins or ends: at rest
      EXPECT_NEAR(ph[i + 1].v0, 0.0, 1e-15) << "phase " << i;
    }
  }
  // the plan's state is continuous across every breakpoint (1e-9 s each side; speeds change by
  // at most 2e-9 max_accel there, positions by 2e-9 times the peak speed; + 1e-12 for the
  // rounding of tb +- 1e-9 itself, a few ulp of t ~ 20 s at that speed, and of s)
  const double ds = 2e-9 * plan.peak_speed() + 1e-12;
  for (double tb : plan.breakpoints()) {
    const PlanState a = plan.at(tb - 1e-9), b = plan.at(tb + 1e-9);
    if (a.turning != b.turning) continue;
    EXPECT_NEAR(a.s, b.s, ds) << "t = " << tb;
    EXPECT_NEAR(a.speed, b.speed, 1e-8) << "t = " << tb;
  }
  const PlanState end = plan.at(plan.duration());
  EXPECT_DOUBLE_EQ(end.s, plan.path().length());
  EXPECT_EQ(end.speed, 0.0);
}

/// Samples the plan densely and checks every limit (with a rounding margin of 1e-9 relative).
void expect_within(const SpeedPlan& plan, const SpeedLimits& L, double cap_of_segment_factor = 1.0) {
  const auto& segs = plan.path().segments();
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const double t = plan.duration() * i / n;
    const PlanState s = plan.at(t);
    const double tol = 1e-9;
    double wr = 0, wl = 0, ar = 0, al = 0;
    planned_wheel_speeds(s, kWheels, wr, wl, ar, al);
    EXPECT_LE(std::max(std::abs(wr), std::abs(wl)), L.max_wheel_speed * (1 + tol)) << t;
    if (s.turning) {
      EXPECT_LE(std::abs(s.yaw_rate), L.turn_max_yaw_rate * (1 + tol)) << t;
      EXPECT_LE(std::abs(s.yaw_accel), L.turn_max_yaw_accel * (1 + tol)) << t;
      continue;
    }
    const double k = std::abs(segs[s.segment].curvature);
    EXPECT_GE(s.speed, 0.0);
    EXPECT_LE(s.speed, L.max_speed * cap_of_segment_factor * (1 + tol)) << t;
    EXPECT_LE(s.accel, L.max_accel * (1 + tol)) << t;
    EXPECT_GE(s.accel, -L.max_decel * (1 + tol)) << t;
    EXPECT_LE(k * s.speed, L.max_yaw_rate * (1 + tol)) << t;
    EXPECT_LE(k * s.speed * s.speed, L.max_lateral_accel * (1 + tol)) << t;
  }
  for (const PlanPhase& ph : plan.phases()) {
    const bool turn = segs[ph.segment].kind == SegmentKind::turn;
    const double J = turn ? L.turn_max_yaw_jerk : L.max_jerk;
    EXPECT_LE(std::abs(ph.jerk), J * (1 + 1e-12));
    if (std::isfinite(J)) {
      EXPECT_EQ(ph.decay, 0.0);
    }
  }
}

// ---------------------------------------------------------------- rest to rest on a line

TEST(SpeedPlan, LineTrapezoidEqualsTheMotionTrapezoid) {
  // D = 3 m, V = 0.5 m/s, A = 0.5 m/s^2: V^2/A = 0.5 <= D, a trapezoid with T = D/V + V/A = 7 s
  const Path path = make_path({{SegmentKind::line, 3.0}});
  const SpeedPlan plan = plan_speed(path, basic(0.5, 0.5, 0.5), kWheels);
  TrapezoidRequest q;
  q.target = 3.0;
  q.duration = q.accel_fraction = std::numeric_limits<double>::quiet_NaN();
  q.max_speed = 0.5;
  q.max_accel = 0.5;
  const TrapezoidMotion m = make_trapezoid_motion(q);
  ASSERT_EQ(plan.phases().size(), 3u);
  // 1e-12: the two compute the same closed form in a different order (a few roundings)
  EXPECT_NEAR(plan.phases()[0].t1, m.t_accel, 1e-12);
  EXPECT_NEAR(plan.duration(), m.t_total, 1e-12);
  EXPECT_NEAR(plan.duration(), 7.0, 1e-12);
  EXPECT_NEAR(plan.peak_speed(), 0.5, 1e-15);  // the cruise speed is the cap itself
  // the wheel speeds equal those of the trapezoid everywhere (1e-12 rad/s: rounding)
  const MotionProfile prof = m;
  for (int i = 0; i <= 700; ++i) {
    const double t = 0.01 * i + 0.003;
    const WheelMotion wm = wheel_motion(prof, t, kWheels.radius, kWheels.half_track);
    double wr = 0, wl = 0, ar = 0, al = 0;
    planned_wheel_speeds(plan.at(t), kWheels, wr, wl, ar, al);
    EXPECT_NEAR(wr, wm.w_right, 1e-12) << t;
    EXPECT_NEAR(wl, wm.w_left, 1e-12) << t;
    EXPECT_NEAR(ar, wm.a_right, 1e-12) << t;
    // s(t) against the trapezoid's closed form: s = A t^2 / 2 in the rise
    if (t < 1.0) {
      EXPECT_NEAR(plan.at(t).s, 0.25 * t * t, 1e-15);
    }
  }
  const PlanState end = plan.at(7.0);
  EXPECT_NEAR(end.pose.x, 3.0, 1e-15);
  EXPECT_EQ(end.speed, 0.0);
  const std::vector<double> bp = plan.breakpoints();
  ASSERT_EQ(bp.size(), 2u);
  EXPECT_NEAR(bp[0], 1.0, 1e-15);
  EXPECT_NEAR(bp[1], 6.0, 1e-12);
}

TEST(SpeedPlan, ShortLineIsTheTriangle) {
  // D = 0.2 m < V^2/A = 0.5 m: a triangle, peak sqrt(D A) = sqrt(0.1), T = 2 sqrt(D / A)
  const Path path = make_path({{SegmentKind::line, 0.2}});
  const SpeedPlan plan = plan_speed(path, basic(0.5, 0.5, 0.5), kWheels);
  TrapezoidRequest q;
  q.target = 0.2;
  q.duration = q.accel_fraction = std::numeric_limits<double>::quiet_NaN();
  q.max_speed = 0.5;
  q.max_accel = 0.5;
  const TrapezoidMotion m = make_trapezoid_motion(q);
  ASSERT_EQ(plan.phases().size(), 2u);
  EXPECT_NEAR(plan.phases()[0].t1, m.t_accel, 1e-12);  // 1e-12: a sqrt computed two ways
  EXPECT_NEAR(plan.duration(), m.t_total, 1e-12);
  EXPECT_NEAR(plan.peak_speed(), std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(plan.at(plan.duration() * 0.75).s, 0.2 - 0.5 * 0.5 * std::pow(plan.duration() / 4, 2),
              1e-15);
}

TEST(SpeedPlan, AsymmetricAccelAndDecel) {
  // T = D/V + V/(2A) + V/(2D): A = 0.5, D = 1.25, V = 0.6, length 4
  const Path path = make_path({{SegmentKind::line, 4.0}});
  const SpeedPlan plan = plan_speed(path, basic(0.6, 0.5, 1.25), kWheels);
  EXPECT_NEAR(plan.duration(), 4.0 / 0.6 + 0.6 / 1.0 + 0.6 / 2.5, 1e-12);  // 1e-12: rounding
  // triangle: v_p^2 = 2 A D L / (A + D), T = v_p / A + v_p / D
  const Path shorter = make_path({{SegmentKind::line, 0.3}});
  const SpeedPlan tri = plan_speed(shorter, basic(0.6, 0.5, 1.25), kWheels);
  const double vp = std::sqrt(2 * 0.5 * 1.25 * 0.3 / 1.75);
  EXPECT_NEAR(tri.peak_speed(), vp, 1e-15);
  EXPECT_NEAR(tri.duration(), vp / 0.5 + vp / 1.25, 1e-14);
}

// ---------------------------------------------------------------- the caps

TEST(SpeedPlan, ArcCapIsReachedExactlyAtTheArcStart) {
  // line 2 m, arc of radius 0.5 (k = 2) for 1 m, line 2 m; max_yaw_rate 0.5 rad/s caps the arc at
  // 0.25 m/s: the robot brakes on the first line and enters the arc at exactly 0.25 m/s
  const Path path = make_path({{SegmentKind::line, 2.0}, {SegmentKind::arc, 1.0, 2.0},
                               {SegmentKind::line, 2.0}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.max_yaw_rate = 0.5;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  const auto& ph = plan.phases();
  const auto first_on_arc = std::find_if(ph.begin(), ph.end(), [](const PlanPhase& p) { return p.segment == 1; });
  ASSERT_NE(first_on_arc, ph.end());
  EXPECT_NEAR(first_on_arc->v0, 0.25, 1e-15);  // v^2 = 0.5^2 - 2 D d is built to hit the cap
  EXPECT_NEAR(first_on_arc->p0, 2.0, 1e-15);
  EXPECT_EQ(first_on_arc->a0, 0.0);  // it cruises over the arc
  // the braking before it: from 0.5 to 0.25 at D over (0.25 - 0.0625) / 1 = 0.1875 m
  const PlanPhase& brake = *(first_on_arc - 1);
  EXPECT_EQ(brake.a0, -0.5);
  EXPECT_NEAR(brake.p0, 2.0 - 0.1875, 1e-15);
  EXPECT_NEAR(plan.peak_yaw_rate(), 0.5, 1e-15);
  // T: line 1 (accel 1 s over 0.25 m, cruise 1.5625 m, brake 0.5 s), arc 4 s, line 2 (accel 0.5 s
  // over 0.1875 m, cruise 1.5625 m, brake 1 s over 0.25 m)
  EXPECT_NEAR(plan.duration(), 1.0 + 1.5625 / 0.5 + 0.5 + 4.0 + 0.5 + 1.5625 / 0.5 + 1.0, 1e-12);
  expect_continuous(plan);
  expect_within(plan, L);
  EXPECT_NEAR(integral_of_speed(plan), path.length(), 1e-12);  // Gauss is exact on these phases
}

TEST(SpeedPlan, LateralAccelAndWheelSpeedCaps) {
  // lateral: v = sqrt(a_lat rho) = sqrt(0.2 * 0.8) = 0.4 on an arc of radius 0.8
  const Path arc = make_path({{SegmentKind::arc, 6.0, -1.25}});
  SpeedLimits L = basic(1.0, 0.5, 0.5);
  L.max_lateral_accel = 0.2;
  const SpeedPlan p1 = plan_speed(arc, L, kWheels);
  EXPECT_NEAR(p1.peak_speed(), 0.4, 1e-15);
  EXPECT_NEAR(p1.peak_yaw_rate(), 0.4 * 1.25, 1e-15);
  EXPECT_LT(p1.at(5.0).yaw_rate, 0.0);  // a right turn
  expect_within(p1, L);
  // wheels: r w_max / (1 + b |k|): the outer wheel runs at exactly w_max
  SpeedLimits W = basic(1.0, 0.5, 0.5);
  W.max_wheel_speed = 5.0;
  const SpeedPlan p2 = plan_speed(arc, W, kWheels);
  const double cap = kWheels.radius * 5.0 / (1.0 + kWheels.half_track * 1.25);
  EXPECT_NEAR(p2.peak_speed(), cap, 1e-15);
  double wr = 0, wl = 0, ar = 0, al = 0;
  planned_wheel_speeds(p2.at(0.5 * p2.duration()), kWheels, wr, wl, ar, al);
  EXPECT_NEAR(wl, 5.0, 1e-14);  // the left wheel is outside on a right turn; rounding of r, b
  EXPECT_NEAR(ar, 0.0, 1e-15);
  expect_within(p2, W);
  // on a line the wheel cap is r w_max
  const SpeedPlan p3 = plan_speed(make_path({{SegmentKind::line, 5.0}}), W, kWheels);
  EXPECT_NEAR(p3.peak_speed(), kWheels.radius * 5.0, 1e-15);
}

TEST(SpeedPlan, RegulatedCurvatureCap) {
  // rho = 0.45 < regulated_min_radius 0.9: cap 0.5 * 0.45 / 0.9 = 0.25, above the floor 0.2
  const Path arc = make_path({{SegmentKind::arc, 5.0, 1.0 / 0.45}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.regulated_min_radius = 0.9;
  L.regulated_min_speed = 0.2;
  EXPECT_NEAR(plan_speed(arc, L, kWheels).peak_speed(), 0.25, 1e-15);
  L.regulated_min_speed = 0.3;  // the floor wins
  EXPECT_NEAR(plan_speed(arc, L, kWheels).peak_speed(), 0.3, 1e-15);
  L.max_yaw_rate = 0.1 / 0.45;  // but never above the other caps: 0.1 m/s
  EXPECT_NEAR(plan_speed(arc, L, kWheels).peak_speed(), 0.1, 1e-15);
}

// ---------------------------------------------------------------- turns in place

TEST(SpeedPlan, TurnIsATrapezoidInHeading) {
  // pi/2 at 1 rad/s and 2 rad/s^2: T = theta / w + w / a = pi/2 + 0.5
  const Path path = make_path({{SegmentKind::turn, kPi / 2}});
  SpeedLimits L;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  EXPECT_NEAR(plan.duration(), kPi / 2 + 0.5, 1e-14);  // rounding
  EXPECT_NEAR(plan.peak_yaw_rate(), 1.0, 1e-15);
  EXPECT_EQ(plan.peak_speed(), 0.0);
  const PlanState mid = plan.at(1.0);
  EXPECT_TRUE(mid.turning);
  EXPECT_EQ(mid.speed, 0.0);
  EXPECT_NEAR(mid.yaw_rate, 1.0, 1e-15);
  EXPECT_NEAR(mid.pose.heading, 0.25 + 0.5, 1e-15);  // 1 rad/s^2 ... a t^2/2 = 0.25, then 0.5 s at 1
  EXPECT_NEAR(plan.at(0.1).yaw_accel, 2.0, 1e-15);
  double wr = 0, wl = 0, ar = 0, al = 0;
  planned_wheel_speeds(mid, kWheels, wr, wl, ar, al);
  EXPECT_NEAR(wr, kWheels.half_track / kWheels.radius, 1e-15);  // w_R = b phi' / r
  EXPECT_NEAR(wl, -wr, 1e-15);
  EXPECT_NEAR(plan.at(plan.duration()).pose.heading, kPi / 2, 1e-15);
  // a short turn is a triangle: 0.2 rad at 2 rad/s^2: T = 2 sqrt(0.1)
  const SpeedPlan small = plan_speed(make_path({{SegmentKind::turn, -0.2}}), L, kWheels);
  EXPECT_NEAR(small.duration(), 2 * std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(small.at(small.duration() / 2).yaw_rate, -std::sqrt(0.4), 1e-15);
  // the wheel limit caps the turn rate: b phi' / r <= w_max
  L.max_wheel_speed = 0.5;
  EXPECT_NEAR(plan_speed(path, L, kWheels).peak_yaw_rate(), 0.5 * kWheels.radius / kWheels.half_track,
              1e-15);
}

TEST(SpeedPlan, RunsAndTurnsEachRestToRest) {
  // line 1, turn -pi/2, line 1: the pose before the turn, during it and after it
  const Path path = make_path({{SegmentKind::line, 1.0}, {SegmentKind::turn, -kPi / 2},
                               {SegmentKind::line, 1.0}});
  const SpeedLimits L = basic(0.5, 0.5, 0.5);
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  const double t_line = 1.0 / 0.5 + 0.5 / 0.5, t_turn = kPi / 2 + 0.5;
  EXPECT_NEAR(plan.duration(), 2 * t_line + t_turn, 1e-12);
  const PlanState before = plan.at(t_line - 1e-12);
  EXPECT_NEAR(before.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(before.pose.heading, 0.0, 1e-15);
  const PlanState turning = plan.at(t_line + 0.25);
  EXPECT_TRUE(turning.turning);
  EXPECT_NEAR(turning.pose.heading, -0.5 * 2 * 0.25 * 0.25, 1e-15);
  EXPECT_NEAR(turning.s, 1.0, 1e-15);
  const PlanState end = plan.at(plan.duration() + 1.0);
  EXPECT_NEAR(end.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(end.pose.y, -1.0, 1e-12);
  expect_continuous(plan);
  expect_within(plan, L);
}

// ---------------------------------------------------------------- S-curves

/// The textbook symmetric rest-to-rest S-curve's duration (A = D) in its four cases.
double s_curve_time(double Ls, double V, double A, double J) {
  const bool a_reached_at_V = V >= A * A / J;
  // distance to reach V and stop again: V (V/A + A/J) or 2 V sqrt(V / J)
  const double d_full = a_reached_at_V ? V * (V / A + A / J) : 2 * V * std::sqrt(V / J);
  if (d_full <= Ls) return Ls / V + (a_reached_at_V ? V / A + A / J : 2 * std::sqrt(V / J));
  // V is not reached: the peak speed u solves d(u) = L
  if (Ls >= 2 * A * A * A / (J * J)) {
    // A reached: u^2/A + u A/J = L  ->  T = 2 (u/A + A/J)
    const double u = (-A / J + std::sqrt(A * A / (J * J) + 4 * Ls / A)) / (2 / A);
    return 2 * (u / A + A / J);
  }
  // neither: 2 u sqrt(u/J) = L -> u = (L^2 J / 4)^(1/3), T = 4 sqrt(u / J)
  const double u = std::cbrt(Ls * Ls * J / 4);
  return 4 * std::sqrt(u / J);
}

TEST(SpeedPlan, SCurveRestToRestInEachCase) {
  struct Case {
    double length, V, A, J;
    const char* what;
  };
  const Case cases[] = {
      {3.0, 0.5, 0.5, 2.0, "jerk, accel and speed limits all active"},
      {3.0, 0.5, 1.2, 2.0, "speed reached, accel not (V < A^2/J)"},
      {0.3, 0.8, 0.5, 2.0, "accel reached, speed not"},
      {0.02, 0.8, 0.5, 2.0, "neither speed nor accel reached"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    SpeedLimits L = basic(c.V, c.A, c.A);
    L.max_jerk = c.J;
    const SpeedPlan plan = plan_speed(make_path({{SegmentKind::line, c.length}}), L, kWheels);
    // 1e-12: the peak speed is found by bisection to the last bit, then the closed forms
    EXPECT_NEAR(plan.duration(), s_curve_time(c.length, c.V, c.A, c.J), 1e-12);
    EXPECT_LE(plan.peak_speed(), c.V * (1 + 1e-15));
    expect_continuous(plan);
    expect_within(plan, L);
    // the acceleration is continuous too (an S-curve): at every breakpoint
    for (double tb : plan.breakpoints()) {
      EXPECT_NEAR(plan.at(tb - 1e-9).accel, plan.at(tb + 1e-9).accel, 1e-8) << tb;  // J * 2e-9
    }
    EXPECT_NEAR(integral_of_speed(plan), c.length, 1e-12);
  }
  // the case split of the test itself is exercised: speeds reached or not
  EXPECT_NEAR(s_curve_time(3.0, 0.5, 0.5, 2.0), 3.0 / 0.5 + 0.5 / 0.5 + 0.5 / 2.0, 1e-15);
}

TEST(SpeedPlan, SCurveTurn) {
  SpeedLimits L;
  L.turn_max_yaw_jerk = 4.0;  // 1 rad/s, 2 rad/s^2: T = theta / w + w / a + a / J
  const SpeedPlan plan = plan_speed(make_path({{SegmentKind::turn, kPi}}), L, kWheels);
  EXPECT_NEAR(plan.duration(), kPi + 0.5 + 0.5, 1e-12);
  EXPECT_NEAR(plan.at(plan.duration()).pose.heading, kPi, 1e-15);
  expect_within(plan, L);
}

TEST(SpeedPlan, SCurveOverSeveralCapsStaysWithinTheLimits) {
  // line, tight arc (lower cap), line, with a jerk limit: feasible, continuous in v and a
  const Path path = make_path({{SegmentKind::line, 2.0}, {SegmentKind::arc, 0.8, 2.5},
                               {SegmentKind::line, 0.4}, {SegmentKind::arc, 1.0, -1.0},
                               {SegmentKind::line, 1.5}});
  SpeedLimits L = basic(0.6, 0.5, 0.7);
  L.max_yaw_rate = 0.6;
  L.max_jerk = 1.5;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  expect_continuous(plan);
  expect_within(plan, L);
  for (double tb : plan.breakpoints()) {
    EXPECT_NEAR(plan.at(tb - 1e-9).accel, plan.at(tb + 1e-9).accel, 1e-8) << tb;  // J * 2e-9
  }
  EXPECT_NEAR(integral_of_speed(plan), path.length(), 1e-12);  // Gauss is exact on cubics
  // each phase is tagged with the segment it lies on
  for (const PlanPhase& ph : plan.phases()) {
    const PathSegment& sg = path.segments()[ph.segment];
    EXPECT_GE(ph.p0, sg.s_start - 1e-12);
    EXPECT_LE(ph.p0, sg.s_start + sg.length + 1e-12);
  }
  // slower than without the jerk limit, which is time-optimal
  SpeedLimits nj = L;
  nj.max_jerk = kInf;
  EXPECT_GT(plan.duration(), plan_speed(path, nj, kWheels).duration());
}

// ---------------------------------------------------------------- the approach

TEST(SpeedPlan, ApproachIsAnExponentialThenRest) {
  // 3 m at 0.5 m/s, A = D = 0.5; within 1 m of the end v <= max(0.5 d / 1, 0.05): the line
  // k d with k = 0.5 1/s is followable (k v <= D), so: accel 1 s (0.25 m), cruise to d = 1
  // (1.75 m, 3.5 s), the exponential d = exp(-0.5 t) to d = 0.1 (ln 10 / 0.5 s), cruise at 0.05
  // to the braking point d = 0.0025 (1.95 s), brake 0.1 s
  const Path path = make_path({{SegmentKind::line, 3.0}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.approach_dist = 1.0;
  L.approach_min_speed = 0.05;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  EXPECT_NEAR(plan.duration(), 1.0 + 3.5 + std::log(10.0) / 0.5 + 1.95 + 0.1, 1e-12);
  const auto& ph = plan.phases();
  ASSERT_EQ(ph.size(), 5u);
  EXPECT_EQ(ph[2].decay, 0.5);
  EXPECT_NEAR(ph[2].p0, 2.0, 1e-15);
  double p = 0, v = 0, a = 0;
  phase_end(ph[2], p, v, a);
  EXPECT_NEAR(p, 2.9, 1e-12);
  EXPECT_NEAR(v, 0.05, 1e-14);
  // the distance the phases cover, their integral, is the length (1e-12: Gauss on the exponential
  // with 64 sub-intervals is exact to rounding)
  EXPECT_NEAR(integral_of_speed(plan), 3.0, 1e-12);
  expect_continuous(plan);
  expect_within(plan, L);
  // v never exceeds the approach ceiling
  for (int i = 0; i <= 2000; ++i) {
    const PlanState s = plan.at(plan.duration() * i / 2000);
    EXPECT_LE(s.speed, std::max(0.5 * (3.0 - s.s), 0.05) * (1 + 1e-12) + 1e-15);
  }
}

TEST(SpeedPlan, SteepApproachBrakesToTheTangency) {
  // approach_dist 0.2 m: k = 2.5 1/s, so k v <= D only below v = D/k = 0.2 m/s (d = 0.08 m);
  // before it the robot brakes at D onto the line, then follows it to v_min (d = 0.02 m)
  const Path path = make_path({{SegmentKind::line, 2.0}, {SegmentKind::arc, 0.5, 1.0}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.approach_dist = 0.2;
  L.approach_min_speed = 0.05;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  const auto decay = std::find_if(plan.phases().begin(), plan.phases().end(),
                                  [](const PlanPhase& p) { return p.decay > 0.0; });
  ASSERT_NE(decay, plan.phases().end());
  EXPECT_NEAR(decay->p0, 2.5 - 0.08, 1e-12);
  EXPECT_NEAR(decay->v0, 0.2, 1e-12);
  EXPECT_NEAR(decay->t1 - decay->t0, std::log(0.08 / 0.02) / 2.5, 1e-12);
  EXPECT_EQ((decay - 1)->a0, -0.5);  // braking before it
  EXPECT_NEAR(integral_of_speed(plan), 2.5, 1e-12);
  expect_continuous(plan);
  expect_within(plan, L);
  for (int i = 0; i <= 4000; ++i) {
    const PlanState s = plan.at(plan.duration() * i / 4000);
    EXPECT_LE(s.speed, std::max(2.5 * (2.5 - s.s), 0.05) * (1 + 1e-12) + 1e-15);
  }
}

TEST(SpeedPlan, ApproachUnderAJerkLimitIsAStaircaseBelowTheLine) {
  // with max_jerk the exponential approach (whose deceleration starts with a jump) is replaced by
  // constant levels below the line k d: feasible, slower than the exact approach
  const Path path = make_path({{SegmentKind::line, 3.0}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.approach_dist = 1.0;
  L.approach_min_speed = 0.05;
  L.max_jerk = 2.0;
  const SpeedPlan plan = plan_speed(path, L, kWheels);
  for (const PlanPhase& ph : plan.phases()) EXPECT_EQ(ph.decay, 0.0);
  for (int i = 0; i <= 4000; ++i) {
    const PlanState s = plan.at(plan.duration() * i / 4000);
    EXPECT_LE(s.speed, std::max(0.5 * (3.0 - s.s), 0.05) * (1 + 1e-12) + 1e-15);
  }
  expect_continuous(plan);
  expect_within(plan, L);
  EXPECT_NEAR(integral_of_speed(plan), 3.0, 1e-12);  // Gauss is exact on cubics
  SpeedLimits exact = L;
  exact.max_jerk = kInf;
  const double t_exact = plan_speed(path, exact, kWheels).duration();
  EXPECT_GT(plan.duration(), t_exact);
  EXPECT_LT(plan.duration(), 1.5 * t_exact);  // the staircase stays close to the line
}

// ---------------------------------------------------------------- a given duration

TEST(SpeedPlan, GivenDurationIsMetExactly) {
  const Path path = make_path({{SegmentKind::line, 2.0}, {SegmentKind::arc, 1.0, 2.0},
                               {SegmentKind::turn, 1.0}, {SegmentKind::line, 1.0}});
  SpeedLimits L = basic(0.5, 0.5, 0.5);
  L.max_yaw_rate = 0.5;
  const double fastest = plan_speed(path, L, kWheels).duration();
  for (double factor : {1.0, 1.3, 3.0}) {
    L.duration = factor * fastest;
    const SpeedPlan plan = plan_speed(path, L, kWheels);
    EXPECT_NEAR(plan.duration(), L.duration, 1e-9);  // the contract: to 1e-9 s
    expect_continuous(plan);
    expect_within(plan, L);
  }
  // with S-curves (runs and turns)
  L.max_jerk = 1.0;
  L.turn_max_yaw_jerk = 3.0;
  const double fastest_jerk = plan_speed(path, L, kWheels).duration();
  L.duration = 1.7 * fastest_jerk;
  const SpeedPlan jerk_plan = plan_speed(path, L, kWheels);
  EXPECT_NEAR(jerk_plan.duration(), L.duration, 1e-9);  // the contract: to 1e-9 s
  expect_within(jerk_plan, L);
  L.max_jerk = L.turn_max_yaw_jerk = kInf;
  // a trapezoid with a lowered cruise speed: V (T - V/A) = D on a single line
  SpeedLimits one = basic(0.5, 0.5, 0.5);
  one.duration = 10.0;
  const SpeedPlan slow = plan_speed(make_path({{SegmentKind::line, 3.0}}), one, kWheels);
  const double V = (10.0 - std::sqrt(100.0 - 4 * 3.0 / 0.5)) / (2 / 0.5);  // V^2/A - T V + D = 0
  EXPECT_NEAR(slow.peak_speed(), V, 1e-9);  // the bisection stops at 1e-11 s of the duration
  L.duration = 0.5 * fastest;
  try {
    plan_speed(path, L, kWheels);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shorter than the fastest plan"), std::string::npos) << m;
    EXPECT_NE(m.find(fmt::format("{:.9g} s", 0.5 * fastest)), std::string::npos) << m;
    EXPECT_NE(m.find(fmt::format("{:.9g} s", fastest)), std::string::npos) << m;
  }
}

// ---------------------------------------------------------------- a composite path

TEST(SpeedPlan, RandomPathsKeepEveryLimit) {
  std::mt19937 rng(20261220);  // seeded
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Rel> rel;
    const int n = 2 + static_cast<int>(u(rng) * 8);
    for (int i = 0; i < n; ++i) {
      const double r = u(rng);
      if (r < 0.4) rel.push_back({SegmentKind::line, 0.05 + 2.0 * u(rng)});
      else if (r < 0.85) rel.push_back({SegmentKind::arc, 0.05 + 1.5 * u(rng), (u(rng) - 0.5) * 6.0});
      else rel.push_back({SegmentKind::turn, (u(rng) - 0.5) * 4.0});
    }
    const Path path = make_path(rel);
    SpeedLimits L = basic(0.3 + u(rng), 0.2 + u(rng), 0.2 + u(rng));
    L.max_yaw_rate = 0.3 + u(rng);
    L.max_lateral_accel = 0.2 + u(rng);
    L.max_wheel_speed = 4.0 + 10.0 * u(rng);
    if (trial % 3 == 1) L.max_jerk = 0.5 + 3.0 * u(rng), L.turn_max_yaw_jerk = 2.0 + 5 * u(rng);
    if (trial % 3 == 2 || trial % 5 == 4) {
      L.approach_dist = 0.1 + u(rng), L.approach_min_speed = 0.02 + 0.1 * u(rng);
    }
    SCOPED_TRACE("trial " + std::to_string(trial));
    const SpeedPlan plan = plan_speed(path, L, kWheels);
    expect_continuous(plan);
    expect_within(plan, L);
    // 1e-11: Gauss exact on the polynomial phases, 64 sub-intervals on the exponential ones
    EXPECT_NEAR(integral_of_speed(plan), path.length(), 1e-11);
  }
}

/// The duration of the fastest profile on a grid of n points per metre: node speeds from the
/// forward and backward passes, constant acceleration between nodes (v^2 linear in s), each node
/// under the caps of the segments it touches. Without the approach such a profile is feasible, so
/// it cannot beat the optimum; it converges to it as the grid is refined.
double grid_duration(const Path& path, const SpeedLimits& L, double per_metre) {
  std::vector<double> s, cap;
  for (const PathSegment& sg : path.segments()) {
    const double k = std::abs(sg.curvature);
    double c = std::min({L.max_speed, L.max_yaw_rate / k, std::sqrt(L.max_lateral_accel / k),
                         kWheels.radius * L.max_wheel_speed / (1 + kWheels.half_track * k)});
    const int n = std::max(2, static_cast<int>(sg.length * per_metre));
    for (int i = 0; i <= n; ++i) {
      const double si = sg.s_start + sg.length * i / n;
      if (i == 0 && !s.empty()) {
        cap.back() = std::min(cap.back(), c);  // the boundary: under both caps
        continue;
      }
      s.push_back(si);
      cap.push_back(c);
    }
  }
  std::vector<double> v2(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) v2[i] = cap[i] * cap[i];
  v2.front() = v2.back() = 0.0;
  for (std::size_t i = 1; i < s.size(); ++i)
    v2[i] = std::min(v2[i], v2[i - 1] + 2 * L.max_accel * (s[i] - s[i - 1]));
  for (std::size_t i = s.size() - 1; i-- > 0;)
    v2[i] = std::min(v2[i], v2[i + 1] + 2 * L.max_decel * (s[i + 1] - s[i]));
  double T = 0.0;
  for (std::size_t i = 1; i < s.size(); ++i)
    T += 2 * (s[i] - s[i - 1]) / (std::sqrt(v2[i - 1]) + std::sqrt(v2[i]));  // constant accel
  return T;
}

TEST(SpeedPlan, TimeOptimalAgainstAFineGrid) {
  std::mt19937 rng(7);  // seeded
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Rel> rel;
    for (int i = 0; i < 6; ++i) {
      if (u(rng) < 0.4) rel.push_back({SegmentKind::line, 0.1 + 2.0 * u(rng)});
      else rel.push_back({SegmentKind::arc, 0.1 + 1.5 * u(rng), (u(rng) - 0.5) * 8.0});
    }
    const Path path = make_path(rel);
    SpeedLimits L = basic(0.4 + u(rng), 0.2 + u(rng), 0.2 + u(rng));
    L.max_yaw_rate = 0.3 + u(rng);
    L.max_lateral_accel = 0.2 + u(rng);
    L.max_wheel_speed = 4.0 + 10.0 * u(rng);
    const double T = plan_speed(path, L, kWheels).duration();
    const double coarse = grid_duration(path, L, 2000.0), fine = grid_duration(path, L, 20000.0);
    SCOPED_TRACE("trial " + std::to_string(trial));
    // no feasible profile is faster (1e-12 relative: the rounding of the grid's sums)
    EXPECT_GE(fine, T * (1 - 1e-12));
    EXPECT_GE(coarse, fine * (1 - 1e-12));
    // and the grid converges to the plan: its error is O(h) from the cap drops, the plan's is 0
    EXPECT_LT(fine - T, 1e-4 * T);
    EXPECT_LT(fine - T, 0.2 * (coarse - T) + 1e-12);  // ten times finer: at least 5x closer
  }
}

TEST(SpeedPlan, WaypointPathsFromThePathBuilder) {
  // a square of sides 4 x 3 with one rounded corner and one sharp corner (a turn in place): the
  // pose at each time equals the path's pose at the plan's s, and at rest before the turn the
  // pose is the turn's start pose (the heading before it)
  const Path rounded = path_from_waypoints({0, 0, 0}, {{4, 0}, {4, 3}, {0, 3}}, 0.5);
  const Path sharp = path_from_waypoints({0, 0, 0}, {{4, 0}, {4, 3}}, 0.0);
  SpeedLimits L = basic(0.6, 0.5, 0.5);
  L.max_lateral_accel = 0.3;
  for (const Path* p : {&rounded, &sharp}) {
    const SpeedPlan plan = plan_speed(*p, L, kWheels);
    expect_continuous(plan);
    expect_within(plan, L);
    EXPECT_NEAR(integral_of_speed(plan), p->length(), 1e-11);  // Gauss, exact on these phases
    for (int i = 0; i <= 400; ++i) {
      const PlanState st = plan.at(plan.duration() * i / 400);
      if (st.turning) continue;
      const Pose2 q = p->pose_at(st.s);
      EXPECT_NEAR(st.pose.x, q.x, 1e-12);  // the same closed form
      EXPECT_NEAR(st.pose.y, q.y, 1e-12);
    }
  }
  const auto& segs = sharp.segments();
  ASSERT_EQ(segs.size(), 3u);
  ASSERT_EQ(segs[1].kind, SegmentKind::turn);
  const SpeedPlan plan = plan_speed(sharp, L, kWheels);
  const auto turn = std::find_if(plan.phases().begin(), plan.phases().end(),
                                 [](const PlanPhase& ph) { return ph.segment == 1; });
  ASSERT_NE(turn, plan.phases().end());
  const double t_first = turn->t0;
  EXPECT_NEAR(t_first, 4.0 / 0.6 + 0.6 / 0.5, 1e-12);  // the first side's trapezoid
  const PlanState at_corner = plan.at(t_first);        // the turn's first instant
  EXPECT_TRUE(at_corner.turning);
  EXPECT_NEAR(at_corner.pose.heading, 0.0, 1e-15);
  EXPECT_NEAR(at_corner.pose.x, 4.0, 1e-12);
  const PlanState just_before = plan.at(t_first - 1e-9);
  EXPECT_FALSE(just_before.turning);
  EXPECT_NEAR(just_before.pose.heading, 0.0, 1e-15);
  EXPECT_NEAR(plan.at(plan.duration()).pose.y, 3.0, 1e-12);
}

// ---------------------------------------------------------------- errors

TEST(SpeedPlan, BadLimitsAreNamed) {
  const Path path = make_path({{SegmentKind::line, 1.0}});
  auto message = [&](SpeedLimits L) {
    try {
      plan_speed(path, L, kWheels);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  SpeedLimits L = basic(0.5, 0.0, 0.5);
  EXPECT_EQ(message(L), "max_accel: out of range; expected a finite value > 0, got 0");
  L = basic(-1.0, 0.5, 0.5);
  EXPECT_EQ(message(L), "max_speed: out of range; expected a value > 0 (infinity: no limit), got -1");
  L = basic(0.5, 0.5, kInf);
  EXPECT_EQ(message(L), "max_decel: out of range; expected a finite value > 0, got inf");
  L = basic(kInf, 0.5, 0.5);
  EXPECT_EQ(message(L), "segment 1: no finite speed cap; expected max_speed or max_wheel_speed "
                        "finite and > 0, got a cap of inf m/s");
  L = basic(0.5, 0.5, 0.5);
  L.max_yaw_rate = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(L), "max_yaw_rate: out of range; expected a value > 0 (infinity: no limit), got nan");
  L = basic(0.5, 0.5, 0.5);
  L.approach_dist = 1.0;
  EXPECT_NE(message(L).find("approach_min_speed: out of range; expected a value > 0 when approach_dist > 0"),
            std::string::npos);
  L.approach_min_speed = 0.05;
  L.max_speed = kInf;
  EXPECT_EQ(message(L), "max_speed: out of range; expected a finite value when approach_dist > 0 "
                        "(the approach scales it), got inf");
  L = basic(0.5, 0.5, 0.5);
  L.duration = -1.0;
  EXPECT_EQ(message(L), "duration: out of range; expected a finite value > 0, got -1");
  // a turn needs a finite turn acceleration
  L = basic(0.5, 0.5, 0.5);
  L.turn_max_yaw_accel = kInf;
  try {
    plan_speed(make_path({{SegmentKind::turn, 1.0}}), L, kWheels);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "turn_max_yaw_accel: out of range; expected a finite value > 0, got inf");
  }
}

TEST(SpeedPlan, AtRestOutsideThePlan) {
  const Path path = make_path({{SegmentKind::arc, 1.0, 1.0}});
  const SpeedPlan plan = plan_speed(path, basic(0.5, 0.5, 0.5), kWheels);
  const PlanState before = plan.at(-1.0), after = plan.at(plan.duration() + 5.0);
  EXPECT_EQ(before.speed, 0.0);
  EXPECT_EQ(before.s, 0.0);
  EXPECT_EQ(after.speed, 0.0);
  EXPECT_EQ(after.yaw_rate, 0.0);
  EXPECT_NEAR(after.pose.heading, 1.0, 1e-15);
  EXPECT_NEAR(after.pose.x, std::sin(1.0), 1e-15);
  // inside: yaw rate = k v and yaw accel = k a
  const PlanState mid = plan.at(0.5);
  EXPECT_NEAR(mid.yaw_rate, mid.speed, 1e-15);
  EXPECT_NEAR(mid.yaw_accel, mid.accel, 1e-15);
  EXPECT_EQ(mid.curvature, 1.0);
  EXPECT_TRUE(SpeedPlan().phases().empty());
  EXPECT_EQ(SpeedPlan().duration(), 0.0);
}

}  // namespace
}  // namespace ddmr
