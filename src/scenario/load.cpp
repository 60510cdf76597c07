// Scenario files: TOML in, TOML out (docs/scenario.md is the user-facing reference).
//
// Reading happens in two passes:
//   1. collect: the file and then each --set are parsed to TOML and walked; every key is checked
//      against the schema (unknown keys fail here, with a did-you-mean hint) and the last node seen
//      for each key is kept, together with its source position. The documents stay alive, so the
//      nodes can be pointed at. The signal of each side starts as the preset's default (a synthetic
//      table without positions); a signal table in the file, a --set of `input.SIDE.type` or a
//      --set of the whole `input.SIDE` table starts a new signal and drops the earlier keys.
//   2. resolve: starting from default_scenario(preset), every collected key is converted and
//      checked against its domain, and the signals are built (table files are read here).
// Every problem is an InputError pointing at the node that caused it.
#include "ddmr/scenario/load.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <system_error>
#include <tuple>
#include <variant>
#include <utility>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/numerics/integrator_types.hpp"

namespace ddmr {
namespace fs = std::filesystem;
using text::closest;
using text::in_quotes;
using text::join;
using text::num_text;
using text::printable;
using text::read_file;

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// ------------------------------------------------------------------------------------------------
// Formatting helpers


/// A double as a TOML float literal: always has a '.', an exponent or is inf/nan.
std::string toml_float(double v) {
  std::string s = num_text(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "12" -> "12.0", "-0" -> "-0.0"
  return s;
}

/// A string as a TOML basic string, quoted and escaped.
std::string toml_quote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
    } else {
      out += ch;
    }
  }
  return out + "\"";
}




/// What a node holds, for the "got ..." part of a message.
std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string " + in_quotes(n.as_string()->get());
    case toml::node_type::integer:
      return fmt::format("{}", n.as_integer()->get());
    case toml::node_type::floating_point:
      return num_text(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return n.as_boolean()->get() ? "a boolean true" : "a boolean false";
    case toml::node_type::array:
      return n.as_array()->empty() ? "an empty array" : "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

SourcePos pos_of(const toml::source_region& r) {
  SourcePos p;
  if (r.path) p.file = *r.path;
  p.line = r.begin.line;
  p.column = r.begin.column;
  return p;
}

// ------------------------------------------------------------------------------------------------
// Did-you-mean



std::string dotted(const std::string& prefix, std::string_view name) {
  return prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
}

[[noreturn]] void throw_unknown_key(const SourcePos& where, const std::string& prefix,
                                    std::string_view name, const std::vector<std::string>& valid) {
  const std::string guess = closest(name, valid);
  const std::string key = dotted(prefix, printable(name));
  if (!guess.empty())
    throw InputError(where, key, "unknown key", {}, {},
                     "did you mean " + dotted(prefix, guess) + "?");
  throw InputError(where, key, "unknown key", "one of " + join(valid, ", "));
}

// ------------------------------------------------------------------------------------------------
// Schema

struct Section {
  std::string name;
  std::vector<std::string> keys;
};

const std::vector<Section>& sections() {
  static const std::vector<Section> all = {
      {"motor",
       {"resistance", "inductance", "torque_constant", "back_emf_constant", "rotor_inertia",
        "viscous_friction"}},
      {"gear", {"ratio"}},
      {"wheel", {"radius", "mass", "inertia", "inertia_diameter"}},
      {"chassis", {"mass", "inertia", "com_offset"}},
      {"payload", {"mass", "offset"}},
      {"geometry", {"wheel_separation"}},
      {"dynamics", {"model", "side_mass"}},
      {"simulation", {"duration", "output_interval", "rtol", "atol", "method"}},
      {"initial", {"x", "y", "heading"}},
      {"input", {"right", "left"}},
      {"supply", {"voltage", "regen_efficiency"}},
      {"control", {"kp", "ki"}},
  };
  return all;
}

const Section* find_section(std::string_view name) {
  for (const auto& s : sections())
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> top_level_keys() {
  std::vector<std::string> k = {"preset"};
  for (const auto& s : sections()) k.push_back(s.name);
  k.push_back("motion");
  return k;
}

const std::vector<std::string> kMotionTypes = {"trapezoid", "speed_table", "wheel_table"};

/// The keys a motion table of that type may hold.
const std::vector<std::string>& motion_keys(std::string_view type) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> keys = {
      {"trapezoid",
       {"type", "distance", "angle", "radius", "duration", "accel_fraction", "max_speed",
        "max_accel", "start_time"}},
      {"speed_table", {"type", "points"}},
      {"wheel_table", {"type", "points"}},
  };
  return keys.find(type)->second;
}

const std::vector<std::string> kSignalTypes = {"constant", "step", "ramp", "trapezoid", "table"};

/// The keys a signal table of that type may hold, `type` first, in documentation order.
const std::vector<std::string>& signal_keys(std::string_view type) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> keys = {
      {"constant", {"type", "value"}},
      {"step", {"type", "height", "offset", "start_time"}},
      {"ramp", {"type", "height", "duration", "offset", "start_time"}},
      {"trapezoid",
       {"type", "amplitude", "rising", "width", "falling", "period", "nperiod", "offset",
        "start_time"}},
      {"table", {"type", "points", "file", "offset", "start_time"}},
  };
  return keys.find(type)->second;
}

const std::vector<std::string>& signal_required(std::string_view type) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> keys = {
      {"constant", {"value"}},          {"step", {"height"}},
      {"ramp", {"height", "duration"}}, {"trapezoid", {"amplitude", "rising", "width", "falling"}},
      {"table", {"points or file"}},
  };
  return keys.find(type)->second;
}

// ------------------------------------------------------------------------------------------------
// Pass 1: collect

/// One key as last given: its value node (owned by a document that outlives the Entry) and where
/// the key and the value were written.
struct Entry {
  const toml::node* node = nullptr;
  SourcePos key_pos;
  SourcePos value_pos;
};

/// The keys given so far for one side's signal, in the order they were given.
struct SideState {
  std::vector<std::pair<std::string, Entry>> params;
  SourcePos table_pos;  ///< where the current signal's table starts (for "missing key" errors)

  void set(const std::string& name, const Entry& e) {
    for (auto& [k, v] : params) {
      if (k == name) {
        v = e;
        return;
      }
    }
    params.emplace_back(name, e);
  }
  const Entry* find(std::string_view name) const {
    for (const auto& [k, v] : params)
      if (k == name) return &v;
    return nullptr;
  }
};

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

[[noreturn]] void throw_not_table(const toml::node& n, const std::string& key,
                                  std::string expected = "a table") {
  throw InputError(pos_of(n.source()), key, "must be a table", std::move(expected), describe(n));
}

struct Collected {
  std::map<std::string, Entry> values;  ///< "section.key" or "preset" -> last entry
  SideState right, left;
  SideState motion;                ///< the [motion] table's keys, if any
  std::optional<SourcePos> input_given, motion_given;  ///< where the user wrote each

  SideState& side(std::string_view name) { return name == "right" ? right : left; }

  /// Walks one document. `from_set`: the document is a --set, whose signal keys add to the
  /// current signal unless they set its type or the whole table.
  void walk(const toml::table& root, bool from_set) {
    for (const auto& [k, n] : in_source_order(root)) {
      const std::string name(k->str());
      if (name == "preset") {
        values[name] = make_entry(*k, *n);
        continue;
      }
      if (name == "motion") {
        walk_motion(*n, from_set);
        motion_given = pos_of(k->source());
        continue;
      }
      if (name == "input") input_given = pos_of(k->source());
      const Section* sec = find_section(name);
      if (!sec) throw_unknown_key(pos_of(k->source()), "", name, top_level_keys());
      const toml::table* t = n->as_table();
      if (!t) throw_not_table(*n, name);
      for (const auto& [k2, n2] : in_source_order(*t)) {
        const std::string key(k2->str());
        if (std::find(sec->keys.begin(), sec->keys.end(), key) == sec->keys.end())
          throw_unknown_key(pos_of(k2->source()), name, key, sec->keys);
        if (name == "input") {
          walk_signal(key, *n2, from_set);
        } else {
          values[name + "." + key] = make_entry(*k2, *n2);
        }
      }
    }
  }

