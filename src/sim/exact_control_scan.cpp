// The exact path's scan under speed control (docs/exact.md, "Speed control"): the modes' outputs
// at the scan nodes, extremes and sign changes by bracketed Newton, the closed-form power
// integrals cut at the sign changes, and the pose (closed form, or Gauss-Kronrod quadrature).
//
// (closed-loop modes, affine inputs of an interval) => (peaks, drawn and returned energies, pose)
#include <numbers>

#include "exact_control_run.hpp"

namespace ddmr::exact_detail {

void LoopRun::eval(double tau, LoopPoint& p) const {
  p.tau = tau;
  for (int m = 0; m < 2; ++m) p.h[m] = mode_[m].active() ? mode_[m].h_at(tau) : V2{};
  fill(p);
}

void LoopRun::step_from(const LoopPoint& prev, double tau, const std::array<M2, 2>& prop,
                        LoopPoint& p) const {
  p.tau = tau;
  for (int m = 0; m < 2; ++m) p.h[m] = mode_[m].active() ? prop[m] * prev.h[m] : V2{};
  fill(p);
}

void LoopRun::fill(LoopPoint& p) const { fill_at<true>(p); }

// kJets: the derivatives too (the scan's brackets and Newton); else the values only, the
// derivatives left 0 (the ends of an interval that quiet() proved: tracked, never bracketed).
template <bool kJets>
void LoopRun::fill_at(LoopPoint& p) const {
  std::array<Jet, 2> wm{}, um{}, im{};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    if constexpr (kJets) {
      // h' = A h, h'' = A^2 h, once for the mode's three outputs
      const V2 ah = mode_[m].A() * p.h[m], aah = mode_[m].A() * ah;
      wm[m] = LoopMode::jet(w_[m], p.tau, p.h[m], ah, aah);
      um[m] = LoopMode::jet(u_[m], p.tau, p.h[m], ah, aah);
      im[m] = LoopMode::jet(i_[m], p.tau, p.h[m], ah, aah);
    } else {
      auto value = [&](const Lin& y) { return y.c0 + y.c1 * p.tau + dot(y.c, p.h[m]); };
      wm[m].f = value(w_[m]);
      um[m].f = value(u_[m]);
      im[m].f = value(i_[m]);
    }
  }
  std::array<Jet, 2> u{};
  for (int j = 0; j < 2; ++j) {
    p.w[j] = T_[j][0] * wm[0] + T_[j][1] * wm[1];
    p.i[j] = T_[j][0] * im[0] + T_[j][1] * im[1];
    u[j] = T_[j][0] * um[0] + T_[j][1] * um[1];
    if (stuck_[j]) {
      // held at rest (its mode inactive): w = 0, u polynomial, i = u / R
      const Jet us = stuck_wheel_[j].u(p.tau);
      u[j] = kJets ? us : Jet{us.f, 0.0, 0.0};
      p.i[j] = (1.0 / c_.R) * u[j];
    }
  }
  // P_j = V_j i_j with V_j = u_j (no saturation inside the closed form)
  p.f[lf_power_right] = kJets ? product(u[0], p.i[0]) : Jet{u[0].f * p.i[0].f, 0.0, 0.0};
  p.f[lf_power_left] = kJets ? product(u[1], p.i[1]) : Jet{u[1].f * p.i[1].f, 0.0, 0.0};
  p.f[lf_power] = p.f[lf_power_right] + p.f[lf_power_left];
  p.f[lf_bus] = p.f[lf_power];
  p.f[lf_bus].f += c_.electronics;
  p.f[lf_speed] = speed_coef_[0] * wm[0] + speed_coef_[1] * wm[1];
  p.f[lf_current_right] = p.i[0];
  p.f[lf_current_left] = p.i[1];
  p.f[lf_u_right] = u[0];
  p.f[lf_u_left] = u[1];
}

