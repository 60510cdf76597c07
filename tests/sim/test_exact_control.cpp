// The exact path under speed control (src/sim/exact_control.cpp, docs/exact.md "Speed control")
// against the ODE path (dopri5, rtol 1e-10), every field of the result on several scenarios; what
// it declines and why; a saturated run declines and simulate() still gives the ODE's answer.
#include "ddmr/sim/exact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "ddmr/inputs/follower.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/inputs/path.hpp"
#include "ddmr/inputs/speed_plan.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

// Every allocation of this test program is counted, so that a test can check that the summary-only
// path allocates nothing once its reused buffers have grown (as tests/sim/test_exact.cpp).
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// GCC 12 flags free() on memory from the replaced operator new (which is malloc): not a mismatch.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::p3dx;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TrapezoidRequest move(PathKind path, double target, double duration, double fraction,
                      double radius = 0.0, double start = 0.0) {
  TrapezoidRequest q;
  q.path = path;
  q.target = target;
  q.radius = radius;
  q.duration = duration;
  q.accel_fraction = fraction;
  q.max_speed = kNaN;
  q.max_accel = kNaN;
  q.start_time = start;
  return q;
}

Scenario motion_scenario(const MotionProfile& p, double duration) {
  Scenario s;
  s.robot = p3dx();
  s.motion = MotionSpec{p, std::nullopt, {}};
  s.simulation.duration = duration;
  return s;
}

/// The 3-s trapezoid: 1 m straight, a third of the time accelerating.
Scenario straight_trapezoid() {
  return motion_scenario(make_trapezoid_motion(move(PathKind::straight, 1.0, 3.0, 0.3333333333)),
                         3.0);
}

struct Case {
  std::string name;
  Scenario scenario;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  out.push_back({"straight_trapezoid", straight_trapezoid()});
  {
    // an arc of radius 0.8 m with a rest before it and after it, from a non-zero pose
    Scenario s =
        motion_scenario(make_trapezoid_motion(move(PathKind::arc, 1.5, 3.0, 0.25, 0.8, 0.5)), 4.0);
    s.initial.x = 0.3;
    s.initial.y = -0.2;
    s.initial.heading = 0.4;
    out.push_back({"arc_turning", s});
  }
  {
    // a sequence: straight, rotate in place, straight back; the electronics load on the bus
    Scenario s =
        motion_scenario(make_sequence_motion({move(PathKind::straight, 0.8, 2.0, 0.3),
                                              move(PathKind::rotate, -1.6, 1.5, 0.4, 0.0, 0.2),
                                              move(PathKind::straight, 0.5, 1.5, 0.25, 0.0, 0.1)}),
                        5.5);
    s.robot.electronics_power = 4.0;
    out.push_back({"sequence_rotate", s});
  }
  {
    // per-wheel dynamics on an arc, with a chassis offset (linear per wheel); the driver's
    // resistance and K_e != K_t, so that the driver loss and the conversion mismatch are booked
    Scenario s =
        motion_scenario(make_trapezoid_motion(move(PathKind::arc, 1.2, 3.0, 0.3, -1.1)), 3.5);
    s.robot.dynamics = DynamicsModel::per_wheel;
    s.robot.chassis_com_offset = 0.05;
    s.robot.driver.resistance = 0.2;
    s.robot.motor.back_emf_constant *= 1.05;
    out.push_back({"per_wheel_arc_driver_mismatch", s});
  }
  {
    // a heavier payload (centred), straight, braking returns power to the bus; no regeneration:
    // the brake resistor takes it
    Scenario s = straight_trapezoid();
    s.robot.payload_mass = 15.0;
    s.robot.driver.regeneration = false;
    out.push_back({"payload_brake_resistor", s});
  }
  {
    // gains set by the user (lower k_p, higher k_i: complex closed-loop poles)
    Scenario s =
        motion_scenario(make_trapezoid_motion(move(PathKind::arc, 1.0, 2.5, 0.3, 0.6)), 3.0);
    s.control.kp = 0.5;
    s.control.ki = 60.0;
    s.supply.regen_efficiency = 0.4;
    out.push_back({"user_gains_arc", s});
  }
  return out;
}

// Tolerances: the ODE's own error at rtol 1e-10, measured against dopri5 at rtol 1e-12 on these
// cases: ~1.5e-10 of the energy drawn on the integrals of smooth functions (net, per motor,
// copper, friction), up to 3e-9 on drawn and returned (the ODE integrates max(P, 0) across the
// sign changes of P with its step; docs/exact.md measures the same on the open loop), ~1e-11 m on
// the position, ~1e-11 rad/s and A on the final state, and its sampled peaks below the true
// maxima by up to 5e-8 of the peak (a peak at a corner between its steps). Each bound below is
// that measured error times ~10.
constexpr double kSmooth = 2e-9;  // of drawn: net, right, left, copper, friction, source w/o sign
constexpr double kSigned = 3e-8;  // of drawn: drawn, returned (bus and per motor), brake, source
constexpr double kPose = 1e-10;   // m, rad
constexpr double kState = 1e-9;   // rad/s, A at the end (the robot is at rest there)
// exact >= ODE up to this share of the peak: the ODE's currents carry its speed error times the
// loop's gain, (k_p + K_e') e / R ~ 3e-9 rad/s x 10 V s/rad / 0.7 ohm ~ 4e-8 A (2e-8 of the peak)
constexpr double kPeakBelow = 1e-7;
constexpr double kPeakAbove = 1e-6;  // exact - ODE <= this share: the ODE's sampling

SimulationResult ode(Scenario s, double rtol = 1e-10, double atol = 1e-12) {
  s.simulation.method = IntegratorMethod::dopri5;
  s.simulation.rtol = rtol;
  s.simulation.atol = atol;
  return simulate(s);
}

void expect_peak(const char* what, double exact, double ode_value) {
  EXPECT_GE(exact, ode_value - kPeakBelow * std::abs(ode_value)) << what;
  EXPECT_LE(exact, ode_value + kPeakAbove * std::abs(ode_value)) << what;
}