  void walk_signal(const std::string& side_name, const toml::node& n, bool from_set) {
    const std::string key = "input." + side_name;
    const toml::table* t = n.as_table();
    if (!t) throw_not_table(n, key, "a signal table such as { type = \"constant\", value = 12 }");
    SideState& s = side(side_name);
    const toml::node* type = t->get("type");
    if (!from_set || t->is_inline() || type) {
      s.params.clear();
      s.table_pos = pos_of(t->source());
      if (s.table_pos.line == 0 && type) s.table_pos = pos_of(type->source());
    }
    for (const auto& [k, v] : in_source_order(*t)) s.set(std::string(k->str()), make_entry(*k, *v));
  }

  void walk_motion(const toml::node& n, bool from_set) {
    const toml::table* t = n.as_table();
    if (!t) throw_not_table(n, "motion", "a table such as { type = \"trapezoid\", distance = 2, ... }");
    const toml::node* type = t->get("type");
    if (!from_set || t->is_inline() || type) {
      motion.params.clear();
      motion.table_pos = pos_of(t->source());
      if (motion.table_pos.line == 0 && type) motion.table_pos = pos_of(type->source());
    }
    for (const auto& [k, v] : in_source_order(*t)) motion.set(std::string(k->str()), make_entry(*k, *v));
  }

  const Entry* find(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? nullptr : &it->second;
  }
};

// ------------------------------------------------------------------------------------------------
// Signals as key/value lists (for the default signal and for scenario_to_toml)

using ParamValue = std::variant<double, long long, std::string, std::vector<TablePoint>>;
using ParamList = std::vector<std::pair<std::string, ParamValue>>;

/// The parameters of a signal in documentation order. `short_pulse`: a trapezoid whose period is
/// exactly one pulse, once, is written without period and nperiod (which means the same).
ParamList signal_params(const Signal& sig, bool short_pulse) {
  ParamList p;
  p.emplace_back("type", signal_type_name(sig));
  std::visit(Overloaded{
                 [&](const ConstantSignal& c) { p.emplace_back("value", c.value); },
                 [&](const StepSignal& c) {
                   p.emplace_back("height", c.height);
                   p.emplace_back("offset", c.offset);
                   p.emplace_back("start_time", c.start_time);
                 },
                 [&](const RampSignal& c) {
                   p.emplace_back("height", c.height);
                   p.emplace_back("duration", c.duration);
                   p.emplace_back("offset", c.offset);
                   p.emplace_back("start_time", c.start_time);
                 },
                 [&](const TrapezoidSignal& c) {
                   p.emplace_back("amplitude", c.amplitude);
                   p.emplace_back("rising", c.rising);
                   p.emplace_back("width", c.width);
                   p.emplace_back("falling", c.falling);
                   const bool one_pulse =
                       c.nperiod == 1 && c.period == c.rising + c.width + c.falling;
                   if (!(short_pulse && one_pulse)) {
                     p.emplace_back("period", c.period);
                     p.emplace_back("nperiod", static_cast<long long>(c.nperiod));
                   }
                   p.emplace_back("offset", c.offset);
                   p.emplace_back("start_time", c.start_time);
                 },
                 [&](const TableSignal& c) {
                   p.emplace_back("points", c.points);
                   p.emplace_back("offset", c.offset);
                   p.emplace_back("start_time", c.start_time);
                 },
             },
             sig);
  return p;
}

/// The same parameters as a TOML table (nodes without source positions).
toml::table signal_table(const Signal& sig) {
  toml::table t;
  for (const auto& param : signal_params(sig, true)) {
    // not a structured binding: clang 14 cannot capture one in a lambda
    const std::string& k = param.first;
    const ParamValue& v = param.second;
    std::visit(Overloaded{
                   [&](double d) { t.insert_or_assign(k, d); },
                   [&](long long i) { t.insert_or_assign(k, static_cast<std::int64_t>(i)); },
                   [&](const std::string& s) { t.insert_or_assign(k, s); },
                   [&](const std::vector<TablePoint>& pts) {
                     toml::array a;
                     for (const auto& q : pts) a.push_back(toml::array{q.time, q.value});
                     t.insert_or_assign(k, std::move(a));
                   },
               },
               v);
  }
  return t;
}

std::string param_text(const ParamValue& v) {
  return std::visit(Overloaded{
                        [](double d) { return toml_float(d); },
                        [](long long i) { return fmt::format("{}", i); },
                        [](const std::string& s) { return toml_quote(s); },
                        [](const std::vector<TablePoint>& pts) {
                          std::string out = "[";
                          for (std::size_t i = 0; i < pts.size(); ++i) {
                            if (i > 0) out += ", ";
                            out += "[" + toml_float(pts[i].time) + ", " + toml_float(pts[i].value) +
                                   "]";
                          }
                          return out + "]";
                        },
                    },
                    v);
}

// ------------------------------------------------------------------------------------------------
// Pass 2: resolve

enum class Domain { any, positive, nonnegative, rtol, unit_interval, accel_fraction, nonzero };

void check_domain(double v, Domain d, const SourcePos& where, const std::string& key) {
  if (!std::isfinite(v))
    throw InputError(where, key, "must be finite", "a finite number", num_text(v));
  switch (d) {
    case Domain::any:
      break;
    case Domain::positive:
      if (!(v > 0.0)) throw InputError(where, key, "must be > 0", "> 0", num_text(v));
      break;
    case Domain::nonnegative:
      if (!(v >= 0.0)) throw InputError(where, key, "must be >= 0", ">= 0", num_text(v));
      break;
    case Domain::rtol:
      if (!(v > 0.0 && v < 0.1))
        throw InputError(where, key, "must be in (0, 0.1)", "0 < rtol < 0.1", num_text(v));
      break;
    case Domain::unit_interval:
      if (!(v >= 0.0 && v <= 1.0))
        throw InputError(where, key, "must be in [0, 1]", "0 <= value <= 1", num_text(v));
      break;
    case Domain::accel_fraction:
      if (!(v > 0.0 && v <= 0.5))
        throw InputError(where, key, "must be in (0, 0.5]", "0 < accel_fraction <= 0.5",
                         num_text(v));
      break;
    case Domain::nonzero:
      if (v == 0.0) throw InputError(where, key, "must not be 0", "a non-zero number", num_text(v));
      break;
  }
}

/// A number (integer or float) from a node, checked to be finite and in its domain.
double number_at(const toml::node& n, const SourcePos& where, const std::string& key, Domain d) {
  double v = 0.0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    throw InputError(where, key, "must be a number", "a number", describe(n));
  }
  check_domain(v, d, where, key);
  return v;
}

double number_of(const Entry& e, const std::string& key, Domain d) {
  return number_at(*e.node, e.value_pos, key, d);
}

std::string string_of(const Entry& e, const std::string& key, const std::string& expected) {
  const auto* s = e.node->as_string();
  if (!s) throw InputError(e.value_pos, key, "must be a string", expected, describe(*e.node));
  return s->get();
}

/// The index of the entry's string among `choices`.
std::size_t choice_of(const Entry& e, const std::string& key,
                      const std::vector<std::string>& choices,
                      const std::string& problem = "unknown value") {
  std::vector<std::string> q;
  for (const auto& c : choices) q.push_back(in_quotes(c));
  const std::string expected = "one of " + join(q, ", ");
  const std::string v = string_of(e, key, expected);
  const auto it = std::find(choices.begin(), choices.end(), v);
  if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  const std::string guess = closest(v, choices);
  throw InputError(e.value_pos, key, problem, expected, in_quotes(v),
                   guess.empty() ? std::string() : "did you mean " + in_quotes(guess) + "?");
}

/// Checks table points: at least one, all finite (done by the caller), times strictly increasing.
void check_points(const std::vector<TablePoint>& pts, const std::vector<SourcePos>& where,
                  const std::vector<std::string>& keys, const SourcePos& table_where,
                  const std::string& table_key) {
  if (pts.empty())
    throw InputError(table_where, table_key, "needs at least one point",
                     "at least one [time, value] pair", "none");
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (!(pts[i].time > pts[i - 1].time))
      throw InputError(where[i], keys[i], "time not increasing",
                       "a time > " + num_text(pts[i - 1].time) + " (times strictly increasing)",
                       num_text(pts[i].time));
  }
}

