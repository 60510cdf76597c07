// Closed-form solution of the linear drive model (include/ddmr/exact.hpp, docs/exact.md).
#include "ddmr/sim/exact.hpp"

#include "ddmr/base/interrupt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <fmt/format.h>

#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/inputs/signal.hpp"
#include "ddmr/sim/validate.hpp"

namespace ddmr {
namespace {

struct V2 {
  double a = 0.0, b = 0.0;
};
inline V2 operator+(V2 x, V2 y) { return {x.a + y.a, x.b + y.b}; }
inline V2 operator-(V2 x, V2 y) { return {x.a - y.a, x.b - y.b}; }
inline V2 operator*(double s, V2 x) { return {s * x.a, s * x.b}; }
inline double dot(V2 x, V2 y) { return x.a * y.a + x.b * y.b; }

struct M2 {
  double a11 = 0.0, a12 = 0.0, a21 = 0.0, a22 = 0.0;
  V2 operator*(V2 v) const { return {a11 * v.a + a12 * v.b, a21 * v.a + a22 * v.b}; }
};

/// A symmetric 2 x 2 matrix [[s11, s12], [s12, s22]].
struct Sym {
  double s11 = 0.0, s12 = 0.0, s22 = 0.0;
  double form(V2 h) const { return s11 * h.a * h.a + 2.0 * s12 * h.a * h.b + s22 * h.b * h.b; }
};

/// A scalar function of a mode on one interval: y(tau) = c0 + c1 tau + c . h(tau), h = e^{A tau} z0.
struct Lin {
  double c0 = 0.0, c1 = 0.0;
  V2 c;
};

/// int_{ta}^{tb} (q0 + q1 tau)(r0 + r1 tau) dtau.
double poly_product_integral(double q0, double q1, double r0, double r1, double ta, double tb) {
  const double d1 = tb - ta;
  const double d2 = (tb - ta) * (tb + ta);
  const double d3 = (tb - ta) * (tb * tb + tb * ta + ta * ta);
  return q0 * r0 * d1 + 0.5 * (q0 * r1 + q1 * r0) * d2 + q1 * r1 * d3 / 3.0;
}

/// Solves the 3 x 3 system m x = rhs by Gaussian elimination with partial pivoting.
std::array<double, 3> solve3(std::array<std::array<double, 3>, 3> m, std::array<double, 3> rhs) {
  for (int col = 0; col < 3; ++col) {
    int piv = col;
    for (int r = col + 1; r < 3; ++r) {
      if (std::abs(m[r][col]) > std::abs(m[piv][col])) piv = r;
    }
    std::swap(m[col], m[piv]);
    std::swap(rhs[col], rhs[piv]);
    for (int r = col + 1; r < 3; ++r) {
      const double f = m[r][col] / m[col][col];
      for (int k = col; k < 3; ++k) m[r][k] -= f * m[col][k];
      rhs[r] -= f * rhs[col];
    }
  }
  std::array<double, 3> x{};
  for (int r = 2; r >= 0; --r) {
    double s = rhs[r];
    for (int k = r + 1; k < 3; ++k) s -= m[r][k] * x[k];
    x[r] = s / m[r][r];
  }
  return x;
}

/// Values and first two time derivatives of a mode's speed and current at one time.
struct ModeValue {
  double w = 0.0, dw = 0.0, ddw = 0.0;
  double i = 0.0, di = 0.0, ddi = 0.0;
};

/// One mode: J w' = K_t' i - B_m' w, L i' = V - R i - K_e' w (or i = (V - K_e' w)/R when L = 0),
/// x = (w, i) (x = w when L = 0), x' = A x + b V. Constant part set once; the interval part
/// (particular solution and z0) at each interval.
class Mode {
 public:
  void init(const DriveConstants& c, double J) {
    R_ = c.R;
    Ke_ = c.Ke;
    D_ = c.R * c.Bm + c.Kt * c.Ke;  // > 0
    J_ = J;
    inductive_ = c.L > 0.0;
    if (inductive_) {
      // A = [[-B/J, K_t/J], [-K_e/L, -R/L]], A^-1 = [[-R J, -K_t L], [K_e J, -B L]] / D
      A_ = {-c.Bm / J, c.Kt / J, -c.Ke / c.L, -c.R / c.L};
      Ainv_ = {-c.R * J / D_, -c.Kt * c.L / D_, c.Ke * J / D_, -c.Bm * c.L / D_};
      g_ = {c.Kt / D_, c.Bm / D_};  // A^-1 b = -g: steady state per volt
      const double mu = 0.5 * (A_.a11 + A_.a22);
      const double half_diff = 0.5 * (A_.a11 - A_.a22);
      const double disc = half_diff * half_diff + A_.a12 * A_.a21;
      const double det = A_.a11 * A_.a22 - A_.a12 * A_.a21;
      if (disc >= 0.0) {
        complex_ = false;
        fast_ = mu - std::sqrt(disc);  // no cancellation: mu < 0
        slow_ = det / fast_;           // product of the eigenvalues, without cancellation
        rate_max_ = -fast_;
        rate_min_ = -slow_;
      } else {
        complex_ = true;
        mu_ = mu;
        nu_ = std::sqrt(-disc);
        rate_max_ = std::sqrt(det);
        rate_min_ = -mu;
      }
      // Lyapunov solutions A^T X + X A = E for the three symmetric basis matrices E.
      const std::array<std::array<double, 3>, 3> m{{{2.0 * A_.a11, 2.0 * A_.a21, 0.0},
                                                    {A_.a12, A_.a11 + A_.a22, A_.a21},
                                                    {0.0, 2.0 * A_.a12, 2.0 * A_.a22}}};
      const auto x1 = solve3(m, {1.0, 0.0, 0.0});
      const auto x2 = solve3(m, {0.0, 1.0, 0.0});
      const auto x3 = solve3(m, {0.0, 0.0, 1.0});
      lyap_[0] = {x1[0], x1[1], x1[2]};
      lyap_[1] = {x2[0], x2[1], x2[2]};
      lyap_[2] = {x3[0], x3[1], x3[2]};
    } else {
      // w' = -alpha w + (K_t / (R J)) V, alpha = D / (R J)
      A_ = {-D_ / (c.R * J), 0.0, 0.0, 0.0};
      Ainv_ = {-c.R * J / D_, 0.0, 0.0, 0.0};
      g_ = {c.Kt / D_, 0.0};
      complex_ = false;
      rate_max_ = rate_min_ = D_ / (c.R * J);
      lyap_[0] = {0.5 / A_.a11, 0.0, 0.0};
      lyap_[1] = lyap_[2] = {};
    }
  }

