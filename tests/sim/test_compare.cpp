// Three energy models side by side: closed forms of a trapezoidal move (rest-to-rest energy equals
// the copper loss without friction; cruise power with friction), both protocols on the paper's
// case, and the regeneration conventions of every model.
#include "ddmr/sim/compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::make_scenario;
using testing::p3dx;
using testing::paper_trapezoid;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class CollectRows : public CompareSink {
 public:
  void on_row(const CompareRow& r) override { rows.push_back(r); }
  std::vector<CompareRow> rows;
};

Scenario trapezoid_move(const RobotParams& robot, double distance, double duration,
                        double fraction) {
  TrapezoidRequest q;
  q.target = distance;
  q.duration = duration;
  q.accel_fraction = fraction;
  q.max_speed = kNaN;
  q.max_accel = kNaN;
  Scenario s;
  s.robot = robot;
  s.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
  s.simulation.duration = duration;
  return s;
}

/// The inertia one wheel sees on a straight line, from the parameters (not the model's matrices):
/// kinetic energy (m r^2 + 2 I_w + 2 n^2 J_m) w^2 / 2 shared by two wheels.
double straight_inertia_per_wheel(const RobotParams& p) {
  const double r = p.wheel_radius, n = p.gear_ratio;
  return 0.5 * total_mass(p) * r * r + derived_wheel_inertia(p) + n * n * p.motor.rotor_inertia;
}

TEST(CompareClosedForm, RestToRestWithoutFrictionCostsExactlyTheCopperLoss) {
  // B_m = 0, L = 0, K_e = K_t: the kinetic energy given while accelerating comes back while
  // decelerating, so E_net = copper loss = 2 wheels * R i^2 * 2 t_a, with i = J_eq a / K_t'.
  RobotParams p = p3dx();
  p.motor.viscous_friction = 0.0;
  p.motor.inductance = 0.0;
  p.motor.back_emf_constant = p.motor.torque_constant;
  const double D = 2.0, T = 4.0, f = 0.25;
  const Scenario s = trapezoid_move(p, D, T, f);
  const CompareResult r = compare_models(s);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  const double ta = f * T, V = D / (T - ta), A = V / ta;
  const double i = straight_inertia_per_wheel(p) * (A / p.wheel_radius) /
                   (p.gear_ratio * p.motor.torque_constant);
  const double copper = 2.0 * p.motor.resistance * i * i * 2.0 * ta;
  ASSERT_GT(copper, 1.0);
  // mixed: the quadrature is exact here (piecewise constant current, linear speed, corners as
  // nodes), so only rounding remains
  EXPECT_NEAR(r.mixed_model.net_J, copper, 1e-9 * copper);
  // full: speed-controlled forward run, tracking error ~1e-8 relative
  EXPECT_NEAR(r.full_model.net_J, copper, 1e-6 * copper);
  EXPECT_NEAR(r.full.energy.copper_loss_J, copper, 1e-6 * copper);
  // the motor model sees only the rotor: (J_m' a)^2 R / K_t'^2 over the same time
  const double im = p.gear_ratio * p.gear_ratio * p.motor.rotor_inertia * (A / p.wheel_radius) /
                    (p.gear_ratio * p.motor.torque_constant);
  EXPECT_NEAR(r.motor_model.net_J, 2.0 * p.motor.resistance * im * im * 2.0 * ta,
              1e-9 * copper);
  // the kinetic energy returned while decelerating: drawn - net
  EXPECT_GT(r.mixed_model.returned_J, 0.0);
  EXPECT_NEAR(r.mixed_model.returned_J, r.full_model.returned_J, 1e-5 * r.mixed_model.returned_J);
}

TEST(CompareClosedForm, CruisePowerIsCopperPlusBackEmfOfTheFrictionCurrent) {
  // at cruise both models need i = B_m' w / K_t', so P = 2 (R i^2 + K_e' w i)
  const RobotParams p = p3dx();
  const double D = 2.0, T = 4.0, f = 0.25;
  Scenario s = trapezoid_move(p, D, T, f);
  CollectRows rows;
  const CompareResult r = compare_models(s, &rows);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  const double n = p.gear_ratio;
  const double w = D / (T - f * T) / p.wheel_radius;
  const double Bm = n * n * p.motor.viscous_friction, Kt = n * p.motor.torque_constant;
  const double Ke = n * p.motor.back_emf_constant;
  const double i = Bm * w / Kt;
  const double P = 2.0 * (p.motor.resistance * i * i + Ke * w * i);
  ASSERT_GT(P, 1.0);
  // The full model follows the profile under PI control: a wheel-speed error e moves its
  // current by about (k_p + K_e') e / R, and its bus power by 2 (V + R i) times that. Bound e by
  // the run's reported worst tracking error (~3e-7 rad/s, integration error amplified by the loop).
  ASSERT_TRUE(r.full.tracking.has_value());
  const TrackingReport& tr = *r.full.tracking;
  // (The closed form of the loop, which `auto` runs here, tracks exactly: its reported error is
  // 0, and what is left is its rounding, ~1e-13 of i from i = (u - K_e' w) / R with K_e' w >> R i:
  // a floor of 1e-12 of i and of P.)
  const double tol_i =
      (tr.kp + Ke) / p.motor.resistance * tr.max_wheel_speed_error_radps + 1e-12 * i;
  const double V = p.motor.resistance * i + Ke * w;
  const double tol_P = 2.0 * tol_i * (V + p.motor.resistance * i) + 1e-12 * P;
  ASSERT_LT(tol_i, 1e-4 * i);  // the bound itself is tight enough to mean something
  int checked = 0;
  for (const CompareRow& row : rows.rows) {
    if (row.time_s < 1.2 || row.time_s > 2.8) continue;  // inside the cruise
    ++checked;
    EXPECT_NEAR(row.mixed.power_right() + row.mixed.power_left(), P, 1e-12 * P);
    EXPECT_NEAR(row.motor.power_right() + row.motor.power_left(), P, 1e-12 * P);
    EXPECT_NEAR(row.full.power_right() + row.full.power_left(), P, tol_P);
    EXPECT_NEAR(row.full.current_right, i, tol_i);
  }
  EXPECT_GT(checked, 1500);
}

