// The exact path under speed control (docs/exact.md, "Speed control"). Per wheel j (control.hpp):
//
//   e_j = r_j(t) - w_j,  u_j = V_ff,j(t) + k_p e_j + k_i z_j,  z_j' = e_j,  V_j = u_j (|u_j| < V_s)
//
// With L = 0 and linear wheel dynamics (k = 0 or per wheel) and no power-train mode, each drive
// mode m (sum and difference, or one per wheel) is the 2-state system x = (w_m, z_m) of
// exact_loop_mode.hpp, with r and V_ff affine in t between the profile's corners. This file is
// the run loop (the intervals, the rows, the ledger, the tracking report), the declines and the
// entry points; the scan of an interval is exact_control_scan.cpp. A controller output reaching
// V_s declines the run (the ODE path then solves it with saturation).
//
// (scenario with [motion], sink, options) => (rows, energy ledger, final state, tracking report)
#include "exact_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <variant>
#include <vector>

#include "ddmr/sim/energy_models.hpp"
#include "exact_control_run.hpp"

namespace ddmr::exact_detail {

std::array<double, 2> LoopRun::feedforward(std::array<double, 2> r,
                                           std::array<double, 2> a) const {
  return {ff_zero_[0] + (ff_speed_[0] * r[0] + ff_speed_[1] * r[1]) +
              (ff_accel_[0] * a[0] + ff_accel_[1] * a[1]),
          ff_zero_[1] + (ff_speed_[2] * r[0] + ff_speed_[3] * r[1]) +
              (ff_accel_[2] * a[0] + ff_accel_[3] * a[1])};
}

bool LoopRun::set_feedforward() {
  const auto ff = [this](double wr, double wl, double ar, double al) {
    const ModelElectrical e =
        evaluate_energy_model(EnergyModel::mixed, c_, WheelMotion{wr, wl, ar, al, 0.0, 0.0});
    return std::array<double, 2>{e.e.voltage_right, e.e.voltage_left};
  };
  const std::array<double, 2> z = ff(0.0, 0.0, 0.0, 0.0), a = ff(1.0, 0.0, 0.0, 0.0),
                              b = ff(0.0, 1.0, 0.0, 0.0), qa = ff(0.0, 0.0, 1.0, 0.0),
                              qb = ff(0.0, 0.0, 0.0, 1.0);
  ff_zero_ = z;
  ff_speed_ = {a[0] - z[0], b[0] - z[0], a[1] - z[1], b[1] - z[1]};
  ff_accel_ = {qa[0] - z[0], qb[0] - z[0], qa[1] - z[1], qb[1] - z[1]};
  ff_speed_set_ = true;
  // the model itself on the first interval: the affine form must give it (a term the declines
  // let through that is not affine would make the closed form wrong; then the ODE path runs)
  const std::array<double, 2> direct = ff(ref0_[0], ref0_[1], ref1_[0], ref1_[1]);
  const std::array<double, 2> form = feedforward(ref0_, ref1_);
  for (int j = 0; j < 2; ++j) {
    const double scale = std::abs(z[j]) + std::abs(ff_speed_[2 * j] * ref0_[0]) +
                         std::abs(ff_speed_[2 * j + 1] * ref0_[1]) +
                         std::abs(ff_accel_[2 * j] * ref1_[0]) +
                         std::abs(ff_accel_[2 * j + 1] * ref1_[1]);
    if (!(std::abs(direct[j] - form[j]) <= 1e-12 * scale + 1e-300)) return false;
  }
  return true;
}

// The reference and the feedforward of [ta, tb] as affine pieces, and each mode started from the
// wheel state at ta. False if the profile is not affine there (then the run declines).
bool LoopRun::begin_interval(double ta, double tb) {
  const double h = tb - ta;
  // the profile inside the interval (away from its corners): r_j = w_j(mid) + a_j (tau - h/2); a
  // sampled follower's ramp from its last sample, taken from the state at ta when one falls there
  if (sampled_) {
    follower_sample_if_due(*follower_, Pose2{x_a_, y_a_, phi_a_}, body_speed(c_, wR_, wL_), ta,
                           held_);
  }
  const WheelMotion mid = sampled_ ? held_.motion(ta + 0.5 * h)
                                   : wheel_motion(profile_, ta + 0.5 * h, c_.r, c_.b);
  if (mid.j_right != 0.0 || mid.j_left != 0.0) return false;
  ref1_ = {mid.a_right, mid.a_left};
  ref0_ = {mid.w_right - 0.5 * h * mid.a_right, mid.w_left - 0.5 * h * mid.a_left};
  for (int j = 0; j < 2; ++j) {
    w_scale_ = std::max({w_scale_, std::abs(ref0_[j]), std::abs(ref0_[j] + ref1_[j] * h)});
  }
  // V_ff: the mixed model's voltage on the reference (control.hpp), affine in (r, r') because the
  // declines leave no L di/dt (L = 0), no Coriolis term (k = 0 on the planar body) and no Coulomb
  // or rolling torque (their signs): V_ff = V_0 + S r + Q r', its columns once per run from the
  // model itself, V_ff(e_k, 0) - V_ff(0, 0) and V_ff(0, e_k) - V_ff(0, 0); its value at tau = 0
  // and its rate S r'
  if (!ff_speed_set_ && !set_feedforward()) return false;
  const std::array<double, 2> ff0 = feedforward(ref0_, ref1_);
  const std::array<double, 2> ff1 = {ff_speed_[0] * ref1_[0] + ff_speed_[1] * ref1_[1],
                                     ff_speed_[2] * ref1_[0] + ff_speed_[3] * ref1_[1]};
  const double kp = ctl_.kp, ki = ctl_.ki, R = c_.R;
  for (int m = 0; m < 2; ++m) {
    const double J = c_.mode_inertia[m];
    const double r0 = U_[m][0] * ref0_[0] + U_[m][1] * ref0_[1];
    const double r1 = U_[m][0] * ref1_[0] + U_[m][1] * ref1_[1];
    // V_ff + k_p r of the mode
    const double v0 = U_[m][0] * ff0[0] + U_[m][1] * ff0[1] + kp * r0;
    const double v1 = U_[m][0] * ff1[0] + U_[m][1] * ff1[1] + kp * r1;
    V2 x0{U_[m][0] * wR_ + U_[m][1] * wL_, U_[m][0] * zR_ + U_[m][1] * zL_};
    // a mode without reference whose state is a rounding residue of the run (below 1e-14 of the
    // largest reference speed so far, and of the supply voltage through k_i) is at rest: 0
    if (r0 == 0.0 && r1 == 0.0 && v0 == 0.0 && v1 == 0.0 && std::abs(x0.a) <= 1e-14 * w_scale_ &&
        ki * std::abs(x0.b) <= 1e-14 * ctl_.supply_voltage) {
      x0 = {};
    }
    const double g = c_.Kt / (R * J);
    mode_[m].begin(x0, V2{g * v0, r0}, V2{g * v1, r1});
    // a transient of rounding size (the loops tracked exactly up to here: the state is the
    // particular solution but for the rounding of p0) is dropped, so that the interval is
    // polynomial: its effect on w and on u must be below 1e-13 of their scales on the interval
    const V2 p0 = mode_[m].p0(), p1 = mode_[m].p1(), zt = mode_[m].z0();
    const double sw = std::abs(x0.a) + std::abs(p0.a) + std::abs(p1.a) * h;
    const double sz = std::abs(x0.b) + std::abs(p0.b) + std::abs(p1.b) * h;
    const double su = std::abs(v0) + std::abs(v1) * h + kp * sw + ki * sz;
    if (std::abs(zt.a) <= 1e-13 * sw && std::abs(-kp * zt.a + ki * zt.b) <= 1e-13 * su) {
      mode_[m].drop_transient();
    }
    // w, e = r - w, u = V_ff + k_p r - k_p w + k_i z, i = (u - K_e' w) / R
    w_[m] = mode_[m].output(0.0, 0.0, cw_);
    e_[m] = mode_[m].output(r0, r1, ce_);
    u_[m] = mode_[m].output(v0, v1, cu_);
    i_[m] = mode_[m].output(v0 / R, v1 / R, ci_);
  }
  yaw_zero_ = true;
  rate_ = 0.0;
  for (int m = 0; m < 2; ++m) {
    if (yaw_coef_[m] != 0.0 && mode_[m].active()) yaw_zero_ = false;
    if (mode_[m].active()) rate_ = std::max(rate_, mode_[m].rate_max());
  }
  if (!yaw_zero_ && c_.dynamics == DynamicsModel::per_wheel && mode_[0].same_interval(mode_[1])) {
    yaw_zero_ = true;
  }
  // without a transient, v = v0 + v1 tau and phi' = y0 + y1 tau; proportional (to rounding): a
  // constant curvature on the interval
  constant_curvature_ = false;
  if (!yaw_zero_ && !mode_[0].transient() && !mode_[1].transient()) {
    double v0 = 0.0, v1 = 0.0, y0 = 0.0, y1 = 0.0;
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active()) continue;
      v0 += speed_coef_[m] * w_[m].c0;
      v1 += speed_coef_[m] * w_[m].c1;
      y0 += yaw_coef_[m] * w_[m].c0;
      y1 += yaw_coef_[m] * w_[m].c1;
    }
    constant_curvature_ =
        std::abs(v0 * y1 - v1 * y0) <= 1e-14 * (std::abs(v0 * y1) + std::abs(v1 * y0));
  }
  return true;
}

