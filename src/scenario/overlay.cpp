// LayeredScenarioTemplate (scenario/overlay.hpp): pass 1 of loading (collect.cpp) over the robot
// file, then the overlay file without its own keys, then numbered --set flags; pass 2 as
// load_scenario does.
//
// (robot file, overlay tables, numbered --set flags) => (Scenario)
#include "ddmr/scenario/overlay.hpp"

#include <utility>

#include "internal.hpp"

namespace ddmr {

using scenario_detail::collect;
using scenario_detail::Collected;
using scenario_detail::parse_set;
using scenario_detail::resolve_scenario;
using scenario_detail::TemplateData;

namespace {

/// The robot file's pass 1, with the overlay's document walked after it.
struct LayeredData {
  std::shared_ptr<TemplateData> base;
  /// The file the scenario is resolved against: the robot file, else the overlay file (table
  /// files are relative to its folder, and it names the scenario's source).
  std::optional<std::filesystem::path> file;
};

}  // namespace

LayeredScenarioTemplate::LayeredScenarioTemplate(
    const std::optional<std::filesystem::path>& robot_file,
    const std::optional<std::string>& preset_override, const std::string& overlay_text,
    const std::string& overlay_display, const std::vector<std::string>& skip_keys) {
  auto d = std::make_shared<LayeredData>();
  d->base = collect(robot_file, preset_override, {});
  d->file = robot_file ? robot_file : std::optional<std::filesystem::path>(overlay_display);
  toml::table doc = parse_toml_text(overlay_text, overlay_display);
  for (const std::string& k : skip_keys) doc.erase(k);
  d->base->docs.push_back(std::move(doc));
  d->base->collected.walk(d->base->docs.back(), false);
  (void)resolve_scenario(d->base->collected, d->file, d->base->preset_override);
  impl_ = std::move(d);
}

Scenario LayeredScenarioTemplate::resolve(const std::vector<NumberedSet>& sets) const {
  const auto& d = *std::static_pointer_cast<const LayeredData>(impl_);
  if (sets.empty()) return resolve_scenario(d.base->collected, d.file, d.base->preset_override);
  Collected c = d.base->collected;
  std::deque<toml::table> docs;
  for (const NumberedSet& s : sets) {
    docs.push_back(parse_set(s.text, s.number));
    c.walk(docs.back(), true);
  }
  return resolve_scenario(c, d.file, d.base->preset_override);
}

std::optional<SourcePos> LayeredScenarioTemplate::locate(const std::string& key) const {
  const auto& d = *std::static_pointer_cast<const LayeredData>(impl_);
  if (const scenario_detail::Entry* e = d.base->collected.find(key)) return e->value_pos;
  return std::nullopt;
}

}  // namespace ddmr