TEST(CompareVoltageDriven, PaperTrapezoidMixedEqualsFullAndMotorIsLowerWhileAccelerating) {
  const Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  CollectRows rows;
  const CompareResult r = compare_models(s, &rows);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  EXPECT_EQ(r.protocol, CompareProtocol::voltage_driven);
  EXPECT_LT(r.max_mixed_power_error_relative, 1e-6);
  // the mixed model's energy is a quadrature over 1 ms rows of a smooth power: trapezoid error
  // ~ T dt^2 max|P''| / 12, far below 1e-5 relative here
  EXPECT_NEAR(r.mixed_model.net_J, r.full_model.net_J, 1e-5 * r.full_model.net_J);
  EXPECT_NEAR(r.full_model.net_J, 78.47538, 1e-4);
  // the paper's Fig. 12: the motor model ignores the robot's inertia
  EXPECT_LT(r.motor_model.acceleration_J, r.mixed_model.acceleration_J);
  EXPECT_LT(r.motor_model.acceleration_J, r.full_model.acceleration_J);
  EXPECT_LT(r.motor_model.net_J, r.full_model.net_J);
  // the acceleration phase (mean wheel acceleration above 0.1 % of its peak) outlasts the 3 s
  // voltage ramp by a few mechanical time constants (~0.1 s) and ends well before the fall at 7 s
  EXPECT_GT(r.acceleration_end_s, 3.0);
  EXPECT_LT(r.acceleration_end_s, 4.5);
  // rows: one per ms, the last one's energies are the summaries
  ASSERT_EQ(rows.rows.size(), 10001u);
  EXPECT_EQ(r.rows, 10001u);
  EXPECT_NEAR(rows.rows.back().energy_mixed_J, r.mixed_model.net_J, 1e-12);
  EXPECT_NEAR(rows.rows.back().energy_full_J, r.full_model.net_J, 1e-9);
  // regeneration: power negative while the voltages fall, energy returned
  EXPECT_GT(r.full_model.returned_J, 1.0);
  int negative = 0;
  for (const CompareRow& row : rows.rows)
    if (row.time_s > 7.5 && row.full.power_right() + row.full.power_left() < 0.0) ++negative;
  EXPECT_GT(negative, 1000);
}

TEST(CompareProfileDriven, PaperMoveMixedEqualsFullUnderSpeedControl) {
  const Scenario s = trapezoid_move(p3dx(), 2.0, 4.0, 0.25);
  const CompareResult r = compare_models(s);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  EXPECT_EQ(r.protocol, CompareProtocol::profile_driven);
  ASSERT_TRUE(r.full.tracking.has_value());
  // the controller tracks to ~1e-8, and the mixed model is the same physics
  EXPECT_NEAR(r.mixed_model.net_J, r.full_model.net_J, 1e-6 * r.full_model.net_J);
  EXPECT_NEAR(r.mixed_model.drawn_J, r.full_model.drawn_J, 1e-5 * r.full_model.drawn_J);
  EXPECT_LT(r.motor_model.net_J, 0.95 * r.mixed_model.net_J);
  EXPECT_NEAR(r.acceleration_end_s, 1.0, 1e-3);
  EXPECT_LT(r.motor_model.acceleration_J, r.mixed_model.acceleration_J);
}

/// The P3-DX with the power train of examples/p3dx_power_train.toml (without its battery).
RobotParams p3dx_power_train() {
  RobotParams p = p3dx();
  p.motor.viscous_friction = 0.0035;
  p.motor.coulomb_friction = 0.29;
  p.motor.static_friction = 0.35;
  p.gear_efficiency = 0.9;
  p.gear_backdrive_efficiency = 0.85;
  p.rolling_resistance = 0.015;
  p.load_share = 0.85;
  p.driver.resistance = 0.1;
  p.electronics_power = 5.0;
  return p;
}

