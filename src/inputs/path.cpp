// Paths of lines, arcs and turns in place: placement, poses along them, projection of a point,
// intersection with a circle, and waypoint polylines with rounded corners (docs/paths.md).
//
// (start pose, segment specs | waypoints) => (placed segments); (path, point) => (s, errors)
#include "ddmr/inputs/path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "ddmr/base/text.hpp"

namespace ddmr {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// sin(z) / z, with its limit 1 at z = 0 (the series to z^2 below 1e-4: the next term, z^4/120,
/// is below 1e-18).
double sinc(double z) {
  if (std::abs(z) < 1e-4) return 1.0 - z * z / 6.0;
  return std::sin(z) / z;
}

/// The heading at the point of a circle seen from the centre in direction `phi`, driven with the
/// sign of curvature `k`: the centre is on the left (k > 0) or on the right (k < 0).
double heading_from_radial(double phi, double k) { return k > 0.0 ? phi + kPi / 2 : phi - kPi / 2; }

/// Centre of an arc segment: the start point plus 1/k along the left normal.
std::array<double, 2> arc_center(const PathSegment& seg) {
  const double r = 1.0 / seg.curvature;
  return {seg.start.x - r * std::sin(seg.start.heading),
          seg.start.y + r * std::cos(seg.start.heading)};
}

/// The smallest arc parameter u in [lo, hi] at which an arc segment has heading `theta`
/// (mod 2 pi: an arc of several laps has one per lap), or nullopt.
std::optional<double> arc_param_at_heading(const PathSegment& seg, double theta, double lo,
                                           double hi) {
  const double k = seg.curvature;
  const double lap = kTwoPi / std::abs(k);  // arc length of one full circle
  // the turned angle from the start in (-pi, pi], in the driving sense
  const double m = wrap_angle(k > 0.0 ? theta - seg.start.heading : seg.start.heading - theta);
  const double ub = m / std::abs(k);
  double u = ub + std::ceil((lo - ub) / lap) * lap;
  if (u < lo) u += lap;  // rounding of the ceil
  if (u > hi) return std::nullopt;
  return u;
}

/// Newton steps on f(u) = 0 from u (at most 3, each kept only if it is small, lowers |f| and
/// stays in [lo, hi]): they take the closed forms, which go through the arc's centre (far away
/// for a large radius), to the precision of the segment's own closed form pose_along. Steps are
/// bounded by 1e-6 (1 + length): a correction of rounding, never a jump to another root.
template <class F>
double polish(const F& f_and_df, double u, double lo, double hi, double length) {
  auto [f, df] = f_and_df(u);
  for (int it = 0; it < 3 && f != 0.0 && df != 0.0; ++it) {
    const double step = f / df;
    if (!(std::abs(step) <= 1e-6 * (1.0 + length))) break;
    const double next = u - step;
    if (!(next >= lo && next <= hi)) break;
    const auto [fn, dfn] = f_and_df(next);
    if (!(std::abs(fn) < std::abs(f))) break;
    u = next;
    f = fn;
    df = dfn;
  }
  return u;
}

std::string deg_text(double rad) { return fmt::format("{:g}", std::abs(rad) * 180.0 / kPi); }

/// A length for a message, to 6 significant digits (tan(pi/4) = 0.9999999999999999 reads 1).
std::string len_text(double v) { return fmt::format("{:.6g}", v); }

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace

double wrap_angle(double a) {
  // inside (-pi, pi] already: itself (what remainder() returns there, without its cost)
  if (a > -kPi && a <= kPi) return a;
  // (-pi, pi]: remainder() gives [-pi, pi]; -pi maps to pi
  double w = std::remainder(a, kTwoPi);
  if (w <= -kPi) w += kTwoPi;
  return w;
}

Pose2 pose_along(const PathSegment& seg, double u) {
  if (seg.kind == SegmentKind::turn)
    return {seg.start.x, seg.start.y, seg.start.heading + (u > 0.0 ? seg.angle : 0.0)};
  // line (k = 0) and arc alike, in the form safe for tiny k u:
  //   sin(h0 + k u) - sin h0 = 2 cos(h0 + k u/2) sin(k u/2)
  //   cos(h0 + k u) - cos h0 = -2 sin(h0 + k u/2) sin(k u/2)
  // so x = x0 + u cos(h0 + k u/2) sinc(k u/2), y = y0 + u sin(h0 + k u/2) sinc(k u/2)
  if (seg.kind == SegmentKind::line && !std::isnan(seg.cos_start)) {
    // k = 0: x = x0 + u cos h0, y = y0 + u sin h0 (the same values as below with half = 0)
    return {seg.start.x + u * seg.cos_start, seg.start.y + u * seg.sin_start, seg.start.heading};
  }
  const double k = seg.kind == SegmentKind::arc ? seg.curvature : 0.0;
  const double half = 0.5 * k * u;
  const double mid = seg.start.heading + half;
  const double chord = u * sinc(half);
  return {seg.start.x + chord * std::cos(mid), seg.start.y + chord * std::sin(mid),
          seg.start.heading + k * u};
}

namespace {

/// The first segment that can reach s: the last one starting strictly before s (the ones before
/// it end at or before its start), or 0.
std::size_t first_reaching(const std::vector<PathSegment>& segs, double s) {
  const auto it =
      std::lower_bound(segs.begin(), segs.end(), s,
                       [](const PathSegment& seg, double v) { return seg.s_start < v; });
  return it == segs.begin() ? 0 : static_cast<std::size_t>(it - segs.begin()) - 1;
}

}  // namespace

Path::Path(std::vector<PathSegment> segments, std::vector<std::string> notes)
    : segments_(std::move(segments)), notes_(std::move(notes)) {
  double s = 0.0;
  for (PathSegment& seg : segments_) {
    seg.s_start = s;
    s += seg.length;
    seg.cos_start = std::cos(seg.start.heading);
    seg.sin_start = std::sin(seg.start.heading);
  }
}


Pose2 Path::start() const { return segments_.empty() ? Pose2{} : segments_.front().start; }

Pose2 Path::end() const {
  if (segments_.empty()) return Pose2{};
  const PathSegment& last = segments_.back();
  return last.kind == SegmentKind::turn ? pose_along(last, 1.0) : pose_along(last, last.length);
}

Pose2 Path::pose_at(double s, double* curvature) const {
  if (curvature) *curvature = 0.0;
  if (segments_.empty()) return Pose2{};
  s = std::clamp(s, 0.0, length());
  // the last segment starting at or before s: on a boundary the later one, after any turns there
  const auto it =
      std::upper_bound(segments_.begin(), segments_.end(), s,
                       [](double v, const PathSegment& seg) { return v < seg.s_start; });
  const PathSegment& seg = *(it - 1);
  if (curvature && seg.kind == SegmentKind::arc) *curvature = seg.curvature;
  if (seg.kind == SegmentKind::turn) return pose_along(seg, 1.0);
  return pose_along(seg, std::min(s - seg.s_start, seg.length));
}

PathProjection Path::project(const Pose2& p, double s_lo, double s_hi) const {
  PathProjection best;
  const double total = length();
  s_lo = std::clamp(s_lo, 0.0, total);
  s_hi = std::clamp(s_hi, s_lo, total);
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = first_reaching(segments_, s_lo); i < segments_.size(); ++i) {
    const PathSegment& seg = segments_[i];
    if (seg.s_start > s_hi) break;
    if (seg.kind == SegmentKind::turn || seg.length <= 0.0) continue;
    if (seg.s_start + seg.length < s_lo) continue;
    const double lo = std::max(0.0, s_lo - seg.s_start);
    const double hi = std::min(seg.length, s_hi - seg.s_start);
    // the candidates: the window's ends and the interior stationary points
    double cand[3];
    int nc = 0;
    if (seg.kind == SegmentKind::line) {
      // u* = (p - p0) . t, clamped to the window
      double tx = 0.0, ty = 0.0;
      start_direction(seg, tx, ty);
      const double u = (p.x - seg.start.x) * tx + (p.y - seg.start.y) * ty;
      cand[nc++] = std::clamp(u, lo, hi);
    } else {
      // the point of the circle nearest to p lies on the ray from the centre through p
      const auto c = arc_center(seg);
      const double phi = std::atan2(p.y - c[1], p.x - c[0]);
      if (const auto u =
              arc_param_at_heading(seg, heading_from_radial(phi, seg.curvature), lo, hi)) {
        // g(u) = (P(u) - p) . T(u) = 0, g' = 1 + k (P(u) - p) . N(u)
        const double k = seg.curvature;
        cand[nc++] = polish(
            [&](double v) {
              const Pose2 q = pose_along(seg, v);
              const double dx = q.x - p.x, dy = q.y - p.y;
              const double ch = std::cos(q.heading), sh = std::sin(q.heading);
              return std::pair{dx * ch + dy * sh, 1.0 + k * (-dx * sh + dy * ch)};
            },
            *u, lo, hi, seg.length);
      }
      cand[nc++] = lo;
      cand[nc++] = hi;
    }
    for (int j = 0; j < nc; ++j) {
      const double u = cand[j];
      const Pose2 q = pose_along(seg, u);
      const double dx = p.x - q.x, dy = p.y - q.y;
      const double d2 = dx * dx + dy * dy;
      if (!(d2 < best_d2)) continue;
      best_d2 = d2;
      best.s = seg.s_start + u;
      best.segment = i;
      best.heading_error = wrap_angle(p.heading - q.heading);
      // signed lateral offset: (p - q) . n, n = (-sin h, cos h) the left normal (a line's h: its
      // start heading)
      double ch = 0.0, sh = 0.0;
      if (seg.kind == SegmentKind::line) {
        start_direction(seg, ch, sh);
      } else {
        ch = std::cos(q.heading);
        sh = std::sin(q.heading);
      }
      const double nx = -sh, ny = ch;
      best.cross_track = dx * nx + dy * ny;
      best.along_track = dx * ny - dy * nx;
    }
  }
  if (best_d2 == std::numeric_limits<double>::infinity()) {
    // no driven segment (a path of turns only): the start point
    const Pose2 q = pose_at(0.0);
    best.s = 0.0;
    best.segment = 0;
    best.heading_error = wrap_angle(p.heading - q.heading);
    const double dx = p.x - q.x, dy = p.y - q.y;
    best.cross_track = -dx * std::sin(q.heading) + dy * std::cos(q.heading);
    best.along_track = dx * std::cos(q.heading) + dy * std::sin(q.heading);
  }
  return best;
}