TEST(ExactControl, EveryFieldMatchesTheOde) {
  for (const Case& k : cases()) {
    SCOPED_TRACE(k.name);
    ASSERT_TRUE(exact_applicable(k.scenario)) << exact_not_applicable_reason(k.scenario);
    const std::optional<SimulationResult> ex = simulate_exact(k.scenario);
    ASSERT_TRUE(ex.has_value());
    ASSERT_TRUE(ex->ok()) << ex->failure_cause;
    EXPECT_TRUE(ex->solver.exact);
    const SimulationResult od = ode(k.scenario);
    ASSERT_TRUE(od.ok()) << od.failure_cause;
    const EnergySummary &a = ex->energy, &b = od.energy;
    const double E = b.drawn_J;
    EXPECT_NEAR(a.net_J, b.net_J, kSmooth * E);
    EXPECT_NEAR(a.right_J, b.right_J, kSmooth * E);
    EXPECT_NEAR(a.left_J, b.left_J, kSmooth * E);
    EXPECT_NEAR(a.copper_loss_J, b.copper_loss_J, kSmooth * E);
    EXPECT_NEAR(a.driver_loss_J, b.driver_loss_J, kSmooth * E);
    EXPECT_NEAR(a.friction_loss_J, b.friction_loss_J, kSmooth * E);
    EXPECT_NEAR(a.conversion_mismatch_J, b.conversion_mismatch_J, kSmooth * E);
    EXPECT_NEAR(a.electronics_J, b.electronics_J, kSmooth * E);
    EXPECT_NEAR(a.kinetic_final_J, b.kinetic_final_J, kSmooth * E);
    EXPECT_NEAR(a.bus_J, b.bus_J, kSigned * E);
    EXPECT_NEAR(a.drawn_J, b.drawn_J, kSigned * E);
    EXPECT_NEAR(a.returned_J, b.returned_J, kSigned * E);
    EXPECT_NEAR(a.drawn_right_J, b.drawn_right_J, kSigned * E);
    EXPECT_NEAR(a.drawn_left_J, b.drawn_left_J, kSigned * E);
    EXPECT_NEAR(a.returned_right_J, b.returned_right_J, kSigned * E);
    EXPECT_NEAR(a.returned_left_J, b.returned_left_J, kSigned * E);
    EXPECT_NEAR(a.brake_loss_J, b.brake_loss_J, kSigned * E);
    EXPECT_NEAR(a.source_J, b.source_J, kSigned * E);
    // every term computed on its own: the balance is a real check; the closed form's rounding
    // (the modes' cancellations in int i^2) stays below 1e-12 of the energy drawn
    EXPECT_LE(std::abs(a.balance_residual_J), 1e-12 * E);
    EXPECT_NEAR(ex->final.time_s, od.final.time_s, 0.0);
    EXPECT_NEAR(ex->final.x_m, od.final.x_m, kPose);
    EXPECT_NEAR(ex->final.y_m, od.final.y_m, kPose);
    EXPECT_NEAR(ex->final.heading_rad, od.final.heading_rad, kPose);
    EXPECT_NEAR(ex->final.speed_mps, od.final.speed_mps, kState);
    EXPECT_NEAR(ex->final.yaw_rate_radps, od.final.yaw_rate_radps, kState);
    EXPECT_NEAR(ex->final.wheel_speed_right_radps, od.final.wheel_speed_right_radps, kState);
    EXPECT_NEAR(ex->final.wheel_speed_left_radps, od.final.wheel_speed_left_radps, kState);
    EXPECT_NEAR(ex->final.current_right_A, od.final.current_right_A, kState);
    EXPECT_NEAR(ex->final.current_left_A, od.final.current_left_A, kState);
    expect_peak("current", ex->peak.current_A, od.peak.current_A);
    expect_peak("current_right", ex->peak.current_right_A, od.peak.current_right_A);
    expect_peak("current_left", ex->peak.current_left_A, od.peak.current_left_A);
    expect_peak("power", ex->peak.power_W, od.peak.power_W);
    expect_peak("regen_power", ex->peak.regen_power_W, od.peak.regen_power_W);
    expect_peak("speed", ex->peak.speed_mps, od.peak.speed_mps);
    ASSERT_TRUE(ex->distance_m.has_value());
    EXPECT_NEAR(*ex->distance_m, *od.distance_m, kPose);
    EXPECT_EQ(ex->solver.samples, od.solver.samples);
    EXPECT_FALSE(ex->power_train.has_value());
    EXPECT_FALSE(ex->battery.has_value());
    ASSERT_TRUE(ex->tracking.has_value());
    ASSERT_TRUE(od.tracking.has_value());
    const TrackingReport &t = *ex->tracking, &u = *od.tracking;
    // With L = 0 the mixed model's feedforward is the plant's exact inverse, so the wheels follow
    // the reference exactly and the PI loops see no error: the closed form keeps it at rounding,
    // the ODE at its tolerance (rtol times the wheel speed)
    const double wref = u.peak_reference_wheel_speed_radps;
    EXPECT_LE(t.max_wheel_speed_error_radps, 1e-12 * wref);
    EXPECT_NEAR(t.max_wheel_speed_error_radps, u.max_wheel_speed_error_radps, 1e-8 * wref);
    EXPECT_NEAR(t.rms_wheel_speed_error_radps, u.rms_wheel_speed_error_radps, 1e-8 * wref);
    EXPECT_NEAR(t.final_position_error_m, u.final_position_error_m, kPose);
    EXPECT_NEAR(t.final_heading_error_rad, u.final_heading_error_rad, kPose);
    EXPECT_EQ(t.peak_reference_wheel_speed_radps, u.peak_reference_wheel_speed_radps);
    EXPECT_EQ(t.saturated_time_s, 0.0);
    EXPECT_EQ(u.saturated_time_s, 0.0);
    EXPECT_EQ(t.kp, u.kp);
    EXPECT_EQ(t.ki, u.ki);
    EXPECT_EQ(t.supply_voltage, u.supply_voltage);
    EXPECT_EQ(t.max_cross_track_m, 0.0);
    std::printf(
        "[exact-control] %-24s dopri5 rtol 1e-10: %llu steps + %llu rejected; exact: %llu "
        "intervals; drawn %.12f J (ode %.12f)\n",
        k.name.c_str(), static_cast<unsigned long long>(od.solver.stats.steps),
        static_cast<unsigned long long>(od.solver.stats.rejected_steps),
        static_cast<unsigned long long>(ex->solver.stats.steps), a.drawn_J, b.drawn_J);
  }
}

