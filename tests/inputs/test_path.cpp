// Paths: placement of lines, arcs and turns against their closed forms, poses along them,
// projection and circle intersection against analytic geometry, waypoint corners rounded by the
// tangent arc, the error messages, and the mirror image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "ddmr/inputs/path.hpp"

namespace ddmr {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SegmentSpec line(double l) {
  SegmentSpec s;
  s.kind = SegmentKind::line;
  s.length = l;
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

/// The message of the std::invalid_argument that f throws ("" if none).
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// ---- placement, length, end poses

TEST(Path, LineArcTurnLengthsAndEndPoses) {
  const Pose2 o{1.0, -2.0, 0.3};
  const Path p = path_from_segments(o, {line(2.0), arc(1.5, kPi / 2), turn(-kPi / 3), line(1.0)});
  ASSERT_EQ(p.segments().size(), 4u);
  // length = 2 + 1.5 pi/2 + 0 + 1 (turns add none); 1e-15 relative: one rounding per term
  EXPECT_NEAR(p.length(), 3.0 + 1.5 * kPi / 2, 1e-15 * 6);
  EXPECT_EQ(p.segments()[0].s_start, 0.0);
  EXPECT_EQ(p.segments()[1].s_start, 2.0);
  EXPECT_EQ(p.segments()[2].s_start, p.segments()[3].s_start);  // a turn has no length
  EXPECT_EQ(p.segments()[2].length, 0.0);
  EXPECT_EQ(p.segments()[1].curvature, 1.0 / 1.5);
  EXPECT_EQ(p.segments()[1].angle, kPi / 2);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(p.segments()[k].source, k);
  // closed form: line along 0.3, then the quarter arc: x1 + rho (sin(h + pi/2) - sin h), ...
  const double x1 = 1.0 + 2.0 * std::cos(0.3), y1 = -2.0 + 2.0 * std::sin(0.3);
  const double x2 = x1 + 1.5 * (std::sin(0.3 + kPi / 2) - std::sin(0.3));
  const double y2 = y1 - 1.5 * (std::cos(0.3 + kPi / 2) - std::cos(0.3));
  const double h3 = 0.3 + kPi / 2 - kPi / 3;
  const Pose2 e = p.end();
  // 1e-14: a few roundings of numbers of order 1 (two closed forms of the same point)
  EXPECT_NEAR(e.x, x2 + std::cos(h3), 1e-14);
  EXPECT_NEAR(e.y, y2 + std::sin(h3), 1e-14);
  EXPECT_NEAR(e.heading, h3, 1e-15);
  EXPECT_EQ(p.start().x, o.x);
  EXPECT_EQ(p.start().heading, o.heading);
  EXPECT_EQ(p.notes().size(), 0u);
}

TEST(Path, FullCirclesReturnToTheStart) {
  const Pose2 o{0.5, 0.25, -1.1};
  // one circle, four quarters, and three laps at once (|angle| > 2 pi is allowed)
  for (const auto& specs : {std::vector<SegmentSpec>{arc(2.0, 2 * kPi)},
                            std::vector<SegmentSpec>{arc(2.0, -kPi / 2), arc(2.0, -kPi / 2),
                                                     arc(2.0, -kPi / 2), arc(2.0, -kPi / 2)},
                            std::vector<SegmentSpec>{arc(0.7, 6 * kPi)},
                            std::vector<SegmentSpec>{turn(2 * kPi), turn(-4 * kPi)}}) {
    const Path p = path_from_segments(o, specs);
    const Pose2 e = p.end();
    // 1e-12: the closed form rounds sin/cos of angles up to 6 pi (a few 1e-16 each)
    EXPECT_NEAR(e.x, o.x, 1e-12);
    EXPECT_NEAR(e.y, o.y, 1e-12);
    EXPECT_NEAR(std::remainder(e.heading - o.heading, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(Path, PoseAtMatchesTheArcClosedFormAndTheTinyCurvatureLimit) {
  const Pose2 o{0.2, 0.1, 2.5};
  const double rho = 0.8, a = -4.0;
  const Path p = path_from_segments(o, {arc(rho, a)});
  const double k = -1.0 / rho;
  for (int i = 0; i <= 20; ++i) {
    const double u = p.length() * i / 20.0;
    double kappa = 0.0;
    const Pose2 q = p.pose_at(u, &kappa);
    // x = x0 + (sin(h0 + k u) - sin h0)/k, y = y0 - (cos(h0 + k u) - cos h0)/k; 1e-14: order-1
    // numbers, the two forms round differently
    EXPECT_NEAR(q.x, o.x + (std::sin(o.heading + k * u) - std::sin(o.heading)) / k, 1e-14);
    EXPECT_NEAR(q.y, o.y - (std::cos(o.heading + k * u) - std::cos(o.heading)) / k, 1e-14);
    EXPECT_NEAR(q.heading, o.heading + k * u, 1e-14);
    EXPECT_EQ(kappa, k);
  }
  // an arc of radius 1e9 m over 1 m differs from the line by u^2 k / 2 = 5e-10 sideways: the
  // naive form (sin(h + k u) - sin h)/k would lose ~1e-7 m to cancellation; the safe form keeps
  // the sideways offset to 1e-20
  const Path big = path_from_segments({0, 0, 0}, {arc(1e9, 1e-9)});
  const Pose2 e = big.end();
  EXPECT_NEAR(e.x, 1.0, 1e-16);
  EXPECT_NEAR(e.y, 0.5e-9, 1e-20);
}

TEST(Path, PoseAtIsContinuousInsideARunAndTakesTheLaterSegmentOnABoundary) {
  const Path p =
      path_from_segments({0, 0, 0}, {line(1.0), arc(0.5, kPi), line(0.5), arc(2.0, -1.0)});
  for (std::size_t i = 1; i < p.segments().size(); ++i) {
    const double s = p.segments()[i].s_start;
    double k_at = 0.0;
    const Pose2 before = p.pose_at(s - 1e-9), at = p.pose_at(s, &k_at), after = p.pose_at(s + 1e-9);
    // heading changes by at most |k| ds = 2 * 1e-9 over 1e-9 m (plus rounding of s, 1e-15)
    EXPECT_NEAR(before.heading, at.heading, 2.1e-9);
    EXPECT_NEAR(after.heading, at.heading, 2.1e-9);
    EXPECT_NEAR(before.x, at.x, 1.1e-9);
    EXPECT_NEAR(before.y, at.y, 1.1e-9);
    EXPECT_EQ(k_at, p.segments()[i].curvature);  // the later segment's curvature
  }
  // clamped outside [0, length]
  EXPECT_EQ(p.pose_at(-1.0).x, 0.0);
  EXPECT_EQ(p.pose_at(1e9).x, p.end().x);
}

TEST(Path, PoseAtATurnIsThePoseAfterIt) {
  const Path p =
      path_from_segments({0, 0, 0}, {line(1.0), turn(kPi / 2), turn(kPi / 4), line(1.0)});
  const Pose2 q = p.pose_at(1.0);
  EXPECT_EQ(q.x, 1.0);
  EXPECT_NEAR(q.heading, 3 * kPi / 4, 1e-15);  // one rounding of the sum
  const Path only_turn = path_from_segments({0, 0, 0.5}, {turn(1.0)});
  EXPECT_EQ(only_turn.length(), 0.0);
  EXPECT_EQ(only_turn.pose_at(0.0).heading, 1.5);
  EXPECT_EQ(only_turn.end().heading, 1.5);
}

TEST(Path, AnEmptyPathAndAPathOfTurnsOnlyAnswerEveryQuery) {
  const Path empty;
  EXPECT_EQ(empty.length(), 0.0);
  EXPECT_EQ(empty.end().x, 0.0);
  EXPECT_FALSE(empty.circle_intersection(1, 0, 1, 0).has_value());
  const Path turns = path_from_segments({1, 2, 0}, {turn(kPi / 2), turn(kPi / 2)});
  // no driven segment: the start point with the pose at s = 0 (after the turns: heading pi),
  // seen from 1 m east of it, that is 1 m behind
  const PathProjection r = turns.project({2, 2, 0.5}, 0, 0);
  EXPECT_EQ(r.s, 0.0);
  EXPECT_NEAR(r.along_track, -1.0, 1e-15);
  EXPECT_NEAR(r.cross_track, 0.0, 1e-15);
  EXPECT_NEAR(r.heading_error, 0.5 - kPi, 1e-15);
  EXPECT_FALSE(turns.circle_intersection(1, 2, 0.0, 0.0).has_value());
  EXPECT_NEAR(turns.end().heading, kPi, 1e-15);
}

// ---- projection

TEST(Path, ProjectionOfPointsAtKnownOffsetsFromALine) {
  const Pose2 o{1.0, 2.0, 0.3};
  const Path p = path_from_segments(o, {line(5.0)});
  const double c = std::cos(0.3), s = std::sin(0.3);
  for (const double u : {0.0, 1.0, 2.5, 5.0})
    for (const double d : {-0.7, -0.01, 0.0, 0.3, 2.0}) {
      // the point u along and d to the left (normal (-sin h, cos h))
      const Pose2 q{o.x + u * c - d * s, o.y + u * s + d * c, 0.3 + 0.2};
      const PathProjection r = p.project(q, 0.0, p.length());
      // 1e-14: coordinates of order 5, a dot product of two roundings
      EXPECT_NEAR(r.s, u, 1e-14);
      EXPECT_NEAR(r.cross_track, d, 1e-14);
      EXPECT_NEAR(r.heading_error, 0.2, 1e-15);
      EXPECT_NEAR(r.along_track, 0.0, 1e-14);
      EXPECT_EQ(r.segment, 0u);
    }
  // beyond the end: the end point, the lateral part as cross-track and the rest along the path
  const PathProjection r = p.project({o.x + 7 * c - 0.4 * s, o.y + 7 * s + 0.4 * c, 0.3}, 0, 5);
  EXPECT_NEAR(r.s, 5.0, 1e-15);
  EXPECT_NEAR(r.cross_track, 0.4, 1e-14);
  EXPECT_NEAR(r.along_track, 2.0, 1e-14);
}

TEST(Path, ProjectionOfPointsAtKnownOffsetsFromAnArc) {
  for (const double sign : {1.0, -1.0}) {
    const double rho = 2.0, a = sign * 1.5;
    const Pose2 o{-1.0, 0.5, 0.9};
    const Path p = path_from_segments(o, {line(1.0), arc(rho, a)});
    for (const double u : {0.2, 1.0, 2.9})
      for (const double d : {-0.5, 0.0, 0.25, 1.0}) {
        const Pose2 at = p.pose_at(1.0 + u);
        const Pose2 q{at.x - d * std::sin(at.heading), at.y + d * std::cos(at.heading),
                      at.heading + 3.0};
        const PathProjection r = p.project(q, 0.0, p.length());
        // 1e-14: order-3 coordinates rounded a few times
        EXPECT_NEAR(r.s, 1.0 + u, 1e-14) << sign << " " << u << " " << d;
        EXPECT_NEAR(r.cross_track, d, 1e-14);
        EXPECT_NEAR(r.heading_error, 3.0, 1e-14);
        EXPECT_EQ(r.segment, 1u);
      }
  }
}

TEST(Path, HeadingErrorIsWrappedToMinusPiPi) {
  const Path p = path_from_segments({0, 0, 0}, {line(1.0)});
  EXPECT_NEAR(p.project({0.5, 0, 3 * kPi / 2}, 0, 1).heading_error, -kPi / 2, 1e-15);
  EXPECT_EQ(p.project({0.5, 0, kPi}, 0, 1).heading_error, kPi);
  EXPECT_EQ(p.project({0.5, 0, -kPi}, 0, 1).heading_error, kPi);  // -pi is not in (-pi, pi]
  EXPECT_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2 * kPi, 1e-15);
}

TEST(Path, TheWindowSelectsTheBranchOfAFigureEight) {
  // line r along 45 deg, 270 deg left, 2 r back through the origin along -45 deg, 270 deg right,
  // r back to the origin: the path crosses itself at the origin (s = 0, s_x, s_end)
  const double r = 1.0, c = std::sqrt(0.5);
  const Path p = path_from_segments(
      {0, 0, kPi / 4}, {line(r), arc(r, 1.5 * kPi), line(2 * r), arc(r, -1.5 * kPi), line(r)});
  const double s_x = r + 1.5 * kPi * r + r;
  const Pose2 at_x = p.pose_at(s_x);
  EXPECT_NEAR(at_x.x, 0.0, 1e-14);  // 1e-14: the closed-form placement of order-1 numbers
  EXPECT_NEAR(at_x.y, 0.0, 1e-14);
  const Pose2 end = p.end();
  EXPECT_NEAR(end.x, 0.0, 1e-14);
  EXPECT_NEAR(end.y, 0.0, 1e-14);
  const Pose2 q{0.0, 0.01, 0.0};
  // near the start: the first line (direction (c, c), left normal (-c, c))
  const PathProjection a = p.project(q, 0.0, 1.0);
  EXPECT_EQ(a.segment, 0u);
  EXPECT_NEAR(a.s, 0.01 * c, 1e-15);
  EXPECT_NEAR(a.cross_track, 0.01 * c, 1e-15);
  // around the crossing: the middle line (direction (c, -c), left normal (c, c))
  const PathProjection b = p.project(q, s_x - 0.5, s_x + 0.5);
  EXPECT_EQ(b.segment, 2u);
  EXPECT_NEAR(b.s, s_x - 0.01 * c, 1e-14);
  EXPECT_NEAR(b.cross_track, 0.01 * c, 1e-14);
  // near the end: the last line, which ends at the origin; q lies 0.01 c beyond its end
  const PathProjection e = p.project(q, p.length() - 0.5, p.length());
  EXPECT_EQ(e.segment, 4u);
  EXPECT_NEAR(e.s, p.length(), 1e-14);
  EXPECT_NEAR(e.along_track, 0.01 * c, 1e-14);
  EXPECT_NEAR(e.cross_track, 0.01 * c, 1e-14);
  // the window's end where the nearest point would be outside it
  const PathProjection w = p.project(q, 0.5, 0.7);
  EXPECT_NEAR(w.s, 0.5, 1e-15);
}

// ---- circle intersection

TEST(Path, CircleIntersectionOnACircleFollowsTheChord) {
  for (const double rho : {0.3, 2.0, 50.0})
    for (const double L : {1e-3, 0.1, 0.5})
      for (const double s0 : {0.0, 1.3, 3.0 * rho * kPi}) {
        if (L >= 2 * rho) continue;
        const Pose2 o{0.4, -0.3, 0.7};
        const Path p = path_from_segments(o, {arc(rho, 4 * kPi)});
        const Pose2 q = p.pose_at(s0);
        const std::optional<double> s = p.circle_intersection(q.x, q.y, L, s0);
        ASSERT_TRUE(s.has_value());
        // chord L on a circle of radius rho: s - s0 = 2 rho asin(L / (2 rho)); 1e-14 relative to
        // the path's scale (s0 up to 3 pi rho)
        EXPECT_NEAR(*s - s0, 2 * rho * std::asin(L / (2 * rho)), 1e-14 * (s0 + rho));
        // the carrot seen from the robot: pure pursuit's curvature 2 y / L^2 is 1 / rho
        const Pose2 g = p.pose_at(*s);
        const double dx = g.x - q.x, dy = g.y - q.y;
        const double y_local = -std::sin(q.heading) * dx + std::cos(q.heading) * dy;
        // 1e-12, or what the rounding of the two world points allows: each is off by ~eps times
        // its distance from the start pose (about s0 + rho), which moves y_local = L^2 / (2 rho)
        // by that much
        const double eps = std::numeric_limits<double>::epsilon();
        const double tol = std::max(1e-12, 8 * eps * (s0 + rho + 1) / (L * L / (2 * rho)));
        EXPECT_NEAR(2 * y_local / (L * L) * rho, 1.0, tol) << rho << " " << L << " " << s0;
        EXPECT_NEAR(std::hypot(dx, dy), L, 1e-14 * (1 + rho));
      }
}

TEST(Path, CircleIntersectionWithALine) {
  const double h0 = 0.4;
  const Path p = path_from_segments({1, 1, h0}, {line(10.0)});
  // the centre 2 along and 0.3 to the right of the line
  const double cx = 1 + 2 * std::cos(h0) + 0.3 * std::sin(h0);
  const double cy = 1 + 2 * std::sin(h0) - 0.3 * std::cos(h0);
  const double half = std::sqrt(0.5 * 0.5 - 0.3 * 0.3);  // = 0.4
  // 1e-14: coordinates of order 3 through a quadratic
  EXPECT_NEAR(*p.circle_intersection(cx, cy, 0.5, 0.0), 2 - half, 1e-14);
  EXPECT_NEAR(*p.circle_intersection(cx, cy, 0.5, 1.7), 2 + half, 1e-14);
  EXPECT_FALSE(p.circle_intersection(cx, cy, 0.5, 2.5).has_value());   // past both roots
  EXPECT_FALSE(p.circle_intersection(cx, cy, 0.2, 0.0).has_value());   // the circle misses
  EXPECT_FALSE(p.circle_intersection(cx, cy, 20.0, 0.0).has_value());  // the path ends first
  // tangent: one root at the foot
  EXPECT_NEAR(*p.circle_intersection(cx, cy, 0.3, 0.0), 2.0, 1e-7);  // sqrt of a rounding: 1e-7
}

TEST(Path, CircleIntersectionAtASegmentJointAndAcrossTurns) {
  const Path p = path_from_segments({0, 0, 0}, {line(1.0), turn(kPi / 2), arc(1.0, kPi / 2)});
  // the joint (1, 0) is at distance 1 from (0, 0): found on the line at s = 1
  EXPECT_NEAR(*p.circle_intersection(0.0, 0.0, 1.0, 0.0), 1.0, 1e-15);
  // from s = 1 on, the arc (centre (0, 0), radius 1) lies entirely at distance 1: s = 1
  EXPECT_NEAR(*p.circle_intersection(0.0, 0.0, 1.0, 1.0), 1.0, 1e-15);
  // a point on the arc at s = 1 + pi/4 seen from (1, 0): chord sqrt(2 - sqrt 2)
  const double chord = std::sqrt(2.0 - std::sqrt(2.0));
  EXPECT_NEAR(*p.circle_intersection(1.0, 0.0, chord, 1.0 + 1e-9), 1.0 + kPi / 4, 1e-14);
  EXPECT_FALSE(p.circle_intersection(0.0, 0.0, -1.0, 0.0).has_value());
}

TEST(Path, ProjectionAndIntersectionStayExactOnAnArcOfHugeRadius) {
  // radius 1e7 m over 10 m: the centre is 1e7 m away, so the closed forms through it lose ~1e-9 m;
  // the Newton polish on the segment's own closed form brings them back to rounding
  const double rho = 1e7;
  const Path p = path_from_segments({3, 4, 0.2}, {arc(rho, 1e-6)});
  const Pose2 at = p.pose_at(5.0);
  const double d = 0.3;
  const Pose2 q{at.x - d * std::sin(at.heading), at.y + d * std::cos(at.heading), at.heading};
  const PathProjection r = p.project(q, 0.0, p.length());
  // 1e-13: order-5 coordinates, a few roundings (against 1e-9 without the polish)
  EXPECT_NEAR(r.s, 5.0, 1e-13);
  EXPECT_NEAR(r.cross_track, d, 1e-13);
  const std::optional<double> s = p.circle_intersection(at.x, at.y, 0.5, 5.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(*s - 5.0, 2 * rho * std::asin(0.5 / (2 * rho)), 1e-13);
}

// ---- waypoints

TEST(Path, WaypointCornersAreRoundedByTheTangentArc) {
  const double rho = 1.0;
  const Path p = path_from_waypoints({0, 0, 0}, {{4, 0}, {4, 3}, {0, 3}}, rho);
  ASSERT_EQ(p.segments().size(), 5u);  // line, arc, line, arc, line
  EXPECT_TRUE(p.notes().empty());
  // t = rho tan(90 deg / 2) = 1: the arcs run (3, 0) -> (4, 1) and (4, 2) -> (3, 3)
  const PathSegment& a1 = p.segments()[1];
  const PathSegment& a2 = p.segments()[3];
  EXPECT_EQ(a1.kind, SegmentKind::arc);
  EXPECT_NEAR(a1.start.x, 3.0, 1e-15);
  EXPECT_NEAR(a1.start.y, 0.0, 1e-15);
  EXPECT_NEAR(a1.angle, kPi / 2, 1e-15);
  EXPECT_EQ(a1.curvature, 1.0);
  EXPECT_EQ(a1.source, 0);
  const Pose2 e1 = pose_along(a1, a1.length);
  // 1e-15: order-1 coordinates, one closed form
  EXPECT_NEAR(e1.x, 4.0, 1e-15);
  EXPECT_NEAR(e1.y, 1.0, 1e-15);
  EXPECT_NEAR(p.segments()[2].start.y, 1.0, 1e-15);
  EXPECT_NEAR(a2.start.x, 4.0, 1e-15);
  EXPECT_NEAR(a2.start.y, 2.0, 1e-15);
  EXPECT_EQ(a2.source, 1);
  // total = sum of sides - 2 t per corner + rho delta per corner
  EXPECT_NEAR(p.length(), (4 + 3 + 4) - 2 * 2 * 1.0 + 2 * rho * kPi / 2, 1e-14);
  const Pose2 e = p.end();
  EXPECT_NEAR(e.x, 0.0, 1e-15);
  EXPECT_NEAR(e.y, 3.0, 1e-15);
  EXPECT_NEAR(e.heading, kPi, 1e-15);
}

TEST(Path, WaypointCornerOfAnyAngleKeepsTheHeadingContinuous) {
  // a right turn of 120 deg at (3, 0) towards (3 + 2 cos(-120 deg), 2 sin(-120 deg)), then west
  const double d1 = -2 * kPi / 3;
  const std::vector<std::array<double, 2>> pts = {{3, 0},
                                                  {3 + 2 * std::cos(d1), 2 * std::sin(d1)},
                                                  {3 + 2 * std::cos(d1) - 3, 2 * std::sin(d1)}};
  const double rho = 0.4;
  const Path p = path_from_waypoints({0, 0, 0}, pts, rho);
  // corner 2: from direction -120 deg to 180 deg: a right turn of 60 deg
  const double d2 = -kPi / 3;
  const double t1 = rho * std::tan(std::abs(d1) / 2), t2 = rho * std::tan(std::abs(d2) / 2);
  EXPECT_NEAR(p.length(), 3 + 2 + 3 - 2 * t1 - 2 * t2 + rho * (std::abs(d1) + std::abs(d2)), 1e-14);
  EXPECT_NEAR(p.segments()[1].angle, d1, 1e-15);
  EXPECT_NEAR(p.segments()[3].angle, d2, 1e-14);
  // the heading inside the run: continuous (steps of at most |k| ds)
  const int n = 4000;
  for (int i = 1; i <= n; ++i) {
    const double s0 = p.length() * (i - 1) / n, s1 = p.length() * i / n;
    const Pose2 a = p.pose_at(s0), b = p.pose_at(s1);
    EXPECT_LE(std::abs(b.heading - a.heading), (s1 - s0) / rho + 1e-12);
    EXPECT_LE(std::hypot(b.x - a.x, b.y - a.y), (s1 - s0) + 1e-12);
  }
  EXPECT_NEAR(p.end().x, pts[2][0], 1e-14);
  EXPECT_NEAR(p.end().y, pts[2][1], 1e-14);
}

TEST(Path, WaypointsDropTheStartAndNeedNoArcOnAStraightLine) {
  const Path p = path_from_waypoints({1, 1, 0}, {{1, 1 + 1e-10}, {3, 1}, {5, 1}}, 0.5);
  ASSERT_EQ(p.segments().size(), 2u);
  EXPECT_EQ(p.segments()[0].kind, SegmentKind::line);
  EXPECT_EQ(p.segments()[1].kind, SegmentKind::line);
  EXPECT_EQ(p.segments()[0].source, 1);
  EXPECT_EQ(p.segments()[1].source, 2);
  EXPECT_EQ(p.length(), 4.0);
  EXPECT_TRUE(p.notes().empty());
}

TEST(Path, HeadingJumpsBecomeTurnsInPlaceWithNotes) {
  // the first waypoint off the start heading: a turn at the start
  const Path a = path_from_waypoints({0, 0, 0}, {{0, 2}, {1, 2}}, 0.0);
  ASSERT_EQ(a.segments().size(), 4u);  // turn, line, turn, line
  EXPECT_EQ(a.segments()[0].kind, SegmentKind::turn);
  EXPECT_NEAR(a.segments()[0].angle, kPi / 2, 1e-15);
  EXPECT_EQ(a.segments()[0].source, -1);
  EXPECT_EQ(a.segments()[2].kind, SegmentKind::turn);
  EXPECT_NEAR(a.segments()[2].angle, -kPi / 2, 1e-15);
  EXPECT_EQ(a.start().heading, 0.0);
  ASSERT_EQ(a.notes().size(), 2u);
  EXPECT_EQ(a.notes()[0], "waypoint 0: 90 deg off the start heading: a turn in place at the start");
  EXPECT_EQ(a.notes()[1], "waypoint 0: a 90 deg corner with corner_radius 0: a turn in place");
  EXPECT_EQ(a.length(), 3.0);
  // a reversal cannot be rounded
  const Path b = path_from_waypoints({0, 0, 0}, {{4, 0}, {1, 0}}, 0.5);
  ASSERT_EQ(b.segments().size(), 3u);
  EXPECT_EQ(b.segments()[1].kind, SegmentKind::turn);
  EXPECT_NEAR(std::abs(b.segments()[1].angle), kPi, 1e-15);
  ASSERT_EQ(b.notes().size(), 1u);
  EXPECT_EQ(b.notes()[0], "waypoint 0: a 180 deg reversal cannot be rounded: a turn in place");
  EXPECT_NEAR(b.end().x, 1.0, 1e-15);
  EXPECT_EQ(b.length(), 7.0);
}

TEST(Path, WaypointErrors) {
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{4, 0}, {4, 1}, {0, 1}}, 1.0);
            }),
            "waypoint 1: the rounded corners do not fit in the 1 m side from waypoint 0 to "
            "waypoint 1: tangent lengths 1 + 1 = 2 m; expected corner_radius <= 0.5 m, got 1");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1, 0}, {1, 2}}, 2.0);
            }),
            "waypoint 0: the rounded corners do not fit in the 1 m side from the start to "
            "waypoint 0: tangent lengths 0 + 2 = 2 m; expected corner_radius <= 1 m, got 2");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1, 0}, {1, 0}}, 0.0);
            }),
            "waypoint 1: repeats waypoint 0; expected a point more than 1e-09 m away, got (1, 0), "
            "0 m away");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1, 0}}, -0.1);
            }),
            "corner_radius must be >= 0 and finite; expected >= 0 m, got -0.1");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1, 0}}, kNaN);
            }),
            "corner_radius must be >= 0 and finite; expected >= 0 m, got nan");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {}, 0.0);
            }),
            "waypoints: need a point away from the start; expected at least one waypoint more "
            "than 1e-09 m from (0, 0), got none");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{0, 0}}, 0.0);
            }),
            "waypoints: need a point away from the start; expected at least one waypoint more "
            "than 1e-09 m from (0, 0), got only the start");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1, 0}, {kNaN, 0}}, 0.0);
            }),
            "waypoint 1: coordinates must be finite; expected finite x, y m, got nan, 0");
  EXPECT_EQ(message_of([] {
              path_from_waypoints({0, 0, 0}, {{1e308, 0}, {-1e308, 0}}, 0.0);
            }),
            "waypoint 1: too far from the point before; expected a finite distance, got "
            "(-1e+308, 0) after (1e+308, 0)");
  // a corner exactly fitting its side is fine: t = 1 on a side of 1
  EXPECT_NO_THROW(path_from_waypoints({0, 0, 0}, {{1, 0}, {1, 2}}, 1.0));
}

