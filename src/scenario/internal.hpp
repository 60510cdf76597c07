// The pieces of the scenario loader shared by its files (not a public header).
//
// load.cpp      load_scenario, ScenarioTemplate: pass 1 then pass 2
// collect.cpp   pass 1: TOML documents and --set flags walked against the schema (Collected)
// resolve.cpp   pass 2: the collected keys converted, checked and set on a Scenario
// values.cpp    one node to a number, string or choice, checked against its domain
// signals.cpp   the input signals: resolve_signal, and signals as key/value lists
// motion.cpp    the [motion] table
// table_csv.cpp the two-column CSV tables
// battery.cpp   the [battery] section: read as a whole, checked with positions, written back
// write.cpp     scenario_to_toml
// datasheet.cpp motor.datasheet: read, checked, derived
// keys.cpp      the schema from the key registry (sim/keys.hpp), NumericOverride, scenario_keys
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "ddmr/base/overloaded.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "ddmr/sim/keys.hpp"

namespace ddmr::scenario_detail {

namespace fs = std::filesystem;
using text::toml_quote;
using Domain = KeyDomain;


// ---- values.cpp

/// A double as a TOML float literal: always has a '.', an exponent or is inf/nan.
std::string toml_float(double v);
/// What a node holds, for the "got ..." part of a message.
std::string describe(const toml::node& n);
/// The position a toml++ source region starts at.
SourcePos pos_of(const toml::source_region& r);
/// "prefix.name", or name alone without a prefix.
std::string dotted(const std::string& prefix, std::string_view name);
/// Throws "unknown key" with a did-you-mean hint among `valid` (or the list of them).
[[noreturn]] void throw_unknown_key(const SourcePos& where, const std::string& prefix,
                                    std::string_view name, const std::vector<std::string>& valid);
/// Throws unless `v` is finite and inside `d`, with the message of that domain.
void check_domain(double v, Domain d, const SourcePos& where, const std::string& key);

/// One key as last given: its value node (owned by a document that outlives the Entry) and where
/// the key and the value were written.
struct Entry {
  const toml::node* node = nullptr;
  SourcePos key_pos;
  SourcePos value_pos;
};

/// A number (integer or float) from a node, checked to be finite and in its domain.
double number_at(const toml::node& n, const SourcePos& where, const std::string& key, Domain d);
/// number_at on an entry's value.
double number_of(const Entry& e, const std::string& key, Domain d);
/// The entry's string; throws "must be a string" naming `expected`.
std::string string_of(const Entry& e, const std::string& key, const std::string& expected);
/// The entry's boolean; throws "must be true or false".
bool bool_of(const Entry& e, const std::string& key);
/// The index of the entry's string among `choices`.
std::size_t choice_of(const Entry& e, const std::string& key,
                      const std::vector<std::string>& choices,
                      const std::string& problem = "unknown value");
/// Checks table points: at least one, all finite (done by the caller), times strictly increasing.
void check_points(const std::vector<TablePoint>& pts, const std::vector<SourcePos>& where,
                  const std::vector<std::string>& keys, const SourcePos& table_where,
                  const std::string& table_key);
/// A table signal's inline points = [[time, value], ...].
std::vector<TablePoint> points_of(const Entry& e, const std::string& key);

// ---- collect.cpp

/// The keys given so far for one side's signal (or the motion table), in the order given.
struct SideState {
  std::vector<std::pair<std::string, Entry>> params;
  SourcePos table_pos;  ///< where the current signal's table starts (for "missing key" errors)

  void set(const std::string& name, const Entry& e);
  const Entry* find(std::string_view name) const;
};

/// What pass 1 kept of every document, the last value of each key.
struct Collected {
  std::map<std::string, Entry> values;  ///< "section.key" or "preset" -> last entry
  SideState right, left;
  SideState motion;                                    ///< the [motion] table's keys, if any
  std::optional<SourcePos> input_given, motion_given;  ///< where the user wrote each
  std::optional<SourcePos> battery_given;  ///< where [battery] (or a battery.* key) was written

