// The sweep file (docs/sweep.md, "The sweep file"): its keys, the axes and their values, the run
// index as a combination of values, and the check of every value against the base scenario.
//   (sweep TOML, base scenario) => SweepSpec (axes, mode, fingerprint)
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "ddmr/base/text.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "ddmr/sweep/sweep.hpp"
#include "writer.hpp"

namespace ddmr {
namespace fs = std::filesystem;
using text::closest;
using text::in_quotes;
using text::join;
using text::num_text;
using text::printable;
using sweep_detail::csv_cell;
using sweep_detail::read_input;

namespace {

constexpr double kMaxRuns = 1e12;

/// The top-level keys of a sweep file.
const std::vector<std::string> kTopKeys = {"base", "mission", "mode", "axes"};

SourcePos pos_of(const std::string& file, const toml::source_region& r) {
  return SourcePos{file, r.begin.line, r.begin.column};
}

/// FNV-1a, 64 bit: a fingerprint of the sweep's inputs (not a security hash).
std::uint64_t fnv1a(std::string_view s, std::uint64_t h = 1469598103934665603ULL) {
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

/// splitmix64: a counter-based generator, so sample i is computed directly from (seed, i), the
/// same on every machine and in every thread, without storing the samples.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

[[noreturn]] void axis_error(const SweepAxis& a, const std::string& problem, const std::string& expected,
                             const std::string& got = {}, const std::string& hint = {}) {
  throw InputError(a.pos, "axes." + in_quotes(a.key), problem, expected, got, hint);
}

double number_field(const toml::table& t, std::string_view name, const SweepAxis& a,
                    const std::string& file) {
  const toml::node* n = t.get(name);
  if (n == nullptr) axis_error(a, fmt::format("missing {}", name), "a number");
  std::optional<double> v;
  if (const auto* f = n->as_floating_point()) v = f->get();
  if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
  if (!v) {
    throw InputError(pos_of(file, n->source()), fmt::format("axes.{}.{}", in_quotes(a.key), name),
                     "must be a number", "a number");
  }
  if (!std::isfinite(*v)) {
    throw InputError(pos_of(file, n->source()), fmt::format("axes.{}.{}", in_quotes(a.key), name),
                     "must be finite", "a finite number", num_text(*v));
  }
  return *v;
}

std::uint64_t count_field(const toml::table& t, const SweepAxis& a, const std::string& file) {
  const toml::node* n = t.get("count");
  if (n == nullptr) axis_error(a, "missing count", "an integer >= 1");
  const auto* i = n->as_integer();
  if (i == nullptr || i->get() < 1) {
    throw InputError(pos_of(file, n->source()), "axes." + in_quotes(a.key) + ".count",
                     i == nullptr ? "must be an integer" : "must be >= 1", "an integer >= 1");
  }
  if (static_cast<double>(i->get()) > kMaxRuns) axis_error(a, "too many values", "count <= 1e12");
  return static_cast<std::uint64_t>(i->get());
}

/// A list axis: every value a finite number or a string.
void fill_list(SweepAxis& a, const toml::array& arr, const std::string& file) {
  if (arr.empty()) axis_error(a, "empty axis", "at least one value");
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const toml::node& v = *arr.get(i);
    const SourcePos vp = pos_of(file, v.source());
    const std::string vkey = fmt::format("axes.{}[{}]", in_quotes(a.key), i);
    if (const auto* f = v.as_floating_point()) {
      if (!std::isfinite(f->get()))
        throw InputError(vp, vkey, "must be finite", "a finite number", num_text(f->get()));
      a.list.push_back(num_text(f->get()));
      a.raw.push_back(a.list.back());
    } else if (const auto* k = v.as_integer()) {
      a.list.push_back(num_text(static_cast<double>(k->get())));
      a.raw.push_back(a.list.back());
    } else if (const auto* str = v.as_string()) {
      a.list.push_back(text::toml_quote(str->get()));
      a.raw.push_back(str->get());
    } else {
      throw InputError(vp, vkey, "must be a number or a string", "a number or a string");
    }
  }
  a.kind = SweepAxis::Kind::list;
}

/// A uniform axis: { uniform = [low, high], count, seed }.
void fill_uniform(SweepAxis& a, const toml::table& t, const std::string& file) {
  const toml::array* ab = t.get("uniform")->as_array();
  if (ab == nullptr || ab->size() != 2 || !ab->get(0)->is_number() || !ab->get(1)->is_number()) {
    throw InputError(pos_of(file, t.get("uniform")->source()), "axes." + in_quotes(a.key) + ".uniform",
                     "must be [low, high]", "two numbers");
  }
  auto num = [](const toml::node& x) {
    return x.is_integer() ? static_cast<double>(x.as_integer()->get()) : x.as_floating_point()->get();
  };
  a.from = num(*ab->get(0));
  a.to = num(*ab->get(1));
  if (!(std::isfinite(a.from) && std::isfinite(a.to) && a.from < a.to)) {
    throw InputError(pos_of(file, ab->source()), "axes." + in_quotes(a.key) + ".uniform",
                     "must be finite with low < high", "low < high",
                     fmt::format("[{}, {}]", num_text(a.from), num_text(a.to)));
  }
  a.count = count_field(t, a, file);
  if (const toml::node* seed = t.get("seed")) {
    const auto* i = seed->as_integer();
    if (i == nullptr || i->get() < 0)
      throw InputError(pos_of(file, seed->source()), "axes." + in_quotes(a.key) + ".seed",
                       "must be an integer >= 0", "an integer >= 0");
    a.seed = static_cast<std::uint64_t>(i->get());
  } else {
    axis_error(a, "missing seed", "an integer >= 0 (samples are reproducible only with a seed)");
  }
  a.kind = SweepAxis::Kind::uniform;
}

/// A range axis: { from, to, count } (both ends included) or { from, to, step }.
void fill_range(SweepAxis& a, const toml::table& t, const std::string& file) {
  a.from = number_field(t, "from", a, file);
  a.to = number_field(t, "to", a, file);
  const bool has_count = t.contains("count"), has_step = t.contains("step");
  if (has_count == has_step) axis_error(a, "give count or step, not both or neither", "{ from, to, count } or { from, to, step }");
  if (has_count) {
    a.count = count_field(t, a, file);
    if (a.count == 1 && a.from != a.to) axis_error(a, "one value cannot span from != to", "count >= 2, or from = to");
    a.kind = SweepAxis::Kind::linspace;
    return;
  }
  a.step = number_field(t, "step", a, file);
  if (a.step == 0.0 || (a.to - a.from) * a.step < 0.0) {
    throw InputError(pos_of(file, t.get("step")->source()), "axes." + in_quotes(a.key) + ".step",
                     "must be non-zero and lead from `from` to `to`", "a step with the sign of to - from",
                     num_text(a.step));
  }
  const double steps = std::floor((a.to - a.from) / a.step + 1e-9) + 1.0;
  if (!(steps <= kMaxRuns)) axis_error(a, "too many values", "(to - from) / step <= 1e12");
  a.count = static_cast<std::uint64_t>(steps);
  a.kind = SweepAxis::Kind::step;
}

/// An axis from its TOML value: an array, or an inline table with from/to/count|step or uniform.
SweepAxis make_axis(std::string key, const toml::node& n, const SourcePos& pos,
                    const std::string& file) {
  SweepAxis a;
  a.key = std::move(key);
  a.pos = pos;
  if (const toml::array* arr = n.as_array()) {
    fill_list(a, *arr, file);
    return a;
  }
  const toml::table* t = n.as_table();
  if (t == nullptr) {
    axis_error(a, "must be a list of values or a range",
               "[v1, v2, ...], { from, to, count }, { from, to, step } or { uniform = [a, b], count, seed }");
  }
  const bool uniform = t->contains("uniform");
  const std::vector<std::string> allowed =
      uniform ? std::vector<std::string>{"uniform", "count", "seed"}
              : std::vector<std::string>{"from", "to", "count", "step"};
  for (auto&& [k, v] : *t) {
    if (std::find(allowed.begin(), allowed.end(), k.str()) == allowed.end()) {
      const std::string guess = closest(k.str(), allowed);
      throw InputError(pos_of(file, k.source()),
                       fmt::format("axes.{}.{}", in_quotes(a.key), printable(k.str())), "unknown key",
                       "one of " + join(allowed, ", "), {},
                       guess.empty() ? std::string() : "did you mean " + guess + "?");
    }
  }
  if (uniform) {
    fill_uniform(a, *t, file);
  } else {
    fill_range(a, *t, file);
  }
  return a;
}

/// The axes of [axes], in file order; `"a.b" = ...` and `a.b = ...` (nested tables) both work.
void collect_axes(const toml::table& t, const std::string& prefix, const std::string& file,
                  std::vector<SweepAxis>& out) {
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (auto&& [k, v] : t) entries.emplace_back(&k, &v);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.first->source().begin;
    const auto& pb = b.first->source().begin;
    return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
  });
  for (const auto& [k, v] : entries) {
    const std::string key = prefix.empty() ? std::string(k->str()) : prefix + "." + std::string(k->str());
    const toml::table* sub = v->as_table();
    const bool spec = sub != nullptr && (sub->contains("from") || sub->contains("uniform") ||
                                         sub->contains("to") || sub->contains("count"));
    if (sub != nullptr && !spec) {
      collect_axes(*sub, key, file, out);
      continue;
    }
    out.push_back(make_axis(key, *v, pos_of(file, k->source()), file));
  }
}

