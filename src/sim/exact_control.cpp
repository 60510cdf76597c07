// The exact path under speed control (docs/exact.md, "Speed control"). Per wheel j (control.hpp):
//
//   e_j = r_j(t) - w_j,  u_j = V_ff,j(t) + k_p e_j + k_i z_j,  z_j' = e_j,  V_j = u_j (|u_j| < V_s)
//
// With L = 0 and linear wheel dynamics (k = 0 or per wheel), inside each mode of the power train
// each drive mode m (sum and difference, each wheel, or the eigen frame of two gear directions)
// is the 2-state system x = (w_m, z_m) of exact_loop_mode.hpp, with r and V_ff affine in t between
// the profile's corners; a wheel held at rest is polynomial. This file is the run loop (the
// intervals, the events, the rows, the ledger, the pack beside it, the tracking report), the
// declines and the entry points; the scan of an interval is exact_control_scan.cpp, the power
// train's modes, frames and events exact_control_modes.cpp. A controller output reaching V_s
// declines the run (the ODE path then solves it with saturation).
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

bool LoopRun::begin_interval(double ta, double tb) {
  if (!begin_reference(ta, tb)) return false;
  set_modes();
  return true;
}

// The reference and the feedforward of [ta, tb] as affine pieces. False if the profile is not
// affine there (then the run declines).
bool LoopRun::begin_reference(double ta, double tb) {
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
  // V_ff: the mixed model's voltage on the reference (control.hpp: the paper's terms, not the
  // power train's), affine in (r, r') because the declines leave no L di/dt (L = 0) and no
  // Coriolis term (k = 0 on the planar body): V_ff = V_0 + S r + Q r', its columns once per run from the
  // model itself, V_ff(e_k, 0) - V_ff(0, 0) and V_ff(0, e_k) - V_ff(0, 0); its value at tau = 0
  // and its rate S r'
  if (!ff_speed_set_ && !set_feedforward()) return false;
  ff0_ = feedforward(ref0_, ref1_);
  ff1_ = {ff_speed_[0] * ref1_[0] + ff_speed_[1] * ref1_[1],
          ff_speed_[2] * ref1_[0] + ff_speed_[3] * ref1_[1]};
  h_ = h;
  return true;
}