std::vector<TablePoint> points_of(const Entry& e, const std::string& key) {
  const toml::array* a = e.node->as_array();
  if (!a)
    throw InputError(e.value_pos, key, "must be an array of [time, value] pairs",
                     "an array such as [[0, 0], [1, 12]]", describe(*e.node));
  std::vector<TablePoint> pts;
  std::vector<SourcePos> where;
  std::vector<std::string> keys;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& el = *a->get(i);
    const std::string k = fmt::format("{}[{}]", key, i);
    const SourcePos p = pos_of(el.source());
    const toml::array* pair = el.as_array();
    if (!pair || pair->size() != 2)
      throw InputError(p, k, "must be a [time, value] pair", "[time, value]",
                       pair ? fmt::format("an array of {} elements", pair->size()) : describe(el));
    TablePoint q;
    q.time = number_at(*pair->get(0), pos_of(pair->get(0)->source()), k + "[0]", Domain::any);
    q.value = number_at(*pair->get(1), pos_of(pair->get(1)->source()), k + "[1]", Domain::any);
    pts.push_back(q);
    where.push_back(p);
    keys.push_back(k);
  }
  check_points(pts, where, keys, e.value_pos, key);
  return pts;
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars does not take a leading '+'
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::vector<TablePoint> parse_csv(std::string_view text, const std::string& display) {
  std::vector<TablePoint> pts;
  std::vector<SourcePos> where;
  std::vector<std::string> keys;
  bool seen_content = false;
  std::uint32_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (trim(line).empty()) continue;

    // Split on commas, keeping each field's 1-based column (after leading blanks).
    std::vector<std::pair<std::string_view, std::uint32_t>> fields;
    std::size_t f0 = 0;
    while (true) {
      const auto comma = line.find(',', f0);
      const std::string_view raw =
          line.substr(f0, comma == std::string_view::npos ? line.size() - f0 : comma - f0);
      const auto lead = raw.find_first_not_of(" \t");
      const std::size_t col = f0 + (lead == std::string_view::npos ? 0 : lead);
      fields.emplace_back(trim(raw), static_cast<std::uint32_t>(col + 1));
      if (comma == std::string_view::npos) break;
      f0 = comma + 1;
    }
    double vals[2] = {0.0, 0.0};
    bool any_number = false;
    for (std::size_t i = 0; i < fields.size() && i < 2; ++i)
      any_number = parse_double(fields[i].first, vals[i]) || any_number;
    if (!seen_content && !any_number) {  // the optional header line, e.g. "time,value"
      seen_content = true;
      continue;
    }
    seen_content = true;
    if (fields.size() != 2)
      throw InputError(SourcePos{display, line_no, 1}, "", "must have 2 columns", "time,value",
                       fmt::format("{} columns", fields.size()));
    for (std::size_t i = 0; i < 2; ++i) {
      const SourcePos p{display, line_no, fields[i].second};
      const std::string name = i == 0 ? "time" : "value";
      if (!parse_double(fields[i].first, vals[i]))
        throw InputError(p, name, "must be a number", "a number", in_quotes(fields[i].first));
      check_domain(vals[i], Domain::any, p, name);
    }
    pts.push_back({vals[0], vals[1]});
    where.push_back(SourcePos{display, line_no, fields[0].second});
    keys.push_back("");
  }
  check_points(pts, where, keys, SourcePos{display}, "");
  return pts;
}



Signal resolve_signal(const std::string& side_key, const SideState& st, const fs::path& base) {
  SourcePos tpos = st.table_pos;
  const Entry* type_e = st.find("type");
  if (!type_e)
    throw InputError(tpos, side_key + ".type", "missing required key",
                     "one of \"constant\", \"step\", \"ramp\", \"trapezoid\", \"table\"");
  const std::string type = kSignalTypes[choice_of(*type_e, side_key + ".type", kSignalTypes)];
  if (tpos.line == 0) tpos = type_e->value_pos;
  const auto& allowed = signal_keys(type);
  for (const auto& [name, e] : st.params) {
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    const std::string guess = closest(name, allowed);
    throw InputError(
        e.key_pos, side_key + "." + printable(name), "unknown key",
        guess.empty() ? "one of " + join(allowed, ", ") + " for a " + type + " signal"
                      : std::string(),
        {}, guess.empty() ? std::string() : "did you mean " + side_key + "." + guess + "?");
  }
  auto key = [&](std::string_view name) { return side_key + "." + std::string(name); };
  auto required = [&](std::string_view name, Domain d) {
    const Entry* e = st.find(name);
    if (!e)
      throw InputError(tpos, key(name), "missing required key", {}, {},
                       "a " + type + " signal needs " + join(signal_required(type), ", "));
    return number_of(*e, key(name), d);
  };
  auto optional = [&](std::string_view name, Domain d, double dflt) {
    const Entry* e = st.find(name);
    return e ? number_of(*e, key(name), d) : dflt;
  };

  if (type == "constant") return ConstantSignal{required("value", Domain::any)};
  if (type == "step") {
    StepSignal s;
    s.height = required("height", Domain::any);
    s.offset = optional("offset", Domain::any, 0.0);
    s.start_time = optional("start_time", Domain::nonnegative, 0.0);
    return s;
  }
  if (type == "ramp") {
    RampSignal s;
    s.height = required("height", Domain::any);
    s.duration = required("duration", Domain::nonnegative);
    s.offset = optional("offset", Domain::any, 0.0);
    s.start_time = optional("start_time", Domain::nonnegative, 0.0);
    return s;
  }
  if (type == "trapezoid") {
    TrapezoidSignal s;
    s.amplitude = required("amplitude", Domain::any);
    s.rising = required("rising", Domain::nonnegative);
    s.width = required("width", Domain::nonnegative);
    s.falling = required("falling", Domain::nonnegative);
    const double pulse = s.rising + s.width + s.falling;
    const Entry* period = st.find("period");
    const Entry* nperiod = st.find("nperiod");
    if (period) {
      s.period = number_of(*period, key("period"), Domain::positive);
      if (!(s.period >= pulse))
        throw InputError(period->value_pos, key("period"), "must be >= rising + width + falling",
                         ">= " + num_text(pulse), num_text(s.period));
      s.nperiod = -1;
    } else {
      if (!(pulse > 0.0))
        throw InputError(tpos, key("period"), "missing required key", "a period > 0", {},
                         "rising + width + falling is 0, so a single pulse has no length");
      if (!std::isfinite(pulse))
        throw InputError(tpos, key("period"), "rising + width + falling overflows", "a finite sum",
                         num_text(pulse));
      s.period = pulse;
      s.nperiod = 1;
    }
    if (nperiod) {
      const auto* i = nperiod->node->as_integer();
      if (!i)
        throw InputError(nperiod->value_pos, key("nperiod"), "must be an integer",
                         "an integer (< 0 repeats forever)", describe(*nperiod->node));
      const std::int64_t n = i->get();
      if (n == 0)
        throw InputError(nperiod->value_pos, key("nperiod"), "must not be 0",
                         "a positive count, or < 0 to repeat forever", "0");
      if (n > INT_MAX || n < INT_MIN)
        throw InputError(nperiod->value_pos, key("nperiod"), "out of range",
                         fmt::format("{} .. {}", INT_MIN, INT_MAX), fmt::format("{}", n));
      s.nperiod = static_cast<int>(n);
    }
    s.offset = optional("offset", Domain::any, 0.0);
    s.start_time = optional("start_time", Domain::nonnegative, 0.0);
    return s;
  }
  // table
  TableSignal s;
  const Entry* points = st.find("points");
  const Entry* file = st.find("file");
  if (points && file)
    throw InputError(file->key_pos, key("file"), "conflicts with " + key("points"),
                     "exactly one of points or file", "both");
  if (!points && !file)
    throw InputError(tpos, key("points"), "missing required key", "points or file", {},
                     "a table signal needs points = [[time, value], ...] or file = \"data.csv\"");
  if (points) {
    s.points = points_of(*points, key("points"));
  } else {
    const std::string name = string_of(*file, key("file"), "a CSV file path");
    const fs::path given(name);
    const fs::path full = given.is_absolute() || base.empty() ? given : base / given;
    std::string why;
    const auto text = read_file(full, why);
    if (!text)
      throw InputError(file->value_pos, key("file"), "cannot open table file (" + why + ")",
                       "a readable CSV file", in_quotes(name),
                       "looked for " + printable(full.string()) +
                           (given.is_absolute() ? ""
                            : base.empty()      ? " (relative to the working folder)"
                                                : " (relative to the scenario file's folder)"));
    s.points = parse_csv(*text, full.string());
  }
  s.offset = optional("offset", Domain::any, 0.0);
  s.start_time = optional("start_time", Domain::nonnegative, 0.0);
  return s;
}

