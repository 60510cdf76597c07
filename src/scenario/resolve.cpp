// Pass 2 of loading: starting from default_scenario(preset), every collected key is converted and
// checked against its domain (the registry's, sim/keys.hpp), the signals and the motion profile
// are built (table files are read here), and the rules joining several keys are checked
// (sim/validate.hpp) with the position of the key they name.
//
// (collected entries) => (Scenario)
#include <fmt/format.h>

#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/sim/validate.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

using text::closest;
using text::in_quotes;
using text::join;
using text::num_text;

namespace {

/// The preset: --preset, else the `preset` key, else the first preset.
const Preset& resolve_preset(const Collected& c,
                             const std::optional<std::string>& preset_override) {
  std::vector<std::string> names;
  for (const auto& p : presets()) names.push_back(p.name);
  std::vector<std::string> quoted_names;
  for (const auto& n : names) quoted_names.push_back(in_quotes(n));
  if (preset_override) {
    const Preset* preset = find_preset(*preset_override);
    if (!preset) {
      const std::string guess = closest(*preset_override, names);
      throw InputError(SourcePos{"--preset"}, "", "unknown preset",
                       "one of " + join(quoted_names, ", "), in_quotes(*preset_override),
                       guess.empty() ? std::string() : "did you mean " + in_quotes(guess) + "?");
    }
    return *preset;
  }
  if (const Entry* e = c.find("preset"))
    return presets()[choice_of(*e, "preset", names, "unknown preset")];
  return presets().front();
}

/// Sets one registry key on `s` from its collected entry, if it was given (signals always: a
/// side starts as the preset's signal).
void resolve_key(const ScenarioKey& k, const Collected& c, const fs::path& base, Scenario& s) {
  const std::string key(k.key);
  if (k.kind == KeyKind::signal) {
    const bool right = key == "input.right";
    (right ? s.input_right : s.input_left) = resolve_signal(key, right ? c.right : c.left, base);
    return;
  }
  if (k.key.substr(0, k.key.find('.')) == "battery") return;  // read as a whole: resolve_battery
  if (k.kind == KeyKind::inline_table) return;  // motor.datasheet, read whole: resolve_datasheet
  const Entry* e = c.find(key);
  if (e == nullptr) return;
  if (k.kind == KeyKind::boolean) {
    k.set_choice(s, bool_of(*e, key) ? 1 : 0);
  } else if (k.kind == KeyKind::choice) {
    k.set_choice(s, choice_of(*e, key, k.choices));
  } else {
    k.set(s, number_of(*e, key, k.domain));
  }
}

/// The [motion] table, if given: its profile, and the duration it implies when none is given.
void resolve_motion_table(const Collected& c, const fs::path& base, Scenario& s) {
  if (!c.motion_given) return;
  if (c.input_given) {
    throw InputError(*c.motion_given, "motion", "cannot be given together with input",
                     "either [input] (motor voltages) or [motion] (a velocity profile)", "both",
                     "a motion scenario drives the motors by speed control");
  }
  s.motion = resolve_motion(c.motion, base);
  const double end = motion_end_time(s.motion->profile);
  const Entry* d = c.find("simulation.duration");
  if (d == nullptr) {
    s.simulation.duration = end;  // the duration follows the motion
  } else if (s.simulation.duration < end) {
    // a run that stops before the motion's end would measure a move it never finished
    throw InputError(d->value_pos, "simulation.duration", "shorter than the motion",
                     fmt::format("a duration >= {} s, the end of the [motion] profile", num_text(end)),
                     num_text(s.simulation.duration) + " s",
                     "omit simulation.duration to run until the motion's end");
  }
}

/// The error for a broken cross-key rule, at the position of the key that caused it.
/// `duration_before_motion`: the duration before a [motion] profile set it.
[[noreturn]] void throw_issue(ValidationIssue i, const Collected& c,
                              const std::optional<fs::path>& file, double duration_before_motion,
                              double output_interval) {
  auto value_pos = [&](const std::string& key) {
    const Entry* e = c.find(key);
    return e ? e->value_pos : SourcePos{};
  };
  SourcePos where;
  switch (i.rule) {
    case ValidationRule::side_mass_needs_per_wheel: {
      const Entry* e = c.find(i.key);
      if (e) where = e->key_pos;
      break;
    }
    case ValidationRule::output_rows:
      if (c.motion_given && !c.find("simulation.duration") &&
          duration_before_motion / output_interval <= 1e8) {
        // the rows come from the profile's own duration
        i.key = "motion";
        i.problem = "too many output rows for the profile's duration";
        where = c.motion.table_pos;
      } else {
        if (!c.find(i.key)) i.key = "simulation.duration";  // the duration made the rows
        where = value_pos(i.key);
      }
      break;
    case ValidationRule::electrical_time_constant:
    case ValidationRule::dopri5_step_budget:
    case ValidationRule::static_below_coulomb:
    case ValidationRule::follower:
      where = value_pos(i.key);
      break;
    case ValidationRule::trapezoid_periods: {
      const SideState& st = i.key.rfind("input.right", 0) == 0 ? c.right : c.left;
      const Entry* e = st.find("period");
      where = e ? e->value_pos : st.table_pos;
      break;
    }
    case ValidationRule::battery:  // resolve_battery has checked it with positions already
      where = c.battery_given ? *c.battery_given : SourcePos{};
      break;
    case ValidationRule::drive_inertia:
      where = SourcePos{file ? file->string() : std::string("--set"), 0, 0};
      break;
  }
  throw InputError(where, i.key, i.problem, i.expected, i.got, i.hint);
}

}  // namespace

Scenario resolve_scenario(const Collected& c, const std::optional<fs::path>& file,
                          const std::optional<std::string>& preset_override) {
  Scenario s = default_scenario(resolve_preset(c, preset_override));
  s.source = file ? file->string() : std::string();
  const fs::path base = file ? file->parent_path() : fs::path();
  for (const ScenarioKey& k : scenario_key_registry()) resolve_key(k, c, base, s);
  resolve_datasheet(c, s);
  s.battery = resolve_battery(c);
  const double duration_before_motion = s.simulation.duration;
  resolve_motion_table(c, base, s);
  if (auto issue = validate_scenario(s))
    throw_issue(std::move(*issue), c, file, duration_before_motion, s.simulation.output_interval);
  return s;
}

}  // namespace ddmr::scenario_detail
