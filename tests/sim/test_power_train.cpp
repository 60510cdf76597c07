// The power train in the ODE path (docs/models.md, "The power train"): Coulomb, static and
// Stribeck friction as stick-slip modes, gear efficiency by the direction of power flow, rolling
// resistance, slope and potential energy, driver resistance and current limit, electronics, the
// brake resistor. Each reference is a closed form of the model's equations written here from the
// robot's parameters (not from DriveModel), an energy balance, or an independent quadrature of
// the output rows.
#include "ddmr/sim/simulate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/model/drive_model.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  // standard gravity, as docs/models.md

/// A scenario with both inputs, the dynamics and method given, tight tolerances: rtol 1e-12,
/// atol 1e-13 (the reference settings of docs/integrators.md).
Scenario tight(const Signal& right, const Signal& left, double duration, DynamicsModel dyn,
               IntegratorMethod method = IntegratorMethod::dopri5) {
  Scenario s = make_scenario(right, left, duration);
  s.robot.dynamics = dyn;
  s.simulation.method = method;
  s.simulation.rtol = 1e-12;
  s.simulation.atol = 1e-13;
  return s;
}

/// The model's constants written from the parameters (docs/models.md, symbols and "The power
/// train"), independently of make_drive_model: referred by n, the inertias of each motion.
struct Ref {
  double n, Kt, Ke, R, Rm, Rd, B, tau_c, tau_s, eta_f, eta_b;
  double m, r, b, Iw, Jd, I;
  double ms;             // side mass (per wheel)
  double J_straight;     // one wheel of a straight planar run: J_d + m r^2 / 2
  double J_side;         // per wheel: J_d + m_s r^2
  double J_pivot;        // one wheel, the other held: J_d + M11
  double tau_rr;         // rolling-resistance torque per wheel, N*m
  double grade;          // gravity torque per wheel along the slope when heading up it, N*m
  double J(DynamicsModel d) const { return d == DynamicsModel::per_wheel ? J_side : J_straight; }
  /// a = B' + K_t' K_e' / R: the drive's speed-proportional resistance
  double a() const { return B + Kt * Ke / R; }
};

Ref ref_of(const RobotParams& p) {
  Ref f{};
  f.n = p.gear_ratio;
  f.Kt = f.n * p.motor.torque_constant;
  f.Ke = f.n * p.motor.back_emf_constant;
  f.Rm = p.motor.resistance;
  f.Rd = p.driver.resistance;
  f.R = f.Rm + f.Rd;
  f.B = f.n * f.n * p.motor.viscous_friction;
  f.tau_c = f.n * p.motor.coulomb_friction;
  f.tau_s = f.n * p.motor.static_friction.value_or(p.motor.coulomb_friction);
  f.eta_f = p.gear_efficiency;
  f.eta_b = p.gear_backdrive_efficiency.value_or(p.gear_efficiency);
  f.m = p.chassis_mass + 2.0 * p.wheel_mass + p.payload_mass;
  f.r = p.wheel_radius;
  f.b = 0.5 * p.wheel_separation;
  f.Iw = p.wheel_inertia.value_or(p.wheel_mass * f.r * f.r / 2.0);
  f.Jd = f.Iw + f.n * f.n * p.motor.rotor_inertia;
  const double Ic = p.chassis_inertia.value_or(p.chassis_mass * (0.44 * 0.44 + 0.38 * 0.38) / 12.0);
  const double Im = p.wheel_inertia_diameter.value_or(p.wheel_mass * f.r * f.r / 4.0);
  const double d = p.chassis_com_offset, dp = p.payload_offset;
  f.I = Ic + p.chassis_mass * d * d + p.payload_mass * dp * dp + 2.0 * p.wheel_mass * f.b * f.b +
        2.0 * Im;
  f.ms = p.side_mass.value_or(f.m / 2.0);
  f.J_straight = f.Jd + f.m * f.r * f.r / 2.0;
  f.J_side = f.Jd + f.ms * f.r * f.r;
  f.J_pivot = f.Jd + f.r * f.r * (f.m * f.b * f.b + f.I) / (4.0 * f.b * f.b);
  const bool pw = p.dynamics == DynamicsModel::per_wheel;
  const double th = p.terrain.slope;
  // N_j = f m g cos(theta) / 2 (planar), f m_s g cos(theta) (per wheel); tau_rr = r C_rr N_j
  const double Nj = p.load_share * (pw ? f.ms : f.m / 2.0) * kG * std::cos(th);
  f.tau_rr = f.r * p.rolling_resistance * Nj;
  // |Q_g| heading straight up: m r/2 g sin(theta) (planar), m_s r g sin(theta) (per wheel)
  f.grade = (pw ? f.ms * f.r : f.m * f.r / 2.0) * kG * std::sin(th);
  return f;
}

/// The trapezoid rule over the rows of f(row).
double trapezoid(const std::vector<Sample>& rows, const std::function<double(const Sample&)>& f) {
  double sum = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    sum += 0.5 * (f(rows[k - 1]) + f(rows[k])) * (rows[k].time_s - rows[k - 1].time_s);
  }
  return sum;
}

const DynamicsModel kBoth[] = {DynamicsModel::planar, DynamicsModel::per_wheel};
const char* name(DynamicsModel d) { return d == DynamicsModel::planar ? "planar" : "per_wheel"; }

// ---------------------------------------------------------------------------------------------
// 1. Steady state with Coulomb friction (L = 0, both wheels at V):
//    0 = K_t' (V - K_e' w)/R - B' w - tau_c'  =>  w_ss = (K_t' V/R - tau_c') / (B' + K_t' K_e'/R)
// with R = R_m + R_d, and n = 2 with the motor-side constants scaled so the referral is exercised.
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, SteadyStateWithCoulombFriction) {
  const double V = 6.0;
  for (DynamicsModel dyn : kBoth) {
    for (double n : {1.0, 2.0}) {
      Scenario sc = tight(ConstantSignal{V}, ConstantSignal{V}, 10.0, dyn);
      RobotParams& p = sc.robot;
      p.gear_ratio = n;
      p.motor.torque_constant /= n;
      p.motor.back_emf_constant /= n;
      p.motor.rotor_inertia /= n * n;
      p.motor.viscous_friction /= n * n;
      p.motor.coulomb_friction = 0.5 / n;  // referred: 0.5 N*m
      p.driver.resistance = 0.1;
      const SimulationResult r = simulate(sc);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const Ref f = ref_of(p);
      const double wss = (f.Kt * V / f.R - f.tau_c) / f.a();
      const double iss = (V - f.Ke * wss) / f.R;
      // the slowest time constant J/a is 0.12 s: after 10 s the transient is e^-80; rtol 1e-12
      // leaves the fixed point to ~1e-12 relative, so 1e-9 is the closed form's own accuracy
      EXPECT_NEAR(r.final.wheel_speed_right_radps, wss, 1e-9 * wss) << name(dyn) << " n=" << n;
      EXPECT_NEAR(r.final.wheel_speed_left_radps, wss, 1e-9 * wss) << name(dyn) << " n=" << n;
      EXPECT_NEAR(r.final.current_right_A, iss, 1e-9 * iss) << name(dyn) << " n=" << n;
      std::printf("[1] %s n=%g: w_ss rel err %.3g\n", name(dyn), n,
                  std::abs(r.final.wheel_speed_right_radps - wss) / wss);
    }
  }
}