// Scan nodes on [0, h] as the open-loop scan (exact_scan.cpp, ExactRun::grid): geometric from half
// the fastest time constant, spacing capped at twice the slowest one (an eighth of a period for
// an oscillating mode) while the exponentials last (40 slowest time constants), geometric after.
void LoopRun::grid(double h, std::vector<double>& nodes) const {
  nodes.clear();
  nodes.push_back(0.0);
  double rate_max = 0.0, rate_min = std::numeric_limits<double>::infinity(), cap_osc = rate_min;
  for (const LoopMode& m : mode_) {
    if (!m.active()) continue;
    rate_max = std::max(rate_max, m.rate_max());
    rate_min = std::min(rate_min, m.rate_min());
    if (m.is_complex()) cap_osc = std::min(cap_osc, 0.125 * 2.0 * std::numbers::pi / m.nu());
  }
  bool transient = false;
  for (const LoopMode& m : mode_) transient = transient || (m.active() && m.transient());
  // without a transient every function is a polynomial of degree <= 2 on the interval: the ends
  // bracket its one extremum, and its roots follow from it (scan_pair)
  if (stuck_[0] || stuck_[1]) {
    // a stuck wheel's power u^2 / R is a quartic: eight equal pieces between the other nodes, so
    // that each holds at most one extremum of it (its u is quadratic)
    for (int k = 1; k < 8; ++k) nodes.push_back(h * k / 8.0);
  }
  if (!transient || rate_max == 0.0 || !std::isfinite(rate_max) || !(rate_min > 0.0)) {
    nodes.push_back(h);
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
  if (stuck_[0] || stuck_[1]) std::sort(nodes.begin(), nodes.end());
  nodes.push_back(h);
}

void LoopRun::track(const LoopPoint& p) {
  acc_.track(p.f[lf_current_right].f, p.f[lf_current_left].f, p.f[lf_power].f, p.f[lf_speed].f);
  const double u = std::max(std::abs(p.f[lf_u_right].f), std::abs(p.f[lf_u_left].f));
  u_max_ = std::max(u_max_, u);
  u_interval_max_ = std::max(u_interval_max_, u);
}

// sum_{m,n} W_k,mn int u_m i_n over [a, b] for two weight sets k (int V_j i_j has the weights
// T_jm T_jn, a cross-mode product for the planar body's single motors; P's are their sum, in
// which the cross-mode weights cancel): each mode product formed once for both, and only where a
// weight is not 0.
std::array<double, 2> LoopRun::mode_products(const TauH& a, const TauH& b,
                                             const M2& W0, const M2& W1) const {
  std::array<double, 2> e{};
  // each mode's int h and int tau h over [a, b], the powers of tau and each output's transient
  // integrals, shared by the products
  std::array<LoopMode::TransientIntegrals, 2> gu{}, gi{};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    V2 H0, H1;
    mode_[m].h_integrals(a.tau, a.h[m], b.tau, b.h[m], H0, H1);
    gu[m] = LoopMode::transient_integrals(u_[m], H0, H1);
    gi[m] = LoopMode::transient_integrals(i_[m], H0, H1);
  }
  const LoopMode::PowerIntegrals d = LoopMode::power_integrals(a.tau, b.tau);
  const double w0s[2][2] = {{W0.a11, W0.a12}, {W0.a21, W0.a22}};
  const double w1s[2][2] = {{W1.a11, W1.a12}, {W1.a21, W1.a22}};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    for (int n = 0; n < 2; ++n) {
      if (!mode_[n].active()) continue;
      const double w0 = w0s[m][n], w1 = w1s[m][n];
      if (w0 == 0.0 && w1 == 0.0) continue;
      const double q = LoopMode::product(u_[m], gu[m], i_[n], gi[n], d, sylvester(pk_ui, m, n),
                                         {a.h[m], a.h[n]}, {b.h[m], b.h[n]});
      e[0] += w0 * q;
      e[1] += w1 * q;
    }
  }
  return e;
}

// int P_R, P_L or P over [a, b].
double LoopRun::power_integral(int fn, const TauH& a, const TauH& b) const {
  return mode_products(a, b, power_weights_[fn], M2{})[0] + stuck_power(fn, a.tau, b.tau);
}

double LoopRun::omega_integral(int m, double tau, V2 h) const {
  if (!mode_[m].active()) return 0.0;
  return mode_[m].integral(w_[m], 0.0, mode_[m].z0(), tau, h);
}

double LoopRun::speed_integral(const TauH& a, const TauH& b) const {
  double s = 0.0;
  for (int m = 0; m < 2; ++m) {
    if (speed_coef_[m] == 0.0 || !mode_[m].active()) continue;
    s += speed_coef_[m] * mode_[m].integral(w_[m], a.tau, a.h[m], b.tau, b.h[m]);
  }
  return s;
}

// Ends the current constant-sign piece of function fn at `at`.
void LoopRun::cut(int fn, const TauH& at) {
  TauH& from = last_cut_[fn];
  if (fn == lf_speed) {
    distance_ += std::abs(speed_integral(from, at));
  } else if (fn == lf_bus) {
    // int (P + P_e) over the piece; its negative part goes to the brake resistor
    const double e = power_integral(lf_power, from, at) + c_.electronics * (at.tau - from.tau);
    if (e < 0.0) brake_interval_ -= e;
  } else {
    // P = P_R + P_L: over a whole interval in which none of the three changed sign, the sum of
    // the two motors' integrals just taken (the scan's last cuts go in the order R, L, P)
    const bool whole = fn == lf_power && cuts_ == 0 && from.tau == 0.0;
    const double e = whole ? interval_net_[lf_power_right] + interval_net_[lf_power_left]
                           : power_integral(fn, from, at);
    (e > 0.0 ? drawn_ : returned_)[fn] += std::abs(e);
    interval_net_[fn] += e;
  }
  from = at;
}

