// Pass 2 of loading a mission: the robot from its scenario layers (scenario/overlay.hpp), then
// the collected mission keys converted and checked, and the legs' paths built one after another
// and planned under their limits. Every problem is an InputError at the value that caused it; the
// path and plan code's std::invalid_argument ("segment 2: ...", "waypoint 3: ...") is placed at
// the leg's path (or duration) key.
//
// (mission file, --set flags) => MissionSpec
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "collect.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/steady_state.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "ddmr/scenario/overlay.hpp"
#include "ddmr/scenario/path_csv.hpp"

namespace ddmr {

using mission_detail::Collected;
using mission_detail::describe;
using mission_detail::Entry;
using mission_detail::EntryMap;
using mission_detail::LegEntries;
using text::in_quotes;
using text::num_text;
namespace fs = std::filesystem;

double max_wheel_speed_for(const Scenario& robot) {
  const DriveModel c = make_drive_model(robot.robot);
  const double available =
      robot.battery ? ocv(make_battery_model(*robot.battery), robot.battery->initial_soc)
                    : robot.supply.voltage;
  const double target = kWheelSpeedVoltageShare * available;
  // V(v) of the steady straight drive increases with v: bracket, then bisect
  const auto volts = [&c](double v) { return steady_straight(c, v).voltage_V; };
  if (!(volts(1e-9) < target)) return 0.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && volts(hi) < target; ++i) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (volts(mid) < target ? lo : hi) = mid;
  }
  return lo / c.r;
}

