// Velocity profiles: the trapezoid generator against its closed forms, its impossible cases, the
// kinematics of each path, and the monotone cubic (Steffen) of tables.
#include "ddmr/inputs/profile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ddmr {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// P3-DX wheel radius and half track (docs/models.md section 1)
constexpr double kR = 0.0975, kB = 0.1655;

TrapezoidRequest timed(double target, double duration, double fraction) {
  TrapezoidRequest q;
  q.target = target;
  q.duration = duration;
  q.accel_fraction = fraction;
  q.max_speed = kNaN;
  q.max_accel = kNaN;
  return q;
}

TrapezoidRequest limited(double target, double vmax, double amax) {
  TrapezoidRequest q;
  q.target = target;
  q.duration = kNaN;
  q.accel_fraction = kNaN;
  q.max_speed = vmax;
  q.max_accel = amax;
  return q;
}

/// Path speed ds/dt from the wheel speeds of a straight or arc move.
double path_speed(const WheelMotion& w) { return 0.5 * kR * (w.w_right + w.w_left); }

/// int v dt over [0, T] by composite Simpson on n intervals per phase: v is piecewise linear, so
/// Simpson on each phase is exact to rounding.
double distance_travelled(const TrapezoidMotion& m) {
  const double corners[] = {m.start_time, m.start_time + m.t_accel,
                            m.start_time + m.t_total - m.t_accel, m.start_time + m.t_total};
  const MotionProfile p = m;
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double a = corners[k], b = corners[k + 1];
    if (b <= a) continue;
    // evaluate just inside the interval so each phase is seen from within
    const double eps = 1e-13 * std::max(1.0, b);
    const double fa = path_speed(wheel_motion(p, a + eps, kR, kB));
    const double fm = path_speed(wheel_motion(p, 0.5 * (a + b), kR, kB));
    const double fb = path_speed(wheel_motion(p, b - eps, kR, kB));
    s += (b - a) / 6.0 * (fa + 4.0 * fm + fb);
  }
  return s;
}