// Between two scan nodes: the extremes of every function (a sign change of its derivative,
// located by bracketed Newton), and the roots of the functions cut at their sign changes (as the
// open-loop scan, exact_scan.cpp: values below 1e-12 of the larger of a pair carry no sign). A
// derivative carries no sign either below 1e-12 of rate |f| (rate: the fastest of the interval's
// modes): where the loops track exactly, e^{A tau} z0 is of rounding size and so are the
// derivatives of the constant pieces (cruise), which would otherwise send Newton after a
// critical point at every node; an extremum missed that way moves a peak by less than 1e-12 |f|
// times the ratio of the fastest to the slowest rate over a node spacing.
void LoopRun::scan_pair(const LoopPoint& a, const LoopPoint& b) {
  LoopPoint& pc = newton_c_;
  LoopPoint& pr = newton_r_;
  auto sign = [](double v, double scale) {
    return std::abs(v) <= 1e-12 * scale ? 0 : (v > 0.0 ? 1 : -1);
  };
  auto ev = [this](double t, LoopPoint& p) { eval(t, p); };
  for (int fn = 0; fn < lf_count; ++fn) {
    if (fn == lf_bus && c_.regeneration) continue;
    const bool is_cut = fn <= lf_bus;
    const double dscale = std::max({std::abs(a.f[fn].d), std::abs(b.f[fn].d),
                                    rate_ * std::max(std::abs(a.f[fn].f), std::abs(b.f[fn].f))});
    const int sda = sign(a.f[fn].d, dscale), sdb = sign(b.f[fn].d, dscale);
    auto value = [fn](const LoopPoint& p) { return p.f[fn].f; };
    auto slope = [fn](const LoopPoint& p) { return p.f[fn].d; };
    auto curvature = [fn](const LoopPoint& p) { return p.f[fn].dd; };
    if (sda * sdb < 0) {
      // 1e-7 of the bracket: a peak off by ~1e-14 of f'' (b - a)^2 (exact_scan.cpp)
      bracketed_newton(a, b, 1e-7, ev, slope, curvature, pc);
      track(pc);
      if (is_cut) {
        const double fscale =
            std::max({std::abs(a.f[fn].f), std::abs(pc.f[fn].f), std::abs(b.f[fn].f)});
        const int sa = sign(a.f[fn].f, fscale), sc = sign(pc.f[fn].f, fscale),
                  sb = sign(b.f[fn].f, fscale);
        if (sa * sc < 0) {
          bracketed_newton(a, pc, 1e-10, ev, value, slope, pr);
          if (fn <= lf_power) ++cuts_;
          cut(fn, pr);
        }
        if (sc * sb < 0) {
          bracketed_newton(pc, b, 1e-10, ev, value, slope, pr);
          if (fn <= lf_power) ++cuts_;
          cut(fn, pr);
        }
      }
    } else if (is_cut) {
      const double fscale = std::max(std::abs(a.f[fn].f), std::abs(b.f[fn].f));
      if (sign(a.f[fn].f, fscale) * sign(b.f[fn].f, fscale) < 0) {
        bracketed_newton(a, b, 1e-10, ev, value, slope, pr);
        if (fn <= lf_power) ++cuts_;
        cut(fn, pr);
      }
    }
  }
}

// Bounds every output over [0, h] by its affine part plus |c| times a bound on the transient's norm
// (LoopMode::transient_bound), and the powers by interval products: true if they prove that no
// controller output reaches the supply voltage, no current, power or speed exceeds its peak so
// far, and no function cut at its sign changes (P_R, P_L, P, the speed, the bus) changes sign.
bool LoopRun::quiet(double h) const {
  if (stuck_[0] || stuck_[1]) return false;  // (the bounds below are of the modes only)
  std::array<double, 2> B{};
  for (int m = 0; m < 2; ++m) B[m] = mode_[m].active() ? mode_[m].transient_bound(h) : 0.0;
  struct Range {
    double lo, hi;
  };
  // sum_m k_m y_m (y_m = c0 + c1 tau + c . h_m) over [0, h]
  // (|c|: the outputs' c are constants of the run, their norms formed once)
  auto range = [&](const std::array<Lin, 2>& y, const std::array<double, 2>& k, double norm_c) {
    double a0 = 0.0, a1 = 0.0, e = 0.0;
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active() || k[m] == 0.0) continue;
      a0 += k[m] * y[m].c0;
      a1 += k[m] * (y[m].c0 + y[m].c1 * h);
      e += std::abs(k[m]) * norm_c * B[m];
    }
    return Range{std::min(a0, a1) - e, std::max(a0, a1) + e};
  };
  auto times = [](Range x, Range y) {
    const double p[4] = {x.lo * y.lo, x.lo * y.hi, x.hi * y.lo, x.hi * y.hi};
    return Range{std::min({p[0], p[1], p[2], p[3]}), std::max({p[0], p[1], p[2], p[3]})};
  };
  auto signed_strictly = [](Range x) { return x.lo > 0.0 || x.hi < 0.0; };
  const Peaks& pk = acc_.peaks();
  const double pk_i[2] = {pk.current_right_A, pk.current_left_A};
  std::array<Range, 2> P{};
  for (int j = 0; j < 2; ++j) {
    const std::array<double, 2> k{T_[j][0], T_[j][1]};
    const Range u = range(u_, k, norm_cu_), i = range(i_, k, norm_ci_);
    if (!(std::max(-u.lo, u.hi) < ctl_.supply_voltage)) return false;
    if (!(std::max(-i.lo, i.hi) <= pk_i[j])) return false;
    P[j] = times(u, i);
    if (!signed_strictly(P[j])) return false;
  }
  const Range Pt{P[0].lo + P[1].lo, P[0].hi + P[1].hi};
  if (!signed_strictly(Pt) || !(Pt.hi <= pk.power_W) || !(-Pt.lo <= pk.regen_power_W)) return false;
  if (!c_.regeneration && !signed_strictly(Range{Pt.lo + c_.electronics, Pt.hi + c_.electronics}))
    return false;
  const Range v = range(w_, speed_coef_, 1.0);  // |c_w| = |(1, 0)|
  // the speed: of one sign, or identically 0 (a turn in place of the planar body)
  const bool v_zero = v.lo == 0.0 && v.hi == 0.0;
  if (!v_zero && !signed_strictly(v)) return false;
  return std::max(-v.lo, v.hi) <= pk.speed_mps;
}

