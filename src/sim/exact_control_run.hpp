// Internal: the exact path's run under speed control (docs/exact.md, "Speed control"): the
// closed loop's run state. The scan (exact_control_scan.cpp) evaluates the modes on each interval,
// locates the extremes and sign changes and integrates the pose; the run loop (exact_control.cpp)
// walks the intervals, takes the rows and sums the ledger.
//
// (scenario with [motion], sink, options) => (rows, energy ledger, final state, tracking report)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "ddmr/model/power_terms.hpp"
#include "ddmr/sim/control.hpp"
#include "ddmr/sim/drive_modes.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/scenario.hpp"
#include "exact_loop_mode.hpp"
#include "pack_beside.hpp"

namespace ddmr::exact_detail {

enum LoopFn {
  lf_power_right, lf_power_left, lf_power, lf_speed, lf_bus,  // cut at their sign changes
  lf_current_right, lf_current_left, lf_u_right, lf_u_left,   // extremes only
  lf_count
};

/// A time of an interval and each mode's transient there, h_m = e^{A_m tau} z0_m: all that the
/// integrals between two times read.
struct TauH {
  double tau = 0.0;
  std::array<V2, 2> h{};
};

/// Everything at one time of an interval.
struct LoopPoint : TauH {
  std::array<Jet, lf_count> f{};
  std::array<Jet, 2> w{}, i{};  ///< wheel speeds and currents (right, left)
};

/// An event function of the power train's mode on one wheel j, affine in the wheel's outputs:
/// k0 + kw w_j + ki i_j + kv u_j (drive_modes.hpp, drive_event_values, with the controller's
/// output u_j as the requested voltage).
struct LoopEvent {
  std::size_t index = 0;  ///< its place among the drive's event functions (WheelEvent)
  int wheel = 0;
  double k0 = 0.0, kw = 0.0, ki = 0.0, kv = 0.0;
  /// A held wheel's breakaway beside a slipping one on the planar body (+1 forward, -1 back):
  /// its acceleration there couples to the other wheel's torque through M12, so the function is
  /// drive_modes.hpp's breakaway_acceleration itself (k0 then only scales rounding)
  int coupled = 0;
};

/// A wheel held at rest by static friction (w = 0) on an interval: its integral and output are
/// polynomials, z = z0 + r0 tau + r1 tau^2 / 2 and u = U0 + U1 tau + U2 tau^2, i = u / R.
struct StuckWheel {
  double z0 = 0.0, r0 = 0.0, r1 = 0.0;
  double U0 = 0.0, U1 = 0.0, U2 = 0.0;
  double z(double tau) const { return z0 + tau * (r0 + 0.5 * r1 * tau); }
  Jet u(double tau) const { return {U0 + tau * (U1 + U2 * tau), U1 + 2.0 * U2 * tau, 2.0 * U2}; }
  /// int_a^b u^2 dtau.
  double u_squared_integral(double a, double b) const {
    // u^2 = U0^2 + 2 U0 U1 t + (U1^2 + 2 U0 U2) t^2 + 2 U1 U2 t^3 + U2^2 t^4
    const double c[5] = {U0 * U0, 2.0 * U0 * U1, U1 * U1 + 2.0 * U0 * U2, 2.0 * U1 * U2, U2 * U2};
    auto F = [&c](double t) {
      double s = 0.0;
      for (int k = 4; k >= 0; --k) s = s * t + c[k] / (k + 1);
      return s * t;
    };
    return F(b) - F(a);
  }
};

/// int_a^b f for a complex-valued analytic f, by Gauss-Kronrod 7-15 bisected until the
/// Kronrod-Gauss difference is below 1e-8 of the piece's L1 norm or 1e-15 (as the open-loop pose,
/// exact_scan.cpp), at most 1024 panels.
template <class F>
std::complex<double> adaptive_gauss_kronrod(F&& f, double a, double b) {
  using GK = boost::math::quadrature::gauss_kronrod<double, 15>;
  int budget = 1024;
  auto adaptive = [&f, &budget](auto&& self, double lo, double hi,
                                int depth) -> std::complex<double> {
    double err = 0.0, l1 = 0.0;
    const std::complex<double> q = GK::integrate(f, lo, hi, 0, 0.0, &err, &l1);
    if (depth == 0 || --budget <= 0 || !std::isfinite(err) || err <= std::max(1e-8 * l1, 1e-15)) {
      return q;
    }
    const double mid = 0.5 * (lo + hi);
    return self(self, lo, mid, depth - 1) + self(self, mid, hi, depth - 1);
  };
  return adaptive(adaptive, a, b, 24);
}

/// The controller of the run: the default gains (control.hpp) unless the scenario sets them, as
/// simulate() builds it.
inline SpeedControl scenario_control(const Scenario& s, const DriveModel& c) {
  SpeedControl ctl = default_speed_control(c, s.supply.voltage);
  if (s.control.kp) ctl.kp = *s.control.kp;
  if (s.control.ki) ctl.ki = *s.control.ki;
  return ctl;
}

/// e^{A tau} of both modes at fixed offsets tau_n of an interval of length h (the scan's grid, the
/// pose's Gauss nodes): a sampled leg's intervals mostly have a few lengths (k T - (k - 1) T takes
/// a handful of rounded values), so the exponentials are formed once per length instead of at
/// every node of every interval. Keyed by h exactly, a tag (which modes are active, which node
/// set) and both modes' matrices A, so that one cache serves every run of the thread; a value
/// is the same function of h whether it comes from the cache or not (expm at the same offsets),
/// so that a run does not depend on what ran before it on the thread.
struct NodeExps {
  double h = -1.0;
  int tag = -1;
  std::array<M2, 2> A{};
  std::vector<double> tau;
  std::array<std::vector<M2>, 2> E;