TEST(TrapezoidProfile, TimedMoveHasAskedDistanceDurationSpeedAndAcceleration) {
  // 2 m in 4 s, a quarter accelerating: V = D / (T (1 - f)) = 2 / 3 m/s, A = V / (f T) = 2/3
  const TrapezoidMotion m = make_trapezoid_motion(timed(2.0, 4.0, 0.25));
  EXPECT_DOUBLE_EQ(m.t_total, 4.0);
  EXPECT_DOUBLE_EQ(m.t_accel, 1.0);
  EXPECT_NEAR(m.peak_rate, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(distance_travelled(m), 2.0, 1e-12);
  const MotionProfile p = m;
  const WheelMotion mid_rise = wheel_motion(p, 0.5, kR, kB);
  EXPECT_NEAR(mid_rise.a_right * kR, 2.0 / 3.0, 1e-14);
  EXPECT_DOUBLE_EQ(mid_rise.a_right, mid_rise.a_left);
  const WheelMotion cruise = wheel_motion(p, 2.0, kR, kB);
  EXPECT_NEAR(cruise.w_right * kR, 2.0 / 3.0, 1e-14);
  EXPECT_EQ(cruise.a_right, 0.0);
  const WheelMotion fall = wheel_motion(p, 3.5, kR, kB);
  EXPECT_NEAR(fall.a_right * kR, -2.0 / 3.0, 1e-14);
  // at rest after the end, and before the start
  const WheelMotion after = wheel_motion(p, 4.5, kR, kB);
  EXPECT_EQ(after.w_right, 0.0);
  EXPECT_EQ(after.a_right, 0.0);
}

TEST(TrapezoidProfile, TriangleWhenHalfTheDuration) {
  const TrapezoidMotion m = make_trapezoid_motion(timed(1.0, 2.0, 0.5));
  // V = 1 / (2 * 0.5) = 1 m/s reached at t = 1 s, no cruise
  EXPECT_NEAR(m.peak_rate, 1.0, 1e-15);
  EXPECT_NEAR(distance_travelled(m), 1.0, 1e-12);
}

TEST(TrapezoidProfile, LimitedMoveCruisesAtMaxSpeed) {
  // 3 m at 0.5 m/s, 0.25 m/s^2: 2 s accelerating, T = D/V + V/A = 6 + 2 = 8 s
  const TrapezoidMotion m = make_trapezoid_motion(limited(3.0, 0.5, 0.25));
  EXPECT_NEAR(m.t_accel, 2.0, 1e-15);
  EXPECT_NEAR(m.t_total, 8.0, 1e-14);
  EXPECT_DOUBLE_EQ(m.peak_rate, 0.5);
  EXPECT_NEAR(distance_travelled(m), 3.0, 1e-12);
}

TEST(TrapezoidProfile, LimitedShortMoveIsATriangleBelowMaxSpeed) {
  // 0.25 m cannot reach 1 m/s at 1 m/s^2 (needs 1 m): peak sqrt(D A) = 0.5 m/s, T = 2 sqrt(D/A)
  const TrapezoidMotion m = make_trapezoid_motion(limited(0.25, 1.0, 1.0));
  EXPECT_NEAR(m.peak_rate, 0.5, 1e-15);
  EXPECT_NEAR(m.t_total, 1.0, 1e-15);
  EXPECT_NEAR(distance_travelled(m), 0.25, 1e-12);
}

TEST(TrapezoidProfile, NegativeDistanceDrivesBackwards) {
  const TrapezoidMotion m = make_trapezoid_motion(timed(-1.5, 3.0, 0.2));
  EXPECT_LT(m.peak_rate, 0.0);
  EXPECT_NEAR(distance_travelled(m), -1.5, 1e-12);
}

TEST(TrapezoidProfile, RotationTurnsTheWheelsOppositely) {
  TrapezoidRequest q = timed(M_PI / 2.0, 2.0, 0.25);
  q.path = PathKind::rotate;
  const MotionProfile p = make_trapezoid_motion(q);
  const WheelMotion w = wheel_motion(p, 1.0, kR, kB);
  // phi' = (pi/2) / 1.5 rad/s at cruise; w_R = b phi' / r = -w_L
  const double yaw = M_PI / 2.0 / 1.5;
  EXPECT_NEAR(w.w_right, kB * yaw / kR, 1e-13);
  EXPECT_DOUBLE_EQ(w.w_left, -w.w_right);
}

TEST(TrapezoidProfile, ArcKeepsTheWheelSpeedRatioOfItsRadius) {
  TrapezoidRequest q = timed(1.0, 2.0, 0.25);
  q.path = PathKind::arc;
  q.radius = 0.5;
  const MotionProfile p = make_trapezoid_motion(q);
  const double ratio = (0.5 + kB) / (0.5 - kB);  // w_R / w_L on a left turn of radius rho
  for (double t : {0.1, 1.0, 1.9}) {
    const WheelMotion w = wheel_motion(p, t, kR, kB);
    EXPECT_NEAR(w.w_right / w.w_left, ratio, 1e-12) << "t = " << t;
    if (t != 1.0) {  // no acceleration at cruise
      EXPECT_NEAR(w.a_right / w.a_left, ratio, 1e-12) << "t = " << t;
    }
  }
  // the centre moves at the path speed: (w_R + w_L) r / 2 = ds/dt
  EXPECT_NEAR(path_speed(wheel_motion(p, 1.0, kR, kB)), 1.0 / 1.5, 1e-14);
}

TEST(TrapezoidProfile, StartTimeDelaysTheMove) {
  TrapezoidRequest q = timed(1.0, 2.0, 0.25);
  q.start_time = 1.0;
  const TrapezoidMotion m = make_trapezoid_motion(q);
  EXPECT_DOUBLE_EQ(motion_end_time(m), 3.0);
  EXPECT_EQ(wheel_motion(MotionProfile{m}, 0.999, kR, kB).w_right, 0.0);
  EXPECT_GT(wheel_motion(MotionProfile{m}, 1.001, kR, kB).w_right, 0.0);
  EXPECT_NEAR(distance_travelled(m), 1.0, 1e-12);
}

TEST(TrapezoidProfile, BreakpointsAreTheFourCorners) {
  TrapezoidRequest q = timed(1.0, 4.0, 0.25);
  q.start_time = 0.5;
  std::vector<double> bps;
  append_motion_breakpoints(make_trapezoid_motion(q), 10.0, bps);
  EXPECT_EQ(bps, (std::vector<double>{0.5, 1.5, 3.5, 4.5}));
}

struct Impossible {
  std::string name;
  TrapezoidRequest request;
  std::string message;
};

class TrapezoidImpossible : public ::testing::TestWithParam<Impossible> {};

TEST_P(TrapezoidImpossible, IsRefusedWithItsReason) {
  try {
    make_trapezoid_motion(GetParam().request);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
  }
}

TrapezoidRequest with_limits(TrapezoidRequest q, double vmax, double amax) {
  q.max_speed = vmax;
  q.max_accel = amax;
  return q;
}

TrapezoidRequest only_duration() {
  TrapezoidRequest q = timed(1.0, 2.0, 0.25);
  q.accel_fraction = kNaN;
  return q;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, TrapezoidImpossible,
    ::testing::Values(
        Impossible{"zero_fraction", timed(1.0, 2.0, 0.0), "accel_fraction must be in (0, 0.5]"},
        Impossible{"fraction_above_half", timed(1.0, 2.0, 0.6), "accel_fraction must be in (0, 0.5]"},
        Impossible{"negative_fraction", timed(1.0, 2.0, -0.1), "accel_fraction must be in (0, 0.5]"},
        Impossible{"zero_distance", timed(0.0, 2.0, 0.25), "non-zero"},
        Impossible{"infinite_distance", timed(INFINITY, 2.0, 0.25), "non-zero and finite"},
        // 2 m in 2 s with f = 0.25 needs 4/3 m/s
        Impossible{"too_fast", with_limits(timed(2.0, 2.0, 0.25), 1.0, kNaN),
                   "needs a peak speed of 1.33"},
        // ... and an acceleration of (4/3) / 0.5 = 8/3 m/s^2
        Impossible{"too_hard", with_limits(timed(2.0, 2.0, 0.25), kNaN, 2.0),
                   "needs an acceleration of 2.66"},
        Impossible{"duration_without_fraction", only_duration(), "give both duration and accel_fraction"},
        Impossible{"speed_without_accel", limited(1.0, 1.0, kNaN), "give either duration"},
        Impossible{"nothing", limited(1.0, kNaN, kNaN), "give either duration"}),
    [](const auto& param_info) { return param_info.param.name; });

// ------------------------------------------------------------------------------------------------
// Splines

TEST(CubicSplineTable, InterpolatesItsKnotsAndIsContinuouslyDifferentiable) {
  const CubicSpline s = make_cubic_spline({0.0, 0.7, 1.5, 2.0, 3.2}, {0.0, 0.4, 0.1, 0.9, 0.3});
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  for (std::size_t k = 1; k + 1 < s.t.size(); ++k) {
    const double tk = s.t[k], h = 1e-7;
    s.eval(tk, v, d1, d2, d3);
    EXPECT_NEAR(v, s.y[k], 1e-15);
    EXPECT_NEAR(d1, s.d[k], 1e-14);
    // left and right limits of the value and the slope agree at an inner knot
    double vl = 0, d1l = 0, d2l = 0, d3l = 0, vr = 0, d1r = 0, d2r = 0, d3r = 0;
    s.eval(tk - h, vl, d1l, d2l, d3l);
    s.eval(tk + h, vr, d1r, d2r, d3r);
    // over +-h each quantity changes by at most h times the next derivative's magnitude (plus
    // its own rounding); a jump in v or v' would exceed that (v'' may jump: the curve is C1)
    EXPECT_NEAR(d1l, d1r, h * (std::abs(d2l) + std::abs(d2r)) + 1e-12);
    EXPECT_NEAR(vl, vr, h * (std::abs(d1l) + std::abs(d1r)) + 1e-12);
  }
  // zero slope at the first and last knots, so the acceleration is continuous with the held
  // values outside
  s.eval(1e-9, v, d1, d2, d3);
  EXPECT_NEAR(d1, 0.0, 1e-9 * std::abs(d2) + 1e-12);
  s.eval(3.2 - 1e-9, v, d1, d2, d3);
  EXPECT_NEAR(d1, 0.0, 1e-9 * std::abs(d2) + 1e-12);
}

TEST(CubicSplineTable, DerivativesMatchFiniteDifferences) {
  const CubicSpline s = make_cubic_spline({0.0, 1.0, 2.0, 3.0}, {0.0, 1.0, 0.0, 2.0});
  const double t = 1.3, h = 1e-5;
  double v = 0, d1 = 0, d2 = 0, d3 = 0, vp = 0, vm = 0, u = 0, d1p = 0, d1m = 0, d2p = 0, d2m = 0;
  s.eval(t, v, d1, d2, d3);
  s.eval(t + h, vp, d1p, d2p, u);
  s.eval(t - h, vm, d1m, d2m, u);
  // central differences of a cubic inside one piece: error h^2 f'''/6 for d1, exact for d2 (to
  // rounding)
  EXPECT_NEAR(d1, (vp - vm) / (2 * h), 1e-8);
  EXPECT_NEAR(d2, (d1p - d1m) / (2 * h), 1e-6);
  EXPECT_NEAR(d3, (d2p - d2m) / (2 * h), 1e-6);
}

TEST(CubicSplineTable, AnExtremumKnotGivesTheSmoothstep) {
  // y = 0, 1, 0 at t = 0, 1, 2: the middle knot is an extremum, so every slope is 0 and each piece
  // is the Hermite cubic with zero end slopes, 3 u^2 - 2 u^3 (rising) and its mirror (falling)
  const CubicSpline s = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 1.0, 0.0});
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  for (double t : {0.1, 0.5, 0.93, 1.2, 1.77}) {
    s.eval(t, v, d1, d2, d3);
    const double u = t < 1.0 ? t : 2.0 - t, sg = t < 1.0 ? 1.0 : -1.0;
    EXPECT_NEAR(v, 3.0 * u * u - 2.0 * u * u * u, 1e-15) << t;
    EXPECT_NEAR(d1, sg * (6.0 * u - 6.0 * u * u), 1e-14) << t;
    EXPECT_NEAR(d2, 6.0 - 12.0 * u, 1e-13) << t;
    EXPECT_NEAR(d3, -sg * 12.0, 1e-12) << t;
  }
}

