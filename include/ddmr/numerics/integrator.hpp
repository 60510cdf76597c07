// Adaptive integration of an ODE system over intervals between breakpoints, with dense output at
// fixed sample times. Generic: it knows nothing of robots.
//
// The System concept (Boost.Odeint style):
//   void operator()(const State& x, State& dxdt, double t) const;      // x' = f(x, t)
//   void jacobian(const State& x, Matrix& J, double t, State& dfdt) const;  // rosenbrock4 only
//   void set_segment(double t_begin, double t_end);   // the interval about to be integrated
// The Observer concept:
//   void sample(double t, const State& x);   // at each output time, in increasing order
//   void step(double t, const State& x);     // after each accepted step and at each interval start
//   IntegrationStatus stop_status() const;   // optional: not ok stops the run with that status,
//                                            // checked after each step(); e.g. an interrupt
// Optional System members, for a hybrid system (modes between events; detected at compile time):
//   std::size_t event_count() const;                       // <= kMaxEvents; 0: no events
//   void event_values(const State& x, double t, double* g) const;  // each > 0 inside the mode
//   bool finished() const;                                  // optional: true ends the run (ok)
//   void begin_mode(State& x, double t, const bool* fired); // choose the mode (fired: the events
//                                                           // that changed sign, or null at a
//                                                           // start or corner); may set x
// After each accepted step the event functions are evaluated; when one went from >= 0 to < 0 its
// root is located on the step's dense output (Illinois, to 1e-13 (1 + |t|) s), the step is
// discarded, the integration steps onto the root as onto a breakpoint, and begin_mode switches.
//
// Breakpoints are stepped onto, never across: every step is clamped to end on the next one, and
// set_segment lets the system freeze the inputs that hold on the interval (and hold, where it has
// one, take a sampled controller's sample from the state there). Output times that fall
// on a breakpoint are sampled at the start of the next interval (right-continuous inputs), the last
// one at the end of the run.
//
// Steppers: Boost.Odeint's runge_kutta_dopri5 (explicit, FSAL, 5th order with 4th-order dense
// output) and rosenbrock4 (linearly implicit, 4th order, 3rd-order dense output, for stiff
// systems), each under Odeint's own step-size controller.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <boost/numeric/odeint.hpp>

#include "ddmr/numerics/integrator_types.hpp"