TEST(CompareProfileDriven, WithThePowerTrainMixedEqualsFullToTheTrackingError) {
  // Issue: the mixed model was the paper's without the power train (-88 % on a geared robot).
  // Now the inverse of the same laws: it sees the reference, the full model the motion that
  // follows it, so they may differ by the relative tracking error; slopes turn with the heading.
  for (const double slope : {0.0, 0.06}) {
    SCOPED_TRACE(slope);
    RobotParams robot = p3dx_power_train();
    robot.terrain.slope = slope;
    robot.terrain.slope_heading = 0.4;
    const Scenario s = trapezoid_move(robot, 2.0, 4.0, 0.25);
    const CompareResult r = compare_models(s);
    ASSERT_TRUE(r.ok()) << r.full.failure_cause;
    ASSERT_TRUE(r.full.tracking.has_value());
    ASSERT_FALSE(r.profile_beyond_supply());
    const TrackingReport& t = *r.full.tracking;
    const double rel = t.max_wheel_speed_error_radps / t.peak_reference_wheel_speed_radps;
    ASSERT_LT(rel, 0.01);
    EXPECT_NEAR(r.mixed_model.net_J, r.full_model.net_J, 2.0 * rel * r.full_model.net_J);
    EXPECT_NEAR(r.mixed_model.drawn_J, r.full_model.drawn_J, 2.0 * rel * r.full_model.drawn_J);
    // the friction and the gear are in the motor model too; only the body's inertia is not
    EXPECT_LT(r.motor_model.net_J, r.mixed_model.net_J);
    EXPECT_GT(r.motor_model.net_J, 0.5 * r.mixed_model.net_J);
  }
}

TEST(CompareBattery, ATriangularTrapezoidCostsThePackAlikeInBothModels) {
  // a triangular trapezoid (accel_fraction 0.5) lists its two inner corners at one time, 2 s
  // (append_motion_breakpoints gives 2, 2, 4), also a row time here (rows every 0.25 s): the
  // comparison keeps one node there (corners made unique, a node at the time of the last adds
  // nothing to the pack), and the pack's state stays finite
  Scenario s = trapezoid_move(p3dx(), 2.0, 4.0, 0.5);
  s.simulation.output_interval = 0.25;
  BatteryParams b;
  b.capacity_Ah = 7.2;
  b.ocv_full = 12.7;
  b.ocv_empty = 11.8;
  b.resistance = 0.02;
  b.rc = {RcPair{0.015, 2000.0}};
  s.battery = b;
  const CompareResult r = compare_models(s);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  ASSERT_TRUE(r.mixed_model.pack && r.full_model.pack);
  EXPECT_TRUE(std::isfinite(r.mixed_model.pack->chemical_J));
  EXPECT_TRUE(std::isfinite(r.mixed_model.pack->soc_final));
  // the same motion through the same pack; on rows 0.25 s apart the mixed model's trapezoid rule
  // is coarse (its energy is a quadrature over the nodes): a few per cent
  EXPECT_NEAR(r.mixed_model.pack->chemical_J, r.full_model.pack->chemical_J,
              0.05 * r.full_model.pack->chemical_J);
}

TEST(CompareRegeneration, SourceEnergyCreditsItsShareOfTheReturnedEnergy) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  s.supply.regen_efficiency = 0.3;
  s.simulation.output_interval = 0.01;
  const CompareResult r = compare_models(s);
  ASSERT_TRUE(r.ok());
  for (const ModelEnergy* m : {&r.full_model, &r.mixed_model, &r.motor_model}) {
    EXPECT_NEAR(m->returned_J, m->drawn_J - m->net_J, 1e-9 * m->drawn_J);
    EXPECT_NEAR(m->source_J, m->drawn_J - 0.3 * m->returned_J, 1e-9 * m->drawn_J);
    EXPECT_GT(m->returned_J, 0.0);
    EXPECT_GT(m->source_J, m->net_J);
    EXPECT_LT(m->source_J, m->drawn_J);
  }
}

TEST(CompareProfileDriven, RotationInPlaceCostsMoreWithTheMixedModel) {
  TrapezoidRequest q;
  q.path = PathKind::rotate;
  q.target = M_PI;
  q.duration = 3.0;
  q.accel_fraction = 0.3;
  q.max_speed = kNaN;
  q.max_accel = kNaN;
  Scenario s;
  s.robot = p3dx();
  s.motion = MotionSpec{make_trapezoid_motion(q), q, {}};
  s.simulation.duration = 3.0;
  const CompareResult r = compare_models(s);
  ASSERT_TRUE(r.ok()) << r.full.failure_cause;
  EXPECT_NEAR(r.full.final.heading_rad, M_PI, 1e-6);
  EXPECT_NEAR(r.full.final.x_m, 0.0, 1e-9);
  EXPECT_NEAR(r.mixed_model.net_J, r.full_model.net_J, 1e-6 * r.full_model.net_J);
  EXPECT_GT(r.mixed_model.net_J, r.motor_model.net_J);
}

}  // namespace
}  // namespace ddmr