  SideState& side(std::string_view name) { return name == "right" ? right : left; }
  /// Walks one document. `from_set`: the document is a --set, whose signal keys add to the
  /// current signal unless they set its type or the whole table.
  void walk(const toml::table& root, bool from_set);
  void walk_signal(const std::string& side_name, const toml::node& n, bool from_set);
  void walk_motion(const toml::node& n, bool from_set);
  const Entry* find(const std::string& key) const;
};

/// Parses one --set argument "KEY=VALUE" into a one-entry document named "--set #N".
toml::table parse_set(const std::string& arg, std::size_t n);

/// Pass 1 of loading, kept: the parsed documents (which own the nodes the entries point at) and
/// what was collected from them.
struct TemplateData {
  std::deque<toml::table> docs;
  Collected collected;
  std::optional<fs::path> file;
  std::optional<std::string> preset_override;
  std::size_t sets = 0;  ///< --set documents already walked (numbering continues after them)
};

/// Pass 1: reads the file and walks it and the --set flags. With `text`, that text is the file's
/// contents (nothing is read) and `file` only names it.
std::shared_ptr<TemplateData> collect(const std::optional<fs::path>& file,
                                      const std::optional<std::string>& preset_override,
                                      const std::vector<std::string>& sets,
                                      const std::string* text = nullptr);

// ---- keys.cpp (the schema)

/// The keys of a [section] (names without the section), or nullptr for an unknown section.
const std::vector<std::string>* section_keys(std::string_view section);
/// The top-level keys: preset, the sections, motion.
const std::vector<std::string>& top_level_keys();

// ---- signals.cpp

using ParamValue = std::variant<double, long long, std::string, std::vector<TablePoint>>;
using ParamList = std::vector<std::pair<std::string, ParamValue>>;

/// The parameters of a signal in documentation order. `short_pulse`: a trapezoid whose period is
/// exactly one pulse, once, is written without period and nperiod (which means the same).
ParamList signal_params(const Signal& sig, bool short_pulse);
/// The same parameters as a TOML table (nodes without source positions).
toml::table signal_table(const Signal& sig);
/// A parameter value as TOML text.
std::string param_text(const ParamValue& v);
/// The text of the table file an entry names (a relative path is relative to `base`), and the
/// path as resolved in `display`; throws "cannot open table file" at the entry's value.
std::string read_table_text(const Entry& file, const std::string& key, const fs::path& base,
                            std::string& display);
/// The signal of one side from its collected keys; a table file is read relative to `base`.
Signal resolve_signal(const std::string& side_key, const SideState& st, const fs::path& base);

// ---- motion.cpp

/// The [motion] table's profile from its collected keys; a table file is read relative to `base`.
MotionSpec resolve_motion(const SideState& st, const fs::path& base);

// ---- battery.cpp

/// The [battery] section from its collected keys, checked (validate_battery) with the position of
/// the value each message names; nullopt when the scenario has no battery.
std::optional<BatteryParams> resolve_battery(const Collected& c);
/// Writes the [battery] section of a scenario that has a battery (nothing otherwise).
void write_battery(std::string& out, const Scenario& s);

// ---- write.cpp

/// Writes "key = value" with its comment aligned at column 31 (or two blanks after the value).
void write_line(std::string& out, std::string_view key, const std::string& value,
                std::string_view comment);

// ---- table_csv.cpp

using text::trim;  // base/text.hpp
/// A two-column CSV table's points; `display` names the file in messages.
std::vector<TablePoint> parse_csv(std::string_view text, const std::string& display);
/// One data row of a CSV table: its values, its line and each value's column (1-based).
struct CsvRow {
  std::vector<double> values;
  std::uint32_t line = 0;
  std::vector<std::uint32_t> columns;
};
/// The rows of a CSV table of `names.size()` finite numbers each ('#' comments, blank lines
/// skipped). The first line with no number is the header: optional, or required to be exactly
/// `names` when `header_required`; `expected_header` is the "expected" of the messages.
std::vector<CsvRow> parse_csv_rows(std::string_view text, const std::string& display,
                                   const std::vector<std::string>& names,
                                   const std::string& expected_header, bool header_required);

// ---- datasheet.cpp

/// The fields of motor.datasheet.
const std::vector<std::string>& datasheet_fields();
/// motor.datasheet, if given: checked, and R, K_t, K_e, tau_c derived from it onto `s`.
void resolve_datasheet(const Collected& c, Scenario& s);
/// A datasheet as the TOML inline table that reads back to it.
std::string datasheet_toml(const MotorDatasheet& d);

// ---- resolve.cpp

/// Pass 2: the scenario the collected keys describe, validated (sim/validate.hpp).
Scenario resolve_scenario(const Collected& c, const std::optional<fs::path>& file,
                          const std::optional<std::string>& preset_override);

}  // namespace ddmr::scenario_detail
