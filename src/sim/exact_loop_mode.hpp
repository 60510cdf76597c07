// Internal: one closed-loop mode of the exact solver under speed control (docs/exact.md, "Speed
// control"): a general stable 2 x 2 linear system x' = A x + b0 + b1 tau with affine outputs, its
// matrix exponential, particular solution and closed-form integrals, including products of
// outputs of two different modes (a Sylvester equation).
//
//   x = (w, z):  J w' = (K_t'/R) (V_ff + k_p (r - w) + k_i z - K_e' w) - B_m' w,   z' = r - w
//
// (A, state and affine input of an interval) => (outputs, their derivatives and integrals)
#pragma once

#include <array>
#include <cmath>
#include <utility>

#include "exact_mode.hpp"

namespace ddmr::exact_detail {

inline M2 operator*(const M2& x, const M2& y) {
  return {x.a11 * y.a11 + x.a12 * y.a21, x.a11 * y.a12 + x.a12 * y.a22,
          x.a21 * y.a11 + x.a22 * y.a21, x.a21 * y.a12 + x.a22 * y.a22};
}

/// The inverse of a 2 x 2 matrix (det != 0).
inline M2 inverse(const M2& a) {
  const double det = a.a11 * a.a22 - a.a12 * a.a21;
  return {a.a22 / det, -a.a12 / det, -a.a21 / det, a.a11 / det};
}

/// h1^T X h2 for a general 2 x 2 X.
inline double bilinear(V2 h1, const M2& X, V2 h2) { return dot(h1, X * h2); }

/// Solves the Sylvester equation A1^T X + X A2 = S (4 x 4, Gaussian elimination with partial
/// pivoting); unique when no eigenvalue of A1 is minus one of A2 (both stable here).
inline M2 solve_sylvester(const M2& A1, const M2& A2, const M2& S) {
  const double a1[2][2] = {{A1.a11, A1.a12}, {A1.a21, A1.a22}};
  const double a2[2][2] = {{A2.a11, A2.a12}, {A2.a21, A2.a22}};
  const double s[2][2] = {{S.a11, S.a12}, {S.a21, S.a22}};
  // unknown X_kl at column 2k + l; row (i, j): sum_k A1_ki X_kj + sum_l X_il A2_lj = S_ij
  double m[4][5] = {};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const int row = 2 * i + j;
      for (int k = 0; k < 2; ++k) m[row][2 * k + j] += a1[k][i];
      for (int l = 0; l < 2; ++l) m[row][2 * i + l] += a2[l][j];
      m[row][4] = s[i][j];
    }
  }
  for (int col = 0; col < 4; ++col) {
    int piv = col;
    for (int r = col + 1; r < 4; ++r) {
      if (std::abs(m[r][col]) > std::abs(m[piv][col])) piv = r;
    }
    for (int k = 0; k < 5; ++k) std::swap(m[col][k], m[piv][k]);
    for (int r = col + 1; r < 4; ++r) {
      const double f = m[r][col] / m[col][col];
      for (int k = col; k < 5; ++k) m[r][k] -= f * m[col][k];
    }
  }
  double x[4] = {};
  for (int r = 3; r >= 0; --r) {
    double v = m[r][4];
    for (int k = r + 1; k < 4; ++k) v -= m[r][k] * x[k];
    x[r] = v / m[r][r];
  }
  return {x[0], x[1], x[2], x[3]};
}

/// Value and first two time derivatives of a scalar output at one time.
struct Jet {
  double f = 0.0, d = 0.0, dd = 0.0;
};
inline Jet operator+(Jet x, Jet y) { return {x.f + y.f, x.d + y.d, x.dd + y.dd}; }
inline Jet operator*(double s, Jet x) { return {s * x.f, s * x.d, s * x.dd}; }
/// The product rule to second order.
inline Jet product(Jet x, Jet y) {
  return {x.f * y.f, x.d * y.f + x.f * y.d, x.dd * y.f + 2.0 * x.d * y.d + x.f * y.dd};
}