namespace {

enum class Dom { positive, nonnegative, any };

double number_of(const Entry& e, const std::string& key, Dom d) {
  const toml::node& n = *e.node;
  double v = 0.0;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else {
    throw InputError(e.value_pos, key, "must be a number", "a number", describe(n));
  }
  if (!std::isfinite(v)) throw InputError(e.value_pos, key, "must be finite", "a finite number", num_text(v));
  if (d == Dom::positive && !(v > 0.0))
    throw InputError(e.value_pos, key, "must be > 0", "> 0", num_text(v));
  if (d == Dom::nonnegative && !(v >= 0.0))
    throw InputError(e.value_pos, key, "must be >= 0", ">= 0", num_text(v));
  return v;
}

bool bool_of(const Entry& e, const std::string& key) {
  const auto* b = e.node->as_boolean();
  if (!b) throw InputError(e.value_pos, key, "must be true or false", "true or false", describe(*e.node));
  return b->get();
}

std::string string_of(const Entry& e, const std::string& key, const std::string& expected) {
  const auto* s = e.node->as_string();
  if (!s) throw InputError(e.value_pos, key, "must be a string", expected, describe(*e.node));
  return s->get();
}

const Entry* find(const EntryMap& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? nullptr : &it->second;
}

/// [limits] keys into a SpeedLimits and a corner radius.
struct LegLimits {
  SpeedLimits speed;
  double corner_radius = 0.3;
};

/// The file format's defaults (docs/mission.md).
LegLimits default_limits() {
  LegLimits l;
  l.speed.max_speed = 0.5;
  l.speed.max_accel = 0.5;
  l.speed.max_decel = 0.5;
  l.speed.max_yaw_rate = 1.0;
  l.speed.max_lateral_accel = 0.5;
  l.speed.turn_max_yaw_rate = 1.0;
  l.speed.turn_max_yaw_accel = 2.0;
  l.corner_radius = 0.3;
  return l;
}

void apply_limits(const EntryMap& m, const std::string& prefix, LegLimits& l) {
  for (const auto& [k, e] : m) {
    double* field = nullptr;
    if (k == "max_speed") field = &l.speed.max_speed;
    else if (k == "max_accel") field = &l.speed.max_accel;
    else if (k == "max_decel") field = &l.speed.max_decel;
    else if (k == "max_yaw_rate") field = &l.speed.max_yaw_rate;
    else if (k == "max_lateral_accel") field = &l.speed.max_lateral_accel;
    else if (k == "max_jerk") field = &l.speed.max_jerk;
    else if (k == "turn_max_yaw_rate") field = &l.speed.turn_max_yaw_rate;
    else if (k == "turn_max_yaw_accel") field = &l.speed.turn_max_yaw_accel;
    else if (k == "turn_max_yaw_jerk") field = &l.speed.turn_max_yaw_jerk;
    else if (k == "corner_radius") field = &l.corner_radius;
    else if (k == "duration") field = &l.speed.duration;
    if (field == nullptr) continue;  // a leg's own key
    *field = number_of(e, prefix + k, k == "corner_radius" ? Dom::nonnegative : Dom::positive);
  }
}

void apply_follower(const EntryMap& m, const std::string& prefix, FollowerParams& f) {
  if (const Entry* t = find(m, "type")) {
    static const std::vector<std::string> types = {"pure_pursuit", "ramsete", "ideal"};
    const std::string v = string_of(*t, prefix + "type", "one of \"pure_pursuit\", \"ramsete\", \"ideal\"");
    if (v == "pure_pursuit") f.type = FollowerType::pure_pursuit;
    else if (v == "ramsete") f.type = FollowerType::ramsete;
    else if (v == "ideal") f.type = FollowerType::ideal;
    else {
      const std::string guess = text::closest(v, types);
      throw InputError(t->value_pos, prefix + "type", "unknown follower",
                       "one of \"pure_pursuit\", \"ramsete\", \"ideal\"", in_quotes(v),
                       guess.empty() ? std::string() : "did you mean " + in_quotes(guess) + "?");
    }
  }
  PurePursuitParams& p = f.pure_pursuit;
  for (const auto& [k, e] : m) {
    const std::string key = prefix + k;
    if (k == "type") continue;
    if (k == "use_velocity_scaled_lookahead_dist") p.use_velocity_scaled_lookahead_dist = bool_of(e, key);
    else if (k == "use_regulated_linear_velocity_scaling") p.use_regulated_linear_velocity_scaling = bool_of(e, key);
    else if (k == "use_rotate_to_heading") p.use_rotate_to_heading = bool_of(e, key);
    else if (k == "lookahead_dist") p.lookahead_dist = number_of(e, key, Dom::positive);
    else if (k == "min_lookahead_dist") p.min_lookahead_dist = number_of(e, key, Dom::positive);
    else if (k == "max_lookahead_dist") p.max_lookahead_dist = number_of(e, key, Dom::positive);
    else if (k == "lookahead_time") p.lookahead_time = number_of(e, key, Dom::positive);
    else if (k == "regulated_linear_scaling_min_radius") p.regulated_linear_scaling_min_radius = number_of(e, key, Dom::positive);
    else if (k == "regulated_linear_scaling_min_speed") p.regulated_linear_scaling_min_speed = number_of(e, key, Dom::positive);
    else if (k == "rotate_to_heading_angular_vel") p.rotate_to_heading_angular_vel = number_of(e, key, Dom::positive);
    else if (k == "rotate_to_heading_min_angle") p.rotate_to_heading_min_angle = number_of(e, key, Dom::positive);
    else if (k == "approach_velocity_scaling_dist") p.approach_velocity_scaling_dist = number_of(e, key, Dom::nonnegative);
    else if (k == "min_approach_linear_velocity") p.min_approach_linear_velocity = number_of(e, key, Dom::positive);
    else if (k == "turn_heading_gain") p.turn_heading_gain = number_of(e, key, Dom::nonnegative);
    else if (k == "progress_time_constant") p.progress_time_constant = number_of(e, key, Dom::positive);
    else if (k == "controller_frequency") {
      f.controller_frequency = number_of(e, key, Dom::nonnegative);
      if (!(f.controller_frequency <= FollowerParams::kMaxControllerFrequency))
        throw InputError(e.value_pos, key, "too high: every sample is a segment of the run",
                         "<= " + num_text(FollowerParams::kMaxControllerFrequency) +
                             " Hz (0: evaluated continuously)",
                         num_text(f.controller_frequency) + " Hz");
    }
    else if (k == "b") f.ramsete.b = number_of(e, key, Dom::positive);
    else if (k == "zeta") {
      f.ramsete.zeta = number_of(e, key, Dom::positive);
      if (!(f.ramsete.zeta < 1.0))
        throw InputError(e.value_pos, key, "must be in (0, 1)", "0 < zeta < 1", num_text(f.ramsete.zeta));
    }
  }
}

/// The entry behind a follower key of a leg (its override, else [follower]), for messages.
const Entry* follower_entry(const LegEntries& leg, const Collected& c, const std::string& k,
                            std::string& key, std::size_t index) {
  if (const Entry* e = find(leg.follower, k)) {
    key = fmt::format("leg[{}].follower.{}", index, k);
    return e;
  }
  key = "follower." + k;
  return find(c.follower, k);
}

/// A point [x, y] of a waypoints array.
std::array<double, 2> point_of(const toml::node& n, const std::string& key, const SourcePos& fallback) {
  const SourcePos where = n.source().begin.line ? mission_detail::pos_of(n.source()) : fallback;
  const toml::array* a = n.as_array();
  if (!a || a->size() != 2)
    throw InputError(where, key, "must be a point [x, y]", "an array of two numbers in m", describe(n));
  std::array<double, 2> p{};
  for (std::size_t i = 0; i < 2; ++i) {
    const toml::node& v = *a->get(i);
    const SourcePos vp = v.source().begin.line ? mission_detail::pos_of(v.source()) : where;
    p[i] = number_of(Entry{&v, vp, vp}, key, Dom::any);
  }
  return p;
}

/// The position of element n (0-based) of an array entry, or the entry's position.
SourcePos element_pos(const Entry& e, std::size_t n) {
  const toml::array* a = e.node->as_array();
  if (a && n < a->size()) {
    const toml::node& el = *a->get(n);
    if (el.source().begin.line) return mission_detail::pos_of(el.source());
  }
  return e.value_pos;
}

std::vector<SegmentSpec> segments_of(const Entry& e, const std::string& key) {
  const toml::array* a = e.node->as_array();
  if (!a || a->empty())
    throw InputError(e.value_pos, key, "must be a non-empty array of segments",
                     "[{type = \"line\", length = 2.0}, ...]", describe(*e.node));
  std::vector<SegmentSpec> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& n = *a->get(i);
    const SourcePos where = n.source().begin.line ? mission_detail::pos_of(n.source()) : e.value_pos;
    const std::string sk = fmt::format("{}[{}]", key, i);
    const toml::table* t = n.as_table();
    if (!t)
      throw InputError(where, sk, "must be a table", "{type = \"line\" | \"arc\" | \"turn\", ...}",
                       describe(n));
    const toml::node* type = t->get("type");
    if (!type)
      throw InputError(where, sk, "missing key type", "type = \"line\", \"arc\" or \"turn\"");
    const SourcePos tp = type->source().begin.line ? mission_detail::pos_of(type->source()) : where;
    const std::string tv = string_of(Entry{type, tp, tp}, sk + ".type", "\"line\", \"arc\" or \"turn\"");
    SegmentSpec s;
    std::vector<std::string> need;
    if (tv == "line") {
      s.kind = SegmentKind::line;
      need = {"length"};
    } else if (tv == "arc") {
      s.kind = SegmentKind::arc;
      need = {"radius", "angle"};
    } else if (tv == "turn") {
      s.kind = SegmentKind::turn;
      need = {"angle"};
    } else {
      throw InputError(tp, sk + ".type", "unknown segment type", "\"line\", \"arc\" or \"turn\"",
                       in_quotes(tv));
    }
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      if (name == "type") continue;
      const SourcePos kp = mission_detail::pos_of(k.source()).line ? mission_detail::pos_of(k.source()) : where;
      if (std::find(need.begin(), need.end(), name) == need.end())
        mission_detail::throw_unknown(kp, sk + "." + text::printable(name), name, need, sk);
      const SourcePos vp = v.source().begin.line ? mission_detail::pos_of(v.source()) : where;
      const double x = number_of(Entry{&v, kp, vp}, sk + "." + name,
                                 name == "angle" ? Dom::any : Dom::positive);
      if (name == "length") s.length = x;
      if (name == "radius") s.radius = x;
      if (name == "angle") {
        if (x == 0.0) throw InputError(vp, sk + ".angle", "must not be 0", "a non-zero angle in rad", "0");
        s.angle = x;
      }
    }
    for (const std::string& k : need)
      if (!t->get(k)) throw InputError(where, sk, "missing key " + k, "the keys " + text::join(need, ", "));
    out.push_back(s);
  }
  return out;
}

