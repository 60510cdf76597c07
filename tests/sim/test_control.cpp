// Speed control of the full model along a velocity profile: feedforward alone tracks exactly what
// it can, the default PI gains place the closed loop's double pole where their formula says, the
// paper's case tracks within a stated bound, and saturation is reported.
#include "ddmr/sim/control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::p3dx;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Scenario motion_scenario(const MotionProfile& p, double duration) {
  Scenario s;
  s.robot = p3dx();
  s.motion = MotionSpec{p, std::nullopt, {}};
  s.simulation.duration = duration;
  return s;
}

MotionProfile straight_trapezoid(double distance, double duration, double fraction) {
  TrapezoidRequest q;
  q.target = distance;
  q.duration = duration;
  q.accel_fraction = fraction;
  q.max_speed = kNaN;
  q.max_accel = kNaN;
  return make_trapezoid_motion(q);
}

TEST(Feedforward, AloneTracksATrapezoidExactlyWithoutInductance) {
  // With L = 0 the current is algebraic, so the mixed model's voltage (which jumps at the
  // profile's corners) makes the forward model follow the profile exactly: only integration
  // error remains, ~rtol times the speed.
  Scenario s = motion_scenario(straight_trapezoid(2.0, 4.0, 0.25), 4.0);
  s.control.kp = 0.0;
  s.control.ki = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_TRUE(r.tracking.has_value());
  const TrackingReport& t = *r.tracking;
  ASSERT_GT(t.peak_reference_wheel_speed_radps, 6.0);
  EXPECT_FALSE(t.saturated());
  EXPECT_LT(t.max_wheel_speed_error_radps, 1e-6 * t.peak_reference_wheel_speed_radps);
  EXPECT_LT(t.final_position_error_m, 1e-6 * 2.0);
  EXPECT_EQ(t.kp, 0.0);
}

TEST(Feedforward, AloneTracksASmoothProfileWithInductance) {
  // With L > 0 the feedforward needs di/dt, which exists for a C2 spline profile; a trapezoid's
  // corners would need voltage impulses. Turning and changing speed, planar, d != 0.
  TableMotion tab;
  tab.columns = TableColumns::speed_yaw_rate;
  tab.first = make_cubic_spline({0.0, 1.0, 2.0, 3.0, 4.0}, {0.0, 0.4, 0.6, 0.3, 0.0});
  tab.second = make_cubic_spline({0.0, 1.0, 2.0, 3.0, 4.0}, {0.0, 0.5, -0.3, 0.2, 0.0});
  Scenario s = motion_scenario(tab, 4.0);
  s.robot.motor.inductance = 0.66e-3;
  s.robot.chassis_com_offset = 0.05;
  s.control.kp = 0.0;
  s.control.ki = 0.0;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const TrackingReport& t = *r.tracking;
  EXPECT_FALSE(t.saturated());
  EXPECT_LT(t.max_wheel_speed_error_radps, 1e-6 * t.peak_reference_wheel_speed_radps);
}

TEST(SpeedControl, DefaultGainsPlaceADoublePoleAndRemoveAnInitialError) {
  // Reference: constant speed v0 from t = 0 while the robot starts at rest. Straight, L = 0,
  // d irrelevant (equal wheels): the error obeys J e'' + 2 lambda J e' + lambda^2 J e = 0 with
  // e(0) = e0, e'(0) = -2 lambda e0 (the P part acts at once), so e = e0 (1 - lambda t) e^(-lambda t).
  const RobotParams p = p3dx();
  const DriveModel c = make_drive_model(p);
  const SpeedControl ctl = default_speed_control(c, 12.0);
  const double Jeq = c.Jd + c.m * c.r * c.r / 2.0;
  const double damping = c.Kt * c.Ke / c.R + c.Bm;
  const double lambda = ctl.ki * c.Kt / (c.R * Jeq);  // ki = lambda^2 J R / K_t' ...
  const double lam = std::sqrt(lambda);
  // ... and kp = (2 lambda J - damping) R / K_t' with lambda = 10 / tau_open
  EXPECT_NEAR(lam, 10.0 * damping / Jeq, 1e-9 * lam);
  EXPECT_NEAR(ctl.kp, (2.0 * lam * Jeq - damping) * c.R / c.Kt, 1e-12 * ctl.kp);
  // keep the first voltage, V_ff + kp e0, below the supply
  const double w0 = 0.5 * (12.0 / (c.Ke + c.R * c.Bm / c.Kt + ctl.kp));
  const double v0 = w0 * c.r;
  TableMotion tab;
  tab.columns = TableColumns::speed_yaw_rate;
  tab.first = make_cubic_spline({0.0, 5.0}, {v0, v0});
  tab.second = make_cubic_spline({0.0, 5.0}, {0.0, 0.0});
  Scenario s = motion_scenario(tab, 5.0 / lam);
  s.simulation.output_interval = 0.01 / lam;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_FALSE(r.tracking->saturated());
  ASSERT_GT(rows.rows.size(), 400u);
  double worst = 0.0;
  for (const Sample& row : rows.rows) {
    const double t = row.time_s;
    const double e = w0 - row.wheel_speed_right_radps;
    worst = std::max(worst, std::abs(e - w0 * (1.0 - lam * t) * std::exp(-lam * t)));
  }
  // integration error only (rtol 1e-8 on states of size w0)
  EXPECT_LT(worst, 1e-6 * w0);
  EXPECT_NEAR(r.tracking->max_wheel_speed_error_radps, w0, 1e-9 * w0);
}

