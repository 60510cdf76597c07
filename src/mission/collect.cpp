// Pass 1 of loading a mission: the file and its mission --set flags walked against the mission's
// keys; unknown keys fail here with a did-you-mean hint, and the last node of each key is kept
// with its position. The robot's sections are left to the scenario layer (scenario/overlay.hpp).
//
// (mission file document, --set flags) => (last entry of each mission key)
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <utility>
#include <vector>

#include "collect.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "ddmr/sim/keys.hpp"

namespace ddmr::mission_detail {

using text::closest;
using text::in_quotes;
using text::join;
using text::num_text;
using text::printable;

const std::vector<std::string>& mission_top_keys() {
  static const std::vector<std::string> k = {"robot", "repeat", "until", "limits", "follower",
                                             "leg"};
  return k;
}

const std::vector<std::string>& limit_keys() {
  static const std::vector<std::string> k = {
      "max_speed",         "max_accel",          "max_decel",         "max_yaw_rate",
      "max_lateral_accel", "max_jerk",           "turn_max_yaw_rate", "turn_max_yaw_accel",
      "turn_max_yaw_jerk", "corner_radius"};
  return k;
}

const std::vector<std::string>& follower_keys() {
  static const std::vector<std::string> k = {
      "type",
      "lookahead_dist",
      "min_lookahead_dist",
      "max_lookahead_dist",
      "lookahead_time",
      "use_velocity_scaled_lookahead_dist",
      "use_regulated_linear_velocity_scaling",
      "regulated_linear_scaling_min_radius",
      "regulated_linear_scaling_min_speed",
      "use_rotate_to_heading",
      "rotate_to_heading_angular_vel",
      "rotate_to_heading_min_angle",
      "approach_velocity_scaling_dist",
      "min_approach_linear_velocity",
      "turn_heading_gain",
      "progress_time_constant",
      "controller_frequency",
      "b",
      "zeta"};
  return k;
}

const std::vector<std::string>& leg_keys() {
  static const std::vector<std::string> k = {"name",   "waypoints", "segments", "path_file",
                                             "payload_mass", "dwell", "duration", "follower"};
  return k;
}

SourcePos pos_of(const toml::source_region& r) {
  SourcePos p;
  if (r.path) p.file = *r.path;
  p.line = r.begin.line;
  p.column = r.begin.column;
  return p;
}

std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string " + in_quotes(n.as_string()->get());
    case toml::node_type::integer: return fmt::format("{}", n.as_integer()->get());
    case toml::node_type::floating_point: return num_text(n.as_floating_point()->get());
    case toml::node_type::boolean: return n.as_boolean()->get() ? "a boolean true" : "a boolean false";
    case toml::node_type::array: return n.as_array()->empty() ? "an empty array" : "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

void throw_unknown(const SourcePos& where, const std::string& key, std::string_view name,
                   const std::vector<std::string>& valid, const std::string& prefix) {
  const std::string guess = closest(name, valid);
  if (!guess.empty())
    throw InputError(where, key, "unknown key", {}, {},
                     "did you mean " + (prefix.empty() ? guess : prefix + "." + guess) + "?");
  throw InputError(where, key, "unknown key", "one of " + join(valid, ", "));
}

namespace {

/// A table's entries in source order (toml++ keeps them sorted by name).
std::vector<std::pair<const toml::key*, const toml::node*>> in_source_order(const toml::table& t) {
  std::vector<std::pair<const toml::key*, const toml::node*>> v;
  for (auto&& [k, n] : t) v.emplace_back(&k, &n);
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.first->source().begin;
    const auto& pb = b.first->source().begin;
    return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
  });
  return v;
}

Entry make_entry(const toml::key& k, const toml::node& n) {
  return Entry{&n, pos_of(k.source()), pos_of(n.source())};
}

/// The names of the robot's sections a mission file may hold inline.
const std::vector<std::string>& robot_sections() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v;
    for (const KeySection& k : scenario_sections())
      if (k.name != "input") v.emplace_back(k.name);
    return v;
  }();
  return s;
}

/// Every top-level name a mission file accepts, for did-you-mean.
const std::vector<std::string>& all_top_names() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v = mission_top_keys();
    v.emplace_back("preset");
    for (const std::string& r : robot_sections()) v.push_back(r);
    return v;
  }();
  return s;
}

const toml::table& table_of(const toml::node& n, const std::string& key, const SourcePos& where) {
  const toml::table* t = n.as_table();
  if (!t) throw InputError(where, key, "must be a table", "a table", describe(n));
  return *t;
}