  bool holds(double h_in, int tag_in, const std::array<LoopMode, 2>& modes) const {
    if (h_in != h || tag_in != tag) return false;
    for (int m = 0; m < 2; ++m) {
      const M2& a = modes[m].A();
      if (a.a11 != A[m].a11 || a.a12 != A[m].a12 || a.a21 != A[m].a21 || a.a22 != A[m].a22)
        return false;
    }
    return true;
  }
  /// Forms e^{A tau_n} of each active mode (tag bit m) at the offsets in `taus`.
  void set(double h_in, int tag_in, const std::array<LoopMode, 2>& modes,
           const std::vector<double>& taus) {
    h = h_in;
    tag = tag_in;
    tau.assign(taus.begin(), taus.end());
    for (int m = 0; m < 2; ++m) {
      A[m] = modes[m].A();
      E[m].resize(taus.size());
      for (std::size_t n = 0; n < taus.size(); ++n) {
        E[m][n] = (tag_in >> m) & 1 ? modes[m].expm(taus[n]) : M2{};
      }
    }
  }
};

/// A few NodeExps, replaced in turn. A length is cached on its second request in a row of misses
/// (a plan's corner splits a sample interval into one-off lengths: those get null, and the caller
/// forms the same exponentials itself).
struct NodeExpsCache {
  std::array<NodeExps, 8> slot;
  std::size_t next = 0, hit = 0;
  double last_miss = -1.0;
  /// Every slot's buffers at once (the thread's first run), so that later runs do not allocate
  /// when a slot is first filled (a grid has at most a few dozen nodes).
  NodeExpsCache() {
    for (NodeExps& e : slot) {
      e.tau.reserve(64);
      for (auto& v : e.E) v.reserve(64);
    }
  }
  /// The entry for (h, tag, modes), formed from make_taus(h, taus) if none holds it and h was
  /// the last miss too; else null.
  template <class MakeTaus>
  const NodeExps* get(double h, int tag, const std::array<LoopMode, 2>& modes,
                      std::vector<double>& taus, MakeTaus&& make_taus) {
    if (slot[hit].holds(h, tag, modes)) return &slot[hit];  // mostly the last one found
    for (std::size_t k = 0; k < slot.size(); ++k) {
      if (slot[k].holds(h, tag, modes)) {
        hit = k;
        return &slot[k];
      }
    }
    const bool again = h == last_miss;
    last_miss = h;
    if (!again) return nullptr;
    hit = next;
    NodeExps& e = slot[next];
    next = (next + 1) % slot.size();
    make_taus(h, taus);
    e.set(h, tag, modes, taus);
    return &e;
  }
};

class LoopRun {
 public:
  LoopRun(const Scenario& s, const DriveModel& c, SampleSink* sink, const RunOptions& options)
      : s_(s), c_(c), ctl_(scenario_control(s, c)), profile_(s.motion->profile),
        follower_(std::get_if<FollowerMotion>(&profile_)),
        sampled_(follower_ != nullptr && follower_is_sampled(follower_->params)), sink_(sink),
        interval_(options.output_clock ? s.simulation.output_interval : s.simulation.duration),
        stop_(options.stop), acc_(c_) {
    cu_ = V2{-ctl_.kp, ctl_.ki};
    ci_ = V2{-(ctl_.kp + c_.Ke) / c_.R, ctl_.ki / c_.R};
    norm_cu_ = std::hypot(cu_.a, cu_.b);
    norm_ci_ = std::hypot(ci_.a, ci_.b);
    ok_ = true;
    hybrid_ = c_.is_hybrid();
    variant_gear_ = {gear_factor(c_, true), gear_factor(c_, false)};
    for (int k = 0; k < 2; ++k) quadratics_[k].gear_factor = variant_gear_[k];
    for (int m = 0; m < 2; ++m) {
      for (int k = 0; k < 2; ++k) {
        ok_ = ok_ && variants_[m][k].init(closed_loop_matrix(c_, c_.mode_inertia[m], ctl_.kp,
                                                             ctl_.ki, variant_gear_[k]));
      }
    }
    if (c_.dynamics == DynamicsModel::planar && hybrid_) {
      // one wheel of the planar body held at rest: the other obeys its own row, of inertia
      // M11 + J_d (drive_modes.hpp, mode_accelerations)
      for (int k = 0; k < 2; ++k) {
        ok_ = ok_ && variant_alone_[k].init(closed_loop_matrix(c_, c_.M11 + c_.Jd, ctl_.kp,
                                                               ctl_.ki, variant_gear_[k]));
      }
    }
    set_frame(c_.dynamics == DynamicsModel::per_wheel);
    if (s.battery) pack_.emplace(make_battery_model(*s.battery));
  }

