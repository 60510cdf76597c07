// Internal: the integrators instantiated for the drive model, open and under speed control.
//
// Boost 1.74's uBLAS (used by Odeint's rosenbrock4) calls std::allocator::construct, which C++20
// removed; the Rosenbrock instantiations therefore live in their own translation unit compiled as
// C++17 (src/drive_rosenbrock4.cpp). The observer is reached through this interface there.
#pragma once

#include <array>
#include <vector>

#include "ddmr/sim/control.hpp"
#include "ddmr/sim/powered_system.hpp"
#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/sim/drive_system.hpp"

namespace ddmr::internal {

/// Receives the states of an integration of N states (the Observer concept in integrator.hpp).
template <std::size_t N>
class StateObserver {
 public:
  virtual ~StateObserver() = default;
  virtual void sample(double t, const std::array<double, N>& x) = 0;
  virtual void step(double t, const std::array<double, N>& x) = 0;
  /// Not ok stops the integration with that status (integrator.hpp, the Observer concept).
  virtual IntegrationStatus stop_status() const { return IntegrationStatus::ok; }
};

/// integrate_rosenbrock4 for the drive model (compiled as C++17).
IntegrationOutcome integrate_drive_rosenbrock4(DriveSystem& sys, StateArray& x,
                                               const std::vector<double>& bounds,
                                               double output_interval,
                                               const IntegratorSettings& set,
                                               StateObserver<kStateSize>& obs);

/// integrate_rosenbrock4 for the drive powered by a battery (compiled as C++17).
IntegrationOutcome integrate_powered_rosenbrock4(
    PoweredSystem<DriveSystem, kStateSize>& sys,
    std::array<double, PoweredSystem<DriveSystem, kStateSize>::kSize>& x,
    const std::vector<double>& bounds, double output_interval, const IntegratorSettings& set,
    StateObserver<PoweredSystem<DriveSystem, kStateSize>::kSize>& obs);

/// integrate_rosenbrock4 for the speed-controlled drive powered by a battery (C++17).
IntegrationOutcome integrate_powered_controlled_rosenbrock4(
    PoweredSystem<ControlledDriveSystem, kControlledStateSize>& sys,
    std::array<double, PoweredSystem<ControlledDriveSystem, kControlledStateSize>::kSize>& x,
    const std::vector<double>& bounds, double output_interval, const IntegratorSettings& set,
    StateObserver<PoweredSystem<ControlledDriveSystem, kControlledStateSize>::kSize>& obs);

/// integrate_rosenbrock4 for the speed-controlled drive model (compiled as C++17).
IntegrationOutcome integrate_controlled_rosenbrock4(ControlledDriveSystem& sys,
                                                    ControlledStateArray& x,
                                                    const std::vector<double>& bounds,
                                                    double output_interval,
                                                    const IntegratorSettings& set,
                                                    StateObserver<kControlledStateSize>& obs);

}  // namespace ddmr::internal