/// A path message's leading "segment K: " or "waypoint K: " (K 0-based): K and the rest.
std::optional<std::size_t> leading_index(const std::string& msg, const std::string& word,
                                         std::string& rest) {
  if (msg.rfind(word + " ", 0) != 0) return std::nullopt;
  char* end = nullptr;
  const unsigned long k = std::strtoul(msg.c_str() + word.size() + 1, &end, 10);
  if (end == msg.c_str() + word.size() + 1 || end[0] != ':' || end[1] != ' ') return std::nullopt;
  rest = std::string(end + 2);
  return static_cast<std::size_t>(k);
}

/// The leg's path from `start`, with its path key's entry (for messages).
Path leg_path(const LegEntries& leg, std::size_t index, const Pose2& start, double corner_radius,
              const fs::path& base, const Entry*& path_entry, std::string& path_key) {
  const std::string prefix = fmt::format("leg[{}].", index);
  const Entry* wp = find(leg.keys, "waypoints");
  const Entry* sg = find(leg.keys, "segments");
  const Entry* pf = find(leg.keys, "path_file");
  const int given = (wp != nullptr) + (sg != nullptr) + (pf != nullptr);
  if (given != 1) {
    const Entry* second = given > 1 ? (pf ? pf : sg) : nullptr;
    throw InputError(second ? second->key_pos : leg.where, fmt::format("leg[{}]", index),
                     given == 0 ? "has no path" : "has more than one path",
                     "exactly one of waypoints, segments, path_file",
                     given == 0 ? std::string("none") : fmt::format("{}", given));
  }
  try {
    if (wp) {
      path_entry = wp;
      path_key = prefix + "waypoints";
      const toml::array* a = wp->node->as_array();
      if (!a || a->empty())
        throw InputError(wp->value_pos, path_key, "must be a non-empty array of points",
                         "[[x, y], ...] in m", describe(*wp->node));
      std::vector<std::array<double, 2>> pts;
      for (std::size_t i = 0; i < a->size(); ++i)
        pts.push_back(point_of(*a->get(i), fmt::format("{}[{}]", path_key, i), wp->value_pos));
      return path_from_waypoints(start, pts, corner_radius);
    }
    if (sg) {
      path_entry = sg;
      path_key = prefix + "segments";
      return path_from_segments(start, segments_of(*sg, path_key));
    }
    path_entry = pf;
    path_key = prefix + "path_file";
    fs::path p = string_of(*pf, path_key, "a CSV file of x_m,y_m");
    if (p.is_relative()) p = base / p;
    const std::vector<std::array<double, 2>> pts = read_path_csv(p, p.string());
    return path_from_waypoints(start, pts, corner_radius);
  } catch (const std::invalid_argument& e) {
    // "waypoint K: problem" at the K-th point, as leg[N].waypoints[K] (a path file's points
    // have no position in the mission file: its key's value)
    const std::string msg = e.what();
    std::string rest;
    const char* word = sg ? "segment" : "waypoint";
    if (const auto k = leading_index(msg, word, rest)) {
      throw InputError(pf ? pf->value_pos : element_pos(*path_entry, *k),
                       pf ? path_key : fmt::format("{}[{}]", path_key, *k),
                       pf ? msg : rest);
    }
    throw InputError(path_entry->value_pos, path_key, msg);
  }
}