/// Checks that the base scenario accepts `text` for the axis' key (one value alone).
/// An unknown key gets the closest whole scenario key as its hint ("did you mean
/// simulation.duration?" rather than the section alone), else the scenario's own hint.
void check_value(const ScenarioTemplate& base, const SweepAxis& a, const std::string& value) {
  try {
    (void)base.resolve({a.key + "=" + value});
  } catch (const InputError& e) {
    std::string hint = e.hint();
    if (e.problem() == "unknown key") {
      if (const std::string guess = closest(a.key, scenario_keys()); !guess.empty()) {
        hint = "did you mean " + guess + "?";
      }
    }
    throw InputError(a.pos, "axes." + in_quotes(a.key), e.problem(), e.expected(), e.got(), hint);
  }
}

}  // namespace

std::uint64_t SweepAxis::size() const {
  return kind == Kind::list ? static_cast<std::uint64_t>(list.size()) : count;
}

double SweepAxis::number(std::uint64_t i) const {
  switch (kind) {
    case Kind::list:
      return std::strtod(list[i].c_str(), nullptr);
    case Kind::linspace:
      if (count == 1) return from;
      // both ends exact: from + (to - from) * i / (count - 1), with i = count - 1 giving `to`
      return i + 1 == count ? to
                            : from + (to - from) * (static_cast<double>(i) / static_cast<double>(count - 1));
    case Kind::step:
      return from + static_cast<double>(i) * step;
    case Kind::uniform: {
      // 53 random bits -> [0, 1)
      const std::uint64_t bits = splitmix64(splitmix64(seed) ^ i) >> 11;
      const double u = static_cast<double>(bits) * 0x1.0p-53;
      return from + (to - from) * u;
    }
  }
  return 0.0;
}