// With a sink: the rows of simulate() (same clock, times and columns; a row on a corner takes the
// value after it, the last row the reference at the end), against the ODE's rows on a 10 ms clock.
/// Every column of the closed form's rows against the ODE's, row by row. The ODE's error in a row
/// at rtol 1e-10: its speed error (~3e-9 rad/s) times the loop gain in the voltages and currents
/// (~3e-8 V, ~4e-8 A), ~1e-9 of the energy, ~1e-11 m: 1e-7 of each column's scale covers every
/// column.
void expect_rows_match(const CollectSink& ex_rows, const CollectSink& ode_rows) {
  ASSERT_EQ(ex_rows.rows.size(), ode_rows.rows.size());
  for (const SampleColumn& col : kSampleColumns) {
    double scale = 0.0, worst = 0.0;
    for (const Sample& r : ode_rows.rows) scale = std::max(scale, std::abs(r.*col.field));
    for (std::size_t n = 0; n < ex_rows.rows.size(); ++n) {
      worst = std::max(worst, std::abs(ex_rows.rows[n].*col.field - ode_rows.rows[n].*col.field));
    }
    EXPECT_LE(worst, 1e-7 * scale + 1e-12) << col.name;
  }
}

TEST(ExactControl, RowsMatchTheOdeRows) {
  for (std::size_t which : {std::size_t{1}, std::size_t{2}, std::size_t{3}}) {
    Case k = cases()[which];
    SCOPED_TRACE(k.name);
    k.scenario.simulation.output_interval = 0.01;
    CollectSink ex_rows, ode_rows;
    const std::optional<SimulationResult> ex = simulate_exact(k.scenario, &ex_rows, {});
    ASSERT_TRUE(ex.has_value());
    ASSERT_TRUE(ex->ok());
    Scenario d = k.scenario;
    d.simulation.method = IntegratorMethod::dopri5;
    d.simulation.rtol = 1e-10;
    d.simulation.atol = 1e-12;
    const SimulationResult od = simulate(d, &ode_rows);
    ASSERT_TRUE(od.ok());
    ASSERT_EQ(ex_rows.rows.size(), ode_rows.rows.size());
    ASSERT_EQ(ex->solver.samples, ex_rows.rows.size());
    expect_rows_match(ex_rows, ode_rows);
    for (std::size_t n = 0; n < ex_rows.rows.size(); ++n) {
      ASSERT_EQ(ex_rows.rows[n].time_s, ode_rows.rows[n].time_s);
    }
    // the rows do not change the run: the summary is that of the summary-only run (the pose is
    // integrated row to row, so it differs by rounding only)
    const SimulationResult alone = *simulate_exact(k.scenario);
    EXPECT_EQ(ex->energy.drawn_J, alone.energy.drawn_J);
    EXPECT_EQ(ex->energy.net_J, alone.energy.net_J);
    EXPECT_NEAR(ex->final.x_m, alone.final.x_m, 1e-13);
    EXPECT_NEAR(ex->final.y_m, alone.final.y_m, 1e-13);
    EXPECT_EQ(ex->tracking->max_wheel_speed_error_radps,
              alone.tracking->max_wheel_speed_error_radps);
  }
}

SegmentSpec segment(SegmentKind kind, double length, double radius, double angle) {
  SegmentSpec s;
  s.kind = kind;
  s.length = length;
  s.radius = radius;
  s.angle = angle;
  return s;
}

/// A mission leg driven by the `ideal` follower (the plan's wheel speeds): a line, an arc, a turn
/// in place and a line, time-optimal at 0.25 m/s and 0.5 m/s^2 (no jerk limit: the plan's speeds
/// are affine between its phase changes), 1 s past the plan's end, rows every 10 ms. Where the
/// line meets the arc the curvature jumps, so the wheel-speed references jump (by b v / (rho r),
/// 0.29 rad/s): the wheels cannot follow a jump, and the PI loops work through a real transient
/// there (no saturation at this speed).
Scenario ideal_follower_leg(DynamicsModel dynamics, double radius = 1.5, double speed = 0.25) {
  Scenario s;
  s.robot = p3dx();
  s.robot.dynamics = dynamics;
  const DriveModel c = make_drive_model(s.robot);
  const WheelGeometry wheels{c.r, c.b};
  const Pose2 start{0.5, -1.0, 0.3};
  const Path path = path_from_segments(
      start,
      {segment(SegmentKind::line, 1.0, kNaN, kNaN), segment(SegmentKind::arc, kNaN, radius, 1.2),
       segment(SegmentKind::turn, kNaN, kNaN, -1.0), segment(SegmentKind::line, 0.6, kNaN, kNaN)});
  SpeedLimits lim;
  lim.max_speed = speed;
  lim.max_accel = lim.max_decel = 0.5;
  auto plan = std::make_shared<const SpeedPlan>(plan_speed(path, lim, wheels));
  FollowerParams params;
  params.type = FollowerType::ideal;
  s.motion = MotionSpec{FollowerMotion{plan, params, wheels}, std::nullopt, {}};
  s.initial = InitialPose{start.x, start.y, start.heading};
  s.simulation.duration = plan->duration() + 1.0;
  s.simulation.output_interval = 0.01;
  return s;
}