/// Resolves the collected mission on its robot.
MissionSpec resolve_mission(const Collected& c, Scenario robot, const fs::path& file) {
  MissionSpec m;
  m.source = file.string();
  m.robot = std::move(robot);
  const fs::path base = file.parent_path();
  // repeat and until
  if (const Entry* r = find(c.top, "repeat")) {
    const auto* i = r->node->as_integer();
    if (!i || i->get() < 1 || i->get() > 10000)
      throw InputError(r->value_pos, "repeat", "must be a whole number of rounds",
                       "an integer in [1, 10000]", describe(*r->node));
    m.repeat = static_cast<int>(i->get());
  }
  if (const Entry* u = find(c.top, "until")) {
    const std::string v = string_of(*u, "until", "\"cutoff\"");
    if (v != "cutoff")
      throw InputError(u->value_pos, "until", "unknown value", "\"cutoff\"", in_quotes(v));
    if (!m.robot.battery)
      throw InputError(u->value_pos, "until", "needs a battery", "a [battery] section (in the robot or the mission file)",
                       "an ideal supply", "docs/scenario.md, \"Battery\"");
    if (m.repeat > 1) {
      const Entry* r = find(c.top, "repeat");
      throw InputError(r->value_pos, "repeat", "cannot be given together with until = \"cutoff\"",
                       "repeat = 1 or no until", std::to_string(m.repeat));
    }
    m.until_cutoff = true;
    m.robot.simulation.stop_at_cutoff = true;
  }
  if (c.legs.empty())
    throw InputError(SourcePos{file.string()}, "leg", "a mission needs at least one leg",
                     "[[leg]] entries with waypoints, segments or path_file", "none");
  // the mission's defaults
  LegLimits limits = default_limits();
  apply_limits(c.limits, "limits.", limits);
  FollowerParams follower;
  apply_follower(c.follower, "follower.", follower);

  const WheelGeometry wheels{m.robot.robot.wheel_radius, 0.5 * m.robot.robot.wheel_separation};
  Pose2 start{m.robot.initial.x, m.robot.initial.y, m.robot.initial.heading};
  double payload = m.robot.robot.payload_mass;
  for (std::size_t i = 0; i < c.legs.size(); ++i) {
    const LegEntries& le = c.legs[i];
    const std::size_t n = i;
    const std::string prefix = fmt::format("leg[{}].", n);
    MissionLeg leg;
    leg.where = le.where;
    leg.name = fmt::format("leg[{}]", n);
    if (const Entry* e = find(le.keys, "name")) leg.name = string_of(*e, prefix + "name", "a string");
    if (const Entry* e = find(le.keys, "payload_mass")) {
      leg.payload_mass = number_of(*e, prefix + "payload_mass", Dom::nonnegative);
      payload = *leg.payload_mass;
    }
    if (const Entry* e = find(le.keys, "dwell")) leg.dwell_s = number_of(*e, prefix + "dwell", Dom::nonnegative);
    LegLimits ll = limits;
    apply_limits(le.keys, prefix, ll);
    leg.follower = follower;
    apply_follower(le.follower, prefix + "follower.", leg.follower);
    {
      std::string kmin, kmax;
      const PurePursuitParams& p = leg.follower.pure_pursuit;
      const Entry* emin = follower_entry(le, c, "min_lookahead_dist", kmin, n);
      const Entry* emax = follower_entry(le, c, "max_lookahead_dist", kmax, n);
      if (p.min_lookahead_dist > p.max_lookahead_dist) {
        const Entry* e = emax ? emax : emin;
        throw InputError(e ? e->value_pos : le.where, e == emax ? kmax : kmin,
                         "min_lookahead_dist is above max_lookahead_dist",
                         fmt::format("min_lookahead_dist <= max_lookahead_dist ({} m)", num_text(p.max_lookahead_dist)),
                         num_text(p.min_lookahead_dist) + " m");
      }
    }
    // the wheel speed the motors reach with this payload
    Scenario carried = m.robot;
    carried.robot.payload_mass = payload;
    ll.speed.max_wheel_speed = max_wheel_speed_for(carried);
    if (!(ll.speed.max_wheel_speed > 0.0))
      throw InputError(le.where, prefix + "payload_mass", "the motors cannot move the robot",
                       "a robot whose motors overcome its friction at the voltage available",
                       fmt::format("{} kg carried", num_text(payload)));
    if (i == 0) m.max_wheel_speed_radps = ll.speed.max_wheel_speed;
    m.max_wheel_speed_radps = std::min(m.max_wheel_speed_radps, ll.speed.max_wheel_speed);
    if (leg.follower.type == FollowerType::pure_pursuit)
      apply_pure_pursuit_regulation(leg.follower.pure_pursuit, ll.speed);
    const Entry* path_entry = nullptr;
    std::string path_key;
    Path path = leg_path(le, n, start, ll.corner_radius, base, path_entry, path_key);
    try {
      leg.plan = std::make_shared<const SpeedPlan>(plan_speed(path, ll.speed, wheels));
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      const Entry* d = find(le.keys, "duration");
      if (d && msg.find("duration") != std::string::npos)
        throw InputError(d->value_pos, prefix + "duration", msg);
      throw InputError(path_entry->value_pos, path_key, msg);
    }
    leg.limits = ll.speed;
    start = leg.plan->path().end();
    m.legs.push_back(std::move(leg));
  }
  return m;
}

