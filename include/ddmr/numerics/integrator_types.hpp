// Settings, statistics and outcome of an integration, and the output sample clock; the types that
// callers of the integrators need without including Boost.Odeint.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace ddmr {

/// Which integrator advances the state (docs/design.md, "Integrator").
enum class IntegratorMethod {
  automatic,   ///< rosenbrock4 when L/R is short for the run (stiff), dopri5 otherwise
  dopri5,      ///< explicit Dormand-Prince 5(4), Boost.Odeint
  rosenbrock4  ///< linearly implicit Rosenbrock 4(3), Boost.Odeint; copes with stiffness
};

/// The name used in scenarios for an integrator: "auto", "dopri5" or "rosenbrock4".
constexpr std::string_view integrator_method_name(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::automatic: return "auto";
    case IntegratorMethod::dopri5: return "dopri5";
    case IntegratorMethod::rosenbrock4: return "rosenbrock4";
  }
  return "auto";
}

/// Step-size control and limits of one integration.
struct IntegratorSettings {
  double rtol = 1e-8;                   ///< relative tolerance
  double atol = 1e-9;                   ///< absolute tolerance, in each state's unit
  double initial_step = 1e-5;           ///< first trial step, s
  double min_step_relative = 1e-13;     ///< a step below this times max(1, |t|) is an underflow
  std::uint64_t max_steps = 100000000;  ///< step budget (accepted and rejected)
};

/// Work done by one integration.
struct IntegratorStats {
  std::uint64_t steps = 0;                 ///< accepted steps
  std::uint64_t rejected_steps = 0;        ///< steps refused by the error control
  std::uint64_t rhs_evaluations = 0;       ///< calls of f(x, t)
  std::uint64_t jacobian_evaluations = 0;  ///< calls of the Jacobian
  std::uint64_t segments = 0;              ///< intervals between breakpoints
  std::uint64_t events = 0;                ///< mode changes located (hybrid systems)
};

/// Why an integration stopped. The last three are raised by the observer (its stop_status()).
enum class IntegrationStatus {
  ok,
  step_underflow,           ///< the step size fell below min_step_relative * max(1, |t|)
  non_finite_state,         ///< a state became inf or NaN
  step_budget_exceeded,     ///< more than max_steps steps (accepted and rejected)
  non_finite_output,        ///< an output value (a voltage, current or power) overflowed
  energy_balance_violated,  ///< the energy balance residual left its bound
  interrupted,              ///< SIGINT or SIGTERM arrived (interrupt.hpp)
  invalid_input             ///< the scenario breaks a cross-key rule (sim/validate.hpp); nothing ran
};

/// The result of one integration: status, where it stopped, and the work done.
struct IntegrationOutcome {
  IntegrationStatus status = IntegrationStatus::ok;
  double time = 0.0;   ///< s; the end time, or the time of the failure
  IntegratorStats stats;
};

/// Output sample times 0, dt, 2 dt, ... up to t_end, with t_end itself always last.
class SampleClock {
 public:
  SampleClock(double t_end, double dt) : t_end_(t_end), dt_(dt) {
    const double k = std::floor(t_end / dt);
    // the last multiple of dt strictly before t_end (within a relative 1e-9 of a sample)
    last_ = (k * dt >= t_end * (1.0 - 1e-12)) ? static_cast<std::uint64_t>(k) - 1
                                               : static_cast<std::uint64_t>(k);
    if (k < 1.0) last_ = 0;
  }
  /// Number of samples: the multiples of dt before t_end, then t_end.
  std::uint64_t count() const { return last_ + 2; }
  /// Time of sample i.
  double time(std::uint64_t i) const { return i <= last_ ? static_cast<double>(i) * dt_ : t_end_; }

 private:
  double t_end_, dt_;
  std::uint64_t last_ = 0;
};

/// A readable name for an integration status.
inline std::string integration_status_name(IntegrationStatus s) {
  switch (s) {
    case IntegrationStatus::ok: return "ok";
    case IntegrationStatus::step_underflow: return "step size underflow";
    case IntegrationStatus::non_finite_state: return "state became non-finite";
    case IntegrationStatus::step_budget_exceeded: return "step budget exceeded";
    case IntegrationStatus::non_finite_output: return "an output value became non-finite";
    case IntegrationStatus::energy_balance_violated: return "energy balance not closed";
    case IntegrationStatus::interrupted: return "interrupted";
    case IntegrationStatus::invalid_input: return "invalid input";
  }
  return "unknown";
}

}  // namespace ddmr