// The samples of the output clock on [ta, tb) (and tb itself at the end of the run): the tracking
// errors the ODE path measures at its rows, and the rows when there is a sink; advances the pose
// to tb. False if the run failed (r says why).
bool LoopRun::samples(double ta, double tb, bool last, const SampleClock& clock,
                      SimulationResult& r) {
  const double h = tb - ta;
  double tau_prev = 0.0, xs = x_a_, ys = y_a_;
  LoopPoint& p = row_;
  LoopPoint& p0 = row0_;
  if (sink_ != nullptr) eval(0.0, p0);
  // the pose at each row: for the rows, and for a follower's cross-track error there
  const bool pose_at_rows = sink_ != nullptr || follower_ != nullptr;
  while (next_ < clock.count()) {
    const double ts = clock.time(next_);
    if (!(ts < tb || (last && ts <= tb))) break;
    const double tau = std::max(0.0, std::min(ts - ta, h));
    std::array<V2, 2> hs{};
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active()) continue;
      // a row on the interval's start (a sampled follower's rows are its samples): z0
      hs[m] = tau == 0.0 && mode_[m].transient() ? mode_[m].z0() : mode_[m].h_at(tau);
    }
    for (int j = 0; j < 2; ++j) {
      // e_j = r_j - w_j = sum_m T_jm e_m (a mode at rest has e_m = 0)
      double e = 0.0;
      for (int m = 0; m < 2; ++m) {
        if (mode_[m].active()) e += T_[j][m] * (e_[m].c0 + e_[m].c1 * tau + dot(e_[m].c, hs[m]));
      }
      err_max_ = std::max(err_max_, std::abs(e));
      err_sq_ += e * e;
    }
    ++err_n_;
    if (pose_at_rows) {
      p.tau = tau;
      p.h = hs;
      if (sink_ != nullptr) fill(p);  // the row's values (the pose needs only tau and h)
      pose_advance(tau_prev, tau, xs, ys);
      tau_prev = tau;
    }
    if (follower_ != nullptr) {
      // the distance to the path, as the ODE path's observer measures it at its rows
      // (at a sample, the plan's state its law read)
      const Pose2 pose{xs, ys, heading_at(tau, p)};
      const double e = (sampled_ && held_.has_plan && ts == held_.t0
                            ? follower_projection(*follower_, pose, held_.plan_t0)
                            : follower_projection(*follower_, pose, ts))
                           .cross_track;
      cross_max_ = std::max(cross_max_, std::abs(e));
      cross_sq_ += e * e;
    }
    if (sink_ != nullptr) {
      // V_R, V_L, i_R, i_L, P_R, P_L
      std::array<double, 6> el{};
      el = {p.f[lf_u_right].f, p.f[lf_u_left].f, p.i[0].f, p.i[1].f, p.f[lf_power_right].f,
            p.f[lf_power_left].f};
      if (last && ts >= tb) el = end_electrical(ts, p);
      const Sample smp = make_sample(c_, ts, xs, ys, heading_at(tau, p), p.f[lf_speed].f, p.w[0].f,
                                     p.w[1].f, el[0], el[1], el[2], el[3], el[4], el[5],
                                     energy_a_ + power_integral(lf_power, p0, p));
      if (!row_finite(smp)) {
        failed(r, ts, IntegrationStatus::non_finite_output);
        return false;
      }
      if ((next_ & 1023u) == 0 && stop_ != nullptr && stop_()) {
        failed(r, ts, IntegrationStatus::interrupted);
        return false;
      }
      sink_->on_sample(smp);
    }
    ++next_;
  }
  pose_advance(pose_at_rows ? tau_prev : 0.0, h, xs, ys);
  x_a_ = xs;
  y_a_ = ys;
  return true;
}