/// The template's parsed state.
struct MissionData {
  fs::path file;
  std::string text;
  std::deque<toml::table> docs;  // the mission file and the base mission --set documents
  Collected collected;
  std::unique_ptr<LayeredScenarioTemplate> robot;
  std::vector<NumberedSet> robot_sets;
  std::size_t sets = 0;  // base --set flags (the numbering continues after them)
};

std::shared_ptr<MissionData> parse(const fs::path& file, const std::string& text,
                                   const std::vector<std::string>& sets) {
  auto d = std::make_shared<MissionData>();
  d->file = file;
  d->text = text;
  const std::string display = file.string();
  d->docs.push_back(parse_toml_text(text, display));
  mission_detail::walk_file(d->docs.back(), d->collected);
  // the robot: a scenario file relative to the mission file, or the preset
  std::optional<fs::path> robot_file;
  if (const Entry* r = find(d->collected.top, "robot")) {
    fs::path p = string_of(*r, "robot", "a scenario file such as \"robot.toml\"");
    if (p.is_relative()) p = file.parent_path() / p;
    if (d->docs.front().get("preset")) {
      const toml::node* pn = d->docs.front().get("preset");
      throw InputError(mission_detail::pos_of(pn->source()), "preset",
                       "cannot be given together with robot", "robot = FILE or preset = NAME",
                       "both", "the robot file names its own preset");
    }
    std::string why;
    if (!text::read_file(p, why))
      throw InputError(r->value_pos, "robot", "cannot open scenario file (" + why + ")", {},
                       in_quotes(p.string()));
    robot_file = p;
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (mission_detail::is_mission_set(sets[i]))
      mission_detail::walk_set(sets[i], i + 1, d->docs, d->collected);
    else
      d->robot_sets.push_back(NumberedSet{sets[i], i + 1});
  }
  d->sets = sets.size();
  d->robot = std::make_unique<LayeredScenarioTemplate>(robot_file, std::nullopt, text, display,
                                                       mission_detail::mission_top_keys());
  return d;
}

