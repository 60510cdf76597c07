// The key registry (sim/keys.hpp) against what is built from it or must agree with it: the key
// tables of docs/scenario.md, the README's key list, the fuzz dictionaries, the loader's schema, NumericOverride,
// `ddmr params` (scenario_to_toml) and did-you-mean.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/keys.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

std::string source_file(const std::string& rel) {
  return testing::read_file(std::filesystem::path(DDMR_SOURCE_DIR) / rel);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// The cells of a markdown table row "| a | b |" (an escaped "\|" is not a separator).
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return cells;
}

/// The words between backticks in a cell.
std::vector<std::string> backticked(const std::string& cell) {
  std::vector<std::string> out;
  for (std::size_t b = cell.find('`'); b != std::string::npos; b = cell.find('`', b)) {
    const auto e = cell.find('`', b + 1);
    if (e == std::string::npos) break;
    out.push_back(cell.substr(b + 1, e - b - 1));
    b = e + 1;
  }
  return out;
}

/// One documented key: its table's cells by column name ("key", "symbol", "unit", ...).
struct DocRow {
  std::map<std::string, std::string> cell;
  int line = 0;
};

/// Every row of docs/scenario.md whose table has a "key" column, by key (without backticks).
std::multimap<std::string, DocRow> documented_keys() {
  std::multimap<std::string, DocRow> rows;
  std::istringstream in(source_file("docs/scenario.md"));
  std::vector<std::string> header;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.rfind("|", 0) != 0) {
      header.clear();
      continue;
    }
    const auto cells = cells_of(line);
    if (header.empty()) {
      header = cells;
      continue;
    }
    if (header.front() != "key" || line.rfind("|---", 0) == 0) continue;
    DocRow row;
    row.line = n;
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i)
      row.cell[header[i]] = cells[i];
    const auto key = backticked(cells.front());
    EXPECT_EQ(key.size(), 1u) << "docs/scenario.md:" << n << ": a key cell holds one `key`";
    if (key.size() == 1) rows.emplace(key.front(), row);
  }
  return rows;
}

TEST(KeyRegistry, DocsKeyTablesMatchTheRegistry) {
  const auto docs = documented_keys();
  std::set<std::string> registry;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind == KeyKind::signal) continue;  // documented by the signal type table below
    const std::string key(k.key);
    registry.insert(key);
    ASSERT_EQ(docs.count(key), 1u) << key << " must be in one key table of docs/scenario.md";
    const DocRow& row = docs.find(key)->second;
    const auto at = "docs/scenario.md:" + std::to_string(row.line) + ": " + key;
    EXPECT_EQ(row.cell.at("unit"), k.unit) << at;
    EXPECT_EQ(row.cell.at("domain"), k.domain_text) << at;
    if (row.cell.count("symbol")) {
      EXPECT_EQ(row.cell.at("symbol"), k.symbol.empty() ? "–" : std::string(k.symbol)) << at;
    }
    const std::string dflt =
        row.cell.count("default") ? row.cell.at("default") : row.cell.at("default (p3dx)");
    EXPECT_EQ(dflt.rfind(std::string(k.default_text), 0), 0u)
        << at << ": the default starts with " << k.default_text << ", got " << dflt;
  }
  for (const auto& [key, row] : docs) {
    EXPECT_TRUE(registry.count(key)) << "docs/scenario.md:" << row.line << ": " << key
                                     << " is documented but not in the registry";
  }
}

/// The rows of the docs table whose header is "| type | SECOND... |", by their first cell.
std::map<std::string, std::string> type_table(const std::string& second) {
  std::map<std::string, std::string> rows;
  std::istringstream in(source_file("docs/scenario.md"));
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("|", 0) != 0) {
      inside = false;
      continue;
    }
    const auto cells = cells_of(line);
    if (!inside) {
      inside = cells.size() >= 2 && cells[0] == "type" && cells[1].rfind(second, 0) == 0;
      continue;
    }
    if (line.rfind("|---", 0) == 0) continue;
    const auto type = backticked(cells[0]);
    if (type.size() == 1) rows[type.front()] = cells[1];
  }
  return rows;
}