double LoopRun::peak_reference() const {
  // peak_wheel_speed's corner intervals: 0, the corners before the profile's end + 1 s, its end
  thread_local std::vector<double> ts;
  ts.assign(1, 0.0);
  const double t_end_motion = motion_end_time(profile_);
  append_motion_breakpoints(profile_, t_end_motion + 1.0, ts);
  ts.push_back(t_end_motion);
  std::sort(ts.begin(), ts.end());
  double peak = 0.0;
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    for (int i : {0, 64}) {
      const WheelMotion w =
          wheel_motion(profile_, ts[k] + (ts[k + 1] - ts[k]) * i / 64.0, c_.r, c_.b);
      peak = std::max({peak, std::abs(w.w_right), std::abs(w.w_left)});
    }
  }
  return peak;
}

std::array<double, 6> LoopRun::end_electrical(double t_end, const LoopPoint& p) const {
  // the run's last row shows the last segment's left limit at its end, as the ODE path (which
  // reads each segment's reference up to its end's left neighbour) and the voltage runs do
  const WheelMotion ref =
      sampled_ ? held_.motion(std::nextafter(t_end, 0.0))
               : wheel_motion(profile_, std::nextafter(t_end, 0.0), c_.r, c_.b);
  const ModelElectrical ff = evaluate_energy_model(EnergyModel::mixed, c_, ref);
  std::array<double, 2> z{};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    const V2 x = mode_[m].p0() + p.tau * mode_[m].p1() + p.h[m];
    z[0] += T_[0][m] * x.b;
    z[1] += T_[1][m] * x.b;
  }
  const double w[2] = {p.w[0].f, p.w[1].f};
  const double r[2] = {ref.w_right, ref.w_left};
  const double vff[2] = {ff.e.voltage_right, ff.e.voltage_left};
  std::array<double, 6> out{};  // V_R, V_L, i_R, i_L, P_R, P_L
  for (int j = 0; j < 2; ++j) {
    const double V = vff[j] + ctl_.kp * (r[j] - w[j]) + ctl_.ki * z[j];
    out[j] = V;
    out[2 + j] = motor_current(c_, V, w[j]);
    out[4 + j] = V * out[2 + j];
  }
  return out;
}