TEST(Path, SegmentErrors) {
  const Pose2 o{0, 0, 0};
  EXPECT_EQ(message_of([&] {
              path_from_segments(o, {line(1), line(-1)});
            }),
            "segment 1: length must be > 0; expected > 0 m, got -1");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {line(0)}); }),
            "segment 0: length must be > 0; expected > 0 m, got 0");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {line(kNaN)}); }),
            "segment 0: length missing; expected a length > 0 m, got none");
  EXPECT_EQ(message_of([&] {
              path_from_segments(o, {line(1), line(1), arc(-1, 1)});
            }),
            "segment 2: radius must be > 0; expected > 0 m, got -1");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {arc(1, 0)}); }),
            "segment 0: angle must be != 0; expected a signed angle != 0 rad, got 0");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {arc(1, kNaN)}); }),
            "segment 0: angle missing; expected a signed angle != 0 rad, got none");
  EXPECT_EQ(
      message_of([&] { path_from_segments(o, {arc(std::numeric_limits<double>::infinity(), 1)}); }),
      "segment 0: radius must be finite; expected a radius > 0 m, got inf");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {turn(0)}); }),
            "segment 0: angle must be != 0; expected a signed angle != 0 rad, got 0");
  SegmentSpec odd = line(1);
  odd.angle = 0.5;
  EXPECT_EQ(message_of([&] { path_from_segments(o, {odd}); }),
            "segment 0: a line has no angle; expected none, got 0.5");
  EXPECT_EQ(message_of([&] { path_from_segments(o, {arc(1e300, 1e300)}); }),
            "segment 0: radius * |angle| must be a finite length > 0; expected a finite length > "
            "0 m, got inf");
}

