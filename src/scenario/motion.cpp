// The [motion] table: a velocity profile (trapezoid, speed table, wheel table, or a sequence of
// trapezoidal moves) that the motors follow by speed control. Its keys per type come from the key
// registry (sim/keys.hpp); a table's rows are inline (`points`) or read from a CSV file (`file`).
//
// (collected keys of [motion], the scenario's folder) => (MotionSpec)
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

/// The keys one move of a sequence takes: the trapezoid's, without `type`.
const std::vector<std::string>& move_key_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const std::string& k : typed_key_names(motion_types(), "trapezoid"))
      if (k != "type") n.push_back(k);
    return n;
  }();
  return names;
}

/// A trapezoidal move from its keys: distance (a line, or an arc with radius) or angle (in
/// place), and its timing (duration with accel_fraction, or max_speed with max_accel). `prefix`
/// names the move in messages ("motion", "motion.moves[2]"); `tpos` is where its table starts.
/// Checked by building it alone (its start_time is the rest before it).
TrapezoidRequest trapezoid_request(const SideState& st, const SourcePos& tpos,
                                   const std::string& prefix) {
  auto key = [&](std::string_view name) { return prefix + "." + std::string(name); };
  const double nan = std::nan("");
  // each key's domain comes from the registry (sim/keys.hpp)
  auto number = [&](const Entry& e, std::string_view name) {
    return number_of(e, key(name), find_typed_key(motion_types(), "trapezoid", name)->domain);
  };
  auto optional = [&](std::string_view name) {
    const Entry* e = st.find(name);
    return e ? number(*e, name) : nan;
  };
  TrapezoidRequest q;
  const Entry* dist = st.find("distance");
  const Entry* ang = st.find("angle");
  if ((dist != nullptr) == (ang != nullptr))
    throw InputError(
        dist ? dist->key_pos : tpos, dist ? key("distance") : prefix,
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
    (void)make_trapezoid_motion(q);
  } catch (const std::invalid_argument& e) {
    throw InputError(tpos, prefix, e.what(), "", "",
                     "a trapezoid takes duration and accel_fraction, or max_speed and max_accel");
  }
  return q;
}

/// A single trapezoidal move.
MotionSpec resolve_trapezoid_motion(const SideState& st, const SourcePos& tpos) {
  MotionSpec spec;
  const TrapezoidRequest q = trapezoid_request(st, tpos, "motion");
  spec.profile = make_trapezoid_motion(q);
  spec.trapezoid = q;
  return spec;
}

/// Moves one after another: moves = [{ distance = 2, duration = 4, accel_fraction = 0.25 }, ...],
/// each with the trapezoid's keys; its start_time is the rest before it.
MotionSpec resolve_sequence_motion(const SideState& st, const SourcePos& tpos) {
  const std::string mk = "motion.moves";
  const Entry* me = st.find("moves");
  if (!me)
    throw InputError(tpos, mk, "missing required key",
                     "an array of moves such as [{ distance = 2, duration = 4, accel_fraction = "
                     "0.25 }, { angle = 1.5708, duration = 2, accel_fraction = 0.3 }]");
  const toml::array* a = me->node->as_array();
  if (!a)
    throw InputError(me->value_pos, mk, "must be an array of moves",
                     "an array of tables, each a trapezoidal move", describe(*me->node));
  if (a->empty())
    throw InputError(me->value_pos, mk, "needs at least one move", "1 or more moves", "0");
  MotionSpec spec;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& el = *a->get(i);
    const std::string k = fmt::format("{}[{}]", mk, i);
    const toml::table* t = el.as_table();
    if (!t)
      throw InputError(pos_of(el.source()), k, "must be a table",
                       "a move such as { distance = 2, duration = 4, accel_fraction = 0.25 }",
                       describe(el));
    SideState move;
    move.table_pos = pos_of(t->source());
    for (auto&& [name, node] : *t) {
      const std::string n(name.str());
      if (std::find(move_key_names().begin(), move_key_names().end(), n) ==
          move_key_names().end())
        throw_unknown_key(pos_of(name.source()), k, n, move_key_names());
      move.set(n, Entry{&node, pos_of(name.source()), pos_of(node.source())});
    }
    spec.moves.push_back(trapezoid_request(move, move.table_pos, k));
  }
  try {
    spec.profile = make_sequence_motion(spec.moves);
  } catch (const std::invalid_argument& e) {
    throw InputError(me->value_pos, mk, e.what());
  }
  return spec;
}

/// The rows of a speed or wheel table, inline or from a CSV file, with where each was written:
/// checked (times strictly increasing and >= 0, at least 2 rows) and splined.
struct TableRows {
  std::vector<std::array<double, 3>> rows;
  std::vector<SourcePos> row_pos, time_pos;  ///< each row, and its time
  std::vector<std::string> row_key, time_key;
  SourcePos table_pos;
  std::string table_key;
};

