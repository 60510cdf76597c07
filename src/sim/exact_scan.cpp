// The exact solver's scan of one input interval (docs/exact.md): mode values at the scan nodes,
// critical points and roots by bracketed Newton, closed-form power integrals cut at the sign
// changes, and the pose by Gauss-Kronrod quadrature.
//
// (modes and affine inputs of an interval) => (peaks, drawn and returned energies, pose)
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "exact_run.hpp"

namespace ddmr::exact_detail {

void ExactRun::eval(double tau, Point& p) const {
  p.tau = tau;
  for (int m = 0; m < 2; ++m) p.h[m] = mode_[m].active() ? mode_[m].h_at(tau) : V2{};
  fill(p);
}

void ExactRun::step_from(const Point& prev, double tau, const std::array<M2, 2>& prop,
                         Point& p) const {
  p.tau = tau;
  for (int m = 0; m < 2; ++m) p.h[m] = mode_[m].active() ? prop[m] * prev.h[m] : V2{};
  fill(p);
}

void ExactRun::fill(Point& p) const {
  const double tau = p.tau;
  for (int m = 0; m < 2; ++m) {
    p.mode[m] = mode_[m].active() ? mode_[m].value(tau, p.h[m]) : ModeValue{};
  }
  const ModeValue& a = p.mode[0];
  const ModeValue& b = p.mode[1];
  double VR = pr_.value + pr_.slope * tau, VL = pl_.value + pl_.slope * tau;
  double sR = pr_.slope, sL = pl_.slope;
  double ddVR = 0.0, ddVL = 0.0;
  if (held_[0] || held_[1]) {
    // a held current: the driver applies V = R i + K_e' w (V' = K_e' w', V'' = K_e' w'')
    const double w[2] = {T_[0][0] * a.w + T_[0][1] * b.w, T_[1][0] * a.w + T_[1][1] * b.w};
    const double dw[2] = {T_[0][0] * a.dw + T_[0][1] * b.dw, T_[1][0] * a.dw + T_[1][1] * b.dw};
    const double ddw[2] = {T_[0][0] * a.ddw + T_[0][1] * b.ddw, T_[1][0] * a.ddw + T_[1][1] * b.ddw};
    if (held_[0]) {
      VR = c_.R * i_held_[0] + c_.Ke * w[0];
      sR = c_.Ke * dw[0];
      ddVR = c_.Ke * ddw[0];
    }
    if (held_[1]) {
      VL = c_.R * i_held_[1] + c_.Ke * w[1];
      sL = c_.Ke * dw[1];
      ddVL = c_.Ke * ddw[1];
    }
  }
  const double iR = T_[0][0] * a.i + T_[0][1] * b.i, iL = T_[1][0] * a.i + T_[1][1] * b.i;
  const double diR = T_[0][0] * a.di + T_[0][1] * b.di, diL = T_[1][0] * a.di + T_[1][1] * b.di;
  const double ddiR = T_[0][0] * a.ddi + T_[0][1] * b.ddi,
               ddiL = T_[1][0] * a.ddi + T_[1][1] * b.ddi;
  // P_j = V_j i_j, P_j' = V_j' i_j + V_j i_j', P_j'' = 2 V_j' i_j' + V_j i_j''
  p.f[fn_power_right] = VR * iR;
  p.d[fn_power_right] = sR * iR + VR * diR;
  p.dd[fn_power_right] = 2.0 * sR * diR + VR * ddiR + ddVR * iR;
  p.f[fn_power_left] = VL * iL;
  p.d[fn_power_left] = sL * iL + VL * diL;
  p.dd[fn_power_left] = 2.0 * sL * diL + VL * ddiL + ddVL * iL;
  p.f[fn_power] = p.f[fn_power_right] + p.f[fn_power_left];
  p.d[fn_power] = p.d[fn_power_right] + p.d[fn_power_left];
  p.dd[fn_power] = p.dd[fn_power_right] + p.dd[fn_power_left];
  p.f[fn_current_right] = iR;
  p.d[fn_current_right] = diR;
  p.dd[fn_current_right] = ddiR;
  p.f[fn_current_left] = iL;
  p.d[fn_current_left] = diL;
  p.dd[fn_current_left] = ddiL;
  p.f[fn_bus] = p.f[fn_power] + c_.electronics;
  p.d[fn_bus] = p.d[fn_power];
  p.dd[fn_bus] = p.dd[fn_power];
  p.f[fn_speed] = speed_coef_[0] * a.w + speed_coef_[1] * b.w;
  p.d[fn_speed] = speed_coef_[0] * a.dw + speed_coef_[1] * b.dw;
  p.dd[fn_speed] = speed_coef_[0] * a.ddw + speed_coef_[1] * b.ddw;
}

// Scan nodes on [0, h]: geometric from half the fastest time constant, spacing capped at twice
// the slowest time constant (an eighth of the period for an oscillating mode) while the
// exponentials last (40 slowest time constants), geometric again afterwards.
void ExactRun::grid(double h, std::vector<double>& nodes) const {
  nodes.clear();
  nodes.push_back(0.0);
  double rate_max = 0.0, rate_min = std::numeric_limits<double>::infinity(), cap_osc = rate_min;
  for (const Mode& m : mode_) {
    if (!m.active()) continue;
    rate_max = std::max(rate_max, m.rate_max());
    rate_min = std::min(rate_min, m.rate_min());
    if (m.is_complex()) cap_osc = std::min(cap_osc, 0.125 * 2.0 * std::numbers::pi / m.nu());
  }
  if (rate_max == 0.0 || !std::isfinite(rate_max) || !(rate_min > 0.0)) {
    nodes.push_back(h);  // nothing moves, or out of range (the result will say non-finite)
    return;
  }
  const double cap = std::min(2.0 / rate_min, cap_osc);
  const double horizon = 40.0 / rate_min;
  double t = 0.0, step = 0.5 / rate_max;
  while (true) {
    t += step;
    if (t >= h * (1.0 - 1e-12)) break;
    nodes.push_back(t);
    step = t < horizon ? std::min(2.0 * step, cap) : 2.0 * step;
  }
  nodes.push_back(h);
}

void ExactRun::track_peaks(const Point& p) {
  acc_.track(p.f[fn_current_right], p.f[fn_current_left], p.f[fn_power], p.f[fn_speed]);
}

double ExactRun::critical_point(int fn, const Point& a, const Point& b, Point& out) const {
  auto ev = [this](double t, Point& p) { eval(t, p); };
  // 1e-7 of the bracket: the peak is then off by ~1e-14 of f'' (b - a)^2, and only the sign of
  // a power's value at its critical point is used (its roots are refined separately)
  return bracketed_newton(
      a, b, 1e-7, ev, [fn](const Point& p) { return p.d[fn]; },
      [fn](const Point& p) { return p.dd[fn]; }, out);
}

double ExactRun::root(int fn, const Point& a, const Point& b, Point& out) const {
  auto ev = [this](double t, Point& p) { eval(t, p); };
  return bracketed_newton(
      a, b, 1e-10, ev, [fn](const Point& p) { return p.f[fn]; },
      [fn](const Point& p) { return p.d[fn]; }, out);
}

// int P_R, P_L or P over [a, b] in closed form: int V_j i_j = sum_m T_jm int V_j i_m.
double ExactRun::power_integral(int fn, const Point& a, const Point& b) const {
  double s = 0.0;
  for (int j = 0; j < 2; ++j) {
    // a held current i: int V i = int (R i + K_e' w_j) i = R i^2 (b - a) + K_e' i int w_j
    if (!held_[j] || (fn != fn_power && fn != j)) continue;
    const double ih = i_held_[j];
    double wint = 0.0;
    for (int m = 0; m < 2; ++m) {
      if (T_[j][m] == 0.0 || !mode_[m].active()) continue;
      wint += T_[j][m] * (mode_[m].omega_integral(b.tau, b.h[m]) -
                          mode_[m].omega_integral(a.tau, a.h[m]));
    }
    s += c_.R * ih * ih * (b.tau - a.tau) + c_.Ke * ih * wint;
  }
  for (int m = 0; m < 2; ++m) {
    const Mode& md = mode_[m];
    if (!md.active()) continue;
    V2 H0, H1;
    md.h_integrals(a.tau, a.h[m], b.tau, b.h[m], H0, H1);
    for (int j = 0; j < 2; ++j) {
      if (fn != fn_power && fn != j) continue;
      if (held_[j]) continue;
      const AffinePiece& pc = j == 0 ? pr_ : pl_;
      // V_j = value + slope tau (tau from the interval's start)
      s += T_[j][m] * Mode::poly_times(md.current(), pc.value, pc.slope, a.tau, b.tau, H0, H1);
    }
  }
  return s;
}

// Ends the current constant-sign piece of power function fn at `at`.
// With mirrored sides (left = right on the interval) only the right motor is scanned, and its
// pieces count for the left motor and twice for the bus.
void ExactRun::cut(int fn, const Point& at) {
  if (fn == fn_bus) {
    // int (P + P_e) over the piece; its negative part goes to the brake resistor
    const double e = power_integral(fn_power, last_bus_cut_, at) +
                     c_.electronics * (at.tau - last_bus_cut_.tau);
    if (e < 0.0) brake_interval_ -= e;
    last_bus_cut_ = at;
    return;
  }
  const double e = power_integral(fn, last_cut_[fn], at);
  double* acc = e > 0.0 ? drawn_ : returned_;
  const double mag = std::abs(e);
  acc[fn] += mag;
  if (mirrored_) {
    acc[fn_power_left] += mag;
    acc[fn_power] += 2.0 * mag;
  }
  last_cut_[fn] = at;
}

void ExactRun::scan_interval(const Point& a, const Point& b) {
  Point& pc = scratch_[0];
  Point& pr = scratch_[1];
  // A sign is only taken from a value above 1e-12 of the larger of the two ends: below that it is
  // rounding (e.g. P' = V' i + V i' at the start from rest, exactly 0 in theory). A true sign
  // change hidden that way moves a peak by < 1e-12 of f' times the interval, or leaves out a
  // power lobe smaller than that.
  auto sign = [](double v, double scale) { return std::abs(v) <= 1e-12 * scale ? 0 : (v > 0.0 ? 1 : -1); };
  for (int fn = 0; fn < fn_count; ++fn) {
    if (mirrored_ && (fn == fn_power_left || fn == fn_power || fn == fn_current_left)) continue;
    if (fn == fn_bus && !brake_) continue;
    const bool is_power = fn <= fn_power || fn == fn_bus;
    const double dscale = std::max(std::abs(a.d[fn]), std::abs(b.d[fn]));
    const int sda = sign(a.d[fn], dscale), sdb = sign(b.d[fn], dscale);
    const bool has_critical = sda * sdb < 0;
    if (has_critical) {
      critical_point(fn, a, b, pc);
      track_peaks(pc);
      if (is_power) {
        const double fscale = std::max({std::abs(a.f[fn]), std::abs(pc.f[fn]), std::abs(b.f[fn])});
        const int sa = sign(a.f[fn], fscale), sc = sign(pc.f[fn], fscale), sb = sign(b.f[fn], fscale);
        if (sa * sc < 0) {
          root(fn, a, pc, pr);
          cut(fn, pr);
        }
        if (sc * sb < 0) {
          root(fn, pc, b, pr);
          cut(fn, pr);
        }
      }
    } else if (is_power) {
      const double fscale = std::max(std::abs(a.f[fn]), std::abs(b.f[fn]));
      if (sign(a.f[fn], fscale) * sign(b.f[fn], fscale) < 0) {
        root(fn, a, b, pr);
        cut(fn, pr);
      }
    }
  }
}

// y = k0 + kw w_j + ki i_j and its first two time derivatives at p.
double ExactRun::event_value(const EventFn& e, const Point& p, double* d, double* dd) const {
  const int j = e.wheel;
  const ModeValue &a = p.mode[0], &b = p.mode[1];
  const double tj0 = T_[j][0], tj1 = T_[j][1];
  if (e.coupled != 0) {
    // -a^+ or a^- of the held wheel (drive_modes.hpp, as drive_event_values) at the requested
    // voltages, speeds and currents; affine in them inside its gear branch, so its rates are its
    // change along their first and second derivatives over a step small enough to stay in it
    // (a held current's voltage is not needed: a held wheel beside a held current declines)
    auto g = [&](const std::array<double, 6>& x) {
      DriveInputs in;
      in.V = {x[0], x[1]};
      in.w = {x[2], x[3]};
      in.i = {x[4], x[5]};
      in.heading = phi_a_;
      const DriveEval ev = evaluate_drive(c_, dm_, in);
      const double acc = breakaway_acceleration(c_, dm_, static_cast<std::size_t>(j), e.coupled, in, ev);
      return e.coupled > 0 ? -acc : acc;
    };
    auto wheel = [&](double ma, double mb, int k) { return T_[k][0] * ma + T_[k][1] * mb; };
    const std::array<double, 6> x{pr_.value + pr_.slope * p.tau, pl_.value + pl_.slope * p.tau,
                                  wheel(a.w, b.w, 0), wheel(a.w, b.w, 1),
                                  p.f[fn_current_right], p.f[fn_current_left]};
    const double v = g(x);
    auto along = [&](const std::array<double, 6>& dx) {
      double n = 0.0, size = 1.0;
      for (int k = 0; k < 6; ++k) {
        n = std::max(n, std::abs(dx[k]));
        size = std::max(size, 1.0 + std::abs(x[k]));
      }
      if (!(n > 0.0)) return 0.0;
      const double eps = 1e-7 * size / n;
      std::array<double, 6> y = x;
      for (int k = 0; k < 6; ++k) y[k] += eps * dx[k];
      return (g(y) - v) / eps;
    };
    if (d != nullptr) {
      *d = along({pr_.slope, pl_.slope, wheel(a.dw, b.dw, 0), wheel(a.dw, b.dw, 1),
                  p.d[fn_current_right], p.d[fn_current_left]});
    }
    if (dd != nullptr) {
      *dd = along({0.0, 0.0, wheel(a.ddw, b.ddw, 0), wheel(a.ddw, b.ddw, 1),
                   p.dd[fn_current_right], p.dd[fn_current_left]});
    }
    return v;
  }
  const int fi = j == 0 ? fn_current_right : fn_current_left;
  const AffinePiece& v = j == 0 ? pr_ : pl_;  // the requested voltage
  if (d != nullptr) *d = e.kw * (tj0 * a.dw + tj1 * b.dw) + e.ki * p.d[fi] + e.kv * v.slope;
  if (dd != nullptr) *dd = e.kw * (tj0 * a.ddw + tj1 * b.ddw) + e.ki * p.dd[fi];
  return e.k0 + e.kw * (tj0 * a.w + tj1 * b.w) + e.ki * p.f[fi] +
         e.kv * (v.value + v.slope * p.tau);
}

// The first event of the mode on (0, h]: as the ODE path's rule (integrator.hpp), a function
// fires where it goes from >= 0 to < 0. Each function is followed on the scan nodes of the
// interval; a sign change between two nodes brackets a root, and a minimum between two
// non-negative nodes (a sign change of y') is located and, if it is below 0, brackets one. The
// roots are refined by bracketed Newton on the closed form to 1e-13 s; every function whose root
// lies within 2e-13 s of the earliest fires with it (mirrored wheels fire together).
bool ExactRun::find_event(double h, std::vector<double>& nodes, double& t_event,
                          std::array<bool, kDriveEventCount>& fired) {
  grid(h, nodes);
  Point pa, pb, pc, pr;
  Point* a = &pa;
  Point* b = &pb;
  eval(0.0, *a);
  std::array<double, kDriveEventCount> ga{}, da{};
  std::array<bool, kDriveEventCount> armed{};
  for (std::size_t k = 0; k < n_ev_; ++k) {
    ga[k] = event_value(ev_[k], *a, &da[k], nullptr);
    armed[k] = ga[k] >= 0.0;
  }
  auto ev = [this](double t, Point& p) { eval(t, p); };
  std::array<double, kDriveEventCount> root_at{};
  // as the scan: nodes at a repeated spacing are propagated by e^{A dt} (detection only; every
  // root and minimum is refined on points evaluated directly)
  std::array<M2, 2> prop{};
  double prop_dt = -1.0;
  for (std::size_t n = 1; n < nodes.size(); ++n) {
    const double dt = nodes[n] - nodes[n - 1];
    if (n + 1 < nodes.size() && n > 1 &&
        std::abs(dt - (nodes[n - 1] - nodes[n - 2])) <= 1e-12 * dt) {
      if (!(std::abs(dt - prop_dt) <= 1e-12 * dt)) {
        for (int m = 0; m < 2; ++m) prop[m] = mode_[m].expm(dt);
        prop_dt = dt;
      }
      step_from(*a, nodes[n], prop, *b);
    } else {
      eval(nodes[n], *b);
    }
    bool any = false;
    double earliest = 0.0;
    for (std::size_t k = 0; k < n_ev_; ++k) {
      root_at[k] = -1.0;
      double db = 0.0;
      const double gb = event_value(ev_[k], *b, &db, nullptr);
      if (!armed[k]) {
        armed[k] = gb >= 0.0;
        ga[k] = gb;
        da[k] = db;
        continue;
      }
      const EventFn& e = ev_[k];
      auto value = [this, &e](const Point& p) { return event_value(e, p, nullptr, nullptr); };
      auto slope = [this, &e](const Point& p) {
        double d = 0.0;
        event_value(e, p, &d, nullptr);
        return d;
      };
      auto curvature = [this, &e](const Point& p) {
        double dd = 0.0;
        event_value(e, p, nullptr, &dd);
        return dd;
      };
      const double span = b->tau - a->tau;
      const double rel = std::min(1e-10, 1e-13 / std::max(span, 1e-300));
      double tk = -1.0;
      if (gb < 0.0) {
        tk = bracketed_newton(*a, *b, rel, ev, value, slope, pr);
      } else if (ga[k] > 0.0 && da[k] < 0.0 && db > 0.0) {
        // a dip between the nodes: the minimum, and a root before it if it is below 0
        bracketed_newton(*a, *b, 1e-12, ev, slope, curvature, pc);
        // a dip counts only below rounding: 1e-12 of the function's terms (a function that starts
        // at 0 with a rounding-sized slope and curves away is no event)
        const int j = e.wheel;
        const int fi = j == 0 ? fn_current_right : fn_current_left;
        const AffinePiece& v = j == 0 ? pr_ : pl_;
        const double wj = T_[j][0] * pc.mode[0].w + T_[j][1] * pc.mode[1].w;
        const double scale = std::abs(e.k0) + std::abs(e.kw * wj) + std::abs(e.ki * pc.f[fi]) +
                             std::abs(e.kv * (v.value + v.slope * pc.tau));
        if (value(pc) < -1e-12 * scale) tk = bracketed_newton(*a, pc, rel, ev, value, slope, pr);
      }
      if (tk >= 0.0) {
        root_at[k] = tk;
        earliest = any ? std::min(earliest, tk) : tk;
        any = true;
      }
      ga[k] = gb;
      da[k] = db;
    }
    if (any) {
      fired.fill(false);
      for (std::size_t k = 0; k < n_ev_; ++k) {
        if (root_at[k] >= 0.0 && root_at[k] <= earliest + 2e-13) fired[ev_[k].index] = true;
      }
      t_event = earliest;
      return true;
    }
    std::swap(a, b);
  }
  return false;
}

double ExactRun::heading_at(double tau, const Point& p) const {
  double phi = phi_a_;
  for (int m = 0; m < 2; ++m) {
    if (yaw_coef_[m] != 0.0) phi += yaw_coef_[m] * mode_[m].omega_integral(tau, p.h[m]);
  }
  return phi;
}

// x += int v cos(phi), y += int v sin(phi) over [ta, tb] of the current interval.
void ExactRun::pose_advance(double ta, double tb, double& x, double& y) const {
  if (tb <= ta) return;
  if (yaw_zero_) {
    Point pa, pb;
    eval(ta, pa);
    eval(tb, pb);
    double dist = 0.0;
    for (int m = 0; m < 2; ++m) {
      if (speed_coef_[m] != 0.0) {
        dist += speed_coef_[m] *
                (mode_[m].omega_integral(tb, pb.h[m]) - mode_[m].omega_integral(ta, pa.h[m]));
      }
    }
    x += std::cos(phi_a_) * dist;
    y += std::sin(phi_a_) * dist;
    return;
  }
  // v e^{i phi}: only the modes' speeds and their integrals are needed
  auto f = [this](double tau) {
    double v = 0.0, phi = phi_a_;
    for (int m = 0; m < 2; ++m) {
      const Mode& md = mode_[m];
      if (!md.active()) continue;
      const V2 h = md.h_at(tau);
      const Lin& w = md.omega();
      v += speed_coef_[m] * (w.c0 + w.c1 * tau + dot(w.c, h));
      if (yaw_coef_[m] != 0.0) phi += yaw_coef_[m] * md.omega_integral(tau, h);
    }
    return std::complex<double>(v * std::cos(phi), v * std::sin(phi));
  };
  // piece by piece between the scan nodes (which follow the time constants), each by
  // Gauss-Kronrod 7-15, bisected until the Kronrod-Gauss difference (the error of the 7-point
  // Gauss rule; the 15-point Kronrod result kept is far more accurate, being exact to degree 22
  // against 13) is below 1e-8 of the piece's L1 norm or 1e-15 m
  using GK = boost::math::quadrature::gauss_kronrod<double, 15>;
  // at most this many panels per interval: a heading that turns absurdly fast (an input far out
  // of range) would otherwise bisect to the full depth everywhere
  int budget = 1024;
  auto adaptive = [&f, &budget](auto&& self, double a, double b, int depth) -> std::complex<double> {
    double err = 0.0, l1 = 0.0;
    const std::complex<double> q = GK::integrate(f, a, b, 0, 0.0, &err, &l1);
    // a non-finite integrand (values out of floating-point range) cannot be refined: return it,
    // and the caller reports the run as failed
    if (depth == 0 || --budget <= 0 || !std::isfinite(err) || err <= std::max(1e-8 * l1, 1e-15)) {
      return q;
    }
    const double mid = 0.5 * (a + b);
    return self(self, a, mid, depth - 1) + self(self, mid, b, depth - 1);
  };
  // the integrand is analytic on the interval: bisect where it needs it, not at every scan node
  const std::complex<double> z = adaptive(adaptive, ta, tb, 24);
  x += z.real();
  y += z.imag();
}

}  // namespace ddmr::exact_detail