TEST(CubicSplineTable, ReproducesLinearDataBetweenInnerKnots) {
  // on linear data every inner slope is the secant, so each piece between two inner knots is the
  // line itself
  const std::vector<double> ts = {0.0, 0.5, 1.7, 2.0, 3.1, 4.0};
  std::vector<double> ys;
  for (double t : ts) ys.push_back(0.25 - 0.8 * t);
  const CubicSpline s = make_cubic_spline(ts, ys);
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  for (double t : {0.6, 1.1, 1.9, 2.5, 3.0}) {
    s.eval(t, v, d1, d2, d3);
    EXPECT_NEAR(v, 0.25 - 0.8 * t, 1e-14) << t;
    EXPECT_NEAR(d1, -0.8, 1e-13) << t;
    EXPECT_NEAR(d2, 0.0, 1e-12) << t;
  }
}

TEST(CubicSplineTable, MonotoneDataGivesAMonotoneCurveWithinItsKnots) {
  // uneven steps, a flat stretch, a steep rise: the curve never decreases and each piece stays
  // within its two knot values (no overshoot), sampled at 1,000 points a piece
  const std::vector<double> ts = {0.0, 0.2, 1.0, 1.1, 2.5, 3.0, 3.05, 5.0};
  const std::vector<double> ys = {0.0, 0.0, 0.3, 2.0, 2.0, 2.1, 4.0, 4.2};
  const CubicSpline s = make_cubic_spline(ts, ys);
  double prev = -1.0, v = 0, d1 = 0, d2 = 0, d3 = 0;
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    for (int i = 0; i <= 1000; ++i) {
      const double t = ts[k] + (ts[k + 1] - ts[k]) * i / 1000.0;
      s.eval(t, v, d1, d2, d3);
      EXPECT_GE(v, prev - 1e-15) << t;
      EXPECT_GE(v, ys[k] - 1e-15) << t;
      EXPECT_LE(v, ys[k + 1] + 1e-15) << t;
      EXPECT_GE(d1, -1e-14) << t;
      prev = v;
    }
  }
}