namespace {

/// The smallest root u in [lo, hi] of |p0 + u t - q| = r on a line, or nullopt.
std::optional<double> line_circle(const PathSegment& seg, double x, double y, double r, double lo,
                                  double hi) {
  double tx = 0.0, ty = 0.0;
  start_direction(seg, tx, ty);
  const double wx = seg.start.x - x, wy = seg.start.y - y;
  // u^2 + 2 b u + c = 0, b = w . t, c = |w|^2 - r^2; discriminant b^2 - c = r^2 - h^2 with h the
  // distance of q from the line (w x t), factored to avoid cancellation
  const double b = wx * tx + wy * ty;
  const double h = std::abs(wx * ty - wy * tx);
  const double disc = (r - h) * (r + h);
  if (disc < 0.0) return std::nullopt;
  const double w = std::hypot(wx, wy);
  const double c = (w - r) * (w + r);
  const double sq = std::sqrt(disc);
  // the stable pair: q = -(b + sign(b) sqrt(disc)), roots q and c / q
  const double qq = -(b + std::copysign(sq, b));
  double u1 = qq, u2 = qq != 0.0 ? c / qq : 0.0;
  if (u1 > u2) std::swap(u1, u2);
  for (const double u : {u1, u2})
    if (u >= lo && u <= hi) return u;
  return std::nullopt;
}

/// The smallest root u in [lo, hi] of |arc(u) - q| = r on an arc, or nullopt.
std::optional<double> arc_circle(const PathSegment& seg, double x, double y, double r, double lo,
                                 double hi) {
  const auto c = arc_center(seg);
  const double rho = 1.0 / std::abs(seg.curvature);
  const double d = std::hypot(x - c[0], y - c[1]);
  if (d == 0.0) {
    // q at the centre: every point or none
    if (r == rho) return std::max(lo, 0.0);
    return std::nullopt;
  }
  // the triangle (centre, q, intersection) with sides d, rho, r; the angle gamma at the centre,
  // from the half-angle form tan^2(gamma/2) = (r - (d - rho))(r + (d - rho)) / ((d + rho - r)(d +
  // rho + r)) (no cancellation when d ~ rho and r is small, as for a robot on the path)
  const double e = d - rho;
  const double a1 = r - e, a2 = r + e, b1 = (d + rho) - r, b2 = d + rho + r;
  if (a1 < 0.0 || a2 < 0.0 || b1 < 0.0) return std::nullopt;
  const double gamma = 2.0 * std::atan2(std::sqrt(a1 * a2), std::sqrt(b1 * b2));
  const double phi = std::atan2(y - c[1], x - c[0]);
  std::optional<double> best;
  for (const double sgn : {-1.0, 1.0}) {
    const auto u =
        arc_param_at_heading(seg, heading_from_radial(phi + sgn * gamma, seg.curvature), lo, hi);
    if (u && (!best || *u < *best)) best = u;
  }
  if (!best) return best;
  // f(u) = |P(u) - q|^2 - r^2 = 0, f' = 2 (P(u) - q) . T(u)
  return polish(
      [&](double v) {
        const Pose2 pt = pose_along(seg, v);
        const double dx = pt.x - x, dy = pt.y - y;
        const double dist = std::hypot(dx, dy);
        return std::pair{(dist - r) * (dist + r),
                         2.0 * (dx * std::cos(pt.heading) + dy * std::sin(pt.heading))};
      },
      *best, lo, hi, seg.length);
}

}  // namespace