/// A follower leg in closed form and on dopri5 (rtol, atol 1e-2 rtol), with rows.
struct LegRuns {
  std::optional<SimulationResult> ex;
  SimulationResult od;
  CollectSink ex_rows, ode_rows;
};

void run_leg_both_ways(const Scenario& s, LegRuns& r, double rtol = 1e-10) {
  ASSERT_TRUE(exact_applicable(s)) << exact_not_applicable_reason(s);
  r.ex = simulate_exact(s, &r.ex_rows, {});
  ASSERT_TRUE(r.ex.has_value());
  ASSERT_TRUE(r.ex->ok()) << r.ex->failure_cause;
  Scenario d = s;
  d.simulation.method = IntegratorMethod::dopri5;
  d.simulation.rtol = rtol;
  d.simulation.atol = 1e-2 * rtol;
  r.od = simulate(d, &r.ode_rows);
  ASSERT_TRUE(r.od.ok()) << r.od.failure_cause;
}

/// Every field of a follower leg's result against the ODE's: the energies, the final pose and
/// distance, the peaks, the tracking report (wheel-speed and cross-track errors, the final errors
/// against the plan's end pose), and every row.
void expect_leg_matches_ode(const LegRuns& r, const char* what) {
  const SimulationResult &ex = *r.ex, &od = r.od;
  const double E = od.energy.drawn_J;
  EXPECT_NEAR(ex.energy.net_J, od.energy.net_J, kSmooth * E);
  EXPECT_NEAR(ex.energy.right_J, od.energy.right_J, kSmooth * E);
  EXPECT_NEAR(ex.energy.copper_loss_J, od.energy.copper_loss_J, kSmooth * E);
  EXPECT_NEAR(ex.energy.drawn_J, od.energy.drawn_J, kSigned * E);
  EXPECT_NEAR(ex.energy.returned_J, od.energy.returned_J, kSigned * E);
  EXPECT_NEAR(ex.energy.returned_left_J, od.energy.returned_left_J, kSigned * E);
  EXPECT_LE(std::abs(ex.energy.balance_residual_J), 1e-12 * E);
  EXPECT_NEAR(ex.final.x_m, od.final.x_m, kPose);
  EXPECT_NEAR(ex.final.y_m, od.final.y_m, kPose);
  EXPECT_NEAR(ex.final.heading_rad, od.final.heading_rad, kPose);
  EXPECT_NEAR(*ex.distance_m, *od.distance_m, kPose);
  expect_peak("current", ex.peak.current_A, od.peak.current_A);
  expect_peak("power", ex.peak.power_W, od.peak.power_W);
  const TrackingReport &t = *ex.tracking, &u = *od.tracking;
  EXPECT_NEAR(t.max_wheel_speed_error_radps, u.max_wheel_speed_error_radps,
              1e-8 * u.peak_reference_wheel_speed_radps);
  EXPECT_NEAR(t.max_cross_track_m, u.max_cross_track_m, kPose);
  EXPECT_NEAR(t.rms_cross_track_m, u.rms_cross_track_m, kPose);
  EXPECT_NEAR(t.final_position_error_m, u.final_position_error_m, kPose);
  EXPECT_NEAR(t.final_heading_error_rad, u.final_heading_error_rad, kPose);
  EXPECT_EQ(t.peak_reference_wheel_speed_radps, u.peak_reference_wheel_speed_radps);
  expect_rows_match(r.ex_rows, r.ode_rows);
  std::printf("[exact-control] %s: %llu intervals; dopri5 %llu steps + %llu rejected\n", what,
              static_cast<unsigned long long>(ex.solver.stats.steps),
              static_cast<unsigned long long>(od.solver.stats.steps),
              static_cast<unsigned long long>(od.solver.stats.rejected_steps));
}

// A mission leg with the `ideal` follower: every field against the ODE, the cross-track error
// (the ODE's observer measures it at its rows; the closed form at the same rows) and the final
// errors against the plan's end pose; with rows.
TEST(ExactControl, IdealFollowerLegMatchesTheOde) {
  for (DynamicsModel dyn : {DynamicsModel::planar, DynamicsModel::per_wheel}) {
    LegRuns r;
    run_leg_both_ways(ideal_follower_leg(dyn), r);
    if (HasFatalFailure()) return;
    expect_leg_matches_ode(r, dyn == DynamicsModel::planar ? "ideal follower leg (planar)"
                                                           : "ideal follower leg (per wheel)");
    // the loops' real transient where the references jump (line to arc): the error is the jump
    // itself at that row, and the robot leaves the path by a few micrometres before the integral
    // action brings it back
    EXPECT_GT(r.ex->tracking->max_wheel_speed_error_radps, 0.1);
    EXPECT_GT(r.ex->tracking->max_cross_track_m, 1e-6);
  }
}

// A sampled pure pursuit or RAMSETE leg (follower.controller_frequency 20 Hz: a ramp between
// samples, each sample from the pose there), started 3 cm off the path and 0.1 rad off its
// heading, so that the law's feedback acts: every field against the ODE, which takes the same
// samples at its segment bounds. The ODE's error at a sample feeds the next command, so the
// agreement is the ODE's own error carried through a stable loop: the same tolerances hold, with
// the ODE at rtol 1e-13: starting 0.1 rad off, the robot's speed changes sign (|v| has a kink
// there), and the ODE's distance at rtol 1e-10 is off by 1.6e-8 m; at 1e-13 it agrees to 1e-10 m.
TEST(ExactControl, SampledFollowerLegsMatchTheOde) {
  for (FollowerType type : {FollowerType::pure_pursuit, FollowerType::ramsete}) {
    Scenario s = ideal_follower_leg(DynamicsModel::planar);
    FollowerMotion& f = std::get<FollowerMotion>(s.motion->profile);
    f.params.type = type;
    ASSERT_EQ(f.params.controller_frequency, 20.0);  // Nav2's default
    s.initial.y += 0.03;
    s.initial.heading -= 0.1;
    LegRuns r;
    run_leg_both_ways(s, r, 1e-13);
    if (HasFatalFailure()) return;
    expect_leg_matches_ode(r, type == FollowerType::ramsete ? "sampled ramsete leg"
                                                            : "sampled pure pursuit leg");
    // the feedback brought the robot onto the path: it started 3 cm off
    EXPECT_GT(r.ex->tracking->max_cross_track_m, 0.02);
    EXPECT_LT(r.ex->tracking->final_position_error_m, 0.01);
  }
}

