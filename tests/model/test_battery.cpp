// The battery model (model/battery.hpp) against closed forms and independent integrations:
// WPILib's V = V_ocv - I R0, the RC step response, the time to cutoff at constant power, the
// energy chain, the stack scaling, the charge limit, the power limit and the partials.
#include "ddmr/model/battery.hpp"

#include <gtest/gtest.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <functional>
#include <vector>

namespace ddmr {
namespace {

namespace odeint = boost::numeric::odeint;

/// A Li-ion-like cell: a 5-point OCV table (V per cell), R0, one RC pair.
BatteryParams liion_cell() {
  BatteryParams p;
  p.capacity_Ah = 2.5;
  p.initial_soc = 1.0;
  p.ocv = {{0.0, 3.0}, {0.1, 3.45}, {0.5, 3.7}, {0.9, 4.0}, {1.0, 4.2}};
  p.resistance = 0.05;
  p.rc = {{0.02, 1500.0}};
  return p;
}

/// A linear, flat or sloped OCV, R0 only.
BatteryParams linear_cell(double full, double empty, double r0) {
  BatteryParams p;
  p.capacity_Ah = 7.2;
  p.ocv_full = full;
  p.ocv_empty = empty;
  p.resistance = r0;
  return p;
}

/// State vector of the integrations below: soc, v_0, v_1, v_2, then quadratures.
using Vec = std::array<double, 4>;

BatteryState state_of(const Vec& x) { return {x[0], {x[1], x[2], x[3]}}; }

/// x' at a given current.
void rates_into(const BatteryModel& m, const Vec& x, double I, Vec& dx) {
  const BatteryRates r = battery_rates(m, state_of(x), I);
  dx = {r.soc_rate, r.v_rate[0], r.v_rate[1], r.v_rate[2]};
}

/// One classical RK4 step of x' = f(x, t) (the test's own integrator, independent of odeint).
template <class X, class F>
void rk4_step(X& x, double t, double h, F&& f) {
  X k1, k2, k3, k4, y;
  auto axpy = [](const X& a, double c, const X& b) {
    X out;
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] + c * b[i];
    return out;
  };
  f(x, k1, t);
  y = axpy(x, h / 2, k1);
  f(y, k2, t + h / 2);
  y = axpy(x, h / 2, k2);
  f(y, k3, t + h / 2);
  y = axpy(x, h, k3);
  f(y, k4, t + h);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

TEST(Battery, WpilibParityFlatOcvAndR0) {
  // WPILib BatterySim: V = V_nom - I R. Given a current, P = (V_ocv - I R0) I; asked for that P,
  // the battery gives back that current and voltage (1e-12: a few roundings of a quadratic root)
  const BatteryModel m = make_battery_model(linear_cell(12.0, 12.0, 0.02));
  for (const double I : {0.0, 0.5, 5.0, 40.0, 150.0, 299.0}) {
    const double P = (12.0 - I * 0.02) * I;
    const BatteryOperatingPoint op = battery_operating_point(m, initial_battery_state(m), P);
    EXPECT_EQ(op.status, BatteryDelivery::ok) << I;
    EXPECT_NEAR(op.current_A, I, 1e-12 * std::max(1.0, I)) << I;
    EXPECT_NEAR(op.terminal_V, 12.0 - op.current_A * 0.02, 1e-12 * 12.0) << I;
    EXPECT_NEAR(op.terminal_V * op.current_A, P, 1e-12 * std::max(1.0, P)) << I;
    EXPECT_EQ(op.brake_power_W, 0.0);
  }
  // R0 = 0: I = P / E exactly
  const BatteryModel ideal = make_battery_model(linear_cell(12.0, 12.0, 0.0));
  const BatteryOperatingPoint op =
      battery_operating_point(ideal, initial_battery_state(ideal), 60.0);
  EXPECT_DOUBLE_EQ(op.current_A, 5.0);
  EXPECT_DOUBLE_EQ(op.terminal_V, 12.0);
  // on charge too (negative P): the smaller-magnitude root, still V_t I = P
  const BatteryOperatingPoint c = battery_operating_point(m, initial_battery_state(m), -100.0);
  EXPECT_LT(c.current_A, 0.0);
  EXPECT_NEAR(c.terminal_V * c.current_A, -100.0, 1e-12 * 100.0);
  EXPECT_NEAR(c.terminal_V, 12.0 - 0.02 * c.current_A, 1e-12 * 12.0);
}

TEST(Battery, OcvTableIsLinearBetweenPointsAndScaled) {
  BatteryParams p = liion_cell();
  p.cells_series = 3;
  const BatteryModel m = make_battery_model(p);
  EXPECT_DOUBLE_EQ(ocv(m, 0.0), 9.0);
  EXPECT_DOUBLE_EQ(ocv(m, 1.0), 12.6);
  EXPECT_DOUBLE_EQ(ocv(m, 0.3), 3.0 * (3.45 + (3.7 - 3.45) * 0.5));
  EXPECT_DOUBLE_EQ(ocv(m, -0.2), 9.0);  // clamped
  EXPECT_DOUBLE_EQ(ocv(m, 1.5), 12.6);
  // the right piece at a knot
  EXPECT_NEAR(ocv_slope(m, 0.1), 3.0 * 0.25 / 0.4, 1e-12);
  EXPECT_NEAR(ocv_slope(m, 0.05), 3.0 * 0.45 / 0.1, 1e-12);
  EXPECT_NEAR(ocv_slope(m, 1.0), 3.0 * 0.2 / 0.1, 1e-12);
}

TEST(Battery, RcStepReaches632PercentAtTau) {
  // C1 v' = dI - v / R1 from v = 0: v(tau) = (1 - e^-1) R1 dI. RK4 with h = tau / 2000: its error
  // ~ (h / tau)^4 ~ 1e-14 of R1 dI, far below the 1e-9 asked
  BatteryParams p = linear_cell(12.6, 11.0, 0.01);
  p.rc = {{0.015, 2000.0}};
  const BatteryModel m = make_battery_model(p);
  const double tau = 0.015 * 2000.0, dI = 8.0;
  EXPECT_DOUBLE_EQ(m.tau[0], tau);
  Vec x = {1.0, 0.0, 0.0, 0.0};
  const int n = 2000;
  for (int i = 0; i < n; ++i)
    rk4_step(x, i * tau / n, tau / n,
             [&](const Vec& y, Vec& dy, double) { rates_into(m, y, dI, dy); });
  const double R1dI = 0.015 * dI;
  EXPECT_NEAR(x[1], (1.0 - std::exp(-1.0)) * R1dI, 1e-9 * R1dI);
  EXPECT_NEAR(x[1] / R1dI, 0.632, 0.0005);
  // and the charge drawn: s = 1 - dI tau / Q (constant current; RK4 exact on a linear s, up to
  // the roundings of 2000 additions, ~1e-13)
  EXPECT_NEAR(x[0], 1.0 - dI * tau / m.Q_As, 1e-12);
  // terminal voltage after the step: OCV - R0 dI - v
  const BatteryState st = state_of(x);
  EXPECT_NEAR(
      ocv(m, st.soc) - 0.01 * dI - st.v[0],
      battery_operating_point(m, st, (ocv(m, st.soc) - 0.01 * dI - st.v[0]) * dI).terminal_V,
      1e-12 * 12.0);
}

/// Integrates a constant-power discharge with dopri5 (dense output, rtol = atol = 1e-12) and
/// locates the cutoff (V_t <= cutoff) by bisection on the dense output to 1e-12 s.
double dopri5_time_to_cutoff(const BatteryModel& m, double P) {
  auto rhs = [&](const Vec& x, Vec& dx, double) {
    rates_into(m, x, battery_operating_point(m, state_of(x), P).current_A, dx);
  };
  auto vt = [&](const Vec& x) { return battery_operating_point(m, state_of(x), P).terminal_V; };
  auto stepper = odeint::make_dense_output(1e-12, 1e-12, odeint::runge_kutta_dopri5<Vec>());
  const BatteryState x0 = initial_battery_state(m);
  stepper.initialize(Vec{x0.soc, 0.0, 0.0, 0.0}, 0.0, 1.0);
  while (!below_cutoff(m, vt(stepper.current_state()), stepper.current_state()[0])) {
    stepper.do_step(rhs);
    if (stepper.current_time() > 1e7) return NAN;
  }
  double lo = stepper.previous_time(), hi = stepper.current_time();
  Vec x;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    stepper.calc_state(mid, x);
    (below_cutoff(m, vt(x), x[0]) ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Battery, ConstantPowerToCutoffR0ZeroIsClosedForm) {
  // R0 = 0, no RC: V_t = OCV(s), I = P / OCV(s), so Q ds = -P / OCV dt and the time to the cutoff
  // s_c (OCV(s_c) = cutoff) is t = Q int_{s_c}^{s0} OCV ds / P = chemical_energy_between / P,
  // with s_c on the table's second piece solved by hand
  BatteryParams p = liion_cell();
  p.resistance = 0.0;
  p.rc.clear();
  p.cutoff_voltage = 3.3;
  p.cells_series = 3;
  const BatteryModel m = make_battery_model(p);
  const double P = 40.0;
  const double s_c = 0.0 + (3.3 - 3.0) / (3.45 - 3.0) * 0.1;  // on the first piece
  const double t_exact = chemical_energy_between(m, 1.0, s_c) / P;
  const double t = dopri5_time_to_cutoff(m, P);
  EXPECT_NEAR(t, t_exact, 1e-6 * t_exact);
  // the closed form of the integral, by hand for the five pieces (V x N_s x Q)
  const double area = 0.5 * (3.3 + 3.45) * (0.1 - s_c) + 0.5 * (3.45 + 3.7) * 0.4 +
                      0.5 * (3.7 + 4.0) * 0.4 + 0.5 * (4.0 + 4.2) * 0.1;
  EXPECT_NEAR(t_exact, 3.0 * 3600.0 * 2.5 * area / P, 1e-12 * t_exact);
}

/// Composite 5-point Gauss-Legendre of f over [a, b] in n panels.
double gauss(const std::function<double(double)>& f, double a, double b, int n) {
  static const double xg[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                               0.9061798459386640};
  static const double wg[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                               0.2369268850561891, 0.2369268850561891};
  double acc = 0.0;
  const double h = (b - a) / n;
  for (int i = 0; i < n; ++i) {
    const double c = a + (i + 0.5) * h;
    for (int k = 0; k < 5; ++k) acc += wg[k] * f(c + 0.5 * h * xg[k]);
  }
  return acc * 0.5 * h;
}

TEST(Battery, ConstantPowerToCutoffWithR0AgainstQuadrature) {
  // R0 > 0, no RC: I depends on s alone, so t = int_{s_c}^{s0} Q / I(s) ds, with s_c the root of
  // V_t(s) = cutoff (bisection), by Gauss-Legendre on each OCV piece (smooth inside a piece): an
  // integration independent of the ODE path. 1e-6 of the time asked; both agree far closer
  BatteryParams p = liion_cell();
  p.rc.clear();
  p.resistance = 0.08;
  p.cutoff_voltage = 3.2;
  p.cells_series = 4;
  p.cells_parallel = 2;
  const BatteryModel m = make_battery_model(p);
  const double P = 120.0;
  auto at = [&](double s) { return battery_operating_point(m, BatteryState{s, {}}, P); };
  double lo = 0.0, hi = 1.0;
  ASSERT_LT(at(lo).terminal_V, m.cutoff_V);
  while (hi - lo > 1e-15) {
    const double mid = 0.5 * (lo + hi);
    (at(mid).terminal_V <= m.cutoff_V ? lo : hi) = mid;
  }
  const double s_c = 0.5 * (lo + hi);
  const auto inv_current = [&](double s) { return m.Q_As / at(s).current_A; };
  double t_quad = 0.0;
  std::vector<double> knots = {s_c};
  for (const double k : m.soc)
    if (k > s_c) knots.push_back(k);
  ASSERT_GE(knots.size(), 3u);
  for (std::size_t i = 0; i + 1 < knots.size(); ++i)
    t_quad += gauss(inv_current, knots[i], knots[i + 1], 50);
  const double t = dopri5_time_to_cutoff(m, P);
  EXPECT_NEAR(t, t_quad, 1e-6 * t_quad);
  EXPECT_NEAR(t, t_quad, 1e-9 * t_quad) << "measured agreement, for the record";
}

TEST(Battery, ConstantPowerWithRcAgainstRk4) {
  // with an RC pair the current depends on v as well: dopri5 against the test's RK4 (h = 0.05 s,
  // tau = 30 s) on the same cutoff, found on RK4's steps by linear interpolation of V_t
  BatteryParams p = liion_cell();
  p.cutoff_voltage = 3.4;
  const BatteryModel m = make_battery_model(p);
  const double P = 9.0;
  const double t = dopri5_time_to_cutoff(m, P);
  Vec x = {1.0, 0.0, 0.0, 0.0};
  auto f = [&](const Vec& y, Vec& dy, double) {
    rates_into(m, y, battery_operating_point(m, state_of(y), P).current_A, dy);
  };
  const double h = 0.05;
  double tr = 0.0, v_prev = battery_operating_point(m, state_of(x), P).terminal_V;
  for (;;) {
    rk4_step(x, tr, h, f);
    tr += h;
    const double v = battery_operating_point(m, state_of(x), P).terminal_V;
    if (v <= m.cutoff_V) {
      tr -= h * (m.cutoff_V - v) / (v_prev - v);
      break;
    }
    v_prev = v;
  }
  // the interpolation within one 0.05 s step is off by ~h^2 V''/(8 V') << 1e-6 of ~3000 s
  EXPECT_NEAR(t, tr, 1e-6 * t);
}

TEST(Battery, EnergyChainClosesPointwiseAndOverARun) {
  BatteryParams p = liion_cell();
  p.rc = {{0.02, 1500.0}, {0.01, 40.0}, {0.005, 4.0}};
  p.charge_efficiency = 0.95;
  p.cells_series = 3;
  const BatteryModel m = make_battery_model(p);
  // pointwise: p_chem = V_t I + R0 I^2 + sum v^2 / R + d/dt stored + p_coulombic (1e-12 of the
  // largest term: a few roundings)
  for (const double I : {-20.0, -3.0, 0.0, 2.0, 15.0}) {
    const BatteryState x{0.6, {0.05, -0.02, 0.01}};
    const BatteryRates r = battery_rates(m, x, I);
    const double vt = ocv(m, x.soc) - m.R0 * I - (x.v[0] + x.v[1] + x.v[2]);
    EXPECT_NEAR(r.chemical_W,
                vt * I + r.r0_loss_W + r.rc_loss_W + r.rc_stored_rate_W + r.coulombic_loss_W,
                1e-12 * std::max(1.0, std::abs(ocv(m, x.soc) * I)))
        << I;
    // the stored rate is d/dt of rc_stored_energy (sum C v v')
    double stored_rate = 0.0;
    for (std::size_t k = 0; k < 3; ++k) stored_rate += m.C[k] * x.v[k] * r.v_rate[k];
    EXPECT_NEAR(r.rc_stored_rate_W, stored_rate, 1e-12 * 100.0);
    EXPECT_GE(r.coulombic_loss_W, 0.0);
    EXPECT_EQ(r.coulombic_loss_W > 0.0, I < 0.0);
  }
  // over a run with discharge and charge (P from +80 W to -40 W): int p_chem dt =
  // chemical_energy_between(s0, s_end) and = int V_t I + losses + delta stored, 1e-9 of the energy
  using X = std::array<double, 9>;  // s, v0..v2, int p_chem, int V_t I, int losses (3)
  auto rhs = [&](const X& x, X& dx, double t) {
    const double P = 20.0 + 60.0 * std::sin(0.01 * t);
    const BatteryState st{x[0], {x[1], x[2], x[3]}};
    const BatteryOperatingPoint op = battery_operating_point(m, st, P);
    const BatteryRates r = battery_rates(m, st, op.current_A);
    dx = {r.soc_rate,  r.v_rate[0],  r.v_rate[1],
          r.v_rate[2], r.chemical_W, op.terminal_V * op.current_A,
          r.r0_loss_W, r.rc_loss_W,  r.coulombic_loss_W};
  };
  X x{0.9, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0};
  odeint::integrate_adaptive(odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_dopri5<X>()),
                             rhs, x, 0.0, 1500.0, 0.1);
  const BatteryState end{x[0], {x[1], x[2], x[3]}};
  const double scale = std::abs(x[4]) + x[6] + x[7] + x[8];
  ASSERT_GT(scale, 1e4);
  EXPECT_GT(x[8], 1.0) << "the run charged: a coulombic loss";
  EXPECT_NEAR(x[4], chemical_energy_between(m, 0.9, x[0]), 1e-9 * scale);
  EXPECT_NEAR(x[4], x[5] + x[6] + x[7] + rc_stored_energy(m, end) + x[8], 1e-9 * scale);
}

TEST(Battery, ChemicalEnergyBetweenMatchesQuadrature) {
  const BatteryModel m = make_battery_model(liion_cell());
  const auto V = [&](double s) { return ocv(m, s); };
  const double knots[] = {0.0, 0.1, 0.5, 0.9, 1.0};
  double q = 0.0;  // Gauss on each piece is exact for a linear OCV
  for (int i = 0; i < 4; ++i) q += gauss(V, knots[i], knots[i + 1], 1);
  EXPECT_NEAR(chemical_energy_between(m, 1.0, 0.0), m.Q_As * q, 1e-12 * m.Q_As * 4.2);
  // charging from 0.3 to 0.7 takes chemical energy in: negative (0.5 is a knot)
  EXPECT_NEAR(chemical_energy_between(m, 0.3, 0.7),
              -m.Q_As * (gauss(V, 0.3, 0.5, 1) + gauss(V, 0.5, 0.7, 1)), 1e-12 * m.Q_As * 4.2);
  EXPECT_EQ(chemical_energy_between(m, 0.4, 0.4), 0.0);
  // outside [0, 1] the OCV is held
  EXPECT_NEAR(chemical_energy_between(m, 0.0, -0.01), m.Q_As * 0.01 * 3.0, 1e-12 * m.Q_As);
}

TEST(Battery, StackEqualsItsCellsSimulatedAsOne) {
  // N_s x N_p cells: the stack at power P is each cell at P / (N_s N_p): V_t x N_s, I x N_p, the
  // same SoC, v_k x N_s, losses x N_s N_p (1e-12 relative: the scalings are roundings apart)
  BatteryParams cell = liion_cell();
  cell.rc = {{0.02, 1500.0}, {0.004, 100.0}};
  cell.max_charge_current = 1.5;
  BatteryParams stack = cell;
  stack.cells_series = 4;
  stack.cells_parallel = 3;
  const BatteryModel mc = make_battery_model(cell), ms = make_battery_model(stack);
  const double n = 12.0;
  using X = std::array<double, 4>;
  X xc{1.0, 0, 0, 0}, xs{1.0, 0, 0, 0};
  auto power = [](double t) { return 40.0 + 60.0 * std::cos(0.02 * t); };  // W, the stack's
  auto run = [&](const BatteryModel& m, double scale) {
    return [&m, scale, power](const X& y, X& dy, double t) {
      rates_into(m, y, battery_operating_point(m, state_of(y), power(t) * scale).current_A, dy);
    };
  };
  for (int i = 0; i < 2000; ++i) {
    rk4_step(xc, i * 1.0, 1.0, run(mc, 1.0 / n));
    rk4_step(xs, i * 1.0, 1.0, run(ms, 1.0));
    if (i % 97 != 0) continue;
    const BatteryState c = state_of(xc), s = state_of(xs);
    const double P = power((i + 1) * 1.0);
    const BatteryOperatingPoint oc = battery_operating_point(mc, c, P / n);
    const BatteryOperatingPoint os = battery_operating_point(ms, s, P);
    EXPECT_EQ(oc.status, os.status);
    EXPECT_NEAR(os.terminal_V, 4.0 * oc.terminal_V, 1e-12 * os.terminal_V);
    EXPECT_NEAR(os.current_A, 3.0 * oc.current_A, 1e-12 * 10.0);
    EXPECT_NEAR(os.brake_power_W, n * oc.brake_power_W, 1e-12 * 100.0);
    EXPECT_NEAR(s.soc, c.soc, 1e-12);
    EXPECT_NEAR(s.v[0], 4.0 * c.v[0], 1e-12);
    EXPECT_NEAR(s.v[1], 4.0 * c.v[1], 1e-12);
    const BatteryRates rc = battery_rates(mc, c, oc.current_A),
                       rs = battery_rates(ms, s, os.current_A);
    EXPECT_NEAR(rs.r0_loss_W, n * rc.r0_loss_W, 1e-12 * 10.0);
    EXPECT_NEAR(rs.rc_loss_W, n * rc.rc_loss_W, 1e-12 * 10.0);
    EXPECT_NEAR(rs.chemical_W, n * rc.chemical_W, 1e-12 * 100.0);
  }
  EXPECT_LT(xs[0], 0.95) << "the run must have drained the stack";
  EXPECT_DOUBLE_EQ(ms.max_charge_A, 4.5);
  EXPECT_DOUBLE_EQ(ms.tau[0], mc.tau[0]);
}

TEST(Battery, ChargeAboveTheLimitIsSplitExactly) {
  BatteryParams p = linear_cell(12.6, 11.0, 0.05);
  p.max_charge_current = 2.0;
  const BatteryModel m = make_battery_model(p);
  const BatteryState x{0.5, {}};
  const double E = ocv(m, 0.5);
  for (const double P : {-200.0, -50.0, -25.0}) {
    const BatteryOperatingPoint op = battery_operating_point(m, x, P);
    ASSERT_EQ(op.status, BatteryDelivery::charge_limited) << P;
    EXPECT_EQ(op.current_A, -2.0);
    EXPECT_DOUBLE_EQ(op.terminal_V, E + 0.05 * 2.0);
    EXPECT_DOUBLE_EQ(op.accepted_power_W, -(E + 0.1) * 2.0);
    EXPECT_GT(op.brake_power_W, 0.0);
    // accepted + brake = asked, in magnitudes: |accepted| + brake = |P| (1e-12: one rounding)
    EXPECT_NEAR(-op.accepted_power_W + op.brake_power_W, -P, 1e-12 * 200.0) << P;
  }
  // below the limit nothing goes to the brake
  const BatteryOperatingPoint small = battery_operating_point(m, x, -20.0);
  EXPECT_EQ(small.status, BatteryDelivery::ok);
  EXPECT_GT(small.current_A, -2.0);
  EXPECT_EQ(small.brake_power_W, 0.0);
  EXPECT_NEAR(small.accepted_power_W, -20.0, 1e-12);
}

TEST(Battery, BeyondMaxPowerIsAStatus) {
  // P_max = E^2 / (4 R0) = 12^2 / 0.4 = 360 W
  const BatteryModel m = make_battery_model(linear_cell(12.0, 12.0, 0.1));
  const BatteryState x = initial_battery_state(m);
  const BatteryOperatingPoint below = battery_operating_point(m, x, 359.99);
  EXPECT_EQ(below.status, BatteryDelivery::ok);
  EXPECT_NEAR(below.terminal_V * below.current_A, 359.99, 1e-9);
  const BatteryOperatingPoint at = battery_operating_point(m, x, 360.0);
  EXPECT_EQ(at.status, BatteryDelivery::ok);
  EXPECT_NEAR(at.current_A, 60.0, 1e-6);
  const BatteryOperatingPoint over = battery_operating_point(m, x, 360.01);
  EXPECT_EQ(over.status, BatteryDelivery::beyond_max_power);
  EXPECT_DOUBLE_EQ(over.current_A, 60.0);
  EXPECT_DOUBLE_EQ(over.terminal_V, 6.0);
  EXPECT_DOUBLE_EQ(over.accepted_power_W, 360.0);
  // R0 = 0 with no source voltage left: cannot deliver either
  BatteryParams p = linear_cell(12.0, 12.0, 0.0);
  p.rc = {{0.1, 10.0}};
  const BatteryModel ideal = make_battery_model(p);
  const BatteryOperatingPoint none =
      battery_operating_point(ideal, BatteryState{1.0, {12.5}}, 10.0);
  EXPECT_EQ(none.status, BatteryDelivery::beyond_max_power);
  EXPECT_EQ(none.current_A, 0.0);
}

TEST(Battery, CutoffEndsTheSupply) {
  BatteryParams p = linear_cell(4.2, 3.0, 0.05);
  p.cutoff_voltage = 3.3;
  p.cells_series = 2;
  const BatteryModel m = make_battery_model(p);
  EXPECT_FALSE(below_cutoff(m, 6.61, 0.5));
  EXPECT_TRUE(below_cutoff(m, 6.6, 0.5));
  EXPECT_TRUE(below_cutoff(m, 8.0, 0.0));
  const BatteryModel none = make_battery_model(linear_cell(4.2, 3.0, 0.05));
  EXPECT_FALSE(below_cutoff(none, 0.1, 0.01));
  EXPECT_TRUE(below_cutoff(none, 4.0, -1e-9));
}

TEST(Battery, CurrentPartialsMatchFiniteDifferences) {
  // central differences with step h: truncation ~h^2 I''' ~ 1e-10, rounding ~1e-16 / h ~ 1e-11;
  // 1e-7 relative leaves room for both
  BatteryParams p = liion_cell();
  p.rc = {{0.02, 1500.0}, {0.01, 50.0}};
  p.cells_series = 3;
  const BatteryModel m = make_battery_model(p);
  for (const double P : {-30.0, 5.0, 60.0}) {
    const BatteryState x{0.63, {0.03, -0.01}};
    const BatteryCurrentPartials d = battery_current_partials(m, x, P);
    auto I = [&](const BatteryState& y, double q) {
      return battery_operating_point(m, y, q).current_A;
    };
    const double hp = 1e-3, hs = 1e-5, hv = 1e-5;
    EXPECT_NEAR(d.dI_dP, (I(x, P + hp) - I(x, P - hp)) / (2 * hp), 1e-7 * std::abs(d.dI_dP)) << P;
    BatteryState a = x, b = x;
    a.soc += hs;
    b.soc -= hs;
    EXPECT_NEAR(d.dI_dsoc, (I(a, P) - I(b, P)) / (2 * hs), 1e-7 * std::abs(d.dI_dsoc) + 1e-12) << P;
    for (std::size_t k = 0; k < 2; ++k) {
      a = x;
      b = x;
      a.v[k] += hv;
      b.v[k] -= hv;
      EXPECT_NEAR(d.dI_dv[k], (I(a, P) - I(b, P)) / (2 * hv), 1e-7 * std::abs(d.dI_dv[k])) << P;
    }
    EXPECT_EQ(d.dI_dv[2], 0.0);  // no third pair
  }
  // a clamped current does not follow P
  BatteryParams q = linear_cell(12.6, 11.0, 0.05);
  q.max_charge_current = 1.0;
  const BatteryModel mq = make_battery_model(q);
  const BatteryCurrentPartials z = battery_current_partials(mq, BatteryState{0.5, {}}, -100.0);
  EXPECT_EQ(z.dI_dP, 0.0);
  EXPECT_EQ(z.dI_dsoc, 0.0);
}

TEST(Battery, RatesJacobianMatchesFiniteDifferences) {
  // the same differences as above, of x' = f(x, P) through battery_operating_point; 1e-6 of the
  // row's largest entry (the entries span many orders: 1/Q ~ 1e-5, 1/tau ~ 1)
  BatteryParams p = liion_cell();
  p.rc = {{0.02, 1500.0}, {0.01, 50.0}, {0.002, 5.0}};
  p.charge_efficiency = 0.9;
  p.cells_parallel = 2;
  const BatteryModel m = make_battery_model(p);
  auto f = [&](const BatteryState& y, double P) {
    const BatteryRates r = battery_rates(m, y, battery_operating_point(m, y, P).current_A);
    return std::array<double, 4>{r.soc_rate, r.v_rate[0], r.v_rate[1], r.v_rate[2]};
  };
  for (const double P : {-8.0, 12.0}) {  // charge (eta_c) and discharge
    const BatteryState x{0.4, {0.02, -0.01, 0.004}};
    const BatteryRatesJacobian J = battery_rates_jacobian(m, x, P);
    for (std::size_t j = 0; j < 5; ++j) {
      BatteryState a = x, b = x;
      double qa = P, qb = P, h = 1e-5;
      if (j == 0) {
        a.soc += h;
        b.soc -= h;
      } else if (j < 4) {
        a.v[j - 1] += h;
        b.v[j - 1] -= h;
      } else {
        h = 1e-3;
        qa += h;
        qb -= h;
      }
      const auto fa = f(a, qa), fb = f(b, qb);
      for (std::size_t i = 0; i < 4; ++i) {
        const double fd = (fa[i] - fb[i]) / (2 * h);
        const double an = j < 4 ? J.dx[i][j] : J.dP[i];
        double scale = 0.0;
        for (std::size_t c = 0; c < 4; ++c) scale = std::max(scale, std::abs(J.dx[i][c]));
        scale = std::max(scale, std::abs(J.dP[i]));
        EXPECT_NEAR(an, fd, 1e-6 * scale) << "P " << P << " row " << i << " column " << j;
      }
    }
  }
}

}  // namespace
}  // namespace ddmr
