// Compiled as C++17: see drive_integrators.hpp.
#include "drive_integrators.hpp"

#include "ddmr/numerics/integrator.hpp"

namespace ddmr::internal {

IntegrationOutcome integrate_drive_rosenbrock4(DriveSystem& sys, StateArray& x,
                                               const std::vector<double>& bounds,
                                               double output_interval,
                                               const IntegratorSettings& set,
                                               StateObserver<kStateSize>& obs) {
  return integrate_rosenbrock4(sys, x, bounds, output_interval, set, obs);
}

IntegrationOutcome integrate_controlled_rosenbrock4(ControlledDriveSystem& sys,
                                                    ControlledStateArray& x,
                                                    const std::vector<double>& bounds,
                                                    double output_interval,
                                                    const IntegratorSettings& set,
                                                    StateObserver<kControlledStateSize>& obs) {
  return integrate_rosenbrock4(sys, x, bounds, output_interval, set, obs);
}

IntegrationOutcome integrate_powered_rosenbrock4(
    PoweredSystem<DriveSystem, kStateSize>& sys,
    std::array<double, PoweredSystem<DriveSystem, kStateSize>::kSize>& x,
    const std::vector<double>& bounds, double output_interval, const IntegratorSettings& set,
    StateObserver<PoweredSystem<DriveSystem, kStateSize>::kSize>& obs) {
  return integrate_rosenbrock4(sys, x, bounds, output_interval, set, obs);
}

IntegrationOutcome integrate_powered_controlled_rosenbrock4(
    PoweredSystem<ControlledDriveSystem, kControlledStateSize>& sys,
    std::array<double, PoweredSystem<ControlledDriveSystem, kControlledStateSize>::kSize>& x,
    const std::vector<double>& bounds, double output_interval, const IntegratorSettings& set,
    StateObserver<PoweredSystem<ControlledDriveSystem, kControlledStateSize>::kSize>& obs) {
  return integrate_rosenbrock4(sys, x, bounds, output_interval, set, obs);
}

}  // namespace ddmr::internal