MissionSpec resolve_data(const MissionData& d, const std::vector<std::string>& sets) {
  if (sets.empty()) return resolve_mission(d.collected, d.robot->resolve(d.robot_sets), d.file);
  Collected c = d.collected;
  std::deque<toml::table> docs;
  std::vector<NumberedSet> robot_sets = d.robot_sets;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const std::size_t n = d.sets + i + 1;
    if (mission_detail::is_mission_set(sets[i]))
      mission_detail::walk_set(sets[i], n, docs, c);
    else
      robot_sets.push_back(NumberedSet{sets[i], n});
  }
  return resolve_mission(c, d.robot->resolve(robot_sets), d.file);
}

std::string read_mission_file(const fs::path& file) {
  std::string why;
  const auto t = text::read_file(file, why);
  if (!t) throw InputError(SourcePos{file.string()}, "", "cannot open mission file (" + why + ")");
  return *t;
}

}  // namespace

MissionTemplate::MissionTemplate(const fs::path& file, const std::vector<std::string>& base_sets) {
  auto d = parse(file, read_mission_file(file), base_sets);
  (void)resolve_data(*d, {});  // a bad base is reported once, before any variation
  impl_ = std::move(d);
}

MissionSpec MissionTemplate::resolve(const std::vector<std::string>& sets) const {
  return resolve_data(*std::static_pointer_cast<const MissionData>(impl_), sets);
}

MissionSpec load_mission(const fs::path& file, const std::vector<std::string>& sets) {
  const auto d = parse(file, read_mission_file(file), sets);
  return resolve_data(*d, {});
}

MissionSpec load_mission_text(const std::string& text, const std::string& display,
                              const std::vector<std::string>& sets) {
  const auto d = parse(display, text, sets);
  return resolve_data(*d, {});
}

}  // namespace ddmr
