// The move's flat model, its closed-form optimum, profile energies and the time-optimal bound
// (min_energy.hpp; docs/models.md, "Minimum-energy motion").
//
// (drive, move) => (path model) => (closed form | energies of a profile | shortest duration)
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ddmr/optimize/min_energy.hpp"

namespace ddmr {

namespace {

// 4-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 7.
constexpr double kGaussX[4] = {-0.86113631159405257522, -0.33998104358485626480,
                               0.33998104358485626480, 0.86113631159405257522};
constexpr double kGaussW[4] = {0.34785484513745385737, 0.65214515486254614263,
                               0.65214515486254614263, 0.34785484513745385737};

double sign_of(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace

PathModel make_path_model(const DriveModel& c, const Move& move) {
  PathModel m;
  m.S = std::abs(move.target);
  const double dir = move.target < 0.0 ? -1.0 : 1.0;
  // w_R = (v + b phi') / r, w_L = (v - b phi') / r along the path
  switch (move.path) {
    case PathKind::straight: m.g[0] = m.g[1] = 1.0 / c.r; break;
    case PathKind::rotate:
      m.g[0] = c.b / c.r;
      m.g[1] = -c.b / c.r;
      break;
    case PathKind::arc:
      m.g[0] = (1.0 + c.b / move.radius) / c.r;
      m.g[1] = (1.0 - c.b / move.radius) / c.r;
      break;
  }
  m.g[0] *= dir;
  m.g[1] *= dir;
  m.R = c.R;
  m.Ke = c.Ke;
  // K_t' i_j = [(M + J_d 1) w']_j + (C w)_j + B_m' w_j + F_j   (per wheel: (J_d + m_s r^2) w_j')
  if (c.dynamics == DynamicsModel::per_wheel) {
    for (int j = 0; j < 2; ++j) m.alpha[j] = c.side_inertia * m.g[j] / c.Kt;
  } else {
    const double diag = c.M11 + c.Jd, off = c.M12;
    m.alpha[0] = (diag * m.g[0] + off * m.g[1]) / c.Kt;
    m.alpha[1] = (off * m.g[0] + diag * m.g[1]) / c.Kt;
    // C w = k q (w_R - w_L) [w_L, -w_R]
    const double kq = c.k * c.r / (2.0 * c.b) * (m.g[0] - m.g[1]);
    m.kappa[0] = kq * m.g[1] / c.Kt;
    m.kappa[1] = -kq * m.g[0] / c.Kt;
  }
  // the power train (docs/models.md, "The power train in the optimizer"): gravity at the
  // move's heading (constant on a straight move; optimizer_obstacle refuses the others)
  double Q[2] = {0.0, 0.0};
  gravity_torques(c, move.heading, Q[0], Q[1]);
  m.eta_f = c.eta_f;
  m.eta_b = c.eta_b;
  for (int j = 0; j < 2; ++j) {
    m.sigma[j] = sign_of(m.g[j]);
    m.mu[j] = c.Bm * m.g[j] / c.Kt;
    m.coulomb[j] = m.sigma[j] * c.tau_c / c.Kt;
    m.load[j] = (m.sigma[j] * c.tau_rr - Q[j]) / c.Kt;
  }
  return m;
}

std::pair<std::string, std::string> optimizer_obstacle(const DriveModel& c, const Move& move) {
  if (c.has_inductance())
    return {"motor.inductance", "ddmr optimize takes L = 0"};
  if (c.stribeck > 0.0)
    return {"motor.stribeck_speed", "Stribeck friction has no flat form in the optimizer"};
  if (c.has_slope() && move.path != PathKind::straight)
    return {"terrain.slope",
            "a slope on a rotation or an arc: gravity would depend on the heading, an integral "
            "of the path rate, at every point"};
  return {};
}

double gear_input(const PathModel& m, int j, double y) {
  return m.sigma[j] * y >= 0.0 ? y / m.eta_f : m.eta_b * y;
}

double gear_output_for(const PathModel& m, int j, double z) {
  return m.sigma[j] * z >= 0.0 ? m.eta_f * z : z / m.eta_b;
}

double PackModel::current(double bus_W, double R) const {
  const double disc = E * E - 4.0 * R * bus_W;
  if (!(disc >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return 2.0 * bus_W / (E + std::sqrt(disc));
}

double PackModel::bus_power(double motor_W) const {
  // without regeneration the braking power feeds the electronics first; the rest goes to the
  // brake resistor (the full model's bus, docs/models.md "Driver")
  const double bus = motor_W + electronics_W;
  return regeneration ? bus : std::max(bus, 0.0);
}

double PackModel::chemical_power(double motor_W) const {
  const double I = current(bus_power(motor_W), R_energy);
  return E * (I >= 0.0 ? I : eta_c * I);
}

double PackModel::terminal_voltage(double motor_W) const {
  return E - R_voltage * current(bus_power(motor_W), R_voltage);
}

PackModel make_pack_model(const BatteryModel& b, double T, double electronics_W, bool regeneration) {
  PackModel p;
  p.E = ocv(b, b.initial_soc);
  p.R_energy = p.R_voltage = b.R0;
  for (std::size_t k = 0; k < b.pairs; ++k) {
    // an RC pair's loss at a constant current over T: R_k (1 - (1 - e^-x) / x), x = T / tau_k
    const double x = T / b.tau[k];
    const double phi = x < 1e-6 ? 0.5 * x : 1.0 - (-std::expm1(-x)) / x;
    p.R_energy += b.R[k] * phi;
    p.R_voltage += b.R[k];
  }
  p.electronics_W = electronics_W;
  p.cutoff_V = b.cutoff_V;
  p.eta_c = b.eta_c;
  p.regeneration = regeneration;
  return p;
}

std::optional<PackModel> pack_for(const MinEnergyOptions& o, double T) {
  if (!o.battery) return std::nullopt;
  return make_pack_model(*o.battery, T, o.electronics_W, o.regeneration);
}

double move_objective(const MoveEnergy& e, const MinEnergyOptions& o) {
  if (o.battery && o.chemical) return e.chemical_J;
  return objective_value(e, o.eta);
}

PathInstant path_instant(const PathModel& m, double v, double a) {
  PathInstant p;
  const bool moving = v != 0.0 || a != 0.0;
  for (int j = 0; j < 2; ++j) {
    // y_j = alpha_j a + kappa_j v^2 + l_j, i_j = G_j(y_j) + mu_j v + c_j (friction and load only
    // while moving);  V_j = R i_j + K_e' g_j v
    const double y = m.alpha[j] * a + m.kappa[j] * v * v + (moving ? m.load[j] : 0.0);
    p.i[j] = gear_input(m, j, y) + m.mu[j] * v + (moving ? m.coulomb[j] : 0.0);
    p.V[j] = m.R * p.i[j] + m.Ke * m.g[j] * v;
    p.P += p.V[j] * p.i[j];
  }
  return p;
}

double objective_value(const MoveEnergy& e, double eta) { return e.drawn_J - eta * e.returned_J; }

double ClosedFormMove::rate(double t) const {
  if (t <= 0.0 || t >= T) return 0.0;
  if (lambda == 0.0) return 6.0 * S * t * (T - t) / (T * T * T);
  // A (cosh(h) - cosh(lambda s)) / cosh(h), written as a product of sinh (no cancellation)
  const double h = 0.5 * lambda * T, x = lambda * (t - 0.5 * T);
  return A * 2.0 * std::sinh(0.5 * (h + x)) * std::sinh(0.5 * (h - x)) / std::cosh(h);
}

double ClosedFormMove::accel(double t) const {
  if (t < 0.0 || t > T) return 0.0;
  if (lambda == 0.0) return 6.0 * S * (T - 2.0 * t) / (T * T * T);
  const double h = 0.5 * lambda * T;
  return -A * lambda * std::sinh(lambda * (t - 0.5 * T)) / std::cosh(h);
}

ClosedFormMove closed_form_move(const PathModel& m, double T) {
  ClosedFormMove f;
  f.T = T;
  f.S = m.S;
  // E = int (A2 v'^2 + C2 v^2) dt + terms in v v' that vanish from rest to rest
  for (int j = 0; j < 2; ++j) {
    f.A2 += m.R * m.alpha[j] * m.alpha[j];
    f.C2 += m.R * m.mu[j] * m.mu[j] + m.Ke * m.g[j] * m.mu[j];
  }
  if (!(f.C2 > 0.0)) {
    // lambda = 0: v = 6 S t (T - t) / T^3, E = 12 A2 S^2 / T^3
    f.energy_J = 12.0 * f.A2 * f.S * f.S / (T * T * T);
    f.A = 1.5 * f.S / T;
    return f;
  }
  f.lambda = std::sqrt(f.C2 / f.A2);
  const double h = 0.5 * f.lambda * T;
  // D = T - (2/lambda) tanh(h) = (T/h) (h - tanh h); a series for small h (no cancellation)
  double h_minus_tanh;
  if (h < 1e-2) {
    const double h2 = h * h;
    h_minus_tanh = h * h2 * (1.0 / 3.0 - h2 * (2.0 / 15.0 - h2 * 17.0 / 315.0));
  } else {
    h_minus_tanh = h - std::tanh(h);
  }
  const double D = T / h * h_minus_tanh;
  f.A = f.S / D;
  f.energy_J = f.C2 * f.A * f.S;  // E* = A2 lambda^2 A S = C2 A S
  return f;
}

double closed_form_peak(const ClosedFormMove& f, double c1, double c2) {
  auto q = [&](double t) { return std::abs(c1 * f.accel(t) + c2 * f.rate(t)); };
  double peak = std::max(q(0.0), q(f.T));
  double ts = -1.0;
  if (f.lambda == 0.0) {
    // v = 6 S t (T - t) / T^3: Q' = 0 at t = T/2 - c1/c2
    if (c2 != 0.0) ts = 0.5 * f.T - c1 / c2;
  } else if (c2 != 0.0) {
    // tanh(lambda s) = -c1 lambda / c2, s = t - T/2
    const double x = -c1 * f.lambda / c2;
    if (std::abs(x) < 1.0) ts = 0.5 * f.T + std::atanh(x) / f.lambda;
  }
  if (ts > 0.0 && ts < f.T) peak = std::max(peak, q(ts));
  return peak;
}

MoveEnergy closed_form_energy(const PathModel& m, const ClosedFormMove& f) {
  MoveEnergy e;
  e.net_J = f.energy_J;
  // peaks: i_j = alpha_j v' + mu_j v,  V_j = R alpha_j v' + (R mu_j + K_e' g_j) v
  for (int j = 0; j < 2; ++j) {
    e.peak_current_A = std::max(e.peak_current_A, closed_form_peak(f, m.alpha[j], m.mu[j]));
    e.peak_voltage_V = std::max(e.peak_voltage_V, closed_form_peak(f, m.R * m.alpha[j],
                                                                   m.R * m.mu[j] + m.Ke * m.g[j]));
  }
  // drawn: P's sign changes on a scan of 32 intervals, each refined by Illinois to 1e-14 T
  auto P = [&](double t) { return path_instant(m, f.rate(t), f.accel(t)).P; };
  constexpr int kScan = 32;
  std::vector<double> cuts = {0.0};
  double t0 = 0.0, p0 = P(1e-300);
  for (int k = 1; k <= kScan; ++k) {
    const double t1 = f.T * k / kScan, p1 = P(k == kScan ? f.T * (1 - 1e-16) : t1);
    if ((p0 > 0.0) != (p1 > 0.0)) {
      double a = t0, b = t1, fa = p0, fb = p1, x = a;
      int side = 0;
      for (int it = 0; it < 100 && b - a > 1e-14 * f.T; ++it) {
        x = (a * fb - b * fa) / (fb - fa);
        const double fx = P(x);
        if ((fx > 0.0) == (fb > 0.0)) {
          b = x;
          fb = fx;
          if (side == -1) fa *= 0.5;
          side = -1;
        } else {
          a = x;
          fa = fx;
          if (side == 1) fb *= 0.5;
          side = 1;
        }
        if (fx == 0.0) break;
      }
      cuts.push_back(x);
    }
    t0 = t1;
    p0 = p1;
  }
  cuts.push_back(f.T);
  // 4-point Gauss on 16 pieces of each smooth segment: P is analytic there (error < 1e-12)
  for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
    const double h = (cuts[s + 1] - cuts[s]) / 16.0;
    double seg = 0.0;
    for (int k = 0; k < 16; ++k)
      for (int g = 0; g < 4; ++g)
        seg += 0.5 * h * kGaussW[g] * P(cuts[s] + k * h + 0.5 * h * (1.0 + kGaussX[g]));
    if (seg > 0.0) e.drawn_J += seg;
  }
  e.returned_J = e.drawn_J - e.net_J;
  return e;
}

std::string closed_form_obstacle(const DriveModel& c, const PathModel& m) {
  if (c.has_inductance()) return "motor.inductance > 0";
  (void)m;
  if (c.tau_c > 0.0 || c.tau_s > 0.0) return "Coulomb friction";
  if (c.tau_rr > 0.0) return "rolling resistance";
  if (c.has_gear_loss()) return "gear losses";
  if (c.has_slope()) return "a slope";
  if (m.kappa[0] != 0.0 || m.kappa[1] != 0.0) return "a centre-of-mass offset on a turning path";
  return {};
}

MoveEnergy profile_energy(const PathModel& m, double T, const std::vector<double>& breaks,
                          int pieces, const std::function<double(double)>& rate,
                          const std::function<double(double)>& accel, const PackModel* pack) {
  std::vector<double> b = {0.0};
  for (double x : breaks)
    if (x > 0.0 && x < T) b.push_back(x);
  b.push_back(T);
  std::sort(b.begin(), b.end());
  MoveEnergy e;
  e.min_headroom_V = std::numeric_limits<double>::infinity();
  auto track = [&](double v, double a) {
    const PathInstant p = path_instant(m, v, a);
    for (int j = 0; j < 2; ++j) {
      e.peak_current_A = std::max(e.peak_current_A, std::abs(p.i[j]));
      e.peak_voltage_V = std::max(e.peak_voltage_V, std::abs(p.V[j]));
    }
    if (pack) {
      const double Vt = pack->terminal_voltage(p.P);  // NaN beyond the pack's power: -inf headroom
      const double room =
          std::min(Vt - std::max(std::abs(p.V[0]), std::abs(p.V[1])), Vt - pack->cutoff_V);
      e.min_headroom_V = std::isnan(room) ? -std::numeric_limits<double>::infinity()
                                          : std::min(e.min_headroom_V, room);
    }
    return p.P;
  };
  for (std::size_t s = 0; s + 1 < b.size(); ++s) {
    const double h = (b[s + 1] - b[s]) / pieces;
    if (!(h > 0.0)) continue;
    for (int k = 0; k < pieces; ++k) {
      const double t0 = b[s] + k * h;
      // the ends of each piece count in the peaks (inside the piece: its one-sided values)
      track(rate(t0), accel(t0 + 1e-12 * h));
      for (int q = 0; q < 4; ++q) {
        const double t = t0 + 0.5 * h * (1.0 + kGaussX[q]);
        const double P = track(rate(t), accel(t));
        const double w = 0.5 * h * kGaussW[q];
        e.net_J += w * P;
        e.drawn_J += w * std::max(P, 0.0);
        if (pack) e.chemical_J += w * pack->chemical_power(P);
      }
      track(rate(t0 + h), accel(t0 + h - 1e-12 * h));
    }
  }
  e.returned_J = e.drawn_J - e.net_J;
  if (!pack) e.min_headroom_V = 0.0;
  return e;
}

MoveEnergy trapezoid_energy(const PathModel& m, double T, double f, const PackModel* pack) {
  // rise over fT at constant acceleration, cruise at S / (T - fT), fall over fT
  const double ta = f * T, vp = m.S / (T - ta), acc = vp / ta;
  auto rate = [=](double t) {
    if (t <= 0.0 || t >= T) return 0.0;
    if (t < ta) return acc * t;
    if (t > T - ta) return acc * (T - t);
    return vp;
  };
  auto accel = [=](double t) {
    if (t < 0.0 || t > T) return 0.0;
    if (t < ta) return acc;
    if (t > T - ta) return -acc;
    return 0.0;
  };
  return profile_energy(m, T, {ta, T - ta}, 400, rate, accel, pack);
}

namespace {

/// The acceleration bounds the limits allow at path rate v: [lo, hi], lo > hi when none. Each
/// wheel's current interval (current and voltage limits) is inverted through the gear and the
/// flat law; with a pack, the terminal-voltage bound (not monotone in closed form) is then
/// located by bisection inside those bounds.
/// `sides`: 1 the upper bound only, -1 the lower only, 0 both (the pack's bisection is paid per side).
void accel_bounds(const PathModel& m, const MinEnergyOptions& o, double v, double& lo,
                  double& hi, const PackModel* pack = nullptr, int sides = 0) {
  const double inf = std::numeric_limits<double>::infinity();
  lo = -inf;
  hi = inf;
  if (o.max_accel > 0.0) {
    lo = -o.max_accel;
    hi = o.max_accel;
  }
  const double vlim = pack ? pack->E : o.voltage_limit;
  for (int j = 0; j < 2; ++j) {
    // i_j = G(alpha a + kappa v^2 + l) + mu v + c, within [ilo, ihi]
    double ilo = -inf, ihi = inf;
    if (o.current_limit > 0.0) {
      ilo = -o.current_limit;
      ihi = o.current_limit;
    }
    if (vlim > 0.0) {
      ilo = std::max(ilo, (-vlim - m.Ke * m.g[j] * v) / m.R);
      ihi = std::min(ihi, (vlim - m.Ke * m.g[j] * v) / m.R);
    }
    if (ilo > ihi) {
      lo = 1.0;
      hi = -1.0;
      return;
    }
    const double rest = m.mu[j] * v + m.coulomb[j];
    const double ylo = std::isinf(ilo) ? ilo : gear_output_for(m, j, ilo - rest);
    const double yhi = std::isinf(ihi) ? ihi : gear_output_for(m, j, ihi - rest);
    const double yrest = m.kappa[j] * v * v + m.load[j];
    if (m.alpha[j] == 0.0) {
      if (yrest < ylo || yrest > yhi) {
        lo = 1.0;
        hi = -1.0;
        return;
      }
      continue;
    }
    double a1 = (ylo - yrest) / m.alpha[j], a2 = (yhi - yrest) / m.alpha[j];
    if (a1 > a2) std::swap(a1, a2);
    lo = std::max(lo, a1);
    hi = std::min(hi, a2);
  }
  if (!pack || lo > hi) return;
  // the headroom V_t - max |V_j| at acceleration a: continuous, >= 0 where a fits
  auto headroom = [&](double a) {
    const PathInstant p = path_instant(m, v, a);
    const double Vt = pack->terminal_voltage(p.P);
    return std::isnan(Vt) ? -pack->E
                          : std::min(Vt - std::max(std::abs(p.V[0]), std::abs(p.V[1])),
                                     Vt - pack->cutoff_V);
  };
  // from the rate's own balance point (a = 0 if it fits) out to each bound
  const double h0 = headroom(0.0);
  if (h0 < 0.0) {
    lo = 1.0;
    hi = -1.0;
    return;
  }
  auto shrink = [&](double bound) {
    double hb = headroom(bound);
    if (hb >= 0.0) return bound;
    // Illinois (regula falsi) on [0, bound] to 1e-10 of the bound, keeping the fitting end
    double in = 0.0, out = bound, hin = h0;
    int side = 0;
    for (int it = 0; it < 100 && std::abs(out - in) > 1e-10 * std::abs(bound); ++it) {
      const double x = (in * hb - out * hin) / (hb - hin);
      const double hx = headroom(x);
      if (hx >= 0.0) {
        in = x;
        hin = hx;
        if (side == 1) hb *= 0.5;
        side = 1;
      } else {
        out = x;
        hb = hx;
        if (side == -1) hin *= 0.5;
        side = -1;
      }
    }
    return in;
  };
  if (sides >= 0 && !std::isinf(hi)) hi = shrink(hi);
  if (sides <= 0 && !std::isinf(lo)) lo = shrink(lo);
}

/// One branch of the time-optimal motion: from rest at full acceleration (forward) or, in
/// reversed time, from rest at the end at full deceleration (backward); (t, s, v) samples.
struct Branch {
  std::vector<double> t, s, v;
};

Branch time_optimal_branch(const PathModel& m, const MinEnergyOptions& o, bool forward,
                           double dt, const PackModel* pack) {
  Branch b;
  auto rate = [&](double v) {
    double lo, hi;
    accel_bounds(m, o, v, lo, hi, pack, forward ? 1 : -1);
    if (lo > hi) return 0.0;
    const double a = forward ? hi : -lo;
    return std::max(a, 0.0);
  };
  double t = 0.0, s = 0.0, v = 0.0;
  b.t.push_back(t);
  b.s.push_back(s);
  b.v.push_back(v);
  const double vmax = o.max_speed > 0.0 ? o.max_speed : std::numeric_limits<double>::infinity();
  constexpr int kMaxSteps = 4000000;
  for (int k = 0; k < kMaxSteps && s < m.S; ++k) {
    // RK4 on (s, v)' = (v, a(v)), the rate held at the speed cap
    auto f = [&](double vv) { return vv >= vmax ? 0.0 : rate(vv); };
    const double k1 = f(v), k2 = f(v + 0.5 * dt * k1), k3 = f(v + 0.5 * dt * k2),
                 k4 = f(v + dt * k3);
    const double vn = std::min(vmax, v + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4));
    s += 0.5 * dt * (v + vn);
    v = vn;
    t += dt;
    b.t.push_back(t);
    b.s.push_back(s);
    b.v.push_back(v);
    if (k > 1000 && v < 1e-12 * m.S) break;  // the limits hold it at rest
  }
  return b;
}

/// (t, v) of a branch at distance s by linear interpolation; s past its end: v = -1.
void at_distance(const Branch& b, double s, double& t, double& v) {
  if (s >= b.s.back()) {
    t = b.t.back();
    v = -1.0;
    return;
  }
  const auto it = std::upper_bound(b.s.begin(), b.s.end(), s);
  const std::size_t k = static_cast<std::size_t>(it - b.s.begin());
  const double w = (s - b.s[k - 1]) / (b.s[k] - b.s[k - 1]);
  t = b.t[k - 1] + w * (b.t[k] - b.t[k - 1]);
  v = b.v[k - 1] + w * (b.v[k] - b.v[k - 1]);
}

}  // namespace

double shortest_duration(const PathModel& m, const MinEnergyOptions& o) {
  const double inf = std::numeric_limits<double>::infinity();
  // the terminal-voltage bound uses R_V only, which does not depend on the duration
  const std::optional<PackModel> pack = pack_for(o, 1.0);
  const PackModel* pk = pack ? &*pack : nullptr;
  double lo, hi;
  accel_bounds(m, o, 0.0, lo, hi, pk);
  if (!(hi > 0.0) || !(lo < 0.0)) return inf;
  if (std::isinf(hi) && std::isinf(lo)) return 0.0;  // no limit: any duration will do
  // a time step that resolves the fastest acceleration over the shortest plausible duration
  const double dt = std::max(1e-6, std::sqrt(m.S / std::min(hi, 1e6)) / 20000.0);
  const Branch f = time_optimal_branch(m, o, true, dt, pk);
  const Branch b = time_optimal_branch(m, o, false, dt, pk);
  if (f.s.back() < m.S || b.s.back() < m.S) return inf;
  // meet where the forward rate equals the backward one: v_f(s) - v_b(S - s) increases with s
  double a = 0.0, z = m.S;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (a + z);
    double tf, vf, tb, vb;
    at_distance(f, mid, tf, vf);
    at_distance(b, m.S - mid, tb, vb);
    (vf < vb ? a : z) = mid;
  }
  double tf, vf, tb, vb;
  at_distance(f, a, tf, vf);
  at_distance(b, m.S - a, tb, vb);
  return tf + tb;
}

}  // namespace ddmr
