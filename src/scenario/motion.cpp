// The [motion] table: a velocity profile (trapezoid, speed table or wheel table) that the motors
// follow by speed control. Its keys per type come from the key registry (sim/keys.hpp).
//
// (collected keys of [motion]) => (MotionSpec)
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

using text::num_text;

namespace {

/// The motion types' names, in documentation order (sim/keys.hpp).
const std::vector<std::string>& motion_type_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TypedKeys& t : motion_types()) n.emplace_back(t.type);
    return n;
  }();
  return names;
}

/// A trapezoidal move: distance (a line, or an arc with radius) or angle (in place), and its
/// timing (duration with accel_fraction, or max_speed with max_accel).
MotionSpec resolve_trapezoid_motion(const SideState& st, const SourcePos& tpos) {
  const std::string mk = "motion";
  auto key = [&](std::string_view name) { return mk + "." + std::string(name); };
  const double nan = std::nan("");
  // each key's domain comes from the registry (sim/keys.hpp)
  auto number = [&](const Entry& e, std::string_view name) {
    return number_of(e, key(name), find_typed_key(motion_types(), "trapezoid", name)->domain);
  };
  auto optional = [&](std::string_view name) {
    const Entry* e = st.find(name);
    return e ? number(*e, name) : nan;
  };
  MotionSpec spec;
  TrapezoidRequest q;
  const Entry* dist = st.find("distance");
  const Entry* ang = st.find("angle");
  if ((dist != nullptr) == (ang != nullptr))
    throw InputError(
        dist ? dist->key_pos : tpos, dist ? key("distance") : mk,
        dist ? "give distance or angle, not both" : "missing required key",
        "distance (m) for a straight line or an arc, or angle (rad) to rotate in place");
  if (ang) {
    q.path = PathKind::rotate;
    q.target = number(*ang, "angle");
    if (const Entry* rad = st.find("radius"))
      throw InputError(rad->key_pos, key("radius"), "only allowed with distance (an arc)",
                       "no radius with angle");
  } else {
    q.target = number(*dist, "distance");
    if (const Entry* rad = st.find("radius")) {
      q.path = PathKind::arc;
      q.radius = number(*rad, "radius");
    }
  }
  q.duration = optional("duration");
  q.accel_fraction = optional("accel_fraction");
  q.max_speed = optional("max_speed");
  q.max_accel = optional("max_accel");
  q.start_time = st.find("start_time") ? number(*st.find("start_time"), "start_time") : 0.0;
  try {
    spec.profile = make_trapezoid_motion(q);
  } catch (const std::invalid_argument& e) {
    throw InputError(tpos, mk, e.what(), "", "",
                     "a trapezoid takes duration and accel_fraction, or max_speed and max_accel");
  }
  spec.trapezoid = q;
  return spec;
}

/// A speed or wheel table: rows [time, a, b], strictly increasing times, at least 2 rows.
MotionSpec resolve_table_motion(const SideState& st, const std::string& type,
                                const SourcePos& tpos) {
  auto key = [&](std::string_view name) { return "motion." + std::string(name); };
  MotionSpec spec;
  // tables: points = [[t, a, b], ...], strictly increasing t, at least 2 rows
  const Entry* pe = st.find("points");
  if (!pe)
    throw InputError(tpos, key("points"), "missing required key", "an array of [time, a, b] rows");
  const toml::array* a = pe->node->as_array();
  const std::string cols = type == "speed_table" ? "[time, speed, yaw_rate]"
                                                 : "[time, wheel_speed_right, wheel_speed_left]";
  if (!a)
    throw InputError(pe->value_pos, key("points"), "must be an array of rows", cols + " rows",
                     describe(*pe->node));
  std::vector<double> t, c1, c2;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& el = *a->get(i);
    const std::string k = fmt::format("{}[{}]", key("points"), i);
    const toml::array* row = el.as_array();
    if (!row || row->size() != 3)
      throw InputError(pos_of(el.source()), k, "must be a row of 3 numbers", cols,
                       row ? fmt::format("an array of {} elements", row->size()) : describe(el));
    std::array<double, 3> v{};
    for (std::size_t j = 0; j < 3; ++j)
      v[j] = number_at(*row->get(j), pos_of(row->get(j)->source()), fmt::format("{}[{}]", k, j),
                       Domain::any);
    if (!t.empty() && !(v[0] > t.back()))
      throw InputError(pos_of(el.source()), k, "time not increasing",
                       "a time > " + num_text(t.back()) + " (times strictly increasing)",
                       num_text(v[0]));
    if (v[0] < 0.0)
      throw InputError(pos_of(row->get(0)->source()), k + "[0]", "must be >= 0", ">= 0",
                       num_text(v[0]));
    t.push_back(v[0]);
    c1.push_back(v[1]);
    c2.push_back(v[2]);
    spec.points.push_back(v);
  }
  if (t.size() < 2)
    throw InputError(pe->value_pos, key("points"), "needs at least 2 rows", "2 or more rows",
                     fmt::format("{}", t.size()));
  TableMotion tm;
  tm.columns = type == "speed_table" ? TableColumns::speed_yaw_rate : TableColumns::wheel_speeds;
  tm.first = make_cubic_spline(t, c1);
  tm.second = make_cubic_spline(t, c2);
  spec.profile = tm;
  return spec;
}

}  // namespace

MotionSpec resolve_motion(const SideState& st) {
  const std::string mk = "motion";
  SourcePos tpos = st.table_pos;
  const Entry* type_e = st.find("type");
  if (!type_e)
    throw InputError(tpos, "motion.type", "missing required key",
                     "one of \"trapezoid\", \"speed_table\", \"wheel_table\"");
  const std::string type =
      motion_type_names()[choice_of(*type_e, "motion.type", motion_type_names())];
  if (tpos.line == 0) tpos = type_e->value_pos;
  const std::vector<std::string> allowed = typed_key_names(motion_types(), type);
  for (const auto& [name, e] : st.params) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      throw_unknown_key(e.key_pos, mk, name, allowed);
  }
  return type == "trapezoid" ? resolve_trapezoid_motion(st, tpos)
                             : resolve_table_motion(st, type, tpos);
}

}  // namespace ddmr::scenario_detail
