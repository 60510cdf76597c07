// (path, limits, wheel geometry) => phases of constant jerk (or exponential approach) in time.
//
// A run (lines and arcs between turns) is cut into pieces, each on one segment, whose ceiling is
// either a constant cap c or, in the approach zone, the line U(s) = k (S - s) (S the run's end).
// Without a jerk limit the profile is the greatest v(s) with v <= ceiling, dv^2/ds <= 2 A and
// dv^2/ds >= -2 D: node speeds from a forward and a backward pass, then inside each piece the
// lower envelope of the acceleration curve from its entry, its ceiling and the braking curve to
// its exit, all in closed form (docs/speed_plan.md). With a jerk limit, S-curve speed changes
// between levels at zero acceleration (feasible, time-optimal for rest to rest).
#include "ddmr/inputs/speed_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace ddmr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Phases of less than this many seconds are dropped (their state jump is below A * 1e-13).
constexpr double kMinPhase = 1e-13;

[[noreturn]] void bad_limit(const std::string& name, const std::string& expected, double got) {
  throw std::invalid_argument(fmt::format("{}: out of range; expected {}, got {}", name, expected, got));
}

/// x > 0 and finite.
void require_positive_finite(const char* name, double x) {
  if (!(x > 0.0 && std::isfinite(x))) bad_limit(name, "a finite value > 0", x);
}
/// x > 0, infinity allowed (= no limit).
void require_positive(const char* name, double x) {
  if (!(x > 0.0)) bad_limit(name, "a value > 0 (infinity: no limit)", x);
}
/// x >= 0 and finite.
void require_nonnegative_finite(const char* name, double x) {
  if (!(x >= 0.0 && std::isfinite(x))) bad_limit(name, "a finite value >= 0", x);
}

/// Position, rate and acceleration of a phase at t (exact).
void eval_phase(const PlanPhase& ph, double t, double& p, double& v, double& a) {
  const double tau = t - ph.t0;
  if (ph.decay > 0.0) {
    // v = v0 exp(-c tau),  p = p0 + v0 (1 - exp(-c tau)) / c
    const double e = std::exp(-ph.decay * tau);
    v = ph.v0 * e;
    p = ph.p0 - ph.v0 * std::expm1(-ph.decay * tau) / ph.decay;
    a = -ph.decay * v;
    return;
  }
  // p = p0 + v0 tau + a0 tau^2 / 2 + j tau^3 / 6
  p = ph.p0 + tau * (ph.v0 + tau * (0.5 * ph.a0 + tau * ph.jerk / 6.0));
  v = ph.v0 + tau * (ph.a0 + 0.5 * tau * ph.jerk);
  a = ph.a0 + tau * ph.jerk;
}

/// Appends phases one after another in time.
class PhaseWriter {
 public:
  PhaseWriter(std::vector<PlanPhase>& out, double t) : out_(out), t_(t) {}
  double t() const { return t_; }
  /// A phase of constant jerk lasting dur from (p0, v0, a0).
  void poly(double dur, double p0, double v0, double a0, double jerk, std::size_t segment) {
    if (!(dur > kMinPhase)) return;
    PlanPhase ph;
    ph.t0 = t_;
    ph.t1 = t_ + dur;
    ph.p0 = p0;
    ph.v0 = std::max(v0, 0.0);
    ph.a0 = a0;
    ph.jerk = jerk;
    ph.segment = segment;
    out_.push_back(ph);
    t_ = ph.t1;
  }
  /// An exponential approach v0 exp(-rate tau) lasting dur.
  void decay(double dur, double p0, double v0, double rate, std::size_t segment) {
    if (!(dur > kMinPhase)) return;
    PlanPhase ph;
    ph.t0 = t_;
    ph.t1 = t_ + dur;
    ph.p0 = p0;
    ph.v0 = v0;
    ph.decay = rate;
    ph.segment = segment;
    out_.push_back(ph);
    t_ = ph.t1;
  }

 private:
  std::vector<PlanPhase>& out_;
  double t_;
};

/// One piece of a run: on one segment, [s0, s1], under a constant cap (k = 0) or under the
/// approach line U(s) = k (s_end - s) (k > 0).
struct Piece {
  double s0 = 0.0, s1 = 0.0;
  double cap = 0.0;
  double k = 0.0;
  std::size_t segment = 0;
};