// The same with a Stribeck curve, tau_c'(w) = n [tau_c + (tau_s - tau_c) exp(-(n w / w_s)^2)]
// (w_s on the motor shaft): the steady state solves K_t' V/R - a w - tau_c'(w) = 0, by Newton here.
TEST(PowerTrain, SteadyStateWithStribeckFriction) {
  const double V = 3.0;
  for (DynamicsModel dyn : kBoth) {
    for (double n : {1.0, 2.0}) {
      Scenario sc = tight(ConstantSignal{V}, ConstantSignal{V}, 10.0, dyn);
      RobotParams& p = sc.robot;
      p.gear_ratio = n;
      p.motor.torque_constant /= n;
      p.motor.back_emf_constant /= n;
      p.motor.rotor_inertia /= n * n;
      p.motor.viscous_friction /= n * n;
      p.motor.coulomb_friction = 0.5 / n;
      p.motor.static_friction = 1.2 / n;
      p.motor.stribeck_speed = 3.0 * n;  // 3 rad/s at the wheel
      const SimulationResult r = simulate(sc);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const Ref f = ref_of(p);
      const double ws = p.motor.stribeck_speed;
      auto F = [&](double w) {
        const double u = f.n * w / ws;
        return f.tau_c + (f.tau_s - f.tau_c) * std::exp(-u * u);
      };
      auto dF = [&](double w) {
        const double u = f.n * w / ws;
        return (f.tau_s - f.tau_c) * std::exp(-u * u) * (-2.0 * u * f.n / ws);
      };
      double w = (f.Kt * V / f.R - f.tau_c) / f.a();  // the Coulomb steady state, then Newton
      for (int it = 0; it < 50; ++it) w -= (f.Kt * V / f.R - f.a() * w - F(w)) / (-f.a() - dF(w));
      ASSERT_LT(std::abs(f.Kt * V / f.R - f.a() * w - F(w)), 1e-14);
      ASSERT_GT(F(w) - f.tau_c, 1e-3);  // the curve still acts at w_ss
      // 10 s is over 60 time constants; rtol 1e-12 (see SteadyStateWithCoulombFriction)
      EXPECT_NEAR(r.final.wheel_speed_right_radps, w, 1e-9 * w) << name(dyn) << " n=" << n;
      std::printf("[1s] %s n=%g: w_ss %.12f rel err %.3g\n", name(dyn), n, w,
                  std::abs(r.final.wheel_speed_right_radps - w) / w);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Breakaway: at rest T_m = K_t' V/R - tau_s'; the wheel stays stuck while
//    eta_f T_m <= tau_rr, i.e. V <= V_b = R (tau_s' + tau_rr / eta_f) / K_t'.
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, BreakawayVoltage) {
  struct Case {
    const char* what;
    double tau_c;
    std::optional<double> tau_s;
    double C_rr, eta;
    double payload = 0.0;
  };
  const Case cases[] = {
      {"Coulomb only", 0.4, std::nullopt, 0.0, 1.0},
      {"static > Coulomb", 0.3, 0.5, 0.0, 1.0},
      {"static > Coulomb, rolling, gear, driver", 0.3, 0.5, 0.02, 0.9},
      // a heavy payload on the axle makes m b^2 > I (M12 > 0): one wheel slipping alone would
      // pull the other backward, so (stuck, slip) passes the stuck wheel's test too; the mirrored
      // inputs must still give the mirrored motion
      {"static > Coulomb, payload 30 kg on the axle", 0.3, 0.5, 0.0, 1.0, 30.0},
  };
  for (DynamicsModel dyn : kBoth) {
    for (const Case& k : cases) {
      for (double factor : {0.999, 1.001}) {
        Scenario sc = tight(ConstantSignal{0.0}, ConstantSignal{0.0}, 8.0, dyn);
        RobotParams& p = sc.robot;
        p.motor.coulomb_friction = k.tau_c;
        p.motor.static_friction = k.tau_s;
        p.rolling_resistance = k.C_rr;
        p.gear_efficiency = k.eta;
        p.payload_mass = k.payload;
        if (k.C_rr > 0.0) p.driver.resistance = 0.1;
        sc.initial = {1.25, -0.5, 0.3};
        const Ref f = ref_of(p);
        const double Vb = f.R * (f.tau_s + f.tau_rr / f.eta_f) / f.Kt;
        const double V = factor * Vb;
        sc.input_right = ConstantSignal{V};
        sc.input_left = ConstantSignal{V};
        CollectSink sink;
        const SimulationResult r = simulate(sc, &sink);
        ASSERT_TRUE(r.ok()) << r.failure_cause;
        ASSERT_EQ(sink.rows.size(), 8001u);
        const std::string at = std::string(name(dyn)) + ", " + k.what + ", " +
                               std::to_string(factor) + " V_b";
        if (factor < 1.0) {
          // exactly still: a stuck wheel has w = 0 and w' = 0 as a mode, not as a small number
          for (const Sample& s : sink.rows) {
            ASSERT_EQ(s.wheel_speed_right_radps, 0.0) << at << " t=" << s.time_s;
            ASSERT_EQ(s.wheel_speed_left_radps, 0.0) << at << " t=" << s.time_s;
            ASSERT_EQ(s.x_m, 1.25) << at;
            ASSERT_EQ(s.y_m, -0.5) << at;
            ASSERT_EQ(s.heading_rad, 0.3) << at;
            // held at rest the motor is a resistor: i = V/R (rounding only)
            ASSERT_NEAR(s.current_right_A, V / f.R, 1e-14 * V / f.R) << at;
          }
          EXPECT_EQ(r.energy.kinetic_final_J, 0.0) << at;
        } else {
          // it breaks away and settles where the sliding friction (tau_c' <= tau_s') balances
          const double wss = (f.Kt * V / f.R - f.tau_c - f.tau_rr / f.eta_f) / f.a();
          EXPECT_GT(r.final.wheel_speed_right_radps, 0.0) << at;
          EXPECT_GT(r.final.x_m - 1.25, 0.0) << at;
          // 8 s is 36 time constants of the heaviest case (J/a = 0.22 s with the payload; e^-36
          // ~ 2e-16); w_ss down to 3e-4 rad/s (Coulomb only), where atol 1e-13 is 3e-10 of it
          EXPECT_NEAR(r.final.wheel_speed_right_radps, wss, 1e-8 * wss) << at;
          // both wheels mirrored: the robot keeps its heading
          EXPECT_EQ(r.final.wheel_speed_right_radps, r.final.wheel_speed_left_radps) << at;
          EXPECT_NEAR(r.final.heading_rad, 0.3, 1e-12) << at;
        }
      }
    }
  }
}

// The same hold on rosenbrock4 (the method `auto` takes for a stiff motor), L = 0 and the paper's
// 0.66 mH: a stuck wheel's w' is exactly 0 in its mode, so its speed must stay exactly 0 and the
// robot exactly where it was, in the state and in every output row, whatever the stepper.
TEST(PowerTrain, BreakawayHoldsExactlyOnRosenbrock4) {
  for (DynamicsModel dyn : kBoth) {
    for (double L : {0.0, 0.66e-3}) {
      Scenario sc = tight(ConstantSignal{0.0}, ConstantSignal{0.0}, 4.0, dyn,
                          IntegratorMethod::rosenbrock4);
      RobotParams& p = sc.robot;
      p.motor.inductance = L;
      p.motor.coulomb_friction = 0.3;
      p.motor.static_friction = 0.5;
      sc.initial = {1.25, -0.5, 0.3};
      const Ref f = ref_of(p);
      const double V = 0.999 * f.R * f.tau_s / f.Kt;
      sc.input_right = ConstantSignal{V};
      sc.input_left = ConstantSignal{V};
      CollectSink sink;
      const SimulationResult r = simulate(sc, &sink);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const std::string at = std::string(name(dyn)) + " L=" + std::to_string(L);
      double max_w = 0.0, max_dx = 0.0;
      for (const Sample& s : sink.rows) {
        max_w = std::max({max_w, std::abs(s.wheel_speed_right_radps),
                          std::abs(s.wheel_speed_left_radps)});
        max_dx = std::max({max_dx, std::abs(s.x_m - 1.25), std::abs(s.y_m + 0.5),
                           std::abs(s.heading_rad - 0.3)});
      }
      EXPECT_EQ(max_w, 0.0) << at << " (rows' wheel speeds)";
      // the state keeps the pose exactly; a row between steps is Odeint's Rosenbrock dense
      // output, x_old (1 - s) + s (x_new + ...), which rounds a constant by up to an ulp of it
      // (2.2e-16 at 1.25 m): 2 ulp of the largest coordinate
      EXPECT_LE(max_dx, 2.0 * 2.220446049250313e-16 * 1.25) << at << " (rows' pose)";
      EXPECT_EQ(r.final.wheel_speed_right_radps, 0.0) << at << " (final state)";
      EXPECT_EQ(r.final.wheel_speed_left_radps, 0.0) << at << " (final state)";
      EXPECT_EQ(r.final.x_m, 1.25) << at << " (final state)";
      EXPECT_EQ(r.final.y_m, -0.5) << at << " (final state)";
      EXPECT_EQ(r.final.heading_rad, 0.3) << at << " (final state)";
      EXPECT_EQ(r.energy.coulomb_loss_J, 0.0) << at;
      // the current settles at V/R (L/R = 0.94 ms): the hold's test sees the full current
      EXPECT_NEAR(r.final.current_right_A, V / f.R, 1e-9 * V / f.R) << at;
      std::printf("[2r] %s: max |w| %.3g rad/s, max |pose - initial| %.3g, final w %.3g\n",
                  at.c_str(), max_w, max_dx, r.final.wheel_speed_right_radps);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 3. Stopping time: V steps from V0 to 0 at t0; then with L = 0, eta = 1, one axle:
//    J w' = -a w - c,  a = B' + K_t' K_e'/R,  c = tau_c' + tau_rr
//    w(t) = (w0 + c/a) e^{-a (t - t0)/J} - c/a,  t_stop = (J/a) ln(1 + a w0 / c)
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, StoppingTimeAfterVoltageRemoved) {
  const double V0 = 12.0, t0 = 4.0;
  for (DynamicsModel dyn : kBoth) {
    auto make = [&](double duration) {
      const StepSignal step{-V0, V0, t0};
      Scenario sc = tight(step, step, duration, dyn);
      sc.simulation.output_interval = 1e-4;
      sc.robot.motor.coulomb_friction = 0.5;
      sc.robot.motor.static_friction = 0.6;
      sc.robot.rolling_resistance = 0.02;
      return sc;
    };
    Scenario sc = make(t0 + 1.0);
    const Ref f = ref_of(sc.robot);
    const double J = f.J(dyn), a = f.a(), c = f.tau_c + f.tau_rr;
    // the speed at t0: the steady state (4 s is 34 time constants, e^-34 ~ 2e-15)
    const double w0 = (f.Kt * V0 / f.R - f.tau_c - f.tau_rr) / a;
    const double t_stop = J / a * std::log(1.0 + a * w0 / c);
    CollectSink sink;
    const SimulationResult r = simulate(sc, &sink);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const double t_end = t0 + t_stop;
    double max_err = 0.0;
    std::size_t zeros = 0, moving_after_t0 = 0;
    for (const Sample& s : sink.rows) {
      for (double w : {s.wheel_speed_right_radps, s.wheel_speed_left_radps}) {
        if (s.time_s > t_end + 1e-6) {
          ASSERT_EQ(w, 0.0) << name(dyn) << " t=" << s.time_s;
        } else if (s.time_s > 0.0 && s.time_s < t_end - 1e-6) {
          ASSERT_GT(w, 0.0) << name(dyn) << " t=" << s.time_s;
        }
      }
      if (s.time_s >= t0 && s.time_s < t_end - 1e-6) {
        const double w = (w0 + c / a) * std::exp(-a * (s.time_s - t0) / J) - c / a;
        max_err = std::max(max_err, std::abs(s.wheel_speed_right_radps - w));
        ++moving_after_t0;
      }
      if (s.time_s > t_end + 1e-6) ++zeros;
    }
    // rtol 1e-12 over a few hundred steps: the global error stays far below 1e-9 of w0
    EXPECT_LT(max_err, 1e-9 * w0) << name(dyn);
    EXPECT_GT(zeros, 5000u);
    EXPECT_GT(moving_after_t0, 1000u);
    // no chattering: the stop of each wheel and nothing after it
    EXPECT_LE(r.solver.stats.events, 4u) << name(dyn);
    EXPECT_EQ(r.final.wheel_speed_right_radps, 0.0);
    // the stop itself, to 1e-6 s: runs ending just before and just after it
    const SimulationResult before = simulate(make(t_end - 1e-6));
    const SimulationResult after = simulate(make(t_end + 1e-6));
    ASSERT_TRUE(before.ok() && after.ok());
    EXPECT_GT(before.final.wheel_speed_right_radps, 0.0) << name(dyn);
    EXPECT_EQ(after.final.wheel_speed_right_radps, 0.0) << name(dyn);
    EXPECT_EQ(after.final.wheel_speed_left_radps, 0.0) << name(dyn);
    std::printf("[3] %s: t_stop %.12f s, max |w - closed form| %.3g rad/s, events %llu\n",
                name(dyn), t_stop, max_err,
                static_cast<unsigned long long>(r.solver.stats.events));
  }
}

// A reversal: V steps from +V0 to -V0 at t0. The wheel slows (J w' = -a w - c1, c1 = K_t' V0/R +
// tau_c' + tau_rr) to rest at t_z = t0 + (J/a) ln(1 + a w0/c1), where the hold fails at once
// (K_t' V0/R > tau_s'): it breaks away backward and J w' = -a w - c2, c2 = K_t' V0/R - tau_c' -
// tau_rr, w = (c2/a)(e^{-a (t - t_z)/J} - 1).
TEST(PowerTrain, ReversalThroughRestWithoutDwell) {
  const double V0 = 12.0, t0 = 4.0;
  for (DynamicsModel dyn : kBoth) {
    const StepSignal step{-2.0 * V0, V0, t0};
    Scenario sc = tight(step, step, t0 + 3.0, dyn);
    sc.simulation.output_interval = 1e-4;
    sc.robot.motor.coulomb_friction = 0.5;
    sc.robot.motor.static_friction = 0.6;
    sc.robot.rolling_resistance = 0.02;
    CollectSink sink;
    const SimulationResult r = simulate(sc, &sink);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const Ref f = ref_of(sc.robot);
    const double J = f.J(dyn), a = f.a();
    const double w0 = (f.Kt * V0 / f.R - f.tau_c - f.tau_rr) / a;
    const double c1 = f.Kt * V0 / f.R + f.tau_c + f.tau_rr, c2 = f.Kt * V0 / f.R - f.tau_c - f.tau_rr;
    const double tz = t0 + J / a * std::log(1.0 + a * w0 / c1);
    double err = 0.0;
    for (const Sample& s : sink.rows) {
      if (s.time_s < t0) continue;
      const double t = s.time_s;
      const double w = t < tz ? (w0 + c1 / a) * std::exp(-a * (t - t0) / J) - c1 / a
                              : (c2 / a) * (std::exp(-a * (t - tz) / J) - 1.0);
      err = std::max(err, std::abs(s.wheel_speed_right_radps - w));
      if (t > tz + 1e-6) {
        ASSERT_LT(s.wheel_speed_right_radps, 0.0) << name(dyn) << " t=" << t;
      }
      if (t < tz - 1e-6) {
        ASSERT_GT(s.wheel_speed_right_radps, 0.0) << name(dyn) << " t=" << t;
      }
    }
    // rtol 1e-12; the reversal is an event located to 1e-13 s (w' ~ 130 rad/s^2 there: 1e-11)
    EXPECT_LT(err, 1e-9 * w0) << name(dyn);
    // the stop and the breakaway at the same instant, nothing else
    EXPECT_LE(r.solver.stats.events, 4u) << name(dyn);
    EXPECT_NEAR(r.final.wheel_speed_right_radps, -c2 / a, 1e-9 * w0) << name(dyn);
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << name(dyn);
    std::printf("[3r] %s: t_z %.12f s, max |w - closed form| %.3g, events %llu\n", name(dyn), tz,
                err, static_cast<unsigned long long>(r.solver.stats.events));
  }
}

// Parked on a slope, motors off, heading up it: gravity pulls each wheel back with G = m r/2 g
// sin(theta) (planar), and the hold can give tau_s'/eta_b + tau_rr (backward slip drives the motor
// through the gear). Just below the slope theta* where they balance the robot stays exactly still;
// just above it rolls back, and settles where (tau_c' - a w)/eta_b + tau_rr = G (w < 0).
TEST(PowerTrain, ParkedOnSlopeHoldsUpToBreakaway) {
  for (DynamicsModel dyn : kBoth) {
    auto base = [&](double theta) {
      Scenario sc = tight(ConstantSignal{0.0}, ConstantSignal{0.0}, 5.0, dyn);
      RobotParams& p = sc.robot;
      p.motor.coulomb_friction = 0.2;
      p.motor.static_friction = 0.3;
      p.gear_efficiency = 0.9;
      p.gear_backdrive_efficiency = 0.7;
      p.rolling_resistance = 0.02;
      p.terrain.slope = theta;
      p.terrain.slope_heading = 0.0;
      sc.initial = {0.5, 0.25, 0.0};
      return sc;
    };
    // theta*: G(theta) = tau_s'/eta_b + tau_rr(theta), by bisection on [0, 1] rad
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      const Ref f = ref_of(base(mid).robot);
      (f.grade > f.tau_s / f.eta_b + f.tau_rr ? hi : lo) = mid;
    }
    const double theta_star = 0.5 * (lo + hi);
    for (double factor : {0.999, 1.001}) {
      const Scenario sc = base(factor * theta_star);
      CollectSink sink;
      const SimulationResult r = simulate(sc, &sink);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const std::string at = std::string(name(dyn)) + " " + std::to_string(factor) + " theta*";
      if (factor < 1.0) {
        for (const Sample& s : sink.rows) {
          ASSERT_EQ(s.wheel_speed_right_radps, 0.0) << at << " t=" << s.time_s;
          ASSERT_EQ(s.wheel_speed_left_radps, 0.0) << at << " t=" << s.time_s;
          ASSERT_EQ(s.x_m, 0.5) << at;
          ASSERT_EQ(s.y_m, 0.25) << at;
        }
        EXPECT_EQ(r.energy.potential_final_J, r.energy.potential_initial_J) << at;
        EXPECT_EQ(r.energy.net_J, 0.0) << at;
      } else {
        const Ref f = ref_of(sc.robot);
        const double w = (f.tau_c - f.eta_b * (f.grade - f.tau_rr)) / f.a();
        ASSERT_LT(w, 0.0);
        // 5 s is 40 time constants; rtol 1e-12
        EXPECT_NEAR(r.final.wheel_speed_right_radps, w, 1e-9 * std::abs(w)) << at;
        EXPECT_LT(r.final.x_m, 0.5) << at;
        EXPECT_LE(std::abs(r.energy.balance_residual_J),
                  1e-9 * (r.energy.potential_initial_J - r.energy.potential_final_J))
            << at;
      }
      std::printf("[3p] %s: theta* %.12f rad, final w %.6g\n", at.c_str(), theta_star,
                  r.final.wheel_speed_right_radps);
    }
  }
}

// docs/models.md, "Slope": E_pot = g sin(theta) [m ((x - x0) cos psi + (y - y0) sin psi) +
// m d_m (cos(phi - psi) - cos(phi0 - psi))], "energy.potential_final_J, 0 at the start". A robot
// held at rest on the slope (off the origin, heading across it, chassis ahead of the axle) gains
// nothing: the terminal summary's "potential gained" is energy.potential_final_J.
TEST(PowerTrain, PotentialEnergyIsZeroAtTheStart) {
  for (DynamicsModel dyn : kBoth) {
    Scenario sc = tight(ConstantSignal{0.5}, ConstantSignal{0.5}, 1.0, dyn);
    sc.robot.terrain.slope = 0.1;
    sc.robot.terrain.slope_heading = 0.4;
    sc.robot.chassis_com_offset = 0.05;
    sc.robot.motor.static_friction = 2.0;
    sc.initial = {0.7, -0.3, 1.1};
    const SimulationResult r = simulate(sc);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    ASSERT_EQ(r.final.x_m, 0.7);  // held
    EXPECT_EQ(r.energy.potential_initial_J, 0.0) << name(dyn);
    EXPECT_EQ(r.energy.potential_final_J, 0.0) << name(dyn);
  }
}

// ---------------------------------------------------------------------------------------------
// 4. The gear in both directions, at steady states:
//  driving (flat, V > 0): T_g = tau_rr, T_m = tau_rr/eta_f; the wheel receives T_g w = eta_f T_m w
//  braking (downhill, V = 0): the wheel gives (Q - tau_rr) w, T_g = tau_rr - Q, T_m = eta_b T_g;
//    the motor receives -T_m w = eta_b (Q - tau_rr) w;  a w = eta_b (Q - tau_rr) - tau_c'
// The rates are differences of two runs' ledgers (6 s and 8 s, both long past the transient).
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, GearEfficiencyByDirectionOfPowerFlow) {
  for (DynamicsModel dyn : kBoth) {
    for (bool driving : {true, false}) {
      auto run = [&](double T) {
        const double V = driving ? 6.0 : 0.0;
        Scenario sc = tight(ConstantSignal{V}, ConstantSignal{V}, T, dyn);
        sc.robot.motor.coulomb_friction = 0.05;
        sc.robot.rolling_resistance = 0.01;
        sc.robot.gear_efficiency = 0.8;
        sc.robot.gear_backdrive_efficiency = 0.6;
        if (!driving) {
          sc.robot.terrain.slope = 0.3;
          sc.robot.terrain.slope_heading = kPi;  // rising along -x: heading 0 goes downhill
        }
        return std::make_pair(sc, simulate(sc));
      };
      // plain variables, not structured bindings: clang 14 cannot capture those in a lambda
      const auto run6 = run(6.0), run8 = run(8.0);
      const SimulationResult &r6 = run6.second, &r8 = run8.second;
      const Scenario& sc8 = run8.first;
      ASSERT_TRUE(r6.ok() && r8.ok()) << r6.failure_cause << r8.failure_cause;
      const Ref f = ref_of(sc8.robot);
      const double a = f.a();
      double w = 0.0, gear_rate = 0.0, ratio = 0.0;
      if (driving) {
        w = (f.Kt * 6.0 / f.R - f.tau_c - f.tau_rr / f.eta_f) / a;
        gear_rate = 2.0 * (1.0 / f.eta_f - 1.0) * f.tau_rr * w;  // (T_m - T_g) w, both wheels
        ratio = f.eta_f;
      } else {
        w = (f.eta_b * (f.grade - f.tau_rr) - f.tau_c) / a;
        gear_rate = 2.0 * (1.0 - f.eta_b) * (f.grade - f.tau_rr) * w;
        ratio = f.eta_b;
      }
      ASSERT_GT(w, 0.1);
      const std::string at = std::string(name(dyn)) + (driving ? " driving" : " braking");
      // 6 s is 50 time constants; rtol 1e-12: the closed forms hold to ~1e-11
      EXPECT_NEAR(r8.final.wheel_speed_right_radps, w, 1e-9 * w) << at;
      const double dT = 2.0;
      const double gear = (r8.energy.gear_loss_J - r6.energy.gear_loss_J) / dT;
      EXPECT_NEAR(gear, gear_rate, 1e-9 * gear_rate) << at;
      // the ratio from the ledger alone: the wheel side's power through the gear
      const double rolling = (r8.energy.rolling_loss_J - r6.energy.rolling_loss_J) / dT;
      const double dpot = (r8.energy.potential_final_J - r6.energy.potential_final_J) / dT;
      double measured = 0.0;
      if (driving) {
        // the wheel receives T_g w = rolling + potential gained (0 on the flat)
        const double wheel = rolling + dpot;
        measured = wheel / (wheel + gear);
      } else {
        // the wheel gives -(dE_pot/dt) - rolling; the motor receives that minus the gear loss
        const double wheel = -dpot - rolling;
        measured = (wheel - gear) / wheel;
      }
      EXPECT_NEAR(measured, ratio, 1e-9) << at;
      std::printf("[4] %s: w err %.3g, gear rate err %.3g, ratio %.12f (want %.2f)\n", at.c_str(),
                  std::abs(r8.final.wheel_speed_right_radps - w) / w,
                  std::abs(gear - gear_rate) / gear_rate, measured, ratio);
    }
  }
}

/// T_m = K_t' i - B' w - sign(w) tau_c' (no Stribeck) of one wheel from a row's values.
double delivered(const Ref& f, double i, double w) {
  const double F = w > 0.0 ? f.tau_c : w < 0.0 ? -f.tau_c : 0.0;
  return f.Kt * i - f.B * w - F;
}
/// The gear's loss power (T_m - T_g) w.
double gear_loss(const Ref& f, double Tm, double w) {
  const double p = Tm * w;
  return p > 0.0 ? (1.0 - f.eta_f) * p : -(1.0 / f.eta_b - 1.0) * p;
}

// The switch from driving to braking on the paper trapezoid's falling ramp: the ledger's gear
// loss against the trapezoid rule on the rows, and the balance.
TEST(PowerTrain, GearSwitchBetweenDrivingAndBraking) {
  for (DynamicsModel dyn : kBoth) {
    Scenario sc = tight(paper_trapezoid(), paper_trapezoid(), 10.0, dyn);
    sc.simulation.output_interval = 1e-4;
    sc.robot.motor.coulomb_friction = 0.1;
    sc.robot.rolling_resistance = 0.01;
    sc.robot.gear_efficiency = 0.8;
    sc.robot.gear_backdrive_efficiency = 0.6;
    CollectSink sink;
    const SimulationResult r = simulate(sc, &sink);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const Ref f = ref_of(sc.robot);
    std::size_t drive_rows = 0, brake_rows = 0;
    for (const Sample& s : sink.rows) {
      const double p = delivered(f, s.current_right_A, s.wheel_speed_right_radps) *
                       s.wheel_speed_right_radps;
      drive_rows += p > 1e-3 ? 1 : 0;
      brake_rows += p < -1e-3 ? 1 : 0;
    }
    EXPECT_GT(drive_rows, 10000u) << name(dyn);
    EXPECT_GT(brake_rows, 1000u) << name(dyn);
    const double gear_rows = trapezoid(sink.rows, [&](const Sample& s) {
      return gear_loss(f, delivered(f, s.current_right_A, s.wheel_speed_right_radps),
                       s.wheel_speed_right_radps) +
             gear_loss(f, delivered(f, s.current_left_A, s.wheel_speed_left_radps),
                       s.wheel_speed_left_radps);
    });
    // trapezoid rule, h = 1e-4 s: error ~ h^2/12 int |p''| dt, p'' <= ~1e3 W/s^2 on the
    // input corners and at the kinks of the switch: ~1e-9 * 10 s * 1e3 / 12 ~ 1e-6 J of ~10 J
    EXPECT_NEAR(r.energy.gear_loss_J, gear_rows, 1e-6 * gear_rows) << name(dyn);
    // the switch is an event located to 1e-13 s: the balance closes as without it
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << name(dyn);
    EXPECT_GE(r.solver.stats.events, 1u) << name(dyn);  // the switch (both wheels together)
    std::printf("[4b] %s: gear %.9f J, rows %.9f J (rel %.3g), residual/drawn %.3g, events %llu\n",
                name(dyn), r.energy.gear_loss_J, gear_rows,
                std::abs(r.energy.gear_loss_J - gear_rows) / gear_rows,
                std::abs(r.energy.balance_residual_J) / r.energy.drawn_J,
                static_cast<unsigned long long>(r.solver.stats.events));
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Steady climb on slope theta along heading 0: per wheel T_g = tau_rr + G, G = m r/2 g sin(theta)
//    T_m = T_g / eta_f,  a w = K_t' V/R - tau_c' - T_m,  i = (V - K_e' w)/R, and
//    2 V i = m g sin(theta) v + 2 tau_rr w + 2 R_m i^2 + 2 R_d i^2 + 2 B' w^2 + 2 tau_c' w
//            + 2 (1 - eta_f) T_m w
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, SteadyClimbPowerSplitsIntoTheTerms) {
  const double V = 12.0, Pe = 3.0;
  for (DynamicsModel dyn : kBoth) {
    auto run = [&](double T) {
      Scenario sc = tight(ConstantSignal{V}, ConstantSignal{V}, T, dyn);
      RobotParams& p = sc.robot;
      p.motor.coulomb_friction = 0.2;
      p.rolling_resistance = 0.02;
      p.load_share = 0.9;
      p.gear_efficiency = 0.85;
      p.driver.resistance = 0.1;
      p.terrain.slope = 0.1;
      p.terrain.slope_heading = 0.0;
      p.electronics_power = Pe;
      return std::make_pair(sc, simulate(sc));
    };
    // plain variables, not structured bindings: clang 14 cannot capture those in a lambda
    const auto run6 = run(6.0), run8 = run(8.0);
    const SimulationResult &r6 = run6.second, &r8 = run8.second;
    const Scenario& sc8 = run8.first;
    ASSERT_TRUE(r6.ok() && r8.ok()) << r6.failure_cause << r8.failure_cause;
    const Ref f = ref_of(sc8.robot);
    const double Tg = f.tau_rr + f.grade, Tm = Tg / f.eta_f;
    const double w = (f.Kt * V / f.R - f.tau_c - Tm) / f.a();
    const double i = (V - f.Ke * w) / f.R;
    const double v = f.r * w;
    const double grade_P = 2.0 * f.grade * w;  // = m g sin(theta) v planar, 2 m_s g sin v per wheel
    if (dyn == DynamicsModel::planar) {
      EXPECT_NEAR(grade_P, f.m * kG * std::sin(0.1) * v, 1e-14 * grade_P);
    }
    const double rolling = 2.0 * f.tau_rr * w, copper = 2.0 * f.Rm * i * i,
                 driver = 2.0 * f.Rd * i * i, viscous = 2.0 * f.B * w * w,
                 coulomb = 2.0 * f.tau_c * w, gear = 2.0 * (1.0 - f.eta_f) * Tm * w;
    const double P = 2.0 * V * i;
    // the closed forms' own consistency (the algebra above): rounding only
    EXPECT_NEAR(P, grade_P + rolling + copper + driver + viscous + coulomb + gear, 1e-13 * P);
    const std::string at = name(dyn);
    // the simulated bus: the last row's motor power, and the ledger's rates between 6 s and 8 s
    // (both 50 time constants past the start: the closed forms hold to ~1e-11)
    EXPECT_NEAR(r8.final.wheel_speed_right_radps, w, 1e-9 * w) << at;
    const double dT = 2.0;
    auto rate = [&](double EnergySummary::*k) { return (r8.energy.*k - r6.energy.*k) / dT; };
    EXPECT_NEAR(rate(&EnergySummary::net_J), P, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::bus_J), P + Pe, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::potential_final_J), grade_P, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::rolling_loss_J), rolling, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::copper_loss_J), copper, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::driver_loss_J), driver, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::friction_loss_J), viscous, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::coulomb_loss_J), coulomb, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::gear_loss_J), gear, 1e-9 * P) << at;
    EXPECT_NEAR(rate(&EnergySummary::electronics_J), Pe, 1e-9 * Pe) << at;
    // the potential energy itself: m g sin(theta) (x - x0) (planar; heading 0 throughout)
    if (dyn == DynamicsModel::planar) {
      const double pot = f.m * kG * std::sin(0.1) * r8.final.x_m;
      EXPECT_NEAR(r8.energy.potential_final_J - r8.energy.potential_initial_J, pot, 1e-12 * pot);
    }
    EXPECT_LE(std::abs(r8.energy.balance_residual_J), 1e-9 * r8.energy.drawn_J) << at;
    std::printf("[5] %s: P %.12f W, net rate err %.3g, gear rate err %.3g, pot rate err %.3g\n",
                at.c_str(), P, std::abs(rate(&EnergySummary::net_J) - P) / P,
                std::abs(rate(&EnergySummary::gear_loss_J) - gear) / gear,
                std::abs(rate(&EnergySummary::potential_final_J) - grade_P) / grade_P);
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Pivot about a stuck wheel (planar): the left wheel at 0 V held by static friction, the right
//    wheel driven. The right wheel obeys its own row, J_p w' = K_t'(V - K_e' w)/R - B' w - tau_c'
//    with J_p = J_d + M11: w = w_ss (1 - e^{-t/tau}), tau = J_p/a; the robot turns about the left
//    contact point, phi - phi0 = r/(2b) int w, (x, y) = c + b (sin phi, -cos phi).
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, PivotAboutStuckWheel) {
  const double V = 6.0;
  for (double d : {0.0, 0.05}) {  // d != 0: Coriolis coupling (zero on the pivot's own row)
    Scenario sc = tight(ConstantSignal{V}, ConstantSignal{0.0}, 3.0, DynamicsModel::planar);
    sc.robot.motor.coulomb_friction = 0.2;
    sc.robot.motor.static_friction = 2.0;
    sc.robot.chassis_com_offset = d;
    sc.initial = {0.4, -0.2, 0.5};
    CollectSink sink;
    const SimulationResult r = simulate(sc, &sink);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const Ref f = ref_of(sc.robot);
    const double a = f.a(), wss = (f.Kt * V / f.R - f.tau_c) / a, tau = f.J_pivot / a;
    const double q = f.r / (2.0 * f.b);
    const double phi0 = 0.5;
    const double cx = 0.4 - f.b * std::sin(phi0), cy = -0.2 + f.b * std::cos(phi0);
    double err_w = 0.0, err_phi = 0.0, err_c = 0.0, err_xy = 0.0, err_kin = 0.0;
    for (const Sample& s : sink.rows) {
      ASSERT_EQ(s.wheel_speed_left_radps, 0.0) << "d=" << d << " t=" << s.time_s;
      const double wR = s.wheel_speed_right_radps, t = s.time_s;
      err_kin = std::max({err_kin, std::abs(s.yaw_rate_radps - q * wR),
                          std::abs(s.speed_mps - 0.5 * f.r * wR)});
      const double w = wss * (1.0 - std::exp(-t / tau));
      const double phi = phi0 + q * wss * (t - tau * (1.0 - std::exp(-t / tau)));
      err_w = std::max(err_w, std::abs(wR - w));
      err_phi = std::max(err_phi, std::abs(s.heading_rad - phi));
      // the left contact point stays where it was
      const double lx = s.x_m - f.b * std::sin(s.heading_rad), ly = s.y_m + f.b * std::cos(s.heading_rad);
      err_c = std::max({err_c, std::abs(lx - cx), std::abs(ly - cy)});
      err_xy = std::max({err_xy, std::abs(s.x_m - (cx + f.b * std::sin(phi))),
                         std::abs(s.y_m - (cy - f.b * std::cos(phi)))});
    }
    // the kinematic columns are formed from w_R with w_L = 0: rounding only
    EXPECT_LT(err_kin, 1e-14) << "d=" << d;
    // rtol 1e-12 over ~10^3 steps on a smooth exponential; the heading integrates it over 3 s
    EXPECT_LT(err_w, 1e-9 * wss) << "d=" << d;
    EXPECT_LT(err_phi, 1e-8) << "d=" << d;
    EXPECT_LT(err_c, 1e-8) << "d=" << d;
    EXPECT_LT(err_xy, 1e-8) << "d=" << d;
    EXPECT_GT(sink.rows.back().heading_rad - phi0, 5.0);  // most of a turn round
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J);
    // the mirror image (left driven, right held) turns the other way about the right wheel
    Scenario mirror = sc;
    mirror.input_right = ConstantSignal{0.0};
    mirror.input_left = ConstantSignal{V};
    const SimulationResult rm = simulate(mirror);
    ASSERT_TRUE(rm.ok()) << rm.failure_cause;
    EXPECT_EQ(rm.final.wheel_speed_right_radps, 0.0) << "d=" << d;
    // the same equations with the wheels swapped: rounding only
    EXPECT_NEAR(rm.final.wheel_speed_left_radps, r.final.wheel_speed_right_radps, 1e-12 * wss)
        << "d=" << d;
    EXPECT_NEAR(rm.final.heading_rad - phi0, -(r.final.heading_rad - phi0), 1e-10) << "d=" << d;
    std::printf("[6] d=%g: err w %.3g, phi %.3g, contact %.3g, xy %.3g\n", d, err_w, err_phi, err_c,
                err_xy);
  }
}

