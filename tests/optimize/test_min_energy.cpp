// The minimum-energy move (src/optimize/): the closed form against its own Euler-Lagrange
// equation and the full model, collocation against the closed form, and the optimum against
// trapezoids, coasting, a voltage cap, a free duration and an infeasible duration.
#include "ddmr/optimize/min_energy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <utility>
#include <vector>

#include "test_support.hpp"

namespace ddmr {
namespace {

DriveModel p3dx_drive() { return make_drive_model(testing::p3dx()); }

Move straight(double d, double T) { return {PathKind::straight, d, 0.0, T}; }
Move rotation(double a, double T) { return {PathKind::rotate, a, 0.0, T}; }
Move arc(double d, double rho, double T) { return {PathKind::arc, d, rho, T}; }

/// Options with no limit at all (the closed form's own problem).
MinEnergyOptions unlimited() { return MinEnergyOptions{}; }

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(ClosedForm, LambdaIsTheIssuesFormulaOnAStraightLine) {
  // lambda = sqrt(B'(B' + K_t' K_e' / R)) / J with J = J_d + m r^2 / 2 (the sum mode)
  const DriveModel c = p3dx_drive();
  const ClosedFormMove f = closed_form_move(make_path_model(c, straight(2.0, 4.0)), 4.0);
  const double J = c.mode_inertia[0];
  const double lambda = std::sqrt(c.Bm * (c.Bm + c.Kt * c.Ke / c.R)) / J;
  EXPECT_NEAR(f.lambda, lambda, 1e-14 * lambda);  // the same formula in another order
}

TEST(ClosedForm, SatisfiesEulerLagrangeAndBoundaryConditions) {
  // Euler-Lagrange of int (A2 v'^2 + C2 v^2) + mu int v:  A2 v'' - C2 v = const,
  // v(0) = v(T) = 0, int v = S
  const DriveModel c = p3dx_drive();
  for (const Move& mv : {straight(2.0, 4.0), rotation(3.0, 5.0), arc(1.5, 0.8, 3.0)}) {
    const PathModel m = make_path_model(c, mv);
    const ClosedFormMove f = closed_form_move(m, mv.duration);
    const double T = mv.duration, h = 1e-4;
    double ref = 0.0;
    for (int k = 1; k < 20; ++k) {
      const double t = T * k / 20.0;
      // v'' by central differences of v' (error h^2 v'''' ~ 1e-8 of the scale)
      const double vpp = (f.accel(t + h) - f.accel(t - h)) / (2 * h);
      const double lhs = f.A2 * vpp - f.C2 * f.rate(t);
      if (k == 1) ref = lhs;
      EXPECT_NEAR(lhs, ref, 1e-6 * std::abs(ref)) << "t = " << t;
    }
    EXPECT_EQ(f.rate(0.0), 0.0);
    EXPECT_EQ(f.rate(T), 0.0);
    EXPECT_LT(std::abs(f.rate(1e-9 * T)), 1e-6 * f.A);
    // int v = S by 4-point Gauss on 2000 pieces (error far below 1e-12)
    double S = 0.0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
      const double a = T * k / n, b = T * (k + 1) / n;
      const double x[2] = {0.5 * (a + b) - 0.5 * (b - a) / std::sqrt(3.0),
                           0.5 * (a + b) + 0.5 * (b - a) / std::sqrt(3.0)};
      S += 0.5 * (b - a) * (f.rate(x[0]) + f.rate(x[1]));
    }
    EXPECT_NEAR(S, m.S, 1e-10 * m.S);
  }
}

TEST(ClosedForm, EnergyEqualsTheFlatModelsQuadrature) {
  // E* = C2 A S against int P dt of the flat model (currents and voltages of the full model's
  // laws) by Gauss quadrature: two independent routes, agreement to rounding
  const DriveModel c = p3dx_drive();
  for (const Move& mv : {straight(2.0, 4.0), rotation(-3.0, 5.0), arc(1.5, -0.8, 3.0)}) {
    const PathModel m = make_path_model(c, mv);
    const ClosedFormMove f = closed_form_move(m, mv.duration);
    const MoveEnergy e = profile_energy(m, mv.duration, {}, 2000,
                                        [&](double t) { return f.rate(t); },
                                        [&](double t) { return f.accel(t); });
    EXPECT_NEAR(e.net_J, f.energy_J, 1e-10 * f.energy_J);
  }
}

TEST(ClosedForm, DrawnEnergyAndPeaksMatchAFineScan) {
  // closed_form_energy locates P's sign changes and its exact extremes; a brute-force scan of
  // 2000 pieces (6 points each) and its quadrature must agree to their own error
  const DriveModel c = p3dx_drive();
  for (const Move& mv : {straight(2.0, 4.0), rotation(3.0, 5.0), arc(1.5, 0.8, 3.0)}) {
    const PathModel m = make_path_model(c, mv);
    const ClosedFormMove f = closed_form_move(m, mv.duration);
    const MoveEnergy e = closed_form_energy(m, f);
    const MoveEnergy q = profile_energy(m, mv.duration, {}, 2000,
                                        [&](double t) { return f.rate(t); },
                                        [&](double t) { return f.accel(t); });
    EXPECT_NEAR(e.drawn_J, q.drawn_J, 1e-6 * q.drawn_J);  // the kink of max(P, 0) in q
    // the exact extreme is at or above the scan's, which misses it by O((lambda dt)^2) ~ 1e-8
    for (const auto& [exact, scan] : {std::pair{e.peak_voltage_V, q.peak_voltage_V},
                                      std::pair{e.peak_current_A, q.peak_current_A}}) {
      EXPECT_GE(exact, scan * (1 - 1e-14));
      EXPECT_LT(exact - scan, 1e-7 * scan);
    }
  }
}

TEST(ClosedForm, TheFullModelDrivenByItsVoltagesDrawsItsEnergy) {
  // the closed form's voltages V_j(t), tabulated every 1 ms, drive the full model open loop
  // (ddmr::simulate, its own solver): it moves the distance and draws E* = C2 A S. The table's
  // linear interpolation of V is the only difference: O((lambda h)^2) ~ 3e-6 relative
  const DriveModel c = p3dx_drive();
  for (const Move& mv : {straight(2.0, 4.0), rotation(3.0, 5.0)}) {
    const PathModel m = make_path_model(c, mv);
    const ClosedFormMove f = closed_form_move(m, mv.duration);
    TableSignal right, left;
    const int n = 4000;
    for (int k = 0; k <= n; ++k) {
      const double t = mv.duration * k / n;
      const double tq = k == n ? t * (1 - 1e-15) : t;  // the last value before the stop
      const PathInstant p = path_instant(m, f.rate(tq), f.accel(tq));
      right.points.push_back({t, p.V[0]});
      left.points.push_back({t, p.V[1]});
    }
    Scenario s = testing::make_scenario(right, left, mv.duration);
    s.simulation.output_interval = mv.duration;
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    EXPECT_NEAR(r.energy.net_J, f.energy_J, 1e-5 * f.energy_J);
    if (mv.path == PathKind::straight) {
      EXPECT_NEAR(r.final.x_m, 2.0, 1e-5 * 2.0);
    } else {
      EXPECT_NEAR(r.final.heading_rad, 3.0, 1e-5 * 3.0);
    }
    EXPECT_NEAR(r.final.wheel_speed_right_radps, 0.0, 1e-4 * f.A / c.r);
  }
}

TEST(ClosedForm, LambdaZeroLimitIsTheCubicProfile) {
  // B' = 0: lambda = 0, v = 6 S t (T - t) / T^3, E = 12 A2 S^2 / T^3; a tiny B' tends to it
  RobotParams p = testing::p3dx();
  p.motor.viscous_friction = 0.0;
  const PathModel m0 = make_path_model(make_drive_model(p), straight(2.0, 4.0));
  const ClosedFormMove f0 = closed_form_move(m0, 4.0);
  EXPECT_EQ(f0.lambda, 0.0);
  p.motor.viscous_friction = 1e-12;
  const PathModel m1 = make_path_model(make_drive_model(p), straight(2.0, 4.0));
  const ClosedFormMove f1 = closed_form_move(m1, 4.0);
  EXPECT_GT(f1.lambda, 0.0);
  EXPECT_NEAR(f1.energy_J, f0.energy_J, 1e-8 * f0.energy_J);  // O(B') away
  EXPECT_NEAR(f1.rate(1.3), f0.rate(1.3), 1e-8 * f0.rate(1.3));
}

TEST(Collocation, ReproducesTheClosedFormTo1e6) {
  // the issue's contract: 1e-6 relative in energy (cubic Hermite elements: error ~ N^-6)
  const DriveModel c = p3dx_drive();
  MinEnergyOptions o = unlimited();
  o.force_numerical = true;
  for (const Move& mv : {straight(2.0, 4.0), rotation(3.0, 5.0), arc(1.5, 0.8, 3.0),
                         straight(5.0, 10.0)}) {
    const MinEnergyResult cf = optimize_move(c, mv, unlimited());
    ASSERT_TRUE(cf.ok);
    ASSERT_EQ(cf.method, "closed_form");
    const MinEnergyResult nu = optimize_move(c, mv, o);
    ASSERT_TRUE(nu.ok) << nu.message;
    EXPECT_EQ(nu.method, "collocation");
    EXPECT_LT(rel(nu.energy.net_J, cf.energy.net_J), 1e-6);
    // the profile too (a looser measure: the energy is stationary, the profile only close)
    for (double t : {0.1, 0.37, 0.5, 0.81}) {
      EXPECT_NEAR(nu.rate(t * mv.duration), cf.rate(t * mv.duration), 1e-4 * cf.closed_form->A);
    }
  }
}

TEST(Collocation, EnergyErrorFallsAsTheSixthPowerOfTheMesh) {
  const DriveModel c = p3dx_drive();
  const Move mv = straight(2.0, 4.0);
  const double exact = optimize_move(c, mv, unlimited()).energy.net_J;
  MinEnergyOptions o = unlimited();
  o.force_numerical = true;
  std::vector<double> err;
  for (int n : {4, 8, 16, 32}) {
    o.intervals = n;
    const MinEnergyResult r = optimize_move(c, mv, o);
    ASSERT_TRUE(r.ok);
    err.push_back(r.energy.net_J - exact);
    std::printf("N = %d  error %.3e J of %.6f J\n", n, err.back(), exact);
    EXPECT_GT(err.back(), 0.0);  // a Ritz method: the discrete optimum is never below
  }
  // measured 5.40, 5.61, 5.77: the order tends to 6 (H1 error h^3, squared in the energy)
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double order = std::log2(err[k - 1] / err[k]);
    EXPECT_GT(order, 5.3) << "N = " << (4 << k);
    if (k + 1 == err.size()) {
      EXPECT_GT(order, 5.7);
    }
  }
}