/// x' = A x + b0 + b1 tau with a constant, stable A (trace < 0, det > 0): x(tau) = p0 + p1 tau +
/// e^{A tau} z0. Constant part (A and its eigen-structure) set once per run; the interval part at
/// each interval.
class LoopMode {
 public:
  /// Sets A; false if it is not stable (trace >= 0 or det <= 0) or not finite.
  bool init(const M2& A) {
    A_ = A;
    const double tr = A.a11 + A.a22;
    const double det = A.a11 * A.a22 - A.a12 * A.a21;
    if (!(tr < 0.0) || !(det > 0.0) || !std::isfinite(tr) || !std::isfinite(det)) return false;
    Ainv_ = inverse(A);
    const double mu = 0.5 * tr;
    const double half_diff = 0.5 * (A.a11 - A.a22);
    // disc = ((a11 - a22)/2)^2 + a12 a21, without forming trace^2/4 - det
    const double disc = half_diff * half_diff + A.a12 * A.a21;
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
    return true;
  }

  /// Starts an interval from state x0 with input b0 + b1 tau.
  void begin(V2 x0, V2 b0, V2 b1) {
    x0_ = x0;
    b0_ = b0;
    b1_ = b1;
    active_ =
        !(x0.a == 0.0 && x0.b == 0.0 && b0.a == 0.0 && b0.b == 0.0 && b1.a == 0.0 && b1.b == 0.0);
    // affine particular solution p0 + p1 tau: A p1 + b1 = 0, A p0 + b0 = p1
    p1_ = -1.0 * (Ainv_ * b1);
    p0_ = Ainv_ * (p1_ - b0);
    z0_ = x0 - p0_;
    const double shift = complex_ ? mu_ : slow_;
    az0_ = M2{A_.a11 - shift, A_.a12, A_.a21, A_.a22 - shift} * z0_;
    transient_ = z0_.a != 0.0 || z0_.b != 0.0;
  }

  /// Drops the transient e^{A tau} z0 (z0 = 0): for a z0 of rounding size, when the state
  /// already is the particular solution (the caller decides what is negligible).
  void drop_transient() {
    z0_ = {};
    az0_ = {};
    transient_ = false;
  }
  /// Whether e^{A tau} z0 is not identically 0 on the interval.
  bool transient() const { return transient_; }

  /// A bound on |e^{A tau} z0| (Euclidean) over 0 <= tau <= h, from the forms of h_at:
  ///   complex:  e^{mu t} (cos(nu t) z0 + sin(nu t)/nu (A - mu I) z0),  |sin(nu t)/nu| <= min(t, 1/nu)
  ///   real:     e^{s t} (z0 + t phi1((f - s) t) (A - s I) z0),  0 <= t phi1 e^{s t} <= min(t, 1/(e|s|))
  /// with e^{mu t}, e^{s t} <= 1 (stable): |z0| + min(h, c) |(A - shift I) z0|.
  double transient_bound(double h) const {
    if (!transient_) return 0.0;
    const double nz = norm(z0_), na = norm(az0_);
    const double c = complex_ ? 1.0 / nu_ : 1.0 / (std::exp(1.0) * std::abs(slow_));
    return nz + std::min(h, c) * na;
  }

  /// A bound on |e^{A s} h| over 0 <= s <= span for the transient h at a node (as
  /// transient_bound, from that node).
  double transient_bound_from(V2 h, double span) const {
    if (!transient_) return 0.0;
    const double shift = complex_ ? mu_ : slow_;
    const V2 ah = M2{A_.a11 - shift, A_.a12, A_.a21, A_.a22 - shift} * h;
    const double c = complex_ ? 1.0 / nu_ : 1.0 / (std::exp(1.0) * std::abs(slow_));
    return norm(h) + std::min(span, c) * norm(ah);
  }

  /// |v|: sqrt of the sum of squares where that neither overflows nor underflows (the envelope
  /// needs a true upper bound), else hypot.
  static double norm(V2 v) {
    const double n = std::sqrt(v.a * v.a + v.b * v.b);
    return n > 1e-150 && n < 1e150 ? n : std::hypot(v.a, v.b);
  }

  /// h(tau) = e^{A tau} z0.
  V2 h_at(double tau) const {
    if (!transient_) return {};
    if (complex_) {
      // e^{A t} = e^{mu t} [cos(nu t) I + sin(nu t)/nu (A - mu I)]
      const double e = std::exp(mu_ * tau);
      return e * (std::cos(nu_ * tau) * z0_ + (std::sin(nu_ * tau) / nu_) * az0_);
    }
    // e^{A t} = e^{l1 t} [I + t phi1((l2 - l1) t) (A - l1 I)], phi1(x) = expm1(x)/x
    const double x = (fast_ - slow_) * tau;
    const double t_phi = x == 0.0 ? tau : std::expm1(x) / (fast_ - slow_);
    return std::exp(slow_ * tau) * (z0_ + t_phi * az0_);
  }