std::string SweepAxis::text(std::uint64_t i) const {
  return kind == Kind::list ? list[i] : num_text(number(i));
}

std::string SweepAxis::cell(std::uint64_t i) const {
  return kind == Kind::list ? csv_cell(raw[i]) : num_text(number(i));
}

std::uint64_t SweepSpec::runs() const {
  if (axes.empty()) return 1;
  if (mode == SweepMode::zip) return axes.front().size();
  std::uint64_t n = 1;
  for (const auto& a : axes) n *= a.size();
  return n;
}

namespace {

/// The value index of each axis for run `index` (grid: mixed radix, the last axis fastest).
template <class F>
void for_each_value(const SweepSpec& s, std::uint64_t index, F&& f) {
  if (s.mode == SweepMode::zip) {
    for (const auto& a : s.axes) f(a, index);
    return;
  }
  // digits from the last axis (fastest) to the first
  std::uint64_t digits[64];
  std::uint64_t rest = index;
  for (std::size_t k = s.axes.size(); k-- > 0;) {
    digits[k] = rest % s.axes[k].size();
    rest /= s.axes[k].size();
  }
  for (std::size_t k = 0; k < s.axes.size(); ++k) f(s.axes[k], digits[k]);
}

}  // namespace

void SweepSpec::run_sets(std::uint64_t index, std::vector<std::string>& sets) const {
  sets.clear();
  for_each_value(*this, index, [&](const SweepAxis& a, std::uint64_t i) {
    sets.push_back(a.key + "=" + a.text(i));
  });
}

void SweepSpec::run_values(std::uint64_t index, std::vector<double>& values) const {
  values.clear();
  for_each_value(*this, index, [&](const SweepAxis& a, std::uint64_t i) { values.push_back(a.number(i)); });
}

std::string SweepSpec::run_cells(std::uint64_t index) const {
  std::string out;
  for_each_value(*this, index, [&](const SweepAxis& a, std::uint64_t i) {
    if (!out.empty()) out += ',';
    out += a.cell(i);
  });
  return out;
}

