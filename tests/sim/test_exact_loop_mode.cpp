// The closed-loop mode of the exact path under speed control (src/sim/exact_loop_mode.hpp):
// states, outputs and their integrals (single and across two modes) against a classical RK4 at a
// fine step, the steady state against its closed form, and the Sylvester solve against its
// residual; in the three eigenvalue cases (distinct real, repeated, complex).
#include "../../src/sim/exact_loop_mode.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "ddmr/sim/control.hpp"
#include "test_support.hpp"

namespace ddmr::exact_detail {
namespace {

using testing::p3dx;

/// Two modes and their inputs, integrated together with the integrals the run needs.
struct Pair {
  LoopMode m[2];
  V2 b0[2], b1[2];
};

/// The state of RK4: x of both modes, int y_0, int y_0^2, int y_0 y_1 (y = the test outputs).
using Rk = std::array<double, 7>;

/// The test outputs: y_m = 0.3 + 2 tau + 1.5 w_m - 4 z_m (any affine output of the state).
double out(const Rk& x, int m, double tau) {
  return 0.3 + 2.0 * tau + 1.5 * x[2 * m] - 4.0 * x[2 * m + 1];
}

Rk rhs(const Pair& p, const Rk& x, double tau) {
  Rk d{};
  for (int m = 0; m < 2; ++m) {
    const M2& A = p.m[m].A();
    const double w = x[2 * m], z = x[2 * m + 1];
    d[2 * m] = A.a11 * w + A.a12 * z + p.b0[m].a + p.b1[m].a * tau;
    d[2 * m + 1] = A.a21 * w + A.a22 * z + p.b0[m].b + p.b1[m].b * tau;
  }
  const double y0 = out(x, 0, tau), y1 = out(x, 1, tau);
  d[4] = y0;
  d[5] = y0 * y0;
  d[6] = y0 * y1;
  return d;
}

/// Classical RK4 with n steps over [0, T] from x.
Rk rk4(const Pair& p, Rk x, double T, int n) {
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    auto add = [](const Rk& a, const Rk& b, double s) {
      Rk r{};
      for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + s * b[i];
      return r;
    };
    const Rk k1 = rhs(p, x, t);
    const Rk k2 = rhs(p, add(x, k1, 0.5 * h), t + 0.5 * h);
    const Rk k3 = rhs(p, add(x, k2, 0.5 * h), t + 0.5 * h);
    const Rk k4 = rhs(p, add(x, k3, h), t + h);
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  return x;
}

/// Checks the closed form of both modes against RK4 over [0, T] from x0 (w, z per mode).
void check_against_rk4(Pair& p, const std::array<V2, 2>& x0, double T) {
  for (int m = 0; m < 2; ++m) p.m[m].begin(x0[m], p.b0[m], p.b1[m]);
  // 1e-6 s steps: the fastest rate is ~250/s, RK4's error per unit time ~ (h lambda)^4 lambda
  // ~ 1e-17; over 0.2 s what remains is the rounding of 2e5 steps, ~1e-12 relative
  Rk x{x0[0].a, x0[0].b, x0[1].a, x0[1].b, 0.0, 0.0, 0.0};
  const Rk ref = rk4(p, x, T, static_cast<int>(std::lround(T / 1e-6)));
  std::array<V2, 2> ha{}, hb{};
  std::array<Lin, 2> y{};
  for (int m = 0; m < 2; ++m) {
    ha[m] = p.m[m].h_at(0.0);
    hb[m] = p.m[m].h_at(T);
    y[m] = p.m[m].output(0.3, 2.0, V2{1.5, -4.0});
    const V2 xT = p.m[m].p0() + T * p.m[m].p1() + hb[m];
    const double scale = std::abs(ref[2 * m]) + std::abs(ref[2 * m + 1]) + 1.0;
    // rounding of the RK4 sum over 2e5 steps and of the closed form: 1e-10 of the state's scale
    EXPECT_NEAR(xT.a, ref[2 * m], 1e-10 * scale) << "w, mode " << m;
    EXPECT_NEAR(xT.b, ref[2 * m + 1], 1e-10 * scale) << "z, mode " << m;
    // the output's value at T from the Lin and from the state
    EXPECT_NEAR(p.m[m].jet(y[m], T, hb[m]).f, 0.3 + 2.0 * T + 1.5 * xT.a - 4.0 * xT.b,
                1e-12 * (scale + 4.0));
  }
  const double i0 = p.m[0].integral(y[0], 0.0, ha[0], T, hb[0]);
  const auto X00 = LoopMode::sylvester_basis(p.m[0].A(), p.m[0].A());
  const auto X01 = LoopMode::sylvester_basis(p.m[0].A(), p.m[1].A());
  const double sq =
      LoopMode::product(p.m[0], y[0], p.m[0], y[0], X00, 0.0, {ha[0], ha[0]}, T, {hb[0], hb[0]});
  const double cross =
      LoopMode::product(p.m[0], y[0], p.m[1], y[1], X01, 0.0, {ha[0], ha[1]}, T, {hb[0], hb[1]});
  // integrals: the same rounding bound, relative to the integral of |y| (order of the value)
  EXPECT_NEAR(i0, ref[4], 1e-10 * (std::abs(ref[4]) + 1.0));
  EXPECT_NEAR(sq, ref[5], 1e-10 * (std::abs(ref[5]) + 1.0));
  EXPECT_NEAR(cross, ref[6], 1e-10 * (std::abs(ref[6]) + 1.0));
}

/// The P3-DX's sum and difference modes with the default gains (or those given).
Pair p3dx_pair(double kp_scale = 1.0, double ki_scale = 1.0) {
  const DriveModel c = make_drive_model(p3dx());
  const SpeedControl ctl = default_speed_control(c, 12.0);
  Pair p;
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(p.m[m].init(
        closed_loop_matrix(c, c.mode_inertia[m], kp_scale * ctl.kp, ki_scale * ctl.ki)));
  }
  // a ramp reference: (V_ff + k_p r) and r affine in tau
  p.b0[0] = {40.0, 2.0};
  p.b1[0] = {-15.0, 6.0};
  p.b0[1] = {-8.0, -0.5};
  p.b1[1] = {3.0, 1.0};
  return p;
}

TEST(LoopMode, DefaultGainsMatchRk4InBothModes) {
  // sum mode: the double pole of the default gains (repeated eigenvalue, on the branch boundary);
  // difference mode (smaller inertia): two distinct real poles
  Pair p = p3dx_pair();
  check_against_rk4(p, {V2{0.0, 0.0}, V2{0.0, 0.0}}, 0.2);
  check_against_rk4(p, {V2{3.0, -0.01}, V2{-1.0, 0.02}}, 0.2);
}

TEST(LoopMode, DistinctAndComplexPolesMatchRk4) {
  // k_i ten times lower: both modes real and distinct; k_i 30 times higher: complex pairs
  for (double ki_scale : {0.1, 30.0}) {
    Pair p = p3dx_pair(1.0, ki_scale);
    if (ki_scale > 1.0) {
      EXPECT_TRUE(p.m[0].is_complex());
      EXPECT_TRUE(p.m[1].is_complex());
    } else {
      EXPECT_FALSE(p.m[0].is_complex());
      EXPECT_FALSE(p.m[1].is_complex());
    }
    check_against_rk4(p, {V2{1.0, 0.0}, V2{-2.0, 0.05}}, 0.2);
  }
}

TEST(LoopMode, SteadyStateIsTheClosedForm) {
  // constant input: x_p = -A^-1 b0 is the steady state, and integral action gives w = r exactly:
  // z' = r - w = 0; then a11 r + a12 z + b0 = 0 gives z
  const DriveModel c = make_drive_model(p3dx());
  const SpeedControl ctl = default_speed_control(c, 12.0);
  LoopMode m;
  ASSERT_TRUE(m.init(closed_loop_matrix(c, c.mode_inertia[0], ctl.kp, ctl.ki)));
  const double r = 5.0, vin = 3.0;  // rad/s, and the (V_ff + k_p r) input's rate term, 1/s^2
  m.begin(V2{0.0, 0.0}, V2{vin, r}, V2{0.0, 0.0});
  const M2& A = m.A();
  EXPECT_NEAR(m.p0().a, r, 1e-13 * r);
  EXPECT_NEAR(m.p0().b, -(A.a11 * r + vin) / A.a12, 1e-13 * std::abs(m.p0().b));
  EXPECT_EQ(m.p1().a, 0.0);
  EXPECT_EQ(m.p1().b, 0.0);
  // after 200 time constants of the slowest pole nothing of the transient is left
  const V2 h = m.h_at(200.0 / m.rate_min());
  EXPECT_LT(std::abs(h.a) + std::abs(h.b), 1e-60);
}

TEST(LoopMode, SylvesterSolutionHasNoResidual) {
  Pair p = p3dx_pair(1.0, 30.0);
  const M2 &A1 = p.m[0].A(), &A2 = p.m[1].A();
  const M2 S{0.7, -1.3, 2.1, 0.4};
  const M2 X = solve_sylvester(A1, A2, S);
  const M2 A1t{A1.a11, A1.a21, A1.a12, A1.a22};
  const M2 L = A1t * X, R = X * A2;
  // a 4 x 4 solve with pivoting: rounding relative to |A| |X|
  const double scale = (std::abs(A1.a11) + std::abs(A2.a11)) *
                       (std::abs(X.a11) + std::abs(X.a12) + std::abs(X.a21) + std::abs(X.a22));
  EXPECT_NEAR(L.a11 + R.a11, S.a11, 1e-13 * scale);
  EXPECT_NEAR(L.a12 + R.a12, S.a12, 1e-13 * scale);
  EXPECT_NEAR(L.a21 + R.a21, S.a21, 1e-13 * scale);
  EXPECT_NEAR(L.a22 + R.a22, S.a22, 1e-13 * scale);
}

TEST(LoopMode, UnstableMatrixIsRefused) {
  LoopMode m;
  EXPECT_FALSE(m.init(M2{1.0, 0.0, 0.0, -1.0}));         // det < 0
  EXPECT_FALSE(m.init(M2{-1.0, 1.0, -1.0, 0.0 + 2.0}));  // trace > 0
  EXPECT_FALSE(m.init(M2{-1.0, 0.0, -1.0, 0.0}));        // k_i = 0: singular
}

}  // namespace
}  // namespace ddmr::exact_detail
