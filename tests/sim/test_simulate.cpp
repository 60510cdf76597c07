// Forward simulation against closed forms, exact linear solutions, balances and symmetries.
#include "ddmr/sim/simulate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "ddmr/sim/drive_system.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

/// Largest |a - b| over the rows, divided by the largest |b|: the error relative to the signal's
/// scale (a pointwise relative error is meaningless where the exact value crosses 0).
template <class Num, class Exact>
double scaled_error(const std::vector<Sample>& rows, Num num, Exact exact) {
  double err = 0.0, scale = 0.0;
  for (const Sample& s : rows) {
    err = std::max(err, std::abs(num(s) - exact(s.time_s)));
    scale = std::max(scale, std::abs(exact(s.time_s)));
  }
  return err / scale;
}

// Straight run, L = 0 (docs/models.md section 8, test 1):
//   J_eq w' = K_t (V - K_e w)/R - B w  =>  w = w_ss (1 - e^{-t/tau}),
//   tau = J_eq R / (R B + K_t K_e), w_ss = K_t V / (R B + K_t K_e), J_eq = J_d + m r^2 / 2.
TEST(SimulateClosedForm, StraightLineWithoutInductanceMatchesExponential) {
  const double V = 12.0;
  for (DynamicsModel dyn : {DynamicsModel::planar, DynamicsModel::per_wheel}) {
    Scenario sc = make_scenario(ConstantSignal{V}, ConstantSignal{V});
    sc.robot.dynamics = dyn;
    CollectSink sink;
    const SimulationResult r = simulate(sc, &sink);
    ASSERT_TRUE(r.ok());
    const DriveModel c = make_drive_model(sc.robot);
    const double Jeq = c.Jd + c.m * c.r * c.r / 2.0;
    const double den = c.R * c.Bm + c.Kt * c.Ke;
    const double tau = Jeq * c.R / den, wss = c.Kt * V / den;
    auto w = [&](double t) { return wss * (1.0 - std::exp(-t / tau)); };
    auto i = [&](double t) { return (V - c.Ke * w(t)) / c.R; };
    // int_0^t w = w_ss (t - tau (1 - e^{-t/tau}))
    auto angle = [&](double t) { return wss * (t - tau * (1.0 - std::exp(-t / tau))); };
    auto energy = [&](double t) { return 2.0 * V / c.R * (V * t - c.Ke * angle(t)); };
    auto dist = [&](double t) { return c.r * angle(t); };
    // rtol 1e-8 per step; the global error of these smooth, stable solutions stays below 1e-7.
    EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.wheel_speed_right_radps; }, w), 1e-7);
    EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.wheel_speed_left_radps; }, w), 1e-7);
    EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.current_right_A; }, i), 1e-7);
    EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.energy_J; }, energy), 1e-7);
    EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.x_m; }, dist), 1e-7);
    EXPECT_NEAR(r.energy.net_J, energy(10.0), 1e-7 * energy(10.0));
    EXPECT_EQ(sink.rows.size(), 10001u);
    EXPECT_DOUBLE_EQ(sink.rows.back().time_s, 10.0);
  }
}

/// Exact solution of a linear drive (planar with d = 0, or per wheel) with constant voltages:
/// z = [w_R, w_L, i_R, i_L, E, 1], z' = F z, z(t) = exp(F t) z(0). With L = 0 the currents are
/// eliminated: z = [w_R, w_L, E, 1].
struct LinearReference {
  Eigen::MatrixXd F;
  bool inductance = false;
  Eigen::VectorXd at(double t) const {
    Eigen::VectorXd z0 = Eigen::VectorXd::Zero(F.rows());
    z0(F.rows() - 1) = 1.0;
    return (F * t).exp() * z0;
  }
};