/// Checks a type table (signal or motion types): every type, and exactly its keys.
void expect_types_documented(const std::vector<TypedKeys>& types,
                             const std::map<std::string, std::string>& docs, const char* what) {
  ASSERT_EQ(docs.size(), types.size()) << what;
  for (const TypedKeys& t : types) {
    const std::string type(t.type);
    ASSERT_TRUE(docs.count(type)) << what << " type " << type << " is not documented";
    std::set<std::string> documented;
    for (const auto& w : backticked(docs.at(type))) {
      // key names only: `[t, v, ...]` shows a row's columns
      if (std::all_of(w.begin(), w.end(),
                      [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; }))
        documented.insert(w);
    }
    std::set<std::string> registry;
    for (const TypedKey& k : t.keys)
      if (k.name != "type") registry.insert(std::string(k.name));
    EXPECT_EQ(documented, registry) << what << " type " << type;
  }
}

TEST(KeyRegistry, DocsSignalAndMotionTypesMatchTheRegistry) {
  // "| type | parameters (required in **bold**) | meaning |" and "| type | keys (...) | ... |"
  expect_types_documented(signal_types(), type_table("parameters"), "signal");
  expect_types_documented(motion_types(), type_table("keys"), "motion");
}

TEST(KeyRegistry, FuzzDictionariesHoldEveryKey) {
  std::set<std::string> needed = {"preset", "motion", "[motion]", "[input.right]", "[input.left]"};
  for (const KeySection& s : scenario_sections()) {
    needed.insert(std::string(s.name));
    needed.insert("[" + std::string(s.name) + "]");
  }
  for (const ScenarioKey& k : scenario_key_registry()) {
    needed.insert(std::string(k.key));
    needed.insert(std::string(k.key.substr(k.key.find('.') + 1)));
    for (const auto& c : k.choices) needed.insert(c);
    if (k.kind == KeyKind::signal) needed.insert(std::string(k.key) + ".type");
  }
  for (const auto* types : {&signal_types(), &motion_types()}) {
    for (const TypedKeys& t : *types) {
      needed.insert(std::string(t.type));
      for (const TypedKey& k : t.keys) needed.insert(std::string(k.name));
    }
  }
  for (const char* dict : {"tests/fuzz/scenario.dict", "tests/fuzz/set.dict"}) {
    std::set<std::string> have;
    std::istringstream in(source_file(dict));
    for (std::string line; std::getline(in, line);) {
      if (line.size() >= 2 && line.front() == '"' && line.back() == '"')
        have.insert(line.substr(1, line.size() - 2));
    }
    for (const auto& word : needed)
      EXPECT_TRUE(have.count(word)) << dict << " lacks \"" << word << "\"";
  }
}

bool is_battery_key(std::string_view key) { return key.rfind("battery.", 0) == 0; }

/// A --set that gives the scenario a battery, so that one battery key can then be set alone.
/// ocv_empty is low so that 0.25 is a valid value of every battery number key.
const char* const kBatterySet = "battery={ capacity = 2.0, ocv_full = 4.2, ocv_empty = 0.2 }";

/// A battery with every optional value given (a table OCV is the other form).
BatteryParams full_battery() {
  BatteryParams b;
  b.capacity_Ah = 2.0;
  b.initial_soc = 0.9;
  b.ocv_full = 4.2;
  b.ocv_empty = 3.0;
  b.resistance = 0.05;
  b.rc = {{0.02, 1500.0}};
  b.cutoff_voltage = 3.1;
  b.cells_series = 3;
  b.cells_parallel = 2;
  b.charge_efficiency = 0.98;
  b.max_charge_current = 2.0;
  return b;
}

