// The scenario file's schema, from the key registry (sim/keys.hpp): the keys of each [section],
// the top-level keys, scenario_keys(), and NumericOverride (a sweep's fast path).
#include <map>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/sim/validate.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

const std::vector<std::string>* section_keys(std::string_view section) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> all = [] {
    std::map<std::string, std::vector<std::string>, std::less<>> m;
    for (const KeySection& s : scenario_sections())
      m.emplace(std::string(s.name), section_key_names(s.name));
    return m;
  }();
  const auto it = all.find(section);
  return it == all.end() ? nullptr : &it->second;
}

const std::vector<std::string>& top_level_keys() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> v = {"preset"};
    for (const KeySection& s : scenario_sections()) v.emplace_back(s.name);
    v.emplace_back("motion");
    return v;
  }();
  return k;
}

namespace {

/// A key NumericOverride can set: a registry number key, or a signal level of one side.
struct NumericField {
  std::string key;
  const ScenarioKey* registry = nullptr;  ///< the registry entry; nullptr for a signal level
  bool right = false;                     ///< for a signal level: the side
  std::string level;                      ///< for a signal level: value, height, amplitude, offset
};

/// Every numeric field, the registry's number keys first, then the signal levels.
const std::vector<NumericField>& numeric_fields() {
  static const std::vector<NumericField> f = [] {
    std::vector<NumericField> v;
    for (const ScenarioKey& k : scenario_key_registry()) {
      if (k.kind == KeyKind::number || k.kind == KeyKind::optional_number)
        v.push_back({std::string(k.key), &k, false, {}});
    }
    for (const bool right : {true, false}) {
      for (const std::string& level : signal_level_names())
        v.push_back(
            {std::string(right ? "input.right." : "input.left.") + level, nullptr, right, level});
    }
    return v;
  }();
  return f;
}

}  // namespace

}  // namespace ddmr::scenario_detail

namespace ddmr {

using scenario_detail::numeric_fields;

std::optional<NumericOverride> NumericOverride::find(std::string_view key) {
  const auto& f = numeric_fields();
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (key == f[i].key) return NumericOverride(i);
  }
  return std::nullopt;
}

const char* NumericOverride::key() const { return numeric_fields()[index_].key.c_str(); }

void NumericOverride::apply(Scenario& s, double value) const {
  const auto& f = numeric_fields()[index_];
  if (f.registry == nullptr) {
    scenario_detail::check_domain(value, KeyDomain::any, SourcePos{}, f.key);
    Signal& sig = f.right ? s.input_right : s.input_left;
    if (!set_signal_level(sig, f.level, value))
      throw InputError(SourcePos{}, f.key, "unknown key for this signal type");
    return;
  }
  scenario_detail::check_domain(value, f.registry->domain, SourcePos{}, f.key);
  f.registry->set(s, value);
}

void check_scenario_limits(const Scenario& s) {
  if (const auto issue = validate_scenario(s))
    throw InputError(SourcePos{}, issue->key, issue->problem, issue->expected, issue->got,
                     issue->hint);
}

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"preset"};
    for (const ScenarioKey& key : scenario_key_registry()) k.emplace_back(key.key);
    k.push_back("motion");
    return k;
  }();
  return keys;
}

}  // namespace ddmr
