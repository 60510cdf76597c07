// The modes of the power train between events: stick and slip of each wheel, the gear's direction
// of power flow, the driver's current limit (docs/models.md, "The power train", "Events").
//
// (DriveModel, mode, requested voltages, wheel speeds, currents, heading) =>
//     (currents, applied voltages, wheel torques, accelerations, event functions, next mode)
//
//   delivered   T_m = K_t' i - B_m' w - F,   F = sigma tau_c'(|w|) in slip
//   gear        T_g = eta_f T_m (T_m w > 0),  T_m / eta_b (T_m w < 0)
//   wheel       tau = T_g - sigma tau_rr + Q_g
//   stuck       w = 0, w' = 0 while a^+ <= 0 <= a^- (Karnopp): a^sigma is the acceleration the
//               wheel would have slipping from rest in direction sigma against n tau_s + tau_rr
//
// A mode is frozen between events, so the right-hand side is smooth there; the integrator locates
// the sign changes of the event functions (all > 0 inside the mode) and asks for the next mode.
// Compiled as C++17 too (drive_system.hpp).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "ddmr/model/drive_model.hpp"

namespace ddmr {

/// The discrete state of one wheel between events.
struct WheelMode {
  bool stuck = false;        ///< at rest and held (w = 0, w' = 0)
  int sigma = 1;             ///< direction of slip (+1, -1): friction opposes it
  bool motor_drives = true;  ///< the gear's power flows from the motor to the wheel
  int clip = 0;              ///< current limit: 0 free, +1 or -1 held at +-I_max
};

/// Both wheels' modes; index 0 is the right wheel, 1 the left.
struct DriveMode {
  std::array<WheelMode, 2> wheel{};
};

/// Event functions per wheel, in this order (each > 0 inside the mode).
enum WheelEvent : std::size_t {
  ev_stop,       ///< slip: sigma w (the wheel comes to rest or reverses)
  ev_gear,       ///< slip: +-sigma T_m (the power through the gear reverses)
  ev_break_fwd,  ///< stuck: -a^+ (it would break away forward)
  ev_break_back, ///< stuck: a^- (it would break away backward)
  ev_clip_a,     ///< free: I_max - i (enters the limit at +); held: leaves the limit
  ev_clip_b,     ///< free: I_max + i (enters the limit at -); held: unused
  ev_per_wheel
};
/// Number of drive event functions (both wheels).
inline constexpr std::size_t kDriveEventCount = 2 * ev_per_wheel;

/// What one wheel's motor and gear give in a mode.
struct WheelDrive {
  double i = 0.0;     ///< current, A
  double V = 0.0;     ///< voltage the driver applies (the request unless the limit holds), V
  double didt = 0.0;  ///< current rate (L > 0), A/s
  double Tm = 0.0;    ///< torque the motor delivers to the gear, N*m
  double Tg = 0.0;    ///< torque the gear gives the wheel, N*m
};

/// The current the driver lets through with the request V (L = 0): (V - K_e' w) / R, clipped.
inline double limited_current(const DriveModel& c, double V, double w, int clip) {
  return clip != 0 ? clip * c.current_limit : motor_current(c, V, w);
}

/// One wheel's motor, driver and gear in its mode, with the requested voltage V (V), the wheel
/// speed w (rad/s) and the current state i_state (A, used when L > 0).
inline WheelDrive wheel_drive(const DriveModel& c, const WheelMode& m, double V, double w_state,
                              double i_state) {
  // a stuck wheel is at rest exactly (select_mode set w = 0): its laws see 0, not the state, so
  // the mode's right-hand side does not depend on the frozen speed (else a Rosenbrock stage's
  // pivoting on -K_e'/L carries rounding into w' = 0 and the wheel creeps)
  const double w = m.stuck ? 0.0 : w_state;
  WheelDrive d;
  if (c.has_inductance()) {
    d.i = i_state;
    if (m.clip != 0) {
      // held at the limit: the driver gives V = R I_max sign + K_e' w, di/dt = 0
      d.V = c.R * d.i + c.Ke * w;
      d.didt = 0.0;
    } else {
      d.V = V;
      d.didt = motor_current_rate(c, V, d.i, w);
    }
  } else {
    d.i = limited_current(c, V, w, m.clip);
    d.V = m.clip != 0 ? c.R * d.i + c.Ke * w : V;
  }
  // T_m = K_t' i - B_m' w - sigma tau_c'(|w|)
  const double F = m.stuck ? 0.0 : m.sigma * coulomb_magnitude(c, std::abs(w));
  d.Tm = c.Kt * d.i - c.Bm * w - F;
  d.Tg = gear_output(c, d.Tm, m.motor_drives);
  return d;
}

/// The torque on a slipping wheel: T_g - sigma tau_rr + Q_g, N*m.
inline double slip_torque(const DriveModel& c, const WheelMode& m, const WheelDrive& d, double Q) {
  return d.Tg - m.sigma * c.tau_rr + Q;
}

/// (C w)_j of the planar body: k phi' w_L (right), -k phi' w_R (left); 0 per wheel.
inline void coriolis_terms(const DriveModel& c, double wR, double wL, double& cR, double& cL) {
  if (c.dynamics == DynamicsModel::per_wheel) {
    cR = cL = 0.0;
    return;
  }
  const double kphi = c.k * c.q * (wR - wL);
  cR = kphi * wL;
  cL = -kphi * wR;
}

/// Wheel accelerations (rad/s^2) with the wheel torques tau (N*m) in a mode: the body law, with a
/// stuck wheel's row replaced by w_j' = 0 (the other wheel then obeys its own row).
inline void mode_accelerations(const DriveModel& c, const DriveMode& m, double wR, double wL,
                               double tauR, double tauL, double& aR, double& aL) {
  const bool sR = m.wheel[0].stuck, sL = m.wheel[1].stuck;
  if (!sR && !sL) {
    body_accelerations(c, wR, wL, tauR, tauL, aR, aL);
    return;
  }
  double cR = 0.0, cL = 0.0;
  coriolis_terms(c, wR, wL, cR, cL);
  // a free wheel's own row: (M + J_d 1)_jj w_j' = tau_j - (C w)_j
  const double diag = c.dynamics == DynamicsModel::per_wheel ? c.side_inertia : c.M11 + c.Jd;
  aR = sR ? 0.0 : (tauR - cR) / diag;
  aL = sL ? 0.0 : (tauL - cL) / diag;
}

/// The inputs of one evaluation of the drive: requested voltages, speeds, current states, heading.
struct DriveInputs {
  std::array<double, 2> V{};  ///< requested voltages, V
  std::array<double, 2> w{};  ///< wheel speeds, rad/s
  std::array<double, 2> i{};  ///< current states (L > 0), A
  double heading = 0.0;       ///< rad
};

/// Everything the right-hand side needs from the drive in a mode.
struct DriveEval {
  std::array<WheelDrive, 2> d{};
  std::array<double, 2> tau{};  ///< wheel torques (0 on a stuck wheel), N*m
  std::array<double, 2> a{};    ///< wheel accelerations, rad/s^2
  std::array<double, 2> Q{};    ///< gravity torques, N*m
};

/// Evaluates the drive in mode m.
inline DriveEval evaluate_drive(const DriveModel& c, const DriveMode& m, const DriveInputs& in) {
  DriveEval e;
  gravity_torques(c, in.heading, e.Q[0], e.Q[1]);
  for (std::size_t j = 0; j < 2; ++j) {
    e.d[j] = wheel_drive(c, m.wheel[j], in.V[j], in.w[j], in.i[j]);
    e.tau[j] = m.wheel[j].stuck ? 0.0 : slip_torque(c, m.wheel[j], e.d[j], e.Q[j]);
  }
  const double wR = m.wheel[0].stuck ? 0.0 : in.w[0], wL = m.wheel[1].stuck ? 0.0 : in.w[1];
  mode_accelerations(c, m, wR, wL, e.tau[0], e.tau[1], e.a[0], e.a[1]);
  return e;
}

/// a^sigma of wheel j at rest: its acceleration if it slipped from rest in direction sigma
/// against the breakaway friction n tau_s and the rolling resistance, the other wheel in its mode.
inline double breakaway_acceleration(const DriveModel& c, const DriveMode& m, std::size_t j,
                                     int sigma, const DriveInputs& in, const DriveEval& e) {
  DriveMode trial = m;
  WheelMode& wm = trial.wheel[j];
  wm.stuck = false;
  wm.sigma = sigma;
  WheelDrive d = wheel_drive(c, wm, in.V[j], 0.0, in.i[j]);
  // at rest the friction is the breakaway value: T_m = K_t' i - sigma tau_s'
  d.Tm = c.Kt * d.i - sigma * c.tau_s;
  wm.motor_drives = d.Tm * sigma > 0.0;
  d.Tg = gear_output(c, d.Tm, wm.motor_drives);
  std::array<double, 2> tau = e.tau;
  tau[j] = d.Tg - sigma * c.tau_rr + e.Q[j];
  std::array<double, 2> a{};
  mode_accelerations(c, trial, j == 0 ? 0.0 : in.w[0], j == 1 ? 0.0 : in.w[1], tau[0], tau[1],
                     a[0], a[1]);
  return a[j];
}

/// The event functions of mode m at one evaluation, into g[0 .. kDriveEventCount).
inline void drive_event_values(const DriveModel& c, const DriveMode& m, const DriveInputs& in,
                               const DriveEval& e, double* g) {
  for (std::size_t j = 0; j < 2; ++j) {
    double* gj = g + j * ev_per_wheel;
    for (std::size_t k = 0; k < ev_per_wheel; ++k) gj[k] = 1.0;  // inactive
    const WheelMode& wm = m.wheel[j];
    if (wm.stuck) {
      gj[ev_break_fwd] = -breakaway_acceleration(c, m, j, +1, in, e);
      gj[ev_break_back] = breakaway_acceleration(c, m, j, -1, in, e);
    } else {
      if (c.has_stiction() || c.has_gear_loss()) gj[ev_stop] = wm.sigma * in.w[j];
      if (c.has_gear_loss()) gj[ev_gear] = (wm.motor_drives ? 1.0 : -1.0) * wm.sigma * e.d[j].Tm;
    }
    if (c.has_current_limit()) {
      const double I = c.current_limit;
      if (wm.clip == 0) {
        const double i = c.has_inductance() ? in.i[j] : motor_current(c, in.V[j], in.w[j]);
        gj[ev_clip_a] = I - i;
        gj[ev_clip_b] = I + i;
      } else if (c.has_inductance()) {
        // held while the request pushes further: sign (V - R I_max sign - K_e' w) > 0
        gj[ev_clip_a] = wm.clip * (in.V[j] - c.R * wm.clip * I - c.Ke * in.w[j]);
      } else {
        gj[ev_clip_a] = wm.clip * motor_current(c, in.V[j], in.w[j]) - I;
      }
    }
  }
}

/// The sign of x as +1 or -1 (+1 at 0).
inline int sign_of(double x) { return x < 0.0 ? -1 : 1; }

/// The gear's direction of power flow (true: the motor drives) for a wheel slipping in direction
/// sigma whose motor delivers T_m with the current i: the sign of sigma T_m, the value of the gear
/// event. Where that value is 0 it cannot tell, and the sign of its time derivative decides, as
/// for any event function: `rising` is +1 where sigma T_m is known to grow (a breakaway in
/// direction sigma: sigma K_t' i has just risen past the breakaway torque), 0 where it is not
/// known (then the motor drives). A located breakaway sits on the last point with a^sigma <= 0,
/// so there sigma T_m is its root value (0 with tau_s = tau_c and no load) plus the rounding of
/// the root, of either sign: "0" is |sigma T_m| within 1e-9 of the torques that meet in it.
inline bool gear_direction(const DriveModel& c, int sigma, double Tm, double i, int rising) {
  const double value = sigma * Tm;
  const double round = 1e-9 * (std::abs(c.Kt * i) + c.tau_s + c.tau_rr);
  if (std::abs(value) <= round) return rising >= 0;
  return value > 0.0;
}

/// Chooses the mode at a state: at the start, at an input corner and after an event (`fired`: the
/// event functions that changed sign, kDriveEventCount flags, or null). It may set the state
/// exactly: the speed of a wheel that came to rest to 0, a current that reached the limit to
/// +-I_max (L > 0); `in` is updated, and the caller copies it back.
inline DriveMode select_mode(const DriveModel& c, const DriveMode& prev, DriveInputs& in,
                             const bool* fired) {
  DriveMode m = prev;
  std::array<bool, 2> at_rest{false, false}, may_stick{false, false};
  std::array<int, 2> forced{0, 0};  // the direction a wheel broke away in (its event fired)
  for (std::size_t j = 0; j < 2; ++j) {
    WheelMode& wm = m.wheel[j];
    const WheelMode& pm = prev.wheel[j];
    const bool* f = fired != nullptr ? fired + j * ev_per_wheel : nullptr;
    auto has = [&](WheelEvent k) { return f != nullptr && f[k]; };
    // the current limit
    if (c.has_current_limit()) {
      const double I = c.current_limit;
      if (has(ev_clip_a)) {
        wm.clip = pm.clip == 0 ? 1 : 0;
      } else if (has(ev_clip_b)) {
        wm.clip = -1;
      } else if (c.has_inductance()) {
        // held while the request pushes further
        if (pm.clip != 0 && pm.clip * (in.V[j] - c.R * pm.clip * I - c.Ke * in.w[j]) <= 0.0)
          wm.clip = 0;
      } else {
        const double iu = motor_current(c, in.V[j], in.w[j]);
        wm.clip = iu > I ? 1 : iu < -I ? -1 : 0;
      }
      if (c.has_inductance() && wm.clip != 0) in.i[j] = wm.clip * I;
    } else {
      wm.clip = 0;
    }
    // stick and slip
    const bool stopped = has(ev_stop);
    const bool broke = has(ev_break_fwd) || has(ev_break_back);
    if (broke) forced[j] = has(ev_break_fwd) ? 1 : -1;
    if (c.has_stiction()) {
      if (stopped || in.w[j] == 0.0 || (pm.stuck && !broke) || broke) {
        in.w[j] = 0.0;
        at_rest[j] = true;
        may_stick[j] = !broke;
      } else {
        wm.stuck = false;
        wm.sigma = sign_of(in.w[j]);
      }
    } else {
      wm.stuck = false;
      if (stopped) {
        wm.sigma = -pm.sigma;  // it passes through 0
      } else if (in.w[j] != 0.0) {
        wm.sigma = sign_of(in.w[j]);
      } else {
        at_rest[j] = true;
      }
    }
  }
  // the gear of the wheels in motion
  for (std::size_t j = 0; j < 2; ++j) {
    if (at_rest[j]) continue;
    WheelMode& wm = m.wheel[j];
    const WheelDrive d = wheel_drive(c, wm, in.V[j], in.w[j], in.i[j]);
    if (fired != nullptr && fired[j * ev_per_wheel + ev_gear] && c.has_gear_loss()) {
      // sigma T_m changed sign: the direction of power flow reverses, unless the slip direction
      // reversed at the same event too (a stop at T_m = 0, e.g. from rest at 0 V): then T_m w
      // keeps its sign relative to the new sigma and the direction stays
      const WheelMode& pw = prev.wheel[j];
      wm.motor_drives = wm.sigma == pw.sigma ? !pw.motor_drives : pw.motor_drives;
    } else {
      wm.motor_drives = d.Tm * wm.sigma >= 0.0;
    }
  }
  if (!at_rest[0] && !at_rest[1]) return m;
  // the wheels at rest: the first consistent combination of (stuck, forward, backward)
  auto options = [&](std::size_t j, int* o) {
    int n = 0;
    if (!at_rest[j]) {
      o[n++] = 2;  // as it is
      return n;
    }
    if (forced[j] != 0) {
      // it broke away: the acceleration is 0 at the event and grows in that direction
      o[n++] = forced[j];
      return n;
    }
    if (may_stick[j]) o[n++] = 0;
    // without stiction, a gear event of a wheel at rest (sigma T_m left 0 the wrong way, all
    // torques 0 at the state, so the acceleration test cannot tell the directions apart) says it
    // leaves against the direction it had: that one first, else the same mode is chosen again
    // at the same time, and again
    const bool turned = !c.has_stiction() && fired != nullptr && fired[j * ev_per_wheel + ev_gear];
    const int first = turned ? -prev.wheel[j].sigma : 1;
    o[n++] = first;
    o[n++] = -first;
    return n;
  };
  int oR[3], oL[3];
  const int nR = options(0, oR), nL = options(1, oL);
  // the mode of a combination (2: as it is, 0: stuck, +-1: slip that way) and its consistency
  auto build = [&](const int* pick) {
    DriveMode t = m;
    for (std::size_t j = 0; j < 2; ++j) {
      if (pick[j] == 2) continue;
      WheelMode& wm = t.wheel[j];
      wm.stuck = pick[j] == 0;
      wm.sigma = pick[j] == 0 ? 1 : pick[j];
      if (!wm.stuck) {
        const WheelDrive d = wheel_drive(c, wm, in.V[j], 0.0, in.i[j]);
        // a wheel that broke away that way: sigma T_m rises from its root value (gear_direction)
        wm.motor_drives = gear_direction(c, wm.sigma, d.Tm, d.i, forced[j] == wm.sigma ? 1 : 0);
      }
    }
    return t;
  };
  auto consistent = [&](const int* pick, const DriveMode& t) {
    const DriveEval e = evaluate_drive(c, t, in);
    bool ok = true;
    for (std::size_t j = 0; j < 2 && ok; ++j) {
      if (pick[j] == 2 || forced[j] != 0) continue;
      if (pick[j] == 0) {
        ok = breakaway_acceleration(c, t, j, +1, in, e) <= 0.0 &&
             breakaway_acceleration(c, t, j, -1, in, e) >= 0.0;
      } else {
        const double sa = pick[j] * e.a[j];
        ok = c.has_stiction() ? sa > 0.0 : sa >= 0.0;
      }
    }
    return ok;
  };
  // First the combination in which each wheel at rest that may stick breaks away as Karnopp's
  // test says with every such wheel held: with static above Coulomb friction and M12 > 0 a wheel
  // slipping alone can make the other's hold consistent too, and the order below would then hold
  // the right wheel and pivot a robot whose wheels have the same input.
  {
    int held[2], guess[2];
    for (std::size_t j = 0; j < 2; ++j) held[j] = may_stick[j] ? 0 : (j == 0 ? oR[0] : oL[0]);
    const DriveMode th = build(held);
    const DriveEval eh = evaluate_drive(c, th, in);
    for (std::size_t j = 0; j < 2; ++j) {
      guess[j] = held[j];
      if (held[j] != 0) continue;
      if (breakaway_acceleration(c, th, j, +1, in, eh) > 0.0) guess[j] = 1;
      else if (breakaway_acceleration(c, th, j, -1, in, eh) < 0.0) guess[j] = -1;
    }
    const DriveMode tg = build(guess);
    if (consistent(guess, tg)) return tg;
  }
  for (int a = 0; a < nR; ++a) {
    for (int b = 0; b < nL; ++b) {
      const int pick[2] = {oR[a], oL[b]};
      const DriveMode t = build(pick);
      if (consistent(pick, t)) return t;
    }
  }
  // no consistent combination (not expected: a^+ <= a^-); hold what can stick
  for (std::size_t j = 0; j < 2; ++j) {
    if (!at_rest[j]) continue;
    m.wheel[j].stuck = c.has_stiction();
    m.wheel[j].sigma = 1;
  }
  return m;
}

}  // namespace ddmr
