// Internal: the integrators instantiated for the drive model.
//
// Boost 1.74's uBLAS (used by Odeint's rosenbrock4) calls std::allocator::construct, which C++20
// removed; the Rosenbrock instantiation therefore lives in its own translation unit compiled as
// C++17 (src/drive_rosenbrock4.cpp). The observer is reached through this interface there.
#pragma once

#include <vector>

#include "ddmr/integrator_types.hpp"
#include "ddmr/model.hpp"

namespace ddmr::internal {

/// Receives the states of a drive integration (see the Observer concept in integrator.hpp).
class DriveObserver {
 public:
  virtual ~DriveObserver() = default;
  virtual void sample(double t, const StateArray& x) = 0;
  virtual void step(double t, const StateArray& x) = 0;
};

/// integrate_rosenbrock4 for the drive model (compiled as C++17).
IntegrationOutcome integrate_drive_rosenbrock4(DriveSystem& sys, StateArray& x,
                                               const std::vector<double>& bounds,
                                               double output_interval,
                                               const IntegratorSettings& set, DriveObserver& obs);

}  // namespace ddmr::internal