[[noreturn]] void throw_parse_error(const toml::parse_error& e) {
  throw InputError(pos_of(e.source()), "", "invalid TOML: " + printable(e.description()));
}

/// A character toml++ must not see, and where it is.
struct UnsafeChar {
  std::uint32_t line = 0, column = 0;  ///< 1-based; the column counts characters
  std::string text;                    ///< the character, or its first byte if not UTF-8
  std::string where;                   ///< the context, for the message
};

/// Finds the first non-ASCII character in a place where toml++ 3.3 would classify it as
/// whitespace or not. Its is_non_ascii_horizontal_whitespace reaches __builtin_unreachable for
/// most of U+00A1..U+0499 and U+2C8E..U+3087 (undefined behaviour, found by fuzzing), and it is
/// called on every character toml++ scans outside a string: so non-ASCII text is allowed only in
/// comments and in strings that toml++ will read as strings, and such text is refused before it
/// is parsed. toml++ reads a quote as a string only where a key or a value starts; a bare value
/// (a number, a date, a word) is scanned up to a terminator (blank, newline, ] } , #), quotes and
/// brackets included, so a quote inside one opens nothing. A line-ending backslash in a
/// multi-line basic string makes toml++ test the characters after it too.
std::optional<UnsafeChar> find_unsafe_toml_char(std::string_view t) {
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };
  State st = State::normal;
  // Where we are between strings: in a key or a value, inside which containers ('[' arrays,
  // '{' inline tables), and whether a bare token is being scanned.
  std::vector<char> nest;
  bool value = false;      // a value is expected or being read (else a key)
  bool bare_key = false;   // inside a bare key segment
  bool bare_value = false; // inside a bare value token
  std::uint32_t line = 1, column = 1;
  std::size_t i = 0;
  if (t.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a UTF-8 byte order mark is allowed
  auto starts = [&](std::string_view what) { return t.substr(i, what.size()) == what; };
  auto is_blank = [&](std::size_t at) {
    return at < t.size() && (t[at] == ' ' || t[at] == '\t' || t[at] == '\r' || t[at] == '\n');
  };
  auto non_ascii = [&](std::size_t at) {
    return at < t.size() && static_cast<unsigned char>(t[at]) >= 0x80;
  };
  auto unsafe = [&](const char* where) {
    const auto lead = static_cast<unsigned char>(t[i]);
    std::size_t n = 1;
    if (lead >= 0xC2 && lead <= 0xF4) n = lead < 0xE0 ? 2 : lead < 0xF0 ? 3 : 4;
    bool utf8 = n > 1 && i + n <= t.size();
    for (std::size_t k = 1; utf8 && k < n; ++k)
      utf8 = (static_cast<unsigned char>(t[i + k]) & 0xC0) == 0x80;
    const std::string text = utf8 ? "'" + std::string(t.substr(i, n)) + "'"
                                  : fmt::format("byte 0x{:02X}", static_cast<unsigned>(lead));
    return UnsafeChar{line, column, text, where};
  };
  // advances n bytes, keeping the position (columns count UTF-8 lead bytes only)
  auto step = [&](std::size_t n = 1) {
    for (; n > 0 && i < t.size(); --n, ++i) {
      const auto c = static_cast<unsigned char>(t[i]);
      if (c == '\n') {
        ++line;
        column = 1;
      } else if ((c & 0xC0) != 0x80) {
        ++column;
      }
    }
  };
  auto is_key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  };
  while (i < t.size()) {
    const char c = t[i];
    switch (st) {
      case State::normal: {
        if (non_ascii(i)) return unsafe("outside a string or comment");
        if (bare_value) {  // scanned to a terminator, whatever it holds
          if (!(is_blank(i) || c == ']' || c == '}' || c == ',' || c == '#')) break;
          bare_value = false;
        }
        if (bare_key && !is_key_char(c)) {
          bare_key = false;
          // a quote right after a key segment is an error for toml++; open nothing there
          if (c == '"' || c == '\'') break;
        }
        if (c == '#') {
          st = State::comment;
        } else if (c == '\n') {
          if (nest.empty()) value = false;
        } else if (c == ' ' || c == '\t' || c == '\r') {
        } else if (!value) {  // a key, a dotted key or a table header
          if (c == '=') {
            value = true;
          } else if (starts("\"\"\"") || starts("'''")) {
            step(2);
            st = c == '"' ? State::ml_basic : State::ml_literal;
          } else if (c == '"') {
            st = State::basic;
          } else if (c == '\'') {
            st = State::literal;
          } else if (c == '}' && !nest.empty() && nest.back() == '{') {
            nest.pop_back();
            value = true;  // the inline table was a value
          } else if (is_key_char(c)) {
            bare_key = true;
          }
        } else {  // a value
          if (starts("\"\"\"") || starts("'''")) {
            step(2);
            st = c == '"' ? State::ml_basic : State::ml_literal;
          } else if (c == '"') {
            st = State::basic;
          } else if (c == '\'') {
            st = State::literal;
          } else if (c == '[') {
            nest.push_back('[');
          } else if (c == '{') {
            nest.push_back('{');
            value = false;
          } else if (c == ']' || c == '}') {
            if (!nest.empty()) nest.pop_back();
          } else if (c == ',') {
            if (!nest.empty() && nest.back() == '{') value = false;
          } else {
            bare_value = true;
          }
        }
        break;
      }
      case State::comment:
        if (c == '\n') {
          st = State::normal;
          if (nest.empty()) value = false;
        }
        break;
      case State::basic:
        if (c == '\\' && i + 1 < t.size() && t[i + 1] != '\n') {
          step();  // the escaped character cannot end the string
        } else if (c == '"' || c == '\n') {
          st = State::normal;
          if (c == '\n' && nest.empty()) value = false;
        }
        break;
      case State::literal:
        if (c == '\'' || c == '\n') {
          st = State::normal;
          if (c == '\n' && nest.empty()) value = false;
        }
        break;
      case State::ml_basic:
        if (c == '\\') {
          step();
          if (non_ascii(i)) return unsafe("right after a backslash in a multi-line string");
          if (is_blank(i)) {
            // a line-ending backslash: toml++ tests each following character for whitespace
            while (is_blank(i)) step();
            if (non_ascii(i)) return unsafe("after a line-ending backslash in a multi-line string");
            continue;
          }
        } else if (starts("\"\"\"")) {
          step(2);
          st = State::normal;
        }
        break;
      case State::ml_literal:
        if (starts("'''")) {
          step(2);
          st = State::normal;
        }
        break;
    }
    step();
  }
  return std::nullopt;
}

/// Parses TOML text, refusing first what toml++ cannot take safely (find_unsafe_toml_char).
toml::table parse_toml(std::string_view text, const std::string& display) {
  check_toml_text(text, display);
  try {
    return toml::parse(text, std::string_view(display));
  } catch (const toml::parse_error& e) {
    throw_parse_error(e);
  }
}

bool is_bare_key_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