  /// The modes' frame: the wheels themselves (per wheel, or one wheel of the planar body held at
  /// rest), the sum and difference of the planar body, or, on the planar body with the two gears
  /// in different directions (gear factors g_R != g_L), the eigenvectors of
  /// N = (M + J_d 1)^-1 diag(g_j alpha) (set_modes); the weights that follow from it.
  enum class Frame { none, sum_difference, wheels, eigen };
  void set_frame(bool wheels) { set_frame_to(wheels ? Frame::wheels : Frame::sum_difference, -1); }
  void set_frame_to(Frame f, int combo) {
    if (f == frame_ && combo == combo_) return;
    frame_ = f;
    combo_ = combo;
    wheels_ = f == Frame::wheels;
    if (f == Frame::wheels) {
      T_ = {{{1.0, 0.0}, {0.0, 1.0}}};
      U_ = T_;
    } else if (f == Frame::sum_difference) {
      // w_R = (s + d)/2, w_L = (s - d)/2
      T_ = {{{0.5, 0.5}, {0.5, -0.5}}};
      U_ = {{{1.0, 1.0}, {1.0, -1.0}}};
    } else {
      const EigenFrame& e = eigen_frame(combo);
      T_ = e.T;
      U_ = e.U;
    }
    for (int m = 0; m < 2; ++m) {
      weight_[m] = T_[0][m] * T_[0][m] + T_[1][m] * T_[1][m];
      speed_coef_[m] = 0.5 * c_.r * (T_[0][m] + T_[1][m]);
      yaw_coef_[m] = c_.q * (T_[0][m] - T_[1][m]);
      variant_[m] = -1;  // the modes' matrices are the frame's
      for (int n = 0; n < 2; ++n) {
        has_X_[m][n] = false;
        for (auto& kind : sylvester_) kind[m][n].set = false;
      }
      if (f == Frame::eigen) {
        mode_[m] = eigen_frame(combo).mode[m];
        variant_[m] = 2 + combo;
      } else {
        set_variant(m, 0);
      }
    }
    // int P_j = sum_{m,n} T_jm T_jn int u_m i_n; P's weights are the sum over the wheels
    for (int j = 0; j < 2; ++j) {
      power_weights_[j] = {T_[j][0] * T_[j][0], T_[j][0] * T_[j][1], T_[j][1] * T_[j][0],
                           T_[j][1] * T_[j][1]};
    }
    const M2 &wr = power_weights_[0], &wl = power_weights_[1];
    power_weights_[lf_power] = {wr.a11 + wl.a11, wr.a12 + wl.a12, wr.a21 + wl.a21, wr.a22 + wl.a22};
  }
  /// Whether the frame is the planar body's one wheel alone (the other held).
  bool alone() const { return wheels_ && c_.dynamics == DynamicsModel::planar; }
  /// The mode inertia of mode m in the frame.
  double mode_inertia(int m) const {
    if (frame_ == Frame::eigen) return eigen_[combo_].J[m];
    return alone() ? c_.M11 + c_.Jd : c_.mode_inertia[m];
  }