TEST(KeyRegistry, SchemaAndScenarioKeysComeFromIt) {
  std::vector<std::string> expected = {"preset"};
  for (const ScenarioKey& k : scenario_key_registry()) expected.emplace_back(k.key);
  expected.emplace_back("motion");
  EXPECT_EQ(scenario_keys(), expected);
  // every registry key is accepted by the loader in a --set (choices and numbers alike)
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind == KeyKind::signal) continue;
    const std::string key(k.key);
    std::string value;
    Scenario with_battery = default_scenario(presets().front());
    with_battery.battery = full_battery();
    if (k.kind == KeyKind::choice || k.kind == KeyKind::boolean) {
      value = k.choices.back();
    } else if (key == "battery.ocv") {
      value = "[{ soc = 0, voltage = 3.0 }, { soc = 1, voltage = 4.2 }]";
    } else if (key == "battery.rc") {
      value = "[{ resistance = 0.01, capacitance = 2000.0 }]";
    } else if (key == "motor.datasheet") {
      value = "{ voltage = 12.0, stall_torque = 2.42, stall_current = 133.0, free_speed = 556.0, "
              "free_current = 2.7 }";
    } else {
      value = text::num_text(k.get(is_battery_key(key) ? with_battery
                                                       : default_scenario(presets().front())));
    }
    std::vector<std::string> sets = {key + "=" + value};
    if (key == "dynamics.side_mass") sets.insert(sets.begin(), "dynamics.model=per_wheel");
    if (key == "battery.ocv") sets.insert(sets.begin(), "battery.capacity=2");
    if (is_battery_key(key) && key != "battery.ocv") sets.insert(sets.begin(), kBatterySet);
    EXPECT_NO_THROW((void)load_scenario(std::nullopt, std::nullopt, sets)) << key;
  }
}

TEST(KeyRegistry, NumericOverrideSetsEveryNumberKey) {
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::optional_number) continue;
    const auto f = NumericOverride::find(k.key);
    ASSERT_TRUE(f.has_value()) << k.key;
    EXPECT_EQ(std::string(f->key()), k.key);
    Scenario s = default_scenario(presets().front());
    const double v = k.domain == KeyDomain::rtol ? 0.05 : k.domain == KeyDomain::count ? 2.0 : 0.25;
    f->apply(s, v);
    EXPECT_EQ(k.get(s), v) << k.key;
    // the loader agrees with the override
    std::vector<std::string> sets = {std::string(k.key) + "=" + text::num_text(v)};
    if (k.key == "dynamics.side_mass") sets.insert(sets.begin(), "dynamics.model=per_wheel");
    if (is_battery_key(k.key)) sets.insert(sets.begin(), kBatterySet);
    const Scenario loaded = load_scenario(std::nullopt, std::nullopt, sets);
    EXPECT_EQ(k.get(loaded), v) << k.key;
  }
  for (const char* side : {"input.right.", "input.left."}) {
    for (const auto& level : signal_level_names())
      EXPECT_TRUE(NumericOverride::find(side + level).has_value()) << side << level;
  }
  EXPECT_FALSE(NumericOverride::find("input.right.rising").has_value());
  EXPECT_FALSE(NumericOverride::find("dynamics.model").has_value());
}

TEST(KeyRegistry, ParamsWritesEveryWrittenKeyWithItsDocLine) {
  Scenario s = default_scenario(presets().front());
  s.robot.dynamics = DynamicsModel::per_wheel;
  s.control.kp = 2.0;
  s.control.ki = 3.0;
  s.battery = full_battery();  // every battery key but the OCV table, the other form
  const std::string toml = scenario_to_toml(s);
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.kind == KeyKind::signal) continue;
    if (k.key == "battery.ocv") {
      EXPECT_FALSE(k.written(s));
      continue;
    }
    if (k.key == "motor.datasheet") {  // the other form of the motor: test_datasheet_key.cpp
      EXPECT_FALSE(k.written(s));
      continue;
    }
    const std::string name(k.key.substr(k.key.find('.') + 1));
    // the key's own [section] (a name such as `duration` is in more than one section)
    const std::string head = "\n[" + std::string(k.key.substr(0, k.key.find('.'))) + "]";
    const std::size_t from = toml.find(head), to = toml.find("\n[", from + 1);
    const std::string section = from == std::string::npos ? toml : toml.substr(from, to - from);
    if (k.given && !k.given(s)) {
      // derived and not given: a comment with the value and its derivation, never an input
      EXPECT_NE(section.find("\n# " + name + " = "), std::string::npos) << k.key;
      EXPECT_EQ(section.find("\n" + name + " = "), std::string::npos) << k.key;
      EXPECT_FALSE(k.derivation.empty()) << k.key;
      EXPECT_NE(toml.find("#   derived: " + std::string(k.derivation)), std::string::npos)
          << k.key;
    } else {
      EXPECT_NE(toml.find("\n" + name + " "), std::string::npos) << k.key;
    }
    EXPECT_NE(toml.find("# " + std::string(k.doc) + "\n"), std::string::npos) << k.key;
  }
}