/// The rows of `points = [[t, a, b], ...]`.
TableRows inline_rows(const Entry& pe, const std::string& cols) {
  const std::string pk = "motion.points";
  const toml::array* a = pe.node->as_array();
  if (!a)
    throw InputError(pe.value_pos, pk, "must be an array of rows", cols + " rows",
                     describe(*pe.node));
  TableRows out;
  out.table_pos = pe.value_pos;
  out.table_key = pk;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& el = *a->get(i);
    const std::string k = fmt::format("{}[{}]", pk, i);
    const toml::array* row = el.as_array();
    if (!row || row->size() != 3)
      throw InputError(pos_of(el.source()), k, "must be a row of 3 numbers", cols,
                       row ? fmt::format("an array of {} elements", row->size()) : describe(el));
    std::array<double, 3> v{};
    for (std::size_t j = 0; j < 3; ++j)
      v[j] = number_at(*row->get(j), pos_of(row->get(j)->source()), fmt::format("{}[{}]", k, j),
                       Domain::any);
    out.rows.push_back(v);
    out.row_pos.push_back(pos_of(el.source()));
    out.row_key.push_back(k);
    out.time_pos.push_back(pos_of(row->get(0)->source()));
    out.time_key.push_back(k + "[0]");
  }
  return out;
}

/// The rows of a CSV file whose header names the columns as timeseries.csv does.
TableRows file_rows(const Entry& fe, const fs::path& base, bool speed) {
  std::string display;
  const std::string text = read_table_text(fe, "motion.file", base, display);
  const std::vector<std::string> names =
      speed ? std::vector<std::string>{"time_s", "speed_mps", "yaw_rate_radps"}
            : std::vector<std::string>{"time_s", "wheel_speed_right_radps",
                                       "wheel_speed_left_radps"};
  const std::string header = names[0] + "," + names[1] + "," + names[2];
  TableRows out;
  out.table_pos = SourcePos{display};
  for (const CsvRow& r : parse_csv_rows(text, display, names, header, true)) {
    out.rows.push_back({r.values[0], r.values[1], r.values[2]});
    const SourcePos p{display, r.line, r.columns[0]};
    out.row_pos.push_back(p);
    out.time_pos.push_back(p);
    out.row_key.push_back("time_s");
    out.time_key.push_back("time_s");
  }
  return out;
}

/// A speed or wheel table: rows [time, a, b], strictly increasing times >= 0, at least 2 rows.
MotionSpec resolve_table_motion(const SideState& st, const std::string& type,
                                const SourcePos& tpos, const fs::path& base) {
  const bool speed = type == "speed_table";
  const Entry* pe = st.find("points");
  const Entry* fe = st.find("file");
  if (pe && fe)
    throw InputError(fe->key_pos, "motion.file", "conflicts with motion.points",
                     "exactly one of points or file", "both");
  const std::string cols =
      speed ? "[time, speed, yaw_rate]" : "[time, wheel_speed_right, wheel_speed_left]";
  if (!pe && !fe)
    throw InputError(tpos, "motion.points", "missing required key", "an array of [time, a, b] rows",
                     {}, "or file = \"rows.csv\", a CSV file whose header names the columns");
  const TableRows tr = pe ? inline_rows(*pe, cols) : file_rows(*fe, base, speed);
  MotionSpec spec;
  std::vector<double> t, c1, c2;
  for (std::size_t i = 0; i < tr.rows.size(); ++i) {
    const auto& v = tr.rows[i];
    if (!t.empty() && !(v[0] > t.back()))
      throw InputError(tr.row_pos[i], tr.row_key[i], "time not increasing",
                       "a time > " + num_text(t.back()) + " (times strictly increasing)",
                       num_text(v[0]));
    if (v[0] < 0.0)
      throw InputError(tr.time_pos[i], tr.time_key[i], "must be >= 0", ">= 0", num_text(v[0]));
    t.push_back(v[0]);
    c1.push_back(v[1]);
    c2.push_back(v[2]);
    spec.points.push_back(v);
  }
  if (t.size() < 2)
    throw InputError(tr.table_pos, tr.table_key, "needs at least 2 rows", "2 or more rows",
                     fmt::format("{}", t.size()));
  TableMotion tm;
  tm.columns = speed ? TableColumns::speed_yaw_rate : TableColumns::wheel_speeds;
  tm.first = make_cubic_spline(t, c1);
  tm.second = make_cubic_spline(t, c2);
  spec.profile = tm;
  return spec;
}

}  // namespace

MotionSpec resolve_motion(const SideState& st, const fs::path& base) {
  const std::string mk = "motion";
  SourcePos tpos = st.table_pos;
  const Entry* type_e = st.find("type");
  if (!type_e)
    throw InputError(tpos, "motion.type", "missing required key",
                     "one of \"trapezoid\", \"speed_table\", \"wheel_table\", \"sequence\"");
  const std::string type =
      motion_type_names()[choice_of(*type_e, "motion.type", motion_type_names())];
  if (tpos.line == 0) tpos = type_e->value_pos;
  const std::vector<std::string> allowed = typed_key_names(motion_types(), type);
  for (const auto& [name, e] : st.params) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      throw_unknown_key(e.key_pos, mk, name, allowed);
  }
  if (type == "trapezoid") return resolve_trapezoid_motion(st, tpos);
  if (type == "sequence") return resolve_sequence_motion(st, tpos);
  return resolve_table_motion(st, type, tpos, base);
}

}  // namespace ddmr::scenario_detail