  /// e^{A dt} as a matrix (same formulas as h_at).
  M2 expm(double dt) const {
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

  /// The output y = k0 + k1 tau + kx . x(tau) as a Lin of this interval.
  Lin output(double k0, double k1, V2 kx) const {
    return {k0 + dot(kx, p0_), k1 + dot(kx, p1_), kx};
  }

  /// y, y', y'' of an output at tau, given h = h(tau) (h' = A h).
  Jet jet(const Lin& y, double tau, V2 h) const {
    const V2 ah = A_ * h, aah = A_ * ah;
    return jet(y, tau, h, ah, aah);
  }
  /// The same with A h and A^2 h given (the outputs of one mode at one time share them).
  static Jet jet(const Lin& y, double tau, V2 h, V2 ah, V2 aah) {
    return {y.c0 + y.c1 * tau + dot(y.c, h), y.c1 + dot(y.c, ah), dot(y.c, aah)};
  }

  /// int_{ta}^{tb} h and int_{ta}^{tb} tau h, from h at both ends.
  void h_integrals(double ta, V2 ha, double tb, V2 hb, V2& H0, V2& H1) const {
    const V2 ia = Ainv_ * ha, ib = Ainv_ * hb;
    H0 = ib - ia;
    H1 = (tb * ib - ta * ia) - Ainv_ * H0;
  }

  /// A^{-T} c: int_0^tau c . h = (A^{-T} c) . (h(tau) - z0).
  V2 ainv_transpose(V2 c) const {
    return {Ainv_.a11 * c.a + Ainv_.a21 * c.b, Ainv_.a12 * c.a + Ainv_.a22 * c.b};
  }

  /// int_{ta}^{tb} y dtau.
  double integral(const Lin& y, double ta, V2 ha, double tb, V2 hb) const {
    const V2 H0 = Ainv_ * hb - Ainv_ * ha;
    return y.c0 * (tb - ta) + 0.5 * y.c1 * (tb - ta) * (tb + ta) + dot(y.c, H0);
  }

  /// int_{ta}^{tb} y1 y2 dtau for y1 an output of mode m1 and y2 of mode m2 on the same interval;
  /// X12[k][l] solves A1^T X + X A2 = e_k e_l^T (the basis of the Sylvester solutions).
  static double product(const LoopMode& m1, const Lin& y1, const LoopMode& m2, const Lin& y2,
                        const std::array<std::array<M2, 2>, 2>& X12, double ta,
                        std::array<V2, 2> ha, double tb, std::array<V2, 2> hb) {
    V2 H0a, H1a, H0b, H1b;
    m1.h_integrals(ta, ha[0], tb, hb[0], H0a, H1a);
    m2.h_integrals(ta, ha[1], tb, hb[1], H0b, H1b);
    return product(y1, transient_integrals(y1, H0a, H1a), y2, transient_integrals(y2, H0b, H1b),
                   power_integrals(ta, tb), sylvester(y1.c, y2.c, X12), ha, hb);
  }

  /// int_{ta}^{tb} tau^k dtau for k = 0, 1, 2.
  struct PowerIntegrals {
    double t0 = 0.0, t1 = 0.0, t2 = 0.0;
  };
  static PowerIntegrals power_integrals(double ta, double tb) {
    const double d = tb - ta;
    return {d, 0.5 * d * (tb + ta), d * (tb * tb + tb * ta + ta * ta) / 3.0};
  }
  /// c . int h and c . int tau h of an output y = c0 + c1 tau + c . h over [ta, tb] (its mode's
  /// h_integrals H0, H1): its transient's share of the products with polynomials.
  struct TransientIntegrals {
    double h0 = 0.0, h1 = 0.0;
  };
  static TransientIntegrals transient_integrals(const Lin& y, V2 H0, V2 H1) {
    return {dot(y.c, H0), dot(y.c, H1)};
  }
  /// int y1 y2 from the pieces that the products of one interval share: the powers of tau, each
  /// output's transient integrals (g1 of y1 in its mode, g2 of y2 in its), X for c1 c2^T.
  static double product(const Lin& y1, const TransientIntegrals& g1, const Lin& y2,
                        const TransientIntegrals& g2, const PowerIntegrals& d, const M2& X,
                        std::array<V2, 2> ha, std::array<V2, 2> hb) {
    // (c0 + c1 tau)(c0' + c1' tau), the cross terms with the transients, and
    // int h1^T (c1 c2^T) h2 = [h1^T X h2]
    return y1.c0 * y2.c0 * d.t0 + (y1.c0 * y2.c1 + y1.c1 * y2.c0) * d.t1 + y1.c1 * y2.c1 * d.t2 +
           (y1.c0 * g2.h0 + y1.c1 * g2.h1) + (y2.c0 * g1.h0 + y2.c1 * g1.h1) +
           (bilinear(hb[0], X, hb[1]) - bilinear(ha[0], X, ha[1]));
  }

  /// X with A1^T X + X A2 = c1 c2^T, from the basis X12 of the unit right-hand sides.
  static M2 sylvester(V2 c1v, V2 c2v, const std::array<std::array<M2, 2>, 2>& X12) {
    const double c1[2] = {c1v.a, c1v.b}, c2[2] = {c2v.a, c2v.b};
    M2 X{};
    for (int k = 0; k < 2; ++k) {
      for (int l = 0; l < 2; ++l) {
        const double w = c1[k] * c2[l];
        if (w == 0.0) continue;
        const M2& B = X12[k][l];
        X = {X.a11 + w * B.a11, X.a12 + w * B.a12, X.a21 + w * B.a21, X.a22 + w * B.a22};
      }
    }
    return X;
  }

  /// The basis X[k][l] of A1^T X + X A2 = e_k e_l^T.
  static std::array<std::array<M2, 2>, 2> sylvester_basis(const M2& A1, const M2& A2) {
    std::array<std::array<M2, 2>, 2> X{};
    X[0][0] = solve_sylvester(A1, A2, M2{1.0, 0.0, 0.0, 0.0});
    X[0][1] = solve_sylvester(A1, A2, M2{0.0, 1.0, 0.0, 0.0});
    X[1][0] = solve_sylvester(A1, A2, M2{0.0, 0.0, 1.0, 0.0});
    X[1][1] = solve_sylvester(A1, A2, M2{0.0, 0.0, 0.0, 1.0});
    return X;
  }

  bool active() const { return active_; }
  bool is_complex() const { return complex_; }
  double nu() const { return nu_; }
  double rate_max() const { return rate_max_; }
  double rate_min() const { return rate_min_; }
  const M2& A() const { return A_; }
  V2 z0() const { return z0_; }
  V2 p0() const { return p0_; }
  V2 p1() const { return p1_; }
  /// Same start state and input as another mode (then, with the same A, the same solution).
  bool same_interval(const LoopMode& o) const {
    return x0_.a == o.x0_.a && x0_.b == o.x0_.b && b0_.a == o.b0_.a && b0_.b == o.b0_.b &&
           b1_.a == o.b1_.a && b1_.b == o.b1_.b;
  }

 private:
  M2 A_, Ainv_;
  bool complex_ = false, active_ = false, transient_ = false;
  double slow_ = 0.0, fast_ = 0.0, mu_ = 0.0, nu_ = 0.0, rate_max_ = 0.0, rate_min_ = 0.0;
  V2 x0_, b0_, b1_, p0_, p1_, z0_, az0_;
};

/// The closed-loop matrix and input of one drive mode of inertia J under PI speed control, L = 0,
/// with the gear factor g of the mode's direction of power flow (eta_f, or 1/eta_b backdriven;
/// 1 without gear loss) and the mode's constant torque f (Coulomb and rolling friction, gravity):
///   J w' = g [(K_t'/R)(V_ff + k_p r + k_i z - (k_p + K_e') w) - B_m' w] + f,   z' = r - w
/// A = [[-g (K_t' (k_p + K_e')/R + B_m')/J, g K_t' k_i/(R J)], [-1, 0]]; the input per unit of
/// (V_ff + k_p r) is (g K_t'/(R J), 0), per unit of f (1/J, 0) and per unit of r (0, 1).
inline M2 closed_loop_matrix(const DriveModel& c, double J, double kp, double ki, double g = 1.0) {
  return {-g * (c.Kt * (kp + c.Ke) / c.R + c.Bm) / J, g * c.Kt * ki / (c.R * J), -1.0, 0.0};
}

}  // namespace ddmr::exact_detail
