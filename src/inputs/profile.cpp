#include "ddmr/inputs/profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ddmr {
namespace {

/// s, ds/dt, d2s/dt2 of a trapezoidal move at time t.
void trapezoid_path(const TrapezoidMotion& m, double t, double& s, double& sd, double& sdd) {
  const double tau = t - m.start_time, T = m.t_total, ta = m.t_accel, V = m.peak_rate;
  const double A = V / ta;
  // right-continuous at every corner, as the input signals: at tau = 0 the acceleration has begun
  if (tau < 0.0) {
    s = sd = sdd = 0.0;
  } else if (tau < ta) {
    // s = A tau^2 / 2
    s = 0.5 * A * tau * tau;
    sd = A * tau;
    sdd = A;
  } else if (tau < T - ta) {
    s = 0.5 * A * ta * ta + V * (tau - ta);
    sd = V;
    sdd = 0.0;
  } else if (tau < T) {
    // mirror of the rise, about the end
    const double u = T - tau;
    s = m.target - 0.5 * A * u * u;
    sd = A * u;
    sdd = -A;
  } else {
    s = m.target;
    sd = sdd = 0.0;
  }
}

bool given(double v) { return !std::isnan(v); }

}  // namespace

TrapezoidMotion make_trapezoid_motion(const TrapezoidRequest& q) {
  if (!(std::isfinite(q.target) && q.target != 0.0)) {
    throw std::invalid_argument("the move must be non-zero and finite");
  }
  const double D = std::abs(q.target), sign = q.target > 0.0 ? 1.0 : -1.0;
  TrapezoidMotion m;
  m.path = q.path;
  m.target = q.target;
  m.radius = q.radius;
  m.start_time = q.start_time;
  const bool timed = given(q.duration) || given(q.accel_fraction);
  const bool limited = given(q.max_speed) || given(q.max_accel);
  if (timed) {
    if (!given(q.duration) || !given(q.accel_fraction)) {
      throw std::invalid_argument("give both duration and accel_fraction");
    }
    if (!(q.accel_fraction > 0.0 && q.accel_fraction <= 0.5)) {
      throw std::invalid_argument(
          fmt::format("accel_fraction must be in (0, 0.5]; got {}", q.accel_fraction));
    }
    // area of the trapezoid: V (T - t_a) = D
    m.t_total = q.duration;
    m.t_accel = q.accel_fraction * q.duration;
    const double V = D / (m.t_total - m.t_accel), A = V / m.t_accel;
    m.peak_rate = sign * V;
    if (given(q.max_speed) && V > q.max_speed * (1.0 + 1e-12)) {
      throw std::invalid_argument(fmt::format(
          "not reachable: moving {} in {} s with accel_fraction {} needs a peak speed of {}, "
          "above max_speed {}", D, q.duration, q.accel_fraction, V, q.max_speed));
    }
    if (given(q.max_accel) && A > q.max_accel * (1.0 + 1e-12)) {
      throw std::invalid_argument(fmt::format(
          "not reachable: moving {} in {} s with accel_fraction {} needs an acceleration of {}, "
          "above max_accel {}", D, q.duration, q.accel_fraction, A, q.max_accel));
    }
    return m;
  }
  if (!limited || !given(q.max_speed) || !given(q.max_accel)) {
    throw std::invalid_argument(
        "give either duration and accel_fraction, or max_speed and max_accel");
  }
  const double V = q.max_speed, A = q.max_accel;
  if (D >= V * V / A) {
    // accelerate to V, cruise, decelerate: T = D/V + V/A
    m.t_accel = V / A;
    m.t_total = D / V + V / A;
    m.peak_rate = sign * V;
  } else {
    // too short to reach V: a triangle with peak sqrt(D A)
    m.t_accel = std::sqrt(D / A);
    m.t_total = 2.0 * m.t_accel;
    m.peak_rate = sign * std::sqrt(D * A);
  }
  return m;
}

