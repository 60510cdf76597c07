// Speed planning along a path: the time-optimal motion under the robot's limits, as phases of
// constant jerk (docs/mission.md, "Speed planning").
//
// A path is cut at its turns into runs (lines and arcs driven without stopping) and turns in
// place; each is planned from rest to rest. On a run the speed cap of each segment is
//   v_cap = min(max_speed, max_yaw_rate / |k|, sqrt(max_lateral_accel / |k|),
//               r w_max / (1 + b |k|))                      (k: the segment's curvature)
// (with pure pursuit's regulation caps, when the follower asks for them), and the profile is the
// fastest one under the caps, max_accel and max_decel (and max_jerk when
// given): the forward-backward construction over the cap changes, exact (no sampling) because the
// caps are constant per segment. A turn is a trapezoid (or S-curve) in heading under
// turn_max_yaw_rate and turn_max_yaw_accel. A given duration lowers a common speed cap until the
// plan takes exactly that long.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "ddmr/inputs/path.hpp"

namespace ddmr {

/// The limits of one leg (infinity = none). Speeds in m/s, accelerations in m/s^2, yaw in rad/s.
struct SpeedLimits {
  static constexpr double none = std::numeric_limits<double>::infinity();
  double max_speed = 0.5;
  double max_accel = 0.5;
  double max_decel = 0.5;
  double max_yaw_rate = none;
  double max_lateral_accel = none;
  double max_jerk = none;             ///< m/s^3: an S-curve when finite
  double turn_max_yaw_rate = 1.0;     ///< in-place turns, rad/s
  double turn_max_yaw_accel = 2.0;    ///< in-place turns, rad/s^2
  double turn_max_yaw_jerk = none;    ///< in-place turns, rad/s^3
  /// The fastest wheel speed the motors reach, rad/s (from the motor at the supply or battery
  /// voltage; the mission layer fills it); none = not limited.
  double max_wheel_speed = none;
  double duration = std::numeric_limits<double>::quiet_NaN();  ///< s; NaN = as fast as allowed
  /// Pure pursuit's regulation as caps (follower.hpp, apply_pure_pursuit_regulation); 0 = off.
  /// On an arc of radius rho < regulated_min_radius: v_cap *= rho / regulated_min_radius, but
  /// not below regulated_min_speed.
  double regulated_min_radius = 0.0;  ///< m
  double regulated_min_speed = 0.0;   ///< m/s
  /// Within approach_dist of a run's end: v <= max(max_speed d / approach_dist,
  /// approach_min_speed), d the distance left (an exponential approach phase, exact).
  double approach_dist = 0.0;         ///< m
  double approach_min_speed = 0.0;    ///< m/s
};

/// The wheel geometry the plan's wheel speeds need.
struct WheelGeometry {
  double radius = 0.095;      ///< r, m
  double half_track = 0.165;  ///< b, m
};

/// One phase: a constant jerk from t0 to t1 on one segment (a run's segment or a turn).
struct PlanPhase {
  double t0 = 0.0, t1 = 0.0;  ///< s
  double p0 = 0.0;  ///< position at t0: arc length s (m) on a run, heading turned (rad) on a turn
  double v0 = 0.0;  ///< its rate at t0 (m/s or rad/s), >= 0 (the direction is in the segment)
  double a0 = 0.0;  ///< its acceleration at t0
  double jerk = 0.0;
  /// > 0: an exponential approach instead of a polynomial, rate v0 exp(-decay (t - t0)) (1/s);
  /// jerk and a0 are then unused (the acceleration is -decay times the rate).
  double decay = 0.0;
  std::size_t segment = 0;  ///< index into Path::segments()
};

/// The planned state at one time.
struct PlanState {
  Pose2 pose;                 ///< where the plan is
  double s = 0.0;             ///< arc length, m
  double speed = 0.0;         ///< v, m/s (signed: > 0 forward)
  double accel = 0.0;         ///< v', m/s^2
  double yaw_rate = 0.0;      ///< phi', rad/s
  double yaw_accel = 0.0;     ///< phi'', rad/s^2
  double curvature = 0.0;     ///< of the path at s, 1/m (0 on a turn)
  bool turning = false;       ///< on a turn in place
  /// The plan moves at t or right after it (the right limit: v > 0, or v = 0 with v' > 0, or
  /// v = v' = 0 with v'' > 0), so that a law switching on it is right-continuous where a run
  /// starts from rest (t = 0, after a stop).
  bool moving = false;
  std::size_t segment = 0;
};

/// The time-optimal plan of one path.
class SpeedPlan {
 public:
  SpeedPlan() = default;
  SpeedPlan(Path path, std::vector<PlanPhase> phases);

  const Path& path() const { return path_; }
  const std::vector<PlanPhase>& phases() const { return phases_; }
  /// Duration of the motion, s.
  double duration() const { return phases_.empty() ? 0.0 : phases_.back().t1; }
  /// The planned state at t (at rest at the start before 0 and at the end after duration()).
  PlanState at(double t) const;
  /// The phase boundaries in (0, duration()): where accelerations (or jerks) jump.
  std::vector<double> breakpoints() const;
  /// The plan's peak speed (m/s) and yaw rate (rad/s) magnitudes.
  double peak_speed() const;
  double peak_yaw_rate() const;

 private:
  Path path_;
  std::vector<PlanPhase> phases_;
};

/// The plan; throws std::invalid_argument when the limits allow no motion (a zero cap) or the
/// duration is shorter than the fastest plan ("duration 3 s is shorter than the fastest plan,
/// 4.2 s").
SpeedPlan plan_speed(const Path& path, const SpeedLimits& limits, const WheelGeometry& wheels);

/// The planned wheel speeds of a state: w_R = (v + b phi') / r, w_L = (v - b phi') / r, with
/// their accelerations (rad/s, rad/s^2).
void planned_wheel_speeds(const PlanState& s, const WheelGeometry& wheels, double& w_right,
                          double& w_left, double& a_right, double& a_left);

}  // namespace ddmr