/// A table's keys into `into`, each checked to be one of `valid`.
void walk_keys(const toml::table& t, const std::string& prefix, const std::vector<std::string>& valid,
               EntryMap& into, const std::string& hint_prefix) {
  for (const auto& [k, n] : in_source_order(t)) {
    const std::string name(k->str());
    if (std::find(valid.begin(), valid.end(), name) == valid.end())
      throw_unknown(pos_of(k->source()), prefix + "." + printable(name), name, valid, hint_prefix);
    into[name] = make_entry(*k, *n);
  }
}

std::vector<std::string> leg_all_keys() {
  std::vector<std::string> v = leg_keys();
  for (const std::string& k : limit_keys()) v.push_back(k);
  return v;
}

void walk_leg(const toml::table& t, std::size_t index, LegEntries& leg) {
  const std::string prefix = fmt::format("leg[{}]", index);
  static const std::vector<std::string> valid = leg_all_keys();
  for (const auto& [k, n] : in_source_order(t)) {
    const std::string name(k->str());
    if (std::find(valid.begin(), valid.end(), name) == valid.end())
      throw_unknown(pos_of(k->source()), prefix + "." + printable(name), name, valid, prefix);
    if (name == "follower") {
      walk_keys(table_of(*n, prefix + ".follower", pos_of(n->source())), prefix + ".follower",
                follower_keys(), leg.follower, prefix + ".follower");
    } else {
      leg.keys[name] = make_entry(*k, *n);
    }
  }
}

}  // namespace

void walk_file(const toml::table& root, Collected& c) {
  for (const auto& [k, n] : in_source_order(root)) {
    const std::string name(k->str());
    const SourcePos kp = pos_of(k->source());
    if (name == "motion" || name == "input") {
      throw InputError(kp, name, "not a key of a mission file",
                       "the motion given by the legs ([[leg]] with waypoints, segments or "
                       "path_file)",
                       "[" + name + "]", "a mission drives its legs by a path follower");
    }
    if (name == "leg") {
      const toml::array* a = n->as_array();
      if (!a || !a->is_array_of_tables())
        throw InputError(pos_of(n->source()), "leg", "must be an array of tables",
                         "[[leg]] entries", describe(*n));
      c.legs_given = kp;
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table& t = *a->get(i)->as_table();
        LegEntries leg;
        leg.where = pos_of(t.source());
        if (leg.where.line == 0) leg.where = kp;
        walk_leg(t, i, leg);
        c.legs.push_back(std::move(leg));
      }
      continue;
    }
    if (name == "limits") {
      walk_keys(table_of(*n, name, pos_of(n->source())), "limits", limit_keys(), c.limits, "limits");
      continue;
    }
    if (name == "follower") {
      walk_keys(table_of(*n, name, pos_of(n->source())), "follower", follower_keys(), c.follower,
                "follower");
      continue;
    }
    if (name == "robot" || name == "repeat" || name == "until") {
      c.top[name] = make_entry(*k, *n);
      continue;
    }
    if (name == "preset") continue;  // the scenario layer reads it
    const auto& rs = robot_sections();
    if (std::find(rs.begin(), rs.end(), name) == rs.end())
      throw_unknown(kp, printable(name), name, all_top_names(), "");
    if (name == "simulation") {
      if (const toml::table* t = n->as_table(); t && t->get("duration")) {
        const toml::node* d = t->get("duration");
        throw InputError(pos_of(d->source()), "simulation.duration", "not a key of a mission file",
                         "each leg's duration: its plan's plus its dwell", describe(*d),
                         "give a leg's duration (its motion's) or its dwell");
      }
    }
    // the robot's section: read by the scenario layer, with its own checks
  }
}

bool is_mission_set(std::string_view arg) {
  const std::string_view key = text::trim(arg.substr(0, arg.find('=')));
  const std::string_view head = key.substr(0, key.find_first_of(".["));
  const auto& m = mission_top_keys();
  return std::find(m.begin(), m.end(), text::trim(head)) != m.end();
}

namespace {

[[noreturn]] void bad_set_key(const std::string& where, const std::string& key,
                              const std::string& problem, const std::string& expected) {
  throw InputError(SourcePos{where, 1, 1}, printable(key), problem, expected);
}

/// The value of "KEY=VALUE" as a TOML node whose positions are the argument's columns: the key
/// is replaced by a bare key of the same length, so the value stays where it was written.
toml::table parse_value(const std::string& arg, std::size_t eq, const std::string& where) {
  std::string text = std::string(eq, 'k') + arg.substr(eq);
  if (std::optional<toml::table> doc = try_parse_toml_text(text, where)) return std::move(*doc);
  // Not a TOML value: a bare string (until=cutoff, follower.type=ideal).
  const std::string_view value = text::trim(std::string_view(arg).substr(eq + 1));
  text = std::string(eq, 'k') + "=" + text::toml_quote(value);
  return parse_toml_text(text, where);
}

}  // namespace