// The motors' net energies over the interval, and its mode quadratics added to the run's sums
// (the ledger's dissipated terms are formed from them at the end of the run), in closed form.
void LoopRun::integrate_energies(double h, const LoopPoint& pend) {
  // the motors' net energies: the sums of their pieces between sign changes, cut by the scan
  const double eR = interval_net_[lf_power_right];
  const double eL = interval_net_[lf_power_left];
  net_R_ += eR;
  net_L_ += eL;
  energy_a_ += eR + eL;
  for (int m = 0; m < 2; ++m) {
    const LoopMode& md = mode_[m];
    if (!md.active()) continue;
    const std::array<V2, 2> ha{md.z0(), md.z0()}, hb{pend.h[m], pend.h[m]};
    V2 H0, H1;
    md.h_integrals(0.0, ha[0], h, hb[0], H0, H1);
    // int i^2, int i w, int w^2 of the mode, weighted by its share of the two wheels (the cross
    // terms of the two modes cancel in the sums over the wheels); no Coulomb or rolling term here
    // (declined), so int |w_j| is not needed; gear factor 1 (declined otherwise). Summed over the
    // run: each term is linear in them (power_terms.hpp), and is evaluated once at the end.
    const auto d = LoopMode::power_integrals(0.0, h);
    const auto gi = LoopMode::transient_integrals(i_[m], H0, H1);
    const auto gw = LoopMode::transient_integrals(w_[m], H0, H1);
    const double wt = weight_[m];
    quadratics_.ii += wt * LoopMode::product(i_[m], gi, i_[m], gi, d, sylvester(pk_ii, m, m), ha, hb);
    quadratics_.iw += wt * LoopMode::product(i_[m], gi, w_[m], gw, d, sylvester(pk_iw, m, m), ha, hb);
    quadratics_.ww += wt * LoopMode::product(w_[m], gw, w_[m], gw, d, sylvester(pk_ww, m, m), ha, hb);
  }
  // the interval's duration and the bus's negative part (the bus-side terms)
  quadratics_.duration += h;
  quadratics_.bus_returned += brake_interval_;
}