// ---------------------------------------------------------------- without a jerk limit

/// The greatest speed squared a piece allows at s, M(s)^2: the cap, or on an approach piece the
/// line k (S - s) where it can be followed (k v <= D) and the braking curve tangent to it before.
double ceiling_sq(const Piece& q, double s_end, double D, double s) {
  if (q.k <= 0.0) return q.cap * q.cap;
  const double d = s_end - s, d_t = D / (q.k * q.k);
  // below the tangency: M^2 = k^2 d^2; above it: M^2 = 2 D d - D^2 / k^2 (braking to the tangency)
  return d <= d_t ? q.k * q.k * d * d : 2.0 * D * d - D * d_t;
}

/// Emits a constant-cap piece from v_in to v_out: accelerate at A, cruise at the cap, brake at D
/// (or a triangle when the cap is not reached).
void const_piece(const Piece& q, double v_in, double v_out, double A, double D, PhaseWriter& w) {
  const double L = q.s1 - q.s0, c = q.cap;
  const double acc_d = (c * c - v_in * v_in) / (2.0 * A), dec_d = (c * c - v_out * v_out) / (2.0 * D);
  if (acc_d + dec_d <= L) {
    // trapezoid: accel (c - v_in)/A, cruise (L - acc_d - dec_d)/c, brake (c - v_out)/D
    w.poly((c - v_in) / A, q.s0, v_in, A, 0.0, q.segment);
    w.poly((L - acc_d - dec_d) / c, q.s0 + acc_d, c, 0.0, 0.0, q.segment);
    w.poly((c - v_out) / D, q.s1 - dec_d, c, -D, 0.0, q.segment);
    return;
  }
  // triangle: v_in^2 + 2 A x = v_out^2 + 2 D (L - x)
  const double x = std::clamp((v_out * v_out - v_in * v_in + 2.0 * D * L) / (2.0 * (A + D)), 0.0, L);
  const double vp = std::clamp(std::sqrt(v_in * v_in + 2.0 * A * x), std::max(v_in, v_out), c);
  w.poly((vp - v_in) / A, q.s0, v_in, A, 0.0, q.segment);
  w.poly((vp - v_out) / D, q.s0 + x, vp, -D, 0.0, q.segment);
}