std::optional<double> Path::circle_intersection(double x, double y, double radius,
                                                double s_from) const {
  if (!(radius >= 0.0) || !std::isfinite(radius) || !std::isfinite(x) || !std::isfinite(y))
    return std::nullopt;
  if (std::isnan(s_from)) return std::nullopt;
  s_from = std::max(s_from, 0.0);
  for (std::size_t i = first_reaching(segments_, s_from); i < segments_.size(); ++i) {
    const PathSegment& seg = segments_[i];
    if (seg.kind == SegmentKind::turn || seg.length <= 0.0) continue;
    const double s_end = seg.s_start + seg.length;
    if (s_end < s_from) continue;
    // a root on a boundary between segments may fall a rounding error outside both: let each
    // segment reach a little past its ends, except where s_from cuts it
    const double slack = 1e-12 * std::max(1.0, seg.length);
    const double lo = s_from > seg.s_start ? s_from - seg.s_start : -slack;
    const double hi = seg.length + slack;
    const std::optional<double> u = seg.kind == SegmentKind::line
                                        ? line_circle(seg, x, y, radius, lo, hi)
                                        : arc_circle(seg, x, y, radius, lo, hi);
    if (u) return std::clamp(seg.s_start + std::clamp(*u, 0.0, seg.length), s_from, length());
  }
  return std::nullopt;
}