// The scan's grid on [0, h] and its exponentials, formed once per interval length (NodeExps,
// shared by the event search and the scan of one interval): node n's transient is
// e^{A tau_n} z0. Null: not cached (the grid is in `nodes`, the caller forms the exponentials).
const NodeExps* LoopRun::grid_exps(double h, std::vector<double>& nodes) const {
  thread_local NodeExpsCache caches;
  bool transient = false;
  int tag = 0;
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    tag |= 1 << m;
    transient = transient || mode_[m].transient();
  }
  if (transient) tag |= 4;
  if (stuck_[0] || stuck_[1]) tag |= 16;  // (its grid has the equal pieces too)
  const NodeExps* cache =
      caches.get(h, tag, mode_, nodes, [this](double hh, std::vector<double>& t) { grid(hh, t); });
  if (cache == nullptr) grid(h, nodes);
  return cache;
}

void LoopRun::node_at(const NodeExps* cache, const std::vector<double>& tn, std::size_t n,
                      double h, LoopPoint& p) const {
  p.tau = n + 1 == tn.size() ? h : tn[n];  // the last offset is h itself
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active() || !mode_[m].transient()) {
      p.h[m] = V2{};
      continue;
    }
    p.h[m] = (cache ? cache->E[m][n] : mode_[m].expm(p.tau)) * mode_[m].z0();
  }
}

void LoopRun::scan(double h, std::vector<double>& nodes, LoopPoint& pend) {
  const NodeExps* cache = grid_exps(h, nodes);
  const std::vector<double>& tn = cache ? cache->tau : nodes;
  // the nodes from the cache (or formed the same way here); the grid ends at h itself (exactly:
  // the next interval starts there)
  auto node = [&](std::size_t n, LoopPoint& p, bool jets) {
    node_at(cache, tn, n, h, p);  // e^{A tau_n} z0, from the cache or formed the same way
    if (jets) {
      fill_at<true>(p);
    } else {
      fill_at<false>(p);
    }
  };
  // the scan's two ends in turn: a scratch point and pend, so that after an odd number of steps
  // (a quiet or a polynomial interval: one) the last is in pend already
  LoopPoint* left = &scan_other_;
  LoopPoint* right = &pend;
  // an interval may be proved quiet (a polynomial one too: its bounds are then exact ranges of
  // the affine outputs): its start's values first, its jets only if the proof fails
  u_interval_max_ = 0.0;
  node(0, *left, false);
  track(*left);
  for (int fn = 0; fn <= lf_bus; ++fn) last_cut_[fn] = *left;
  brake_interval_ = 0.0;
  interval_net_ = {};
  cuts_ = 0;
  if (quiet(h)) {
    // no output can reach the supply, raise a peak or change sign inside: the ends are all the
    // scan would use (its interior nodes would find nothing), so the same result from them (the
    // values: the run reads no derivative at an interval's end)
    node(tn.size() - 1, *right, false);
    track(*right);
    std::swap(left, right);
  } else {
    fill_at<true>(*left);
    for (std::size_t n = 1; n < tn.size(); ++n) {
      node(n, *right, true);
      track(*right);
      scan_pair(*left, *right);
      std::swap(left, right);
    }
  }
  if (left != &pend) pend = *left;
  end_ = pend;
  int first = 0;
  if (last_cut_[lf_power_right].tau == 0.0 && last_cut_[lf_power_left].tau == 0.0) {
    // neither motor's power changed sign: both integrals over the whole interval from one set of
    // mode products
    std::array<double, 2> e =
        mode_products(last_cut_[lf_power_right], pend, power_weights_[lf_power_right],
                      power_weights_[lf_power_left]);
    for (int j = 0; j < 2; ++j) {
      e[j] += stuck_power(j, 0.0, pend.tau);
      (e[j] > 0.0 ? drawn_ : returned_)[j] += std::abs(e[j]);
      interval_net_[j] += e[j];
      last_cut_[j] = pend;
    }
    first = lf_power;
  }
  for (int fn = first; fn <= lf_bus; ++fn) {
    if (fn == lf_bus && c_.regeneration) continue;
    cut(fn, pend);
  }
}

