// Scenario values: one TOML node to a number, a string or a choice, checked against its domain,
// and the TOML text of a value (internal.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

using text::closest;
using text::in_quotes;
using text::join;
using text::num_text;
using text::printable;
using text::read_file;

// Formatting helpers

/// A double as a TOML float literal: always has a '.', an exponent or is inf/nan.
std::string toml_float(double v) {
  std::string s = num_text(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "12" -> "12.0", "-0" -> "-0.0"
  return s;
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
// Numbers, strings and choices, checked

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
    case Domain::efficiency:
      if (!(v > 0.0 && v <= 1.0))
        throw InputError(where, key, "must be in (0, 1]", "0 < value <= 1", num_text(v));
      break;
    case Domain::slope:
      if (!(std::abs(v) < 1.57079632679489661923))
        throw InputError(where, key, "must be in (-pi/2, pi/2)", "a slope in rad, between -pi/2 and pi/2",
                         num_text(v), "the slope is in radians: 5 degrees is 0.0873");
      break;
    case Domain::count:
      if (!in_domain(v, d))
        throw InputError(where, key, "must be an integer in [1, 10000]", "an integer in [1, 10000]",
                         num_text(v));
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

/// The entry's boolean (true or false).
bool bool_of(const Entry& e, const std::string& key) {
  const auto* b = e.node->as_boolean();
  if (!b) throw InputError(e.value_pos, key, "must be true or false", "true or false", describe(*e.node));
  return b->get();
}

/// The index of the entry's string among `choices`.
std::size_t choice_of(const Entry& e, const std::string& key,
                      const std::vector<std::string>& choices, const std::string& problem) {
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

}  // namespace ddmr::scenario_detail
