// The exact solver's run loop and entry points (include/ddmr/sim/exact.hpp, docs/exact.md).
//
// (scenario, sink, options) => (rows, energy ledger, final state), or "declines" (nullopt)
#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "ddmr/sim/validate.hpp"
#include "ddmr/sim/exact.hpp"
#include "exact_control.hpp"
#include "exact_run.hpp"

namespace ddmr {
namespace exact_detail {
namespace {

bool all_finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

ExactRun::ExactRun(const Scenario& s, const DriveModel& c, SampleSink* sink,
                   const RunOptions& options)
    : s_(s), sink_(sink),
      interval_(options.output_clock ? s.simulation.output_interval : s.simulation.duration),
      stop_(options.stop), c_(c), acc_(c_) {
  q_ = c_.q;
  hybrid_ = c_.is_hybrid();
  brake_ = !c_.regeneration;
  auto init_variants = [this](std::array<Mode, 5>& v, double J) {
    v[0].init(c_, J, gear_factor(c_, true));
    v[1].init(c_, J, gear_factor(c_, false));
    v[2].init(c_, J, 1.0, true);
    if (c_.has_current_limit() && c_.Bm > 0.0) {
      v[3].init(c_, J, gear_factor(c_, true), false, true);
      v[4].init(c_, J, gear_factor(c_, false), false, true);
    }
  };
  for (int m = 0; m < 2; ++m) init_variants(variants_[m], c_.mode_inertia[m]);
  // the planar body with one wheel held at rest: the other obeys its own row, of inertia
  // M11 + J_d (drive_modes.hpp, mode_accelerations), in the wheels' own frame
  if (c_.dynamics == DynamicsModel::planar && hybrid_) {
    for (auto& v : variants_alone_) init_variants(v, c_.M11 + c_.Jd);
  }
  set_frame(c_.dynamics == DynamicsModel::per_wheel);
  for (int m = 0; m < 2; ++m) mode_[m] = variants_[m][0];
  if (s.battery) pack_.emplace(make_battery_model(*s.battery));
}

void ExactRun::set_frame(bool wheels) {
  if (frame_set_ && wheels == wheels_) return;
  frame_set_ = true;
  wheels_ = wheels;
  if (wheels) {
    T_ = {{{1.0, 0.0}, {0.0, 1.0}}};
    U_ = T_;
  } else {
    // w_R = (s + d)/2, w_L = (s - d)/2; inertias of the sum and difference modes
    T_ = {{{0.5, 0.5}, {0.5, -0.5}}};
    U_ = {{{1.0, 1.0}, {1.0, -1.0}}};
  }
  for (int m = 0; m < 2; ++m) {
    weight_[m] = T_[0][m] * T_[0][m] + T_[1][m] * T_[1][m];
    speed_coef_[m] = 0.5 * c_.r * (T_[0][m] + T_[1][m]);
    yaw_coef_[m] = q_ * (T_[0][m] - T_[1][m]);
  }
}

/// Marks the result as failed at time t: a non-finite value (no row with it was written), or a
/// stop; the same causes and hints as the ODE path (RunAccumulator::fail).
SimulationResult& ExactRun::failed(SimulationResult& r, double t, IntegrationStatus status) const {
  acc_.fail(status, t, "", r);
  return r;
}

// Each mode starts from the wheel state at ta with the interval's affine inputs, in the variant
// of the power train's mode dm_ (gear factor or stuck) with its constant forcing.
void ExactRun::begin_interval(double ta, double tb) {
  const bool inductive = c_.has_inductance();
  pr_ = signal_piece(s_.input_right, ta, tb);
  pl_ = signal_piece(s_.input_left, ta, tb);
  // each wheel's constant torque in its mode: -g sigma tau_c' - sigma tau_rr + Q_j (0 stuck);
  // gravity Q_j is constant while the heading is (a slope with a turning motion is declined in
  // run(): yaw_zero_ below)
  gravity_torques(c_, phi_a_, grav_[0], grav_[1]);
  std::array<double, 2> force{};
  for (int j = 0; j < 2; ++j) {
    const WheelMode& wm = dm_.wheel[j];
    if (wm.stuck) continue;
    force[j] = -wm.sigma * (gear_factor(c_, wm.motor_drives) * c_.tau_c + c_.tau_rr) + grav_[j];
  }
  for (int j = 0; j < 2; ++j) {
    held_[j] = dm_.wheel[j].clip != 0;
    i_held_[j] = held_[j] ? dm_.wheel[j].clip * c_.current_limit : 0.0;
  }
  // the planar body with one wheel held: each wheel its own mode
  set_frame(c_.dynamics == DynamicsModel::per_wheel || dm_.wheel[0].stuck != dm_.wheel[1].stuck);
  const bool alone = wheels_ && c_.dynamics == DynamicsModel::planar;
  for (int m = 0; m < 2; ++m) {
    // per wheel (or in the wheels' frame), mode m is wheel m; planar, both wheels share the
    // variant (mode_supported)
    const WheelMode& wm = dm_.wheel[wheels_ ? m : 0];
    const bool held = wm.clip != 0;
    const int k = wm.stuck ? 2 : (held ? 3 : 0) + (wm.motor_drives ? 0 : 1);
    mode_[m] = alone ? variants_alone_[m][k] : variants_[m][k];
    const double w = U_[m][0] * wR_ + U_[m][1] * wL_;
    double i = inductive ? U_[m][0] * iR_ + U_[m][1] * iL_ : 0.0;
    double v0 = U_[m][0] * pr_.value + U_[m][1] * pl_.value;
    double v1 = U_[m][0] * pr_.slope + U_[m][1] * pl_.slope;
    double f = U_[m][0] * force[0] + U_[m][1] * force[1];
    if (held) {
      // the mode's current is held: i = U (clip I); stuck, the electrical row then stays at
      // i (V = R i); slipping, the held current drives the wheel as a constant g K_t' i
      i = U_[m][0] * i_held_[0] + U_[m][1] * i_held_[1];
      if (wm.stuck) {
        v0 = c_.R * i;
        v1 = 0.0;
      } else {
        f += mode_[m].gear() * c_.Kt * i;
      }
    }
    mode_[m].begin(w, i, v0, v1, f);
    sigma_coef_[m] = 0.0;
    for (int j = 0; j < 2; ++j) {
      if (!dm_.wheel[j].stuck) sigma_coef_[m] += dm_.wheel[j].sigma * T_[j][m];
    }
  }
  yaw_zero_ = true;
  for (int m = 0; m < 2; ++m) {
    if (yaw_coef_[m] != 0.0 && mode_[m].active()) yaw_zero_ = false;
  }
  if (!yaw_zero_ && wheels_ && !alone && mode_[0].same_interval(mode_[1])) {
    yaw_zero_ = true;
  }
  mirrored_ = pr_.value == pl_.value && pr_.slope == pl_.slope &&
              (wheels_ ? !alone && mode_[0].same_interval(mode_[1])
                                                       : !mode_[1].active());
}

// Peaks at the nodes and critical points, powers cut at their sign changes; pend is the point
// at the end of the interval.
void ExactRun::scan(double h, std::vector<double>& nodes, Point& pend) {
  grid(h, nodes);
  Point pa, pb;
  Point* left = &pa;
  Point* right = &pb;
  eval(0.0, *left);
  track_peaks(*left);
  for (int fn = 0; fn <= fn_power; ++fn) last_cut_[fn] = *left;
  last_bus_cut_ = *left;
  brake_interval_ = 0.0;
  // Interior nodes at a repeated spacing are propagated by e^{A dt} (a 2 x 2 product instead of
  // exponentials); the end node is evaluated directly, as are all refined points.
  std::array<M2, 2> prop{};
  double prop_dt = -1.0;
  for (std::size_t n = 1; n < nodes.size(); ++n) {
    const double dt = nodes[n] - nodes[n - 1];
    if (n + 1 < nodes.size() && n > 1 &&
        std::abs(dt - (nodes[n - 1] - nodes[n - 2])) <= 1e-12 * dt) {
      if (!(std::abs(dt - prop_dt) <= 1e-12 * dt)) {
        for (int m = 0; m < 2; ++m) prop[m] = mode_[m].expm(dt);
        prop_dt = dt;
      }
      step_from(*left, nodes[n], prop, *right);
    } else {
      eval(nodes[n], *right);
    }
    track_peaks(*right);
    scan_interval(*left, *right);
    std::swap(left, right);
  }
  pend = *left;
  for (int fn = 0; fn <= (mirrored_ ? 0 : fn_power); ++fn) cut(fn, pend);
  if (brake_) cut(fn_bus, pend);
}

// The rows on [ta, tb) (and tb itself at the end of the run); advances the pose to tb. False if
// the run failed (r says why).
bool ExactRun::emit_samples(double ta, double tb, bool last, const SampleClock& clock,
                            SimulationResult& r) {
  const double h = tb - ta;
  double tau_prev = 0.0, xs = x_a_, ys = y_a_;
  Point p, p0;
  eval(0.0, p0);
  while (next_ < clock.count()) {
    const double ts = clock.time(next_);
    if (!(ts < tb || (last && ts <= tb))) break;
    const double tau = std::max(0.0, std::min(ts - ta, h));
    eval(tau, p);
    pose_advance(tau_prev, tau, xs, ys);
    tau_prev = tau;
    double wr = 0.0, wl = 0.0, ar = 0.0, al = 0.0, jr = 0.0, jl = 0.0;
    for (int m = 0; m < 2; ++m) {
      wr += T_[0][m] * p.mode[m].w;
      wl += T_[1][m] * p.mode[m].w;
      ar += T_[0][m] * p.mode[m].dw;
      al += T_[1][m] * p.mode[m].dw;
      jr += T_[0][m] * p.mode[m].ddw;
      jl += T_[1][m] * p.mode[m].ddw;
    }
    Sample smp = make_sample(
        c_, ts, xs, ys, heading_at(tau, p), p.f[fn_speed], wr, wl,
        held_[0] ? c_.R * i_held_[0] + c_.Ke * wr : pr_.at(ta + tau),
        held_[1] ? c_.R * i_held_[1] + c_.Ke * wl : pl_.at(ta + tau), p.f[fn_current_right],
        p.f[fn_current_left], p.f[fn_power_right],
        p.f[fn_power_left], energy_a_ + power_integral(fn_power, p0, p));
    if (pack_) {
      // the pack at the row (a stop is declined after the interval; the dry run met it first)
      (void)pack_to(ta, tau);
      smp.battery_voltage_V = pack_->terminal_V();
      smp.battery_current_A = pack_->current_A();
      smp.soc = pack_->soc();
    }
    if (!row_finite(smp)) {
      failed(r, ts);
      return false;
    }
    if ((next_ & 1023u) == 0 && stop_ != nullptr && stop_()) {
      failed(r, ts, IntegrationStatus::interrupted);
      return false;
    }
    if (sink_->wants_motion()) {
      sink_->on_sample_with_motion(smp, WheelMotion{wr, wl, ar, al, jr, jl});
    } else {
      sink_->on_sample(smp);
    }
    ++next_;
  }
  pose_advance(tau_prev, h, xs, ys);
  x_a_ = xs;
  y_a_ = ys;
  return true;
}

// The net energies and each dissipated ledger term over the interval, in closed form.
void ExactRun::integrate_energies(double h, const Point& pend) {
  Point p0;
  eval(0.0, p0);
  const double eR = power_integral(fn_power_right, p0, pend);
  const double eL = power_integral(fn_power_left, p0, pend);
  net_R_ += eR;
  net_L_ += eL;
  energy_a_ += eR + eL;
  for (int m = 0; m < 2; ++m) {
    const Mode& md = mode_[m];
    if (!md.active()) continue;
    V2 H0, H1;
    const V2 ha = md.z0(), hb = pend.h[m];
    md.h_integrals(0.0, ha, h, hb, H0, H1);
    // int i^2, int i w, int w^2 of the mode, weighted by its share of the two wheels
    // int i^2, int i w, int w^2 of the mode, weighted by its share of the two wheels; int |w_j|
    // through the wheels' directions of slip; the mode's gear factor
    const ModeQuadratics q{
        weight_[m] * md.product(md.current(), md.current(), 0.0, ha, h, hb, H0, H1),
        weight_[m] * md.product(md.current(), md.omega(), 0.0, ha, h, hb, H0, H1),
        weight_[m] * md.product(md.omega(), md.omega(), 0.0, ha, h, hb, H0, H1),
        md.stuck() ? 0.0 : sigma_coef_[m] * md.omega_integral(h, hb), md.gear(), 0.0};
    for (std::size_t k = 0; k < kDissipatedTermCount; ++k) {
      // an active term without a closed form never gets here (exact_not_applicable_reason)
      if (kDissipatedTerms[k].exact != nullptr) dissipated_[k] += kDissipatedTerms[k].exact(c_, q);
    }
  }
  // the interval's duration and the bus's negative part, once (the bus-side terms)
  ModeQuadratics qt;
  qt.duration = h;
  qt.bus_returned = brake_interval_;
  for (std::size_t k = 0; k < kDissipatedTermCount; ++k) {
    if (kDissipatedTerms[k].exact != nullptr) dissipated_[k] += kDissipatedTerms[k].exact(c_, qt);
  }
}

// The closed form covers a mode of the planar body only if both wheels share the variant: both
// stuck, or both slipping with the same gear factor (then the sum and difference decouple).
bool ExactRun::mode_supported(const DriveMode& m) const {
  if (c_.dynamics == DynamicsModel::per_wheel) return true;
  const WheelMode &a = m.wheel[0], &b = m.wheel[1];
  // one wheel held at rest: the other alone in the wheels' frame, unless its current is held
  // too (held beside free couples nothing then, but the held variant of the free wheel alone is
  // not formed)
  if (a.stuck != b.stuck) return (a.stuck ? b : a).clip == 0;
  // both currents held at the limit or both free (one held beside one free couples the modes)
  if ((a.clip != 0) != (b.clip != 0)) return false;
  return a.stuck || gear_factor(c_, a.motor_drives) == gear_factor(c_, b.motor_drives);
}

SolverDecline ExactRun::mode_decline(const DriveMode& m, double t) const {
  const WheelMode &a = m.wheel[0], &b = m.wheel[1];
  if (a.stuck != b.stuck)
    return run_decline("one wheel stuck beside a turning one whose current is held at the limit "
                       "at t = {:g} s",
                       {t}, s_, c_, {"current_limit"});
  if ((a.clip != 0) != (b.clip != 0))
    return run_decline("one motor's current held at the limit beside a free one at t = {:g} s "
                       "(the planar body couples them)",
                       {t}, s_, c_, {"current_limit"});
  return run_decline("the two gears in different directions of power flow at t = {:g} s (the "
                     "planar body couples them)",
                     {t}, s_, c_, {"gear_loss"});
}

// The event functions of dm_ (drive_modes.hpp, drive_event_values), as linear forms of the wheel
// speed and current: stop sigma w; gear +-sigma T_m = +-sigma (K_t' i - B_m' w - sigma tau_c');
// breakaway forward tau_s' + tau_rr / eta_f - K_t' i (the sign of -a^+), backward
// K_t' i + tau_s' + tau_rr / eta_f (the sign of a^-): a stuck wheel's a^sigma has the sign of
// g (K_t' i - sigma tau_s') - sigma tau_rr, which changes where sigma K_t' i = tau_s' + tau_rr/eta_f.
void ExactRun::set_events() {
  n_ev_ = 0;
  if (!hybrid_) return;
  for (int j = 0; j < 2; ++j) {
    const WheelMode& wm = dm_.wheel[j];
    const std::size_t base = static_cast<std::size_t>(j) * ev_per_wheel;
    if (c_.has_current_limit()) {
      // drive_event_values: free, I - i and I + i; held (L > 0), clip (V - R clip I - K_e' w);
      // held (L = 0), clip (V - K_e' w) / R - I
      const double I = c_.current_limit;
      if (wm.clip == 0) {
        ev_[n_ev_++] = {base + ev_clip_a, j, I, 0.0, -1.0, 0.0};
        ev_[n_ev_++] = {base + ev_clip_b, j, I, 0.0, 1.0, 0.0};
      } else if (c_.has_inductance()) {
        ev_[n_ev_++] = {base + ev_clip_a, j, -c_.R * I, -wm.clip * c_.Ke, 0.0, 1.0 * wm.clip};
      } else {
        ev_[n_ev_++] = {base + ev_clip_a, j, -I, -wm.clip * c_.Ke / c_.R, 0.0, wm.clip / c_.R};
      }
    }
    if (wm.stuck) {
      // with gravity Q: a^+ > 0 where K_t' i - tau_s' > X / eta_f (X = tau_rr - Q > 0) or
      // > X eta_b (X <= 0: the gear is backdriven below tau_s'); a^- > 0 where K_t' i + tau_s' >
      // -Y / eta_f (Y = tau_rr + Q > 0) or > -Y eta_b (Y <= 0)
      const double X = c_.tau_rr - grav_[j], Y = c_.tau_rr + grav_[j];
      const double fwd = c_.tau_s + (X > 0.0 ? X / c_.eta_f : X * c_.eta_b);
      const double back = c_.tau_s + (Y > 0.0 ? Y / c_.eta_f : Y * c_.eta_b);
      // the other wheel slipping beside it on the planar body: the coupled acceleration
      const int coupled = wheels_ && c_.dynamics == DynamicsModel::planar ? 1 : 0;
      ev_[n_ev_++] = {base + ev_break_fwd, j, fwd, 0.0, -c_.Kt, 0.0, coupled};
      ev_[n_ev_++] = {base + ev_break_back, j, back, 0.0, c_.Kt, 0.0, -coupled};
      continue;
    }
    if (c_.has_stiction() || c_.has_gear_loss()) ev_[n_ev_++] = {base + ev_stop, j, 0.0, 1.0 * wm.sigma, 0.0};
    if (c_.has_gear_loss()) {
      const double sg = (wm.motor_drives ? 1.0 : -1.0) * wm.sigma;
      ev_[n_ev_++] = {base + ev_gear, j, -sg * wm.sigma * c_.tau_c, -sg * c_.Bm, sg * c_.Kt};
    }
  }
}

void ExactRun::finish(const SampleClock& clock, std::size_t intervals, double t_end,
                      SimulationResult& r) {
  r.solver.stats.steps = intervals;
  r.solver.stats.segments = intervals;
  r.solver.samples = clock.count();
  r.peak = acc_.peaks();
  // the final row: speed v = r (w_R + w_L) / 2 (no power: the summary does not use it)
  const Sample last = make_sample(c_, t_end, x_a_, y_a_, phi_a_, body_speed(c_, wR_, wL_), wR_,
                                  wL_, 0.0, 0.0, iR_, iL_, 0.0, 0.0, energy_a_);
  // a lobe of |P| ~ 1e-13 W can integrate to a rounding-sized value of either sign: the drawn and
  // returned energies are integrals of non-negative functions, so never below 0
  SourceIntegrals src;
  src.right_J = net_R_;
  src.left_J = net_L_;
  src.drawn_J = std::max(0.0, drawn_[fn_power]);
  src.returned_J = std::max(0.0, returned_[fn_power]);
  src.drawn_right_J = std::max(0.0, drawn_[fn_power_right]);
  src.returned_right_J = std::max(0.0, returned_[fn_power_right]);
  src.drawn_left_J = std::max(0.0, drawn_[fn_power_left]);
  src.returned_left_J = std::max(0.0, returned_[fn_power_left]);
  acc_.summarise(last, src, dissipated_, s_.supply.regen_efficiency, r);
  if (pack_) {
    // as the ODE path's summary of a run on a battery (simulate.cpp)
    BatteryReport b = pack_->report(make_battery_model(*s_.battery).initial_soc);
    EnergySummary& e = r.energy;
    e.brake_loss_J += b.charge_limited_J;  // what the pack could not take: the brake resistor
    e.bus_J = e.net_J + e.electronics_J + e.brake_loss_J;
    b.bus_residual_J = b.terminal_energy_J - e.bus_J;  // the loop V_t I = P
    r.battery = b;
  }
  (void)acc_.check_balance(balance_bound(s_.simulation), r);
}

std::optional<SimulationResult> ExactRun::run() {
  thread_local std::vector<double> bps, bounds, nodes;
  segment_bounds(s_, bounds, bps);  // reused buffers: no allocation once warm
  nodes_ = &nodes;
  const double t_end = bounds.back();
  const SampleClock clock(t_end, interval_);

  SimulationResult r;
  r.solver.exact = true;
  r.solver.method = resolve_method(s_.simulation.method, s_.robot, s_.simulation.duration);
  r.solver.rtol = s_.simulation.rtol;
  r.solver.atol = s_.simulation.atol;

  x_a_ = s_.initial.x;
  y_a_ = s_.initial.y;
  phi_a_ = s_.initial.heading;
  Point pend;
  acc_.start_at(s_.initial.x, s_.initial.y, s_.initial.heading);
  std::array<bool, kDriveEventCount> fired{};
  // the power train's mode at a state: select_mode's rule (drive_modes.hpp), as the ODE path
  auto choose = [this](double t, const bool* f) {
    DriveInputs in;
    in.V = {pr_.at(t), pl_.at(t)};
    in.w = {wR_, wL_};
    in.i = {iR_, iL_};
    in.heading = phi_a_;
    dm_ = select_mode(c_, dm_, in, f);
    wR_ = in.w[0];
    wL_ = in.w[1];
    if (c_.has_inductance()) {
      iR_ = in.i[0];
      iL_ = in.i[1];
    }
    if (mode_supported(dm_)) return true;
    declined_ = mode_decline(dm_, t);
    return false;
  };
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    const double tb = bounds[k + 1];
    double ta = bounds[k];
    const bool last_interval = k + 2 == bounds.size();
    if (stop_ != nullptr && stop_()) return failed(r, ta, IntegrationStatus::interrupted);
    if (hybrid_) {
      pr_ = signal_piece(s_.input_right, ta, tb);
      pl_ = signal_piece(s_.input_left, ta, tb);
      if (!choose(ta, nullptr)) return std::nullopt;  // an input corner may change the mode
    }
    int events_here = 0;
    while (true) {
      begin_interval(ta, tb);
      // gravity turns with the heading: only a run without yaw keeps it constant
      if (c_.has_slope() && !yaw_zero_) {
        declined_ = run_decline("a slope while the robot turns: gravity turns with the heading",
                                {}, s_, c_, {"slope"});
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
      const double te = event ? ta + h : tb;
      if (pack_) {
        if (held_[0] || held_[1]) {
          // the driver's voltage then follows the wheel (R I + K_e' w): not bounded here
          declined_ = run_decline("a current held at the limit on a pack at t = {:g} s", {ta}, s_,
                                  c_, {"current_limit", "battery"});
          return std::nullopt;
        }
        // the requested voltages are affine on the interval: their largest |V| at its ends
        v_interval_max_ = std::max({std::abs(pr_.value), std::abs(pr_.value + pr_.slope * h),
                                    std::abs(pl_.value), std::abs(pl_.value + pl_.slope * h)});
        pack_->begin_interval();
        pack_->reset_interval_min();
      }
      if (sink_ != nullptr) {
        if (!emit_samples(ta, te, last_interval && !event, clock, r)) return r;
      } else {
        pose_advance(0.0, h, x_a_, y_a_);
      }
      if (!pack_to(ta, h)) {
        declined_ = pack_->decline(s_, c_);
        return std::nullopt;
      }
      integrate_energies(h, pend);
      if (held_[0] || held_[1]) limited_s_ += h;
      phi_a_ = heading_at(h, pend);
      // the wheel state at the end of the interval (or at the event)
      wR_ = T_[0][0] * pend.mode[0].w + T_[0][1] * pend.mode[1].w;
      wL_ = T_[1][0] * pend.mode[0].w + T_[1][1] * pend.mode[1].w;
      iR_ = pend.f[fn_current_right];
      iL_ = pend.f[fn_current_left];
      bool finite = all_finite({wR_, wL_, iR_, iL_, x_a_, y_a_, phi_a_, energy_a_,
                                drawn_[fn_power], returned_[fn_power], acc_.peaks().current_A,
                                acc_.peaks().power_W});
      for (double e : dissipated_) finite = finite && std::isfinite(e);
      if (pack_) finite = finite && pack_->finite();
      if (!finite) return failed(r, ta);
      if (!event) break;
      // on the event: the next mode, chosen on the state there
      ++events_;
      events_here = h > 1e-12 ? 0 : events_here + 1;
      if (events_here > 64) {  // a chattering mode choice: the ODE path
        declined_ = run_decline("more than 64 mode changes at t = {:g} s (chattering)", {te}, s_,
                                c_, {"coulomb", "gear_loss", "rolling", "current_limit"});
        return std::nullopt;
      }
      if (!choose(te, fired.data())) return std::nullopt;
      ta = te;
    }
  }
  finish(clock, bounds.size() - 1, t_end, r);
  r.solver.stats.events = events_;
  if (hybrid_) {
    // as the ODE path reports a drive with modes
    PowerTrainReport pt;
    pt.current_limited_s = limited_s_;
    pt.events = events_;
    r.power_train = pt;
  }
  return r;
}

}  // namespace exact_detail

namespace exact_detail {
namespace {

/// Every rate of the modes' matrices is a finite double (no overflow of R/L or 1/J).
bool rates_out_of_range(const DriveModel& c) {
  const double D = c.R * c.Bm + c.Kt * c.Ke;
  for (double J : {c.mode_inertia[0], c.mode_inertia[1]}) {
    const double rates[] = {D / (c.R * J), c.Bm / J, c.Kt / J, c.L > 0.0 ? c.R / c.L : 0.0,
                            c.L > 0.0 ? c.Ke / c.L : 0.0, c.L > 0.0 ? D / (J * c.L) : 0.0};
    for (double v : rates) {
      if (!std::isfinite(v)) return true;
    }
  }
  return false;
}

// The open-loop closed form's own domain, beside the terms it does not take (kOpenLoopScope,
// sim/drive_terms.hpp: a Stribeck curve, the Coriolis term, a battery). What it reads of the
// scenario: robot (all of RobotParams, through DriveModel), input_right / input_left
// (piecewise-affine signals), initial pose, simulation (duration, output_interval, method, rtol,
// atol) and supply.regen_efficiency. The power train's modes that only a run can reach and the
// closed form does not cover are declined by ExactRun::run as they happen (mode_supported, a
// slope with yaw, >64 events at one time).
constexpr SolverCondition kConditions[] = {
    {"the driver's current limit without viscous friction (B_m' = 0): the held mode's closed form "
     "needs B_m' > 0",
     {"driver.current_limit", "motor.viscous_friction"},
     [](const Scenario&, const DriveModel& c) { return c.has_current_limit() && !(c.Bm > 0.0); }},
    {"an active energy term of the ledger has no closed form (model/power_terms.hpp)",
     {},
     [](const Scenario&, const DriveModel& c) { return first_term_without_exact(c) != nullptr; }},
    {"a mode inertia is not positive",
     {"chassis.mass", "wheel.inertia", "motor.rotor_inertia"},
     [](const Scenario&, const DriveModel& c) {
       const double J0 = c.mode_inertia[0], J1 = c.mode_inertia[1];
       return !(J0 > 0.0) || !(J1 > 0.0) || !std::isfinite(J0) || !std::isfinite(J1);
     }},
    {"motor constants outside the domain of the closed form (R > 0, K_t K_e > 0, L >= 0, B_m >= 0)",
     {"motor.resistance", "motor.torque_constant", "motor.back_emf_constant",
      "motor.viscous_friction"},
     [](const Scenario&, const DriveModel& c) {
       return !(c.R > 0.0) || !(c.Kt * c.Ke > 0.0) || !(c.L >= 0.0) || !(c.Bm >= 0.0);
     }},
    {"a time constant of the drive is out of floating-point range",
     {"motor.inductance", "motor.resistance"},
     [](const Scenario&, const DriveModel& c) { return rates_out_of_range(c); }},
};

}  // namespace
}  // namespace exact_detail

SolverDecline exact_decline(const Scenario& s, const DriveModel& c) {
  // a [motion] profile: the speed-controlled closed loop (exact_control.cpp)
  if (s.motion) return exact_detail::controlled_decline(s, c);
  SolverDecline d = terms_declining(kOpenLoopScope, s, c);
  if (!d.declined()) d = first_condition(exact_detail::kConditions, s, c);
  return d;
}

std::string exact_not_applicable_reason(const Scenario& s) {
  return exact_not_applicable_reason(s, make_drive_model(s.robot));
}

std::string exact_not_applicable_reason(const Scenario& s, const DriveModel& c) {
  return exact_decline(s, c).reason();
}

bool exact_applicable(const Scenario& s) { return exact_not_applicable_reason(s).empty(); }

std::optional<SimulationResult> simulate_exact(const Scenario& s, SampleSink* sink,
                                               const RunOptions& options) {
  if (const auto issue = validate_scenario(s)) return invalid_input_result(*issue);
  return simulate_exact(s, make_drive_model(s.robot), sink, options);
}

std::optional<SimulationResult> simulate_exact(const Scenario& s, const DriveModel& c,
                                               SampleSink* sink, const RunOptions& options,
                                               SolverDecline* why) {
  if (s.motion) return exact_detail::simulate_controlled_exact(s, c, sink, options, why);
  if (SolverDecline d = exact_decline(s, c); d.declined()) {
    if (why != nullptr) *why = std::move(d);
    return std::nullopt;
  }
  if (sink != nullptr && (c.is_hybrid() || c.has_slope() || s.battery)) {
    // the power train may enter a mode the closed form does not cover (a stuck wheel beside a
    // slipping one on the planar body, different gear factors, a slope with a turning motion,
    // chattering): find out on a
    // summary-only run first, so that no row reaches the sink of a run the ODE path then redoes
    exact_detail::ExactRun dry(s, c, nullptr, RunOptions{.output_clock = false, .stop = options.stop});
    if (!dry.run()) {
      if (why != nullptr) *why = dry.declined();
      return std::nullopt;
    }
  }
  exact_detail::ExactRun run(s, c, sink, options);
  std::optional<SimulationResult> r = run.run();
  if (!r && why != nullptr) *why = run.declined();
  return r;
}

}  // namespace ddmr
