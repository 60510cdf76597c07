// The scenario key registry: every key of a scenario file declared once, with its symbol, unit,
// domain, default, whether it is derived, its documentation line and typed access to its field
// of `Scenario`. Parsing (ddmr/scenario/), `ddmr params`, --set, sweep axes, did-you-mean, the
// docs table of docs/scenario.md and the fuzz dictionaries all come from it (tests check the last
// two against it).
//
// (registry) => (keys in documentation order; sections; signal and motion keys per type)
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// The set of values a number key accepts (finite always).
enum class KeyDomain {
  any,             ///< any finite number
  positive,        ///< > 0
  nonnegative,     ///< >= 0
  rtol,            ///< (0, 0.1)
  unit_interval,   ///< [0, 1]
  accel_fraction,  ///< (0, 0.5]
  nonzero,         ///< != 0
  efficiency,      ///< (0, 1]
  slope,           ///< (-pi/2, pi/2)
  count,           ///< an integer in [1, 10000] (cells of a battery stack)
};

/// What a key holds.
enum class KeyKind {
  number,           ///< a finite double, always set (a preset gives it)
  optional_number,  ///< a double that is derived from other keys when not given
  choice,           ///< one string of `choices`
  signal,           ///< an input signal table (input.right, input.left): see signal_types()
  boolean,          ///< true or false; get_choice/set_choice with choices {"false", "true"}
  table_list,       ///< an array of inline tables read by its section (battery.ocv, battery.rc)
  inline_table,     ///< one inline table of named numbers, read whole (motor.datasheet)
};

/// One scenario key. Text fields are the words docs/scenario.md uses.
struct ScenarioKey {
  std::string_view key;          ///< dotted name, e.g. "motor.resistance"
  std::string_view symbol;       ///< the paper's symbol, e.g. "R"; empty when none
  std::string_view unit;         ///< SI unit as the docs write it ("ohm", "N·m/A", "–")
  std::string_view domain_text;  ///< the domain as the docs write it ("> 0")
  KeyDomain domain;              ///< the domain checked on a number
  std::string_view default_text; ///< the p3dx default as the docs begin it ("0.7", "derived")
  bool derived;                  ///< computed from other keys when not given (never written back)
  std::string_view doc;          ///< the comment `ddmr params` writes beside the value
  KeyKind kind;
  /// Number keys: the value a run uses (the derived one when not given); nullptr otherwise.
  double (*get)(const Scenario&) = nullptr;
  /// Number keys: sets the field (the domain is checked by the caller); nullptr otherwise.
  void (*set)(Scenario&, double) = nullptr;
  /// Choice keys: the accepted strings, in order.
  std::vector<std::string> choices = {};
  /// Choice keys: the index of the scenario's value among `choices`.
  std::size_t (*get_choice)(const Scenario&) = nullptr;
  /// Choice keys: sets the value to choices[i].
  void (*set_choice)(Scenario&, std::size_t) = nullptr;
  /// Keys of optional physics: the value that turns the term off (e.g. motor.inductance = 0).
  std::optional<double> neutral = std::nullopt;
  /// Whether `ddmr params` writes the key for this scenario (nullptr: always).
  bool (*written)(const Scenario&) = nullptr;
  /// Derived keys: whether this scenario's value was given rather than derived (nullptr: always
  /// given). `ddmr params` writes a value that was not given as a comment, so that it follows the
  /// keys it is derived from when they are edited.
  bool (*given)(const Scenario&) = nullptr;
  /// Derived keys: where the value comes from when not given (the formula or the assumption).
  std::string_view derivation = {};
};

/// A [section] of a scenario file and the comment `ddmr params` writes on its header line.
struct KeySection {
  std::string_view name;     ///< e.g. "motor"
  std::string_view comment;  ///< e.g. "DC motor, motor side of the gear"; may be empty
};

/// Every key of the sections below, in documentation order (preset and motion are not in it:
/// `preset` is read first and [motion] has its own per-type keys, motion_types()).
const std::vector<ScenarioKey>& scenario_key_registry();

/// The sections, in documentation order ("input" holds the two signal keys).
const std::vector<KeySection>& scenario_sections();

/// The registry entry of a dotted key, or nullptr.
const ScenarioKey* find_scenario_key(std::string_view key);

/// The keys of one section, in documentation order (names without the section).
std::vector<std::string> section_key_names(std::string_view section);

/// One key of a signal table or of the [motion] table.
struct TypedKey {
  std::string_view name;   ///< e.g. "amplitude"
  std::string_view unit;   ///< "V", "s", "m", "rad", "–" (a count), "" for a string or table
  bool required;           ///< must be given for this type
  bool level;              ///< a signal level (value, height, amplitude, offset): it changes no
                           ///< timing, so it can be set on a resolved scenario (sweep fast path)
  KeyDomain domain;        ///< the domain checked on a number (any for strings and tables)
};

/// A signal type (input.SIDE.type) or a motion type (motion.type) with its keys.
struct TypedKeys {
  std::string_view type;               ///< e.g. "trapezoid"
  std::vector<TypedKey> keys;          ///< in documentation order, `type` first
  std::vector<std::string> required;   ///< as a "missing key" hint lists them
};

/// The signal types and their keys, in documentation order.
const std::vector<TypedKeys>& signal_types();

/// The motion types and their keys, in documentation order.
const std::vector<TypedKeys>& motion_types();

/// The key `name` of a signal or motion type, or nullptr.
const TypedKey* find_typed_key(const std::vector<TypedKeys>& types, std::string_view type,
                               std::string_view name);

/// The keys a signal or motion type may hold (names only), `type` first; empty if unknown.
std::vector<std::string> typed_key_names(const std::vector<TypedKeys>& types,
                                         std::string_view type);

/// The level keys of an input signal: value, height, amplitude, offset (for any type).
const std::vector<std::string>& signal_level_names();

/// Sets a signal level (value, height, amplitude, offset) on a resolved signal. Returns false,
/// changing nothing, when the signal's type has no such parameter.
bool set_signal_level(Signal& sig, std::string_view name, double v);

/// The signal level of a resolved signal, or nullopt when its type has no such parameter.
std::optional<double> signal_level(const Signal& sig, std::string_view name);

/// The duration a scenario runs when none is given: the end of its motion profile, or 10 s with
/// voltage inputs, s.
double derived_duration(const Scenario& s);

/// Whether `v` is inside `d` (finite included).
bool in_domain(double v, KeyDomain d);

/// Every dotted key a scenario accepts: `preset`, the registry's keys, each input side's keys of
/// every signal type (input.right.amplitude, ...), `motion` and motion.* of every motion type.
/// Without repeats, in documentation order.
const std::vector<std::string>& all_scenario_key_names();

/// The accepted key closest to `name` (a likely typo), or empty: for did-you-mean hints.
std::string suggest_key(std::string_view name);

/// `ddmr help KEY`: the key's unit, domain, default (the first preset's), whether it is derived
/// (and from what) and its documentation line; for a key of a signal or motion type, the types
/// that take it. Throws InputError ("command line: KEY: unknown key [hint: did you mean ...]").
std::string scenario_key_help(std::string_view key);

/// `ddmr help`: every accepted key, one a line, with its unit.
std::string scenario_key_list();

}  // namespace ddmr