// A continuous-time follower (controller_frequency = 0) is declined: its reference depends on the
// pose at every instant; so is a plan with a jerk limit (its
// speeds are quadratic in t), on its first such interval, and simulate() runs the ODE.
TEST(ExactControl, PoseDependentFollowersAndJerkLimitedPlansDecline) {
  Scenario s = ideal_follower_leg(DynamicsModel::planar);
  std::get<FollowerMotion>(s.motion->profile).params.type = FollowerType::pure_pursuit;
  std::get<FollowerMotion>(s.motion->profile).params.controller_frequency = 0.0;
  EXPECT_NE(exact_not_applicable_reason(s).find("controller_frequency = 0"), std::string_view::npos);
  EXPECT_FALSE(simulate_exact(s).has_value());

  Scenario j = ideal_follower_leg(DynamicsModel::planar);
  FollowerMotion& f = std::get<FollowerMotion>(j.motion->profile);
  SpeedLimits lim;
  lim.max_speed = 0.4;
  lim.max_accel = lim.max_decel = 0.5;
  lim.max_jerk = 2.0;
  f.plan = std::make_shared<const SpeedPlan>(plan_speed(f.plan->path(), lim, f.wheels));
  j.simulation.duration = f.plan->duration() + 1.0;
  ASSERT_TRUE(exact_applicable(j));
  EXPECT_FALSE(simulate_exact(j).has_value());
  const SimulationResult r = simulate(j);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.solver.exact);

  // a sharper jump (0.4 m/s onto an arc of 0.8 m: 0.87 rad/s) drives the controller into the
  // supply: declined, and simulate() gives the ODE's saturated run, rows and all
  const Scenario sat = ideal_follower_leg(DynamicsModel::planar, 0.8, 0.4);
  ASSERT_TRUE(exact_applicable(sat));
  CollectSink rows;
  EXPECT_FALSE(simulate_exact(sat, &rows, {}).has_value());
  EXPECT_TRUE(rows.rows.empty());
  const SimulationResult a = simulate(sat);
  Scenario d = sat;
  d.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult b = simulate(d);
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a.solver.exact);
  EXPECT_GT(a.tracking->saturated_time_s, 0.0);
  EXPECT_EQ(a.energy.drawn_J, b.energy.drawn_J);
  EXPECT_EQ(a.tracking->max_cross_track_m, b.tracking->max_cross_track_m);
}

// The summary-only closed loop allocates nothing once its reused buffers have grown.
TEST(ExactControl, SummaryOnlyRunsDoNotAllocate) {
  for (std::size_t which : {std::size_t{0}, std::size_t{1}, std::size_t{2}}) {
    const Scenario s = cases()[which].scenario;
    const RunOptions summary{.output_clock = false};
    ASSERT_TRUE(simulate_exact(s, nullptr, summary).has_value());
    const long before = g_allocations.load();
    double sum = 0.0;
    for (int k = 0; k < 10; ++k) sum += simulate_exact(s, nullptr, summary)->energy.net_J;
    EXPECT_EQ(g_allocations.load() - before, 0) << cases()[which].name;
    EXPECT_GT(sum, 0.0);
  }
}

// The ODE converges on the closed form: at rtol 1e-12 its energies are closer than at 1e-10, or
// both are at the rounding floor of the sums (1e-12 of the energy drawn: about a hundred steps'
// worth of ulps of a 10 J total; since the controlled ODE reads each segment's left limit, its
// net energy is that close already at rtol 1e-10). The tolerances above are its error, not the
// closed form's.
TEST(ExactControl, OdeConvergesOnTheClosedForm) {
  const Scenario s = cases()[1].scenario;  // the arc: both modes, the quadrature of the pose
  const SimulationResult ex = *simulate_exact(s);
  const SimulationResult o10 = ode(s, 1e-10, 1e-12), o12 = ode(s, 1e-12, 1e-13);
  ASSERT_TRUE(o12.ok()) << o12.failure_cause;
  const double floor = 1e-12 * ex.energy.drawn_J;
  const auto closer = [&](double a12, double a10, double exact) {
    return std::abs(a12 - exact) < std::max(std::abs(a10 - exact), floor);
  };
  EXPECT_TRUE(closer(o12.energy.drawn_J, o10.energy.drawn_J, ex.energy.drawn_J));
  EXPECT_TRUE(closer(o12.energy.net_J, o10.energy.net_J, ex.energy.net_J));
  EXPECT_TRUE(closer(o12.energy.returned_left_J, o10.energy.returned_left_J,
                     ex.energy.returned_left_J));
  // and the rtol-1e-10 run is not already exact in all three (the test would show nothing)
  EXPECT_GT(std::max({std::abs(o10.energy.drawn_J - ex.energy.drawn_J),
                      std::abs(o10.energy.net_J - ex.energy.net_J),
                      std::abs(o10.energy.returned_left_J - ex.energy.returned_left_J)}),
            floor);
}

// simulate() picks the closed form for `auto`, and an explicit method keeps the stepper.
TEST(ExactControl, AutoUsesTheClosedForm) {
  Scenario s = straight_trapezoid();
  const SimulationResult a = simulate(s);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a.solver.exact);
  EXPECT_EQ(a.solver.method, IntegratorMethod::dopri5);  // what `auto` resolves to, as before
  const SimulationResult e = *simulate_exact(s);
  EXPECT_EQ(a.energy.drawn_J, e.energy.drawn_J);
  s.simulation.method = IntegratorMethod::dopri5;
  EXPECT_FALSE(simulate(s).solver.exact);
}