namespace {

/// base and mode, after refusing any other top-level key but axes.
void read_top_keys(const toml::table& root, const fs::path& file, SweepSpec& spec) {
  const std::string& display = spec.source;
  for (auto&& [k, v] : root) {
    const std::string_view name = k.str();
    if (std::find(kTopKeys.begin(), kTopKeys.end(), name) == kTopKeys.end()) {
      const std::string guess = closest(name, kTopKeys);
      throw InputError(pos_of(display, k.source()), printable(name), "unknown key",
                       "one of " + join(kTopKeys, ", "), {},
                       guess.empty() ? std::string() : "did you mean " + guess + "?");
    }
  }
  if (const toml::node* b = root.get("base")) {
    const auto* s = b->as_string();
    if (s == nullptr) throw InputError(pos_of(display, b->source()), "base", "must be a string", "a scenario file path");
    fs::path p(s->get());
    if (p.is_relative()) p = file.parent_path() / p;
    spec.base = p;
  }
  if (const toml::node* m = root.get("mission")) {
    const auto* s = m->as_string();
    if (s == nullptr) throw InputError(pos_of(display, m->source()), "mission", "must be a string", "a mission file path");
    if (root.get("base") != nullptr) {
      throw InputError(pos_of(display, m->source()), "mission", "base and mission exclude each other",
                       "a base scenario or a base mission", {},
                       "a mission names its robot itself (its `robot` key)");
    }
    fs::path p(s->get());
    if (p.is_relative()) p = file.parent_path() / p;
    spec.mission = p;
  }
  if (const toml::node* m = root.get("mode")) {
    const auto* s = m->as_string();
    if (s == nullptr || (s->get() != "grid" && s->get() != "zip")) {
      throw InputError(pos_of(display, m->source()), "mode", "unknown value",
                       "one of \"grid\", \"zip\"", s ? in_quotes(s->get()) : std::string("not a string"));
    }
    spec.mode = s->get() == "zip" ? SweepMode::zip : SweepMode::grid;
  }
}

/// [axes]: every axis, each key once, zipped axes of one length, a grid of at most 1e12 runs.
void read_axes(const toml::table& root, SweepSpec& spec) {
  const std::string& display = spec.source;
  const toml::node* ax = root.get("axes");
  if (ax == nullptr) throw InputError(SourcePos{display}, "axes", "missing required key", "a table of axes");
  const toml::table* axes = ax->as_table();
  if (axes == nullptr) throw InputError(pos_of(display, ax->source()), "axes", "must be a table", "a table of axes");
  collect_axes(*axes, "", display, spec.axes);
  if (spec.axes.empty()) throw InputError(pos_of(display, ax->source()), "axes", "no axes", "at least one axis");
  if (spec.axes.size() > 64) throw InputError(pos_of(display, ax->source()), "axes", "too many axes", "at most 64");
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (spec.axes[j].key == spec.axes[i].key) axis_error(spec.axes[i], "axis given twice", "each key once");
    }
  }
  if (spec.mode == SweepMode::zip) {
    const SweepAxis& first = spec.axes.front();
    for (const auto& a : spec.axes) {
      if (a.size() != first.size()) {
        axis_error(a, "zipped axes must have the same length",
                   fmt::format("{} values, as {}", first.size(), in_quotes(first.key)),
                   fmt::format("{} values", a.size()));
      }
    }
  } else {
    double n = 1.0;
    for (const auto& a : spec.axes) n *= static_cast<double>(a.size());
    if (!(n <= kMaxRuns)) {
      throw InputError(pos_of(display, ax->source()), "axes", "too many runs",
                       "a grid of at most 1e12 runs", num_text(n) + " runs");
    }
  }
}

/// Checks every value against the base scenario (each listed value, each value of a range up to
/// 1,000 values, else its two ends); returns the base scenario's text (empty for the preset).
/// Checks that the base mission accepts `text` for the axis' key (one value alone).
void check_mission_value(const MissionTemplate& base, const SweepAxis& a, const std::string& value) {
  try {
    (void)base.resolve({a.key + "=" + value});
  } catch (const InputError& e) {
    axis_error(a, e.problem(), e.expected(), e.got(), e.hint());
  }
}

