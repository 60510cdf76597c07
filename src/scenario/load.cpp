// Scenario files: TOML in, TOML out (docs/scenario.md is the user-facing reference).
//
// Reading happens in two passes (the files of src/scenario/ are listed in internal.hpp):
//   1. collect (collect.cpp): the file and then each --set are parsed to TOML and walked against
//      the schema; the last node seen for each key is kept, with its source position.
//   2. resolve (resolve.cpp): starting from default_scenario(preset), every collected key is
//      converted and checked against its domain, the signals are built, and the rules joining
//      several keys are checked (sim/validate.hpp).
// Every problem is an InputError pointing at the node that caused it.
//
// (file, preset, --set flags) => (Scenario)
#include <memory>
#include <utility>

#include "internal.hpp"

namespace ddmr {

using scenario_detail::collect;
using scenario_detail::Collected;
using scenario_detail::parse_set;
using scenario_detail::resolve_scenario;
using scenario_detail::TemplateData;

ScenarioTemplate::ScenarioTemplate(const std::optional<std::filesystem::path>& file,
                                   const std::optional<std::string>& preset_override,
                                   const std::vector<std::string>& base_sets) {
  auto impl = collect(file, preset_override, base_sets);
  // validate now, so that a bad base is reported once, before any variation
  (void)resolve_scenario(impl->collected, file, preset_override);
  impl_ = std::move(impl);
}

Scenario ScenarioTemplate::resolve(const std::vector<std::string>& sets) const {
  const auto& d = *std::static_pointer_cast<const TemplateData>(impl_);
  if (sets.empty()) return resolve_scenario(d.collected, d.file, d.preset_override);
  Collected c = d.collected;
  std::deque<toml::table> docs;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    docs.push_back(parse_set(sets[i], d.sets + i + 1));
    c.walk(docs.back(), true);
  }
  return resolve_scenario(c, d.file, d.preset_override);
}

Scenario load_scenario(const std::optional<std::filesystem::path>& file,
                       const std::optional<std::string>& preset_override,
                       const std::vector<std::string>& sets) {
  const auto data = collect(file, preset_override, sets);
  return resolve_scenario(data->collected, file, preset_override);
}

Scenario load_scenario_text(const std::string& text, const std::string& display,
                            const std::optional<std::string>& preset_override,
                            const std::vector<std::string>& sets) {
  const std::optional<std::filesystem::path> file{display};
  const auto data = collect(file, preset_override, sets, &text);
  return resolve_scenario(data->collected, file, preset_override);
}

}  // namespace ddmr