// A move the supply cannot drive: the controller's output reaches V_s, the closed form declines
// at that point, and simulate() gives exactly what the ODE path gives (saturated time > 0).
TEST(ExactControl, SaturatedRunDeclinesAndSimulateGivesTheOde) {
  Scenario s =
      motion_scenario(make_trapezoid_motion(move(PathKind::straight, 6.0, 3.0, 0.25)), 3.0);
  ASSERT_TRUE(exact_applicable(s));  // nothing static declines it: saturation is seen in the run
  EXPECT_FALSE(simulate_exact(s).has_value());
  CollectSink rows;
  EXPECT_FALSE(simulate_exact(s, &rows, {}).has_value());
  EXPECT_TRUE(rows.rows.empty());  // no row reached the sink of the declined run
  const SimulationResult a = simulate(s);
  Scenario d = s;
  d.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult b = simulate(d);
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a.solver.exact);
  EXPECT_EQ(a.energy.net_J, b.energy.net_J);
  EXPECT_EQ(a.energy.drawn_J, b.energy.drawn_J);
  EXPECT_EQ(a.final.x_m, b.final.x_m);
  EXPECT_EQ(a.solver.stats.steps, b.solver.stats.steps);
  ASSERT_TRUE(a.tracking.has_value());
  EXPECT_GT(a.tracking->saturated_time_s, 0.0);
  EXPECT_EQ(a.tracking->saturated_time_s, b.tracking->saturated_time_s);
}

// Each static reason, with the key it names.
TEST(ExactControl, DeclinesWithTheirReasons) {
  const Scenario base = straight_trapezoid();
  ASSERT_TRUE(exact_not_applicable_reason(base).empty());
  struct Decline {
    std::string key;
    void (*change)(Scenario&);
  };
  const Decline declines[] = {
      {"velocity table",
       [](Scenario& s) {
         TableMotion t;
         t.first = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 0.3, 0.0});
         t.second = make_cubic_spline({0.0, 2.0}, {0.0, 0.0});
         s.motion->profile = t;
       }},
      {"motor.inductance", [](Scenario& s) { s.robot.motor.inductance = 1e-3; }},
      {"Coriolis", [](Scenario& s) { s.robot.chassis_com_offset = 0.05; }},
      {"motor.stribeck_speed",
       [](Scenario& s) {
         s.robot.motor.coulomb_friction = 0.01;
         s.robot.motor.stribeck_speed = 1.0;
       }},
      {"control.ki", [](Scenario& s) { s.control.ki = 0.0; }},
  };
  for (const Decline& d : declines) {
    Scenario s = base;
    d.change(s);
    const std::string why = exact_not_applicable_reason(s);
    EXPECT_NE(why.find(d.key), std::string::npos) << d.key << ": " << why;
    EXPECT_FALSE(exact_applicable(s));
    EXPECT_FALSE(simulate_exact(s).has_value()) << d.key;
    // simulate() still runs it (the ODE path), and says why: the same reason and its keys
    const SimulationResult r = simulate(s);
    EXPECT_FALSE(r.solver.exact) << d.key;
    EXPECT_EQ(r.solver.declined.reason(), why) << d.key;
    EXPECT_FALSE(r.solver.declined.keys().empty()) << d.key;
  }
}

// The power train's modes under speed control (docs/exact.md, "Speed control"): a geared robot
// with gear loss in both directions, Coulomb and breakaway friction, rolling resistance, the
// driver's resistance, an electronics load and a current limit it does not reach, each wheel
// sticking at rest and breaking away; straight, on an arc (the planar body's one wheel held beside
// the other turning), per wheel, turning in place (the wheels in opposite directions) and straight
// up a slope. Every field against dopri5 at rtol 1e-11, with the bounds of the paper robot's cases
// above (the ODE's own error; drawn and returned carry its error at the kinks of max(P, 0)).
Scenario geared(const MotionProfile& p, double duration) {
  Scenario s = motion_scenario(p, duration);
  RobotParams& r = s.robot;
  r.motor.resistance = 0.6;
  r.motor.torque_constant = 0.0302;
  r.motor.back_emf_constant = 0.0302;
  r.motor.rotor_inertia = 1.2e-5;
  r.motor.viscous_friction = 2e-6;
  r.motor.coulomb_friction = 0.004;
  r.motor.static_friction = 0.005;
  r.gear_ratio = 24.0;
  r.gear_efficiency = 0.82;
  r.gear_backdrive_efficiency = 0.7;
  r.wheel_radius = 0.075;
  r.wheel_mass = 1.0;
  r.wheel_separation = 0.42;
  r.chassis_mass = 38.0;
  r.rolling_resistance = 0.012;
  r.driver.resistance = 0.05;
  r.driver.current_limit = 12.0;
  r.electronics_power = 5.0;
  s.supply.voltage = 24.0;
  return s;
}