  /// Starts an interval from speed w0 and current i0 (ignored when L = 0) with input v0 + v1 tau.
  void begin(double w0, double i0, double v0, double v1) {
    w0_ = w0;
    i0_ = i0;
    v0_ = v0;
    v1_ = v1;
    active_ = !(w0 == 0.0 && (!inductive_ || i0 == 0.0) && v0 == 0.0 && v1 == 0.0);
    // affine particular solution p0 + p1 tau: p1 = g v1, p0 = A^-1 p1 + g v0
    const V2 p1 = v1 * g_;
    const V2 p0 = Ainv_ * p1 + v0 * g_;
    if (inductive_) {
      z0_ = V2{w0, i0} - p0;
      omega_ = {p0.a, p1.a, {1.0, 0.0}};
      current_ = {p0.b, p1.b, {0.0, 1.0}};
    } else {
      z0_ = {w0 - p0.a, 0.0};
      omega_ = {p0.a, p1.a, {1.0, 0.0}};
      current_ = {(v0 - Ke_ * p0.a) / R_, (v1 - Ke_ * p1.a) / R_, {-Ke_ / R_, 0.0}};
    }
    if (inductive_) {
      const double shift = complex_ ? mu_ : slow_;
      az0_ = M2{A_.a11 - shift, A_.a12, A_.a21, A_.a22 - shift} * z0_;
    }
  }

  /// h(tau) = e^{A tau} z0.
  V2 h_at(double tau) const {
    if (!inductive_) return {std::exp(A_.a11 * tau) * z0_.a, 0.0};
    if (complex_) {
      // e^{A t} = e^{mu t} [cos(nu t) I + sin(nu t)/nu (A - mu I)]
      const double e = std::exp(mu_ * tau);
      return e * (std::cos(nu_ * tau) * z0_ + (std::sin(nu_ * tau) / nu_) * az0_);
    }
    // e^{A t} = e^{l1 t} [I + t phi1((l2 - l1) t) (A - l1 I)], phi1(x) = expm1(x)/x: the Newton
    // form, exact for repeated eigenvalues and free of cancellation when they are close
    const double x = (fast_ - slow_) * tau;
    const double t_phi = x == 0.0 ? tau : std::expm1(x) / (fast_ - slow_);
    return std::exp(slow_ * tau) * (z0_ + t_phi * az0_);
  }

