// The [battery] section: its keys are read as a whole (the scalars with the registry's domains,
// the OCV table and the RC pairs as arrays of inline tables), the battery is checked by the one
// validate_battery (sim/validate.hpp), and an issue is raised at the position of the value it
// names (battery.ocv[2].soc points at that soc). Written back only when the scenario has one.
//
// (collected battery.* entries) => (BatteryParams, or none);  (Scenario) => ([battery] TOML)
#include <fmt/format.h>

#include <map>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/sim/validate.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

namespace {

/// Where each value read was written, by the key a ValidationIssue names.
using Positions = std::map<std::string, SourcePos, std::less<>>;

/// The fields of one element of an array of inline tables, e.g. { soc, voltage }.
struct RowSchema {
  const char* first;
  const char* second;
  const char* example;  ///< for "expected": an array such as ...
  Domain domain;        ///< of both fields (the rules joining them are validate_battery's)
};

constexpr RowSchema kOcvRow{"soc", "voltage",
                            "an array such as [{ soc = 0.0, voltage = 11.5 }, "
                            "{ soc = 1.0, voltage = 12.7 }]",
                            Domain::any};
constexpr RowSchema kRcRow{"resistance", "capacitance",
                           "an array such as [{ resistance = 0.01, capacitance = 2000.0 }]",
                           Domain::positive};

/// The rows of an array of two-number inline tables, each field's position kept in `where`.
std::vector<std::pair<double, double>> rows_of(const Entry& e, const std::string& key,
                                               const RowSchema& schema, Positions& where) {
  const toml::array* a = e.node->as_array();
  const std::string expected = std::string(schema.example);
  if (!a)
    throw InputError(e.value_pos, key, "must be an array of tables", expected, describe(*e.node));
  where[key] = e.value_pos;
  std::vector<std::pair<double, double>> rows;
  const std::vector<std::string> names = {schema.first, schema.second};
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& el = *a->get(i);
    const std::string at = fmt::format("{}[{}]", key, i);
    const SourcePos p = pos_of(el.source());
    where[at] = p;
    const toml::table* t = el.as_table();
    if (!t)
      throw InputError(p, at, "must be a table",
                       fmt::format("{{ {} = ..., {} = ... }}", schema.first, schema.second),
                       describe(el));
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      if (name != schema.first && name != schema.second)
        throw_unknown_key(pos_of(k.source()), at, name, names);
    }
    double value[2] = {0.0, 0.0};
    for (int f = 0; f < 2; ++f) {
      const std::string field = at + "." + names[f];
      const toml::node* n = t->get(names[f]);
      if (!n)
        throw InputError(p, field, "missing key",
                         fmt::format("{{ {} = ..., {} = ... }}", schema.first, schema.second));
      where[field] = pos_of(n->source());
      value[f] = number_at(*n, where[field], field, schema.domain);
    }
    rows.emplace_back(value[0], value[1]);
  }
  return rows;
}

/// A scalar key of the section: its number, checked against the registry's domain; nullopt if
/// not given. Counts must be TOML integers.
std::optional<double> scalar_of(const Collected& c, const ScenarioKey& k, Positions& where) {
  const std::string key(k.key);
  const Entry* e = c.find(key);
  if (e == nullptr) return std::nullopt;
  where[key] = e->value_pos;
  if (k.domain == Domain::count && !e->node->as_integer())
    throw InputError(e->value_pos, key, "must be an integer", "an integer in [1, 10000]",
                     describe(*e->node));
  return number_of(*e, key, k.domain);
}

/// The position of the value an issue names, else of its table, else of [battery].
SourcePos position_of(const Positions& where, std::string key, const SourcePos& section) {
  for (;;) {
    if (const auto it = where.find(key); it != where.end()) return it->second;
    const auto cut = key.find_last_of(".[");
    if (cut == std::string::npos || key.substr(0, cut) == "battery") return section;
    key = key.substr(0, cut);
  }
}

}  // namespace

std::optional<BatteryParams> resolve_battery(const Collected& c) {
  if (!c.battery_given) return std::nullopt;
  const SourcePos section = *c.battery_given;
  Positions where;
  BatteryParams b;
  bool has_capacity = false;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.key.substr(0, k.key.find('.')) != "battery") continue;
    if (k.kind == KeyKind::table_list) {
      const std::string key(k.key);
      const Entry* e = c.find(key);
      if (e == nullptr) continue;
      if (key == "battery.ocv") {
        for (const auto& [s, v] : rows_of(*e, key, kOcvRow, where)) b.ocv.push_back({s, v});
      } else {
        for (const auto& [r, cap] : rows_of(*e, key, kRcRow, where)) b.rc.push_back({r, cap});
      }
      continue;
    }
    const std::optional<double> v = scalar_of(c, k, where);
    if (!v) continue;
    Scenario holder;  // the registry's setter is the one place a key meets its field
    holder.battery = b;
    k.set(holder, *v);
    b = *holder.battery;
    has_capacity = has_capacity || k.key == "battery.capacity";
  }
  if (!has_capacity)
    throw InputError(section, "battery.capacity", "missing key", "a capacity in Ah per cell, > 0",
                     "", "every [battery] needs its capacity");
  if (const auto issue = validate_battery(b)) {
    throw InputError(position_of(where, issue->key, section), issue->key, issue->problem,
                     issue->expected, issue->got, issue->hint);
  }
  return b;
}

void write_battery(std::string& out, const Scenario& s) {
  if (!s.battery) return;
  const BatteryParams& b = *s.battery;
  std::string comment;
  for (const KeySection& sec : scenario_sections())
    if (sec.name == "battery") comment = std::string(sec.comment);
  out += "\n[battery]  # " + comment + "\n";
  for (const ScenarioKey& k : scenario_key_registry()) {
    const auto dot = k.key.find('.');
    if (k.key.substr(0, dot) != "battery" || (k.written && !k.written(s))) continue;
    const std::string_view name = k.key.substr(dot + 1);
    if (k.kind == KeyKind::table_list) {
      write_line(out, name, "[", k.doc);
      if (name == "ocv") {
        for (const OcvPoint& q : b.ocv)
          out += fmt::format("  {{ soc = {}, voltage = {} }},\n", toml_float(q.soc),
                             toml_float(q.voltage));
      } else {
        for (const RcPair& p : b.rc)
          out += fmt::format("  {{ resistance = {}, capacitance = {} }},\n",
                             toml_float(p.resistance), toml_float(p.capacitance));
      }
      out += "]\n";
    } else if (k.domain == Domain::count) {
      write_line(out, name, fmt::format("{}", static_cast<long long>(k.get(s))), k.doc);
    } else {
      write_line(out, name, toml_float(k.get(s)), k.doc);
    }
  }
}

}  // namespace ddmr::scenario_detail