TEST(ExactControl, PowerTrainModesMatchTheOde) {
  std::vector<Case> all;
  all.push_back({"straight", geared(make_trapezoid_motion(move(PathKind::straight, 3.0, 5.0, 0.25)), 6.0)});
  all.push_back({"arc", geared(make_trapezoid_motion(move(PathKind::arc, 3.0, 5.0, 0.25, 1.5)), 6.0)});
  {
    Scenario s = geared(make_trapezoid_motion(move(PathKind::arc, 2.0, 4.0, 0.3, -1.0)), 5.0);
    s.robot.dynamics = DynamicsModel::per_wheel;
    all.push_back({"per_wheel_arc", s});
  }
  all.push_back({"rotate_in_place",
                 geared(make_trapezoid_motion(move(PathKind::rotate, 3.0, 3.0, 0.3)), 4.0)});
  {
    Scenario s = geared(make_trapezoid_motion(move(PathKind::straight, 3.0, 5.0, 0.25)), 6.0);
    s.robot.terrain.slope = 0.05;
    all.push_back({"slope_straight", s});
  }
  for (const Case& k : all) {
    SCOPED_TRACE(k.name);
    ASSERT_TRUE(exact_not_applicable_reason(k.scenario).empty()) << exact_not_applicable_reason(k.scenario);
    SolverDecline why;
    const std::optional<SimulationResult> ex = simulate_exact(
        k.scenario, make_drive_model(k.scenario.robot), nullptr, RunOptions{}, &why);
    ASSERT_TRUE(ex.has_value()) << why.reason();
    // the wheels broke away and came to rest (turning in place, they stop at the plan's corner,
    // where the mode is chosen afresh: no event)
    if (k.name != "rotate_in_place") {
      EXPECT_GT(ex->solver.stats.events, 0u);
    }
    const SimulationResult od = ode(k.scenario, 1e-11, 1e-13);
    ASSERT_TRUE(od.ok());
    const EnergySummary &a = ex->energy, &b = od.energy;
    const double d = b.drawn_J;
    for (auto [what, x, y] : {std::tuple{"net", a.net_J, b.net_J}, {"copper", a.copper_loss_J, b.copper_loss_J},
                              {"friction", a.friction_loss_J, b.friction_loss_J},
                              {"coulomb", a.coulomb_loss_J, b.coulomb_loss_J},
                              {"gear", a.gear_loss_J, b.gear_loss_J},
                              {"rolling", a.rolling_loss_J, b.rolling_loss_J},
                              {"driver", a.driver_loss_J, b.driver_loss_J},
                              {"electronics", a.electronics_J, b.electronics_J},
                              {"potential", a.potential_final_J, b.potential_final_J},
                              {"right", a.right_J, b.right_J}, {"left", a.left_J, b.left_J}}) {
      EXPECT_NEAR(x, y, kSmooth * d) << what;
    }
    for (auto [what, x, y] : {std::tuple{"drawn", a.drawn_J, b.drawn_J}, {"returned", a.returned_J, b.returned_J},
                              {"source", a.source_J, b.source_J}, {"brake", a.brake_loss_J, b.brake_loss_J}}) {
      EXPECT_NEAR(x, y, kSigned * d) << what;
    }
    EXPECT_GT(a.gear_loss_J, 0.0);
    EXPECT_GT(a.coulomb_loss_J, 0.0);
    EXPECT_NEAR(ex->final.x_m, od.final.x_m, kPose);
    EXPECT_NEAR(ex->final.y_m, od.final.y_m, kPose);
    EXPECT_NEAR(ex->final.heading_rad, od.final.heading_rad, kPose);
    EXPECT_NEAR(ex->final.wheel_speed_right_radps, od.final.wheel_speed_right_radps, kState);
    EXPECT_NEAR(ex->final.wheel_speed_left_radps, od.final.wheel_speed_left_radps, kState);
    EXPECT_NEAR(ex->distance_m.value_or(-1.0), od.distance_m.value_or(-2.0), kPose);
    ASSERT_TRUE(ex->power_train && od.power_train);
    EXPECT_EQ(ex->power_train->current_limited_s, 0.0);
    EXPECT_NEAR(ex->tracking->final_position_error_m, od.tracking->final_position_error_m, kPose);
    // the ODE's peaks are taken at its steps and rows: the current's peak at a wheel's breakaway
    // (a kink) is low by up to 3e-6 of itself between rows 1 ms apart (below: at 10 us, within
    // 1e-9 of the closed form's)
    for (auto [what, x, y] : {std::tuple{"current", ex->peak.current_A, od.peak.current_A},
                              {"power", ex->peak.power_W, od.peak.power_W}}) {
      EXPECT_GE(x, y - kPeakBelow * y) << what;
      EXPECT_LE(x, y + 1e-5 * y) << what;
    }
    if (k.name == "slope_straight") {
      Scenario fine = k.scenario;
      fine.simulation.output_interval = 1e-5;
      const SimulationResult of = ode(fine, 1e-11, 1e-13);
      EXPECT_NEAR(ex->peak.current_A, of.peak.current_A, 1e-8 * of.peak.current_A);
    }
    // the closed form's own ledger closes to rounding
    EXPECT_LT(std::abs(a.balance_residual_J), 1e-11 * d);
  }
}

// What the closed form meets in a run and does not cover is declined there, named by its term:
// a current held at the driver's limit; the two wheels' gears in different directions of power
// flow on the planar body. simulate() then gives the ODE's run and says why.
TEST(ExactControl, PowerTrainModesItDoesNotCoverDeclineByName) {
  {
    Scenario s = geared(make_trapezoid_motion(move(PathKind::straight, 3.0, 3.0, 0.2)), 3.0);
    s.robot.driver.current_limit = 3.0;
    SolverDecline why;
    EXPECT_FALSE(simulate_exact(s, make_drive_model(s.robot), nullptr, RunOptions{}, &why));
    EXPECT_NE(why.reason().find("reaches the driver's limit"), std::string::npos) << why.reason();
    EXPECT_EQ(why.keys(), std::vector<std::string_view>{"driver.current_limit"});
    const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
    EXPECT_FALSE(r.solver.exact);
    ASSERT_TRUE(r.power_train.has_value());
    EXPECT_GT(r.power_train->current_limited_s, 0.0);
    EXPECT_EQ(r.solver.declined.reason(), why.reason());
  }
}