double LoopRun::heading_at(double tau, const TauH& p) const {
  double phi = phi_a_;
  if (tau == 0.0) return phi;  // (the integrals from 0 to 0 are exactly 0)
  for (int m = 0; m < 2; ++m) {
    if (yaw_coef_[m] != 0.0) phi += yaw_coef_[m] * omega_integral(m, tau, p.h[m]);
  }
  return phi;
}

// x += int v cos(phi), y += int v sin(phi) over [ta, tb] of the current interval.
void LoopRun::pose_advance(double ta, double tb, double& x, double& y) const {
  if (tb <= ta) return;
  // a turn in place of the planar body: the sum mode at rest, v = 0
  if (c_.dynamics == DynamicsModel::planar && !mode_[0].active()) return;
  if (yaw_zero_) {
    TauH pa, pb;
    pa.tau = ta;
    pb.tau = tb;
    for (int m = 0; m < 2; ++m) {
      pa.h[m] = mode_[m].active() ? mode_[m].h_at(ta) : V2{};
      pb.h[m] = mode_[m].active() ? mode_[m].h_at(tb) : V2{};
    }
    const double dist = speed_integral(pa, pb);
    x += std::cos(phi_a_) * dist;
    y += std::sin(phi_a_) * dist;
    return;
  }
  if (constant_curvature_) {  // (no transient: h = 0 at every tau)
    // v and phi' affine and proportional (no transient: the reference's arc, line or turn): the
    // path has the constant curvature k = dphi/ds, and the chord follows from the heading change
    // dphi and the distance ds over [ta, tb]: (dx, dy) = ds (cos phi_a sinc(dphi) - sin phi_a
    // vers(dphi), sin phi_a sinc(dphi) + cos phi_a vers(dphi)), sinc(d) = sin(d)/d,
    // vers(d) = (1 - cos d)/d = 2 sin^2(d/2)/d
    TauH pa, pb;
    pa.tau = ta;
    pb.tau = tb;
    const double ds = speed_integral(pa, pb);
    const double phi0 = heading_at(ta, pa), dphi = heading_at(tb, pb) - phi0;
    double sinc = 1.0, vers = 0.0;
    if (std::abs(dphi) > 1e-4) {
      sinc = std::sin(dphi) / dphi;
      const double sh = std::sin(0.5 * dphi);
      vers = 2.0 * sh * sh / dphi;
    } else {
      // series to d^4: the truncation is below 1e-17 for |d| <= 1e-4
      const double d2 = dphi * dphi;
      sinc = 1.0 - d2 / 6.0 + d2 * d2 / 120.0;
      vers = 0.5 * dphi * (1.0 - d2 / 12.0);
    }
    const double c = std::cos(phi0), sn = std::sin(phi0);
    x += ds * (c * sinc - sn * vers);
    y += ds * (sn * sinc + c * vers);
    return;
  }
  auto f = [this](double tau) {
    double v = 0.0, phi = phi_a_;
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active()) continue;
      const V2 h = mode_[m].h_at(tau);
      v += speed_coef_[m] * mode_[m].jet(w_[m], tau, h).f;
      if (yaw_coef_[m] != 0.0) phi += yaw_coef_[m] * omega_integral(m, tau, h);
    }
    return std::complex<double>(v * std::cos(phi), v * std::sin(phi));
  };
  // a short interval (a sampled follower's: 50 ms at 20 Hz, where the P3-DX's loops decay at
  // ~96 1/s), on which the transients decay by at most e^-6 and the heading turns by at most
  // 0.5 rad: 10-point Gauss-Legendre, whose error for e^{-lambda tau} with lambda h <= 6 is below
  // 2e-14 of the integral (the remainder h (lambda h)^20 (10!)^4 / (21 (20!)^3) against the
  // integral's h (1 - e^{-6}) / 6); else the adaptive Gauss-Kronrod
  // the transients at both ends: z0 at the interval's start, the scan's end point at its end
  TauH pa, pb;
  pa.tau = ta;
  pb.tau = tb;
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    pa.h[m] = ta == 0.0 && mode_[m].transient() ? mode_[m].z0() : mode_[m].h_at(ta);
    pb.h[m] = tb == end_.tau ? end_.h[m] : mode_[m].h_at(tb);
  }
  if (rate_ * (tb - ta) <= 6.0 && std::abs(heading_at(tb, pb) - heading_at(ta, pa)) <= 0.5) {
    using GL = boost::math::quadrature::gauss<double, 10>;
    thread_local NodeExpsCache caches;
    thread_local std::vector<double> taus;
    const int tag = (mode_[0].active() ? 1 : 0) | (mode_[1].active() ? 2 : 0) | 8;
    if (ta != 0.0) {
      const std::complex<double> z = GL::integrate(f, ta, tb);
      x += z.real();
      y += z.imag();
      return;
    }
    auto make_taus = [](double hh, std::vector<double>& t) {
      t.clear();
      for (double xi : GL::abscissa()) {
        t.push_back(0.5 * hh * (1.0 - xi));
        t.push_back(0.5 * hh * (1.0 + xi));
      }
    };
    const NodeExps* cache = caches.get(tb, tag, mode_, taus, make_taus);
    if (cache == nullptr) make_taus(tb, taus);
    const std::vector<double>& tn = cache ? cache->tau : taus;
    // from the interval's start (every sampled leg's interval): the nodes' exponentials once per
    // interval length (NodeExps); node pairs tau = (h/2)(1 -+ x_i), weight (h/2) w_i
    const auto& ws = GL::weights();
    // (cos, sin) of phi = phi_a + d: the rotation by phi_a once, cos d and sin d by their series
    // (|d| <= 0.5 here; the number of terms below)
    // the heading change d(tau) = sum_m yaw_m int_0^tau w_m = sum_m yaw_m (c0 tau + c1 tau^2 / 2
    // + g_m . (h - z0)), g_m = A^{-T} c (omega_integral's terms, the constant parts once)
    std::array<V2, 2> g{};
    std::array<double, 2> gz{};
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active()) continue;
      g[m] = mode_[m].ainv_transpose(w_[m].c);
      gz[m] = dot(g[m], mode_[m].z0());
    }
    // the speed and the heading change at each node, then (cos d, sin d) by their series to the
    // fewest terms that the largest |d| of the interval needs
    std::array<double, 10> vn{}, dn{};  // the 10 Gauss nodes
    double d_max = 0.0;
    for (std::size_t n = 0; n < tn.size(); ++n) {
      const double tau = tn[n];
      double v = 0.0, d = 0.0;
      for (int m = 0; m < 2; ++m) {
        if (!mode_[m].active()) continue;
        const V2 h = mode_[m].transient()
                         ? (cache ? cache->E[m][n] : mode_[m].expm(tau)) * mode_[m].z0()
                         : V2{};
        const Lin& w = w_[m];
        v += speed_coef_[m] * (w.c0 + w.c1 * tau + dot(w.c, h));
        if (yaw_coef_[m] != 0.0)
          d += yaw_coef_[m] * (w.c0 * tau + 0.5 * w.c1 * tau * tau + dot(g[m], h) - gz[m]);
      }
      vn[n] = v;
      dn[n] = d;
      d_max = std::max(d_max, std::abs(d));
    }
    // Horner in d^2 with the reciprocals 1 / ((2k)(2k - 1)) and 1 / ((2k + 1)(2k)), k = K..1:
    // K terms leave out d^(2K+2) / (2K+2)! of cos d and less of sin d / d; K is the least with
    // d_max^(2K+2) / (2K+2)! <= 1e-18 (K = 7 at |d| = 0.5, the bound here; 9 would serve to 1.04)
    static constexpr auto kCos = [] {
      std::array<double, 10> c{};
      for (int k = 1; k <= 9; ++k) c[k] = 1.0 / ((2.0 * k) * (2.0 * k - 1.0));
      return c;
    }();
    static constexpr auto kSin = [] {
      std::array<double, 10> c{};
      for (int k = 1; k <= 9; ++k) c[k] = 1.0 / ((2.0 * k + 1.0) * (2.0 * k));
      return c;
    }();
    // reach[K]: the largest d_max that K terms serve, (1e-18 (2K+2)!)^(1 / (2K+2))
    static const auto kReach = [] {
      std::array<double, 10> r{};
      double fact = 2.0;  // (2k + 2)!
      for (int k = 1; k <= 9; ++k) {
        fact *= (2.0 * k + 1.0) * (2.0 * k + 2.0);
        r[k] = std::pow(1e-18 * fact, 1.0 / (2.0 * k + 2.0));
      }
      return r;
    }();
    int K = 1;
    while (K < 9 && d_max > kReach[K]) ++K;
    double sx = 0.0, sy = 0.0;
    for (std::size_t n = 0; n < tn.size(); ++n) {
      const double d = dn[n];
      double cd = 1.0, sd = 1.0;
      const double d2 = d * d;
      for (int k = K; k >= 1; --k) {
        cd = 1.0 - cd * d2 * kCos[k];
        sd = 1.0 - sd * d2 * kSin[k];
      }
      sd *= d;
      const double wt = ws[n / 2] * vn[n];
      sx += wt * cd;
      sy += wt * sd;
    }
    const double c0 = std::cos(phi_a_), s0 = std::sin(phi_a_);
    x += 0.5 * tb * (c0 * sx - s0 * sy);
    y += 0.5 * tb * (s0 * sx + c0 * sy);
    return;
  }
  const std::complex<double> z = adaptive_gauss_kronrod(f, ta, tb);
  x += z.real();
  y += z.imag();
}