TEST(CubicSplineTable, FlatDataStaysExactlyFlat) {
  // like examples/motion_table.toml's yaw rate, 0 from 0 to 1 s before it rises: the curve is
  // exactly 0 there (the C2 spline of earlier versions dipped to -0.082 rad/s)
  const CubicSpline s = make_cubic_spline({0.0, 1.0, 3.0, 5.0, 6.0}, {0.0, 0.0, 0.6, 0.6, 0.0});
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  for (double t : {0.1, 0.5, 0.999, 3.5, 4.9}) {
    s.eval(t, v, d1, d2, d3);
    EXPECT_EQ(v, t < 1.0 ? 0.0 : 0.6) << t;
    EXPECT_EQ(d1, 0.0) << t;
  }
}

TEST(CubicSplineTable, ConstantDataGivesAConstant) {
  const CubicSpline s = make_cubic_spline({0.0, 1.0, 4.0}, {0.7, 0.7, 0.7});
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  s.eval(2.5, v, d1, d2, d3);
  EXPECT_DOUBLE_EQ(v, 0.7);
  EXPECT_EQ(d1, 0.0);
}

TEST(CubicSplineTable, HoldsTheEndValuesOutside) {
  const CubicSpline s = make_cubic_spline({1.0, 2.0}, {0.5, 1.5});
  double v = 0, d1 = 0, d2 = 0, d3 = 0;
  s.eval(0.0, v, d1, d2, d3);
  EXPECT_EQ(v, 0.5);
  EXPECT_EQ(d1, 0.0);
  s.eval(9.0, v, d1, d2, d3);
  EXPECT_EQ(v, 1.5);
  EXPECT_EQ(d1, 0.0);
}