/// Emits an approach piece (ceiling k (S - s)) from v_in to v_out: the lower envelope of the
/// acceleration curve from v_in, the piece's ceiling M (braking to the tangency, then the line,
/// followed as an exponential approach) and the braking curve to v_out.
void approach_piece(const Piece& q, double s_end, double v_in, double v_out, double A, double D,
                    PhaseWriter& w) {
  const double k = q.k, a = q.s0, b = q.s1, L = b - a;
  const double d_a = s_end - a, d_b = s_end - b, d_t = D / (k * k);
  // G = min(M, B_out) = M on [a, x], B_out on [x, b]; B_out^2 = v_out^2 + 2 D (b - s)
  auto bout_sq = [&](double s) { return v_out * v_out + 2.0 * D * (b - s); };
  double x = a;
  const double s_tan = s_end - d_t;  // where the line becomes followable
  const double s_lin = std::max(s_tan, a);
  if (s_tan < b && bout_sq(s_lin) > ceiling_sq(q, s_end, D, s_lin)) {
    // k^2 d^2 = v_out^2 + 2 D (d - d_b): the smaller root (the larger one lies beyond d_t, where
    // the line is not followed)
    const double disc = std::max(D * D + k * k * (v_out * v_out - 2.0 * D * d_b), 0.0);
    const double d_x = std::clamp((D - std::sqrt(disc)) / (k * k), d_b, s_end - s_lin);
    x = s_end - d_x;
  }
  // where the acceleration curve F^2 = v_in^2 + 2 A (s - a) meets G
  auto f_sq = [&](double s) { return v_in * v_in + 2.0 * A * (s - a); };
  const double s_brake_end = std::min(s_lin, x);  // end of M's braking part inside [a, x]
  if (x > a && s_brake_end > a && f_sq(s_brake_end) >= ceiling_sq(q, s_end, D, s_brake_end)) {
    // meets M's braking part: v_in^2 + 2 A (y - a) = 2 D (S - y) - D^2 / k^2
    const double y = std::clamp(
        (2.0 * D * s_end - D * d_t - v_in * v_in + 2.0 * A * a) / (2.0 * (A + D)), a, s_brake_end);
    const double vy = std::sqrt(std::max(f_sq(y), v_in * v_in));
    const double vt = std::sqrt(ceiling_sq(q, s_end, D, s_brake_end));
    w.poly((vy - v_in) / A, a, v_in, A, 0.0, q.segment);
    w.poly((vy - vt) / D, y, vy, -D, 0.0, q.segment);
    if (x > s_brake_end) {
      // the line from s_brake_end to x: d(t) = d0 exp(-k t)
      w.decay(std::log((s_end - s_brake_end) / (s_end - x)) / k, s_brake_end, vt, k, q.segment);
    }
    const double vx = k * (s_end - x);
    if (x > s_brake_end) w.poly((vx - v_out) / D, x, vx, -D, 0.0, q.segment);
    else w.poly((vt - v_out) / D, s_brake_end, vt, -D, 0.0, q.segment);
    return;
  }
  if (x > s_lin && f_sq(x) >= k * k * (s_end - x) * (s_end - x)) {
    // meets the line: v_in^2 + 2 A (d_a - d) = k^2 d^2
    const double d_y = std::clamp(
        (-A + std::sqrt(A * A + k * k * (v_in * v_in + 2.0 * A * d_a))) / (k * k), s_end - x,
        s_end - s_lin);
    const double y = s_end - d_y, vy = k * d_y, vx = k * (s_end - x);
    w.poly((vy - v_in) / A, a, v_in, A, 0.0, q.segment);
    w.decay(std::log(d_y / (s_end - x)) / k, y, vy, k, q.segment);
    w.poly((vx - v_out) / D, x, vx, -D, 0.0, q.segment);
    return;
  }
  // meets the braking curve to v_out: a triangle on [x, b] (x >= a)
  const double y = std::clamp((v_out * v_out - v_in * v_in + 2.0 * D * L) / (2.0 * (A + D)), 0.0, L);
  const double vp = std::max(std::sqrt(v_in * v_in + 2.0 * A * y), std::max(v_in, v_out));
  w.poly((vp - v_in) / A, a, v_in, A, 0.0, q.segment);
  w.poly((vp - v_out) / D, a + y, vp, -D, 0.0, q.segment);
}

/// The time-optimal rest-to-rest profile of a run under the pieces' ceilings, A and D.
void plan_run_accel(const std::vector<Piece>& pieces, double s_end, double A, double D,
                    PhaseWriter& w) {
  const std::size_t n = pieces.size();
  // node j sits between piece j-1 and piece j; v <= both ceilings there
  std::vector<double> v(n + 1, 0.0);
  for (std::size_t j = 1; j < n; ++j) {
    v[j] = std::sqrt(std::min(ceiling_sq(pieces[j - 1], s_end, D, pieces[j - 1].s1),
                              ceiling_sq(pieces[j], s_end, D, pieces[j].s0)));
  }
  // forward: v_j^2 <= v_{j-1}^2 + 2 A L_{j-1};  backward: v_j^2 <= v_{j+1}^2 + 2 D L_j
  for (std::size_t j = 1; j < n; ++j) {
    const double L = pieces[j - 1].s1 - pieces[j - 1].s0;
    v[j] = std::min(v[j], std::sqrt(v[j - 1] * v[j - 1] + 2.0 * A * L));
  }
  for (std::size_t j = n - 1; j >= 1; --j) {
    const double L = pieces[j].s1 - pieces[j].s0;
    v[j] = std::min(v[j], std::sqrt(v[j + 1] * v[j + 1] + 2.0 * D * L));
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (pieces[j].k > 0.0) approach_piece(pieces[j], s_end, v[j], v[j + 1], A, D, w);
    else const_piece(pieces[j], v[j], v[j + 1], A, D, w);
  }
}

// ---------------------------------------------------------------- with a jerk limit

