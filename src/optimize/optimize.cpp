// The minimum-energy move (min_energy.hpp): the closed form where it applies, collocation
// otherwise, and the most economical duration when it is free.
//
// (drive, move, options) => (optimal profile, energies, shortest feasible duration)
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "collocation.hpp"
#include "ddmr/optimize/min_energy.hpp"

namespace ddmr {

using optimize_detail::CollocationOptions;
using optimize_detail::CollocationResult;
using optimize_detail::hermite_rate;
using optimize_detail::solve_collocation;

double MinEnergyResult::rate(double tq) const {
  if (closed_form) return closed_form->rate(tq);
  return hermite_rate(node_v, node_a, duration_s, tq, nullptr);
}

double MinEnergyResult::accel(double tq) const {
  if (closed_form) return closed_form->accel(tq);
  double acc = 0.0;
  hermite_rate(node_v, node_a, duration_s, tq, &acc);
  return acc;
}

namespace {

/// The gear's first smoothing width, relative to the move's largest wheel-side current.
constexpr double kGearSmoothingFirst = 0.1;
/// The free duration's search: the gear smoothing it stops at, and its bracket in log T (1e-3
/// relative in T: the total is flat there, its error second order, about 1e-7 relative).
constexpr double kSearchSmoothing = 5e-2, kSearchBracket = 1e-3;

/// Ipopt's tolerance on the widths before the last.
constexpr double kGearSmoothingTolerance = 1e-6;
/// The factor from one smoothing width to the next.
/// (0.25 and 1/3 fail on the warehouse robot's move: the kink's Newton steps overshoot).
constexpr double kGearSmoothingStep = 0.5;

/// True if the closed-form profile keeps every limit (its exact extremes).
bool within_limits(const PathModel& m, const MinEnergyOptions& o, const ClosedFormMove& f,
                   const MoveEnergy& e) {
  constexpr double kSlack = 1e-12;  // rounding of the closed form's own values
  if (o.max_speed > 0.0 && closed_form_peak(f, 0.0, 1.0) > o.max_speed * (1 + kSlack)) return false;
  if (o.max_accel > 0.0 && closed_form_peak(f, 1.0, 0.0) > o.max_accel * (1 + kSlack)) return false;
  if (o.voltage_limit > 0.0 && e.peak_voltage_V > o.voltage_limit * (1 + kSlack)) return false;
  if (o.current_limit > 0.0 && e.peak_current_A > o.current_limit * (1 + kSlack)) return false;
  (void)m;
  return true;
}

/// Collocation elements for a duration: enough that the energy of the linear case converges
/// below 1e-8 relative (docs/models.md: the error falls as N^-6).
int auto_intervals(const PathModel& m, double T) {
  const ClosedFormMove f = closed_form_move(m, T);
  const double n = std::ceil(std::max(8.0 * T, 3.0 * f.lambda * T));
  return static_cast<int>(std::clamp(n, 60.0, 400.0));
}

/// One solve at a fixed duration T; fills r (profile interpolant, objective, energies).
/// `near`: a solution of the same move at another duration on the same mesh (the free duration's
/// search): the gear's continuation then starts from its nodes, rescaled in time, at the width it
/// ended at.
void solve_fixed(const DriveModel& c, const PathModel& m, double T, const MinEnergyOptions& o,
                 MinEnergyResult& r, const MinEnergyResult* near = nullptr) {
  (void)c;
  r.duration_s = T;
  r.path = m;
  r.closed_form.reset();
  r.node_v.clear();
  r.node_a.clear();
  const ClosedFormMove f = closed_form_move(m, T);
  const std::optional<PackModel> pack = pack_for(o, T);
  const PackModel* pk = pack ? &*pack : nullptr;
  bool closed = !o.force_numerical && !pack && !m.has_gear_loss() &&
                closed_form_obstacle(c, m).empty();
  MoveEnergy fe;
  if (closed) {
    fe = closed_form_energy(m, f);
    closed = within_limits(m, o, f, fe);
  }
  // the net optimum is also the drawn optimum if it never returns power (drawn >= net >= E*)
  if (closed && o.eta < 1.0) closed = fe.returned_J <= 1e-12 * fe.drawn_J;
  if (closed) {
    r.method = "closed_form";
    r.closed_form = f;
    r.intervals = 0;
    r.ok = true;
    r.energy = fe;
    r.objective_J = move_objective(r.energy, o);
    return;
  }
  CollocationOptions co;
  co.eta = o.eta;
  co.pack = pack;
  co.chemical = o.chemical;
  co.voltage_limit = o.voltage_limit;
  co.current_limit = o.current_limit;
  co.max_speed = o.max_speed;
  co.max_accel = o.max_accel;
  co.intervals = o.intervals > 0 ? o.intervals : auto_intervals(m, T);
  co.tolerance = o.tolerance;
  // start from the linear part's closed form, scaled into the speed limit
  std::vector<double> v0(co.intervals + 1), a0(co.intervals + 1);
  double scale = 1.0;
  if (o.max_speed > 0.0) scale = std::min(1.0, 0.95 * o.max_speed / std::max(f.A, 1e-300));
  for (int k = 0; k <= co.intervals; ++k) {
    const double t = T * k / co.intervals;
    v0[k] = scale * f.rate(t);
    a0[k] = scale * f.accel(t);
  }
  CollocationResult s;
  r.gear_smoothing_A = 0.0;
  r.gear_smoothing_level = 0.0;
  if (m.has_gear_loss()) {
    // the gear's kink smoothed over eps (docs/models.md, "The power train in the optimizer"):
    // continuation from 0.1 of the linear optimum's largest wheel-side current, halving down to
    // 1e-4 of it, each solve from the last; the optimum coasts with no torque through the gear
    // (y = 0) for a while, where a much sharper kink stalls Newton's method. A solve that fails
    // past the first leaves the last converged one.
    double ys = 0.0;
    for (int k = 0; k <= co.intervals; ++k)
      for (int j = 0; j < 2; ++j)
        ys = std::max(ys, std::abs(m.alpha[j] * a0[k] + m.kappa[j] * v0[k] * v0[k] + m.load[j]));
    ys = std::max(ys, 1e-12);
    double first = kGearSmoothingFirst;
    if (near != nullptr && near->ok && near->gear_smoothing_level > 0.0 &&
        near->node_v.size() == v0.size()) {
      // the same distance in time T: v scales as T_near / T, v' as its square
      const double q = near->duration_s / T;
      for (std::size_t k = 0; k < v0.size(); ++k) {
        v0[k] = q * near->node_v[k];
        a0[k] = q * q * near->node_a[k];
      }
      first = std::max(near->gear_smoothing_level, o.gear_smoothing_last);
    }
    for (double e = first; e >= o.gear_smoothing_last * 0.999; e *= kGearSmoothingStep) {
      co.gear_smoothing = e * ys;
      // a warm start converges in 6 to 20 iterations; one that does not is not waited for
      co.max_iterations = s.ok ? 200 : 3000;
      // the widths on the way need not be solved to the last digit: only the last one is kept
      const bool last = e * kGearSmoothingStep < o.gear_smoothing_last * 0.999;
      co.tolerance = last ? o.tolerance : std::max(o.tolerance, kGearSmoothingTolerance);
      CollocationResult next =
          solve_collocation(m, T, co, s.ok ? s.v : v0, s.ok ? s.a : a0, s.ok ? &s : nullptr);
      r.iterations += next.iterations;
      if (!next.ok && s.ok) break;
      s = std::move(next);
      r.gear_smoothing_A = co.gear_smoothing;
      r.gear_smoothing_level = e;
      if (!s.ok) break;
    }
  } else {
    s = solve_collocation(m, T, co, v0, a0);
    r.iterations += s.iterations;
  }
  r.method = "collocation";
  r.intervals = co.intervals;
  r.ok = s.ok;
  r.infeasible = s.infeasible;
  r.message = s.message;
  r.node_v = s.v;
  r.node_a = s.a;
  std::vector<double> nodes;
  for (int k = 1; k < co.intervals; ++k) nodes.push_back(T * k / co.intervals);
  r.energy = profile_energy(
      m, T, nodes, 8, [&](double t) { return hermite_rate(s.v, s.a, T, t, nullptr); },
      [&](double t) {
        double a = 0.0;
        hermite_rate(s.v, s.a, T, t, &a);
        return a;
      },
      pk);
  r.objective_J = move_objective(r.energy, o);
}

/// True if the objective already counts the electronics (the pack's chemical energy).
bool electronics_counted(const MinEnergyOptions& o) { return o.battery && o.chemical; }

/// Samples the solution on a uniform grid of at least 1000 intervals and at most 1 ms apart.
void sample(MinEnergyResult& r) {
  const double T = r.duration_s;
  const int n = static_cast<int>(std::max(1000.0, std::ceil(T / 1e-3)));
  r.t.resize(n + 1);
  r.v.resize(n + 1);
  r.a.resize(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = T * k / n;
    r.t[k] = t;
    r.v[k] = r.rate(t);
    r.a[k] = r.accel(t);
  }
}

}  // namespace

MinEnergyResult optimize_move(const DriveModel& c, const Move& move, const MinEnergyOptions& o) {
  MinEnergyResult r;
  const PathModel m = make_path_model(c, move);
  r.path = m;
  if (const auto [key, why] = optimizer_obstacle(c, move); !key.empty()) {
    r.message = key + ": " + why;
    return r;
  }
  if (!o.free_duration && !o.shortest) {
    // an optimum found shows the move feasible by itself; only a failure needs the bound
    solve_fixed(c, m, move.duration, o, r);
    if (r.ok) {
      if (o.sample_profile) sample(r);
      return r;
    }
    r = MinEnergyResult{};
    r.path = m;
  }
  r.shortest_duration_s = shortest_duration(m, o);
  if (!std::isfinite(r.shortest_duration_s)) {
    r.infeasible = true;
    r.message = "the limits do not let the robot start moving (a friction larger than the "
                "supply or the current limit can overcome)";
    return r;
  }
  if (!o.free_duration) {
    if (!(move.duration > r.shortest_duration_s)) {
      r.infeasible = true;
      r.duration_s = move.duration;
      r.message = fmt::format(
          "the move cannot be made in {:.6g} s within the limits; the shortest feasible duration "
          "is {:.6g} s",
          move.duration, r.shortest_duration_s);
      return r;
    }
    solve_fixed(c, m, move.duration, o, r);
    if (r.ok && o.sample_profile) sample(r);
    return r;
  }
  if (!(o.electronics_W > 0.0)) {
    r.message = "with electronics.power = 0 the energy falls as the duration grows: there is no "
                "most economical duration";
    return r;
  }
  // golden-section search of E(T) + P_e T in log T, bracketed by expanding from the given duration
  // the search runs the gear's continuation only down to kSearchSmoothing: the total's minimum
  // in T moves by far less than the search's bracket (the smoothing's error is first order in
  // eps and nearly the same at every T); the chosen duration gets the full continuation
  MinEnergyOptions search = o;
  search.gear_smoothing_last = std::max(o.gear_smoothing_last, kSearchSmoothing);
  MinEnergyResult last_search;  // the search's last solution: the next one starts from it
  auto total = [&](double T) {
    MinEnergyResult x;
    solve_fixed(c, m, T, search, x, last_search.ok ? &last_search : nullptr);
    if (x.ok) last_search = x;
    r.iterations += x.iterations;
    const double pe = electronics_counted(o) ? 0.0 : o.electronics_W * T;
    return x.ok ? x.objective_J + pe : std::numeric_limits<double>::infinity();
  };
  // without a limit any duration is feasible: the search starts three decades below the given
  const double Tmin = r.shortest_duration_s > 0.0 ? r.shortest_duration_s * (1.0 + 1e-6)
                                                  : 1e-3 * move.duration;
  double lo = std::log(Tmin), mid = std::log(std::max(move.duration, 1.5 * Tmin));
  double fmid = total(std::exp(mid));
  double hi = mid + std::log(2.0), fhi = total(std::exp(hi));
  while (fhi < fmid && hi < lo + 40.0) {
    lo = mid;
    mid = hi;
    fmid = fhi;
    hi = mid + std::log(2.0);
    fhi = total(std::exp(hi));
  }
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
  double f1 = total(std::exp(x1)), f2 = total(std::exp(x2));
  for (int it = 0; it < 200 && b - a > kSearchBracket; ++it) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - gr * (b - a);
      f1 = total(std::exp(x1));
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + gr * (b - a);
      f2 = total(std::exp(x2));
    }
  }
  const int its = r.iterations;
  const double shortest = r.shortest_duration_s;
  solve_fixed(c, m, std::exp(0.5 * (a + b)), o, r);
  r.iterations += its;
  r.shortest_duration_s = shortest;
  if (!electronics_counted(o)) r.objective_J += o.electronics_W * r.duration_s;
  if (r.ok && o.sample_profile) sample(r);
  return r;
}

}  // namespace ddmr