// A [battery] under speed control (docs/exact.md, "The battery beside the closed form"): the drive
// does not depend on the pack while no motor's voltage reaches its terminal voltage, so the closed
// form solves the drive and the pack is integrated beside it over the exact bus power. The geared
// robot on a Li-ion 7s2p pack with one RC pair, straight and on an arc: the drive's fields as on
// the ideal supply, and the pack's report against dopri5 at rtol 1e-11 on the coupled system to
// 1e-9 of itself (the pack's stepper runs at rtol 1e-10; measured 8e-11). Where the pack would
// limit the drive, the closed form declines by name: a pack too small for the move (the clamp),
// and a pack that reaches its cutoff during the run.
BatteryParams liion_7s2p() {
  BatteryParams b;
  b.capacity_Ah = 3.0;
  b.initial_soc = 0.9;
  b.ocv_full = 4.15;
  b.ocv_empty = 3.0;
  b.resistance = 0.03;
  b.rc = {RcPair{0.015, 2000.0}};
  b.cutoff_voltage = 3.0;
  b.cells_series = 7;
  b.cells_parallel = 2;
  return b;
}

TEST(ExactControl, PackBesideTheClosedFormMatchesTheOde) {
  for (PathKind path : {PathKind::straight, PathKind::arc}) {
    SCOPED_TRACE(path == PathKind::arc ? "arc" : "straight");
    Scenario s = geared(make_trapezoid_motion(move(path, 3.0, 5.0, 0.25, 1.5)), 6.0);
    s.battery = liion_7s2p();
    s.robot.driver.regeneration = path == PathKind::arc;  // the brake resistor on the straight
    ASSERT_TRUE(exact_not_applicable_reason(s).empty()) << exact_not_applicable_reason(s);
    SolverDecline why;
    const std::optional<SimulationResult> ex =
        simulate_exact(s, make_drive_model(s.robot), nullptr, RunOptions{}, &why);
    ASSERT_TRUE(ex.has_value()) << why.reason();
    const SimulationResult od = ode(s, 1e-11, 1e-13);
    ASSERT_TRUE(od.ok());
    ASSERT_TRUE(ex->battery && od.battery);
    const BatteryReport &a = *ex->battery, &b = *od.battery;
    const double scale = b.chemical_energy_J;
    for (auto [what, x, y] : {std::tuple{"chemical", a.chemical_energy_J, b.chemical_energy_J},
                              {"terminal", a.terminal_energy_J, b.terminal_energy_J},
                              {"r0", a.r0_loss_J, b.r0_loss_J}, {"rc", a.rc_loss_J, b.rc_loss_J},
                              {"rc stored", a.rc_stored_J, b.rc_stored_J},
                              {"charge limited", a.charge_limited_J, b.charge_limited_J}}) {
      EXPECT_NEAR(x, y, 1e-9 * scale) << what;
    }
    EXPECT_NEAR(a.soc_final, b.soc_final, 1e-12);
    EXPECT_NEAR(a.charge_Ah, b.charge_Ah, 1e-9 * b.charge_Ah);
    EXPECT_NEAR(a.min_voltage_V, b.min_voltage_V, 1e-7 * b.min_voltage_V);  // both at their points
    EXPECT_LT(std::abs(a.balance_residual_J), 1e-9 * scale);
    // the pack's terminal energy is the bus's, by the closed form's own integrals
    EXPECT_LT(std::abs(a.bus_residual_J), 1e-9 * scale);
    EXPECT_FALSE(a.cutoff_time_s.has_value());
    EXPECT_NEAR(ex->energy.net_J, od.energy.net_J, kSmooth * od.energy.drawn_J);
    EXPECT_NEAR(ex->energy.bus_J, od.energy.bus_J, kSigned * od.energy.drawn_J);
    // the rows carry the pack's voltage, current and state of charge
    CollectSink rows;
    const SimulationResult withrows = simulate(s, &rows);
    ASSERT_TRUE(withrows.solver.exact);
    ASSERT_FALSE(rows.rows.empty());
    const Sample& last = rows.rows.back();
    EXPECT_NEAR(last.soc, a.soc_final, 1e-12);
    EXPECT_GT(last.battery_voltage_V, a.min_voltage_V);
    double vmin = 1e300;
    for (const Sample& r : rows.rows) vmin = std::min(vmin, r.battery_voltage_V);
    // the rows (1 ms apart) see the lowest voltage at most as low as the pack's steps and rows
    // do, and miss it by the voltage's change over a row (~4e-6 of it at the breakaway's kink)
    EXPECT_GE(vmin, a.min_voltage_V - 1e-12);
    EXPECT_NEAR(vmin, a.min_voltage_V, 1e-5 * vmin);
  }
}

TEST(ExactControl, APackThatLimitsTheDriveDeclinesByName) {
  {
    // 2 cells in series: about 8 V, below what the move asks of the motors: the clamp
    Scenario s = geared(make_trapezoid_motion(move(PathKind::straight, 3.0, 3.0, 0.25)), 3.0);
    s.battery = liion_7s2p();
    s.battery->cells_series = 2;
    s.battery->cutoff_voltage = 2.0;
    SolverDecline why;
    EXPECT_FALSE(simulate_exact(s, make_drive_model(s.robot), nullptr, RunOptions{}, &why));
    EXPECT_NE(why.reason().find("the pack's terminal voltage limits a motor's voltage"),
              std::string::npos)
        << why.reason();
    EXPECT_EQ(why.keys(), std::vector<std::string_view>{"battery"});
    const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
    EXPECT_FALSE(r.solver.exact);
    EXPECT_EQ(r.solver.declined.reason(), why.reason());
  }
  {
    // a pack at its cutoff almost at once: declined where the closed form meets it
    Scenario s = geared(make_trapezoid_motion(move(PathKind::straight, 3.0, 5.0, 0.25)), 6.0);
    s.battery = liion_7s2p();
    s.battery->initial_soc = 0.0005;
    s.battery->capacity_Ah = 0.5;
    SolverDecline why;
    EXPECT_FALSE(simulate_exact(s, make_drive_model(s.robot), nullptr, RunOptions{}, &why));
    EXPECT_TRUE(why.reason().find("cutoff") != std::string::npos ||
                why.reason().find("empty") != std::string::npos)
        << why.reason();
    const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
    ASSERT_TRUE(r.battery.has_value());
    EXPECT_TRUE(r.battery->cutoff_time_s.has_value());
  }
}

}  // namespace
}  // namespace ddmr