namespace ddmr {

/// Boost.Odeint's Rosenbrock 4 coefficients (Hairer & Wanner's RODAS-type set, gamma = 0.25) with
/// the sign of d4 corrected: Boost 1.74 has d4 = +0.0362, the method's published value is -0.0362.
/// With the wrong sign the time-derivative term is inconsistent and the method falls to first order
/// on non-autonomous systems (a ramp input); tests/test_integrator.cpp measures both.
struct RosenbrockCoefficients : boost::numeric::odeint::default_rosenbrock_coefficients<double> {
  const double d4 = -0.3620000000000023e-01;  // shadows the base's d4 in rosenbrock4's stage code
};

namespace detail {

template <class State>
bool all_finite(const State& x) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  return true;
}

/// Whether an observer has stop_status() (C++17 detection: one caller is compiled as C++17).
template <class O, class = void>
struct HasStopStatus : std::false_type {};
template <class O>
struct HasStopStatus<O, std::void_t<decltype(std::declval<const O&>().stop_status())>>
    : std::true_type {};

/// The observer's request to stop, or ok for an observer without stop_status().
template <class Observer>
IntegrationStatus stop_status_of(const Observer& obs) {
  if constexpr (HasStopStatus<Observer>::value) {
    return obs.stop_status();
  } else {
    return IntegrationStatus::ok;
  }
}

/// Whether a System has events (the optional hybrid members above).
template <class S, class = void>
struct HasEvents : std::false_type {};
template <class S>
struct HasEvents<S, std::void_t<decltype(std::declval<const S&>().event_count())>>
    : std::true_type {};

/// Whether a System can end the run early (bool finished() const: e.g. a battery's cutoff).
template <class S, class = void>
struct HasFinished : std::false_type {};
template <class S>
struct HasFinished<S, std::void_t<decltype(std::declval<const S&>().finished())>>
    : std::true_type {};

/// At most this many event functions.
inline constexpr std::size_t kMaxEvents = 32;

/// The root of g on [a, b] with g(a) >= 0 > g(b), by the Illinois variant of regula falsi, as the
/// last point found with g >= 0 (so that the state there is still inside the mode).
/// Systems with a sampled controller: hold(x, t) at each segment's start (sim/control.hpp).
/// (A trait, not a requires-expression: one integrator target is built as C++17.)
template <class S, class State, class = void>
struct HasHold : std::false_type {};
template <class S, class State>
struct HasHold<S, State,
               std::void_t<decltype(std::declval<S&>().hold(std::declval<const State&>(), 0.0))>>
    : std::true_type {};

template <class G>
double locate_root(G&& g, double a, double ga, double b, double gb, double tol) {
  int side = 0;
  for (int it = 0; it < 200 && b - a > tol; ++it) {
    double m = (a * gb - b * ga) / (gb - ga);
    if (!(m > a && m < b)) m = 0.5 * (a + b);
    const double gm = g(m);
    if (gm >= 0.0) {
      a = m;
      ga = gm;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = m;
      gb = gm;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  return a;
}

/// The uBLAS types of rosenbrock4, as members of a template so that they are dependent names:
/// clang checks non-dependent code in a template where it is defined, and Boost 1.74's uBLAS
/// does not compile as C++20 (drive_integrators.hpp), so integrate_rosenbrock4 must stay
/// unexpanded in the C++20 translation units that include this header for dopri5.
template <std::size_t N>
struct RosenbrockTypes {
  using Vec = boost::numeric::ublas::vector<double>;
  using Mat = boost::numeric::ublas::matrix<double>;
  using Controller = boost::numeric::odeint::rosenbrock4_controller<
      boost::numeric::odeint::rosenbrock4<double, RosenbrockCoefficients>>;
};

/// Shared loop over intervals: `advance(t, dt, t_end)` tries one step and returns the Odeint
/// result; `dense(t, x)` evaluates the last accepted step's interpolant.
template <class State, class System, class Observer, class Begin, class Advance, class Dense>
IntegrationOutcome run_segments(System& sys, State& x, const std::vector<double>& bounds,
                                double output_interval, const IntegratorSettings& set,
                                Observer& obs, IntegratorStats& stats, Begin&& begin,
                                Advance&& advance, Dense&& dense) {
  IntegrationOutcome out;
  const double t_final = bounds.back();
  const SampleClock clock(t_final, output_interval);
  std::uint64_t next = 0;  // index of the next output sample
  double dt = set.initial_step;
  State x_sample = x;
  for (std::size_t s = 0; s + 1 < bounds.size(); ++s) {
    const double ta = bounds[s], tb = bounds[s + 1];
    const bool last_segment = s + 2 == bounds.size();
    sys.set_segment(ta, tb);
    // a sampled controller's sample (sim/control.hpp)
    if constexpr (HasHold<System, State>::value) sys.hold(x, ta);
    ++stats.segments;
    constexpr bool kEvents = HasEvents<System>::value;
    [[maybe_unused]] std::size_t n_events = 0;
    [[maybe_unused]] std::array<double, kMaxEvents> g_old{}, g_new{};
    [[maybe_unused]] std::array<bool, kMaxEvents> fired{};
    if constexpr (kEvents) {
      n_events = std::min(sys.event_count(), kMaxEvents);
      sys.begin_mode(x, ta, nullptr);  // an input corner may change the mode
      if (n_events > 0) sys.event_values(x, ta, g_old.data());
    }
    begin(x, ta);
    obs.step(ta, x);
    // samples on the interval's start belong here (right-continuous inputs)
    while (next < clock.count() && clock.time(next) <= ta) obs.sample(clock.time(next++), x);
    if (const IntegrationStatus st = stop_status_of(obs); st != IntegrationStatus::ok) {
      out.status = st;
      out.time = ta;
      out.stats = stats;
      return out;
    }
    double t = ta;
    double t_stop = tb;          // the breakpoint, or a located event before it
    bool event_pending = false;  // t_stop is an event
    int events_here = 0;         // events in a row at one time (a chattering mode choice)
    [[maybe_unused]] State x_start = x;
    while (t < tb) {
      if constexpr (kEvents) {
        if (event_pending && t >= t_stop) {
          // on the event: the next mode, then go on towards the breakpoint
          sys.begin_mode(x, t, fired.data());
          event_pending = false;
          t_stop = tb;
          ++stats.events;
          if (++events_here > 64) {
            out.status = IntegrationStatus::step_underflow;
            out.time = t;
            out.stats = stats;
            return out;
          }
          sys.event_values(x, t, g_old.data());
          begin(x, t);
          obs.step(t, x);
          if constexpr (HasFinished<System>::value) {
            if (sys.finished()) {  // the system ends the run here (a sample marks the end)
              obs.sample(t, x);
              out.time = t;
              out.stats = stats;
              return out;
            }
          }
          if (const IntegrationStatus st = stop_status_of(obs); st != IntegrationStatus::ok) {
            out.status = st;
            out.time = t;
            out.stats = stats;
            return out;
          }
          continue;
        }
        x_start = x;
      }
      if (stats.steps + stats.rejected_steps >= set.max_steps) {
        out.status = IntegrationStatus::step_budget_exceeded;
        out.time = t;
        out.stats = stats;
        return out;
      }
      // clamp onto the breakpoint (or event); absorb a sliver shorter than 1e-3 of a step
      bool to_end = false;
      if (t + dt * 1.001 >= t_stop) {
        dt = t_stop - t;
        to_end = true;
      }
      const double t_old = t;
      const auto res = advance(x, t, dt);
      if (res != boost::numeric::odeint::success) {
        ++stats.rejected_steps;
        if (dt < set.min_step_relative * std::max(1.0, std::abs(t))) {
          out.status = IntegrationStatus::step_underflow;
          out.time = t;
          out.stats = stats;
          return out;
        }
        continue;
      }
      ++stats.steps;
      if (to_end) t = t_stop;
      if (!all_finite(x)) {
        out.status = IntegrationStatus::non_finite_state;
        out.time = t_old;
        out.stats = stats;
        return out;
      }
      if constexpr (kEvents) {
        if (n_events > 0) {
          // at the interval's end the inputs' left limit: they are right-continuous, and the
          // next interval's value (a controller's reference after a corner) is not this mode's
          sys.event_values(x, t == tb ? std::nextafter(tb, t_old) : t, g_new.data());
          // the earliest sign change inside the step, on the dense output
          const double tol = 1e-13 * (1.0 + std::abs(t));
          double t_event = t;
          bool found = false;
          for (std::size_t k = 0; k < n_events; ++k) {
            if (!(g_old[k] >= 0.0 && g_new[k] < 0.0)) continue;
            const double tk = locate_root(
                [&](double ts) {
                  std::array<double, kMaxEvents> g{};
                  dense(ts, t_old, t, x_sample);
                  sys.event_values(x_sample, ts, g.data());
                  return g[k];
                },
                t_old, g_old[k], t, g_new[k], tol);
            if (!found || tk < t_event) t_event = tk;
            found = true;
          }
          // landing on a located event: a root within the tolerance of it is that event
          if (found && !(event_pending && t == t_stop && t_event >= t_stop - 2.0 * tol)) {
            fired.fill(false);
            for (std::size_t k = 0; k < n_events; ++k) {
              if (!(g_old[k] >= 0.0 && g_new[k] < 0.0)) continue;
              // every event whose root is within the tolerance of the earliest fires with it
              const double tk = locate_root(
                  [&](double ts) {
                    std::array<double, kMaxEvents> g{};
                    dense(ts, t_old, t, x_sample);
                    sys.event_values(x_sample, ts, g.data());
                    return g[k];
                  },
                  t_old, g_old[k], t, g_new[k], tol);
              fired[k] = tk <= t_event + 2.0 * tol;
            }
            const double dt_done = t - t_old;
            x = x_start;
            t = t_old;
            begin(x, t);
            --stats.steps;
            ++stats.rejected_steps;
            t_stop = t_event;
            event_pending = true;
            // step onto the event; an event where the step began needs no step, and the step
            // after it keeps the discarded step's size (0 would never advance)
            dt = t_event > t_old ? t_event - t_old : dt_done;
            continue;
          }
          g_old = g_new;
          if (t != t_stop || !event_pending) events_here = 0;
        }
      }
      // samples inside (t_old, t), or (t_old, t] at the end of the run
      while (next < clock.count()) {
        const double ts = clock.time(next);
        if (!(ts < t || (last_segment && t == tb && ts <= t))) break;
        if (ts == t) {
          obs.sample(ts, x);
        } else {
          dense(ts, t_old, t, x_sample);
          obs.sample(ts, x_sample);
        }
        ++next;
      }
      obs.step(t, x);
      if (const IntegrationStatus st = stop_status_of(obs); st != IntegrationStatus::ok) {
        out.status = st;
        out.time = t;
        out.stats = stats;
        return out;
      }
    }
  }
  out.time = t_final;
  out.stats = stats;
  return out;
}

}  // namespace detail

/// Integrates with Dormand-Prince 5(4) (Boost.Odeint runge_kutta_dopri5, FSAL) over the
/// intervals [bounds[k], bounds[k+1]]; x holds the state at bounds.front() and, on return, at the
/// end (or at the failure).
template <std::size_t N, class System, class Observer>
IntegrationOutcome integrate_dopri5(System& sys, std::array<double, N>& x,
                                    const std::vector<double>& bounds, double output_interval,
                                    const IntegratorSettings& set, Observer& obs) {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, N>;
  using Stepper = odeint::runge_kutta_dopri5<State>;
  IntegratorStats stats;
  auto f = [&sys, &stats](const State& xs, State& dx, double t) {
    ++stats.rhs_evaluations;
    sys(xs, dx, t);
  };
  auto ctrl = odeint::make_controlled(set.atol, set.rtol, Stepper());
  State dxdt{}, x_old{}, dxdt_old{};
  auto begin = [&](const State& xs, double t) { f(xs, dxdt, t); };  // FSAL restart at a corner
  auto advance = [&](State& xs, double& t, double& dt) {
    x_old = xs;
    dxdt_old = dxdt;
    const double t0 = t;
    const auto res = ctrl.try_step(f, x_old, dxdt_old, t, xs, dxdt, dt);
    if (res != odeint::success) {
      xs = x_old;
      dxdt = dxdt_old;
      t = t0;
    }
    return res;
  };
  State unused{};
  auto dense = [&](double ts, double t0, double t1, State& xs) {
    ctrl.stepper().calc_state(ts, xs, x_old, dxdt_old, t0, unused, dxdt, t1);
  };
  return detail::run_segments(sys, x, bounds, output_interval, set, obs, stats, begin, advance,
                              dense);
}

/// Integrates with Rosenbrock 4(3) (Boost.Odeint rosenbrock4 with its controller), which needs the
/// system's Jacobian; for stiff systems (a small inductance). Same contract as integrate_dopri5.
template <std::size_t N, class System, class Observer>
IntegrationOutcome integrate_rosenbrock4(System& sys, std::array<double, N>& x,
                                         const std::vector<double>& bounds,
                                         double output_interval, const IntegratorSettings& set,
                                         Observer& obs) {
  namespace odeint = boost::numeric::odeint;
  using Vec = typename detail::RosenbrockTypes<N>::Vec;
  using Mat = typename detail::RosenbrockTypes<N>::Mat;
  IntegratorStats stats;
  auto f = [&sys, &stats](const Vec& xs, Vec& dx, double t) {
    ++stats.rhs_evaluations;
    sys(xs, dx, t);
  };
  auto jac = [&sys, &stats](const Vec& xs, Mat& J, double t, Vec& dfdt) {
    ++stats.jacobian_evaluations;
    sys.jacobian(xs, J, t, dfdt);
  };
  typename detail::RosenbrockTypes<N>::Controller ctrl(set.atol, set.rtol);
  Vec x_old(N), x_new(N), x_dense(N);
  auto to_array = [](const Vec& v, std::array<double, N>& a) { std::copy(v.begin(), v.end(), a.begin()); };
  auto begin = [](const std::array<double, N>&, double) {};
  auto advance = [&](std::array<double, N>& xs, double& t, double& dt) {
    std::copy(xs.begin(), xs.end(), x_old.begin());
    const auto res = ctrl.try_step(std::make_pair(f, jac), x_old, t, x_new, dt);
    if (res == odeint::success) {
      ctrl.stepper().prepare_dense_output();
      to_array(x_new, xs);
    }
    return res;
  };
  auto dense = [&](double ts, double t0, double t1, std::array<double, N>& xs) {
    ctrl.stepper().calc_state(ts, x_dense, x_old, t0, x_new, t1);
    to_array(x_dense, xs);
  };
  return detail::run_segments(sys, x, bounds, output_interval, set, obs, stats, begin, advance,
                              dense);
}

}  // namespace ddmr