  /// False if a closed-loop matrix is not stable (the run cannot start).
  bool ok() const { return ok_; }
  /// Why run() returned nullopt.
  const SolverDecline& declined() const { return declined_; }

  std::optional<SimulationResult> run();

 private:
  /// The reference and the feedforward of [ta, tb] (false: not affine there), then each mode
  /// from the wheel state at ta in the power train's mode dm_ (set_modes).
  bool begin_interval(double ta, double tb);
  bool begin_reference(double ta, double tb);
  void set_modes();
  /// The power train's mode at the state at ta (select_mode, as the ODE path), after the events
  /// `fired` (null: a start or a corner); false if the closed form has no mode for it (declined_).
  bool choose(double ta, const bool* fired);
  /// Why the closed form has no mode for m (empty if it has one); forms the eigen frame it needs.
  SolverDecline mode_decline(const DriveMode& m, double t);
  /// Both wheels of the planar body slipping with different gear factors.
  bool two_gear_directions(const DriveMode& m) const;
  void eigen_quadratics(double h, const LoopPoint& pend);
  void mode_quadratics(double h, const LoopPoint& pend);
  void set_variant(int m, int k);
  void set_events();
  double event_value(const LoopEvent& e, const LoopPoint& p, double* d, double* dd) const;
  /// True if bounds on the interval (affine parts and the transients' bounds, a stuck wheel's
  /// quadratic exactly) keep every event function above 0: then none fires.
  bool events_excluded(double h) const;
  /// True if bounds on the piece between two nodes keep event e above 0 there (its dip then
  /// needs no search).
  bool dip_excluded(const LoopEvent& e, const LoopPoint& a, const LoopPoint& b) const;
  /// A lower bound of a slipping wheel's event function over [ta, tb] of the interval, with B_m
  /// a bound on mode m's transient there.
  double slipping_lower_bound(const LoopEvent& e, double ta, double tb,
                              const std::array<double, 2>& B) const;
  bool find_event(double h, std::vector<double>& nodes, double& t_event,
                  std::array<bool, kDriveEventCount>& fired);
  /// int_a^b of the stuck wheels' share of P_R (fn 0), P_L (1) or P (2).
  double stuck_power(int fn, double a, double b) const;
  /// The integral z_j of wheel j at tau of the interval (the scan's point p there).
  double wheel_z(int j, double tau, const TauH& p) const;
  /// V_ff = V_0 + S r + Q r' (mixed model, L = 0): its columns from the model, once per run,
  /// checked against the model at the first interval's reference; false if they differ.
  bool set_feedforward();
  std::array<double, 2> feedforward(std::array<double, 2> r, std::array<double, 2> a) const;
  void eval(double tau, LoopPoint& p) const;
  void step_from(const LoopPoint& prev, double tau, const std::array<M2, 2>& prop,
                 LoopPoint& p) const;
  void fill(LoopPoint& p) const;
  template <bool kJets>
  void fill_at(LoopPoint& p) const;
  void grid(double h, std::vector<double>& nodes) const;
  void track(const LoopPoint& p);
  void scan_pair(const LoopPoint& a, const LoopPoint& b);
  bool quiet(double h) const;
  void cut(int fn, const TauH& at);
  void scan(double h, std::vector<double>& nodes, LoopPoint& pend);
  const NodeExps* grid_exps(double h, std::vector<double>& nodes) const;
  void node_at(const NodeExps* cache, const std::vector<double>& tn, std::size_t n, double h,
               LoopPoint& p) const;
  std::array<double, 2> mode_products(const TauH& a, const TauH& b, const M2& W0,
                                      const M2& W1) const;
  double power_integral(int fn, const TauH& a, const TauH& b) const;
  double speed_integral(const TauH& a, const TauH& b) const;
  double omega_integral(int m, double tau, V2 h) const;
  double heading_at(double tau, const TauH& p) const;
  void pose_advance(double ta, double tb, double& x, double& y) const;
  void reference_advance(double h);
  bool samples(double ta, double tb, bool last, const SampleClock& clock, SimulationResult& r);
  void integrate_energies(double h, const LoopPoint& pend);
  /// The profile's peak wheel speed as peak_wheel_speed (profile.hpp) samples it (65 points per
  /// corner interval): the reference is affine on each, so its largest |w| is at the first and
  /// the last of them, evaluated here by the same expressions.
  double peak_reference() const;
  /// At the end of the run (point p at tau of the last interval): the voltages, currents and
  /// powers on the reference at t_end itself, right-continuous as the ODE path's last row takes
  /// them (a move that ends at t_end has no feedforward there).
  std::array<double, 6> end_electrical(double t_end, const LoopPoint& p) const;
  SimulationResult& failed(SimulationResult& r, double t, IntegrationStatus status) const {
    acc_.fail(status, t, "", r);
    return r;
  }

