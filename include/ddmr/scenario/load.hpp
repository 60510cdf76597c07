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

#include "ddmr/sim/scenario.hpp"

namespace ddmr {


/// Reads a scenario: the preset (`preset_override`, else the file's `preset` key, else p3dx), then
/// the file (if any), then each "KEY=VALUE" of `sets` in order. A table signal's `file` is read
/// relative to the scenario file's folder (the working folder when there is no file).
/// Throws InputError on any problem, with the position of the offending value.
Scenario load_scenario(const std::optional<std::filesystem::path>& file,
                       const std::optional<std::string>& preset_override,
                       const std::vector<std::string>& sets);

/// load_scenario of a scenario file's text instead of a file: `display` names it in messages and
/// in Scenario::source (e.g. "<string>"), and a table signal's `file` is read relative to the
/// folder of `display` (the working folder for a bare name). For the Python module's
/// ddmr.load_scenario(text).
Scenario load_scenario_text(const std::string& text, const std::string& display,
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
  std::shared_ptr<const void> impl_;  // the parsed documents (src/scenario/internal.hpp)
};

/// A key that holds one plain number of a resolved scenario (a number key of the key registry,
/// sim/keys.hpp: a robot parameter, a solver setting, the initial pose, the supply, a gain; or an
/// input's level: value, height, amplitude, offset), set without re-reading anything: what a sweep
/// does for each run when every axis is such a key.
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

/// The rules that join several keys (validate_scenario, sim/validate.hpp), as load_scenario checks
/// them; throws InputError without a position.
void check_scenario_limits(const Scenario& s);

/// The full resolved scenario as TOML that load_scenario reads back to the same values.
std::string scenario_to_toml(const Scenario& s);

/// Every scenario key that holds a number, a string or a signal table, in documentation order.
const std::vector<std::string>& scenario_keys();

/// Reads a two-column CSV table (time_s, value), '#' comments and one optional header line.
/// Throws InputError naming the file, line and column of a bad value.
std::vector<TablePoint> read_table_csv(const std::filesystem::path& path,
                                       const std::string& display_name);


}  // namespace ddmr