/// Duration of an S-curve speed change by dv >= 0 from zero to zero acceleration under jerk J and
/// acceleration a_max: dv / a_max + a_max / J when a_max is reached, else 2 sqrt(dv / J).
double change_time(double dv, double J, double a_max) {
  if (dv <= 0.0) return 0.0;
  if (dv >= a_max * a_max / J) return dv / a_max + a_max / J;
  return 2.0 * std::sqrt(dv / J);
}

/// Distance of that change from v1 to v2: the speed curve is point-symmetric about its middle, so
/// the mean speed is (v1 + v2) / 2.
double change_dist(double v1, double v2, double J, double a_max) {
  return 0.5 * (v1 + v2) * change_time(std::abs(v2 - v1), J, a_max);
}

/// The largest x in [lo, hi] with ok(x), ok monotone (true at lo): bisection to the last bit.
template <class Ok>
double largest_ok(double lo, double hi, Ok ok) {
  if (ok(hi)) return hi;
  for (int i = 0; i < 200 && hi > lo; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

/// Emits an S-curve speed change v1 -> v2 from position p (zero acceleration at both ends);
/// returns the position at its end.
double emit_change(PhaseWriter& w, double p, double v1, double v2, double J, double a_max,
                   std::size_t segment) {
  const double dv = std::abs(v2 - v1), sg = v2 >= v1 ? 1.0 : -1.0;
  if (dv <= 0.0) return p;
  double tj = 0.0, ta = 0.0, ap = 0.0;
  if (dv >= a_max * a_max / J) {
    tj = a_max / J, ta = dv / a_max - tj, ap = a_max;
  } else {
    tj = std::sqrt(dv / J), ap = J * tj;
  }
  PlanPhase st;  // the running state
  st.p0 = p, st.v0 = v1;
  const double dur[3] = {tj, ta, tj}, jerk[3] = {sg * J, 0.0, -sg * J};
  double a0 = 0.0;
  for (int i = 0; i < 3; ++i) {
    st.a0 = a0, st.jerk = jerk[i];
    w.poly(dur[i], st.p0, st.v0, st.a0, st.jerk, segment);
    double pe = 0, ve = 0, ae = 0;
    eval_phase(st, dur[i], pe, ve, ae);
    st.p0 = pe, st.v0 = ve;
    a0 = i == 0 ? sg * ap : (i == 1 ? sg * ap : 0.0);
  }
  return p + change_dist(v1, v2, J, a_max);
}

/// The jerk-limited profile of a run: consecutive pieces of equal cap form a group; each group
/// starts and ends at zero acceleration, its node speeds from forward and backward passes with
/// the S-curve reach, and inside it the fastest single-peak S-curve. Phases that cross a segment
/// boundary are split there.
void plan_run_jerk(const std::vector<Piece>& pieces, double A, double D, double J,
                   std::vector<PlanPhase>& out, double& t) {
  struct Group {
    double s0, s1, cap;
    std::vector<std::pair<double, std::size_t>> starts;  // (s, segment) of its pieces
  };
  std::vector<Group> g;
  for (const Piece& q : pieces) {
    if (!g.empty() && g.back().cap == q.cap) {
      g.back().s1 = q.s1;
    } else {
      g.push_back({q.s0, q.s1, q.cap, {}});
    }
    g.back().starts.emplace_back(q.s0, q.segment);
  }
  const std::size_t n = g.size();
  std::vector<double> v(n + 1, 0.0);
  for (std::size_t j = 1; j < n; ++j) v[j] = std::min(g[j - 1].cap, g[j].cap);
  for (std::size_t j = 1; j < n; ++j) {
    const double L = g[j - 1].s1 - g[j - 1].s0, vi = v[j - 1];
    if (v[j] > vi) v[j] = largest_ok(vi, v[j], [&](double x) { return change_dist(vi, x, J, A) <= L; });
  }
  for (std::size_t j = n - 1; j >= 1; --j) {
    const double L = g[j].s1 - g[j].s0, vo = v[j + 1];
    if (v[j] > vo) v[j] = largest_ok(vo, v[j], [&](double x) { return change_dist(x, vo, J, D) <= L; });
  }
  for (std::size_t j = 0; j < n; ++j) {
    const Group& q = g[j];
    const double L = q.s1 - q.s0, vi = v[j], vo = v[j + 1];
    auto fits = [&](double V) { return change_dist(vi, V, J, A) + change_dist(V, vo, J, D) <= L; };
    const double V = largest_ok(std::max(vi, vo), q.cap, fits);
    std::vector<PlanPhase> ph;
    PhaseWriter w(ph, t);
    const double up = change_dist(vi, V, J, A), down = change_dist(V, vo, J, D);
    emit_change(w, q.s0, vi, V, J, A, 0);
    w.poly((L - up - down) / V, q.s0 + up, V, 0.0, 0.0, 0);
    emit_change(w, q.s1 - down, V, vo, J, D, 0);
    t = w.t();
    // split at the inner segment boundaries (p(tau) = s_b by bisection: p increases) and tag
    // each phase with the segment it starts on
    auto push = [&](PlanPhase p) {
      p.segment = q.starts.front().second;
      for (const auto& [s, seg] : q.starts)
        if (s <= p.p0) p.segment = seg;
      out.push_back(p);
    };
    for (const PlanPhase& p : ph) {
      PlanPhase cur = p;
      for (std::size_t k = 1; k < q.starts.size(); ++k) {
        const double sb = q.starts[k].first;
        double pe = 0, ve = 0, ae = 0;
        eval_phase(cur, cur.t1, pe, ve, ae);
        if (!(cur.p0 < sb && pe > sb)) continue;
        double lo = cur.t0, hi = cur.t1;
        for (int i = 0; i < 200; ++i) {
          const double mid = 0.5 * (lo + hi);
          if (mid <= lo || mid >= hi) break;
          eval_phase(cur, mid, pe, ve, ae);
          (pe < sb ? lo : hi) = mid;
        }
        if (!(hi - cur.t0 > kMinPhase && cur.t1 - hi > kMinPhase)) continue;
        PlanPhase head = cur;
        head.t1 = hi;
        push(head);
        eval_phase(cur, hi, pe, ve, ae);
        cur.t0 = hi, cur.p0 = sb, cur.v0 = std::max(ve, 0.0), cur.a0 = ae;
      }
      push(cur);
    }
  }
}

// ---------------------------------------------------------------- the path

struct Tuned {
  SpeedLimits lim;
  double turn_rate = 0.0;  ///< turn_max_yaw_rate, also under the wheel speed limit
};

/// A segment's speed cap (before the scale).
double segment_cap(const PathSegment& sg, const SpeedLimits& L, const WheelGeometry& wh) {
  const double k = std::abs(sg.curvature);
  // v_cap = min(max_speed, max_yaw_rate / |k|, sqrt(max_lateral_accel / |k|), r w_max / (1 + b|k|))
  double cap = L.max_speed;
  if (k > 0.0) {
    cap = std::min(cap, L.max_yaw_rate / k);
    cap = std::min(cap, std::sqrt(L.max_lateral_accel / k));
  }
  cap = std::min(cap, wh.radius * L.max_wheel_speed / (1.0 + wh.half_track * k));
  // pure pursuit's curvature regulation: rho < R_min: cap rho / R_min, not below the min speed
  if (L.regulated_min_radius > 0.0 && k > 0.0 && 1.0 / k < L.regulated_min_radius) {
    cap = std::max(cap / k / L.regulated_min_radius, std::min(cap, L.regulated_min_speed));
  }
  return cap;
}

/// Steps of the staircase that stands for the approach line under a jerk limit.
constexpr int kApproachSteps = 16;

/// The pieces of the run of segments [first, last), with caps scaled by `scale`. With `stairs`
/// (a jerk limit: the exponential approach starts with a jump in acceleration), the approach line
/// k d is replaced by constant levels below it: kApproachSteps geometric steps from approach_dist
/// down to the floor, each piece capped by the line's value at its end.
std::vector<Piece> run_pieces(const Path& path, std::size_t first, std::size_t last,
                              const SpeedLimits& L, const WheelGeometry& wh, double scale,
                              bool stairs, double& s_end) {
  const auto& segs = path.segments();
  s_end = segs[last - 1].s_start + segs[last - 1].length;
  std::vector<Piece> out;
  const bool approach = L.approach_dist > 0.0;
  // approach ceiling max(k d, v_min) within approach_dist of the end (d the distance left)
  const double k = approach ? scale * L.max_speed / L.approach_dist : 0.0;
  const double vmin = scale * L.approach_min_speed;
  const double d_floor = approach ? vmin / k : 0.0;
  std::vector<double> cut_d;  // distances left where the ceiling changes form or level
  if (approach) {
    cut_d = {d_floor};
    if (stairs && d_floor < L.approach_dist) {
      const double rho = std::pow(d_floor / L.approach_dist, 1.0 / kApproachSteps);
      for (int i = 0; i < kApproachSteps; ++i) cut_d.push_back(L.approach_dist * std::pow(rho, i));
    }
  }
  for (std::size_t i = first; i < last; ++i) {
    const PathSegment& sg = segs[i];
    if (!(sg.length > 0.0)) continue;
    const double c = scale * segment_cap(sg, L, wh);
    if (!(c > 0.0 && std::isfinite(c))) {
      throw std::invalid_argument(fmt::format(
          "segment {}: no finite speed cap; expected max_speed or max_wheel_speed finite and > 0, "
          "got a cap of {} m/s", i + 1, c));
    }
    const double s0 = sg.s_start, s1 = sg.s_start + sg.length;
    // cut points of the ceiling min(c, max(k d, v_min)): d = c / k, d = d_floor (and the steps)
    std::vector<double> cuts{s0};
    if (approach && c > vmin) {
      std::vector<double> ds = cut_d;
      ds.push_back(c / k);
      for (double d : ds) {
        const double s = s_end - d;
        if (s > s0 && s < s1) cuts.push_back(s);
      }
    }
    cuts.push_back(s1);
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t j = 0; j + 1 < cuts.size(); ++j) {
      Piece q;
      q.s0 = cuts[j], q.s1 = cuts[j + 1], q.segment = i, q.cap = c;
      if (!(q.s1 > q.s0)) continue;
      const double dm = s_end - 0.5 * (q.s0 + q.s1);  // distance left at the middle
      if (approach && c > vmin && dm < c / k) {
        if (dm < d_floor) q.cap = vmin;
        else if (stairs) q.cap = std::min(c, std::max(k * (s_end - q.s1), vmin));
        else q.k = k, q.cap = k * (s_end - q.s0);
      }
      out.push_back(q);
    }
  }
  return out;
}

/// The whole plan with all speed caps (and the turn rate) scaled by `scale` in (0, 1].
std::vector<PlanPhase> plan_phases(const Path& path, const SpeedLimits& L, const WheelGeometry& wh,
                                   double turn_rate, double scale) {
  const auto& segs = path.segments();
  std::vector<PlanPhase> out;
  double t = 0.0;
  const bool jerk = std::isfinite(L.max_jerk);
  std::size_t i = 0;
  while (i < segs.size()) {
    if (segs[i].kind == SegmentKind::turn) {
      const double th = std::abs(segs[i].angle);
      if (th > 0.0) {
        Piece q;
        q.s0 = 0.0, q.s1 = th, q.cap = scale * turn_rate, q.segment = i;
        if (std::isfinite(L.turn_max_yaw_jerk)) {
          plan_run_jerk({q}, L.turn_max_yaw_accel, L.turn_max_yaw_accel, L.turn_max_yaw_jerk, out, t);
        } else {
          PhaseWriter w(out, t);
          const_piece(q, 0.0, 0.0, L.turn_max_yaw_accel, L.turn_max_yaw_accel, w);
          t = w.t();
        }
      }
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < segs.size() && segs[j].kind != SegmentKind::turn) ++j;
    double s_end = 0.0;
    const std::vector<Piece> pieces = run_pieces(path, i, j, L, wh, scale, jerk, s_end);
    if (!pieces.empty()) {
      if (jerk) {
        plan_run_jerk(pieces, L.max_accel, L.max_decel, L.max_jerk, out, t);
      } else {
        PhaseWriter w(out, t);
        plan_run_accel(pieces, s_end, L.max_accel, L.max_decel, w);
        t = w.t();
      }
    }
    i = j;
  }
  return out;
}

double phases_duration(const std::vector<PlanPhase>& ph) { return ph.empty() ? 0.0 : ph.back().t1; }

/// The largest rate magnitude within a phase (at its ends or where its acceleration is 0).
double phase_peak(const PlanPhase& ph) {
  double p = 0, v1 = 0, a = 0;
  eval_phase(ph, ph.t1, p, v1, a);
  double peak = std::max(std::abs(ph.v0), std::abs(v1));
  if (ph.decay <= 0.0 && ph.jerk != 0.0) {
    const double tau = -ph.a0 / ph.jerk;
    if (tau > 0.0 && tau < ph.t1 - ph.t0) {
      double vm = 0;
      eval_phase(ph, ph.t0 + tau, p, vm, a);
      peak = std::max(peak, std::abs(vm));
    }
  }
  return peak;
}

}  // namespace