TEST(KeyRegistry, DerivedKeysSayHowTheyAreDerived) {
  // every derived key tells params whether it was given, and how it is derived when not
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (!k.derived) continue;
    EXPECT_NE(k.given, nullptr) << k.key;
    EXPECT_FALSE(k.derivation.empty()) << k.key;
  }
  // given values are written as values, and the text reads back to them
  Scenario s = default_scenario(presets().front());
  s.robot.chassis_inertia = 0.5;
  const std::string toml = scenario_to_toml(s);
  EXPECT_NE(toml.find("\ninertia = 0.5 "), std::string::npos) << toml;
  EXPECT_NE(toml.find("\n# inertia = 0.0066785"), std::string::npos) << toml;
}

/// The paragraph of docs/guide.md (the tour behind the README) that starts with `start`, up to
/// the next blank line.
std::string readme_paragraph(const std::string& start) {
  const std::string readme = source_file("docs/guide.md");
  const auto b = readme.find(start);
  if (b == std::string::npos) return {};
  const auto e = readme.find("\n\n", b);
  return readme.substr(b, e == std::string::npos ? std::string::npos : e - b);
}

TEST(KeyRegistry, ReadmeKeyListMatchesTheRegistry) {
  // "The keys are `motor.resistance`, ...": every registry key and every motion key, nothing else
  const std::string para = readme_paragraph("The keys are ");
  ASSERT_FALSE(para.empty()) << "docs/guide.md has no paragraph \"The keys are ...\"";
  std::set<std::string> documented;
  for (const auto& w : backticked(para)) {
    if (w.find('.') != std::string::npos && w.front() != '"') documented.insert(w);
  }
  std::set<std::string> registry;
  for (const ScenarioKey& k : scenario_key_registry()) registry.insert(std::string(k.key));
  for (const TypedKeys& t : motion_types())
    for (const TypedKey& k : t.keys) registry.insert("motion." + std::string(k.name));
  for (const auto& key : registry)
    EXPECT_TRUE(documented.count(key)) << "docs/guide.md's key list lacks `" << key << "`";
  for (const auto& key : documented)
    EXPECT_TRUE(registry.count(key)) << "docs/guide.md lists `" << key << "`, not a key";
}

TEST(KeyRegistry, SuggestKeyFindsTypos) {
  EXPECT_EQ(suggest_key("motor.resistence"), "motor.resistance");
  EXPECT_EQ(suggest_key("input.right.amplitud"), "input.right.amplitude");
  EXPECT_EQ(suggest_key("motion.max_sped"), "motion.max_speed");
  EXPECT_EQ(suggest_key("completely.unrelated.words"), "");
}

TEST(KeyRegistry, SignalLevelsGetAndSet) {
  Signal sig = TrapezoidSignal{12.0, 3.0, 4.0, 3.0, 10.0, 1, 0.5, 0.0};
  EXPECT_EQ(signal_level(sig, "amplitude"), 12.0);
  EXPECT_EQ(signal_level(sig, "offset"), 0.5);
  EXPECT_FALSE(signal_level(sig, "value").has_value());
  EXPECT_TRUE(set_signal_level(sig, "amplitude", 9.0));
  EXPECT_EQ(std::get<TrapezoidSignal>(sig).amplitude, 9.0);
  EXPECT_FALSE(set_signal_level(sig, "height", 1.0));
  Signal c = ConstantSignal{3.0};
  EXPECT_FALSE(set_signal_level(c, "offset", 1.0));
  EXPECT_TRUE(set_signal_level(c, "value", 4.0));
  EXPECT_EQ(std::get<ConstantSignal>(c).value, 4.0);
}

}  // namespace
}  // namespace ddmr