namespace {

/// sign(x) as -1, 0 or +1.
double sign_of(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace

CubicSpline make_cubic_spline(std::vector<double> t, std::vector<double> y) {
  if (t.size() < 2 || t.size() != y.size()) {
    throw std::invalid_argument("a spline needs at least 2 points");
  }
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) throw std::invalid_argument("spline times must increase");
  }
  const std::size_t n = t.size();
  // Steffen (1990) slopes at the inner knots, with the secants s_k = (y_k+1 - y_k) / h_k and the
  // parabola slope p_k = (s_k-1 h_k + s_k h_k-1) / (h_k-1 + h_k):
  //   d_k = (sign s_k-1 + sign s_k) min(|s_k-1|, |s_k|, |p_k| / 2)
  // which is 0 at a local extremum or a flat secant, so the cubic never leaves [y_k, y_k+1];
  // d_0 = d_n-1 = 0 (the table meets the held values with zero slope).
  std::vector<double> d(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double h0 = t[k] - t[k - 1], h1 = t[k + 1] - t[k];
    const double s0 = (y[k] - y[k - 1]) / h0, s1 = (y[k + 1] - y[k]) / h1;
    const double p = (s0 * h1 + s1 * h0) / (h0 + h1);
    d[k] = (sign_of(s0) + sign_of(s1)) *
           std::min({std::abs(s0), std::abs(s1), 0.5 * std::abs(p)});
  }
  return CubicSpline{std::move(t), std::move(y), std::move(d)};
}

void CubicSpline::eval(double tq, double& v, double& d1, double& d2, double& d3) const {
  if (tq <= t.front() || tq >= t.back()) {
    v = tq <= t.front() ? y.front() : y.back();
    d1 = d2 = d3 = 0.0;
    return;
  }
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin()) - 1;
  // Hermite cubic on [t_k, t_k+1]: v = y_k + d_k u + c2 u^2 + c3 u^3, u = t - t_k, with
  //   c2 = (3 s - 2 d_k - d_k+1) / h,  c3 = (d_k + d_k+1 - 2 s) / h^2,  s = (y_k+1 - y_k) / h
  const double h = t[k + 1] - t[k], u = tq - t[k];
  const double s = (y[k + 1] - y[k]) / h;
  const double c2 = (3.0 * s - 2.0 * d[k] - d[k + 1]) / h;
  const double c3 = (d[k] + d[k + 1] - 2.0 * s) / (h * h);
  v = y[k] + u * (d[k] + u * (c2 + u * c3));
  d1 = d[k] + u * (2.0 * c2 + 3.0 * c3 * u);
  d2 = 2.0 * c2 + 6.0 * c3 * u;
  d3 = 6.0 * c3;
}

namespace {

/// v, phi' and their rates on a trapezoidal move at time t (the path coordinate's rates mapped to
/// the robot's speed and yaw rate).
void trapezoid_rates(const TrapezoidMotion& m, double t, double& v, double& vd, double& f,
                     double& fd) {
  double s = 0, sd = 0, sdd = 0;
  trapezoid_path(m, t, s, sd, sdd);
  switch (m.path) {
    case PathKind::straight: v = sd; vd = sdd; break;
    case PathKind::rotate: f = sd; fd = sdd; break;
    case PathKind::arc: v = sd; vd = sdd; f = sd / m.radius; fd = sdd / m.radius; break;
  }
}

/// The move of a sequence that holds at time t: the last one started at or before t (moves are at
/// rest outside their own span), or nullptr before the first.
const TrapezoidMotion* move_at(const SequenceMotion& q, double t) {
  const auto it = std::upper_bound(q.moves.begin(), q.moves.end(), t,
                                   [](double tq, const TrapezoidMotion& m) { return tq < m.start_time; });
  return it == q.moves.begin() ? nullptr : &*(it - 1);
}

}  // namespace

SequenceMotion make_sequence_motion(const std::vector<TrapezoidRequest>& moves) {
  if (moves.empty()) throw std::invalid_argument("a sequence needs at least one move");
  SequenceMotion q;
  double t = 0.0;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    // move k starts when move k-1 has ended, after its own rest (its start_time)
    TrapezoidRequest req = moves[k];
    req.start_time = t + moves[k].start_time;
    try {
      q.moves.push_back(make_trapezoid_motion(req));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("move " + std::to_string(k + 1) + ": " + e.what());
    }
    t = q.moves.back().start_time + q.moves.back().t_total;
  }
  return q;
}