/// Parses one --set argument "KEY=VALUE" into a one-entry document named "--set #N".
toml::table parse_set(const std::string& arg, std::size_t n) {
  const std::string name = fmt::format("--set #{}", n);
  const auto eq = arg.find('=');
  if (eq == std::string::npos)
    throw InputError(SourcePos{name}, "", "must be KEY=VALUE",
                     "KEY=VALUE such as motor.inductance=0.00066", in_quotes(arg));
  // The key: dotted bare keys only (every scenario key is one).
  const std::string_view key_text = trim(std::string_view(arg).substr(0, eq));
  std::vector<std::string> segments;
  bool valid = !key_text.empty();
  for (std::size_t b = 0; valid && b <= key_text.size();) {
    auto d = key_text.find('.', b);
    if (d == std::string_view::npos) d = key_text.size();
    const std::string_view seg = trim(key_text.substr(b, d - b));
    valid = !seg.empty() && std::all_of(seg.begin(), seg.end(), is_bare_key_char);
    segments.emplace_back(seg);
    b = d + 1;
  }
  if (!valid) {
    const auto lead = arg.find_first_not_of(" \t");
    const SourcePos where{
        name, 1,
        static_cast<std::uint32_t>(lead == std::string::npos || lead >= eq ? 1 : lead + 1)};
    const std::string guess = closest(key_text, scenario_keys());
    throw InputError(where, printable(key_text), "unknown key",
                     guess.empty() ? "a dotted key such as motor.resistance" : std::string(), {},
                     guess.empty() ? std::string() : "did you mean " + guess + "?");
  }
  std::optional<toml::table> parsed;
  if (!find_unsafe_toml_char(arg)) {
    try {
      parsed = toml::parse(std::string_view(arg), std::string_view(name));
    } catch (const toml::parse_error&) {
    }
  }
  toml::table doc;
  if (parsed) {
    doc = std::move(*parsed);
  } else {
    // Not a TOML value: take it as a bare string, keeping the value's column.
    const std::string_view value = std::string_view(arg).substr(eq + 1);
    const auto lead = value.find_first_not_of(" \t");
    const std::string text =
        arg.substr(0, eq + 1) +
        std::string(value.substr(0, lead == std::string_view::npos ? value.size() : lead)) +
        toml_quote(trim(value));
    doc = parse_toml(text, name);
  }
  // Exactly one KEY = VALUE (a newline in the argument could have smuggled in more).
  const toml::table* t = &doc;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const toml::node* child = t->size() == 1 ? t->get(segments[i]) : nullptr;
    if (!child)
      throw InputError(SourcePos{name, 1, 1}, "", "must be a single KEY=VALUE", "KEY=VALUE",
                       in_quotes(arg));
    if (i + 1 < segments.size()) {
      t = child->as_table();
      if (!t)
        throw InputError(SourcePos{name, 1, 1}, "", "must be a single KEY=VALUE", "KEY=VALUE",
                         in_quotes(arg));
    }
  }
  return doc;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Public API

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"preset"};
    for (const auto& sec : sections())
      for (const auto& name : sec.keys) k.push_back(sec.name + "." + name);
    k.push_back("motion");
    return k;
  }();
  return keys;
}

std::vector<TablePoint> read_table_csv(const fs::path& path, const std::string& display_name) {
  std::string why;
  const auto text = read_file(path, why);
  if (!text)
    throw InputError(SourcePos{display_name}, "", "cannot open table file (" + why + ")",
                     "a readable CSV file", in_quotes(path.string()));
  return parse_csv(*text, display_name);
}

MotionSpec resolve_motion(const SideState& st, const RobotParams& r) {
  const std::string mk = "motion";
  SourcePos tpos = st.table_pos;
  const Entry* type_e = st.find("type");
  if (!type_e)
    throw InputError(tpos, "motion.type", "missing required key",
                     "one of \"trapezoid\", \"speed_table\", \"wheel_table\"");
  const std::string type = kMotionTypes[choice_of(*type_e, "motion.type", kMotionTypes)];
  if (tpos.line == 0) tpos = type_e->value_pos;
  const auto& allowed = motion_keys(type);
  for (const auto& [name, e] : st.params) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      throw_unknown_key(e.key_pos, mk, name, allowed);
  }
  auto key = [&](std::string_view name) { return mk + "." + std::string(name); };
  const double nan = std::nan("");
  auto optional = [&](std::string_view name, Domain d) {
    const Entry* e = st.find(name);
    return e ? number_of(*e, key(name), d) : nan;
  };
  MotionSpec spec;
  if (type == "trapezoid") {
    TrapezoidRequest q;
    const Entry* dist = st.find("distance");
    const Entry* ang = st.find("angle");
    if ((dist != nullptr) == (ang != nullptr))
      throw InputError(dist ? dist->key_pos : tpos, dist ? key("distance") : mk,
                       dist ? "give distance or angle, not both" : "missing required key",
                       "distance (m) for a straight line or an arc, or angle (rad) to rotate in place");
    if (ang) {
      q.path = PathKind::rotate;
      q.target = number_of(*ang, key("angle"), Domain::nonzero);
      if (const Entry* rad = st.find("radius"))
        throw InputError(rad->key_pos, key("radius"), "only allowed with distance (an arc)", "no radius with angle");
    } else {
      q.target = number_of(*dist, key("distance"), Domain::nonzero);
      if (const Entry* rad = st.find("radius")) {
        q.path = PathKind::arc;
        q.radius = number_of(*rad, key("radius"), Domain::nonzero);
      }
    }
    q.duration = optional("duration", Domain::positive);
    q.accel_fraction = optional("accel_fraction", Domain::accel_fraction);
    q.max_speed = optional("max_speed", Domain::positive);
    q.max_accel = optional("max_accel", Domain::positive);
    q.start_time = st.find("start_time") ? number_of(*st.find("start_time"), key("start_time"), Domain::nonnegative) : 0.0;
    try {
      spec.profile = make_trapezoid_motion(q);
    } catch (const std::invalid_argument& e) {
      throw InputError(tpos, mk, e.what(), "", "",
                       "a trapezoid takes duration and accel_fraction, or max_speed and max_accel");
    }
    spec.trapezoid = q;
    return spec;
  }
  // tables: points = [[t, a, b], ...], strictly increasing t, at least 2 rows
  const Entry* pe = st.find("points");
  if (!pe) throw InputError(tpos, key("points"), "missing required key", "an array of [time, a, b] rows");
  const toml::array* a = pe->node->as_array();
  const std::string cols = type == "speed_table" ? "[time, speed, yaw_rate]" : "[time, wheel_speed_right, wheel_speed_left]";
  if (!a) throw InputError(pe->value_pos, key("points"), "must be an array of rows", cols + " rows", describe(*pe->node));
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
      v[j] = number_at(*row->get(j), pos_of(row->get(j)->source()), fmt::format("{}[{}]", k, j), Domain::any);
    if (!t.empty() && !(v[0] > t.back()))
      throw InputError(pos_of(el.source()), k, "time not increasing",
                       "a time > " + num_text(t.back()) + " (times strictly increasing)", num_text(v[0]));
    if (v[0] < 0.0) throw InputError(pos_of(row->get(0)->source()), k + "[0]", "must be >= 0", ">= 0", num_text(v[0]));
    t.push_back(v[0]);
    c1.push_back(v[1]);
    c2.push_back(v[2]);
    spec.points.push_back(v);
  }
  if (t.size() < 2) throw InputError(pe->value_pos, key("points"), "needs at least 2 rows", "2 or more rows", fmt::format("{}", t.size()));
  TableMotion tm;
  tm.columns = type == "speed_table" ? TableColumns::speed_yaw_rate : TableColumns::wheel_speeds;
  tm.first = make_cubic_spline(t, c1);
  tm.second = make_cubic_spline(t, c2);
  spec.profile = tm;
  (void)r;
  return spec;
}