  /// e^{A dt} as a matrix (same formulas as h_at).
  M2 expm(double dt) const {
    if (!inductive_) return {std::exp(A_.a11 * dt), 0.0, 0.0, 0.0};
    double e = 0.0, cI = 0.0, cA = 0.0, shift = 0.0;
    if (complex_) {
      e = std::exp(mu_ * dt);
      cI = std::cos(nu_ * dt);
      cA = std::sin(nu_ * dt) / nu_;
      shift = mu_;
    } else {
      const double x = (fast_ - slow_) * dt;
      e = std::exp(slow_ * dt);
      cI = 1.0;
      cA = x == 0.0 ? dt : std::expm1(x) / (fast_ - slow_);
      shift = slow_;
    }
    return {e * (cI + cA * (A_.a11 - shift)), e * cA * A_.a12, e * cA * A_.a21,
            e * (cI + cA * (A_.a22 - shift))};
  }

  /// Speed, current and their derivatives at tau, given h = h(tau).
  ModeValue value(double tau, V2 h) const {
    ModeValue r;
    if (!active_) return r;
    const V2 ah = A_ * h, aah = A_ * ah;
    r.w = omega_.c0 + omega_.c1 * tau + dot(omega_.c, h);
    r.dw = omega_.c1 + dot(omega_.c, ah);
    r.ddw = dot(omega_.c, aah);
    r.i = current_.c0 + current_.c1 * tau + dot(current_.c, h);
    r.di = current_.c1 + dot(current_.c, ah);
    r.ddi = dot(current_.c, aah);
    return r;
  }

  /// int_{ta}^{tb} h and int_{ta}^{tb} tau h, from h at both ends (h' = A h).
  void h_integrals(double ta, V2 ha, double tb, V2 hb, V2& H0, V2& H1) const {
    const V2 ia = Ainv_ * ha, ib = Ainv_ * hb;
    H0 = ib - ia;
    H1 = (tb * ib - ta * ia) - Ainv_ * H0;
  }

  /// int (q0 + q1 tau) y(tau) dtau over [ta, tb].
  static double poly_times(const Lin& y, double q0, double q1, double ta, double tb, V2 H0, V2 H1) {
    return poly_product_integral(q0, q1, y.c0, y.c1, ta, tb) + dot(y.c, q0 * H0 + q1 * H1);
  }

  /// int y(tau) w(tau) dtau over [ta, tb].
  double product(const Lin& y, const Lin& w, double ta, V2 ha, double tb, V2 hb, V2 H0,
                 V2 H1) const {
    double s = poly_product_integral(y.c0, y.c1, w.c0, w.c1, ta, tb);
    s += dot(w.c, y.c0 * H0 + y.c1 * H1) + dot(y.c, w.c0 * H0 + w.c1 * H1);
    // int h^T S h = [h^T X h] with A^T X + X A = S, S = sym(c_y c_w^T)
    const double e11 = y.c.a * w.c.a, e12 = 0.5 * (y.c.a * w.c.b + y.c.b * w.c.a),
                 e22 = y.c.b * w.c.b;
    const Sym X{e11 * lyap_[0].s11 + e12 * lyap_[1].s11 + e22 * lyap_[2].s11,
                e11 * lyap_[0].s12 + e12 * lyap_[1].s12 + e22 * lyap_[2].s12,
                e11 * lyap_[0].s22 + e12 * lyap_[1].s22 + e22 * lyap_[2].s22};
    return s + X.form(hb) - X.form(ha);
  }

  /// int_0^tau w dtau' given h(tau).
  double omega_integral(double tau, V2 h) const {
    if (!active_) return 0.0;
    return omega_.c0 * tau + 0.5 * omega_.c1 * tau * tau + dot(omega_.c, Ainv_ * (h - z0_));
  }

  bool active() const { return active_; }
  bool inductive() const { return inductive_; }
  bool is_complex() const { return complex_; }
  double nu() const { return nu_; }
  double rate_max() const { return rate_max_; }
  double rate_min() const { return rate_min_; }
  V2 z0() const { return z0_; }
  const Lin& omega() const { return omega_; }
  const Lin& current() const { return current_; }
  /// Same interval data as another mode of the same inertia (then their difference is 0).
  bool same_interval(const Mode& o) const {
    return J_ == o.J_ && w0_ == o.w0_ && i0_ == o.i0_ && v0_ == o.v0_ && v1_ == o.v1_;
  }

