// Path followers: the laws that turn a planned path and the robot's pose into the wheel-speed
// references of the speed controller (sim/control.hpp) (docs/mission.md, "Followers").
//
//   ideal         the plan's wheel speeds, open loop in the pose (today's [motion] behaviour)
//   pure_pursuit  regulated pure pursuit (Nav2's parameter names and defaults): steer by the
//                 curvature to the carrot, k = 2 y_c / (x_c^2 + y_c^2) (robot frame), at the
//                 plan's speed; rotate in place toward the carrot when it is more than
//                 rotate_to_heading_min_angle off and use_rotate_to_heading is set
//   ramsete       the RAMSETE tracker on the plan's pose (x_d, y_d, phi_d) and (v_d, w_d):
//                   k = 2 zeta sqrt(w_d^2 + b v_d^2)
//                   v = v_d cos(e_phi) + k e_x,   w = w_d + k e_phi + b v_d sinc(e_phi) e_y
//
// The laws are stateless functions of (plan, pose, speed, t). pure_pursuit and ramsete run as
// Nav2's controller server runs them: sampled at controller_frequency (20 Hz) and held between
// samples (zero-order hold, the wheel-speed references constant, no feedforward acceleration);
// controller_frequency = 0 evaluates them inside the ODE right-hand side, as a continuous-time
// controller. `ideal` is always the plan's continuous wheel motion. Pure pursuit's speed regulation (curvature,
// approach) is put into the plan as speed caps (speed_plan.hpp), so that the robot keeps to the
// plan's timing and a leg ends where its plan ends.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "ddmr/inputs/path.hpp"
#include "ddmr/inputs/speed_plan.hpp"
#include "ddmr/inputs/wheel_motion.hpp"