Path Path::mirrored() const {
  // reflection about the line through the start point at the start heading h0:
  //   p' = p0 + M (p - p0), M = [[cos 2h0, sin 2h0], [sin 2h0, -cos 2h0]];  h' = 2 h0 - h
  const Pose2 o = start();
  const double c2 = std::cos(2.0 * o.heading), s2 = std::sin(2.0 * o.heading);
  std::vector<PathSegment> segs = segments_;
  for (PathSegment& seg : segs) {
    const double dx = seg.start.x - o.x, dy = seg.start.y - o.y;
    seg.start.x = o.x + (c2 * dx + s2 * dy);
    seg.start.y = o.y + (s2 * dx - c2 * dy);
    seg.start.heading = 2.0 * o.heading - seg.start.heading;
    seg.curvature = -seg.curvature;
    seg.angle = -seg.angle;
  }
  return Path(std::move(segs), notes_);
}

Path path_from_segments(const Pose2& start, const std::vector<SegmentSpec>& specs) {
  using text::num_text;
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.heading))
    fail(fmt::format("start pose must be finite; expected finite x, y, heading, got {}, {}, {}",
                     num_text(start.x), num_text(start.y), num_text(start.heading)));
  std::vector<PathSegment> segs;
  Pose2 at = start;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const SegmentSpec& sp = specs[k];
    const std::string where = fmt::format("segment {}", k);
    const auto need = [&](const char* name, double v, const char* expected) {
      if (std::isnan(v))
        fail(fmt::format("{}: {} missing; expected {}, got none", where, name, expected));
      if (!std::isfinite(v))
        fail(fmt::format("{}: {} must be finite; expected {}, got {}", where, name, expected,
                         num_text(v)));
    };
    const auto unused = [&](const char* name, double v, const char* kind) {
      if (!std::isnan(v))
        fail(fmt::format("{}: a {} has no {}; expected none, got {}", where, kind, name,
                         num_text(v)));
    };
    PathSegment seg;
    seg.start = at;
    seg.source = static_cast<int>(k);
    seg.kind = sp.kind;
    switch (sp.kind) {
      case SegmentKind::line:
        need("length", sp.length, "a length > 0 m");
        if (!(sp.length > 0.0))
          fail(fmt::format("{}: length must be > 0; expected > 0 m, got {}", where,
                           num_text(sp.length)));
        unused("radius", sp.radius, "line");
        unused("angle", sp.angle, "line");
        seg.length = sp.length;
        break;
      case SegmentKind::arc:
        need("radius", sp.radius, "a radius > 0 m");
        if (!(sp.radius > 0.0))
          fail(fmt::format("{}: radius must be > 0; expected > 0 m, got {}", where,
                           num_text(sp.radius)));
        need("angle", sp.angle, "a signed angle != 0 rad");
        if (sp.angle == 0.0)
          fail(fmt::format("{}: angle must be != 0; expected a signed angle != 0 rad, got 0",
                           where));
        unused("length", sp.length, "arc");
        seg.curvature = std::copysign(1.0 / sp.radius, sp.angle);
        seg.length = sp.radius * std::abs(sp.angle);
        seg.angle = sp.angle;
        if (!std::isfinite(seg.length) || !(seg.length > 0.0))
          fail(
              fmt::format("{}: radius * |angle| must be a finite length > 0; expected a finite "
                          "length > 0 m, got {}",
                          where, num_text(seg.length)));
        break;
      case SegmentKind::turn:
        need("angle", sp.angle, "a signed angle != 0 rad");
        if (sp.angle == 0.0)
          fail(fmt::format("{}: angle must be != 0; expected a signed angle != 0 rad, got 0",
                           where));
        unused("length", sp.length, "turn");
        unused("radius", sp.radius, "turn");
        seg.angle = sp.angle;
        break;
    }
    at = seg.kind == SegmentKind::turn ? pose_along(seg, 1.0) : pose_along(seg, seg.length);
    segs.push_back(seg);
  }
  return Path(std::move(segs), {});
}