void walk_set(const std::string& arg, std::size_t n, std::deque<toml::table>& docs, Collected& c) {
  const std::string where = fmt::format("--set #{}", n);
  const auto eq = arg.find('=');
  if (eq == std::string::npos)
    throw InputError(SourcePos{where}, "", "must be KEY=VALUE",
                     "KEY=VALUE such as limits.max_speed=0.4", in_quotes(arg));
  docs.push_back(parse_value(arg, eq, where));
  const toml::table& doc = docs.back();
  if (doc.size() != 1)
    throw InputError(SourcePos{where, 1, 1}, "", "must be a single KEY=VALUE", "KEY=VALUE",
                     in_quotes(arg));
  const toml::node& value = doc.cbegin()->second;
  const std::string key(text::trim(std::string_view(arg).substr(0, eq)));
  const auto lead = arg.find_first_not_of(" \t");
  const SourcePos key_pos{where, 1, static_cast<std::uint32_t>(lead == std::string::npos ? 1 : lead + 1)};
  const Entry e{&value, key_pos, pos_of(value.source())};
  // split "a.b" and "leg[N].rest"
  const auto dot = key.find('.');
  const std::string head = key.substr(0, dot);
  const std::string rest = dot == std::string::npos ? std::string() : key.substr(dot + 1);
  if (head == "robot" || head == "repeat" || head == "until") {
    if (!rest.empty()) throw_unknown(key_pos, printable(key), key, mission_top_keys(), "");
    if (head == "robot")
      throw InputError(key_pos, "robot", "cannot be set on the command line",
                       "robot = \"FILE\" in the mission file", {},
                       "set the robot's keys instead (motor.resistance=0.8)");
    c.top[head] = e;
    return;
  }
  if (head == "limits" || head == "follower") {
    const auto& valid = head == "limits" ? limit_keys() : follower_keys();
    if (std::find(valid.begin(), valid.end(), rest) == valid.end())
      throw_unknown(key_pos, printable(key), rest, valid, head);
    (head == "limits" ? c.limits : c.follower)[rest] = e;
    return;
  }
  // leg[N].key or leg[N].follower.key
  std::size_t index = 0;
  const auto close = head.find(']');
  bool ok = head.rfind("leg[", 0) == 0 && close == head.size() - 1 && close > 4 && !c.legs.empty();
  if (ok) {
    const std::string digits = head.substr(4, close - 4);
    ok = digits.size() < 6 && std::all_of(digits.begin(), digits.end(),
                                          [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    if (ok) index = std::stoul(digits);
  }
  if (!ok || rest.empty())
    bad_set_key(where, key, "unknown key", "leg[N].KEY with N the leg's index, from 0");
  if (index >= c.legs.size())
    throw InputError(key_pos, printable(key), "no such leg",
                     fmt::format("a leg index from 0 to {}", c.legs.size() - 1),
                     std::to_string(index));
  LegEntries& leg = c.legs[index];
  const std::string prefix = fmt::format("leg[{}]", index);
  if (rest.rfind("follower.", 0) == 0) {
    const std::string fk = rest.substr(9);
    const auto& valid = follower_keys();
    if (std::find(valid.begin(), valid.end(), fk) == valid.end())
      throw_unknown(key_pos, printable(key), fk, valid, prefix + ".follower");
    leg.follower[fk] = e;
    return;
  }
  if (rest == "follower") {
    walk_keys(table_of(value, key, e.value_pos), prefix + ".follower", follower_keys(),
              leg.follower, prefix + ".follower");
    return;
  }
  static const std::vector<std::string> valid = leg_all_keys();
  if (std::find(valid.begin(), valid.end(), rest) == valid.end())
    throw_unknown(key_pos, printable(key), rest, valid, prefix);
  // a new path replaces the other ways of giving it
  if (rest == "waypoints" || rest == "segments" || rest == "path_file") {
    leg.keys.erase("waypoints");
    leg.keys.erase("segments");
    leg.keys.erase("path_file");
  }
  leg.keys[rest] = e;
}

}  // namespace ddmr::mission_detail