TEST(Optimum, NeverCostsMoreThanATrapezoid) {
  // on a grid of acceleration fractions, for each objective (the same flat model prices both)
  const DriveModel c = p3dx_drive();
  for (const Move& mv : {straight(2.0, 4.0), rotation(3.0, 5.0), arc(1.5, 0.8, 3.0)}) {
    for (double eta : {1.0, 0.0, 0.6}) {
      MinEnergyOptions o = unlimited();
      o.eta = eta;
      const MinEnergyResult r = optimize_move(c, mv, o);
      ASSERT_TRUE(r.ok) << r.message;
      for (int k = 1; k <= 50; ++k) {
        const double f = 0.01 * k;
        const MoveEnergy e = trapezoid_energy(r.path, mv.duration, f);
        // 1e-9: the quadrature of max(P, 0) on both sides
        EXPECT_LE(r.objective_J, objective_value(e, eta) * (1 + 1e-9)) << "f = " << f;
      }
    }
  }
}

TEST(Optimum, DrawnObjectiveCoastsInsteadOfBraking) {
  // with the braking energy lost, regenerating earns nothing: the optimum accelerates harder,
  // then coasts (i = 0, the back-EMF equals the voltage) where the net optimum brakes with a
  // negative current, and stops with a short brake at the end
  const DriveModel c = p3dx_drive();
  const Move mv = straight(2.0, 4.0);
  const MinEnergyResult net = optimize_move(c, mv, unlimited());
  MinEnergyOptions o = unlimited();
  o.eta = 0.0;
  const MinEnergyResult drawn = optimize_move(c, mv, o);
  ASSERT_TRUE(drawn.ok) << drawn.message;
  EXPECT_EQ(drawn.method, "collocation");
  EXPECT_LT(drawn.energy.drawn_J, net.energy.drawn_J);
  EXPECT_LT(drawn.energy.returned_J, 0.2 * net.energy.returned_J);
  EXPECT_GE(drawn.energy.net_J, net.energy.net_J);  // the net optimum stays the net optimum
  for (double t = 0.6 * mv.duration; t <= 0.9 * mv.duration; t += 0.01) {
    const PathInstant d = path_instant(drawn.path, drawn.rate(t), drawn.accel(t));
    const PathInstant n = path_instant(net.path, net.rate(t), net.accel(t));
    EXPECT_LT(drawn.accel(t), 0.0) << t;                 // decelerating ...
    EXPECT_LT(std::abs(d.i[0]), 1e-3) << t;             // ... with no current: coasting
    EXPECT_GT(d.V[0], 0.0) << t;                         // the voltage follows the back-EMF
    if (t > 0.75 * mv.duration) {
      EXPECT_LT(n.i[0], -0.05) << t;  // the net optimum brakes
    }
  }
}

