// The TOML writer: a resolved scenario as the TOML that load_scenario reads back to the same
// values, every key from the registry (sim/keys.hpp) with its documentation line. A derived key
// that was not given (the inertias, the side mass, the gains, the duration) is written as a
// comment showing its value and its derivation, so that editing a mass or the motion changes it.
//
// (Scenario) => (TOML text)
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <variant>

#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

/// Writes "key = value" with its comment aligned at column 31 (or two blanks after the value).
void write_line(std::string& out, std::string_view key, const std::string& value,
                std::string_view comment) {
  std::string kv = fmt::format("{} = {}", key, value);
  if (!comment.empty()) {
    kv.resize(std::max<std::size_t>(30, kv.size() + 2), ' ');
    kv += "# ";
    kv += comment;
  }
  out += kv + "\n";
}

namespace {

/// The [section] of `s` with the registry's keys that this scenario writes; nothing when none is.
void write_section(std::string& out, const KeySection& sec, const Scenario& s) {
  std::string body;
  for (const ScenarioKey& k : scenario_key_registry()) {
    const auto dot = k.key.find('.');
    if (k.key.substr(0, dot) != sec.name || (k.written && !k.written(s))) continue;
    const std::string_view name = k.key.substr(dot + 1);
    if (k.kind == KeyKind::inline_table) {
      write_line(body, name, datasheet_toml(*s.robot.motor_datasheet), k.doc);
    } else if (k.kind == KeyKind::boolean) {
      write_line(body, name, k.choices[k.get_choice(s)], k.doc);
    } else if (k.kind == KeyKind::choice) {
      write_line(body, name, toml_quote(k.choices[k.get_choice(s)]), k.doc);
    } else if (k.given && !k.given(s)) {
      // a derived value is shown, never written back as an input: it follows the keys it comes
      // from when they are edited
      write_line(body, "# " + std::string(name), toml_float(k.get(s)), k.doc);
      body += "#   derived: " + std::string(k.derivation) + "; give a value to set it\n";
    } else {
      write_line(body, name, toml_float(k.get(s)), k.doc);
    }
  }
  if (body.empty()) return;
  out += "\n[" + std::string(sec.name) + "]";
  if (!sec.comment.empty()) out += "  # " + std::string(sec.comment);
  out += "\n" + body;
}

/// The [motion] table of a motion scenario. A path follower's plan (a mission's) is no [motion]
/// table: it is written as a comment only, and the section that builds it writes its own keys.
void write_motion(std::string& out, const MotionSpec& m) {
  if (std::holds_alternative<FollowerMotion>(m.profile)) {
    out += "\n# [motion]: none; a path follower drives a planned path (docs/followers.md), which\n";
    out += "# a [motion] table cannot express\n";
    return;
  }
  auto line = [&](std::string_view key, const std::string& value, std::string_view comment) {
    write_line(out, key, value, comment);
  };
  auto num = [&](std::string_view key, double v, std::string_view comment) {
    line(key, toml_float(v), comment);
  };
  out += "\n[motion]  # velocity profile, driven by speed control (instead of [input])\n";
  if (const auto& q = m.trapezoid) {
    line("type", "\"trapezoid\"", {});
    if (q->path == PathKind::rotate) {
      num("angle", q->target, "rad, heading change in place");
    } else {
      num("distance", q->target, "m, along the path");
      if (q->path == PathKind::arc) num("radius", q->radius, "m, > 0 turns left");
    }
    auto opt = [&](std::string_view k, double v, std::string_view comment) {
      if (!std::isnan(v)) num(k, v, comment);
    };
    opt("duration", q->duration, "s");
    opt("accel_fraction", q->accel_fraction, "of the duration, (0, 0.5]");
    opt("max_speed", q->max_speed, "m/s or rad/s");
    opt("max_accel", q->max_accel, "m/s^2 or rad/s^2");
    num("start_time", q->start_time, "s");
    return;
  }
  if (std::holds_alternative<SequenceMotion>(m.profile)) {
    line("type", "\"sequence\"", "moves one after another, each from rest to rest");
    out += "# each move: distance (m, radius for an arc) or angle (rad), duration (s) with\n";
    out += "# accel_fraction, or max_speed with max_accel; start_time = the rest before it (s)\n";
    out += "moves = [\n";
    for (const TrapezoidRequest& q : m.moves) {
      std::string t = "  { ";
      auto add = [&](std::string_view k, double v) {
        if (std::isnan(v)) return;
        if (t.size() > 4) t += ", ";
        t += fmt::format("{} = {}", k, toml_float(v));
      };
      add(q.path == PathKind::rotate ? "angle" : "distance", q.target);
      if (q.path == PathKind::arc) add("radius", q.radius);
      add("duration", q.duration);
      add("accel_fraction", q.accel_fraction);
      add("max_speed", q.max_speed);
      add("max_accel", q.max_accel);
      add("start_time", q.start_time);
      out += t + " },\n";
    }
    out += "]\n";
    return;
  }
  const auto& tab = std::get<TableMotion>(m.profile);
  const bool speed = tab.columns == TableColumns::speed_yaw_rate;
  line("type", speed ? "\"speed_table\"" : "\"wheel_table\"",
       speed ? "rows [t s, speed m/s, yaw rate rad/s]" : "rows [t s, w_R rad/s, w_L rad/s]");
  std::string pts = "[";
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& row = m.points[i];
    pts += fmt::format("{}[{}, {}, {}]", i ? ", " : "", toml_float(row[0]), toml_float(row[1]),
                       toml_float(row[2]));
  }
  line("points", pts + "]", {});
}

/// The [input] section: each side's signal as an inline table.
void write_inputs(std::string& out, const Scenario& s) {
  for (const KeySection& sec : scenario_sections()) {
    if (sec.name == "input") out += "\n[input]  # " + std::string(sec.comment) + "\n";
  }
  for (const auto& [side, sig] :
       {std::pair{"right", &s.input_right}, std::pair{"left", &s.input_left}}) {
    std::string t = "{ ";
    bool first = true;
    for (const auto& [k, v] : signal_params(*sig, false)) {
      if (!first) t += ", ";
      first = false;
      t += k + " = " + param_text(v);
    }
    write_line(out, side, t + " }", {});
  }
}

}  // namespace

}  // namespace ddmr::scenario_detail

namespace ddmr {

std::string scenario_to_toml(const Scenario& s) {
  using namespace scenario_detail;
  std::string out;
  out += "# ddmr scenario, fully resolved (SI units). Derived values are comments showing their\n";
  out += "# value: they follow the keys they come from; give a value to set one.\n";
  out +=
      "# Edit any value and run it with `ddmr simulate FILE`; docs/scenario.md lists every key.\n";
  if (!s.source.empty()) out += "# Resolved from " + text::printable(s.source) + "\n";
  out += "\n";
  write_line(out, "preset", toml_quote(s.preset), "robot the values below started from");
  // the sections in registry order; the inputs (or the motion that replaces them) come last
  for (const KeySection& sec : scenario_sections()) {
    if (sec.name == "battery") {
      write_battery(out, s);
    } else if (sec.name != "input") {
      write_section(out, sec, s);
    }
  }
  if (s.motion) {
    write_motion(out, *s.motion);
  } else {
    write_inputs(out, s);
  }
  return out;
}

}  // namespace ddmr