std::optional<SimulationResult> LoopRun::run() {
  thread_local std::vector<double> bps, bounds, nodes;
  segment_bounds(s_, bounds, bps);
  const double t_end = bounds.back();
  const SampleClock clock(t_end, interval_);

  SimulationResult r;
  r.solver.exact = true;
  r.solver.method = resolve_method(s_.simulation.method, s_.robot, s_.simulation.duration);
  r.solver.rtol = s_.simulation.rtol;
  r.solver.atol = s_.simulation.atol;
  x_a_ = xr_ = s_.initial.x;
  y_a_ = yr_ = s_.initial.y;
  phi_a_ = phir_ = s_.initial.heading;
  const double Vs = ctl_.supply_voltage;
  LoopPoint pend;
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    const double ta = bounds[k], tb = bounds[k + 1];
    if (stop_ != nullptr && stop_()) return failed(r, ta, IntegrationStatus::interrupted);
    if (!begin_interval(ta, tb)) {
      // a follower's plan (a mission leg) has no key of its own to name; a profile, its type
      declined_ = follower_ != nullptr
                      ? condition_decline_at("the follower's plan is not affine on the interval "
                                             "from t = {:g} s (a finite jerk or an approach phase)",
                                             {ta}, {})
                      : condition_decline_at("the reference is not affine on the interval from "
                                             "t = {:g} s",
                                             {ta}, {"motion.type"});
      return std::nullopt;
    }
    const double h = tb - ta;
    scan(h, nodes, pend);
    // a controller output at the supply voltage: the clamp and the anti-windup act, and the
    // closed form no longer holds (the ODE path solves it)
    if (!(u_max_ < Vs)) {
      declined_ = condition_decline_at(
          "a controller output reaches the supply voltage ({:g} V) between t = {:g} s and {:g} s: "
          "the clamp and the anti-windup act, and the closed loop's one mode no longer holds",
          {Vs, ta, tb}, {"supply.voltage"});
      return std::nullopt;
    }
    if (!samples(ta, tb, k + 2 == bounds.size(), clock, r)) return r;
    integrate_energies(h, pend);
    // the reference pose gives a profile's final errors; a follower's are against its plan's end
    if (follower_ == nullptr) reference_advance(h);
    phi_a_ = heading_at(h, pend);
    wR_ = pend.w[0].f;
    wL_ = pend.w[1].f;
    // the integrals z_j = sum_m T_jm z_m at the end of the interval
    std::array<double, 2> z{};
    for (int m = 0; m < 2; ++m) {
      const V2 x = mode_[m].p0() + h * mode_[m].p1() + pend.h[m];
      z[m] = mode_[m].active() ? x.b : 0.0;
    }
    zR_ = T_[0][0] * z[0] + T_[0][1] * z[1];
    zL_ = T_[1][0] * z[0] + T_[1][1] * z[1];
    bool finite = std::isfinite(wR_) && std::isfinite(wL_) && std::isfinite(zR_) &&
                  std::isfinite(zL_) && std::isfinite(x_a_) && std::isfinite(y_a_) &&
                  std::isfinite(phi_a_) && std::isfinite(energy_a_) &&
                  std::isfinite(drawn_[lf_power]);
    finite = finite && std::isfinite(quadratics_.ii) && std::isfinite(quadratics_.iw) &&
             std::isfinite(quadratics_.ww) && std::isfinite(quadratics_.bus_returned);
    if (!finite) return failed(r, ta, IntegrationStatus::non_finite_output);
  }
  r.solver.stats.steps = bounds.size() - 1;
  r.solver.stats.segments = bounds.size() - 1;
  r.solver.samples = clock.count();
  const std::array<double, 6> el = end_electrical(t_end, pend);
  // the ODE path's peaks include its last row, on the reference's left limit at t_end
  acc_.track(el[2], el[3], el[4] + el[5], pend.f[lf_speed].f);
  r.peak = acc_.peaks();
  const Sample last = make_sample(c_, t_end, x_a_, y_a_, phi_a_, pend.f[lf_speed].f, wR_, wL_,
                                  el[0], el[1], el[2], el[3], el[4], el[5], energy_a_);
  // drawn and returned are integrals of non-negative functions: never below 0 (a rounding-sized
  // lobe can integrate to either sign)
  SourceIntegrals src;
  src.right_J = net_R_;
  src.left_J = net_L_;
  src.drawn_J = std::max(0.0, drawn_[lf_power]);
  src.returned_J = std::max(0.0, returned_[lf_power]);
  src.drawn_right_J = std::max(0.0, drawn_[lf_power_right]);
  src.returned_right_J = std::max(0.0, returned_[lf_power_right]);
  src.drawn_left_J = std::max(0.0, drawn_[lf_power_left]);
  src.returned_left_J = std::max(0.0, returned_[lf_power_left]);
  std::array<double, kDissipatedTermCount> dissipated{};
  for (std::size_t k = 0; k < kDissipatedTermCount; ++k) {
    if (kDissipatedTerms[k].exact != nullptr) dissipated[k] = kDissipatedTerms[k].exact(c_, quadratics_);
  }
  acc_.summarise(last, src, dissipated, s_.supply.regen_efficiency, r);
  if (!acc_.check_balance(balance_bound(s_.simulation), r)) return r;
  r.distance_m = distance_;
  TrackingReport tr;
  tr.max_wheel_speed_error_radps = err_max_;
  tr.rms_wheel_speed_error_radps =
      err_n_ > 0 ? std::sqrt(err_sq_ / (2.0 * static_cast<double>(err_n_))) : 0.0;
  if (follower_ != nullptr) {
    // a follower's final errors are against the plan's pose at the end, as the ODE path's
    const Pose2 goal = follower_->plan->at(t_end).pose;
    xr_ = goal.x;
    yr_ = goal.y;
    phir_ = goal.heading;
    tr.max_cross_track_m = cross_max_;
    tr.rms_cross_track_m = err_n_ > 0 ? std::sqrt(cross_sq_ / static_cast<double>(err_n_)) : 0.0;
  }
  tr.final_position_error_m = std::hypot(x_a_ - xr_, y_a_ - yr_);
  tr.final_heading_error_rad = phi_a_ - phir_;
  tr.peak_reference_wheel_speed_radps = peak_reference();
  tr.saturated_time_s = 0.0;
  tr.kp = ctl_.kp;
  tr.ki = ctl_.ki;
  tr.supply_voltage = ctl_.supply_voltage;
  r.tracking = tr;
  return r;
}