TEST(SpeedControl, PaperCaseTracksWithinBound) {
  // 2 m in 4 s, a quarter of it accelerating, default gains: the feedforward is exact and the PI
  // corrects integration error only; bound 1e-5 of the top speed, well above rtol 1e-8.
  const SimulationResult r = simulate(motion_scenario(straight_trapezoid(2.0, 4.0, 0.25), 4.0));
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const TrackingReport& t = *r.tracking;
  EXPECT_FALSE(t.saturated());
  EXPECT_LT(t.max_wheel_speed_error_radps, 1e-5 * t.peak_reference_wheel_speed_radps);
  EXPECT_LT(t.rms_wheel_speed_error_radps, t.max_wheel_speed_error_radps + 1e-300);
  EXPECT_LT(t.final_position_error_m, 1e-6);
  EXPECT_NEAR(r.final.x_m, 2.0, 1e-6);
  EXPECT_GT(t.kp, 0.0);
  EXPECT_GT(t.ki, 0.0);
}

TEST(SpeedControl, UnreachableProfileIsReportedAsSaturated) {
  // 20 m in 4 s needs ~6.7 m/s; at 12 V the P3-DX tops out near 12 / K_e' * r ~ 1.3 m/s
  const SimulationResult r = simulate(motion_scenario(straight_trapezoid(20.0, 4.0, 0.25), 4.0));
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const TrackingReport& t = *r.tracking;
  EXPECT_TRUE(t.saturated());
  EXPECT_GT(t.saturated_time_s, 2.0);
  EXPECT_GT(t.final_position_error_m, 10.0);
  EXPECT_LE(r.peak.current_A, 12.0 / p3dx().motor.resistance * (1.0 + 1e-9));
}

TEST(SpeedControl, SupplyVoltageBoundsTheAppliedVoltage) {
  Scenario s = motion_scenario(straight_trapezoid(3.0, 4.0, 0.25), 4.0);
  s.supply.voltage = 6.0;
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_TRUE(r.tracking->saturated());
  double vmax = 0.0;
  for (const Sample& row : rows.rows)
    vmax = std::max({vmax, std::abs(row.voltage_right_V), std::abs(row.voltage_left_V)});
  EXPECT_LE(vmax, 6.0);
  EXPECT_GT(vmax, 5.999);
}

TEST(SpeedControl, AntiWindupLetsTheRobotRecoverAfterSaturation) {
  // 0.8 m/s reached in 0.1 s needs far more than 12 V; the cruise speed itself is reachable
  // (K_e' w + R B_m' w / K_t' ~ 7.5 V). While saturated the integral is frozen, so once the robot
  // catches up it settles on the reference instead of overshooting by a wound-up integral.
  TrapezoidRequest q;
  q.target = 4.0;
  q.duration = kNaN;
  q.accel_fraction = kNaN;
  q.max_speed = 0.8;
  q.max_accel = 8.0;
  const TrapezoidMotion m = make_trapezoid_motion(q);
  Scenario s = motion_scenario(m, 3.0);
  CollectSink rows;
  const SimulationResult r = simulate(s, &rows);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_TRUE(r.tracking->saturated());
  const double w_ref = 0.8 / p3dx().wheel_radius;
  double overshoot = 0.0, final_error = 0.0;
  for (const Sample& row : rows.rows) {
    overshoot = std::max(overshoot, row.wheel_speed_right_radps - w_ref);
    final_error = std::abs(w_ref - row.wheel_speed_right_radps);
  }
  EXPECT_LT(overshoot, 0.02 * w_ref);
  EXPECT_LT(final_error, 1e-6 * w_ref);
}

TEST(SpeedControl, OnASegmentTheReferenceAtItsEndIsItsLeftLimit) {
  // A trapezoid's corner at t_a = 1 s: the acceleration jumps from 0.5 m/s^2 to 0 there. While
  // the integrator is on the segment (0, 1) the step that lands on 1 must see the accelerating
  // phase (the left limit), as a voltage input's frozen piece does; on (1, 3) the cruise.
  const MotionProfile p = straight_trapezoid(1.5, 4.0, 0.25);  // t_a = 1 s, v = 0.5 m/s
  const DriveModel c = make_drive_model(p3dx());
  ControlledDriveSystem sys(c, p, default_speed_control(c, 12.0));
  const ControlledStateArray x{};
  sys.set_segment(0.0, 1.0);
  const WheelMotion left = sys.reference(x, 1.0);
  const WheelMotion exact_left = wheel_motion(p, std::nextafter(1.0, 0.0), c.r, c.b);
  EXPECT_EQ(left.a_right, exact_left.a_right);
  EXPECT_GT(left.a_right, 0.0);  // still accelerating
  sys.set_segment(1.0, 3.0);
  EXPECT_EQ(sys.reference(x, 1.0).a_right, 0.0);  // the cruise from the corner on
  // the step counts of that trapezoid: without the left limit dopri5 refused 161 steps of 402
  // while stepping onto its three corners; with it the refusals are the error control's own
  Scenario s = motion_scenario(straight_trapezoid(1.0, 3.0, 1.0 / 3.0), 3.0);
  s.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  EXPECT_LT(r.solver.stats.rejected_steps, r.solver.stats.steps / 2);
}

}  // namespace
}  // namespace ddmr
