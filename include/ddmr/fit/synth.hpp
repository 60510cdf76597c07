// Synthetic measured data from ddmr itself (`ddmr synth`, docs/fit.md): a scenario's run sampled
// into a data file of `ddmr fit`, with seeded Gaussian noise, so that a fit can be checked against
// known parameters and the README's example log can be regenerated.
//
//   y_k = y(t_k) + sigma_c n_k,  sigma_c = noise * RMS(y_c),  n_k ~ N(0, 1) (std::mt19937_64, seed)
//
// (scenario, columns, noise, seed) => (CSV text)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// A time-series log of the scenario's run: time_s, the two voltages (exact, the inputs) and the
/// `outputs` columns (timeseries.csv names) with noise. Throws InputError for an unknown column
/// or a run that fails.
std::string synthesize_timeseries(const Scenario& s, const std::vector<std::string>& outputs,
                                  double noise, std::uint64_t seed);

/// A steady-state table of the scenario's robot: (speed_mps, power_W) at `speeds`, with noise.
std::string synthesize_steady_power(const Scenario& s, const std::vector<double>& speeds,
                                    double noise, std::uint64_t seed);

}  // namespace ddmr
