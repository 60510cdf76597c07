// Velocity profiles: the motion a planner asks for, as wheel speeds and their derivatives.
//
//   kinematics (docs/models.md section 4):  w_R = (v + b phi') / r,  w_L = (v - b phi') / r
//
// A trapezoidal profile moves a path coordinate s (distance along a line or an arc, or the heading
// for a rotation in place) from 0 to its target with constant acceleration, cruise, constant
// deceleration. Tables of (t, v, phi') or (t, w_R, w_L) are interpolated by Steffen's monotone
// cubic (Steffen 1990), with zero slope at both ends: between two knots the curve stays between
// their values (no overshoot where the data is monotone, flat where it is flat), speeds and
// accelerations are continuous everywhere, also where the table meets the values held before and
// after it (C1), so a motor with inductance can follow a table from rest; jerks jump at the knots.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "ddmr/inputs/follower.hpp"
#include "ddmr/inputs/wheel_motion.hpp"
#include "ddmr/model/params.hpp"

namespace ddmr {

/// Which path a trapezoidal profile follows.
enum class PathKind {
  straight,  ///< along the initial heading; s is the distance, m
  rotate,    ///< in place; s is the heading change, rad
  arc        ///< on a circle of signed radius (> 0 turns left); s is the distance, m
};

/// A trapezoidal profile of s: rise over t_accel, cruise, fall over t_accel; rest afterwards.
struct TrapezoidMotion {
  PathKind path = PathKind::straight;
  double target = 0.0;      ///< distance (m) or angle (rad); sign gives the direction
  double radius = 0.0;      ///< arc radius, m (arc only)
  double t_accel = 0.0;     ///< duration of the acceleration (and deceleration), s
  double t_total = 0.0;     ///< duration of the move, s
  double peak_rate = 0.0;   ///< cruise ds/dt (m/s or rad/s), signed
  double start_time = 0.0;  ///< rest before the move, s
};

/// A monotone piecewise cubic (Steffen 1990) through (t_k, y_k) with zero slope at the first and
/// last knot: C1, each piece within its two knot values, held at the end values outside.
struct CubicSpline {
  std::vector<double> t, y, d;  ///< knots, values, first derivatives at the knots
  /// Value, first, second and third derivative at time t (held at the end values outside).
  void eval(double tq, double& v, double& d1, double& d2, double& d3) const;
};

/// What a table's two columns hold.
enum class TableColumns { speed_yaw_rate, wheel_speeds };

/// A tabulated motion: (t, v m/s, phi' rad/s) or (t, w_R, w_L rad/s), spline-interpolated.
struct TableMotion {
  TableColumns columns = TableColumns::speed_yaw_rate;
  CubicSpline first, second;  ///< v and phi', or w_R and w_L
};

/// Trapezoidal moves one after another (straight moves, turns in place, arcs), each from rest to
/// rest: a chained sequence of moves. Each move's start_time is absolute (s) and not before the
/// end of the move ahead of it.
struct SequenceMotion {
  std::vector<TrapezoidMotion> moves;
};

/// A velocity profile, or a path follower driving a speed plan (follower.hpp): for a follower
/// the functions below give the plan's wheel motion, end time and corners, and the controller
/// asks follower_wheel_motion for the state-dependent reference.
using MotionProfile = std::variant<TrapezoidMotion, TableMotion, SequenceMotion, FollowerMotion>;

/// The limits and targets a user gives for a trapezoidal move (NaN = not given).
struct TrapezoidRequest {
  PathKind path = PathKind::straight;
  double target = 0.0;          ///< distance (m) or angle (rad)
  double radius = 0.0;          ///< arc radius, m
  double duration = 0.0;        ///< s, or NaN
  double accel_fraction = 0.0;  ///< of the duration spent accelerating, (0, 0.5], or NaN
  double max_speed = 0.0;       ///< m/s or rad/s, or NaN
  double max_accel = 0.0;       ///< m/s^2 or rad/s^2, or NaN
  double start_time = 0.0;      ///< s
};

/// Builds the profile; the message of a std::invalid_argument says what is impossible.
TrapezoidMotion make_trapezoid_motion(const TrapezoidRequest& req);

/// Builds the moves one after another: move k starts when move k-1 ends, after a rest of its own
/// start_time (s). Throws std::invalid_argument naming the move ("move 2: ...").
SequenceMotion make_sequence_motion(const std::vector<TrapezoidRequest>& moves);

/// Builds the monotone cubic with zero end slopes; at least 2 knots with increasing times.
CubicSpline make_cubic_spline(std::vector<double> t, std::vector<double> y);

/// Wheel speeds and derivatives of the profile at time t, for wheel radius r and half track b.
WheelMotion wheel_motion(const MotionProfile& p, double t, double r, double b);

/// The time the profile ends (the last corner or knot), s.
double motion_end_time(const MotionProfile& p);

/// The profile's corners in (0, t_end): accelerations jump there (trapezoid) or jerks (spline).
void append_motion_breakpoints(const MotionProfile& p, double t_end, std::vector<double>& out);

/// The largest |w_R|, |w_L| over the profile, rad/s (sampled at corners and knots).
double peak_wheel_speed(const MotionProfile& p, double r, double b);

}  // namespace ddmr