TEST(CubicSplineTable, RefusesTooFewOrUnorderedKnots) {
  EXPECT_THROW(make_cubic_spline({0.0}, {1.0}), std::invalid_argument);
  EXPECT_THROW(make_cubic_spline({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}), std::invalid_argument);
  EXPECT_THROW(make_cubic_spline({0.0, 1.0}, {1.0}), std::invalid_argument);
}

TEST(TableProfile, SpeedAndYawRateMapToWheelsByTheKinematics) {
  TableMotion tab;
  tab.columns = TableColumns::speed_yaw_rate;
  tab.first = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 0.5, 0.5});
  tab.second = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 0.2, 0.0});
  const MotionProfile p = tab;
  double v = 0, vd = 0, f = 0, fd = 0, u = 0;
  tab.first.eval(0.8, v, vd, u, u);
  tab.second.eval(0.8, f, fd, u, u);
  const WheelMotion w = wheel_motion(p, 0.8, kR, kB);
  EXPECT_NEAR(w.w_right, (v + kB * f) / kR, 1e-14);
  EXPECT_NEAR(w.w_left, (v - kB * f) / kR, 1e-14);
  EXPECT_NEAR(w.a_right, (vd + kB * fd) / kR, 1e-13);
  EXPECT_NEAR(w.a_left, (vd - kB * fd) / kR, 1e-13);
  EXPECT_DOUBLE_EQ(motion_end_time(p), 2.0);
}

TEST(TableProfile, PeakWheelSpeedFindsTheLargest) {
  TableMotion tab;
  tab.columns = TableColumns::wheel_speeds;
  tab.first = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 3.0, 0.0});
  tab.second = make_cubic_spline({0.0, 1.0, 2.0}, {0.0, -5.0, 0.0});
  // the curve never overshoots its knots, so the peak is the knot value |-5| itself
  EXPECT_NEAR(peak_wheel_speed(tab, kR, kB), 5.0, 1e-12);
}

}  // namespace
}  // namespace ddmr

// ------------------------------------------------------------------------------------------------
// Sequences of moves

