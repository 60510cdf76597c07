// A scenario: the robot, its two voltage inputs, the initial pose and the solver settings, and how
// it is read from a TOML file plus --set overrides.
//
// Keys (the public contract; SI units): see docs/scenario.md. A scenario starts from a preset
// (`preset = "p3dx"` at the top of the file, or --preset) and overrides any of its values; a key that
// is absent takes the preset's value, and the preset's default run is the paper's trapezoid.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <array>

#include "ddmr/params.hpp"
#include "ddmr/profile.hpp"
#include "ddmr/signal.hpp"

namespace ddmr {

/// Which integrator advances the state (docs/design.md, "Integrator").
enum class IntegratorMethod {
  automatic,   ///< rosenbrock4 when L/R is short for the run (stiff), dopri5 otherwise
  dopri5,      ///< explicit Dormand-Prince 5(4), Boost.Odeint
  rosenbrock4  ///< linearly implicit Rosenbrock 4(3), Boost.Odeint; copes with stiffness
};

/// Solver and output settings.
struct SimulationSettings {
  double duration = 10.0;          ///< s; domain (0, inf)
  double output_interval = 1e-3;   ///< s between output rows; domain (0, inf), <= 1e8 rows
  double rtol = 1e-8;              ///< relative tolerance; domain (0, 0.1)
  double atol = 1e-9;              ///< absolute tolerance, in each state's SI unit; domain (0, inf)
  IntegratorMethod method = IntegratorMethod::automatic;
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
  ControlSettings control;
  std::string source;  ///< the scenario file as given, or empty
};

/// The paper trapezoid on both motors: 12 V amplitude, 3 s rising, 4 s width, 3 s falling.
Signal paper_trapezoid_signal();

/// The preset's default run: its robot, the default settings, the paper trapezoid, 10 s from rest.
Scenario default_scenario(const Preset& preset);

/// Reads a scenario: the preset (`preset_override`, else the file's `preset` key, else p3dx), then
/// the file (if any), then each "KEY=VALUE" of `sets` in order. A table signal's `file` is read
/// relative to the scenario file's folder (the working folder when there is no file).
/// Throws InputError on any problem, with the position of the offending value.
Scenario load_scenario(const std::optional<std::filesystem::path>& file,
                       const std::optional<std::string>& preset_override,
                       const std::vector<std::string>& sets);

/// A scenario file (and --set flags) parsed once, to be resolved many times with more --set
/// flags: what a parameter sweep does. resolve(sets) gives exactly load_scenario(file, preset,
/// base_sets + sets), with the same validation and messages, without re-reading the file; the
/// extra flags are numbered after the base ones ("--set #N"). Thread-safe: resolve is const.
class ScenarioTemplate {
 public:
  /// Reads and validates the base; throws InputError as load_scenario does.
  ScenarioTemplate(const std::optional<std::filesystem::path>& file,
                   const std::optional<std::string>& preset_override,
                   const std::vector<std::string>& base_sets = {});
  /// The base with `sets` applied after it; throws InputError on a bad value or combination.
  Scenario resolve(const std::vector<std::string>& sets = {}) const;

 private:
  std::shared_ptr<const void> impl_;  // the parsed documents (scenario.cpp)
};

/// A key that holds one plain number of a resolved scenario (a robot parameter, a solver setting,
/// the initial pose, the supply, a gain, or an input's level: value, height, amplitude, offset),
/// set without re-reading anything: what a sweep does for each run when every axis is such a key.
/// Signal timings and motion parameters are not (a trapezoid's derived period depends on which
/// keys were given): those go through ScenarioTemplate.
class NumericOverride {
 public:
  /// The key's override, or nullopt when the key is not a plain numeric one.
  static std::optional<NumericOverride> find(std::string_view key);
  /// Sets the value; throws InputError (without a position) if it is outside the key's domain.
  void apply(Scenario& s, double value) const;
  const char* key() const;

 private:
  explicit NumericOverride(std::size_t index) : index_(index) {}
  std::size_t index_;
};

/// The limits that join several keys (output rows, trapezoid periods, side_mass with per_wheel,
/// a drive with inertia), as load_scenario checks them; throws InputError without a position.
void check_scenario_limits(const Scenario& s);

/// Refuses TOML text that the TOML library (toml++ 3.3) cannot read safely: non-ASCII characters
/// outside strings and comments make it reach undefined behaviour (found by fuzzing). Throws
/// InputError at the character's line and column. Every TOML input of ddmr goes through it.
void check_toml_text(std::string_view text, const std::string& display);

/// The full resolved scenario as TOML that load_scenario reads back to the same values.
std::string scenario_to_toml(const Scenario& s);

/// Every scenario key that holds a number, a string or a signal table, in documentation order.
const std::vector<std::string>& scenario_keys();

/// Reads a two-column CSV table (time_s, value), '#' comments and one optional header line.
/// Throws InputError naming the file, line and column of a bad value.
std::vector<TablePoint> read_table_csv(const std::filesystem::path& path,
                                       const std::string& display_name);

/// The name used in scenarios for a dynamics model: "planar" or "per_wheel".
std::string_view dynamics_model_name(DynamicsModel m);
/// The name used in scenarios for an integrator: "auto", "dopri5" or "rosenbrock4".
std::string_view integrator_method_name(IntegratorMethod m);

}  // namespace ddmr