namespace {

/// Pass 1 of loading, kept: the parsed documents (which own the nodes the entries point at) and
/// what was collected from them.
struct TemplateData {
  std::deque<toml::table> docs;
  Collected collected;
  std::optional<fs::path> file;
  std::optional<std::string> preset_override;
  std::size_t sets = 0;  ///< --set documents already walked (numbering continues after them)
};

Scenario resolve_scenario(const Collected& c, const std::optional<fs::path>& file,
                          const std::optional<std::string>& preset_override);

// Limits shared by the parser and by NumericOverride.
constexpr double kMaxRows = 1e8;
constexpr double kMaxPeriods = 1e6;

double trapezoid_periods(const TrapezoidSignal& t, double duration) {
  return std::max(0.0, duration - t.start_time) / t.period;
}

bool too_many_periods(const TrapezoidSignal& t, double periods) {
  return periods > kMaxPeriods && (t.nperiod < 0 || t.nperiod > kMaxPeriods);
}

/// The smallest eigenvalue of the drive's inertia: J_d + m r^2 / 2 and J_d + I r^2 / (2 b^2)
/// (planar), J_d + m_s r^2 (per wheel), as the drive model computes it.
double drive_inertia(const RobotParams& r) { return make_drive_model(r).min_inertia(); }

/// A plain numeric key of a resolved scenario: its name, domain and field.
struct NumericField {
  const char* key;
  Domain domain;
  void (*set)(Scenario&, double);
};

#define DDMR_FIELD(KEY, DOMAIN, EXPR) \
  NumericField { KEY, Domain::DOMAIN, [](Scenario& s, double v) { EXPR = v; } }

const std::vector<NumericField>& numeric_fields() {
  static const std::vector<NumericField> f = {
      DDMR_FIELD("motor.resistance", positive, s.robot.motor.resistance),
      DDMR_FIELD("motor.inductance", nonnegative, s.robot.motor.inductance),
      DDMR_FIELD("motor.torque_constant", positive, s.robot.motor.torque_constant),
      DDMR_FIELD("motor.back_emf_constant", positive, s.robot.motor.back_emf_constant),
      DDMR_FIELD("motor.rotor_inertia", nonnegative, s.robot.motor.rotor_inertia),
      DDMR_FIELD("motor.viscous_friction", nonnegative, s.robot.motor.viscous_friction),
      DDMR_FIELD("gear.ratio", positive, s.robot.gear_ratio),
      DDMR_FIELD("wheel.radius", positive, s.robot.wheel_radius),
      DDMR_FIELD("wheel.mass", nonnegative, s.robot.wheel_mass),
      DDMR_FIELD("wheel.inertia", nonnegative, s.robot.wheel_inertia),
      DDMR_FIELD("wheel.inertia_diameter", nonnegative, s.robot.wheel_inertia_diameter),
      DDMR_FIELD("chassis.mass", nonnegative, s.robot.chassis_mass),
      DDMR_FIELD("chassis.inertia", nonnegative, s.robot.chassis_inertia),
      DDMR_FIELD("chassis.com_offset", any, s.robot.chassis_com_offset),
      DDMR_FIELD("payload.mass", nonnegative, s.robot.payload_mass),
      DDMR_FIELD("payload.offset", any, s.robot.payload_offset),
      DDMR_FIELD("geometry.wheel_separation", positive, s.robot.wheel_separation),
      DDMR_FIELD("simulation.duration", positive, s.simulation.duration),
      DDMR_FIELD("simulation.output_interval", positive, s.simulation.output_interval),
      DDMR_FIELD("simulation.rtol", rtol, s.simulation.rtol),
      DDMR_FIELD("simulation.atol", positive, s.simulation.atol),
      DDMR_FIELD("initial.x", any, s.initial.x),
      DDMR_FIELD("initial.y", any, s.initial.y),
      DDMR_FIELD("initial.heading", any, s.initial.heading),
      DDMR_FIELD("supply.voltage", positive, s.supply.voltage),
      DDMR_FIELD("supply.regen_efficiency", unit_interval, s.supply.regen_efficiency),
      DDMR_FIELD("control.kp", nonnegative, s.control.kp),
      DDMR_FIELD("control.ki", nonnegative, s.control.ki),
  };
  return f;
}

#undef DDMR_FIELD

/// The level parameters of an input signal (value, height, amplitude, offset): they change no
/// timing, so they can be set directly. Throws when the side's signal has no such parameter.
void set_signal_level(Signal& sig, const char* side, std::string_view name, double v) {
  auto fail = [&] {
    throw InputError(SourcePos{}, fmt::format("input.{}.{}", side, name), "unknown key for this signal type");
  };
  std::visit(Overloaded{
                 [&](ConstantSignal& c) { name == "value" ? void(c.value = v) : fail(); },
                 [&](StepSignal& t) {
                   if (name == "height") t.height = v;
                   else if (name == "offset") t.offset = v;
                   else fail();
                 },
                 [&](RampSignal& t) {
                   if (name == "height") t.height = v;
                   else if (name == "offset") t.offset = v;
                   else fail();
                 },
                 [&](TrapezoidSignal& t) {
                   if (name == "amplitude") t.amplitude = v;
                   else if (name == "offset") t.offset = v;
                   else fail();
                 },
                 [&](TableSignal& t) { name == "offset" ? void(t.offset = v) : fail(); },
             },
             sig);
}

#define DDMR_LEVEL(SIDE, NAME)                                                              \
  NumericField {                                                                            \
    "input." #SIDE "." #NAME, Domain::any,                                                  \
        [](Scenario& s, double v) { set_signal_level(s.input_##SIDE, #SIDE, #NAME, v); } \
  }

const std::vector<NumericField>& level_fields() {
  static const std::vector<NumericField> f = {
      DDMR_LEVEL(right, value),  DDMR_LEVEL(right, height), DDMR_LEVEL(right, amplitude),
      DDMR_LEVEL(right, offset), DDMR_LEVEL(left, value),   DDMR_LEVEL(left, height),
      DDMR_LEVEL(left, amplitude), DDMR_LEVEL(left, offset),
  };
  return f;
}

#undef DDMR_LEVEL

/// Every numeric field, the plain ones first, then the signal levels.
const NumericField& numeric_field(std::size_t i) {
  const auto& plain = numeric_fields();
  return i < plain.size() ? plain[i] : level_fields()[i - plain.size()];
}

}  // namespace

std::optional<NumericOverride> NumericOverride::find(std::string_view key) {
  const std::size_t n = numeric_fields().size() + level_fields().size();
  for (std::size_t i = 0; i < n; ++i) {
    if (key == numeric_field(i).key) return NumericOverride(i);
  }
  return std::nullopt;
}

const char* NumericOverride::key() const { return numeric_field(index_).key; }

void NumericOverride::apply(Scenario& s, double value) const {
  const NumericField& f = numeric_field(index_);
  check_domain(value, f.domain, SourcePos{}, f.key);
  f.set(s, value);
}

void check_scenario_limits(const Scenario& s) {
  const SimulationSettings& sim = s.simulation;
  if (const double rows = sim.duration / sim.output_interval; !(rows <= kMaxRows)) {
    throw InputError(SourcePos{}, "simulation.output_interval", "too many output rows",
                     "duration / output_interval <= 1e8", num_text(rows) + " rows");
  }
  for (const auto& [side, sig] : {std::pair{"input.right", &s.input_right},
                                  std::pair{"input.left", &s.input_left}}) {
    const auto* t = std::get_if<TrapezoidSignal>(sig);
    if (t == nullptr) continue;
    if (const double periods = trapezoid_periods(*t, sim.duration); too_many_periods(*t, periods)) {
      throw InputError(SourcePos{}, std::string(side) + ".period",
                       "too many periods in the run (each has four corners to step onto)",
                       "(duration - start_time) / period <= 1e6", num_text(periods) + " periods");
    }
  }
  if (s.robot.side_mass && s.robot.dynamics != DynamicsModel::per_wheel) {
    throw InputError(SourcePos{}, "dynamics.side_mass", "only allowed with the per_wheel model",
                     "dynamics.model = \"per_wheel\"", in_quotes(dynamics_model_name(s.robot.dynamics)));
  }
  if (const double inertia = drive_inertia(s.robot); !(inertia > 0.0)) {
    throw InputError(SourcePos{}, "robot", "the drive has no inertia, so its acceleration is undefined",
                     "J_d + m r^2 / 2 > 0", num_text(inertia) + " kg*m^2",
                     "give motor.rotor_inertia, wheel.mass or chassis.mass a value > 0");
  }
}

namespace {

/// Pass 1: reads the file and walks it and the --set flags.
std::shared_ptr<TemplateData> collect(const std::optional<fs::path>& file,
                                      const std::optional<std::string>& preset_override,
                                      const std::vector<std::string>& sets) {
  auto impl = std::make_shared<TemplateData>();
  impl->file = file;
  impl->preset_override = preset_override;
  std::deque<toml::table>& docs = impl->docs;
  Collected& c = impl->collected;
  const Scenario base_default = default_scenario(presets().front());
  docs.push_back(signal_table(base_default.input_right));
  c.walk_signal("right", docs.back(), false);
  docs.push_back(signal_table(base_default.input_left));
  c.walk_signal("left", docs.back(), false);

  if (file) {
    const std::string display = file->string();
    std::string why;
    const auto text = read_file(*file, why);
    if (!text) throw InputError(SourcePos{display}, "", "cannot open scenario file (" + why + ")");
    docs.push_back(parse_toml(*text, display));
    c.walk(docs.back(), false);
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    docs.push_back(parse_set(sets[i], i + 1));
    c.walk(docs.back(), true);
  }
  impl->sets = sets.size();
  return impl;
}

}  // namespace

ScenarioTemplate::ScenarioTemplate(const std::optional<fs::path>& file,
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

Scenario load_scenario(const std::optional<fs::path>& file,
                       const std::optional<std::string>& preset_override,
                       const std::vector<std::string>& sets) {
  const auto data = collect(file, preset_override, sets);
  return resolve_scenario(data->collected, file, preset_override);
}

namespace {

Scenario resolve_scenario(const Collected& c, const std::optional<fs::path>& file,
                          const std::optional<std::string>& preset_override) {
  // Pass 2: resolve. The preset first: --preset, else the `preset` key, else the first preset.
  std::vector<std::string> names;
  for (const auto& p : presets()) names.push_back(p.name);
  std::vector<std::string> quoted_names;
  for (const auto& n : names) quoted_names.push_back(in_quotes(n));
  const Preset* preset = &presets().front();
  if (preset_override) {
    preset = find_preset(*preset_override);
    if (!preset) {
      const std::string guess = closest(*preset_override, names);
      throw InputError(SourcePos{"--preset"}, "", "unknown preset",
                       "one of " + join(quoted_names, ", "), in_quotes(*preset_override),
                       guess.empty() ? std::string() : "did you mean " + in_quotes(guess) + "?");
    }
  } else if (const Entry* e = c.find("preset")) {
    preset = &presets()[choice_of(*e, "preset", names, "unknown preset")];
  }

  Scenario s = default_scenario(*preset);
  s.source = file ? file->string() : std::string();
  RobotParams& r = s.robot;

  auto number = [&](const std::string& key, Domain d, double& out) {
    if (const Entry* e = c.find(key)) out = number_of(*e, key, d);
  };
  auto optional_number = [&](const std::string& key, Domain d, std::optional<double>& out) {
    if (const Entry* e = c.find(key)) out = number_of(*e, key, d);
  };
  number("motor.resistance", Domain::positive, r.motor.resistance);
  number("motor.inductance", Domain::nonnegative, r.motor.inductance);
  number("motor.torque_constant", Domain::positive, r.motor.torque_constant);
  number("motor.back_emf_constant", Domain::positive, r.motor.back_emf_constant);
  number("motor.rotor_inertia", Domain::nonnegative, r.motor.rotor_inertia);
  number("motor.viscous_friction", Domain::nonnegative, r.motor.viscous_friction);
  number("gear.ratio", Domain::positive, r.gear_ratio);
  number("wheel.radius", Domain::positive, r.wheel_radius);
  number("wheel.mass", Domain::nonnegative, r.wheel_mass);
  optional_number("wheel.inertia", Domain::nonnegative, r.wheel_inertia);
  optional_number("wheel.inertia_diameter", Domain::nonnegative, r.wheel_inertia_diameter);
  number("chassis.mass", Domain::nonnegative, r.chassis_mass);
  optional_number("chassis.inertia", Domain::nonnegative, r.chassis_inertia);
  number("chassis.com_offset", Domain::any, r.chassis_com_offset);
  number("payload.mass", Domain::nonnegative, r.payload_mass);
  number("payload.offset", Domain::any, r.payload_offset);
  number("geometry.wheel_separation", Domain::positive, r.wheel_separation);
  if (const Entry* e = c.find("dynamics.model")) {
    r.dynamics = choice_of(*e, "dynamics.model", {"planar", "per_wheel"}) == 0
                     ? DynamicsModel::planar
                     : DynamicsModel::per_wheel;
  }
  if (const Entry* e = c.find("dynamics.side_mass")) {
    if (r.dynamics != DynamicsModel::per_wheel)
      throw InputError(e->key_pos, "dynamics.side_mass", "only allowed with the per_wheel model",
                       "dynamics.model = \"per_wheel\"",
                       in_quotes(dynamics_model_name(r.dynamics)));
    r.side_mass = number_of(*e, "dynamics.side_mass", Domain::nonnegative);
  }

  SimulationSettings& sim = s.simulation;
  number("simulation.duration", Domain::positive, sim.duration);
  number("simulation.output_interval", Domain::positive, sim.output_interval);
  number("simulation.rtol", Domain::rtol, sim.rtol);
  number("simulation.atol", Domain::positive, sim.atol);
  if (const Entry* e = c.find("simulation.method")) {
    static const std::vector<std::string> methods = {"auto", "dopri5", "rosenbrock4"};
    const std::size_t i = choice_of(*e, "simulation.method", methods);
    sim.method = i == 0   ? IntegratorMethod::automatic
                 : i == 1 ? IntegratorMethod::dopri5
                          : IntegratorMethod::rosenbrock4;
  }
  if (const double rows = sim.duration / sim.output_interval; !(rows <= kMaxRows)) {
    std::string key = "simulation.output_interval";
    const Entry* e = c.find(key);
    if (!e) {
      key = "simulation.duration";
      e = c.find(key);
    }
    throw InputError(e ? e->value_pos : SourcePos{}, key, "too many output rows",
                     "duration / output_interval <= 1e8", num_text(rows) + " rows");
  }

  // An inductance whose L/R is below a nanosecond changes nothing measurable (the mechanical time
  // constant is ~0.1 s) and, when tiny enough, makes R/L overflow: 0 is the same model, exactly.
  constexpr double kMinElectricalTimeConstant = 1e-9;
  if (const double L = r.motor.inductance, R = r.motor.resistance;
      L > 0.0 && !(L / R >= kMinElectricalTimeConstant)) {
    const Entry* e = c.find("motor.inductance");
    throw InputError(e ? e->value_pos : SourcePos{}, "motor.inductance",
                     fmt::format("the electrical time constant L/R = {:.3g} s is below 1 ns", L / R),
                     fmt::format("0, or L >= {:.3g} H (L/R >= 1e-9 s)", kMinElectricalTimeConstant * R),
                     num_text(L),
                     fmt::format("inductance {} H makes the electrical time constant {:.3g} s; use 0 "
                                 "to neglect it",
                                 num_text(L), L / R));
  }
  // dopri5 is held at its stability limit, about 3.3 L/R, whatever the tolerance.
  if (const double L = r.motor.inductance; sim.method == IntegratorMethod::dopri5 && L > 0.0) {
    const double steps = sim.duration * r.motor.resistance / (3.3 * L);
    static_assert(IntegratorSettings{}.max_steps == 100000000, "the message says 1e8");
    const double budget = static_cast<double>(IntegratorSettings{}.max_steps);
    if (steps > budget) {
      const Entry* e = c.find("simulation.method");
      throw InputError(e ? e->value_pos : SourcePos{}, "simulation.method",
                       fmt::format("dopri5 would exceed the step budget: the electrical time "
                                   "constant L/R = {:.3g} s holds its step near 3.3 L/R",
                                   L / r.motor.resistance),
                       "at most 1e8 steps",
                       fmt::format("about {:.2g} steps", steps),
                       "use \"rosenbrock4\" or \"auto\" for a stiff motor, or motor.inductance = 0 "
                       "to neglect the inductance");
    }
  }

  number("initial.x", Domain::any, s.initial.x);
  number("initial.y", Domain::any, s.initial.y);
  number("initial.heading", Domain::any, s.initial.heading);

  const fs::path base = file ? file->parent_path() : fs::path();
  s.input_right = resolve_signal("input.right", c.right, base);
  s.input_left = resolve_signal("input.left", c.left, base);

  number("supply.voltage", Domain::positive, s.supply.voltage);
  number("supply.regen_efficiency", Domain::unit_interval, s.supply.regen_efficiency);
  optional_number("control.kp", Domain::nonnegative, s.control.kp);
  optional_number("control.ki", Domain::nonnegative, s.control.ki);
  if (c.motion_given) {
    if (c.input_given) {
      throw InputError(*c.motion_given, "motion", "cannot be given together with input",
                       "either [input] (motor voltages) or [motion] (a velocity profile)", "both",
                       "a motion scenario drives the motors by speed control");
    }
    s.motion = resolve_motion(c.motion, r);
    if (!c.find("simulation.duration")) s.simulation.duration = motion_end_time(s.motion->profile);
    if (const double rows = s.simulation.duration / s.simulation.output_interval; !(rows <= 1e8)) {
      throw InputError(c.motion.table_pos, "motion", "too many output rows for the profile's duration",
                       "duration / output_interval <= 1e8", num_text(rows) + " rows");
    }
  }

  // A repeating trapezoid has four corners a period; the integrator stops at each.
  for (const auto& [side, sig, st] : {std::tuple{"input.right", &s.input_right, &c.right},
                                      std::tuple{"input.left", &s.input_left, &c.left}}) {
    const auto* t = std::get_if<TrapezoidSignal>(sig);
    if (t == nullptr) continue;
    const double periods = trapezoid_periods(*t, sim.duration);
    if (too_many_periods(*t, periods)) {
      const Entry* e = st->find("period");
      throw InputError(e ? e->value_pos : st->table_pos, std::string(side) + ".period",
                       "too many periods in the run (each has four corners to step onto)",
                       "(duration - start_time) / period <= 1e6", num_text(periods) + " periods");
    }
  }

  // The drive must have inertia: the eigenvalues of (M + J_d 1) are J_d + m r^2 / 2 and
  // J_d + I r^2 / (2 b^2); per wheel it is J_d + m_s r^2.
  const double inertia = drive_inertia(r);
  if (!(inertia > 0.0)) {
    throw InputError(SourcePos{file ? file->string() : std::string("--set"), 0, 0}, "robot",
                     "the drive has no inertia, so its acceleration is undefined",
                     "J_d + m r^2 / 2 > 0", num_text(inertia) + " kg*m^2",
                     "give motor.rotor_inertia, wheel.mass or chassis.mass a value > 0");
  }
  return s;
}

}  // namespace

std::string scenario_to_toml(const Scenario& s) {
  const RobotParams& r = s.robot;
  std::string out;
  auto line = [&](std::string_view key, const std::string& value, std::string_view comment) {
    std::string kv = fmt::format("{} = {}", key, value);
    if (!comment.empty()) {
      kv.resize(std::max<std::size_t>(30, kv.size() + 2), ' ');
      kv += "# ";
      kv += comment;
    }
    out += kv + "\n";
  };
  auto num = [&](std::string_view key, double v, std::string_view comment) {
    line(key, toml_float(v), comment);
  };

  out += "# ddmr scenario, fully resolved: every value is explicit (SI units).\n";
  out +=
      "# Edit any value and run it with `ddmr simulate FILE`; docs/scenario.md lists every key.\n";
  if (!s.source.empty()) out += "# Resolved from " + printable(s.source) + "\n";
  out += "\n";
  line("preset", toml_quote(s.preset), "robot the values below started from");

  out += "\n[motor]  # DC motor, motor side of the gear\n";
  num("resistance", r.motor.resistance, "R, ohm (> 0)");
  num("inductance", r.motor.inductance, "L, H (>= 0; 0 = current follows the voltage at once)");
  num("torque_constant", r.motor.torque_constant, "K_t, N*m/A (> 0)");
  num("back_emf_constant", r.motor.back_emf_constant, "K_e, V*s/rad (> 0)");
  num("rotor_inertia", r.motor.rotor_inertia, "J_m, kg*m^2 (>= 0)");
  num("viscous_friction", r.motor.viscous_friction, "B_m, N*m*s/rad (>= 0)");

  out += "\n[gear]\n";
  num("ratio", r.gear_ratio, "n, motor speed / wheel speed (> 0)");

  out += "\n[wheel]\n";
  num("radius", r.wheel_radius, "r, m (> 0)");
  num("mass", r.wheel_mass, "m_w, kg, one wheel with its motor (>= 0)");
  num("inertia", derived_wheel_inertia(r), "I_w, kg*m^2, about the axle (>= 0)");
  num("inertia_diameter", derived_wheel_inertia_diameter(r),
      "I_m, kg*m^2, about a diameter (>= 0)");

  out += "\n[chassis]\n";
  num("mass", r.chassis_mass, "m_c, kg, without the wheels (>= 0)");
  num("inertia", derived_chassis_inertia(r), "I_c, kg*m^2, yaw, about its centre of mass (>= 0)");
  num("com_offset", r.chassis_com_offset, "d, m, centre of mass ahead of the axle centre");

  out += "\n[payload]\n";
  num("mass", r.payload_mass, "m_p, kg (>= 0)");
  num("offset", r.payload_offset, "d_p, m, ahead of the axle centre");

  out += "\n[geometry]\n";
  num("wheel_separation", r.wheel_separation, "W, m, track (> 0)");

  out += "\n[dynamics]\n";
  line("model", toml_quote(dynamics_model_name(r.dynamics)), "\"planar\" or \"per_wheel\"");
  if (r.dynamics == DynamicsModel::per_wheel)
    num("side_mass", derived_side_mass(r), "m_s, kg, mass one drive pushes (>= 0)");

  out += "\n[simulation]\n";
  num("duration", s.simulation.duration, "s (> 0)");
  num("output_interval", s.simulation.output_interval, "s between output rows (> 0)");
  num("rtol", s.simulation.rtol, "relative tolerance, (0, 0.1)");
  num("atol", s.simulation.atol, "absolute tolerance, SI unit of each state (> 0)");
  line("method", toml_quote(integrator_method_name(s.simulation.method)),
       "\"auto\", \"dopri5\" or \"rosenbrock4\"");

  out += "\n[initial]  # pose of the axle midpoint; the robot starts at rest\n";
  num("x", s.initial.x, "m");
  num("y", s.initial.y, "m");
  num("heading", s.initial.heading, "rad, counter-clockwise from the x axis");

  out += "\n[supply]\n";
  num("voltage", s.supply.voltage, "V, the speed controller saturates at +-voltage (> 0)");
  num("regen_efficiency", s.supply.regen_efficiency,
      "share of the returned energy the source takes back, [0, 1]");
  if (s.control.kp || s.control.ki) {
    out += "\n[control]  # PI speed controller (motion scenarios); omitted gains are derived\n";
    if (s.control.kp) num("kp", *s.control.kp, "V per rad/s (>= 0)");
    if (s.control.ki) num("ki", *s.control.ki, "V per rad (>= 0)");
  }

  if (s.motion) {
    out += "\n[motion]  # velocity profile, driven by speed control (instead of [input])\n";
    if (const auto& q = s.motion->trapezoid) {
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
    } else {
      const auto& tab = std::get<TableMotion>(s.motion->profile);
      const bool speed = tab.columns == TableColumns::speed_yaw_rate;
      line("type", speed ? "\"speed_table\"" : "\"wheel_table\"",
           speed ? "rows [t s, speed m/s, yaw rate rad/s]" : "rows [t s, w_R rad/s, w_L rad/s]");
      std::string pts = "[";
      for (std::size_t i = 0; i < s.motion->points.size(); ++i) {
        const auto& row = s.motion->points[i];
        pts += fmt::format("{}[{}, {}, {}]", i ? ", " : "", toml_float(row[0]), toml_float(row[1]),
                           toml_float(row[2]));
      }
      line("points", pts + "]", {});
    }
    return out;
  }

  out += "\n[input]  # motor voltages in V; times in s\n";
  for (const auto& [side, sig] :
       {std::pair{"right", &s.input_right}, std::pair{"left", &s.input_left}}) {
    std::string t = "{ ";
    bool first = true;
    for (const auto& [k, v] : signal_params(*sig, false)) {
      if (!first) t += ", ";
      first = false;
      t += k + " = " + param_text(v);
    }
    line(side, t + " }", {});
  }
  return out;
}

void check_toml_text(std::string_view text, const std::string& display) {
  if (const auto bad = find_unsafe_toml_char(text)) {
    throw InputError(SourcePos{display, bad->line, bad->column}, "",
                     "invalid TOML: unexpected character " + bad->text + " " + bad->where,
                     "non-ASCII text only inside strings and comments");
  }
}

}  // namespace ddmr
