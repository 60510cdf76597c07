// The data of one run: the robot, its two voltage inputs (or a velocity profile), the initial
// pose, the supply, the speed controller and the solver settings. Plain values; the scenario
// layer (ddmr/scenario/) reads them from TOML, and every solver of ddmr/sim/ takes them.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/inputs/signal.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/params.hpp"
#include "ddmr/numerics/integrator_types.hpp"

namespace ddmr {

/// Solver and output settings.
struct SimulationSettings {
  double duration = 10.0;          ///< s; domain (0, inf)
  /// Whether the duration was given (file or --set); if not, it is derived: the end of the
  /// motion profile, or 10 s with voltage inputs (derived_duration, sim/keys.hpp).
  bool duration_given = false;
  double output_interval = 1e-3;   ///< s between output rows; domain (0, inf), <= 1e8 rows
  double rtol = 1e-8;              ///< relative tolerance; domain (0, 0.1)
  double atol = 1e-9;              ///< absolute tolerance, in each state's SI unit; domain (0, inf)
  IntegratorMethod method = IntegratorMethod::automatic;
  /// End the run when the battery reaches its cutoff (or is empty), instead of running on with
  /// the supply cut (docs/models.md, "Battery").
  bool stop_at_cutoff = false;
  /// Energy balance bound relative to the energy drawn; 0 = the default, max(1e-6, rtol)
  /// (simulate.hpp, balance_bound). Library only: not a scenario key.
  double balance_relative = 0.0;
};

/// Initial pose of the axle midpoint; the robot starts at rest.
struct InitialPose {
  double x = 0.0;        ///< m
  double y = 0.0;        ///< m
  double heading = 0.0;  ///< rad, counter-clockwise from the x axis
};

/// The energy source: its voltage, and how much of the returned energy it takes back.
struct SupplySettings {
  double voltage = 12.0;          ///< V; the speed controller saturates at +-voltage; (0, inf)
  double regen_efficiency = 1.0;  ///< share of the returned energy the source recovers; [0, 1]
};

/// PI gains of the speed controller; unset = derived from the parameters (control.hpp).
struct ControlSettings {
  std::optional<double> kp;  ///< V per rad/s; [0, inf)
  std::optional<double> ki;  ///< V per rad; [0, inf)
};

/// A velocity profile as the scenario gives it (`[motion]`), with the profile it resolves to.
struct MotionSpec {
  MotionProfile profile;
  std::optional<TrapezoidRequest> trapezoid;  ///< the request, for a trapezoid
  std::vector<std::array<double, 3>> points;  ///< the table's rows, for a table
  /// The moves, for a sequence (type "sequence"); each start_time is the rest before the move, s.
  std::vector<TrapezoidRequest> moves = {};
};

/// What `ddmr optimize` minimises (docs/scenario.md, "Optimize").
enum class OptimizeObjective {
  net,     ///< int P dt, regeneration credited (energy.net_J)
  drawn,   ///< int max(P, 0) dt, braking energy lost (energy.drawn_J)
  source,  ///< drawn - supply.regen_efficiency * returned (energy.source_J)
};

/// The [optimize] section: the objective, and whether the duration is chosen too.
struct OptimizeSettings {
  OptimizeObjective objective = OptimizeObjective::net;
  bool free_duration = false;  ///< "free": minimise the energy plus electronics.power x duration
};

/// Everything one run needs.
struct Scenario {
  std::string preset = "p3dx";  ///< the preset the robot started from
  RobotParams robot;
  SimulationSettings simulation;
  InitialPose initial;
  Signal input_right;  ///< right motor voltage, V
  Signal input_left;   ///< left motor voltage, V
  std::optional<MotionSpec> motion;  ///< a velocity profile instead of voltages (speed control)
  SupplySettings supply;
  std::optional<BatteryParams> battery;  ///< [battery]: absent = an ideal supply
  ControlSettings control;
  OptimizeSettings optimize;  ///< [optimize]: read by `ddmr optimize` only
  std::string source;  ///< the scenario file as given, or empty
};

/// The paper trapezoid on both motors: 12 V amplitude, 3 s rising, 4 s width, 3 s falling.
Signal paper_trapezoid_signal();

/// The preset's default run: its robot, the default settings, the paper trapezoid, 10 s from rest.
Scenario default_scenario(const Preset& preset);

}  // namespace ddmr