SpeedPlan::SpeedPlan(Path path, std::vector<PlanPhase> phases)
    : path_(std::move(path)), phases_(std::move(phases)) {}


PlanState SpeedPlan::at(double t) const {
  PlanState st;
  const auto& segs = path_.segments();
  if (phases_.empty() || t < 0.0) {
    st.pose = segs.empty() ? Pose2{} : path_.start();
    return st;
  }
  if (t >= duration()) {
    st.pose = path_.end();
    st.s = path_.length();
    st.segment = segs.size() - 1;
    return st;
  }
  const auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                                   [](double tq, const PlanPhase& ph) { return tq < ph.t0; });
  const PlanPhase& ph = *(it == phases_.begin() ? it : it - 1);
  double p = 0, v = 0, a = 0;
  eval_phase(ph, t, p, v, a);
  v = std::max(v, 0.0);
  const PathSegment& sg = segs[ph.segment];
  st.segment = ph.segment;
  if (sg.kind == SegmentKind::turn) {
    // heading turned so far from the turn's start pose, in the turn's direction
    const double dir = sg.angle >= 0.0 ? 1.0 : -1.0;
    st.turning = true;
    st.s = sg.s_start;
    st.pose = sg.start;
    st.pose.heading += dir * std::clamp(p, 0.0, std::abs(sg.angle));
    st.yaw_rate = dir * v;
    st.yaw_accel = dir * a;
    return st;
  }
  const double s_hi = sg.s_start + sg.length;
  st.s = std::clamp(p, sg.s_start, s_hi);
  // on the phase's own segment (at a run's end before a turn: the pose before the turn)
  st.pose = pose_along(sg, st.s - sg.s_start);
  st.speed = v;
  st.accel = a;
  st.moving = v > 0.0 || (v == 0.0 && (a > 0.0 || (a == 0.0 && ph.decay == 0.0 && ph.jerk > 0.0)));
  st.curvature = sg.curvature;
  st.yaw_rate = sg.curvature * v;
  st.yaw_accel = sg.curvature * a;
  return st;
}

