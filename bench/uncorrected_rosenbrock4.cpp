// Compiled as C++17: Boost 1.74 uBLAS does not compile as C++20 (see src/drive_integrators.hpp).
#include "uncorrected_rosenbrock4.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "ddmr/numerics/integrator.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr::bench {
namespace {

/// Ignores every state: only the solver's work and the final state matter here.
struct NullObserver {
  void sample(double, const StateArray&) {}
  void step(double, const StateArray&) {}
};

/// integrate_rosenbrock4 of include/ddmr/integrator.hpp with Boost's default coefficients.
IntegrationOutcome integrate_boost_rosenbrock4(DriveSystem& sys, StateArray& x,
                                               const std::vector<double>& bounds,
                                               const IntegratorSettings& set) {
  namespace odeint = boost::numeric::odeint;
  using Vec = boost::numeric::ublas::vector<double>;
  using Mat = boost::numeric::ublas::matrix<double>;
  constexpr std::size_t n = kStateSize;
  IntegratorStats stats;
  auto f = [&sys, &stats](const Vec& xs, Vec& dx, double t) {
    ++stats.rhs_evaluations;
    sys(xs, dx, t);
  };
  auto jac = [&sys, &stats](const Vec& xs, Mat& J, double t, Vec& dfdt) {
    ++stats.jacobian_evaluations;
    sys.jacobian(xs, J, t, dfdt);
  };
  odeint::rosenbrock4_controller<
      odeint::rosenbrock4<double, odeint::default_rosenbrock_coefficients<double>>>
      ctrl(set.atol, set.rtol);
  Vec x_old(n), x_new(n), x_dense(n);
  auto begin = [](const StateArray&, double) {};
  auto advance = [&](StateArray& xs, double& t, double& dt) {
    std::copy(xs.begin(), xs.end(), x_old.begin());
    const auto res = ctrl.try_step(std::make_pair(f, jac), x_old, t, x_new, dt);
    if (res == odeint::success) {
      ctrl.stepper().prepare_dense_output();  // as the library does, for a like-for-like time
      std::copy(x_new.begin(), x_new.end(), xs.begin());
    }
    return res;
  };
  auto dense = [](double, double, double, StateArray&) {};
  NullObserver obs;
  const double no_samples_before_end = bounds.back();
  return detail::run_segments(sys, x, bounds, no_samples_before_end, set, obs, stats, begin,
                              advance, dense);
}

}  // namespace

UncorrectedRun simulate_uncorrected_rosenbrock4(const Scenario& scenario) {
  const DriveModel c = make_drive_model(scenario.robot);
  DriveSystem sys(c, scenario.input_right, scenario.input_left);
  StateArray x{};
  x[slot::x] = scenario.initial.x;
  x[slot::y] = scenario.initial.y;
  x[slot::heading] = scenario.initial.heading;
  IntegratorSettings set;
  set.rtol = scenario.simulation.rtol;
  set.atol = scenario.simulation.atol;
  set.initial_step = std::min(1e-5, scenario.simulation.duration * 1e-3);

  UncorrectedRun r;
  r.outcome = integrate_boost_rosenbrock4(sys, x, segment_bounds(scenario), set);
  r.net_J = x[slot::energy_right] + x[slot::energy_left];
  r.drawn_J = x[slot::drawn_bus];
  // as simulate(): the ledger's balance at the end state
  r.balance_residual_J = sys.balance_residual(x);
  return r;
}

}  // namespace ddmr::bench