// ---- mirror image

TEST(Path, MirroredReflectsAboutTheStartFrame) {
  const Pose2 o{1.0, 2.0, 0.7};
  const Path p = path_from_waypoints(o, {{3, 2.5}, {4, 5}, {1, 6}, {0, 3}}, 0.3);
  const Path m = p.mirrored();
  ASSERT_EQ(m.segments().size(), p.segments().size());
  EXPECT_EQ(m.length(), p.length());
  EXPECT_EQ(m.notes(), p.notes());
  const double c = std::cos(o.heading), s = std::sin(o.heading);
  for (int i = 0; i <= 200; ++i) {
    const double si = p.length() * i / 200;
    double kp = 0, km = 0;
    const Pose2 a = p.pose_at(si, &kp), b = m.pose_at(si, &km);
    // a in the start frame, y flipped, back to the world
    const double lx = c * (a.x - o.x) + s * (a.y - o.y), ly = -s * (a.x - o.x) + c * (a.y - o.y);
    // 1e-14: order-5 coordinates through two rotations
    EXPECT_NEAR(b.x, o.x + c * lx + s * ly, 1e-14);
    EXPECT_NEAR(b.y, o.y + s * lx - c * ly, 1e-14);
    EXPECT_NEAR(b.heading, 2 * o.heading - a.heading, 1e-14);
    EXPECT_EQ(km, -kp);
  }
  // with the start heading 0, the mirror of a path is the path of the negated angles
  const Path q = path_from_segments({0, 0, 0}, {line(1), arc(0.5, 1.2), turn(-0.4), arc(2, -0.3)});
  const Path qm = path_from_segments({0, 0, 0}, {line(1), arc(0.5, -1.2), turn(0.4), arc(2, 0.3)});
  EXPECT_NEAR(q.mirrored().end().x, qm.end().x, 1e-15);
  EXPECT_NEAR(q.mirrored().end().y, qm.end().y, 1e-15);
  EXPECT_NEAR(q.mirrored().end().heading, qm.end().heading, 1e-15);
}

}  // namespace
}  // namespace ddmr