namespace {

/// Every closed-loop rate is a finite double and the loop is stable.
bool loop_out_of_range(const Scenario& s, const DriveModel& c) {
  const SpeedControl ctl = scenario_control(s, c);
  for (double J : {c.mode_inertia[0], c.mode_inertia[1]}) {
    LoopMode m;
    if (!m.init(closed_loop_matrix(c, J, ctl.kp, ctl.ki))) return true;
  }
  return false;
}

// The closed loop's own domain, beside the terms it does not take (kSpeedControlScope,
// sim/drive_terms.hpp: every term that is not affine, and the inductance's state). What it reads
// of the scenario: robot (through DriveModel), motion (trapezoid and sequence profiles, the
// followers' plans: affine wheel speeds between their corners; a plan with a finite jerk or an
// approach phase is declined on its first such interval), control (k_p, k_i), supply (voltage,
// regen_efficiency), initial pose and simulation (duration, output_interval, method, rtol, atol).
constexpr SolverCondition kControlConditions[] = {
    {"a velocity table (motion.type = \"table\"): its spline reference is cubic between knots, "
     "not affine",
     {"motion.type"},
     [](const Scenario& s, const DriveModel&) {
       return std::holds_alternative<TableMotion>(s.motion->profile);
     }},
    {"a continuous-time path follower (pure_pursuit or ramsete with follower.controller_frequency "
     "= 0): its reference depends on the pose at every instant",
     {"follower.controller_frequency"},
     [](const Scenario& s, const DriveModel&) {
       const auto* f = std::get_if<FollowerMotion>(&s.motion->profile);
       return f != nullptr && f->params.type != FollowerType::ideal &&
              !follower_is_sampled(f->params);
     }},
    {"the speed controller has no integral gain (control.ki = 0): the closed loop is singular",
     {"control.ki"},
     [](const Scenario& s, const DriveModel& c) { return !(scenario_control(s, c).ki > 0.0); }},
    {"an active energy term of the ledger has no closed form (model/power_terms.hpp)",
     {},
     [](const Scenario&, const DriveModel& c) { return first_term_without_exact(c) != nullptr; }},
    {"a mode inertia is not positive",
     {"chassis.mass", "wheel.inertia", "motor.rotor_inertia"},
     [](const Scenario&, const DriveModel& c) {
       const double J0 = c.mode_inertia[0], J1 = c.mode_inertia[1];
       return !(J0 > 0.0) || !(J1 > 0.0) || !std::isfinite(J0) || !std::isfinite(J1);
     }},
    {"motor constants outside the domain of the closed form (R > 0, K_t K_e > 0, B_m >= 0)",
     {"motor.resistance", "motor.torque_constant", "motor.back_emf_constant",
      "motor.viscous_friction"},
     [](const Scenario&, const DriveModel& c) {
       return !(c.R > 0.0) || !(c.Kt * c.Ke > 0.0) || !(c.Bm >= 0.0);
     }},
    {"the closed loop is unstable or its rates are out of floating-point range",
     {"control.kp", "control.ki"},
     [](const Scenario& s, const DriveModel& c) { return loop_out_of_range(s, c); }},
};

}  // namespace