// The reference pose over the interval [0, h]: v_ref = (r/2)(r_R + r_L), phi_ref' = q (r_R - r_L),
// both affine in tau, so phi_ref is quadratic; the position in closed form on a straight piece,
// else by the quadrature.
void LoopRun::reference_advance(double h) {
  const double s0 = 0.5 * c_.r * (ref0_[0] + ref0_[1]), s1 = 0.5 * c_.r * (ref1_[0] + ref1_[1]);
  const double d0 = c_.q * (ref0_[0] - ref0_[1]), d1 = c_.q * (ref1_[0] - ref1_[1]);
  const double phi0 = phir_;
  if (d0 == 0.0 && d1 == 0.0) {
    const double dist = s0 * h + 0.5 * s1 * h * h;
    xr_ += std::cos(phi0) * dist;
    yr_ += std::sin(phi0) * dist;
  } else {
    if (s0 != 0.0 || s1 != 0.0) {
      auto f = [=](double tau) {
        const double v = s0 + s1 * tau, phi = phi0 + d0 * tau + 0.5 * d1 * tau * tau;
        return std::complex<double>(v * std::cos(phi), v * std::sin(phi));
      };
      const std::complex<double> z = adaptive_gauss_kronrod(f, 0.0, h);
      xr_ += z.real();
      yr_ += z.imag();
    }
    phir_ = phi0 + d0 * h + 0.5 * d1 * h * h;
  }
}

}  // namespace ddmr::exact_detail

