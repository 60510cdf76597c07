// The input signals of a scenario: a side's collected keys resolved to a Signal (the allowed keys
// of each type come from the key registry, sim/keys.hpp), and a Signal as a key/value list.
//
// (collected keys of input.SIDE) => (Signal)
#include <fmt/format.h>

#include <algorithm>
#include <climits>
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

// ---- Signals as key/value lists (for the default signal and for scenario_to_toml)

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

// ---- Resolution

namespace {

/// The signal types' names, in documentation order (sim/keys.hpp).
const std::vector<std::string>& signal_type_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TypedKeys& t : signal_types()) n.emplace_back(t.type);
    return n;
  }();
  return names;
}

/// The keys a signal table of that type may hold, `type` first, in documentation order.
std::vector<std::string> signal_keys(std::string_view type) {
  return typed_key_names(signal_types(), type);
}

/// The required keys of a signal type, as the "missing key" hint lists them.
const std::vector<std::string>& signal_required(std::string_view type) {
  for (const TypedKeys& t : signal_types())
    if (t.type == type) return t.required;
  static const std::vector<std::string> none;
  return none;
}

/// One side's collected keys, read as the parameters of a signal of type `type`.
struct SignalReader {
  const std::string& side_key;  ///< "input.right"
  const SideState& st;
  std::string type;
  SourcePos tpos;  ///< where the signal's table starts (for "missing required key")

  std::string key(std::string_view name) const { return side_key + "." + std::string(name); }
  /// The key's domain, from the registry (sim/keys.hpp).
  Domain domain(std::string_view name) const {
    return find_typed_key(signal_types(), type, name)->domain;
  }
  double required(std::string_view name) const {
    const Entry* e = st.find(name);
    if (!e)
      throw InputError(tpos, key(name), "missing required key", {}, {},
                       "a " + type + " signal needs " + join(signal_required(type), ", "));
    return number_of(*e, key(name), domain(name));
  }
  double optional(std::string_view name, double dflt) const {
    const Entry* e = st.find(name);
    return e ? number_of(*e, key(name), domain(name)) : dflt;
  }
};

/// A trapezoid's period: given (>= one pulse, repeating), or one pulse, once.
void resolve_period(const SignalReader& in, TrapezoidSignal& s) {
  const double pulse = s.rising + s.width + s.falling;
  if (const Entry* period = in.st.find("period")) {
    s.period = number_of(*period, in.key("period"), in.domain("period"));
    if (!(s.period >= pulse))
      throw InputError(period->value_pos, in.key("period"), "must be >= rising + width + falling",
                       ">= " + num_text(pulse), num_text(s.period));
    s.nperiod = -1;
    return;
  }
  if (!(pulse > 0.0))
    throw InputError(in.tpos, in.key("period"), "missing required key", "a period > 0", {},
                     "rising + width + falling is 0, so a single pulse has no length");
  if (!std::isfinite(pulse))
    throw InputError(in.tpos, in.key("period"), "rising + width + falling overflows",
                     "a finite sum", num_text(pulse));
  s.period = pulse;
  s.nperiod = 1;
}

/// A trapezoid's nperiod, if given: a non-zero int (< 0 repeats forever).
void resolve_nperiod(const SignalReader& in, TrapezoidSignal& s) {
  const Entry* nperiod = in.st.find("nperiod");
  if (!nperiod) return;
  const auto* i = nperiod->node->as_integer();
  if (!i)
    throw InputError(nperiod->value_pos, in.key("nperiod"), "must be an integer",
                     "an integer (< 0 repeats forever)", describe(*nperiod->node));
  const std::int64_t n = i->get();
  if (n == 0)
    throw InputError(nperiod->value_pos, in.key("nperiod"), "must not be 0",
                     "a positive count, or < 0 to repeat forever", "0");
  if (n > INT_MAX || n < INT_MIN)
    throw InputError(nperiod->value_pos, in.key("nperiod"), "out of range",
                     fmt::format("{} .. {}", INT_MIN, INT_MAX), fmt::format("{}", n));
  s.nperiod = static_cast<int>(n);
}

