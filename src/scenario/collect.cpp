// Pass 1 of loading: the file and then each --set are parsed to TOML and walked; every key is
// checked against the schema (unknown keys fail here, with a did-you-mean hint) and the last node
// seen for each key is kept, together with its source position. The documents stay alive, so the
// nodes can be pointed at. The signal of each side starts as the preset's default (a synthetic
// table without positions); a signal table in the file, a --set of `input.SIDE.type` or a --set
// of the whole `input.SIDE` table starts a new signal and drops the earlier keys.
//
// (file text, --set flags) => (documents, last entry of each key)
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

using text::closest;
using text::in_quotes;
using text::printable;
using text::read_file;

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

[[noreturn]] void throw_not_table(const toml::node& n, const std::string& key,
                                  std::string expected = "a table") {
  throw InputError(pos_of(n.source()), key, "must be a table", std::move(expected), describe(n));
}

bool is_bare_key_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

}  // namespace

void SideState::set(const std::string& name, const Entry& e) {
  for (auto& [k, v] : params) {
    if (k == name) {
      v = e;
      return;
    }
  }
  params.emplace_back(name, e);
}

const Entry* SideState::find(std::string_view name) const {
  for (const auto& [k, v] : params)
    if (k == name) return &v;
  return nullptr;
}

const Entry* Collected::find(const std::string& key) const {
  const auto it = values.find(key);
  return it == values.end() ? nullptr : &it->second;
}

void Collected::walk(const toml::table& root, bool from_set) {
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
    if (name == "battery" && !battery_given) battery_given = pos_of(k->source());
    const std::vector<std::string>* sec = section_keys(name);
    if (!sec) throw_unknown_key(pos_of(k->source()), "", name, top_level_keys());
    const toml::table* t = n->as_table();
    if (!t) throw_not_table(*n, name);
    for (const auto& [k2, n2] : in_source_order(*t)) {
      const std::string key(k2->str());
      if (std::find(sec->begin(), sec->end(), key) == sec->end())
        throw_unknown_key(pos_of(k2->source()), name, key, *sec);
      if (name == "input") {
        walk_signal(key, *n2, from_set);
      } else {
        values[name + "." + key] = make_entry(*k2, *n2);
      }
    }
  }
}

void Collected::walk_signal(const std::string& side_name, const toml::node& n, bool from_set) {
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

void Collected::walk_motion(const toml::node& n, bool from_set) {
  const toml::table* t = n.as_table();
  if (!t)
    throw_not_table(n, "motion", "a table such as { type = \"trapezoid\", distance = 2, ... }");
  const toml::node* type = t->get("type");
  if (!from_set || t->is_inline() || type) {
    motion.params.clear();
    motion.table_pos = pos_of(t->source());
    if (motion.table_pos.line == 0 && type) motion.table_pos = pos_of(type->source());
  }
  for (const auto& [k, v] : in_source_order(*t))
    motion.set(std::string(k->str()), make_entry(*k, *v));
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
  std::optional<toml::table> parsed = try_parse_toml_text(arg, name);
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
    doc = parse_toml_text(text, name);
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

/// Pass 1: reads the file and walks it and the --set flags.
std::shared_ptr<TemplateData> collect(const std::optional<fs::path>& file,
                                      const std::optional<std::string>& preset_override,
                                      const std::vector<std::string>& sets,
                                      const std::string* text) {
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
    const auto contents = text != nullptr ? std::optional<std::string>(*text) : read_file(*file, why);
    if (!contents) throw InputError(SourcePos{display}, "", "cannot open scenario file (" + why + ")");
    docs.push_back(parse_toml_text(*contents, display));
    c.walk(docs.back(), false);
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    docs.push_back(parse_set(sets[i], i + 1));
    c.walk(docs.back(), true);
  }
  impl->sets = sets.size();
  return impl;
}

}  // namespace ddmr::scenario_detail