 private:
  double R_ = 0.0, Ke_ = 0.0, D_ = 0.0, J_ = 0.0;
  bool inductive_ = false, complex_ = false, active_ = false;
  M2 A_, Ainv_;
  V2 g_;
  double slow_ = 0.0, fast_ = 0.0, mu_ = 0.0, nu_ = 0.0, rate_max_ = 0.0, rate_min_ = 0.0;
  std::array<Sym, 3> lyap_{};
  double w0_ = 0.0, i0_ = 0.0, v0_ = 0.0, v1_ = 0.0;
  V2 z0_, az0_;
  Lin omega_, current_;
};

/// The scanned functions of time: 0 P_R, 1 P_L, 2 P (bus), 3 i_R, 4 i_L, 5 v.
enum Fn { fn_power_right, fn_power_left, fn_power, fn_current_right, fn_current_left, fn_speed, fn_count };

/// Everything at one time of an interval.
struct Point {
  double tau = 0.0;
  std::array<V2, 2> h{};
  std::array<ModeValue, 2> mode{};
  std::array<double, fn_count> f{}, d{}, dd{};
};

/// The whole solver state of one run.
class ExactRun {
 public:
  ExactRun(const Scenario& s, SampleSink* sink, const RunOptions& options)
      : s_(s), sink_(sink),
        interval_(options.output_clock ? s.simulation.output_interval : s.simulation.duration) {
    c_ = make_drive_constants(s.robot);
    q_ = c_.r / (2.0 * c_.b);
    if (c_.dynamics == DynamicsModel::per_wheel) {
      T_ = {{{1.0, 0.0}, {0.0, 1.0}}};
      U_ = T_;
      const double J = c_.Jd + c_.ms * c_.r * c_.r;
      mode_[0].init(c_, J);
      mode_[1].init(c_, J);
    } else {
      // w_R = (s + d)/2, w_L = (s - d)/2; inertias of the sum and difference modes
      T_ = {{{0.5, 0.5}, {0.5, -0.5}}};
      U_ = {{{1.0, 1.0}, {1.0, -1.0}}};
      mode_[0].init(c_, c_.M11 + c_.M12 + c_.Jd);
      mode_[1].init(c_, c_.M11 - c_.M12 + c_.Jd);
    }
    for (int m = 0; m < 2; ++m) {
      weight_[m] = T_[0][m] * T_[0][m] + T_[1][m] * T_[1][m];
      speed_coef_[m] = 0.5 * c_.r * (T_[0][m] + T_[1][m]);
      yaw_coef_[m] = q_ * (T_[0][m] - T_[1][m]);
    }
  }

  SimulationResult run();

 private:
  void eval(double tau, Point& p) const;
  /// p at tau from prev, with h propagated by prop = e^{A (tau - prev.tau)} of each mode.
  void step_from(const Point& prev, double tau, const std::array<M2, 2>& prop, Point& p) const;
  void fill(Point& p) const;
  void grid(double h, std::vector<double>& nodes) const;
  void track_peaks(const Point& p);
  double critical_point(int fn, const Point& a, const Point& b, Point& out) const;
  double root(int fn, const Point& a, const Point& b, Point& out) const;
  double power_integral(int fn, const Point& a, const Point& b) const;
  void cut(int fn, const Point& at);
  void scan_interval(const Point& a, const Point& b);
  void pose_advance(double ta, double tb, double& x, double& y) const;
  double heading_at(double tau, const Point& p) const;