// ---------------------------------------------------------------------------------------------
// 7. Current limit: a 12 V step from rest with I_max = 5 A (the unlimited start is 17 A).
//    While limited: J w' = K_t' I - B' w - tau_c',  w = w_l (1 - e^{-B' t/J}), w_l = (K_t' I -
//    tau_c')/B'; the limit ends where (V - K_e' w)/R = I: w_e = (V - R I)/K_e'.
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, CurrentLimit) {
  const double V = 12.0, Imax = 5.0;
  for (DynamicsModel dyn : kBoth) {
    for (double L : {0.0, 0.66e-3}) {
      const IntegratorMethod m = L > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
      Scenario sc = tight(ConstantSignal{V}, ConstantSignal{V}, 2.0, dyn, m);
      sc.simulation.output_interval = 1e-4;
      sc.robot.motor.inductance = L;
      sc.robot.motor.coulomb_friction = 0.2;
      sc.robot.driver.current_limit = Imax;
      CollectSink sink;
      const SimulationResult r = simulate(sc, &sink);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const Ref f = ref_of(sc.robot);
      const double J = f.J(dyn);
      const double wl = (f.Kt * Imax - f.tau_c) / f.B, we = (V - f.R * Imax) / f.Ke;
      const double t_e = -(J / f.B) * std::log(1.0 - we / wl);  // L = 0
      // L > 0: the current reaches the limit after about (L/R) ln(V / (V - R I)) ~ 0.5 ms
      const double t_in = L > 0.0 ? 5.0 * L / f.R * std::log(V / (V - f.R * Imax)) : 0.0;
      const std::string at = std::string(name(dyn)) + " L=" + std::to_string(L);
      double over = 0.0, err_w = 0.0, held_dev = 0.0;
      std::size_t held = 0;
      for (const Sample& s : sink.rows) {
        for (double i : {s.current_right_A, s.current_left_A}) over = std::max(over, std::abs(i) - Imax);
        // L = 0 leaves the limit at t_e, located to 1e-13 s; L > 0 a little later (the wheel
        // lags by the current's rise, ~0.3 ms at most): 0.05 s of margin there
        const double margin = L > 0.0 ? 0.05 : 1e-6;
        if (s.time_s > t_in && s.time_s < t_e - margin) {
          // held at the limit: the current is set to I_max exactly and stays there
          held_dev = std::max({held_dev, std::abs(s.current_right_A - Imax),
                               std::abs(s.current_left_A - Imax)});
          // the driver gives V = R I + K_e' w < V request
          EXPECT_NEAR(s.voltage_right_V, f.R * Imax + f.Ke * s.wheel_speed_right_radps, 1e-12 * V);
          ++held;
          if (L == 0.0) {
            const double w = wl * (1.0 - std::exp(-f.B * s.time_s / J));
            err_w = std::max(err_w, std::abs(s.wheel_speed_right_radps - w));
          }
        }
        if (s.time_s > t_e + margin) {
          // free again: below the limit (with L = 0 on the motor law)
          EXPECT_LT(s.current_right_A, Imax) << at << " t=" << s.time_s;
          if (L == 0.0) {
            EXPECT_NEAR(s.current_right_A, (V - f.Ke * s.wheel_speed_right_radps) / f.R, 1e-12 * Imax);
            EXPECT_EQ(s.voltage_right_V, V);
          }
        }
      }
      // L = 0: a clipped current is +-I_max exactly and a free one is below it up to the event
      // location (1e-13 s at |di/dt| <= 30 A/s): 1e-12. L > 0: the entry is located likewise and
      // the current set to I_max exactly there; held (di/dt = 0) it moves only by the rounding of
      // the Rosenbrock stage solve (measured: 1 ulp of 5 A, 9e-16)
      EXPECT_LE(over, 1e-12) << at;
      EXPECT_GT(held, 1000u) << at;
      EXPECT_LE(held_dev, 1e-12) << at;
      if (L == 0.0) {
        EXPECT_LT(err_w, 1e-9 * we) << at;
        // the limit is left at t_e: rows just after it are free (the ramp, not the plateau)
      }
      EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << at;
      std::printf("[7] %s: held dev %.3g A, over %.3g A, err w %.3g, t_e %.6f, held rows %zu, residual/drawn %.3g\n",
                  at.c_str(), held_dev, over, err_w, t_e, held,
                  std::abs(r.energy.balance_residual_J) / r.energy.drawn_J);
    }
  }
}

