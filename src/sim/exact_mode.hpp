// Internal: one linear mode of the exact solver (docs/exact.md): J w' = g (K_t' i - B_m' w) + f
// (or w = 0 held), L i' = V - R i - K_e' w, its matrix exponential, particular solutions and closed-form integrals.
//
// (DriveModel, mode inertia J, state and affine input of an interval) => (w, i and their integrals)
#pragma once

#include <array>
#include <cmath>

#include "ddmr/model/drive_model.hpp"

namespace ddmr::exact_detail {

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
inline double poly_product_integral(double q0, double q1, double r0, double r1, double ta, double tb) {
  const double d1 = tb - ta;
  const double d2 = (tb - ta) * (tb + ta);
  const double d3 = (tb - ta) * (tb * tb + tb * ta + ta * ta);
  return q0 * r0 * d1 + 0.5 * (q0 * r1 + q1 * r0) * d2 + q1 * r1 * d3 / 3.0;
}

/// Solves the 3 x 3 system m x = rhs by Gaussian elimination with partial pivoting.
inline std::array<double, 3> solve3(std::array<std::array<double, 3>, 3> m, std::array<double, 3> rhs) {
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

// Root of g on [a, b] where g(a), g(b) have opposite signs: Newton on g with g' (started from
// the end where |g| is smaller), kept inside the shrinking bracket (bisection when Newton would
// leave it). Stops when the Newton correction is below rel_tol of the bracket: a root (or critical
// point) off by d changes an integral (or a peak) by ~g' d^2 / 2 only. `out` holds the point at
// the returned time.
template <class Pt, class Eval, class Value, class Slope>
double bracketed_newton(const Pt& pa, const Pt& pb, double rel_tol, Eval&& eval,
                        Value&& value, Slope&& slope, Pt& out) {
  double a = pa.tau, b = pb.tau, ga = value(pa), gb = value(pb);
  const double tol = rel_tol * (b - a);
  const Pt& near = std::abs(ga) < std::abs(gb) ? pa : pb;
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
  /// The mode of inertia J with gear factor g (eta_f or 1/eta_b: J w' = g (K_t' i - B_m' w) + f),
  /// or held at rest (stuck: w = 0, L i' = V - R i, or i = V / R when L = 0).
  /// held: the current is held at the driver's limit (begin's i0), the speed alone is the state:
  /// J w' = -g B_m' w + f (f includes g K_t' i0); needs B_m' > 0.
  void init(const DriveModel& c, double J, double g = 1.0, bool stuck = false, bool held = false) {
    model_ = &c;
    R_ = c.R;
    Ke_ = c.Ke;
    D_ = c.R * c.Bm + c.Kt * c.Ke;  // > 0
    J_ = J;
    gear_ = g;
    stuck_ = stuck;
    held_ = held;
    inductive_ = c.L > 0.0 && !held;
    const double gD = g * D_;
    if (held) {
      // w' = -(g B/J) w + f / J, i = i0: a first-order mode without input voltage
      A_ = {-g * c.Bm / J, 0.0, 0.0, 0.0};
      Ainv_ = {-J / (g * c.Bm), 0.0, 0.0, 0.0};
      g_ = {};
      ef_ = {1.0 / (g * c.Bm), 0.0};
      complex_ = false;
      rate_max_ = rate_min_ = g * c.Bm / J;
      lyap_[0] = {0.5 / A_.a11, 0.0, 0.0};
      lyap_[1] = lyap_[2] = {};
      return;
    }
    if (inductive_) {
      if (stuck) {
        // w = 0 stays 0 (its row w' = -(R/L) w from w = 0); L i' = V - R i
        A_ = {-c.R / c.L, 0.0, 0.0, -c.R / c.L};
        Ainv_ = {-c.L / c.R, 0.0, 0.0, -c.L / c.R};
        g_ = {0.0, 1.0 / c.R};
        ef_ = {0.0, 0.0};
      } else {
        // A = [[-g B/J, g K_t/J], [-K_e/L, -R/L]], A^-1 = [[-R J/(g D), -K_t L/D], [K_e J/(g D), -B L/D]]
        A_ = {-g * c.Bm / J, g * c.Kt / J, -c.Ke / c.L, -c.R / c.L};
        Ainv_ = {-c.R * J / gD, -c.Kt * c.L / D_, c.Ke * J / gD, -c.Bm * c.L / D_};
        g_ = {c.Kt / D_, c.Bm / D_};  // -A^-1 b: steady state per volt (independent of g)
        ef_ = {c.R / gD, -c.Ke / gD};  // -A^-1 (1/J, 0): steady state per N*m of forcing
      }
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
      // w' = -alpha w + (g K_t / (R J)) V + f / J, alpha = g D / (R J); stuck: w = 0 from w = 0
      // (the rate is kept for the scan grid; nothing decays)
      A_ = {-gD / (c.R * J), 0.0, 0.0, 0.0};
      Ainv_ = {-c.R * J / gD, 0.0, 0.0, 0.0};
      g_ = stuck ? V2{} : V2{c.Kt / D_, 0.0};
      ef_ = stuck ? V2{} : V2{c.R / gD, 0.0};
      complex_ = false;
      rate_max_ = rate_min_ = gD / (c.R * J);
      lyap_[0] = {0.5 / A_.a11, 0.0, 0.0};
      lyap_[1] = lyap_[2] = {};
    }
  }

  /// Starts an interval from speed w0 and current i0 (ignored when L = 0) with input v0 + v1 tau
  /// and the constant forcing torque f (N*m: friction and rolling resistance of the mode; 0 when
  /// stuck, and w0 must then be 0).
  void begin(double w0, double i0, double v0, double v1, double f = 0.0) {
    w0_ = w0;
    i0_ = i0;
    v0_ = v0;
    v1_ = v1;
    f_ = stuck_ ? 0.0 : f;
    active_ = !(w0 == 0.0 && (!inductive_ || i0 == 0.0) && v0 == 0.0 && v1 == 0.0 && f_ == 0.0);
    // affine particular solution p0 + p1 tau: p1 = g v1, p0 = A^-1 p1 + g v0 + e f
    const V2 p1 = v1 * g_;
    const V2 p0 = Ainv_ * p1 + v0 * g_ + f_ * ef_;
    if (held_) {
      active_ = true;
      z0_ = {w0 - p0.a, 0.0};
      omega_ = {p0.a, 0.0, {1.0, 0.0}};
      current_ = {i0, 0.0, {0.0, 0.0}};
    } else if (inductive_) {
      z0_ = V2{w0, i0} - p0;
      omega_ = {p0.a, p1.a, {1.0, 0.0}};
      current_ = {p0.b, p1.b, {0.0, 1.0}};
    } else {
      z0_ = {w0 - p0.a, 0.0};
      omega_ = {p0.a, p1.a, {1.0, 0.0}};
      // i = (V - K_e' w) / R on each coefficient (the motor law is linear)
      current_ = {motor_current(*model_, v0, p0.a), motor_current(*model_, v1, p1.a),
                  {-Ke_ / R_, 0.0}};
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
  bool stuck() const { return stuck_; }
  bool held() const { return held_; }
  double gear() const { return gear_; }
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
    return J_ == o.J_ && gear_ == o.gear_ && stuck_ == o.stuck_ && held_ == o.held_ &&
           w0_ == o.w0_ && i0_ == o.i0_ &&
           v0_ == o.v0_ && v1_ == o.v1_ && f_ == o.f_;
  }

 private:
  const DriveModel* model_ = nullptr;  // the run's model (it outlives the mode)
  double R_ = 0.0, Ke_ = 0.0, D_ = 0.0, J_ = 0.0, gear_ = 1.0;
  bool inductive_ = false, complex_ = false, active_ = false, stuck_ = false, held_ = false;
  M2 A_, Ainv_;
  V2 g_, ef_;
  double slow_ = 0.0, fast_ = 0.0, mu_ = 0.0, nu_ = 0.0, rate_max_ = 0.0, rate_min_ = 0.0;
  std::array<Sym, 3> lyap_{};
  double w0_ = 0.0, i0_ = 0.0, v0_ = 0.0, v1_ = 0.0, f_ = 0.0;
  V2 z0_, az0_;
  Lin omega_, current_;
};

}  // namespace ddmr::exact_detail
