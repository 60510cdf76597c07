#include "ddmr/sweep/sweep.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "ddmr/sim/batch.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/base/interrupt.hpp"
#include "ddmr/io/output.hpp"
#include "sweep_comm.hpp"

namespace ddmr {
namespace fs = std::filesystem;

namespace {

constexpr double kMaxRuns = 1e12;

SourcePos pos_of(const std::string& file, const toml::source_region& r) {
  return SourcePos{file, r.begin.line, r.begin.column};
}

std::string read_text(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(SourcePos{p.string()}, "", "cannot open " + what + " (no such file)");
  if (fs::is_directory(p, ec)) throw InputError(SourcePos{p.string()}, "", "cannot open " + what + " (a folder)");
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(SourcePos{p.string()}, "", "cannot open " + what + " (not readable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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

std::string number_text(double v) { return fmt::format("{}", v); }

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// A CSV cell: quoted when it holds a comma, a quote or a line break.
std::string csv_cell(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

[[noreturn]] void axis_error(const SweepAxis& a, const std::string& problem, const std::string& expected,
                             const std::string& got = {}, const std::string& hint = {}) {
  throw InputError(a.pos, "axes." + toml_string(a.key), problem, expected, got, hint);
}

double number_field(const toml::table& t, std::string_view name, const SweepAxis& a,
                    const std::string& file) {
  const toml::node* n = t.get(name);
  if (n == nullptr) axis_error(a, fmt::format("missing {}", name), "a number");
  std::optional<double> v;
  if (const auto* f = n->as_floating_point()) v = f->get();
  if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
  if (!v) {
    throw InputError(pos_of(file, n->source()), fmt::format("axes.{}.{}", toml_string(a.key), name),
                     "must be a number", "a number");
  }
  if (!std::isfinite(*v)) {
    throw InputError(pos_of(file, n->source()), fmt::format("axes.{}.{}", toml_string(a.key), name),
                     "must be finite", "a finite number", number_text(*v));
  }
  return *v;
}

std::uint64_t count_field(const toml::table& t, const SweepAxis& a, const std::string& file) {
  const toml::node* n = t.get("count");
  if (n == nullptr) axis_error(a, "missing count", "an integer >= 1");
  const auto* i = n->as_integer();
  if (i == nullptr || i->get() < 1) {
    throw InputError(pos_of(file, n->source()), "axes." + toml_string(a.key) + ".count",
                     i == nullptr ? "must be an integer" : "must be >= 1", "an integer >= 1");
  }
  if (static_cast<double>(i->get()) > kMaxRuns) axis_error(a, "too many values", "count <= 1e12");
  return static_cast<std::uint64_t>(i->get());
}

/// An axis from its TOML value: an array, or an inline table with from/to/count|step or uniform.
SweepAxis make_axis(std::string key, const toml::node& n, const SourcePos& pos,
                    const std::string& file) {
  SweepAxis a;
  a.key = std::move(key);
  a.pos = pos;
  if (const toml::array* arr = n.as_array()) {
    if (arr->empty()) axis_error(a, "empty axis", "at least one value");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& v = *arr->get(i);
      const SourcePos vp = pos_of(file, v.source());
      const std::string vkey = fmt::format("axes.{}[{}]", toml_string(a.key), i);
      if (const auto* f = v.as_floating_point()) {
        if (!std::isfinite(f->get()))
          throw InputError(vp, vkey, "must be finite", "a finite number", number_text(f->get()));
        a.list.push_back(number_text(f->get()));
      } else if (const auto* k = v.as_integer()) {
        a.list.push_back(number_text(static_cast<double>(k->get())));
      } else if (const auto* s = v.as_string()) {
        a.list.push_back(toml_string(s->get()));
      } else {
        throw InputError(vp, vkey, "must be a number or a string", "a number or a string");
      }
    }
    a.kind = SweepAxis::Kind::list;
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
      throw InputError(pos_of(file, k.source()), fmt::format("axes.{}.{}", toml_string(a.key), k.str()),
                       "unknown key", "one of " + fmt::format("{}", fmt::join(allowed, ", ")));
    }
  }
  if (uniform) {
    const toml::array* ab = t->get("uniform")->as_array();
    if (ab == nullptr || ab->size() != 2 || !ab->get(0)->is_number() || !ab->get(1)->is_number()) {
      throw InputError(pos_of(file, t->get("uniform")->source()), "axes." + toml_string(a.key) + ".uniform",
                       "must be [low, high]", "two numbers");
    }
    auto num = [](const toml::node& x) {
      return x.is_integer() ? static_cast<double>(x.as_integer()->get()) : x.as_floating_point()->get();
    };
    a.from = num(*ab->get(0));
    a.to = num(*ab->get(1));
    if (!(std::isfinite(a.from) && std::isfinite(a.to) && a.from < a.to)) {
      throw InputError(pos_of(file, ab->source()), "axes." + toml_string(a.key) + ".uniform",
                       "must be finite with low < high", "low < high",
                       fmt::format("[{}, {}]", number_text(a.from), number_text(a.to)));
    }
    a.count = count_field(*t, a, file);
    if (const toml::node* s = t->get("seed")) {
      const auto* i = s->as_integer();
      if (i == nullptr || i->get() < 0)
        throw InputError(pos_of(file, s->source()), "axes." + toml_string(a.key) + ".seed",
                         "must be an integer >= 0", "an integer >= 0");
      a.seed = static_cast<std::uint64_t>(i->get());
    } else {
      axis_error(a, "missing seed", "an integer >= 0 (samples are reproducible only with a seed)");
    }
    a.kind = SweepAxis::Kind::uniform;
    return a;
  }
  a.from = number_field(*t, "from", a, file);
  a.to = number_field(*t, "to", a, file);
  const bool has_count = t->contains("count"), has_step = t->contains("step");
  if (has_count == has_step) axis_error(a, "give count or step, not both or neither", "{ from, to, count } or { from, to, step }");
  if (has_count) {
    a.count = count_field(*t, a, file);
    if (a.count == 1 && a.from != a.to) axis_error(a, "one value cannot span from != to", "count >= 2, or from = to");
    a.kind = SweepAxis::Kind::linspace;
    return a;
  }
  a.step = number_field(*t, "step", a, file);
  if (a.step == 0.0 || (a.to - a.from) * a.step < 0.0) {
    throw InputError(pos_of(file, t->get("step")->source()), "axes." + toml_string(a.key) + ".step",
                     "must be non-zero and lead from `from` to `to`", "a step with the sign of to - from",
                     number_text(a.step));
  }
  const double steps = std::floor((a.to - a.from) / a.step + 1e-9) + 1.0;
  if (!(steps <= kMaxRuns)) axis_error(a, "too many values", "(to - from) / step <= 1e12");
  a.count = static_cast<std::uint64_t>(steps);
  a.kind = SweepAxis::Kind::step;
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
void check_value(const ScenarioTemplate& base, const SweepAxis& a, const std::string& text) {
  try {
    (void)base.resolve({a.key + "=" + text});
  } catch (const InputError& e) {
    // an axis that is no scenario key: the closest key of the registry, not of its section
    const std::string guess = e.problem() == "unknown key" ? suggest_key(a.key) : std::string();
    throw InputError(a.pos, "axes." + toml_string(a.key), e.problem(), e.expected(), e.got(),
                     guess.empty() ? e.hint() : "did you mean " + guess + "?");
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
  return kind == Kind::list ? list[i] : number_text(number(i));
}

std::string SweepAxis::cell(std::uint64_t i) const {
  if (kind != Kind::list) return number_text(number(i));
  const std::string& t = list[i];
  if (!t.empty() && t.front() == '"') {
    // unquote the TOML string written above
    std::string s;
    for (std::size_t k = 1; k + 1 < t.size(); ++k) {
      if (t[k] == '\\' && k + 2 < t.size()) ++k;
      s += t[k];
    }
    return csv_cell(s);
  }
  return t;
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

SweepSpec load_sweep(const fs::path& file) {
  const std::string display = file.string();
  const std::string text = read_text(file, "sweep file");
  toml::table root;
  check_toml_text(text, display);
  try {
    root = toml::parse(std::string_view(text), std::string_view(display));
  } catch (const toml::parse_error& e) {
    throw InputError(pos_of(display, e.source()), "", "invalid TOML: " + std::string(e.description()));
  }
  SweepSpec spec;
  spec.source = display;
  for (auto&& [k, v] : root) {
    const std::string_view name = k.str();
    if (name != "base" && name != "mode" && name != "axes") {
      throw InputError(pos_of(display, k.source()), std::string(name), "unknown key",
                       "one of base, mode, axes");
    }
  }
  std::string base_text;
  if (const toml::node* b = root.get("base")) {
    const auto* s = b->as_string();
    if (s == nullptr) throw InputError(pos_of(display, b->source()), "base", "must be a string", "a scenario file path");
    fs::path p(s->get());
    if (p.is_relative()) p = file.parent_path() / p;
    spec.base = p;
  }
  if (const toml::node* m = root.get("mode")) {
    const auto* s = m->as_string();
    if (s == nullptr || (s->get() != "grid" && s->get() != "zip")) {
      throw InputError(pos_of(display, m->source()), "mode", "unknown value",
                       "one of \"grid\", \"zip\"", s ? "\"" + s->get() + "\"" : std::string("not a string"));
    }
    spec.mode = s->get() == "zip" ? SweepMode::zip : SweepMode::grid;
  }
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
                   fmt::format("{} values, as {}", first.size(), toml_string(first.key)),
                   fmt::format("{} values", a.size()));
      }
    }
  } else {
    double n = 1.0;
    for (const auto& a : spec.axes) n *= static_cast<double>(a.size());
    if (!(n <= kMaxRuns)) {
      throw InputError(pos_of(display, ax->source()), "axes", "too many runs",
                       "a grid of at most 1e12 runs", number_text(n) + " runs");
    }
  }

  // Every value must be one its key accepts on the base scenario.
  if (spec.base) {
    try {
      base_text = read_text(*spec.base, "base scenario");
    } catch (const InputError& e) {
      throw InputError(pos_of(display, root.get("base")->source()), "base", e.problem(), "a readable scenario file",
                       "\"" + spec.base->string() + "\"");
    }
  }
  const std::optional<fs::path> base_file = spec.base;
  const ScenarioTemplate base = [&] {
    try {
      return ScenarioTemplate(base_file, std::nullopt);
    } catch (const InputError& e) {
      if (const toml::node* b = root.get("base")) {
        throw InputError(pos_of(display, b->source()), "base", "the base scenario is invalid: " + std::string(e.what()));
      }
      throw;
    }
  }();
  for (const auto& a : spec.axes) {
    const std::uint64_t n = a.size();
    if (a.kind == SweepAxis::Kind::list || n <= 1000) {
      for (std::uint64_t i = 0; i < n; ++i) check_value(base, a, a.text(i));
    } else if (a.kind == SweepAxis::Kind::uniform) {
      check_value(base, a, number_text(a.from));
      check_value(base, a, number_text(std::nextafter(a.to, a.from)));
    } else {
      check_value(base, a, a.text(0));
      check_value(base, a, a.text(n - 1));
    }
  }
  spec.fingerprint = fmt::format("{:016x}", fnv1a(base_text, fnv1a(text)));
  return spec;
}

std::string sweep_header(const SweepSpec& spec) {
  std::string h;
  for (const auto& a : spec.axes) h += csv_cell(a.key) + ",";
  return h + kSweepResultColumns;
}

std::string sweep_result_cells(const SimulationResult& r) {
  if (!r.ok()) {
    std::string cause = r.failure_cause.empty() ? std::string("failed") : r.failure_cause;
    return ",,,,,,," + csv_cell(cause);
  }
  const EnergySummary& e = r.energy;
  return fmt::format("{},{},{},{},{},{},{},ok", e.net_J, e.drawn_J, e.returned_J, r.peak.current_A,
                     r.final.x_m, r.final.y_m, r.final.heading_rad);
}

bool sweep_under_mpi() { return sweep_comm::launched_with_mpi(); }

namespace {

[[noreturn]] void folder_error(const fs::path& p, const std::string& problem, const std::string& hint) {
  throw InputError(SourcePos{p.string()}, "", problem, {}, {}, hint);
}

/// Counts the complete rows of a partial CSV (after its header) and cuts off a torn last line.
std::uint64_t complete_rows(const fs::path& part, const std::string& header) {
  const std::string text = read_text(part, "partial sweep output");
  const std::size_t nl = text.find('\n');
  if (nl == std::string::npos || text.substr(0, nl) != header) {
    folder_error(part, "holds a different sweep (its header differs)", "use --force to start over");
  }
  const std::size_t last = text.rfind('\n');
  std::uint64_t rows = 0;
  for (std::size_t i = nl + 1; i <= last && i < text.size(); ++i) rows += text[i] == '\n' ? 1 : 0;
  if (last + 1 != text.size()) {
    // a row cut by the interruption: drop it, it is computed again
    if (::truncate(part.c_str(), static_cast<off_t>(last + 1)) != 0) {
      folder_error(part, "cannot cut the torn last row", "check the folder's permissions");
    }
  }
  return rows;
}

void draw_progress(std::uint64_t done, std::uint64_t total, double rate, bool final) {
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  constexpr int kWidth = 30;
  const int fill = static_cast<int>(frac * kWidth);
  const double left = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  const long secs = static_cast<long>(left + 0.5);
  std::fprintf(stderr, "\r[%-*s] %5.1f%% %llu/%llu runs  %.3g runs/s  %ld:%02ld:%02ld left%s",
               kWidth, std::string(static_cast<std::size_t>(fill), '=').c_str(), 100.0 * frac,
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), rate,
               secs / 3600, (secs / 60) % 60, secs % 60, final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace

SweepReport run_sweep(const SweepSpec& spec, const fs::path& dir, const SweepOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  sweep_comm::Group group;
  SweepReport rep;
  rep.processes = group.size();
  rep.threads = opt.threads == 0 ? default_thread_count() : opt.threads;
  const std::uint64_t total = spec.runs();
  const std::string header = sweep_header(spec);
  const fs::path csv = dir / "sweep.csv", part = dir / "sweep.csv.part", meta = dir / "sweep.json";

  // Rank 0 decides where to start (or refuses); the others follow.
  std::uint64_t start = 0;
  std::string refusal;
  std::FILE* out = nullptr;
  if (group.rank() == 0) {
    try {
      prepare_output_dir(dir);
      std::error_code ec;
      const bool have_csv = fs::exists(csv, ec), have_part = fs::exists(part, ec);
      std::string old_fp;
      if (fs::exists(meta, ec)) {
        try {
          old_fp = nlohmann::json::parse(read_text(meta, "sweep record")).value("fingerprint", "");
        } catch (const nlohmann::json::exception&) {
          old_fp.clear();
        }
      }
      if (opt.force) {
        fs::remove(csv, ec);
        fs::remove(part, ec);
      } else if (have_csv) {
        if (opt.resume && old_fp == spec.fingerprint) {
          start = total;  // already complete: nothing to do
        } else {
          folder_error(csv, "a sweep output already exists",
                       opt.resume ? "it is a different sweep; use --force to overwrite it"
                                  : "use --force to overwrite it, or another --out folder");
        }
      } else if (have_part) {
        if (!opt.resume) {
          folder_error(part, "an interrupted sweep is in the folder",
                       "use --resume to continue it, or --force to start over");
        }
        if (old_fp != spec.fingerprint) {
          folder_error(part, "holds a different sweep (its file or base scenario changed)",
                       "use --force to start over");
        }
        start = complete_rows(part, header);
        if (start > total) folder_error(part, "holds more rows than the sweep has", "use --force to start over");
      }
      if (start < total) {
        nlohmann::json m;
        m["fingerprint"] = spec.fingerprint;
        m["sweep"] = spec.source;
        m["runs"] = total;
        m["columns"] = header;
        write_file_atomic(meta, m.dump(2) + "\n");
        out = std::fopen(part.c_str(), start == 0 ? "wb" : "ab");
        if (out == nullptr) folder_error(part, "cannot create output file", "check the folder's permissions");
        if (start == 0) std::fputs((header + "\n").c_str(), out);
      }
    } catch (const InputError& e) {
      refusal = e.what();
    }
  }
  group.broadcast(refusal);
  if (!refusal.empty()) {
    if (out != nullptr) std::fclose(out);
    throw InputError(SourcePos{}, "", refusal);
  }
  group.broadcast(start);
  rep.resumed_from = start;

  const ScenarioTemplate base(spec.base, std::nullopt);
  // Fast path: every axis a plain numeric key -> set the fields of one resolved base directly.
  std::vector<NumericOverride> fields;
  for (const SweepAxis& a : spec.axes) {
    const auto f = NumericOverride::find(a.key);
    bool numeric = f.has_value();
    if (numeric && a.kind == SweepAxis::Kind::list) {
      for (const std::string& v : a.list) numeric = numeric && !v.empty() && v.front() != '"';
    }
    if (!numeric || opt.reparse) {
      fields.clear();
      break;
    }
    fields.push_back(*f);
  }
  const bool fast = fields.size() == spec.axes.size();
  const Scenario base_scenario = base.resolve();
  // SIGINT / SIGTERM: recorded by the handler (interrupt.hpp), polled between blocks; a run caught
  // in the middle stops as `interrupted`, so the block it is in is not written (it is run again on
  // --resume) and no row is lost or repeated
  std::optional<InterruptScope> interrupts;
  if (opt.handle_signals) interrupts.emplace();
  const unsigned threads = rep.threads;
  const std::uint64_t block = opt.block > 0 ? opt.block : std::uint64_t{2048} * threads * group.size();
  std::uint64_t done = start;
  auto last_draw = std::chrono::steady_clock::now();
  bool write_failed = false;

  // Two row buffers: while the workers compute block k into one, the main thread first writes
  // block k-1 from the other (gathered from every rank), then joins the work. Every rank runs the
  // same sequence of collective calls, so MPI and single-process runs write the same file.
  std::vector<std::string> rows_a(block), rows_b(block);
  std::vector<std::string>* cur = &rows_a;
  std::vector<std::string>* prev = &rows_b;
  struct Pending {
    bool has = false;
    std::uint64_t b0 = 0, n = 0, lo = 0, hi = 0;
  } pending;
  // writes the pending block; returns 0 to go on, 1 to stop on a signal, 2 on a write failure
  auto flush_pending = [&]() -> std::uint64_t {
    std::string mine;
    for (std::uint64_t k = pending.lo; k < pending.hi; ++k) mine += (*prev)[k];
    std::string all;
    group.gather(mine, all);
    std::uint64_t stop_now = interrupt_signal() != 0 ? 1 : 0;
    if (group.rank() == 0) {
      // every rank's failures: the rows of the block whose status is not "ok"
      std::uint64_t oks = 0;
      for (std::size_t at = all.find(",ok\n"); at != std::string::npos; at = all.find(",ok\n", at + 4)) ++oks;
      rep.failed += pending.n - oks;
      if (!all.empty() && std::fwrite(all.data(), 1, all.size(), out) != all.size()) write_failed = true;
      if (std::fflush(out) != 0) write_failed = true;
      if (write_failed) stop_now = 2;
    }
    group.broadcast(stop_now);
    done = pending.b0 + pending.n;
    pending.has = false;
    if (group.rank() == 0 && opt.progress) {
      const auto now = std::chrono::steady_clock::now();
      const double el = std::chrono::duration<double>(now - t_start).count();
      if (std::chrono::duration<double>(now - last_draw).count() > 0.2 || done == total) {
        draw_progress(done, total, el > 0 ? static_cast<double>(done - start) / el : 0.0, done == total);
        last_draw = now;
      }
    }
    return stop_now;
  };

  std::uint64_t stop_now = 0;
  for (std::uint64_t b0 = start; b0 < total && stop_now == 0;) {
    const std::uint64_t n = std::min(block, total - b0);
    // this rank's contiguous share of the block
    const std::uint64_t lo = n * static_cast<std::uint64_t>(group.rank()) / group.size();
    const std::uint64_t hi = n * static_cast<std::uint64_t>(group.rank() + 1) / group.size();
    std::atomic<std::uint64_t> next{lo};
    std::vector<std::string>& rows = *cur;
    auto work = [&] {
      std::vector<std::string> sets;
      std::vector<double> values;
      Scenario s = base_scenario;
      for (;;) {
        const std::uint64_t k = next.fetch_add(1, std::memory_order_relaxed);
        if (k >= hi) return;
        const std::uint64_t index = b0 + k;
        SimulationResult r;
        try {
          if (fast) {
            spec.run_values(index, values);
            s = base_scenario;
            for (std::size_t i = 0; i < fields.size(); ++i) fields[i].apply(s, values[i]);
            check_scenario_limits(s);
          } else {
            spec.run_sets(index, sets);
            s = base.resolve(sets);
          }
          r = simulate(s, nullptr, RunOptions{.output_clock = false});
        } catch (const InputError& e) {
          r.status = IntegrationStatus::invalid_input;
          r.failure_cause = "invalid: " + format_input_error(SourcePos{}, e.key(), e.problem(),
                                                             e.expected(), e.got(), e.hint());
        }
        rows[k] = spec.run_cells(index) + "," + sweep_result_cells(r) + "\n";
      }
    };
    {
      std::vector<std::jthread> pool;
      for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
      if (pending.has) stop_now = flush_pending();  // block k-1, while the pool computes block k
      work();
    }
    // an interrupt during block k may have cut some of its runs: every rank drops the block
    std::string flags;  // any rank's interrupt cuts the block everywhere
    group.gather(interrupt_signal() != 0 ? "1" : "0", flags);
    std::uint64_t cut = flags.find('1') != std::string::npos ? 1 : 0;
    group.broadcast(cut);
    if (cut != 0) {
      if (stop_now == 0) stop_now = 1;
      break;
    }
    pending = Pending{true, b0, n, lo, hi};
    std::swap(cur, prev);
    b0 += n;
  }
  if (pending.has) {
    const std::uint64_t last = flush_pending();
    if (stop_now == 0) stop_now = last;
  }
  if (stop_now == 1 && done == total) stop_now = 0;  // the signal came as the last block was written
  if (stop_now != 0) {
    rep.interrupted = stop_now == 1;
    rep.signal = rep.interrupted ? interrupt_signal() : 0;
  }
  rep.runs = done;
  if (group.rank() == 0 && out != nullptr) {
    const bool synced = std::fflush(out) == 0 && (::fsync(::fileno(out)) == 0 || errno == EINVAL);
    const bool closed = std::fclose(out) == 0;
    if (write_failed || !synced || !closed) {
      folder_error(part, "cannot write output file (disk full?)",
                   "the rows written so far are kept; free space and use --resume");
    }
    if (done == total && std::rename(part.c_str(), csv.c_str()) != 0) {
      folder_error(csv, "cannot rename output file", "the rows are in sweep.csv.part");
    }
  }
  if (opt.progress && group.rank() == 0 && rep.interrupted) std::fputc('\n', stderr);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace ddmr