namespace ddmr::exact_detail {

// y = k0 + kw w_j + ki i_j + kv u_j and its first two time derivatives at p.
double LoopRun::event_value(const LoopEvent& e, const LoopPoint& p, double* d, double* dd) const {
  const int j = e.wheel;
  if (e.coupled != 0) {
    // -a^+ or a^- of the held wheel (drive_modes.hpp, as drive_event_values), the controller's
    // outputs the requested voltages; affine in (u, w) inside its gear branch, so its rates are
    // its change along (u', w') and (u'', w'') over a step small enough to stay in the branch
    auto g = [&](double uR, double uL, double wR, double wL) {
      DriveInputs in;
      in.V = {uR, uL};
      in.w = {wR, wL};
      in.heading = phi_a_;
      const DriveEval ev = evaluate_drive(c_, dm_, in);
      const double a = breakaway_acceleration(c_, dm_, static_cast<std::size_t>(j), e.coupled, in, ev);
      return e.coupled > 0 ? -a : a;
    };
    const Jet &uR = p.f[lf_u_right], &uL = p.f[lf_u_left];
    const double v = g(uR.f, uL.f, p.w[0].f, p.w[1].f);
    const double size = 1.0 + std::max({std::abs(uR.f), std::abs(uL.f), std::abs(p.w[0].f),
                                        std::abs(p.w[1].f)});
    auto along = [&](double a, double b, double c, double e2) {
      const double n = std::max({std::abs(a), std::abs(b), std::abs(c), std::abs(e2)});
      if (!(n > 0.0)) return 0.0;
      const double eps = 1e-7 * size / n;
      return (g(uR.f + eps * a, uL.f + eps * b, p.w[0].f + eps * c, p.w[1].f + eps * e2) - v) / eps;
    };
    if (d != nullptr) *d = along(uR.d, uL.d, p.w[0].d, p.w[1].d);
    if (dd != nullptr) *dd = along(uR.dd, uL.dd, p.w[0].dd, p.w[1].dd);
    return v;
  }
  const Jet& u = p.f[j == 0 ? lf_u_right : lf_u_left];
  if (d != nullptr) *d = e.kw * p.w[j].d + e.ki * p.i[j].d + e.kv * u.d;
  if (dd != nullptr) *dd = e.kw * p.w[j].dd + e.ki * p.i[j].dd + e.kv * u.dd;
  return e.k0 + e.kw * p.w[j].f + e.ki * p.i[j].f + e.kv * u.f;
}

// The first event of the mode on (0, h], by the open loop's rule (ExactRun::find_event): a
// function fires where it goes from >= 0 to < 0; followed on the scan's nodes, a sign change
// brackets a root and a minimum below 0 between two non-negative nodes brackets one; the roots
// refined by bracketed Newton on the closed form to 1e-13 s; every function whose root lies
// within 2e-13 s of the earliest fires with it.
bool LoopRun::events_excluded(double h) const {
  std::array<double, 2> B{};
  for (int m = 0; m < 2; ++m) B[m] = mode_[m].active() ? mode_[m].transient_bound(h) : 0.0;
  for (std::size_t k = 0; k < n_ev_; ++k) {
    const LoopEvent& e = ev_[k];
    if (e.coupled != 0) return false;  // (no affine bound: the walk decides)
    const int j = e.wheel;
    double lo = 0.0;
    if (stuck_[j]) {
      // w = 0: g = k0 + (ki / R + kv) u with u quadratic, its least value on [0, h] exactly
      const StuckWheel& sw = stuck_wheel_[j];
      const double a = e.ki / c_.R + e.kv;
      auto g = [&](double t) { return e.k0 + a * sw.u(t).f; };
      lo = std::min(g(0.0), g(h));
      if (sw.U2 != 0.0) {
        const double tv = -sw.U1 / (2.0 * sw.U2);
        if (tv > 0.0 && tv < h) lo = std::min(lo, g(tv));
      }
    } else {
      lo = slipping_lower_bound(e, 0.0, h, B);
    }
    // a margin of rounding: a function that starts at its root (the event just taken) is not
    // excluded, and the walk below decides it
    if (!(lo > 1e-9 * (std::abs(e.k0) + std::abs(lo)))) return false;
  }
  return true;
}

double LoopRun::slipping_lower_bound(const LoopEvent& e, double ta, double tb,
                                     const std::array<double, 2>& B) const {
  // sum_m T_jm (kw w_m + ki i_m + kv u_m): its affine part at both ends, less |c| times the
  // bound B_m on each mode's transient over [ta, tb]
  const int j = e.wheel;
  const V2 cv = e.kw * cw_ + e.ki * ci_ + e.kv * cu_;
  double a0 = e.k0, a1 = e.k0, spread = 0.0;
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active() || T_[j][m] == 0.0) continue;
    const double t = T_[j][m];
    const double c0 = e.kw * w_[m].c0 + e.ki * i_[m].c0 + e.kv * u_[m].c0;
    const double c1 = e.kw * w_[m].c1 + e.ki * i_[m].c1 + e.kv * u_[m].c1;
    a0 += t * (c0 + c1 * ta);
    a1 += t * (c0 + c1 * tb);
    spread += std::abs(t) * LoopMode::norm(cv) * B[m];
  }
  return std::min(a0, a1) - spread;
}