TrapezoidSignal resolve_trapezoid(const SignalReader& in) {
  TrapezoidSignal s;
  s.amplitude = in.required("amplitude");
  s.rising = in.required("rising");
  s.width = in.required("width");
  s.falling = in.required("falling");
  resolve_period(in, s);
  resolve_nperiod(in, s);
  s.offset = in.optional("offset", 0.0);
  s.start_time = in.optional("start_time", 0.0);
  return s;
}

/// A table signal: inline points, or a CSV file read relative to `base`.
TableSignal resolve_table(const SignalReader& in, const fs::path& base) {
  TableSignal s;
  const Entry* points = in.st.find("points");
  const Entry* file = in.st.find("file");
  if (points && file)
    throw InputError(file->key_pos, in.key("file"), "conflicts with " + in.key("points"),
                     "exactly one of points or file", "both");
  if (!points && !file)
    throw InputError(in.tpos, in.key("points"), "missing required key", "points or file", {},
                     "a table signal needs points = [[time, value], ...] or file = \"data.csv\"");
  if (points) {
    s.points = points_of(*points, in.key("points"));
  } else {
    std::string display;
    const std::string text = read_table_text(*file, in.key("file"), base, display);
    s.points = parse_csv(text, display);
  }
  s.offset = in.optional("offset", 0.0);
  s.start_time = in.optional("start_time", 0.0);
  return s;
}

}  // namespace

std::string read_table_text(const Entry& file, const std::string& key, const fs::path& base,
                            std::string& display) {
  const std::string name = string_of(file, key, "a CSV file path");
  const fs::path given(name);
  const fs::path full = given.is_absolute() || base.empty() ? given : base / given;
  std::string why;
  const auto text = read_file(full, why);
  if (!text)
    throw InputError(file.value_pos, key, "cannot open table file (" + why + ")",
                     "a readable CSV file", in_quotes(name),
                     "looked for " + printable(full.string()) +
                         (given.is_absolute() ? ""
                          : base.empty()      ? " (relative to the working folder)"
                                              : " (relative to the scenario file's folder)"));
  display = full.string();
  return *text;
}

Signal resolve_signal(const std::string& side_key, const SideState& st, const fs::path& base) {
  SourcePos tpos = st.table_pos;
  const Entry* type_e = st.find("type");
  if (!type_e)
    throw InputError(tpos, side_key + ".type", "missing required key",
                     "one of \"constant\", \"step\", \"ramp\", \"trapezoid\", \"table\"");
  const std::string type =
      signal_type_names()[choice_of(*type_e, side_key + ".type", signal_type_names())];
  if (tpos.line == 0) tpos = type_e->value_pos;
  const std::vector<std::string> allowed = signal_keys(type);
  for (const auto& [name, e] : st.params) {
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    const std::string guess = closest(name, allowed);
    throw InputError(
        e.key_pos, side_key + "." + printable(name), "unknown key",
        guess.empty() ? "one of " + join(allowed, ", ") + " for a " + type + " signal"
                      : std::string(),
        {}, guess.empty() ? std::string() : "did you mean " + side_key + "." + guess + "?");
  }
  const SignalReader in{side_key, st, type, tpos};
  if (type == "constant") return ConstantSignal{in.required("value")};
  if (type == "step") {
    StepSignal s;
    s.height = in.required("height");
    s.offset = in.optional("offset", 0.0);
    s.start_time = in.optional("start_time", 0.0);
    return s;
  }
  if (type == "ramp") {
    RampSignal s;
    s.height = in.required("height");
    s.duration = in.required("duration");
    s.offset = in.optional("offset", 0.0);
    s.start_time = in.optional("start_time", 0.0);
    return s;
  }
  if (type == "trapezoid") return resolve_trapezoid(in);
  return resolve_table(in, base);
}

}  // namespace ddmr::scenario_detail