Path path_from_waypoints(const Pose2& start, const std::vector<std::array<double, 2>>& points,
                         double corner_radius) {
  using text::num_text;
  constexpr double kSamePoint = 1e-9;  // m: points closer than this are the same point
  constexpr double kSameAngle = 1e-9;  // rad: a corner below this is a straight continuation
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.heading))
    fail(fmt::format("start pose must be finite; expected finite x, y, heading, got {}, {}, {}",
                     num_text(start.x), num_text(start.y), num_text(start.heading)));
  if (!std::isfinite(corner_radius) || corner_radius < 0.0)
    fail(fmt::format("corner_radius must be >= 0 and finite; expected >= 0 m, got {}",
                     num_text(corner_radius)));
  for (std::size_t k = 0; k < points.size(); ++k)
    if (!std::isfinite(points[k][0]) || !std::isfinite(points[k][1]))
      fail(
          fmt::format("waypoint {}: coordinates must be finite; expected finite x, y m, got {}, {}",
                      k, num_text(points[k][0]), num_text(points[k][1])));

  // the vertices: the start position, then the waypoints (id = the waypoint's index, -1 = start)
  std::vector<std::array<double, 2>> v{{start.x, start.y}};
  std::vector<int> id{-1};
  double total = 0.0;  // the polyline's length so far: the sum must stay finite too
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double dx = points[k][0] - v.back()[0], dy = points[k][1] - v.back()[1];
    const double dist = std::hypot(dx, dy);
    if (dist <= kSamePoint) {
      if (k == 0) continue;  // the start itself, given as the first waypoint
      fail(fmt::format(
          "waypoint {}: repeats waypoint {}; expected a point more than 1e-09 m away, "
          "got ({}, {}), {} m away",
          k, id.back(), num_text(points[k][0]), num_text(points[k][1]), num_text(dist)));
    }
    if (!std::isfinite(dist))
      fail(
          fmt::format("waypoint {}: too far from the point before; expected a finite distance, "
                      "got ({}, {}) after ({}, {})",
                      k, num_text(points[k][0]), num_text(points[k][1]), num_text(v.back()[0]),
                      num_text(v.back()[1])));
    total += dist;
    if (!std::isfinite(total))
      fail(fmt::format("waypoint {}: the path up to it is too long; expected a finite length, "
                       "got more than {} m",
                       k, num_text(total - dist)));
    v.push_back(points[k]);
    id.push_back(static_cast<int>(k));
  }
  if (v.size() < 2)
    fail(
        fmt::format("waypoints: need a point away from the start; expected at least one waypoint "
                    "more than 1e-09 m from ({}, {}), got {}",
                    num_text(start.x), num_text(start.y),
                    points.empty() ? std::string("none") : std::string("only the start")));

  const std::size_t n = v.size() - 1;  // sides
  std::vector<double> len(n), ux(n), uy(n), dir(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = v[i + 1][0] - v[i][0], dy = v[i + 1][1] - v[i][1];
    len[i] = std::hypot(dx, dy);
    ux[i] = dx / len[i];
    uy[i] = dy / len[i];
    dir[i] = std::atan2(dy, dx);
  }
  // the corners at the inner vertices 1 .. n-1: signed angle, how it is driven, tangent length
  enum class Corner { straight, arc, turn };
  std::vector<double> delta(n + 1, 0.0), tan_len(n + 1, 0.0);
  std::vector<Corner> how(n + 1, Corner::straight);
  std::vector<std::string> notes;
  for (std::size_t i = 1; i < n; ++i) {
    delta[i] = wrap_angle(dir[i] - dir[i - 1]);
    const double a = std::abs(delta[i]);
    if (a <= kSameAngle) continue;
    if (corner_radius == 0.0) {
      how[i] = Corner::turn;
      notes.push_back(
          fmt::format("waypoint {}: a {} deg corner with corner_radius 0: a turn in place", id[i],
                      deg_text(a)));
    } else if (a >= kPi - kSameAngle) {
      how[i] = Corner::turn;
      notes.push_back(
          fmt::format("waypoint {}: a 180 deg reversal cannot be rounded: a turn in place", id[i]));
    } else {
      how[i] = Corner::arc;
      tan_len[i] = corner_radius * std::tan(0.5 * a);  // t = rho tan(|delta| / 2)
    }
  }
  // the two tangent lengths on a side must fit in it
  for (std::size_t i = 0; i < n; ++i) {
    const double need = tan_len[i] + tan_len[i + 1];
    if (need <= len[i] * (1.0 + 1e-12)) continue;
    const double tan_sum = (i > 0 ? std::tan(0.5 * std::abs(delta[i])) : 0.0) +
                           (i + 1 < n ? std::tan(0.5 * std::abs(delta[i + 1])) : 0.0);
    const double rho_max = len[i] / tan_sum;
    const int named = tan_len[i + 1] > 0.0 ? id[i + 1] : id[i];
    const std::string side = i == 0 ? fmt::format("the start to waypoint {}", id[1])
                                    : fmt::format("waypoint {} to waypoint {}", id[i], id[i + 1]);
    fail(
        fmt::format("waypoint {}: the rounded corners do not fit in the {} m side from {}: "
                    "tangent lengths {} + {} = {} m; expected corner_radius <= {} m, got {}",
                    named, len_text(len[i]), side, len_text(tan_len[i]), len_text(tan_len[i + 1]),
                    len_text(need), len_text(rho_max), num_text(corner_radius)));
  }

  // place the segments on the exact geometry of the vertices; the heading runs on unwrapped
  std::vector<PathSegment> segs;
  double heading = start.heading;
  const double first = wrap_angle(dir[0] - start.heading);
  if (std::abs(first) > kSameAngle) {
    PathSegment t;
    t.kind = SegmentKind::turn;
    t.start = start;
    t.angle = first;
    segs.push_back(t);
    notes.insert(
        notes.begin(),
        fmt::format("waypoint {}: {} deg off the start heading: a turn in place at the start",
                    id[1], deg_text(first)));
    heading += first;
  }
  // (below kSameAngle the first line keeps the start heading exactly, so that the path starts at
  // the pose it was given: a leg starts where the one before ended, to the bit)
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && how[i] != Corner::straight) {
      PathSegment c;
      c.source = id[i];
      c.angle = delta[i];
      if (how[i] == Corner::turn) {
        c.kind = SegmentKind::turn;
        c.start = {v[i][0], v[i][1], heading};
      } else {
        // the arc from the tangent point P_i - t u_{i-1}, curvature sign(delta) / rho
        c.kind = SegmentKind::arc;
        c.start = {v[i][0] - tan_len[i] * ux[i - 1], v[i][1] - tan_len[i] * uy[i - 1], heading};
        c.curvature = std::copysign(1.0 / corner_radius, delta[i]);
        c.length = corner_radius * std::abs(delta[i]);
      }
      segs.push_back(c);
    }
    heading += delta[i];
    // the line from the tangent point P_i + t_i u_i to P_{i+1} - t_{i+1} u_i
    const double l = len[i] - tan_len[i] - tan_len[i + 1];
    if (l > 1e-12 * len[i]) {
      PathSegment line;
      line.kind = SegmentKind::line;
      line.source = id[i + 1];
      line.start = {v[i][0] + tan_len[i] * ux[i], v[i][1] + tan_len[i] * uy[i], heading};
      line.length = l;
      segs.push_back(line);
    }
  }
  return Path(std::move(segs), std::move(notes));
}

}  // namespace ddmr