TEST(Optimum, AnActiveVoltageCapChangesTheProfileAndHolds) {
  const DriveModel c = p3dx_drive();
  const Move mv = straight(2.0, 4.0);
  const MinEnergyResult free = optimize_move(c, mv, unlimited());
  const double cap = 0.9 * free.energy.peak_voltage_V;
  MinEnergyOptions o = unlimited();
  o.voltage_limit = cap;
  const MinEnergyResult r = optimize_move(c, mv, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, "collocation");
  // the cap holds at the nodes and Gauss points; between them the cubic may pass it by O(h^4)
  EXPECT_LE(r.energy.peak_voltage_V, cap * (1 + 1e-4));
  EXPECT_GT(r.energy.net_J, free.energy.net_J * (1 + 1e-6));
  double diff = 0.0;
  for (std::size_t k = 0; k < r.t.size(); ++k)
    diff = std::max(diff, std::abs(r.v[k] - free.rate(r.t[k])));
  EXPECT_GT(diff, 1e-3 * free.closed_form->A);
}

TEST(Optimum, FrictionAndAnActiveCurrentLimit) {
  // Coulomb and rolling friction (constant torques in slip) and a current limit that binds:
  // the optimum keeps the limit (to the mesh, docs/models.md), costs more than without it, and
  // never more than a trapezoid that keeps it
  RobotParams p = testing::p3dx();
  p.motor.coulomb_friction = 0.05;
  p.rolling_resistance = 0.01;
  const DriveModel c = make_drive_model(p);
  const Move mv = straight(2.0, 4.0);
  MinEnergyOptions o = unlimited();
  o.voltage_limit = 12.0;
  const MinEnergyResult free = optimize_move(c, mv, o);
  ASSERT_TRUE(free.ok) << free.message;
  EXPECT_EQ(free.method, "collocation");  // friction: no closed form
  o.current_limit = 0.9 * free.energy.peak_current_A;
  const MinEnergyResult r = optimize_move(c, mv, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LE(r.energy.peak_current_A, o.current_limit * (1 + 1e-3));  // 4e-4 measured
  EXPECT_GT(r.energy.net_J, free.energy.net_J);
  for (int k = 1; k <= 50; ++k) {
    const MoveEnergy e = trapezoid_energy(r.path, mv.duration, 0.01 * k);
    if (e.peak_current_A <= o.current_limit) {
      EXPECT_LE(r.energy.net_J, e.net_J) << k;
    }
  }
}

TEST(Optimum, FreeDurationIsWhereTheTotalEnergyIsStationary) {
  // E_total(T) = E*(T) + P_e T; d/dT = 0 at the optimum, checked by central differences
  for (bool numerical : {false, true}) {
    const DriveModel c = p3dx_drive();
    MinEnergyOptions o = unlimited();
    o.free_duration = true;
    o.electronics_W = 5.0;
    o.force_numerical = numerical;
    const Move mv = straight(2.0, 4.0);
    const MinEnergyResult r = optimize_move(c, mv, o);
    ASSERT_TRUE(r.ok) << r.message;
    const double T = r.duration_s, dT = 1e-2 * T;
    auto total = [&](double Tq) {
      MinEnergyOptions f = o;
      f.free_duration = false;
      return optimize_move(c, straight(2.0, Tq), f).objective_J + o.electronics_W * Tq;
    };
    const double Em = total(T - dT), E0 = total(T), Ep = total(T + dT);
    EXPECT_NEAR(E0, r.objective_J, 1e-9 * E0);
    const double slope = (Ep - Em) / (2 * dT);
    // P_e is the scale of each term of the slope; the central difference is O(dT^2)
    EXPECT_LT(std::abs(slope), 1e-3 * o.electronics_W) << "T = " << T;
    EXPECT_LT(E0, Em);
    EXPECT_LT(E0, Ep);
  }
}

TEST(Optimum, AnInfeasibleDurationIsReportedWithTheShortestOne) {
  const DriveModel c = p3dx_drive();
  MinEnergyOptions o = unlimited();
  o.voltage_limit = 12.0;
  const MinEnergyResult ref = optimize_move(c, straight(2.0, 4.0), o);
  const double Tmin = ref.shortest_duration_s;
  ASSERT_GT(Tmin, 0.5);
  const MinEnergyResult bad = optimize_move(c, straight(2.0, 0.95 * Tmin), o);
  EXPECT_TRUE(bad.infeasible);
  EXPECT_FALSE(bad.ok);
  EXPECT_NEAR(bad.shortest_duration_s, Tmin, 1e-12 * Tmin);
  // just above the bound the move is feasible, and it uses nearly the whole voltage
  const MinEnergyResult ok = optimize_move(c, straight(2.0, 1.03 * Tmin), o);
  ASSERT_TRUE(ok.ok) << ok.message;
  EXPECT_LE(ok.energy.peak_voltage_V, 12.0 * (1 + 1e-4));  // between constraint points: O(h^4)
  EXPECT_GT(ok.energy.peak_voltage_V, 11.5);
}

TEST(ShortestDuration, BangBangOnTheLinearMotorMatchesItsClosedForm) {
  // voltage limit only, no friction: full +V, then full -V. One mode, tau = J R / (K^2 + R B):
  // v(t) = v_inf (1 - e^{-t/tau}) up, and the mirror image down; found here by bisection on the
  // switching time of the exact exponentials, independently of the phase-plane integration
  const DriveModel c = p3dx_drive();
  const PathModel m = make_path_model(c, straight(2.0, 4.0));
  MinEnergyOptions o = unlimited();
  o.voltage_limit = 12.0;
  const double Jm = m.alpha[0] * c.Kt * c.r;  // the mode inertia (g = 1 / r)
  const double a = c.Bm + c.Kt * c.Ke / c.R;  // torque per rad/s
  const double tau = Jm / a, w_inf = c.Kt * 12.0 / c.R / a;
  // up for t1: w1 = w_inf (1 - e^{-t1/tau}); down from w1 toward -w_inf: w(t) = -w_inf +
  // (w1 + w_inf) e^{-t/tau}, at rest after t2 = tau ln((w1 + w_inf) / w_inf)
  auto distance = [&](double t1) {
    const double w1 = w_inf * (1 - std::exp(-t1 / tau));
    const double up = w_inf * (t1 - tau * (1 - std::exp(-t1 / tau)));
    const double t2 = tau * std::log((w1 + w_inf) / w_inf);
    const double down = -w_inf * t2 + (w1 + w_inf) * tau * (1 - std::exp(-t2 / tau));
    return std::make_pair(c.r * (up + down), t1 + t2);
  };
  double lo = 0.0, hi = 100.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance(mid).first < 2.0 ? lo : hi) = mid;
  }
  const double exact = distance(lo).second;
  EXPECT_NEAR(shortest_duration(m, o), exact, 1e-6 * exact);  // RK4 and the table's interpolation
}

}  // namespace
}  // namespace ddmr