namespace ddmr {
namespace {

std::vector<TrapezoidRequest> square_corner() {
  // 2 m straight in 4 s, a quarter turn in place in 2 s after a 0.5 s rest, 1 m on a 0.5 m arc
  TrapezoidRequest a = timed(2.0, 4.0, 0.25);
  TrapezoidRequest b = timed(M_PI / 2.0, 2.0, 0.3);
  b.path = PathKind::rotate;
  b.start_time = 0.5;
  TrapezoidRequest c = timed(1.0, 3.0, 0.2);
  c.path = PathKind::arc;
  c.radius = 0.5;
  return {a, b, c};
}

TEST(SequenceProfile, EachMoveStartsWhenTheOneBeforeEndsPlusItsRest) {
  const SequenceMotion q = make_sequence_motion(square_corner());
  ASSERT_EQ(q.moves.size(), 3u);
  EXPECT_EQ(q.moves[0].start_time, 0.0);
  EXPECT_EQ(q.moves[1].start_time, 4.5);
  EXPECT_EQ(q.moves[2].start_time, 6.5);
  EXPECT_EQ(motion_end_time(q), 9.5);
}

TEST(SequenceProfile, WheelMotionIsThatOfTheMoveAlone) {
  // the sequence at t is the single move started at the same time, and rest between moves
  const std::vector<TrapezoidRequest> reqs = square_corner();
  const SequenceMotion q = make_sequence_motion(reqs);
  for (std::size_t k = 0; k < reqs.size(); ++k) {
    TrapezoidRequest alone = reqs[k];
    alone.start_time = q.moves[k].start_time;
    const MotionProfile single = make_trapezoid_motion(alone);
    const double t0 = q.moves[k].start_time, t1 = t0 + q.moves[k].t_total;
    // [t0, t1): at t1 the next move may begin (right-continuous, as at every corner)
    for (int i = 0; i < 50; ++i) {
      const double t = t0 + (t1 - t0) * i / 50.0;
      const WheelMotion a = wheel_motion(q, t, kR, kB), b = wheel_motion(single, t, kR, kB);
      EXPECT_EQ(a.w_right, b.w_right) << k << " " << t;
      EXPECT_EQ(a.w_left, b.w_left) << k << " " << t;
      EXPECT_EQ(a.a_right, b.a_right) << k << " " << t;
    }
  }
  for (double t : {4.2, 4.4, 9.6, 20.0}) {  // the rest before move 2, and after the last
    const WheelMotion w = wheel_motion(q, t, kR, kB);
    EXPECT_EQ(w.w_right, 0.0) << t;
    EXPECT_EQ(w.w_left, 0.0) << t;
  }
}

TEST(SequenceProfile, TheMovesAddUpToTheirTargets) {
  // Simpson on the path speed and the yaw rate (piecewise quadratic between corners: exact up to
  // rounding when every corner is a node): 2 m + 1 m travelled, pi/2 + 1 m / 0.5 m turned
  const SequenceMotion q = make_sequence_motion(square_corner());
  std::vector<double> ts{0.0};
  append_motion_breakpoints(q, 100.0, ts);
  ts.push_back(motion_end_time(q));
  std::sort(ts.begin(), ts.end());
  double dist = 0.0, turn = 0.0;
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    const double a = ts[k], b = ts[k + 1], m = 0.5 * (a + b);
    // each corner value is taken from inside its interval (right-continuity at a corner)
    const double e = 1e-12 * (b - a);
    const WheelMotion wa = wheel_motion(q, a + e, kR, kB), wm = wheel_motion(q, m, kR, kB),
                      wb = wheel_motion(q, b - e, kR, kB);
    auto v = [](const WheelMotion& w) { return 0.5 * kR * (w.w_right + w.w_left); };
    auto f = [](const WheelMotion& w) { return kR * (w.w_right - w.w_left) / (2.0 * kB); };
    dist += (b - a) / 6.0 * (v(wa) + 4.0 * v(wm) + v(wb));
    turn += (b - a) / 6.0 * (f(wa) + 4.0 * f(wm) + f(wb));
  }
  EXPECT_NEAR(dist, 3.0, 1e-9);
  EXPECT_NEAR(turn, M_PI / 2.0 + 2.0, 1e-9);
}

TEST(SequenceProfile, ABadMoveIsNamed) {
  std::vector<TrapezoidRequest> reqs = square_corner();
  reqs[1].accel_fraction = 0.7;
  try {
    (void)make_sequence_motion(reqs);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("move 2: ", 0), 0u) << e.what();
  }
  EXPECT_THROW((void)make_sequence_motion({}), std::invalid_argument);
}

}  // namespace
}  // namespace ddmr