SolverDecline controlled_decline(const Scenario& s, const DriveModel& c) {
  SolverDecline d = terms_declining(kSpeedControlScope, s, c);
  if (!d.declined()) d = first_condition(kControlConditions, s, c);
  return d;
}

std::optional<SimulationResult> simulate_controlled_exact(const Scenario& s, const DriveModel& c,
                                                          SampleSink* sink,
                                                          const RunOptions& options,
                                                          SolverDecline* why) {
  if (SolverDecline d = controlled_decline(s, c); d.declined()) {
    if (why != nullptr) *why = std::move(d);
    return std::nullopt;
  }
  auto decline = [&](const LoopRun& run) -> std::optional<SimulationResult> {
    if (why != nullptr) {
      *why = run.ok() ? run.declined()
                      : condition_decline_at("a closed-loop matrix is not stable", {},
                                             {"control.kp", "control.ki"});
    }
    return std::nullopt;
  };
  if (sink != nullptr) {
    // saturation is only seen during the run: find out on a summary-only run first, so that no
    // row reaches the sink of a run the ODE path then redoes
    LoopRun dry(s, c, nullptr, RunOptions{.output_clock = false, .stop = options.stop});
    if (!dry.ok()) return decline(dry);
    if (!dry.run()) return decline(dry);
  }
  LoopRun run(s, c, sink, options);
  if (!run.ok()) return decline(run);
  std::optional<SimulationResult> r = run.run();
  if (!r) return decline(run);
  return r;
}

}  // namespace ddmr::exact_detail