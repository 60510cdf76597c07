// (plan, pose, speed, t) => (wheel-speed references): the path followers (follower.hpp)
#include "ddmr/inputs/follower.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ddmr {
namespace {

/// sin(x) / x, 1 at 0 (its Taylor series below 1e-4, where the quotient loses digits).
double sinc(double x) {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

/// (x_c, y_c): the point q in the frame of pose p (x forward, y left).
void to_robot_frame(const Pose2& p, double qx, double qy, double& xc, double& yc) {
  const double dx = qx - p.x, dy = qy - p.y;
  const double c = std::cos(p.heading), s = std::sin(p.heading);
  xc = c * dx + s * dy;
  yc = -s * dx + c * dy;
}

/// The run (lines and arcs between turns) that holds segment k: its arc-length span
/// [s_lo, s_hi], its end pose (before a turn that follows it) and its last segment (null for a
/// turn, whose span is its single s).
void run_span(const Path& path, std::size_t k, double& s_lo, double& s_hi, Pose2& end,
              const PathSegment*& last) {
  const auto& seg = path.segments();
  if (seg.empty()) {
    s_lo = s_hi = 0.0;
    end = Pose2{};
    last = nullptr;
    return;
  }
  k = std::min(k, seg.size() - 1);
  if (seg[k].kind == SegmentKind::turn) {
    s_lo = s_hi = seg[k].s_start;
    end = seg[k].start;
    last = nullptr;
    return;
  }
  std::size_t lo = k, hi = k;
  while (lo > 0 && seg[lo - 1].kind != SegmentKind::turn) --lo;
  while (hi + 1 < seg.size() && seg[hi + 1].kind != SegmentKind::turn) ++hi;
  s_lo = seg[lo].s_start;
  s_hi = seg[hi].s_start + seg[hi].length;
  end = pose_along(seg[hi], seg[hi].length);
  last = &seg[hi];
}

/// Half-width of the projection window around the plan's arc length, m: the farthest the robot
/// can be from the plan's point and still be projected onto the right stretch of a path that
/// crosses itself.
double projection_window(const FollowerParams& f) {
  return std::max(f.pure_pursuit.max_lookahead_dist, f.pure_pursuit.lookahead_dist) + 1.0;
}

/// The plan's speed and yaw-rate jerks at t (m/s^3, rad/s^3): the constant jerk of the phase
/// that holds t (right-continuous), or the exponential's second derivative.
void plan_jerks(const SpeedPlan& plan, double t, double& v_jerk, double& yaw_jerk) {
  v_jerk = yaw_jerk = 0.0;
  const auto& ph = plan.phases();
  const auto it = std::upper_bound(ph.begin(), ph.end(), t,
                                   [](double tq, const PlanPhase& q) { return tq < q.t0; });
  if (it == ph.begin()) return;
  const PlanPhase& q = *(it - 1);
  if (!(t < q.t1)) return;
  // rate = v0 exp(-d tau): its second derivative d^2 rate; else the constant jerk
  const double j = q.decay > 0.0 ? q.decay * q.decay * q.v0 * std::exp(-q.decay * (t - q.t0))
                                 : q.jerk;
  const auto& seg = plan.path().segments();
  if (q.segment >= seg.size()) return;
  const PathSegment& g = seg[q.segment];
  if (g.kind == SegmentKind::turn) {
    yaw_jerk = g.angle < 0.0 ? -j : j;
  } else {
    // constant curvature on the segment: phi''' = k v''
    v_jerk = j;
    yaw_jerk = g.curvature * j;
  }
}

/// w_R = (v + b w) / r, w_L = (v - b w) / r, for speeds, accelerations and jerks alike.
void to_wheels(double v, double w, const WheelGeometry& g, double& right, double& left) {
  right = (v + g.half_track * w) / g.radius;
  left = (v - g.half_track * w) / g.radius;
}

}  // namespace

namespace {

/// pure_pursuit with the plan's states at t (st) and where the command is due (nx, at t_command)
/// given: a sampled follower reads each plan state once, at the sample that it ends and at the
/// one it starts.
PurePursuitPoint pure_pursuit_on(const SpeedPlan& plan, const PurePursuitParams& pp,
                                 const Pose2& p, double v_now, const PlanState& st,
                                 const PlanState& nx, double t_command) {
  PurePursuitPoint out;
  const Path& path = plan.path();
  // L = clamp(|v| t_l, L_min, L_max) when velocity-scaled, else lookahead_dist
  out.lookahead = pp.use_velocity_scaled_lookahead_dist
                      ? std::clamp(std::abs(v_now) * pp.lookahead_time, pp.min_lookahead_dist,
                                   pp.max_lookahead_dist)
                      : pp.lookahead_dist;
  // the carrot on the run the plan is on: the circle of radius L about the robot cut by the path
  // ahead of the robot's projection, or the run's end when that is nearer than L
  double s_lo = 0.0, s_hi = 0.0;
  Pose2 run_end;
  const PathSegment* run_last = nullptr;
  run_span(path, nx.segment, s_lo, s_hi, run_end, run_last);  // the run the command is due on
  const double w = std::max(pp.max_lookahead_dist, pp.lookahead_dist) + 1.0;
  const double a = std::clamp(st.s - w, s_lo, s_hi), b = std::clamp(st.s + w, s_lo, s_hi);
  const PathProjection proj = path.project(p, a, b);
  const std::optional<double> hit = path.circle_intersection(p.x, p.y, out.lookahead, proj.s);
  if (hit && *hit <= s_hi) {
    out.carrot_s = *hit;
    out.carrot = path.pose_at(out.carrot_s);
  } else {
    // the run's end is inside the circle: the carrot goes on along the end's tangent, E + l u
    // with |E + l u - P| = L (the larger root; one is >= 0 when |E - P| < L), so that the
    // curvature stays bounded and the robot arrives on the end's heading (Nav2's
    // interpolate_curvature_after_goal); the end itself when the robot is farther than L
    out.carrot = run_end;
    // (a line ends on its start heading: its cached direction)
    double ux = 0.0, uy = 0.0;
    if (run_last != nullptr && run_last->kind == SegmentKind::line) {
      start_direction(*run_last, ux, uy);
    } else {
      ux = std::cos(out.carrot.heading);
      uy = std::sin(out.carrot.heading);
    }
    const double ex = out.carrot.x - p.x, ey = out.carrot.y - p.y;
    const double half_b = ux * ex + uy * ey, c = ex * ex + ey * ey - out.lookahead * out.lookahead;
    const double l = c < 0.0 ? -half_b + std::sqrt(half_b * half_b - c) : 0.0;
    out.carrot.x += l * ux;
    out.carrot.y += l * uy;
    out.carrot_s = s_hi + l;
  }
  double xc = 0.0, yc = 0.0;
  to_robot_frame(p, out.carrot.x, out.carrot.y, xc, yc);
  // k = 2 y_c / (x_c^2 + y_c^2)
  const double d2 = xc * xc + yc * yc;
  out.curvature = d2 > 0.0 ? 2.0 * yc / d2 : 0.0;
  if (!(t_command < plan.duration())) return out;  // after the plan: at rest
  if (nx.turning) {
    // a planned turn in place: the planned yaw rate, with feedback on the planned heading
    out.command.omega = nx.yaw_rate + pp.turn_heading_gain * wrap_angle(st.pose.heading - p.heading);
    return out;
  }
  // rotate toward the carrot in place when it is too far off the heading (Nav2's
  // shouldRotateToPath), while the plan moves (its right limit: at a start from rest the law is
  // the one that holds right after, else the right-hand side jumps there and the integrator's
  // steps from it fail, docs/mission.md)
  const double angle = std::atan2(yc, xc);
  if (pp.use_rotate_to_heading && nx.moving && d2 > 0.0 &&
      std::abs(angle) > pp.rotate_to_heading_min_angle) {
    out.rotating = true;
    out.command.omega = std::copysign(pp.rotate_to_heading_angular_vel, angle);
    return out;
  }
  // v = the plan's speed (its caps hold the regulation), less the robot's lead on the plan (a
  // robot that cut a corner waits for the plan instead of driving past the run's end), omega = k v
  const double lead = std::max(0.0, proj.s - st.s);
  out.command.v =
      nx.speed > 0.0 ? std::max(0.0, nx.speed - lead / pp.progress_time_constant) : nx.speed;
  out.command.omega = out.curvature * out.command.v;
  return out;
}

}  // namespace

PurePursuitPoint pure_pursuit(const SpeedPlan& plan, const PurePursuitParams& pp, const Pose2& p,
                              double v_now, double t, double t_command) {
  const PlanState st = plan.at(t);
  // the plan's speeds where the command is due (a sampled follower's next sample)
  if (std::isnan(t_command)) t_command = t;
  return pure_pursuit_on(plan, pp, p, v_now, st, t_command == t ? st : plan.at(t_command),
                         t_command);
}

UnicycleCommand ramsete(const PlanState& desired, const RamseteParams& g, const Pose2& p) {
  // the error in the robot's frame
  double ex = 0.0, ey = 0.0;
  to_robot_frame(p, desired.pose.x, desired.pose.y, ex, ey);
  const double ephi = wrap_angle(desired.pose.heading - p.heading);
  const double vd = desired.speed, wd = desired.yaw_rate;
  // k = 2 zeta sqrt(w_d^2 + b v_d^2)
  const double k = 2.0 * g.zeta * std::sqrt(wd * wd + g.b * vd * vd);
  // v = v_d cos(e_phi) + k e_x,  w = w_d + k e_phi + b v_d sinc(e_phi) e_y
  UnicycleCommand c;
  c.v = vd * std::cos(ephi) + k * ex;
  c.omega = wd + k * ephi + g.b * vd * sinc(ephi) * ey;
  return c;
}

void apply_pure_pursuit_regulation(const PurePursuitParams& pp, SpeedLimits& limits) {
  if (pp.use_regulated_linear_velocity_scaling) {
    limits.regulated_min_radius = pp.regulated_linear_scaling_min_radius;
    limits.regulated_min_speed = pp.regulated_linear_scaling_min_speed;
  } else {
    limits.regulated_min_radius = limits.regulated_min_speed = 0.0;
  }
  if (pp.approach_velocity_scaling_dist > 0.0) {
    limits.approach_dist = pp.approach_velocity_scaling_dist;
    limits.approach_min_speed = pp.min_approach_linear_velocity;
  } else {
    limits.approach_dist = limits.approach_min_speed = 0.0;
  }
}

namespace {

/// The plan's wheel motion for its state st at t.
WheelMotion planned_motion(const SpeedPlan& plan, const PlanState& st, const WheelGeometry& g,
                           double t) {
  WheelMotion w;
  planned_wheel_speeds(st, g, w.w_right, w.w_left, w.a_right, w.a_left);
  double vj = 0.0, fj = 0.0;
  plan_jerks(plan, t, vj, fj);
  to_wheels(vj, fj, g, w.j_right, w.j_left);
  return w;
}

}  // namespace

WheelMotion planned_wheel_motion(const SpeedPlan& plan, const WheelGeometry& wheels, double t) {
  return planned_motion(plan, plan.at(t), wheels, t);
}

namespace {

/// The command of a pose-feedback law (pure_pursuit, ramsete) at pose p, with the plan's state st
/// at the time of the errors and nx where the command is due (t_command); sets `rotating` when
/// pure pursuit turns in place toward its carrot.
UnicycleCommand law_command(const FollowerMotion& f, const PlanState& st, const PlanState& nx,
                            const Pose2& p, double v_now, double t_command, bool& rotating) {
  rotating = false;
  if (f.params.type == FollowerType::pure_pursuit) {
    const PurePursuitPoint q =
        pure_pursuit_on(*f.plan, f.params.pure_pursuit, p, v_now, st, nx, t_command);
    rotating = q.rotating;
    return q.command;
  }
  // RAMSETE: the errors against the plan's pose at t, its speeds where the command is due
  PlanState desired = st;
  desired.speed = nx.speed;
  desired.yaw_rate = nx.yaw_rate;
  return ramsete(desired, f.params.ramsete, p);
}

}  // namespace

WheelMotion follower_wheel_motion(const FollowerMotion& f, const Pose2& p, double v_now,
                                  double t) {
  const SpeedPlan& plan = *f.plan;
  const PlanState st = plan.at(t);
  // the feedforward: the plan's wheel accelerations and jerks
  WheelMotion w = planned_motion(plan, st, f.wheels, t);
  if (f.params.type == FollowerType::ideal) return w;
  bool rotating = false;
  const UnicycleCommand c = law_command(f, st, st, p, v_now, t, rotating);
  if (rotating) w.a_right = w.a_left = w.j_right = w.j_left = 0.0;  // a constant rate
  to_wheels(c.v, c.omega, f.wheels, w.w_right, w.w_left);
  return w;
}

void append_follower_samples(const FollowerParams& f, double t_end, std::vector<double>& out) {
  if (!follower_is_sampled(f)) return;
  // t_k = k T, T = 1 / f, from the index (no drift of a running sum), as the output clock forms
  // its row times (SampleClock): rows every T then fall on the samples exactly
  const double period = 1.0 / f.controller_frequency;
  for (std::uint64_t k = 1;; ++k) {
    const double t = static_cast<double>(k) * period;
    if (!(t < t_end)) break;
    out.push_back(t);
  }
}

bool follower_samples_at(const FollowerMotion& f, double t) {
  if (!follower_is_sampled(f.params)) return false;
  if (!(t < f.plan->duration())) return true;
  const double period = 1.0 / f.params.controller_frequency;
  return std::abs(t - std::round(t / period) * period) <= 1e-9;
}

void SampledReference::at(double t, double& right, double& left, double& a_right,
                          double& a_left) const {
  const double h = t1 - t0;
  if (!(h > 0.0)) {
    right = r1[0];
    left = r1[1];
    a_right = a_left = 0.0;
    return;
  }
  // r = r0 + (r1 - r0) (t - t0) / h on [t0, t1], r1 after
  const double u = std::clamp((t - t0) / h, 0.0, 1.0);
  right = r0[0] + (r1[0] - r0[0]) * u;
  left = r0[1] + (r1[1] - r0[1]) * u;
  a_right = t < t1 ? (r1[0] - r0[0]) / h : 0.0;
  a_left = t < t1 ? (r1[1] - r0[1]) / h : 0.0;
}

WheelMotion SampledReference::motion(double t) const {
  WheelMotion w;
  at(t, w.w_right, w.w_left, w.a_right, w.a_left);
  return w;
}

void follower_sample(const FollowerMotion& f, const Pose2& p, double v_now, double t,
                     SampledReference& ref) {
  // the ramp starts where the reference is now (0 at the run's first sample: legs start at rest)
  double r = 0.0, l = 0.0, ar = 0.0, al = 0.0;
  if (ref.started) ref.at(t, r, l, ar, al);
  const double last_t1 = ref.t1;  // where the last sample's command was due
  ref.r0 = {r, l};
  ref.t0 = t;
  const double T = f.plan->duration();
  // the next sample instant exactly as the run's segment bounds have it, (k + 1) T
  const double period = 1.0 / f.params.controller_frequency;
  const double k = std::round(t / period);
  ref.t1 = std::min((k + 1.0) * period, T);
  if (!(t < T)) {
    ref.t1 = t;  // after the plan: at rest
    ref.r1 = {0.0, 0.0};
    ref.started = true;
    ref.has_plan = false;
    return;
  }
  // the law's errors at the sample, the plan's speeds where the command is due: the plan's state
  // at t is the one the last sample read where its command was due, when that was t
  const bool known = ref.has_plan && last_t1 == t;
  ref.plan_t0 = known ? ref.plan_t1 : f.plan->at(t);
  ref.plan_t1 = ref.t1 == t ? ref.plan_t0 : f.plan->at(ref.t1);
  ref.has_plan = true;
  bool rotating = false;
  const UnicycleCommand c =
      law_command(f, ref.plan_t0, ref.plan_t1, p, v_now, ref.t1, rotating);
  to_wheels(c.v, c.omega, f.wheels, ref.r1[0], ref.r1[1]);
  ref.started = true;
}

void follower_sample_if_due(const FollowerMotion& f, const Pose2& p, double v_now, double t,
                            SampledReference& ref) {
  if (!ref.started || follower_samples_at(f, t)) follower_sample(f, p, v_now, t, ref);
}

PathProjection follower_projection(const FollowerMotion& f, const Pose2& p, double t) {
  return follower_projection(f, p, f.plan->at(t));
}

PathProjection follower_projection(const FollowerMotion& f, const Pose2& p, const PlanState& st) {
  const Path& path = f.plan->path();
  const double s = st.s, w = projection_window(f.params);
  return path.project(p, std::max(0.0, s - w), std::min(path.length(), s + w));
}

}  // namespace ddmr