std::vector<double> SpeedPlan::breakpoints() const {
  std::vector<double> out;
  const double T = duration();
  for (const PlanPhase& ph : phases_) {
    if (ph.t0 > 0.0 && ph.t0 < T && (out.empty() || out.back() != ph.t0)) out.push_back(ph.t0);
  }
  return out;
}

double SpeedPlan::peak_speed() const {
  double peak = 0.0;
  for (const PlanPhase& ph : phases_) {
    if (path_.segments()[ph.segment].kind != SegmentKind::turn) peak = std::max(peak, phase_peak(ph));
  }
  return peak;
}

double SpeedPlan::peak_yaw_rate() const {
  double peak = 0.0;
  for (const PlanPhase& ph : phases_) {
    const PathSegment& sg = path_.segments()[ph.segment];
    const double f = sg.kind == SegmentKind::turn ? 1.0 : std::abs(sg.curvature);
    peak = std::max(peak, f * phase_peak(ph));
  }
  return peak;
}

SpeedPlan plan_speed(const Path& path, const SpeedLimits& L, const WheelGeometry& wh) {
  require_positive_finite("wheel radius", wh.radius);
  require_positive_finite("half track", wh.half_track);
  require_positive("max_speed", L.max_speed);
  require_positive_finite("max_accel", L.max_accel);
  require_positive_finite("max_decel", L.max_decel);
  require_positive("max_yaw_rate", L.max_yaw_rate);
  require_positive("max_lateral_accel", L.max_lateral_accel);
  require_positive("max_jerk", L.max_jerk);
  require_positive("turn_max_yaw_rate", L.turn_max_yaw_rate);
  require_positive("turn_max_yaw_jerk", L.turn_max_yaw_jerk);
  require_positive("max_wheel_speed", L.max_wheel_speed);
  require_nonnegative_finite("regulated_min_radius", L.regulated_min_radius);
  require_nonnegative_finite("regulated_min_speed", L.regulated_min_speed);
  require_nonnegative_finite("approach_dist", L.approach_dist);
  require_nonnegative_finite("approach_min_speed", L.approach_min_speed);
  if (!std::isnan(L.duration)) require_positive_finite("duration", L.duration);
  if (L.approach_dist > 0.0) {
    if (!(L.approach_min_speed > 0.0)) {
      bad_limit("approach_min_speed",
                "a value > 0 when approach_dist > 0 (an exponential approach without a floor "
                "never ends)", L.approach_min_speed);
    }
    if (!std::isfinite(L.max_speed)) {
      bad_limit("max_speed", "a finite value when approach_dist > 0 (the approach scales it)",
                L.max_speed);
    }
  }
  bool turns = false;
  for (const PathSegment& sg : path.segments()) turns = turns || sg.kind == SegmentKind::turn;
  double turn_rate = L.turn_max_yaw_rate;
  if (turns) {
    require_positive_finite("turn_max_yaw_accel", L.turn_max_yaw_accel);
    // the wheels of a turn in place run at b phi' / r
    turn_rate = std::min(turn_rate, wh.radius * L.max_wheel_speed / wh.half_track);
    if (!std::isfinite(turn_rate)) {
      bad_limit("turn_max_yaw_rate", "a finite value > 0 (the path has turns in place)",
                L.turn_max_yaw_rate);
    }
  }
  std::vector<PlanPhase> fast = plan_phases(path, L, wh, turn_rate, 1.0);
  if (std::isnan(L.duration)) return SpeedPlan(path, std::move(fast));
  const double T_fast = phases_duration(fast);
  if (!(T_fast > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "duration: not for a path without motion; expected no duration, got {} s", L.duration));
  }
  // 1e-10 s: below the contract's 1e-9 s, above the rounding of a plan's duration
  if (L.duration < T_fast - 1e-10) {
    throw std::invalid_argument(fmt::format(
        "duration {:.9g} s is shorter than the fastest plan, {:.9g} s; expected at least {:.9g} s, "
        "got {:.9g} s", L.duration, T_fast, T_fast, L.duration));
  }
  if (L.duration <= T_fast + 1e-11) return SpeedPlan(path, std::move(fast));
  // T(scale) decreases as the common scale of all speed caps grows: bisect on it
  double lo = 0.5, hi = 1.0;
  std::vector<PlanPhase> ph = plan_phases(path, L, wh, turn_rate, lo);
  for (int i = 0; i < 2000 && phases_duration(ph) < L.duration; ++i) {
    hi = lo, lo *= 0.5;
    ph = plan_phases(path, L, wh, turn_rate, lo);
  }
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    ph = plan_phases(path, L, wh, turn_rate, mid);
    const double T = phases_duration(ph);
    if (std::abs(T - L.duration) <= 1e-11) return SpeedPlan(path, std::move(ph));
    (T > L.duration ? lo : hi) = mid;
  }
  ph = plan_phases(path, L, wh, turn_rate, lo);
  if (!(std::abs(phases_duration(ph) - L.duration) <= 1e-9)) {
    throw std::invalid_argument(fmt::format(
        "duration: not met; expected a plan of {:.12g} s, got {:.12g} s at the closest common "
        "speed scale {}", L.duration, phases_duration(ph), lo));
  }
  return SpeedPlan(path, std::move(ph));
}

void planned_wheel_speeds(const PlanState& s, const WheelGeometry& wheels, double& w_right,
                          double& w_left, double& a_right, double& a_left) {
  // w_R = (v + b phi') / r,  w_L = (v - b phi') / r
  const double r = wheels.radius, b = wheels.half_track;
  w_right = (s.speed + b * s.yaw_rate) / r;
  w_left = (s.speed - b * s.yaw_rate) / r;
  a_right = (s.accel + b * s.yaw_accel) / r;
  a_left = (s.accel - b * s.yaw_accel) / r;
}

}  // namespace ddmr