// Each mode started from the wheel state at ta, in the variant of the power train's mode dm_
// (its gear factor) with its constant torque; a wheel held at rest by static friction as its
// polynomials (StuckWheel).
void LoopRun::set_modes() {
  const double h = h_;
  const std::array<double, 2>& ff0 = ff0_;
  const std::array<double, 2>& ff1 = ff1_;
  const double kp = ctl_.kp, ki = ctl_.ki, R = c_.R;
  // each wheel's constant torque in its mode: -sigma (g tau_c' + tau_rr) + Q_j (0 stuck); gravity
  // Q_j is constant while the heading is (a slope with a turning motion is declined in run())
  std::array<double, 2> force{};
  if (hybrid_) gravity_torques(c_, phi_a_, grav_[0], grav_[1]);
  for (int j = 0; j < 2; ++j) stuck_[j] = hybrid_ && dm_.wheel[j].stuck;
  // the planar body with one wheel held: each wheel its own mode (the held one inactive); with
  // both slipping and the gears in different directions: the eigen frame
  const int combo = two_gear_directions(dm_) ? (dm_.wheel[0].motor_drives ? 0 : 1) : -1;
  if (combo >= 0) {
    set_frame_to(Frame::eigen, combo);
  } else {
    set_frame(c_.dynamics == DynamicsModel::per_wheel || stuck_[0] != stuck_[1]);
  }
  const bool eigen = frame_ == Frame::eigen;
  const bool per_wheel = wheels_;
  for (int j = 0; j < 2; ++j) {
    const WheelMode& wm = dm_.wheel[j];
    if (stuck_[j]) {
      // w = 0: z' = r, u = V_ff + k_p r + k_i z, all polynomials in tau
      StuckWheel& sw = stuck_wheel_[j];
      sw.z0 = j == 0 ? zR_ : zL_;
      sw.r0 = ref0_[j];
      sw.r1 = ref1_[j];
      sw.U0 = ff0[j] + kp * ref0_[j] + ki * sw.z0;
      sw.U1 = ff1[j] + kp * ref1_[j] + ki * ref0_[j];
      sw.U2 = 0.5 * ki * ref1_[j];
      continue;
    }
    if (hybrid_) {
      const double g = gear_factor(c_, wm.motor_drives);
      force[j] = -wm.sigma * (g * c_.tau_c + c_.tau_rr) + grav_[j];
      if (eigen) force[j] /= g;  // the eigen frame's modes take U (f / g) (EigenFrame)
    }
  }
  for (int m = 0; m < 2; ++m) {
    // per wheel, mode m is wheel m; planar, both wheels share the variant (choose)
    const WheelMode& wm = dm_.wheel[per_wheel ? m : 0];
    if (!eigen) set_variant(m, hybrid_ && !wm.motor_drives ? 1 : 0);
    sigma_coef_[m] = 0.0;
    for (int j = 0; j < 2; ++j) {
      if (!stuck_[j]) sigma_coef_[m] += dm_.wheel[j].sigma * T_[j][m];
    }
    if (per_wheel ? stuck_[m] : stuck_[0] && stuck_[1]) {
      mode_[m].begin(V2{}, V2{}, V2{});  // at rest: inactive, the wheels' polynomials instead
      w_[m] = u_[m] = i_[m] = e_[m] = Lin{};
      continue;
    }
    const double J = mode_inertia(m);
    const double fm = U_[m][0] * force[0] + U_[m][1] * force[1];
    const double r0 = U_[m][0] * ref0_[0] + U_[m][1] * ref0_[1];
    const double r1 = U_[m][0] * ref1_[0] + U_[m][1] * ref1_[1];
    // V_ff + k_p r of the mode
    const double v0 = U_[m][0] * ff0[0] + U_[m][1] * ff0[1] + kp * r0;
    const double v1 = U_[m][0] * ff1[0] + U_[m][1] * ff1[1] + kp * r1;
    V2 x0{U_[m][0] * wR_ + U_[m][1] * wL_, U_[m][0] * zR_ + U_[m][1] * zL_};
    // a mode without reference whose state is a rounding residue of the run (below 1e-14 of the
    // largest reference speed so far, and of the supply voltage through k_i) is at rest: 0
    if (r0 == 0.0 && r1 == 0.0 && v0 == 0.0 && v1 == 0.0 && fm == 0.0 &&
        std::abs(x0.a) <= 1e-14 * w_scale_ &&
        ki * std::abs(x0.b) <= 1e-14 * ctl_.supply_voltage) {
      x0 = {};
    }
    const double g = (eigen ? 1.0 : variant_gear_[variant_[m]]) * c_.Kt / (R * J);
    mode_[m].begin(x0, V2{g * v0 + fm / J, r0}, V2{g * v1, r1});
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
      if (stuck_[j]) e = ref0_[j] + ref1_[j] * tau;  // w_j = 0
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
      Sample smp = make_sample(c_, ts, xs, ys, heading_at(tau, p), p.f[lf_speed].f, p.w[0].f,
                               p.w[1].f, el[0], el[1], el[2], el[3], el[4], el[5],
                               energy_a_ + power_integral(lf_power, p0, p));
      if (pack_) {
        // the pack at the row (a stop is declined after the interval; the dry run met it first)
        (void)pack_to(ta, tau);
        smp.battery_voltage_V = pack_->terminal_V();
        smp.battery_current_A = pack_->current_A();
        smp.soc = pack_->soc();
      }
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
  // the pose at the interval's end in one piece, whatever rows fell inside: the run's state (and
  // a follower's next command) does not depend on the output clock, to the last bit
  pose_advance(0.0, h, x_a_, y_a_);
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
  const std::array<double, 2> z{wheel_z(0, p.tau, p), wheel_z(1, p.tau, p)};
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
  if (frame_ == Frame::eigen) {
    eigen_quadratics(h, pend);
  } else {
    mode_quadratics(h, pend);
  }
  // a stuck wheel's copper: int i_j^2 = int u_j^2 / R^2 (no speed: nothing else)
  for (int j = 0; j < 2; ++j) {
    if (stuck_[j]) quadratics_[0].ii += stuck_wheel_[j].u_squared_integral(0.0, h) / (c_.R * c_.R);
  }
  // the interval's duration and the bus's negative part (the bus-side terms), once
  quadratics_[0].duration += h;
  quadratics_[0].bus_returned += brake_interval_;
}

// The eigen frame's modes are not orthogonal, and each wheel has its own gear factor: each
// wheel's int i_j^2, int i_j w_j, int w_j^2 from the products of the modes' outputs,
// sum_{m,n} T_jm T_jn int y_m y'_n, and int |w_j| = sigma_j sum_m T_jm int w_m, into the sums
// of the wheel's gear variant.
void LoopRun::eigen_quadratics(double h, const LoopPoint& pend) {
  std::array<LoopMode::TransientIntegrals, 2> gi{}, gw{};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    V2 H0, H1;
    mode_[m].h_integrals(0.0, mode_[m].z0(), h, pend.h[m], H0, H1);
    gi[m] = LoopMode::transient_integrals(i_[m], H0, H1);
    gw[m] = LoopMode::transient_integrals(w_[m], H0, H1);
  }
  const auto d = LoopMode::power_integrals(0.0, h);
  std::array<std::array<double, 2>, 2> ii{}, iw{}, ww{};
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    for (int n = 0; n < 2; ++n) {
      if (!mode_[n].active()) continue;
      const std::array<V2, 2> ha{mode_[m].z0(), mode_[n].z0()}, hb{pend.h[m], pend.h[n]};
      ii[m][n] = LoopMode::product(i_[m], gi[m], i_[n], gi[n], d, sylvester(pk_ii, m, n), ha, hb);
      iw[m][n] = LoopMode::product(i_[m], gi[m], w_[n], gw[n], d, sylvester(pk_iw, m, n), ha, hb);
      ww[m][n] = LoopMode::product(w_[m], gw[m], w_[n], gw[n], d, sylvester(pk_ww, m, n), ha, hb);
    }
  }
  for (int j = 0; j < 2; ++j) {
    ModeQuadratics& q = quadratics_[dm_.wheel[j].motor_drives ? 0 : 1];
    double wint = 0.0;
    for (int m = 0; m < 2; ++m) {
      if (!mode_[m].active()) continue;
      wint += T_[j][m] * omega_integral(m, h, pend.h[m]);
      for (int n = 0; n < 2; ++n) {
        const double t = T_[j][m] * T_[j][n];
        q.ii += t * ii[m][n];
        q.iw += t * iw[m][n];
        q.ww += t * ww[m][n];
      }
    }
    q.w_abs += dm_.wheel[j].sigma * wint;
  }
}

