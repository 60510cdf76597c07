// A run of the drive model with Boost 1.74's own Rosenbrock 4 coefficients (d4 = +0.0362, the sign
// bug that include/ddmr/integrator.hpp corrects), to measure what the correction is worth.
#pragma once

#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr::bench {

/// The solver's work and the energy accounting of one uncorrected run.
struct UncorrectedRun {
  IntegrationOutcome outcome;
  double net_J = 0.0;               ///< int (P_R + P_L) dt
  double drawn_J = 0.0;             ///< int max(P, 0) dt
  double balance_residual_J = 0.0;  ///< as EnergySummary::balance_residual_J
};

/// Integrates the scenario as simulate() does with rosenbrock4, but with
/// odeint::default_rosenbrock_coefficients<double>; samples only at the end. Compiled as C++17.
UncorrectedRun simulate_uncorrected_rosenbrock4(const Scenario& scenario);

}  // namespace ddmr::bench