bool LoopRun::dip_excluded(const LoopEvent& e, const LoopPoint& a, const LoopPoint& b) const {
  if (e.coupled != 0 || stuck_[e.wheel]) return false;
  // each mode's transient bounded from the first node over the piece: above 0, the dip cannot
  // reach a root
  std::array<double, 2> B{};
  for (int m = 0; m < 2; ++m) {
    B[m] = mode_[m].active() ? mode_[m].transient_bound_from(a.h[m], b.tau - a.tau) : 0.0;
  }
  const double lo = slipping_lower_bound(e, a.tau, b.tau, B);
  return lo > 1e-9 * (std::abs(e.k0) + std::abs(lo));
}

bool LoopRun::find_event(double h, std::vector<double>& nodes, double& t_event,
                         std::array<bool, kDriveEventCount>& fired) {
  // every function bounded away from 0 on the interval: no event, without the walk
  if (events_excluded(h)) return false;
  const NodeExps* cache = grid_exps(h, nodes);
  const std::vector<double>& tn = cache ? cache->tau : nodes;
  LoopPoint& pa = find_a_;
  LoopPoint& pb = find_b_;
  LoopPoint& pc = newton_c_;
  LoopPoint& pr = newton_r_;
  LoopPoint* a = &pa;
  LoopPoint* b = &pb;
  eval(0.0, *a);
  std::array<double, kDriveEventCount> ga{}, da{}, root_at{};
  std::array<bool, kDriveEventCount> armed{};
  for (std::size_t k = 0; k < n_ev_; ++k) {
    ga[k] = event_value(ev_[k], *a, &da[k], nullptr);
    armed[k] = ga[k] >= 0.0;
  }
  auto ev = [this](double t, LoopPoint& p) { eval(t, p); };
  for (std::size_t n = 1; n < tn.size(); ++n) {
    node_at(cache, tn, n, h, *b);
    fill(*b);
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
      const LoopEvent& e = ev_[k];
      auto value = [this, &e](const LoopPoint& p) { return event_value(e, p, nullptr, nullptr); };
      auto slope = [this, &e](const LoopPoint& p) {
        double d = 0.0;
        event_value(e, p, &d, nullptr);
        return d;
      };
      auto curvature = [this, &e](const LoopPoint& p) {
        double dd = 0.0;
        event_value(e, p, nullptr, &dd);
        return dd;
      };
      const double span = b->tau - a->tau;
      const double rel = std::min(1e-10, 1e-13 / std::max(span, 1e-300));
      double tk = -1.0;
      if (gb < 0.0) {
        tk = bracketed_newton(*a, *b, rel, ev, value, slope, pr);
      } else if (ga[k] > 0.0 && da[k] < 0.0 && db > 0.0 && !dip_excluded(e, *a, *b)) {
        // a dip between the nodes: the minimum, and a root before it if it is below rounding
        // (1e-12 of the function's terms)
        bracketed_newton(*a, *b, 1e-12, ev, slope, curvature, pc);
        const int j = e.wheel;
        const double scale = std::abs(e.k0) + std::abs(e.kw * pc.w[j].f) +
                             std::abs(e.ki * pc.i[j].f) +
                             std::abs(e.kv * pc.f[j == 0 ? lf_u_right : lf_u_left].f);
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

}  // namespace ddmr::exact_detail