LinearReference linear_reference(const DriveModel& c, double VR, double VL) {
  // w' = Minv (K_t i - B w), with Minv the inverse of (M + J_d 1) or 1/(J_d + m_s r^2)
  Eigen::Matrix2d Minv;
  if (c.dynamics == DynamicsModel::per_wheel) {
    Minv = Eigen::Matrix2d::Identity() / (c.Jd + c.ms * c.r * c.r);
  } else {
    Eigen::Matrix2d M;
    M << c.M11 + c.Jd, c.M12, c.M12, c.M11 + c.Jd;
    Minv = M.inverse();
  }
  LinearReference ref;
  ref.inductance = c.L > 0.0;
  if (ref.inductance) {
    ref.F = Eigen::MatrixXd::Zero(6, 6);
    ref.F.block<2, 2>(0, 0) = -c.Bm * Minv;
    ref.F.block<2, 2>(0, 2) = c.Kt * Minv;
    // L i' = V - R i - K_e w
    ref.F(2, 0) = -c.Ke / c.L;
    ref.F(3, 1) = -c.Ke / c.L;
    ref.F(2, 2) = -c.R / c.L;
    ref.F(3, 3) = -c.R / c.L;
    ref.F(2, 5) = VR / c.L;
    ref.F(3, 5) = VL / c.L;
    // E' = V_R i_R + V_L i_L
    ref.F(4, 2) = VR;
    ref.F(4, 3) = VL;
  } else {
    ref.F = Eigen::MatrixXd::Zero(4, 4);
    // w' = Minv (K_t (V - K_e w)/R - B w)
    ref.F.block<2, 2>(0, 0) = -(c.Kt * c.Ke / c.R + c.Bm) * Minv;
    ref.F.block<2, 1>(0, 3) = Minv * Eigen::Vector2d(VR, VL) * (c.Kt / c.R);
    // E' = sum V (V - K_e w)/R
    ref.F(2, 0) = -VR * c.Ke / c.R;
    ref.F(2, 1) = -VL * c.Ke / c.R;
    ref.F(2, 3) = (VR * VR + VL * VL) / c.R;
  }
  return ref;
}

struct LinearCase {
  const char* name;
  DynamicsModel dynamics;
  double inductance;
  double VR, VL;
};

class SimulateLinear : public ::testing::TestWithParam<LinearCase> {};

TEST_P(SimulateLinear, MatchesMatrixExponential) {
  const LinearCase& lc = GetParam();
  Scenario sc = make_scenario(ConstantSignal{lc.VR}, ConstantSignal{lc.VL}, 3.0);
  sc.robot.dynamics = lc.dynamics;
  sc.robot.motor.inductance = lc.inductance;
  sc.simulation.output_interval = 0.01;
  CollectSink sink;
  const SimulationResult r = simulate(sc, &sink);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const LinearReference ref = linear_reference(make_drive_model(sc.robot), lc.VR, lc.VL);
  const Eigen::Index iE = ref.inductance ? 4 : 2;
  double ew = 0, ei = 0, eE = 0, sw = 0, si = 0, sE = 0;
  for (const Sample& s : sink.rows) {
    const Eigen::VectorXd z = ref.at(s.time_s);
    ew = std::max({ew, std::abs(s.wheel_speed_right_radps - z(0)),
                   std::abs(s.wheel_speed_left_radps - z(1))});
    sw = std::max({sw, std::abs(z(0)), std::abs(z(1))});
    if (ref.inductance) {
      ei = std::max({ei, std::abs(s.current_right_A - z(2)), std::abs(s.current_left_A - z(3))});
      si = std::max({si, std::abs(z(2)), std::abs(z(3))});
    }
    eE = std::max(eE, std::abs(s.energy_J - z(iE)));
    sE = std::max(sE, std::abs(z(iE)));
  }
  // Tolerance 1e-7 of each signal's scale: rtol is 1e-8 per step (see the straight-line test).
  EXPECT_LT(ew / sw, 1e-7) << lc.name;
  if (ref.inductance) {
    EXPECT_LT(ei / si, 1e-7) << lc.name;
  }
  EXPECT_LT(eE / sE, 1e-7) << lc.name;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SimulateLinear,
    ::testing::Values(LinearCase{"straight_L", DynamicsModel::planar, 0.66e-3, 12.0, 12.0},
                      LinearCase{"one_motor_planar_L0", DynamicsModel::planar, 0.0, 12.0, 0.0},
                      LinearCase{"one_motor_planar_L", DynamicsModel::planar, 0.66e-3, 12.0, 0.0},
                      LinearCase{"one_motor_per_wheel_L", DynamicsModel::per_wheel, 0.66e-3, 12.0, 0.0},
                      LinearCase{"unequal_planar_L", DynamicsModel::planar, 0.05, 9.0, -4.0},
                      LinearCase{"stiff_per_wheel", DynamicsModel::per_wheel, 1e-6, 6.0, 12.0}),
    [](const ::testing::TestParamInfo<LinearCase>& i) { return std::string(i.param.name); });

