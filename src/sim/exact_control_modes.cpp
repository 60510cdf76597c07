// The power train's modes under speed control (docs/exact.md, "Speed control", "The power
// train's modes", "Two gear directions on the planar body"): the mode chosen at a state, the
// variants and frames that solve it, its events, a held wheel's share of the integrals.
//
// (the power train's mode, the state at a corner or an event) => (the modes' matrices and frame,
// the event functions; or the decline that names the terms)
#include <algorithm>
#include <array>
#include <cmath>

#include "exact_control_run.hpp"

namespace ddmr::exact_detail {

void LoopRun::set_variant(int m, int k) {
  if (variant_[m] == k) return;
  variant_[m] = k;
  mode_[m] = alone() ? variant_alone_[k] : variants_[m][k];
  // the Sylvester solutions of every pair with mode m were for its other matrix
  for (int n = 0; n < 2; ++n) {
    has_X_[m][n] = has_X_[n][m] = false;
    for (auto& kind : sylvester_) kind[m][n].set = kind[n][m].set = false;
  }
}

// The closed form covers a mode of the planar body only if both wheels share the variant: both
// stuck, or both slipping with the same gear factor (then the sum and difference decouple); per
// wheel, every combination. A current held at the limit is not covered.
SolverDecline LoopRun::mode_decline(const DriveMode& m, double t) {
  const WheelMode &a = m.wheel[0], &b = m.wheel[1];
  if (a.clip != 0 || b.clip != 0)
    return run_decline("a motor's current reaches the driver's limit at t = {:g} s (the closed "
                       "form under speed control has no held-current mode)",
                       {t}, s_, c_, {"current_limit"});
  // two gear directions on the planar body: the eigen frame (its modes are stable by
  // construction; one that is not, or not finite, declines)
  if (two_gear_directions(m) && !eigen_frame(a.motor_drives ? 0 : 1).ok)
    return run_decline("the two gears in different directions of power flow at t = {:g} s (the "
                       "planar body couples them, and its eigen frame is not stable)",
                       {t}, s_, c_, {"gear_loss"});
  return {};
}

bool LoopRun::two_gear_directions(const DriveMode& m) const {
  const WheelMode &a = m.wheel[0], &b = m.wheel[1];
  return hybrid_ && c_.dynamics == DynamicsModel::planar && !a.stuck && !b.stuck &&
         gear_factor(c_, a.motor_drives) != gear_factor(c_, b.motor_drives);
}

// The eigen frame (docs/exact.md, "Two gear directions on the planar body"): with a_j = g_j alpha,
// alpha = K_t' (k_p + K_e') / R + B_m', the loops are M w' = -diag(a) w + kappa diag(a) z + ...,
// kappa = K_t' k_i / (R alpha) the same on both wheels, so N = M^-1 diag(a) (real positive
// eigenvalues: similar to the symmetric diag(a)^1/2 M^-1 diag(a)^1/2) decouples them: in
// w = T w^, z = T z^ (T: N's eigenvectors) each mode is the 2 x 2 loop of J_k = alpha / lambda_k.
const LoopRun::EigenFrame& LoopRun::eigen_frame(int combo) {
  EigenFrame& e = eigen_[combo];
  if (e.set) return e;
  e.set = true;
  const double alpha = c_.Kt * (ctl_.kp + c_.Ke) / c_.R + c_.Bm;
  const double gR = gear_factor(c_, combo == 0), gL = gear_factor(c_, combo != 0);
  const double d = c_.M11 + c_.Jd, o = c_.M12, det = d * d - o * o;
  const double i11 = d / det, i12 = -o / det;
  const double n11 = i11 * gR * alpha, n12 = i12 * gL * alpha, n21 = i12 * gR * alpha,
               n22 = i11 * gL * alpha;
  const double hd = 0.5 * (n11 - n22);
  const double l1 = 0.5 * (n11 + n22) + std::sqrt(hd * hd + n12 * n21);
  const double l2 = (n11 * n22 - n12 * n21) / l1;  // the product over l1: no cancellation
  // an eigenvector of lambda: (n12, lambda - n11) or (lambda - n22, n21), the longer
  auto vec = [&](double l) {
    const std::array<double, 2> a{n12, l - n11}, b{l - n22, n21};
    return std::hypot(a[0], a[1]) >= std::hypot(b[0], b[1]) ? a : b;
  };
  const std::array<double, 2> v1 = vec(l1), v2 = vec(l2);
  e.T = {{{v1[0], v2[0]}, {v1[1], v2[1]}}};
  const double dt = v1[0] * v2[1] - v2[0] * v1[1];
  e.U = {{{v2[1] / dt, -v2[0] / dt}, {-v1[1] / dt, v1[0] / dt}}};
  e.J = {alpha / l1, alpha / l2};
  e.ok = std::isfinite(dt) && dt != 0.0 && l2 > 0.0 && std::isfinite(l1);
  for (int k = 0; k < 2 && e.ok; ++k) {
    e.ok = e.mode[k].init(closed_loop_matrix(c_, e.J[k], ctl_.kp, ctl_.ki, 1.0));
  }
  return e;
}

bool LoopRun::choose(double ta, const bool* fired) {
  // the requested voltages are the controller's outputs at the state (the reference at ta's
  // right: the interval's)
  DriveInputs in;
  const double z[2] = {zR_, zL_};
  const double w[2] = {wR_, wL_};
  for (int j = 0; j < 2; ++j) in.V[j] = ff0_[j] + ctl_.kp * (ref0_[j] - w[j]) + ctl_.ki * z[j];
  in.w = {wR_, wL_};
  // at a corner, a speed that is a rounding residue of the run (below 1e-14 of the largest
  // reference speed so far: a wheel the loop brought to rest exponentially) is at rest, and
  // select_mode's stick test decides whether it holds
  for (int j = 0; j < 2; ++j) {
    if (fired == nullptr && std::abs(in.w[j]) <= 1e-14 * w_scale_) in.w[j] = 0.0;
  }
  in.heading = phi_a_;
  dm_ = select_mode(c_, dm_, in, fired);
  wR_ = in.w[0];
  wL_ = in.w[1];
  declined_ = mode_decline(dm_, ta);
  return !declined_.declined();
}

// The event functions of dm_ (drive_modes.hpp, drive_event_values) as affine forms of a wheel's
// speed, current and controller output (the requested voltage), as the open loop's
// (ExactRun::set_events): stop sigma w; gear +-sigma T_m; a stuck wheel's breakaway; the limit.
void LoopRun::set_events() {
  n_ev_ = 0;
  if (!hybrid_) return;
  for (int j = 0; j < 2; ++j) {
    const WheelMode& wm = dm_.wheel[j];
    const std::size_t base = static_cast<std::size_t>(j) * ev_per_wheel;
    if (c_.has_current_limit()) {
      const double I = c_.current_limit;
      ev_[n_ev_++] = {base + ev_clip_a, j, I, 0.0, -1.0, 0.0};
      ev_[n_ev_++] = {base + ev_clip_b, j, I, 0.0, 1.0, 0.0};
    }
    if (wm.stuck) {
      const double X = c_.tau_rr - grav_[j], Y = c_.tau_rr + grav_[j];
      const double fwd = c_.tau_s + (X > 0.0 ? X / c_.eta_f : X * c_.eta_b);
      const double back = c_.tau_s + (Y > 0.0 ? Y / c_.eta_f : Y * c_.eta_b);
      const int coupled = alone() ? 1 : 0;  // the other wheel slips beside it
      ev_[n_ev_++] = {base + ev_break_fwd, j, fwd, 0.0, -c_.Kt, 0.0, coupled};
      ev_[n_ev_++] = {base + ev_break_back, j, back, 0.0, c_.Kt, 0.0, -coupled};
      continue;
    }
    if (c_.has_stiction() || c_.has_gear_loss())
      ev_[n_ev_++] = {base + ev_stop, j, 0.0, 1.0 * wm.sigma, 0.0, 0.0};
    if (c_.has_gear_loss()) {
      const double sg = (wm.motor_drives ? 1.0 : -1.0) * wm.sigma;
      ev_[n_ev_++] = {base + ev_gear, j, -sg * wm.sigma * c_.tau_c, -sg * c_.Bm, sg * c_.Kt, 0.0};
    }
  }
}

double LoopRun::stuck_power(int fn, double a, double b) const {
  double e = 0.0;
  for (int j = 0; j < 2; ++j) {
    if (!stuck_[j] || (fn == lf_power_right && j != 0) || (fn == lf_power_left && j != 1)) continue;
    e += stuck_wheel_[j].u_squared_integral(a, b) / c_.R;  // P_j = u_j i_j = u_j^2 / R (w = 0)
  }
  return e;
}

double LoopRun::wheel_z(int j, double tau, const TauH& p) const {
  if (stuck_[j]) return stuck_wheel_[j].z(tau);
  double z = 0.0;
  for (int m = 0; m < 2; ++m) {
    if (!mode_[m].active()) continue;
    z += T_[j][m] * (mode_[m].p0() + tau * mode_[m].p1() + p.h[m]).b;
  }
  return z;
}

}  // namespace ddmr::exact_detail