WheelMotion wheel_motion(const MotionProfile& p, double t, double r, double b) {
  WheelMotion w;
  // v, phi' and their first two derivatives
  double v = 0, vd = 0, vdd = 0, f = 0, fd = 0, fdd = 0;
  if (const auto* fm = std::get_if<FollowerMotion>(&p)) {
    // the plan's wheel motion (what the `ideal` follower drives), in this geometry
    return planned_wheel_motion(*fm->plan, WheelGeometry{r, b}, t);
  }
  if (const auto* m = std::get_if<TrapezoidMotion>(&p)) {
    trapezoid_rates(*m, t, v, vd, f, fd);
  } else if (const auto* q = std::get_if<SequenceMotion>(&p)) {
    if (const TrapezoidMotion* mk = move_at(*q, t)) trapezoid_rates(*mk, t, v, vd, f, fd);
  } else {
    const auto& tab = std::get<TableMotion>(p);
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0, b0 = 0, b1 = 0, b2 = 0, b3 = 0;
    tab.first.eval(t, a0, a1, a2, a3);
    tab.second.eval(t, b0, b1, b2, b3);
    if (tab.columns == TableColumns::wheel_speeds) {
      return WheelMotion{a0, b0, a1, b1, a2, b2};
    }
    v = a0, vd = a1, vdd = a2, f = b0, fd = b1, fdd = b2;
  }
  // w_R = (v + b phi') / r, w_L = (v - b phi') / r
  w.w_right = (v + b * f) / r;
  w.w_left = (v - b * f) / r;
  w.a_right = (vd + b * fd) / r;
  w.a_left = (vd - b * fd) / r;
  w.j_right = (vdd + b * fdd) / r;
  w.j_left = (vdd - b * fdd) / r;
  return w;
}

double motion_end_time(const MotionProfile& p) {
  if (const auto* f = std::get_if<FollowerMotion>(&p)) return f->plan->duration();
  if (const auto* m = std::get_if<TrapezoidMotion>(&p)) return m->start_time + m->t_total;
  if (const auto* q = std::get_if<SequenceMotion>(&p))
    return q->moves.back().start_time + q->moves.back().t_total;
  const auto& tab = std::get<TableMotion>(p);
  return std::max(tab.first.t.back(), tab.second.t.back());
}

void append_motion_breakpoints(const MotionProfile& p, double t_end, std::vector<double>& out) {
  auto push = [&](double t) {
    if (t > 0.0 && t < t_end) out.push_back(t);
  };
  auto push_move = [&](const TrapezoidMotion& m) {
    push(m.start_time);
    push(m.start_time + m.t_accel);
    push(m.start_time + m.t_total - m.t_accel);
    push(m.start_time + m.t_total);
  };
  if (const auto* m = std::get_if<TrapezoidMotion>(&p)) return push_move(*m);
  if (const auto* f = std::get_if<FollowerMotion>(&p)) {
    for (double t : f->plan->breakpoints()) push(t);
    push(f->plan->duration());
    return;
  }
  if (const auto* q = std::get_if<SequenceMotion>(&p)) {
    for (const TrapezoidMotion& m : q->moves) push_move(m);
    return;
  }
  const auto& tab = std::get<TableMotion>(p);
  for (double t : tab.first.t) push(t);
}

double peak_wheel_speed(const MotionProfile& p, double r, double b) {
  std::vector<double> ts{0.0};
  const double t_end = motion_end_time(p);
  append_motion_breakpoints(p, t_end + 1.0, ts);
  ts.push_back(t_end);
  std::sort(ts.begin(), ts.end());
  double peak = 0.0;
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    for (int i = 0; i <= 64; ++i) {
      const WheelMotion w = wheel_motion(p, ts[k] + (ts[k + 1] - ts[k]) * i / 64.0, r, b);
      peak = std::max({peak, std::abs(w.w_right), std::abs(w.w_left)});
    }
  }
  return peak;
}

}  // namespace ddmr