  const Scenario& s_;
  SampleSink* sink_;
  double interval_;  ///< output clock, s (the duration when summary only)
  DriveConstants c_;
  double q_ = 0.0;
  std::array<std::array<double, 2>, 2> T_{}, U_{};
  std::array<Mode, 2> mode_;
  std::array<double, 2> weight_{}, speed_coef_{}, yaw_coef_{};
  // the current interval
  AffinePiece pr_, pl_;
  bool yaw_zero_ = true;
  bool mirrored_ = false;  // left side identical to the right on the interval
  const std::vector<double>* nodes_ = nullptr;  // scan nodes of the current interval
  double phi_a_ = 0.0, x_a_ = 0.0, y_a_ = 0.0, energy_a_ = 0.0;
  std::array<Point, 3> last_cut_{};
  std::array<Point, 2> scratch_{};  // refined points (kept here: a Point is ~300 bytes to clear)  // per root function: the start of the current piece
  // accumulated
  Peaks peaks_;
  double drawn_[3] = {0.0, 0.0, 0.0}, returned_[3] = {0.0, 0.0, 0.0};
};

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
  const double VR = pr_.value + pr_.slope * tau, VL = pl_.value + pl_.slope * tau;
  const double sR = pr_.slope, sL = pl_.slope;
  const double iR = T_[0][0] * a.i + T_[0][1] * b.i, iL = T_[1][0] * a.i + T_[1][1] * b.i;
  const double diR = T_[0][0] * a.di + T_[0][1] * b.di, diL = T_[1][0] * a.di + T_[1][1] * b.di;
  const double ddiR = T_[0][0] * a.ddi + T_[0][1] * b.ddi,
               ddiL = T_[1][0] * a.ddi + T_[1][1] * b.ddi;
  // P_j = V_j i_j, P_j' = V_j' i_j + V_j i_j', P_j'' = 2 V_j' i_j' + V_j i_j''
  p.f[fn_power_right] = VR * iR;
  p.d[fn_power_right] = sR * iR + VR * diR;
  p.dd[fn_power_right] = 2.0 * sR * diR + VR * ddiR;
  p.f[fn_power_left] = VL * iL;
  p.d[fn_power_left] = sL * iL + VL * diL;
  p.dd[fn_power_left] = 2.0 * sL * diL + VL * ddiL;
  p.f[fn_power] = p.f[fn_power_right] + p.f[fn_power_left];
  p.d[fn_power] = p.d[fn_power_right] + p.d[fn_power_left];
  p.dd[fn_power] = p.dd[fn_power_right] + p.dd[fn_power_left];
  p.f[fn_current_right] = iR;
  p.d[fn_current_right] = diR;
  p.dd[fn_current_right] = ddiR;
  p.f[fn_current_left] = iL;
  p.d[fn_current_left] = diL;
  p.dd[fn_current_left] = ddiL;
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
  peaks_.current_right_A = std::max(peaks_.current_right_A, std::abs(p.f[fn_current_right]));
  peaks_.current_left_A = std::max(peaks_.current_left_A, std::abs(p.f[fn_current_left]));
  peaks_.current_A = std::max(peaks_.current_right_A, peaks_.current_left_A);
  peaks_.power_W = std::max(peaks_.power_W, p.f[fn_power]);
  peaks_.regen_power_W = std::max(peaks_.regen_power_W, -p.f[fn_power]);
  peaks_.speed_mps = std::max(peaks_.speed_mps, std::abs(p.f[fn_speed]));
}

// Root of g on [a, b] where g(a), g(b) have opposite signs: Newton on g with g' (started from
// the end where |g| is smaller), kept inside the shrinking bracket (bisection when Newton would
// leave it). Stops when the Newton correction is below rel_tol of the bracket: a root (or critical
// point) off by d changes an integral (or a peak) by ~g' d^2 / 2 only. `out` holds the point at
// the returned time.
template <class Eval, class Value, class Slope>
double bracketed_newton(const Point& pa, const Point& pb, double rel_tol, Eval&& eval,
                        Value&& value, Slope&& slope, Point& out) {
  double a = pa.tau, b = pb.tau, ga = value(pa), gb = value(pb);
  const double tol = rel_tol * (b - a);
  const Point& near = std::abs(ga) < std::abs(gb) ? pa : pb;
  double x = slope(near) != 0.0 ? near.tau - value(near) / slope(near) : 0.5 * (a + b);
  if (!(x > a && x < b)) x = a - ga * (b - a) / (gb - ga);
  if (!(x > a && x < b)) x = 0.5 * (a + b);
  for (int it = 0; it < 80; ++it) {
    eval(x, out);
    const double g = value(out), dg = slope(out);
    if (g == 0.0) return x;
    if ((g < 0.0) == (ga < 0.0)) {
      a = x;
      ga = g;
    } else {
      b = x;
      gb = g;
    }
    double xn = dg != 0.0 ? x - g / dg : 0.5 * (a + b);
    if (!(xn > a && xn < b)) xn = 0.5 * (a + b);
    if (std::abs(xn - x) <= tol || b - a <= tol) return x;
    x = xn;
  }
  return x;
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
  for (int m = 0; m < 2; ++m) {
    const Mode& md = mode_[m];
    if (!md.active()) continue;
    V2 H0, H1;
    md.h_integrals(a.tau, a.h[m], b.tau, b.h[m], H0, H1);
    for (int j = 0; j < 2; ++j) {
      if (fn != fn_power && fn != j) continue;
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
    const bool is_power = fn <= fn_power;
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

bool all_finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool row_finite(const Sample& s) {
  return all_finite({s.x_m, s.y_m, s.heading_rad, s.speed_mps, s.yaw_rate_radps,
                     s.wheel_speed_right_radps, s.wheel_speed_left_radps, s.current_right_A,
                     s.current_left_A, s.power_W, s.energy_J});
}

/// Marks the result as failed at time t: a non-finite value (no row with it was written), or an
/// interrupt (interrupt.hpp); the same causes and hints as the ODE path.
SimulationResult& failed(SimulationResult& r, double t, const DriveConstants& c,
                         IntegrationStatus status = IntegrationStatus::non_finite_output) {
  r.status = status;
  r.failure_time_s = t;
  r.failure_cause = fmt::format("{} at t = {:.9g} s", integration_status_name(status), t);
  r.failure_hint = failure_hint(status, c, 0.0);
  return r;
}

SimulationResult ExactRun::run() {
  thread_local std::vector<double> bps, bounds, nodes;
  segment_bounds(s_, bounds, bps);  // reused buffers: no allocation once warm
  nodes_ = &nodes;
  const double t_end = bounds.back();
  const SampleClock clock(t_end, interval_);
  std::uint64_t next = 0;

  SimulationResult r;
  r.solver.exact = true;
  r.solver.method = resolve_method(s_.simulation.method, s_.robot, s_.simulation.duration);
  r.solver.rtol = s_.simulation.rtol;
  r.solver.atol = s_.simulation.atol;

  // wheel state (speeds, currents) and pose at the start of each interval
  double wR = 0.0, wL = 0.0, iR = 0.0, iL = 0.0;
  x_a_ = s_.initial.x;
  y_a_ = s_.initial.y;
  phi_a_ = s_.initial.heading;
  energy_a_ = 0.0;
  double net_R = 0.0, net_L = 0.0, copper = 0.0, friction = 0.0, mismatch = 0.0;
  const bool inductive = c_.L > 0.0;
  Point pa, pb, pend;
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    const double ta = bounds[k], tb = bounds[k + 1], h = tb - ta;
    const bool last = k + 2 == bounds.size();
    if (interrupt_signal() != 0) return failed(r, ta, c_, IntegrationStatus::interrupted);
    pr_ = signal_piece(s_.input_right, ta, tb);
    pl_ = signal_piece(s_.input_left, ta, tb);
    for (int m = 0; m < 2; ++m) {
      const double w = U_[m][0] * wR + U_[m][1] * wL;
      const double i = inductive ? U_[m][0] * iR + U_[m][1] * iL : 0.0;
      const double v0 = U_[m][0] * pr_.value + U_[m][1] * pl_.value;
      const double v1 = U_[m][0] * pr_.slope + U_[m][1] * pl_.slope;
      mode_[m].begin(w, i, v0, v1);
    }
    yaw_zero_ = true;
    for (int m = 0; m < 2; ++m) {
      if (yaw_coef_[m] != 0.0 && mode_[m].active()) yaw_zero_ = false;
    }
    if (!yaw_zero_ && c_.dynamics == DynamicsModel::per_wheel && mode_[0].same_interval(mode_[1])) {
      yaw_zero_ = true;
    }

    mirrored_ = pr_.value == pl_.value && pr_.slope == pl_.slope &&
                (c_.dynamics == DynamicsModel::per_wheel ? mode_[0].same_interval(mode_[1])
                                                         : !mode_[1].active());

    // scan: peaks at the nodes and critical points, powers cut at their sign changes
    grid(h, nodes);
    Point* left = &pa;
    Point* right = &pb;
    eval(0.0, *left);
    track_peaks(*left);
    for (int fn = 0; fn <= fn_power; ++fn) last_cut_[fn] = *left;
    // Interior nodes at a repeated spacing are propagated by e^{A dt} (a 2 x 2 product instead of
    // exponentials); the end node is evaluated directly, as are all refined points.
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
        step_from(*left, nodes[n], prop, *right);
      } else {
        eval(nodes[n], *right);
      }
      track_peaks(*right);
      scan_interval(*left, *right);
      std::swap(left, right);
    }
    pend = *left;
    for (int fn = 0; fn <= (mirrored_ ? 0 : fn_power); ++fn) cut(fn, pend);

    // samples on [ta, tb) (and tb itself at the end of the run)
    if (sink_ != nullptr) {
      double tau_prev = 0.0, xs = x_a_, ys = y_a_;
      Point p, p0;
      eval(0.0, p0);
      while (next < clock.count()) {
        const double ts = clock.time(next);
        if (!(ts < tb || (last && ts <= tb))) break;
        const double tau = std::max(0.0, std::min(ts - ta, h));
        eval(tau, p);
        pose_advance(tau_prev, tau, xs, ys);
        tau_prev = tau;
        Sample smp;
        smp.time_s = ts;
        smp.x_m = xs;
        smp.y_m = ys;
        smp.heading_rad = heading_at(tau, p);
        smp.speed_mps = p.f[fn_speed];
        double wr = 0.0, wl = 0.0, ar = 0.0, al = 0.0, jr = 0.0, jl = 0.0;
        for (int m = 0; m < 2; ++m) {
          wr += T_[0][m] * p.mode[m].w;
          wl += T_[1][m] * p.mode[m].w;
          ar += T_[0][m] * p.mode[m].dw;
          al += T_[1][m] * p.mode[m].dw;
          jr += T_[0][m] * p.mode[m].ddw;
          jl += T_[1][m] * p.mode[m].ddw;
        }
        smp.yaw_rate_radps = q_ * (wr - wl);
        smp.wheel_speed_right_radps = wr;
        smp.wheel_speed_left_radps = wl;
        smp.voltage_right_V = pr_.at(ta + tau);
        smp.voltage_left_V = pl_.at(ta + tau);
        smp.current_right_A = p.f[fn_current_right];
        smp.current_left_A = p.f[fn_current_left];
        smp.power_right_W = p.f[fn_power_right];
        smp.power_left_W = p.f[fn_power_left];
        smp.power_W = p.f[fn_power];
        smp.energy_J = energy_a_ + power_integral(fn_power, p0, p);
        if (!row_finite(smp)) return failed(r, ts, c_);
        if ((next & 1023u) == 0 && interrupt_signal() != 0) {
          return failed(r, ts, c_, IntegrationStatus::interrupted);
        }
        if (sink_->wants_motion()) {
          sink_->on_sample_with_motion(smp, WheelMotion{wr, wl, ar, al, jr, jl});
        } else {
          sink_->on_sample(smp);
        }
        ++next;
      }
      pose_advance(tau_prev, h, xs, ys);
      x_a_ = xs;
      y_a_ = ys;
    } else {
      pose_advance(0.0, h, x_a_, y_a_);
    }

    // energies over the interval
    Point p0;
    eval(0.0, p0);
    const double eR = power_integral(fn_power_right, p0, pend);
    const double eL = power_integral(fn_power_left, p0, pend);
    net_R += eR;
    net_L += eL;
    energy_a_ += eR + eL;
    for (int m = 0; m < 2; ++m) {
      const Mode& md = mode_[m];
      if (!md.active()) continue;
      V2 H0, H1;
      const V2 ha = md.z0(), hb = pend.h[m];
      md.h_integrals(0.0, ha, h, hb, H0, H1);
      copper += weight_[m] * c_.R * md.product(md.current(), md.current(), 0.0, ha, h, hb, H0, H1);
      friction += weight_[m] * c_.Bm * md.product(md.omega(), md.omega(), 0.0, ha, h, hb, H0, H1);
      mismatch += weight_[m] * (c_.Ke - c_.Kt) *
                  md.product(md.current(), md.omega(), 0.0, ha, h, hb, H0, H1);
    }
    phi_a_ = heading_at(h, pend);

    // state at the end of the interval
    wR = T_[0][0] * pend.mode[0].w + T_[0][1] * pend.mode[1].w;
    wL = T_[1][0] * pend.mode[0].w + T_[1][1] * pend.mode[1].w;
    iR = pend.f[fn_current_right];
    iL = pend.f[fn_current_left];
    if (!all_finite({wR, wL, iR, iL, x_a_, y_a_, phi_a_, energy_a_, copper, friction, mismatch,
                     drawn_[fn_power], returned_[fn_power], peaks_.current_A, peaks_.power_W})) {
      return failed(r, ta, c_);
    }
  }

  r.solver.stats.steps = bounds.size() - 1;
  r.solver.stats.segments = bounds.size() - 1;
  r.solver.samples = clock.count();
  r.peak = peaks_;

  FinalState& f = r.final;
  f.time_s = t_end;
  f.x_m = x_a_;
  f.y_m = y_a_;
  f.heading_rad = phi_a_;
  f.speed_mps = 0.5 * c_.r * (wR + wL);
  f.yaw_rate_radps = q_ * (wR - wL);
  f.wheel_speed_right_radps = wR;
  f.wheel_speed_left_radps = wL;
  f.current_right_A = iR;
  f.current_left_A = iL;

  EnergySummary& e = r.energy;
  e.right_J = net_R;
  e.left_J = net_L;
  e.net_J = net_R + net_L;
  // a lobe of |P| ~ 1e-13 W can integrate to a rounding-sized value of either sign: the drawn and
  // returned energies are integrals of non-negative functions, so never below 0
  e.drawn_J = std::max(0.0, drawn_[fn_power]);
  e.returned_J = std::max(0.0, returned_[fn_power]);
  e.drawn_right_J = std::max(0.0, drawn_[fn_power_right]);
  e.returned_right_J = std::max(0.0, returned_[fn_power_right]);
  e.drawn_left_J = std::max(0.0, drawn_[fn_power_left]);
  e.returned_left_J = std::max(0.0, returned_[fn_power_left]);
  e.copper_loss_J = copper;
  e.friction_loss_J = friction;
  e.conversion_mismatch_J = mismatch;
  e.kinetic_initial_J = 0.0;
  if (c_.dynamics == DynamicsModel::per_wheel) {
    e.kinetic_final_J = 0.5 * (c_.Jd + c_.ms * c_.r * c_.r) * (wR * wR + wL * wL);
  } else {
    const double v = f.speed_mps, yaw = f.yaw_rate_radps;
    e.kinetic_final_J = 0.5 * c_.Jd * (wR * wR + wL * wL) + 0.5 * c_.m * v * v + 0.5 * c_.I * yaw * yaw;
  }
  e.magnetic_final_J = inductive ? 0.5 * c_.L * (iR * iR + iL * iL) : 0.0;
  e.source_J = e.drawn_J - s_.supply.regen_efficiency * e.returned_J;
  e.balance_residual_J = e.net_J - (e.copper_loss_J + e.friction_loss_J + e.conversion_mismatch_J +
                                    e.kinetic_final_J - e.kinetic_initial_J + e.magnetic_final_J);
  return r;
}

}  // namespace