// Breakpoints: a trapezoid's corners are stepped onto. Reference: per interval, the linear system
// with an affine input, z = [w_R, w_L, u, 1], u' = slope, solved by the matrix exponential.
TEST(SimulateBreakpoints, TrapezoidMatchesPiecewiseExactSolution) {
  Scenario sc = make_scenario(paper_trapezoid(), paper_trapezoid());
  sc.simulation.output_interval = 0.05;
  CollectSink sink;
  const SimulationResult r = simulate(sc, &sink);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.solver.stats.segments, 3u);  // [0,3], [3,7], [7,10]
  const DriveModel c = make_drive_model(sc.robot);
  const double Jeq = c.Jd + c.m * c.r * c.r / 2.0;
  const double a = -(c.Kt * c.Ke / c.R + c.Bm) / Jeq, bu = c.Kt / (c.R * Jeq);
  auto reference = [&](double t) {
    const double corners[] = {0.0, 3.0, 7.0, 10.0}, slopes[] = {4.0, 0.0, -4.0};
    Eigen::Vector3d z(0.0, 0.0, 1.0);  // [w, u, 1]
    for (int k = 0; k < 3 && t > corners[k]; ++k) {
      Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
      F(0, 0) = a;
      F(0, 1) = bu;
      F(1, 2) = slopes[k];
      z = (F * (std::min(t, corners[k + 1]) - corners[k])).exp() * z;
    }
    return z(0);
  };
  EXPECT_LT(scaled_error(sink.rows, [](const Sample& s) { return s.wheel_speed_right_radps; },
                         reference),
            1e-7);
  // the voltage in the output is the signal itself at every sample
  for (const Sample& s : sink.rows) {
    EXPECT_NEAR(s.voltage_right_V, signal_value(sc.input_right, s.time_s), 1e-12);
  }
}

std::vector<Scenario> balance_scenarios() {
  std::vector<Scenario> all;
  Scenario base = make_scenario(paper_trapezoid(), paper_trapezoid());
  all.push_back(base);
  Scenario s = base;
  s.robot.motor.inductance = 0.66e-3;  // stiff
  all.push_back(s);
  s = base;
  s.robot.dynamics = DynamicsModel::per_wheel;
  s.input_left = ConstantSignal{0.0};
  all.push_back(s);
  s = base;  // nonlinear: Coriolis with d != 0, one motor, payload
  s.robot.chassis_com_offset = 0.05;
  s.robot.payload_mass = 10.0;
  s.robot.payload_offset = -0.1;
  s.input_left = ConstantSignal{3.0};
  s.robot.motor.inductance = 2e-3;
  all.push_back(s);
  s = base;  // a motor with K_t != K_e and a gear
  s.robot.motor.torque_constant = 0.02;
  s.robot.motor.back_emf_constant = 0.025;
  s.robot.motor.rotor_inertia = 0.0713 / (38.3 * 38.3);
  s.robot.motor.viscous_friction = 0.035 / (38.3 * 38.3);
  s.robot.gear_ratio = 38.3;
  all.push_back(s);
  return all;
}

// E = E_copper + E_friction + E_mismatch + dE_kinetic + dE_magnetic (docs/models.md section 5).
TEST(SimulateBalance, EnergyBalanceClosesForVariedRobots) {
  for (const Scenario& s : balance_scenarios()) {
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok());
    // 1e-8 of the energy drawn: the quadratures carry the same rtol as the motion.
    EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-8 * r.energy.drawn_J)
        << "residual " << r.energy.balance_residual_J << " of drawn " << r.energy.drawn_J;
    EXPECT_GT(r.energy.drawn_J, 0.0);
    EXPECT_NEAR(r.energy.drawn_J - r.energy.returned_J, r.energy.net_J, 1e-9 * r.energy.drawn_J);
    EXPECT_GE(r.energy.returned_J, 0.0);
  }
}

TEST(SimulateBalance, RegenerationDuringDeceleration) {
  CollectSink sink;
  const SimulationResult r = simulate(make_scenario(paper_trapezoid(), paper_trapezoid()), &sink);
  ASSERT_TRUE(r.ok());
  double min_power = 0.0;
  for (const Sample& s : sink.rows) {
    if (s.time_s > 7.0) min_power = std::min(min_power, s.power_W);
  }
  EXPECT_LT(min_power, 0.0);
  EXPECT_GT(r.energy.returned_J, 0.0);
  EXPECT_NEAR(r.peak.regen_power_W, -min_power, 1e-6 * r.peak.regen_power_W);
}

TEST(SimulateSymmetry, EqualInputsKeepTheHeading) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  s.robot.chassis_com_offset = 0.03;
  s.initial.heading = 0.7;
  CollectSink sink;
  ASSERT_TRUE(simulate(s, &sink).ok());
  for (const Sample& row : sink.rows) {
    // Exactly: both wheels follow bit-identical equations.
    EXPECT_EQ(row.wheel_speed_right_radps, row.wheel_speed_left_radps);
    EXPECT_EQ(row.heading_rad, 0.7);
  }
  const Sample& end = sink.rows.back();
  EXPECT_NEAR(end.y_m / end.x_m, std::tan(0.7), 1e-12);
}