namespace ddmr {

enum class FollowerType { ideal, pure_pursuit, ramsete };

/// Regulated pure pursuit; names and defaults are Nav2's (nav2_regulated_pure_pursuit_controller).
struct PurePursuitParams {
  double lookahead_dist = 0.6;       ///< m, when the lookahead is not velocity-scaled
  double min_lookahead_dist = 0.3;   ///< m
  double max_lookahead_dist = 0.9;   ///< m
  double lookahead_time = 1.5;       ///< s: lookahead = |v| lookahead_time, clamped, when scaled
  bool use_velocity_scaled_lookahead_dist = false;
  bool use_regulated_linear_velocity_scaling = true;
  double regulated_linear_scaling_min_radius = 0.9;  ///< m: slow down on tighter curves
  double regulated_linear_scaling_min_speed = 0.25;  ///< m/s: not below this when slowed
  bool use_rotate_to_heading = true;
  double rotate_to_heading_angular_vel = 1.8;  ///< rad/s
  double rotate_to_heading_min_angle = 0.785;  ///< rad
  double approach_velocity_scaling_dist = 1.0;  ///< m: slow down this close to the goal
  double min_approach_linear_velocity = 0.05;   ///< m/s
  /// ddmr's own (Nav2 has no planned turns): on a planned turn in place, the yaw rate is the
  /// planned one plus this gain (1/s) times the heading error against the planned heading.
  double turn_heading_gain = 3.0;
  /// ddmr's own (Nav2 drives to a goal tolerance, not along a timed plan): a robot whose
  /// projection leads the plan's arc length by d > 0 (it cut a corner) drives at
  /// max(0, v_plan - d / progress_time_constant) until the plan catches up, so that it stops at
  /// a run's end instead of driving past it; s.
  double progress_time_constant = 0.5;
};

/// RAMSETE gains: b (rad^2/m^2) and zeta (1), the defaults of WPILib's RamseteController.
struct RamseteParams {
  double b = 2.0;
  double zeta = 0.7;
};

struct FollowerParams {
  FollowerType type = FollowerType::pure_pursuit;
  /// Hz: the rate at which pure_pursuit and ramsete are evaluated, the command held between
  /// samples (Nav2 controller_server's name and default); 0 = continuous. `ideal` ignores it.
  double controller_frequency = 20.0;
  /// The highest controller_frequency accepted, Hz: every sample is a segment of the run (Nav2's
  /// controllers run at 10 to 100 Hz).
  static constexpr double kMaxControllerFrequency = 1000.0;
  PurePursuitParams pure_pursuit;
  RamseteParams ramsete;
};

/// A unicycle command: forward speed (m/s) and yaw rate (rad/s).
struct UnicycleCommand {
  double v = 0.0;
  double omega = 0.0;
};

/// The pure-pursuit law's working values at one pose.
struct PurePursuitPoint {
  double lookahead = 0.0;   ///< m
  double curvature = 0.0;   ///< 1/m, toward the carrot
  /// World frame (heading: the path's there). Where the run's end is nearer than the lookahead,
  /// the carrot is on the end's tangent line past it, at the lookahead from the robot.
  Pose2 carrot;
  double carrot_s = 0.0;    ///< arc length of the carrot, m (past the run's end: end + distance)
  bool rotating = false;    ///< rotating in place toward the carrot
  UnicycleCommand command;
};

/// Regulated pure pursuit at pose p with measured forward speed v_now (m/s) at time t.
/// t_command: where the command is due, if not at t (a sampled follower's next sample): the plan's
/// speed, yaw rate, turn and end are read there, the errors (lead, heading, carrot) at t.
PurePursuitPoint pure_pursuit(const SpeedPlan& plan, const PurePursuitParams& pp, const Pose2& p,
                              double v_now, double t,
                              double t_command = std::numeric_limits<double>::quiet_NaN());

/// RAMSETE against the planned state.
UnicycleCommand ramsete(const PlanState& desired, const RamseteParams& g, const Pose2& p);

/// The speed caps pure pursuit's regulation puts into a leg's plan (curvature and approach).
void apply_pure_pursuit_regulation(const PurePursuitParams& pp, SpeedLimits& limits);

/// A follower driving a plan: the alternative of MotionProfile (profile.hpp) that missions use.
/// The simulation (sim/control.hpp) sets `wheels` to the robot's wheel radius and half track.
struct FollowerMotion {
  std::shared_ptr<const SpeedPlan> plan;  ///< never null in a run (validate_scenario checks)
  FollowerParams params;
  WheelGeometry wheels;  ///< converts (v, omega) to wheel speeds
};

/// The plan's wheel motion at t: speeds and accelerations (planned_wheel_speeds) and the jerks of
/// its phases, w''_R = (v'' + b phi''') / r, w''_L = (v'' - b phi''') / r.
WheelMotion planned_wheel_motion(const SpeedPlan& plan, const WheelGeometry& wheels, double t);

/// The wheel-speed references at pose p, measured speed v_now (m/s), time t: the follower's
/// command as wheel speeds, with the plan's wheel accelerations (the controller's feedforward).
/// For `ideal`, exactly the plan's wheel motion, whatever the pose.
WheelMotion follower_wheel_motion(const FollowerMotion& f, const Pose2& p, double v_now, double t);

/// True if the follower is sampled: pure_pursuit or ramsete with controller_frequency > 0.
inline bool follower_is_sampled(const FollowerParams& f) {
  return f.type != FollowerType::ideal && f.controller_frequency > 0.0;
}

/// The sample instants k / controller_frequency, 0 < t < t_end, of a sampled follower (appended).
void append_follower_samples(const FollowerParams& f, double t_end, std::vector<double>& out);

/// True if a sampled follower takes a sample at t: one of its instants k / controller_frequency
/// (k >= 0, to 1e-9 s: the run's segment bounds merge corners closer than 1e-12 of the run's
/// duration), or the plan's end and after (the command to rest).
bool follower_samples_at(const FollowerMotion& f, double t);

/// A sampled follower's wheel-speed reference between two samples: a ramp from r0 at t0 (where
/// the reference was at the sample) to the command r1 at t1 (the next sample, or the plan's end),
/// r1 after; its slope is the feedforward acceleration (rad/s, s).
struct SampledReference {
  double t0 = 0.0, t1 = 0.0;
  std::array<double, 2> r0{}, r1{};  ///< right, left
  bool started = false;              ///< a sample was taken
  /// The plan's states at t0 and t1 that the last sample read (if has_plan: a sample before the
  /// plan's end), so that the next sample and the run's rows at t0 do not read them again.
  PlanState plan_t0, plan_t1;
  bool has_plan = false;
  void at(double t, double& right, double& left, double& a_right, double& a_left) const;
  WheelMotion motion(double t) const;
};

/// A sampled follower's sample at t from pose p and measured speed v_now (m/s): the law's errors
/// at t, the plan's speeds at the next sample t1 = min(t + 1 / controller_frequency, plan end),
/// and the reference ramps from its value at t to that command by t1 (a first-order hold: a robot
/// on its plan gets the plan's own speeds at the samples, and is at rest at the plan's end); at
/// or after the plan's end the command is rest.
void follower_sample(const FollowerMotion& f, const Pose2& p, double v_now, double t,
                     SampledReference& ref);

/// follower_sample at t if a sample falls there (follower_samples_at) or none was taken yet: what
/// a run does at the start of each of its segments, whose bounds include every sample instant.
void follower_sample_if_due(const FollowerMotion& f, const Pose2& p, double v_now, double t,
                            SampledReference& ref);

/// The robot's errors against the path at pose p and time t: the projection in a window around the
/// plan's arc length at t (so that a path crossing itself is not ambiguous).
PathProjection follower_projection(const FollowerMotion& f, const Pose2& p, double t);
/// The same with the plan's state at that time given (a sampled follower's plan_t0 at t0).
PathProjection follower_projection(const FollowerMotion& f, const Pose2& p, const PlanState& st);

}  // namespace ddmr