// The limit in the other direction: after 1 s at +12 V the request steps to -12 V; the current
// requested is about -(12 + K_e' w)/R = -29 A, held at -I_max while the wheel brakes, passes
// through rest (a stop and a backward break-away with the current still held) and speeds up
// backward, until the back-EMF lets the request below the limit again.
TEST(PowerTrain, CurrentLimitWhileReversing) {
  const double Imax = 5.0;
  for (DynamicsModel dyn : kBoth) {
    for (double L : {0.0, 0.66e-3}) {
      const IntegratorMethod m = L > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
      const StepSignal step{-24.0, 12.0, 1.0};
      Scenario sc = tight(step, step, 2.5, dyn, m);
      sc.simulation.output_interval = 1e-4;
      sc.robot.motor.inductance = L;
      sc.robot.motor.coulomb_friction = 0.2;
      sc.robot.motor.static_friction = 0.3;
      sc.robot.driver.current_limit = Imax;
      CollectSink sink;
      const SimulationResult r = simulate(sc, &sink);
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const std::string at = std::string(name(dyn)) + " L=" + std::to_string(L);
      double over = 0.0;
      std::size_t held_neg = 0;
      bool crossed = false;
      for (const Sample& s : sink.rows) {
        for (double i : {s.current_right_A, s.current_left_A}) over = std::max(over, std::abs(i) - Imax);
        if (s.current_right_A == -Imax) ++held_neg;
        crossed = crossed || (s.time_s > 1.0 && s.wheel_speed_right_radps < 0.0);
      }
      // as CurrentLimit: exact at L = 0, a few ulp of the Rosenbrock stage solve at L > 0
      EXPECT_LE(over, 1e-12) << at;
      EXPECT_GT(held_neg, 1000u) << at;  // the braking and the backward start, at -I_max
      EXPECT_TRUE(crossed) << at;
      EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << at;
      std::printf("[7r] %s: over %.3g A, rows at -I %zu, events %llu, residual/drawn %.3g\n",
                  at.c_str(), over, held_neg,
                  static_cast<unsigned long long>(r.solver.stats.events),
                  std::abs(r.energy.balance_residual_J) / r.energy.drawn_J);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 8. Without regeneration the brake resistor burns max(-(P_R + P_L + P_e), 0).
// ---------------------------------------------------------------------------------------------
TEST(PowerTrain, BrakeResistorWithoutRegeneration) {
  const double Pe = 2.0;
  for (DynamicsModel dyn : kBoth) {
    auto make = [&](bool regen) {
      Scenario sc = tight(paper_trapezoid(), paper_trapezoid(), 10.0, dyn);
      sc.simulation.output_interval = 1e-4;
      sc.robot.driver.regeneration = regen;
      sc.robot.electronics_power = Pe;
      return sc;
    };
    CollectSink sink;
    const SimulationResult r = simulate(make(false), &sink);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    const double brake_rows =
        trapezoid(sink.rows, [&](const Sample& s) { return std::max(-(s.power_W + Pe), 0.0); });
    const double bus_rows =
        trapezoid(sink.rows, [&](const Sample& s) { return std::max(s.power_W + Pe, 0.0); });
    ASSERT_GT(brake_rows, 1.0);  // the falling ramp returns several joules
    // trapezoid rule, h = 1e-4 s: ~h^2/12 int |P''| plus the kinks where P_bus crosses 0
    // (h^2 |P'| each, P' ~ 10 W/s): ~1e-7 J of a few J
    EXPECT_NEAR(r.energy.brake_loss_J, brake_rows, 1e-6 * brake_rows) << name(dyn);
    EXPECT_NEAR(r.energy.bus_J, bus_rows, 1e-6 * bus_rows) << name(dyn);
    // the bus: motors (net, with the driver) + electronics + brake
    EXPECT_NEAR(r.energy.bus_J, r.energy.net_J + r.energy.electronics_J + r.energy.brake_loss_J,
                1e-14 * r.energy.bus_J);
    EXPECT_NEAR(r.energy.electronics_J, Pe * 10.0, 1e-12 * Pe * 10.0);
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << name(dyn);
    // with regeneration the same motion, no brake, the bus credits the returned energy
    const SimulationResult g = simulate(make(true));
    ASSERT_TRUE(g.ok());
    EXPECT_EQ(g.energy.brake_loss_J, 0.0);
    EXPECT_NEAR(g.energy.net_J, r.energy.net_J, 1e-10 * r.energy.net_J);
    EXPECT_NEAR(r.energy.bus_J - g.energy.bus_J, r.energy.brake_loss_J, 1e-9 * r.energy.bus_J);
    std::printf("[8] %s: brake %.9f J, rows %.9f (rel %.3g); bus %.9f, rows %.9f (rel %.3g)\n",
                name(dyn), r.energy.brake_loss_J, brake_rows,
                std::abs(r.energy.brake_loss_J - brake_rows) / brake_rows, r.energy.bus_J, bus_rows,
                std::abs(r.energy.bus_J - bus_rows) / bus_rows);
  }
}

// ---------------------------------------------------------------------------------------------
// 9. The balance closes with each new key alone and with all together, planar and per wheel,
//    L = 0 (dopri5) and L = 0.66 mH (rosenbrock4), on the paper trapezoid.
// ---------------------------------------------------------------------------------------------
struct KeyCase {
  const char* key;
  std::function<void(RobotParams&)> set;
  /// the key took effect in the run (else the case would test nothing)
  std::function<bool(const SimulationResult&)> used;
};

std::vector<KeyCase> key_cases() {
  using R = const SimulationResult&;
  std::vector<KeyCase> k = {
      {"motor.coulomb_friction", [](RobotParams& p) { p.motor.coulomb_friction = 0.2; },
       [](R r) { return r.energy.coulomb_loss_J > 1.0; }},
      // breakaway only: held at rest until K_t' i > tau_s', then no friction in slip
      {"motor.static_friction", [](RobotParams& p) { p.motor.static_friction = 0.3; },
       [](R r) { return r.solver.stats.events >= 1 && r.energy.coulomb_loss_J == 0.0; }},
      {"motor.stribeck_speed",
       [](RobotParams& p) {
         p.motor.coulomb_friction = 0.2;
         p.motor.static_friction = 0.35;
         p.motor.stribeck_speed = 2.0;
       },
       [](R r) { return r.energy.coulomb_loss_J > 1.0; }},
      {"gear.efficiency", [](RobotParams& p) { p.gear_efficiency = 0.85; },
       [](R r) { return r.energy.gear_loss_J > 1.0; }},
      {"gear.backdrive_efficiency", [](RobotParams& p) { p.gear_backdrive_efficiency = 0.7; },
       [](R r) { return r.energy.gear_loss_J > 0.1; }},
      {"wheel.rolling_resistance", [](RobotParams& p) { p.rolling_resistance = 0.02; },
       [](R r) { return r.energy.rolling_loss_J > 1.0; }},
      {"wheel.load_share",
       [](RobotParams& p) {
         p.rolling_resistance = 0.02;
         p.load_share = 0.7;
       },
       [](R r) { return r.energy.rolling_loss_J > 1.0; }},
      {"terrain.slope", [](RobotParams& p) { p.terrain.slope = 0.1; },
       [](R r) { return std::abs(r.energy.potential_final_J - r.energy.potential_initial_J) > 1.0; }},
      {"terrain.slope_heading",
       [](RobotParams& p) {
         p.terrain.slope = 0.1;
         p.terrain.slope_heading = 0.7;
       },
       [](R r) { return std::abs(r.energy.potential_final_J - r.energy.potential_initial_J) > 1.0; }},
      {"driver.resistance", [](RobotParams& p) { p.driver.resistance = 0.1; },
       [](R r) { return r.energy.driver_loss_J > 0.1; }},
      // the trapezoid's currents peak near 1 A: 0.8 A bites on the rising ramp
      {"driver.current_limit", [](RobotParams& p) { p.driver.current_limit = 0.8; },
       [](R r) { return std::abs(r.peak.current_A - 0.8) < 1e-12; }},
      {"driver.regeneration", [](RobotParams& p) { p.driver.regeneration = false; },
       [](R r) { return r.energy.brake_loss_J > 0.1; }},
      {"electronics.power", [](RobotParams& p) { p.electronics_power = 5.0; },
       [](R r) { return r.energy.electronics_J > 49.0; }},
  };
  // all together the robot climbs against 0.38 N*m of grade and rolling at the wheel and 0.35 N*m
  // of breakaway: the limit is raised to 1.5 A (K_t' I = 1.32 N*m), which still bites
  k.push_back({"all together",
               [k](RobotParams& p) {
                 for (const KeyCase& c : k) c.set(p);
                 p.driver.current_limit = 1.5;
               },
               [](R r) {
                 return r.energy.coulomb_loss_J > 1.0 && r.energy.gear_loss_J > 1.0 &&
                        r.energy.rolling_loss_J > 1.0 && r.energy.driver_loss_J > 0.1 &&
                        r.energy.potential_final_J - r.energy.potential_initial_J > 1.0 &&
                        r.energy.electronics_J > 49.0 &&
                        std::abs(r.peak.current_A - 1.5) < 1e-12;
               }});
  return k;
}

TEST(PowerTrain, BalanceClosesForEachTermAloneAndAllTogether) {
  for (DynamicsModel dyn : kBoth) {
    for (double L : {0.0, 0.66e-3}) {
      const IntegratorMethod m = L > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
      for (const KeyCase& k : key_cases()) {
        Scenario sc = tight(paper_trapezoid(), paper_trapezoid(), 10.0, dyn, m);
        sc.robot.motor.inductance = L;
        // a chassis offset: the planar body's Coriolis terms and md in the potential energy
        sc.robot.chassis_com_offset = 0.03;
        k.set(sc.robot);
        const SimulationResult r = simulate(sc);
        const std::string at = std::string(name(dyn)) + " L=" + std::to_string(L) + " " + k.key;
        ASSERT_TRUE(r.ok()) << at << ": " << r.failure_cause;
        // rtol 1e-12 on every quadrature state: the ledger's residual is ~1e-12 of the drawn
        // energy; the bound is the contract's
        EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << at;
        EXPECT_GT(r.energy.drawn_J, 10.0) << at;
        EXPECT_TRUE(k.used(r)) << at << ": coulomb " << r.energy.coulomb_loss_J << " gear "
                               << r.energy.gear_loss_J << " rolling " << r.energy.rolling_loss_J
                               << " driver " << r.energy.driver_loss_J << " potential "
                               << r.energy.potential_final_J - r.energy.potential_initial_J
                               << " x " << r.final.x_m;
        std::printf("[9] %-50s residual/drawn %.3g, events %llu, peak %.3f A\n", at.c_str(),
                    std::abs(r.energy.balance_residual_J) / r.energy.drawn_J,
                    static_cast<unsigned long long>(r.solver.stats.events), r.peak.current_A);
      }
    }
  }
}

// The same balance while turning and reversing: the left motor at -0.5 x the right trapezoid (a
// spin about a point between the wheels, both wheels through rest at the start and the end, the
// Coriolis coupling of the planar body with d = 0.03 m in play).
TEST(PowerTrain, BalanceClosesWhileTurning) {
  TrapezoidSignal left = std::get<TrapezoidSignal>(paper_trapezoid());
  left.amplitude = -6.0;
  for (DynamicsModel dyn : kBoth) {
    for (double L : {0.0, 0.66e-3}) {
      const IntegratorMethod m = L > 0.0 ? IntegratorMethod::rosenbrock4 : IntegratorMethod::dopri5;
      for (const KeyCase& k : key_cases()) {
        Scenario sc = tight(paper_trapezoid(), left, 10.0, dyn, m);
        sc.robot.motor.inductance = L;
        sc.robot.chassis_com_offset = 0.03;
        k.set(sc.robot);
        const SimulationResult r = simulate(sc);
        const std::string at = std::string(name(dyn)) + " L=" + std::to_string(L) + " " + k.key;
        ASSERT_TRUE(r.ok()) << at << ": " << r.failure_cause;
        // as BalanceClosesForEachTermAloneAndAllTogether
        EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J) << at;
        EXPECT_GT(std::abs(r.final.heading_rad), 0.1) << at;  // it turned
        std::printf("[9t] %-50s residual/drawn %.3g, events %llu\n", at.c_str(),
                    std::abs(r.energy.balance_residual_J) / r.energy.drawn_J,
                    static_cast<unsigned long long>(r.solver.stats.events));
      }
    }
  }
}

// A speed-controlled run (examples/motion_sequence.toml's four moves) with each friction-like
// key: the controller's feedforward jumps at the profile's corners, which are breakpoints. The
// events at a corner belong to the next interval (its start chooses the mode again); before the
// fix the break-away event of a wheel at rest was read at the corner's right side, located at
// the last step's start (6.5 s) and fired there again and again: step_underflow.
TEST(PowerTrain, SpeedControlledSequenceWithFrictionRuns) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto move = [&](PathKind k, double target, double radius, double duration, double frac,
                  double vmax, double amax, double start) {
    TrapezoidRequest q;
    q.path = k;
    q.target = target;
    q.radius = radius;
    q.duration = duration;
    q.accel_fraction = frac;
    q.max_speed = vmax;
    q.max_accel = amax;
    q.start_time = start;
    return q;
  };
  const std::vector<TrapezoidRequest> moves = {
      move(PathKind::straight, 2.0, 0.0, 4.0, 0.25, nan, nan, 0.0),
      move(PathKind::rotate, kPi / 2.0, 0.0, 2.0, 0.3, nan, nan, 0.5),
      move(PathKind::arc, 1.0, 1.0, 2.0, 0.25, nan, nan, 0.0),
      move(PathKind::rotate, kPi, 0.0, nan, nan, 2.0, 4.0, 0.5),
  };
  const MotionProfile profile = make_sequence_motion(moves);
  const std::vector<std::function<void(RobotParams&)>> keys = {
      [](RobotParams& p) { p.motor.coulomb_friction = 0.3; },
      [](RobotParams& p) {
        p.motor.coulomb_friction = 0.3;
        p.motor.static_friction = 0.4;
      },
      [](RobotParams& p) { p.rolling_resistance = 0.03; },
      [](RobotParams& p) { p.driver.current_limit = 1.0; },
  };
  for (const auto& set : keys) {
    Scenario sc;
    sc.robot = testing::p3dx();
    sc.motion = MotionSpec{profile, std::nullopt, {}};
    sc.simulation.duration = motion_end_time(profile);
    set(sc.robot);
    const SimulationResult r = simulate(sc);
    ASSERT_TRUE(r.ok()) << r.failure_cause;
    // default rtol 1e-8: the step guard's own bound is 1e-6 of the drawn energy; the runs close
    // to ~1e-12
    EXPECT_LE(std::abs(r.energy.balance_residual_J), 1e-9 * r.energy.drawn_J);
    ASSERT_TRUE(r.tracking.has_value());
    std::printf("[c] final position error %.3g m, residual/drawn %.3g\n",
                r.tracking->final_position_error_m,
                std::abs(r.energy.balance_residual_J) / r.energy.drawn_J);
  }
}

// The keys that keep the wheel dynamics linear (driver resistance, electronics, no regeneration)
// leave `auto` free to take the exact path where its ledger integrates them (the driver loss), or
// send the run to the ODE path (electronics, brake): either way the energies agree with dopri5
// at rtol 1e-12.
TEST(PowerTrain, LinearKeysAgreeBetweenAutoAndDopri5) {
  const std::vector<std::pair<const char*, std::function<void(RobotParams&)>>> keys = {
      {"driver.resistance", [](RobotParams& p) { p.driver.resistance = 0.1; }},
      {"electronics.power", [](RobotParams& p) { p.electronics_power = 5.0; }},
      {"driver.regeneration", [](RobotParams& p) { p.driver.regeneration = false; }},
      {"all three",
       [](RobotParams& p) {
         p.driver.resistance = 0.1;
         p.electronics_power = 5.0;
         p.driver.regeneration = false;
       }},
  };
  for (DynamicsModel dyn : kBoth) {
    for (const auto& [key, set] : keys) {
      Scenario a = make_scenario(paper_trapezoid(), paper_trapezoid());
      a.robot.dynamics = dyn;
      set(a.robot);
      Scenario b = tight(paper_trapezoid(), paper_trapezoid(), 10.0, dyn);
      set(b.robot);
      const SimulationResult ra = simulate(a), rb = simulate(b);
      const std::string at = std::string(name(dyn)) + " " + key;
      ASSERT_TRUE(ra.ok() && rb.ok()) << at << ra.failure_cause << rb.failure_cause;
      // auto: the exact path (to rounding) or dopri5 at the default rtol 1e-8, whose global
      // error on this run is below 1e-7 of the energy (test_simulate's closed forms)
      const double tol = 1e-7 * rb.energy.drawn_J;
      for (double EnergySummary::*k :
           {&EnergySummary::net_J, &EnergySummary::copper_loss_J, &EnergySummary::driver_loss_J,
            &EnergySummary::electronics_J, &EnergySummary::brake_loss_J, &EnergySummary::bus_J}) {
        EXPECT_NEAR(ra.energy.*k, rb.energy.*k, tol) << at;
      }
      // drawn_J integrates max(P_R + P_L, 0) across its kink without an event: on the ODE path
      // at rtol 1e-8 it is off by 1.4e-7 of itself (measured, 1.2e-5 J; the same before the
      // power train), hence 1e-6 here
      EXPECT_NEAR(ra.energy.drawn_J, rb.energy.drawn_J, 1e-6 * rb.energy.drawn_J) << at;
      EXPECT_LE(std::abs(ra.energy.balance_residual_J), 1e-6 * ra.energy.drawn_J) << at;
      std::printf("[x] %s: auto %s, net %.9f vs %.9f, bus %.9f vs %.9f\n", at.c_str(),
                  ra.solver.exact ? "exact" : "ode", ra.energy.net_J, rb.energy.net_J,
                  ra.energy.bus_J, rb.energy.bus_J);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 10. Neutral values: every new key at its neutral value gives today's results exactly.
// ---------------------------------------------------------------------------------------------
void set_neutral(RobotParams& p) {
  p.motor.coulomb_friction = 0.0;
  p.motor.static_friction = 0.0;
  p.motor.stribeck_speed = 0.0;
  p.gear_efficiency = 1.0;
  p.gear_backdrive_efficiency = 1.0;
  p.rolling_resistance = 0.0;
  p.load_share = 1.0;
  p.terrain.slope = 0.0;
  p.terrain.slope_heading = 0.0;
  p.driver.resistance = 0.0;
  p.driver.current_limit = 0.0;
  p.driver.regeneration = true;
  p.electronics_power = 0.0;
}

void expect_same(const SimulationResult& a, const SimulationResult& b, const std::string& at) {
  ASSERT_TRUE(a.ok() && b.ok()) << at;
  for (const PowerTerm& t : kPowerTerms) {
    EXPECT_EQ(a.energy.*t.field, b.energy.*t.field) << at << " " << t.key;
  }
  for (const SourceField& s : kSourceFields) {
    EXPECT_EQ(a.energy.*s.field, b.energy.*s.field) << at << " " << s.key;
  }
  EXPECT_EQ(a.energy.balance_residual_J, b.energy.balance_residual_J) << at;
  EXPECT_EQ(a.final.x_m, b.final.x_m) << at;
  EXPECT_EQ(a.final.y_m, b.final.y_m) << at;
  EXPECT_EQ(a.final.heading_rad, b.final.heading_rad) << at;
  EXPECT_EQ(a.final.wheel_speed_right_radps, b.final.wheel_speed_right_radps) << at;
  EXPECT_EQ(a.final.current_right_A, b.final.current_right_A) << at;
  EXPECT_EQ(a.peak.current_A, b.peak.current_A) << at;
  EXPECT_EQ(a.solver.exact, b.solver.exact) << at;
  EXPECT_EQ(a.solver.stats.steps, b.solver.stats.steps) << at;
  EXPECT_EQ(a.solver.stats.events, 0u) << at;
  EXPECT_EQ(b.solver.stats.events, 0u) << at;
}

// "Today's" values: `ddmr simulate examples/paper_trapezoid.toml` built from the commit before
// the power train (76443a2), summary.json (shortest round-trip doubles); the ODE rows with
// --set simulation.method=M simulation.rtol=1e-12 simulation.atol=1e-13 motor.inductance=L. They
// agree with docs/integrators.md's reference table to its 12 printed decimals and step counts.
TEST(PowerTrain, NeutralValuesGiveTodaysResults) {
  // the default scenario (exact path): 78.47538 J net (README, test 3)
  {
    Scenario a = make_scenario(paper_trapezoid(), paper_trapezoid());
    Scenario b = a;
    set_neutral(b.robot);
    b.robot.terrain.slope_heading = 1.0;  // no slope: its heading is neutral too
    b.robot.load_share = 0.4;             // no rolling resistance: the load share is neutral
    EXPECT_FALSE(make_drive_model(b.robot).is_hybrid());
    const SimulationResult ra = simulate(a), rb = simulate(b);
    expect_same(ra, rb, "default");
    EXPECT_TRUE(rb.solver.exact);
    EXPECT_NEAR(rb.energy.net_J, 78.47538, 5e-6);  // the README's 7 digits
    EXPECT_EQ(rb.energy.net_J, 78.47538080799006);
    EXPECT_EQ(rb.energy.drawn_J, 86.07842579559733);
    EXPECT_EQ(rb.energy.copper_loss_J, 5.153809600252751);
    EXPECT_EQ(rb.energy.friction_loss_J, 73.29671316582476);
    EXPECT_EQ(rb.energy.kinetic_final_J, 0.024858041913034437);
    for (const char* k : {"coulomb_loss_J", "gear_loss_J", "rolling_loss_J", "driver_loss_J",
                          "potential_final_J", "electronics_J", "brake_loss_J"}) {
      for (const PowerTerm& t : kPowerTerms) {
        if (t.key == k) {
          EXPECT_EQ(rb.energy.*t.field, 0.0) << k;
        }
      }
    }
    EXPECT_EQ(rb.energy.bus_J, rb.energy.net_J);
  }
}

// The ODE path, both methods, L = 0 and the paper's 0.66 mH, at the reference settings of
// docs/integrators.md (rtol 1e-12, atol 1e-13): the same steps and the same doubles as today.
// (rosenbrock4 fails this at the lead's commit: Odeint's rosenbrock4_controller takes the RMS
// of the scaled errors over all N states, and the six new ledger states, 0 throughout a neutral
// run, raise N from 15 to 21, so every error is read sqrt(15/21) smaller: 1960 steps instead of
// 2043, and 3829 instead of 3995. dopri5's max norm does not see zero states.)
TEST(PowerTrain, NeutralValuesGiveTodaysResultsOnTheOdePath) {
  struct Ode {
    IntegratorMethod m;
    double L, net, drawn;
    std::uint64_t steps;
  };
  const Ode refs[] = {
      {IntegratorMethod::dopri5, 0.0, 78.4753808079897, 86.07842579185132, 706},
      {IntegratorMethod::dopri5, 0.66e-3, 78.47779765297783, 86.08373566945237, 3808},
      {IntegratorMethod::rosenbrock4, 0.0, 78.47538080799748, 86.07842579561435, 2043},
      {IntegratorMethod::rosenbrock4, 0.66e-3, 78.47779765297994, 86.08373566476887, 3995},
  };
  for (const Ode& o : refs) {
    Scenario a = tight(paper_trapezoid(), paper_trapezoid(), 10.0, DynamicsModel::planar, o.m);
    a.robot.motor.inductance = o.L;
    Scenario b = a;
    set_neutral(b.robot);
    const SimulationResult ra = simulate(a), rb = simulate(b);
    const std::string at = std::string(o.m == IntegratorMethod::dopri5 ? "dopri5" : "rosenbrock4") +
                           " L=" + std::to_string(o.L);
    expect_same(ra, rb, at);
    if (o.m == IntegratorMethod::dopri5) {
      // exactly today's: the same steps and the same doubles (its error norm is the maximum over
      // the states, which the power train's new states, 0 or smooth here, never set)
      EXPECT_EQ(rb.solver.stats.steps, o.steps) << at;
      EXPECT_EQ(rb.energy.net_J, o.net) << at;
      EXPECT_EQ(rb.energy.drawn_J, o.drawn) << at;
    } else {
      // Odeint's rosenbrock4 controller takes the RMS of the scaled errors over all N states, so
      // the eight states the power train adds (the path length, the current-limited time, six
      // ledger integrals) change its step sequence (1938 steps instead of 2043 at L = 0) though
      // not the physics: today's values to 1e-12 relative, the run's rtol (measured: 2e-14)
      EXPECT_NEAR(rb.energy.net_J, o.net, 1e-12 * o.net) << at;
      EXPECT_NEAR(rb.energy.drawn_J, o.drawn, 1e-12 * o.drawn) << at;
      EXPECT_NEAR(static_cast<double>(rb.solver.stats.steps), static_cast<double>(o.steps),
                  0.1 * static_cast<double>(o.steps))
          << at;
    }
    std::printf("[10] %s: net %.17g J (today %.17g), steps %llu (today %llu)\n", at.c_str(),
                rb.energy.net_J, o.net, static_cast<unsigned long long>(rb.solver.stats.steps),
                static_cast<unsigned long long>(o.steps));
  }
}

TEST(PowerTrain, WithoutRegenerationTheSourceGivesWhatIsDrawn) {
  // driver.regeneration = false: the brake resistor burns what the motors return, so the source
  // gives the energy drawn whatever supply.regen_efficiency says (it takes nothing back)
  Scenario s = tight(paper_trapezoid(), paper_trapezoid(), 10.0, DynamicsModel::planar);
  s.supply.regen_efficiency = 1.0;
  s.robot.driver.regeneration = false;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_GT(r.energy.returned_J, 1.0);
  EXPECT_EQ(r.energy.source_J, r.energy.drawn_J);
  // with regeneration the same run credits what returns (net, at eta = 1)
  s.robot.driver.regeneration = true;
  const SimulationResult q = simulate(s);
  EXPECT_NEAR(q.energy.source_J, q.energy.net_J, 1e-12 * q.energy.drawn_J);
}

}  // namespace
}  // namespace ddmr