  const Scenario& s_;
  DriveModel c_;
  SpeedControl ctl_;
  const MotionProfile& profile_;
  const FollowerMotion* follower_;  // a follower's plan, or null
  bool sampled_;  // a sampled follower: the reference is its held command
  SampledReference held_;  // the ramp from the last sample
  SampleSink* sink_;
  double interval_;
  bool (*stop_)();
  RunAccumulator acc_;
  bool ok_ = false;
  SolverDecline declined_;  ///< set where run() declines
  std::array<std::array<double, 2>, 2> T_{}, U_{};
  std::array<LoopMode, 2> mode_{};
  /// each mode's variants: the gear's power flow forward (0: g = eta_f) and backdriven
  /// (1: g = 1/eta_b), and which one mode_[m] is
  std::array<std::array<LoopMode, 2>, 2> variants_{};
  std::array<LoopMode, 2> variant_alone_{};  // the planar body's one free wheel, per variant
  bool wheels_ = false;  // the frame is the wheels'
  Frame frame_ = Frame::none;
  int combo_ = -1;  // the eigen frame's gear combination: 0 (R forward, L back), 1 (the other)
  /// The eigen frame of a gear combination: w = T w^, its modes x^_k = (w^_k, z^_k) with
  /// J w^_k' = (K_t'/R)(V_ff + k_p r + k_i z - (k_p + K_e') w)^_k - B_m' w^_k + (U f/g)_k,
  /// J = alpha / lambda_k (docs/exact.md, "Two gear directions on the planar body").
  struct EigenFrame {
    bool set = false;
    bool ok = false;
    std::array<std::array<double, 2>, 2> T{}, U{};
    std::array<double, 2> J{};
    std::array<LoopMode, 2> mode{};
  };
  std::array<EigenFrame, 2> eigen_{};
  const EigenFrame& eigen_frame(int combo);
  std::array<double, 2> variant_gear_{1.0, 1.0};
  std::array<int, 2> variant_{0, 0};
  bool hybrid_ = false;  // the power train has modes (c_.is_hybrid())
  DriveMode dm_{};       // the power train's mode of the interval
  std::array<bool, 2> stuck_{false, false};  // wheel j held at rest on the interval
  std::array<StuckWheel, 2> stuck_wheel_{};
  std::array<double, 2> grav_{};      // gravity torques of the interval (no yaw), N*m
  std::array<double, 2> sigma_coef_{};  // sum_j sigma_j T_jm over the slipping wheels
  std::array<double, 2> ff0_{}, ff1_{};  // V_ff at tau = 0 of the interval and its rate
  double h_ = 0.0;  // the interval's length
  std::array<LoopEvent, kDriveEventCount> ev_{};
  std::size_t n_ev_ = 0;
  std::size_t events_ = 0;
  /// The Sylvester basis of the mode pair (m, n), solved on first use.
  const std::array<std::array<M2, 2>, 2>& basis(int m, int n) const {
    if (!has_X_[m][n]) {
      X_[m][n] = LoopMode::sylvester_basis(mode_[m].A(), mode_[n].A());
      has_X_[m][n] = true;
    }
    return X_[m][n];
  }
  mutable std::array<std::array<std::array<std::array<M2, 2>, 2>, 2>, 2> X_{};
  mutable bool has_X_[2][2] = {{false, false}, {false, false}};
  /// The Sylvester solution for a product of two outputs of modes m and n: the outputs' c are
  /// constants of the run (cw_, cu_, ci_), so one per product kind and mode pair, on first use.
  enum ProductKind { pk_ui, pk_ii, pk_iw, pk_ww, pk_count };
  struct SylvesterSlot {
    bool set = false;
    M2 X;
  };
  const M2& sylvester(ProductKind kind, int m, int n) const {
    SylvesterSlot& e = sylvester_[kind][m][n];
    if (!e.set) {
      const V2 c1 = kind == pk_ui ? cu_ : kind == pk_ww ? cw_ : ci_;
      const V2 c2 = kind == pk_ii || kind == pk_ui ? ci_ : cw_;
      e = {true, LoopMode::sylvester(c1, c2, basis(m, n))};
    }
    return e.X;
  }
  mutable std::array<std::array<std::array<SylvesterSlot, 2>, 2>, pk_count> sylvester_{};
  std::array<double, 2> weight_{}, speed_coef_{}, yaw_coef_{};
  // the c (state weights) of each mode's outputs, constants of the run: w = (1, 0) . x,
  // e = r - w, u = V_ff + k_p r - k_p w + k_i z, i = (u - K_e' w) / R
  V2 cw_{1.0, 0.0}, ce_{-1.0, 0.0}, cu_, ci_;
  double norm_cu_ = 0.0, norm_ci_ = 0.0;  // |c_u|, |c_i|
  std::array<M2, 3> power_weights_{};  // P_R, P_L, P: the weights of int u_m i_n
  // the current interval: each mode's outputs, the wheels' reference r_j = r0 + r1 tau
  std::array<Lin, 2> w_{}, u_{}, i_{}, e_{};
  std::array<double, 2> ref0_{}, ref1_{};
  bool yaw_zero_ = true;
  double rate_ = 0.0;  // the fastest rate of the interval's active modes, 1/s
  bool constant_curvature_ = false;  // v and phi' proportional on the interval (no transient)
  double w_scale_ = 0.0;  // the largest reference wheel speed so far, rad/s
  // the wheel state (speeds, integrals) at the start of the interval, poses, next row
  double wR_ = 0.0, wL_ = 0.0, zR_ = 0.0, zL_ = 0.0;
  double x_a_ = 0.0, y_a_ = 0.0, phi_a_ = 0.0, energy_a_ = 0.0;
  double xr_ = 0.0, yr_ = 0.0, phir_ = 0.0;
  std::uint64_t next_ = 0;
  // accumulated
  double net_R_ = 0.0, net_L_ = 0.0, distance_ = 0.0, brake_interval_ = 0.0;
  /// the run's sums per gear variant (its gear factor): the ledger's dissipated terms at the end
  std::array<ModeQuadratics, 2> quadratics_{};
  double drawn_[3] = {0.0, 0.0, 0.0}, returned_[3] = {0.0, 0.0, 0.0};
  std::array<TauH, lf_bus + 1> last_cut_{};  // where each cut function's piece began
  TauH end_;  // the scan's point at the interval's end
  // scratch points (not reentrant): the scan's other end and its Newton points, the rows'
  LoopPoint scan_other_, newton_c_, newton_r_, row_, row0_, find_a_, find_b_;
  std::array<double, lf_bus + 1> interval_net_{};  // the interval's integral of each cut function
  int cuts_ = 0;  // sign changes of P_R, P_L or P inside the interval
  std::array<double, 4> ff_speed_{}, ff_accel_{};  // dV_ff,j/dw_k, dV_ff,j/dw'_k, row-major
  std::array<double, 2> ff_zero_{};  // V_ff at rest
  bool ff_speed_set_ = false;  // ff_zero_, ff_speed_, ff_accel_ formed
  double u_max_ = 0.0;  // max |u_j| so far, V
  double u_interval_max_ = 0.0;  // max |u_j| on the current interval, V
  // the pack beside the drive (a [battery])
  std::optional<PackBeside> pack_;
  LoopPoint pack_point_;  // scratch: the bus power's point
  /// The bus power at tau of the interval, W (with the electronics; without regeneration its
  /// positive part), as the ODE path's PoweredSystem takes it.
  double bus_power(double tau) {
    pack_point_.tau = tau;
    for (int m = 0; m < 2; ++m) pack_point_.h[m] = mode_[m].active() ? mode_[m].h_at(tau) : V2{};
    fill_at<false>(pack_point_);  // the values only
    const double P = pack_point_.f[lf_bus].f;
    return c_.regeneration ? P : std::max(P, 0.0);
  }
  /// Advances the pack to tau of the interval starting at ta; false if it stopped the closed form.
  /// Advances the pack to tau of the interval starting at ta; false if it stopped the closed
  /// form (pack_->decline says why).
  bool pack_to(double ta, double tau) {
    return !pack_ || pack_->to(ta, tau, [this](double t) { return bus_power(t); }, u_interval_max_);
  }
  double err_max_ = 0.0, err_sq_ = 0.0, cross_max_ = 0.0, cross_sq_ = 0.0;
  std::uint64_t err_n_ = 0;
};

}  // namespace ddmr::exact_detail