TEST(SimulateSymmetry, SwappingSidesMirrorsTheMotion) {
  Scenario a = make_scenario(paper_trapezoid(), ConstantSignal{4.0});
  a.robot.chassis_com_offset = 0.04;
  a.robot.motor.inductance = 1e-3;
  Scenario b = a;
  std::swap(b.input_right, b.input_left);
  CollectSink sa, sb;
  ASSERT_TRUE(simulate(a, &sa).ok());
  ASSERT_TRUE(simulate(b, &sb).ok());
  ASSERT_EQ(sa.rows.size(), sb.rows.size());
  for (std::size_t k = 0; k < sa.rows.size(); ++k) {
    // The mirrored run takes other steps, so agreement is to the integration tolerance.
    EXPECT_NEAR(sa.rows[k].x_m, sb.rows[k].x_m, 1e-7);
    EXPECT_NEAR(sa.rows[k].y_m, -sb.rows[k].y_m, 1e-7);
    EXPECT_NEAR(sa.rows[k].heading_rad, -sb.rows[k].heading_rad, 1e-7);
    EXPECT_NEAR(sa.rows[k].wheel_speed_right_radps, sb.rows[k].wheel_speed_left_radps, 1e-6);
  }
}

// One motor on the per-wheel model: the left wheel never moves, so the centre stays exactly b from
// the left wheel's contact point (0, b).
TEST(SimulateCircle, PerWheelOneMotorDescribesCircleOfRadiusB) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{0.0});
  s.robot.dynamics = DynamicsModel::per_wheel;
  CollectSink sink;
  ASSERT_TRUE(simulate(s, &sink).ok());
  const double b = 0.165;
  for (const Sample& row : sink.rows) {
    EXPECT_EQ(row.wheel_speed_left_radps, 0.0);
    // x, y are integrated to rtol 1e-8 of a path of ~80 m: 1e-6 m
    EXPECT_NEAR(std::hypot(row.x_m, row.y_m - b), b, 1e-6);
  }
  EXPECT_GT(sink.rows.back().heading_rad, 2.0 * M_PI);  // more than one turn
}

TEST(SimulateStiff, SmallInductanceDoesNotCrawl) {
  // a centre-of-mass offset makes the dynamics nonlinear (k != 0), so `auto` integrates (the linear
  // case has the exact solution, docs/exact.md)
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  s.robot.chassis_com_offset = 0.02;
  const SimulationResult r0 = simulate(s);
  ASSERT_TRUE(r0.ok());
  for (double L : {0.66e-3, 1e-4, 1e-6, 1e-9}) {
    Scenario stiff = s;
    stiff.robot.motor.inductance = L;
    const SimulationResult r = simulate(stiff);
    ASSERT_TRUE(r.ok()) << L;
    // auto: within 25x the steps of L = 0 (an explicit method at L = 1e-9 would need ~1e10)
    EXPECT_LT(r.solver.stats.steps, 25 * r0.solver.stats.steps) << L;
    // and the inductance changes the energy only slightly (the paper's reason to neglect it)
    EXPECT_NEAR(r.energy.net_J, r0.energy.net_J, 1e-2 * r0.energy.net_J) << L;
    stiff.simulation.method = IntegratorMethod::rosenbrock4;  // the stiff method proper
    EXPECT_LT(simulate(stiff).solver.stats.steps, 5 * r0.solver.stats.steps) << L;
  }
}

TEST(SimulateStiff, AutomaticMethodFollowsTheStiffness) {
  RobotParams p = testing::p3dx();
  EXPECT_EQ(resolve_method(IntegratorMethod::automatic, p, 10.0), IntegratorMethod::dopri5);
  p.motor.inductance = 0.66e-3;  // 10 s R / (3.3 L) = 3,214 explicit steps: dopri5 is cheaper
  EXPECT_EQ(resolve_method(IntegratorMethod::automatic, p, 10.0), IntegratorMethod::dopri5);
  EXPECT_EQ(resolve_method(IntegratorMethod::automatic, p, 100.0), IntegratorMethod::rosenbrock4);
  p.motor.inductance = 1e-6;
  EXPECT_EQ(resolve_method(IntegratorMethod::automatic, p, 10.0), IntegratorMethod::rosenbrock4);
  EXPECT_EQ(resolve_method(IntegratorMethod::dopri5, p, 10.0), IntegratorMethod::dopri5);
}

TEST(SimulateFailure, NonFiniteStateIsReportedNotWritten) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0});
  s.robot.motor.rotor_inertia = 0.0;
  s.robot.wheel_mass = 0.0;
  s.robot.chassis_mass = 0.0;  // no inertia at all: w' = tau / 0
  CollectSink sink;
  const SimulationResult r = simulate(s, &sink);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.failure_cause.empty());
  for (const Sample& row : sink.rows) {
    EXPECT_TRUE(std::isfinite(row.wheel_speed_right_radps));
    EXPECT_TRUE(std::isfinite(row.energy_J));
  }
}

}  // namespace
}  // namespace ddmr