std::string_view exact_not_applicable_reason(const Scenario& s) {
  if (s.motion) return "the scenario is driven by a velocity profile (speed control)";
  const DriveConstants c = make_drive_constants(s.robot);
  if (c.dynamics == DynamicsModel::planar && c.k != 0.0) {
    return "planar dynamics with a centre-of-mass offset (Coriolis coefficient k != 0) are nonlinear";
  }
  const double J0 = c.dynamics == DynamicsModel::per_wheel ? c.Jd + c.ms * c.r * c.r
                                                           : c.M11 + c.M12 + c.Jd;
  const double J1 = c.dynamics == DynamicsModel::per_wheel ? J0 : c.M11 - c.M12 + c.Jd;
  if (!(J0 > 0.0) || !(J1 > 0.0) || !std::isfinite(J0) || !std::isfinite(J1)) {
    return "a mode inertia is not positive";
  }
  if (!(c.R > 0.0) || !(c.Kt * c.Ke > 0.0) || !(c.L >= 0.0) || !(c.Bm >= 0.0)) {
    return "motor constants outside the domain of the closed form (R > 0, K_t K_e > 0, L >= 0, B_m >= 0)";
  }
  // every rate of the modes' matrices must be a finite double (no overflow of R/L or 1/J)
  const double D = c.R * c.Bm + c.Kt * c.Ke;
  for (double J : {J0, J1}) {
    const double rates[] = {D / (c.R * J), c.Bm / J, c.Kt / J, c.L > 0.0 ? c.R / c.L : 0.0,
                            c.L > 0.0 ? c.Ke / c.L : 0.0, c.L > 0.0 ? D / (J * c.L) : 0.0};
    for (double v : rates) {
      if (!std::isfinite(v)) return "a time constant of the drive is out of floating-point range";
    }
  }
  return {};
}

bool exact_applicable(const Scenario& s) { return exact_not_applicable_reason(s).empty(); }

std::optional<SimulationResult> simulate_exact(const Scenario& s, SampleSink* sink,
                                               const RunOptions& options) {
  if (const auto issue = validate_scenario(s)) return invalid_input_result(*issue);
  if (!exact_applicable(s)) return std::nullopt;
  ExactRun run(s, sink, options);
  return run.run();
}

}  // namespace ddmr