/// check_values for a mission base: the same checks against MissionTemplate; returns its text.
std::string check_mission_values(const toml::table& root, const SweepSpec& spec) {
  const std::string& display = spec.source;
  const toml::node* where = root.get("mission");
  if (spec.preset) {
    throw InputError(SourcePos{"--preset"}, "", "a mission sweep takes no --preset",
                     "the mission's robot names its preset", in_quotes(*spec.preset));
  }
  std::string text;
  try {
    text = read_input(*spec.mission, "base mission");
  } catch (const InputError& e) {
    throw InputError(pos_of(display, where->source()), "mission", e.problem(), "a readable mission file",
                     in_quotes(spec.mission->string()));
  }
  const MissionTemplate base = [&] {
    try {
      (void)MissionTemplate(*spec.mission);
    } catch (const InputError& e) {
      throw InputError(pos_of(display, where->source()), "mission",
                       "the base mission is invalid: " + std::string(e.what()));
    }
    return MissionTemplate(*spec.mission, spec.base_sets);
  }();
  for (const auto& a : spec.axes) {
    const std::uint64_t n = a.size();
    if (a.kind == SweepAxis::Kind::list || n <= 1000) {
      for (std::uint64_t i = 0; i < n; ++i) check_mission_value(base, a, a.text(i));
    } else if (a.kind == SweepAxis::Kind::uniform) {
      check_mission_value(base, a, num_text(a.from));
      check_mission_value(base, a, num_text(std::nextafter(a.to, a.from)));
    } else {
      check_mission_value(base, a, a.text(0));
      check_mission_value(base, a, a.text(n - 1));
    }
  }
  return text;
}

std::string check_values(const toml::table& root, const SweepSpec& spec) {
  if (spec.mission) return check_mission_values(root, spec);
  const std::string& display = spec.source;
  std::string base_text;
  if (spec.base) {
    try {
      base_text = read_input(*spec.base, "base scenario");
    } catch (const InputError& e) {
      throw InputError(pos_of(display, root.get("base")->source()), "base", e.problem(), "a readable scenario file",
                       in_quotes(spec.base->string()));
    }
  }
  const std::optional<fs::path> base_file = spec.base;
  const ScenarioTemplate base = [&] {
    try {
      if (spec.preset || !spec.base_sets.empty()) (void)ScenarioTemplate(base_file, std::nullopt);
      else return ScenarioTemplate(base_file, std::nullopt);
    } catch (const InputError& e) {
      if (const toml::node* b = root.get("base")) {
        throw InputError(pos_of(display, b->source()), "base", "the base scenario is invalid: " + std::string(e.what()));
      }
      throw;
    }
    // the file alone is valid: a problem now is the command's --preset or --set, reported as
    // `ddmr simulate` reports it (their own positions: `--preset`, `--set #N:1:COL`)
    return ScenarioTemplate(base_file, spec.preset, spec.base_sets);
  }();
  for (const auto& a : spec.axes) {
    const std::uint64_t n = a.size();
    if (a.kind == SweepAxis::Kind::list || n <= 1000) {
      for (std::uint64_t i = 0; i < n; ++i) check_value(base, a, a.text(i));
    } else if (a.kind == SweepAxis::Kind::uniform) {
      check_value(base, a, num_text(a.from));
      check_value(base, a, num_text(std::nextafter(a.to, a.from)));
    } else {
      check_value(base, a, a.text(0));
      check_value(base, a, a.text(n - 1));
    }
  }
  return base_text;
}

}  // namespace

SweepSpec load_sweep(const fs::path& file, const std::optional<std::string>& preset,
                     const std::vector<std::string>& sets) {
  const std::string display = file.string();
  const std::string sweep_text = read_input(file, "sweep file");
  const toml::table root = parse_toml_text(sweep_text, display);
  SweepSpec spec;
  spec.source = display;
  spec.preset = preset;
  spec.base_sets = sets;
  read_top_keys(root, file, spec);
  read_axes(root, spec);
  const std::string base_text = check_values(root, spec);
  std::uint64_t fp = fnv1a(base_text, fnv1a(sweep_text));
  if (preset || !sets.empty()) {
    // the command's changes to the base: a resume with other ones is a different sweep (each
    // string ends with a NUL, so ["a", "b"] and ["ab"] differ); none keeps the old fingerprint
    fp = fnv1a(std::string_view("--preset\0", 9), fp);
    if (preset) fp = fnv1a(std::string_view(preset->c_str(), preset->size() + 1), fp);
    for (const std::string& set : sets) fp = fnv1a(std::string_view(set.c_str(), set.size() + 1), fp);
  }
  spec.fingerprint = fmt::format("{:016x}", fp);
  return spec;
}

}  // namespace ddmr