void LoopRun::mode_quadratics(double h, const LoopPoint& pend) {
  for (int m = 0; m < 2; ++m) {
    const LoopMode& md = mode_[m];
    if (!md.active()) continue;
    const std::array<V2, 2> ha{md.z0(), md.z0()}, hb{pend.h[m], pend.h[m]};
    V2 H0, H1;
    md.h_integrals(0.0, ha[0], h, hb[0], H0, H1);
    // int i^2, int i w, int w^2 of the mode, weighted by its share of the two wheels (the cross
    // terms of the two modes cancel in the sums over the wheels), and int sum_j |w_j| through the
    // wheels' directions of slip, into the sums of the mode's gear variant. Summed over the run:
    // each term is linear in them (power_terms.hpp), and is evaluated once per variant at the end.
    const auto d = LoopMode::power_integrals(0.0, h);
    const auto gi = LoopMode::transient_integrals(i_[m], H0, H1);
    const auto gw = LoopMode::transient_integrals(w_[m], H0, H1);
    const double wt = weight_[m];
    ModeQuadratics& q = quadratics_[variant_[m]];
    q.ii += wt * LoopMode::product(i_[m], gi, i_[m], gi, d, sylvester(pk_ii, m, m), ha, hb);
    q.iw += wt * LoopMode::product(i_[m], gi, w_[m], gw, d, sylvester(pk_iw, m, m), ha, hb);
    q.ww += wt * LoopMode::product(w_[m], gw, w_[m], gw, d, sylvester(pk_ww, m, m), ha, hb);
    if (sigma_coef_[m] != 0.0 && hybrid_) q.w_abs += sigma_coef_[m] * omega_integral(m, h, hb[0]);
  }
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
  acc_.start_at(s_.initial.x, s_.initial.y, s_.initial.heading);
  const double Vs = ctl_.supply_voltage;
  LoopPoint pend;
  std::array<bool, kDriveEventCount> fired{};
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    const double tb = bounds[k + 1];
    double ta = bounds[k];
    const bool last_interval = k + 2 == bounds.size();
    if (stop_ != nullptr && stop_()) return failed(r, ta, IntegrationStatus::interrupted);
    const bool* fired_at = nullptr;  // a corner: the mode chosen afresh; after an event, its flags
    int events_here = 0;
    while (true) {
      if (!begin_reference(ta, tb)) {
        // a follower's plan (a mission leg) has no key of its own to name; a profile, its type
        declined_ = follower_ != nullptr
                        ? condition_decline_at("the follower's plan is not affine on the interval "
                                               "from t = {:g} s (a finite jerk or an approach "
                                               "phase)",
                                               {ta}, {})
                        : condition_decline_at("the reference is not affine on the interval from "
                                               "t = {:g} s",
                                               {ta}, {"motion.type"});
        return std::nullopt;
      }
      if (hybrid_ && !choose(ta, fired_at)) return std::nullopt;
      set_modes();
      // gravity turns with the heading: only an interval without yaw keeps it constant
      if (c_.has_slope() && !yaw_zero_) {
        declined_ = run_decline("a slope while the robot turns at t = {:g} s: gravity turns with "
                                "the heading",
                                {ta}, s_, c_, {"slope"});
        return std::nullopt;
      }
      set_events();
      double h = tb - ta;
      bool event = false;
      if (n_ev_ > 0) {
        double te = h;
        if (find_event(h, nodes, te, fired)) {
          h = te;
          event = true;
        }
      }
      scan(h, nodes, pend);
      // a controller output at the supply voltage: the clamp and the anti-windup act, and the
      // closed form no longer holds (the ODE path solves it); on a pack, its terminal voltage is
      // the limit (pack_to)
      if (!pack_ && !(u_max_ < Vs)) {
        declined_ = condition_decline_at(
            "a controller output reaches the supply voltage ({:g} V) between t = {:g} s and {:g} "
            "s: the clamp and the anti-windup act, and the closed loop's one mode no longer holds",
            {Vs, ta, ta + h}, {"supply.voltage"});
        return std::nullopt;
      }
      const double te = event ? ta + h : tb;
      if (pack_) {
        pack_->begin_interval();
        pack_->reset_interval_min();
      }
      if (!samples(ta, te, last_interval && !event, clock, r)) return r;
      if (!pack_to(ta, h)) {
        declined_ = pack_->decline(s_, c_);
        return std::nullopt;
      }
      integrate_energies(h, pend);
      // the reference pose gives a profile's final errors; a follower's are against its plan's
      // end
      if (follower_ == nullptr) reference_advance(h);
      phi_a_ = heading_at(h, pend);
      wR_ = pend.w[0].f;
      wL_ = pend.w[1].f;
      zR_ = wheel_z(0, h, pend);
      zL_ = wheel_z(1, h, pend);
      bool finite = std::isfinite(wR_) && std::isfinite(wL_) && std::isfinite(zR_) &&
                    std::isfinite(zL_) && std::isfinite(x_a_) && std::isfinite(y_a_) &&
                    std::isfinite(phi_a_) && std::isfinite(energy_a_) &&
                    std::isfinite(drawn_[lf_power]);
      if (pack_) finite = finite && pack_->finite();
      for (const ModeQuadratics& q : quadratics_) {
        finite = finite && std::isfinite(q.ii) && std::isfinite(q.iw) && std::isfinite(q.ww) &&
                 std::isfinite(q.w_abs) && std::isfinite(q.bus_returned);
      }
      if (!finite) return failed(r, ta, IntegrationStatus::non_finite_output);
      if (!event) break;
      // on the event: the next mode, chosen on the state there
      ++events_;
      events_here = h > 1e-12 ? 0 : events_here + 1;
      if (events_here > 64) {  // a chattering mode choice: the ODE path
        declined_ = run_decline("more than 64 mode changes at t = {:g} s (chattering)", {te}, s_,
                                c_, {"coulomb", "gear_loss", "rolling", "current_limit"});
        return std::nullopt;
      }
      fired_at = fired.data();
      ta = te;
    }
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
    if (kDissipatedTerms[k].exact == nullptr) continue;
    for (const ModeQuadratics& q : quadratics_) dissipated[k] += kDissipatedTerms[k].exact(c_, q);
  }
  acc_.summarise(last, src, dissipated, s_.supply.regen_efficiency, r);
  if (pack_) {
    // as the ODE path's summary of a run on a battery (simulate.cpp)
    BatteryReport b = pack_->report(make_battery_model(*s_.battery).initial_soc);
    EnergySummary& e = r.energy;
    e.brake_loss_J += b.charge_limited_J;  // what the pack could not take: the brake resistor
    e.bus_J = e.net_J + e.electronics_J + e.brake_loss_J;
    b.bus_residual_J = b.terminal_energy_J - e.bus_J;  // the loop V_t I = P
    r.battery = b;
  }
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
  r.solver.stats.events = events_;
  if (hybrid_) {
    // as the ODE path reports a drive with modes (never held here: a held current declines)
    PowerTrainReport pt;
    pt.events = events_;
    r.power_train = pt;
  }
  return r;
}

namespace {

/// Every closed-loop rate is a finite double and the loop is stable.
bool loop_out_of_range(const Scenario& s, const DriveModel& c) {
  const SpeedControl ctl = scenario_control(s, c);
  // the modes, and the planar body's one free wheel beside a held one (LoopRun::set_frame)
  const double alone = c.dynamics == DynamicsModel::planar ? c.M11 + c.Jd : c.mode_inertia[0];
  for (double J : {c.mode_inertia[0], c.mode_inertia[1], alone}) {
    for (double g : {gear_factor(c, true), gear_factor(c, false)}) {
      LoopMode m;
      if (!m.init(closed_loop_matrix(c, J, ctl.kp, ctl.ki, g))) return true;
    }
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
    // saturation and the power train's modes are only seen during the run: find out on a run
    // without rows first, so that no row reaches the sink of a run the ODE path then redoes. It
    // keeps the output clock: a follower's pose is integrated piece by piece between the rows
    // (samples), so that the two runs, and their decisions, are the same to the last bit.
    LoopRun dry(s, c, nullptr, options);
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