#include "fuzz_entries.hpp"

#include "ddmr/sweep/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/fit/data.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/inputs/path.hpp"
#include "ddmr/scenario/path_csv.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr::fuzz {
namespace {

namespace fs = std::filesystem;

/// A scratch folder for this process, with the table files the examples refer to; removed at exit.
class Scratch {
 public:
  Scratch()
      : dir_(fs::temp_directory_path() / ("ddmr-fuzz-" + std::to_string(::getpid()))) {
    fs::create_directories(dir_ / "data");
    write(dir_ / "data" / "voltage_profile.csv", "time_s,voltage_V\n0,0\n1,6\n2,12\n5,12\n6,0\n");
    write(dir_ / "table.csv", "0,0\n1,12\n");
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  fs::path file(const char* name) const { return dir_ / name; }

  static void write(const fs::path& p, std::string_view bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) broken("cannot write the fuzz scratch file", p.string());
  }

  [[noreturn]] static void broken(const std::string& what, const std::string& detail) {
    std::fprintf(stderr, "ddmr fuzz: %s\n%s\n", what.c_str(), detail.c_str());
    std::abort();
  }

 private:
  fs::path dir_;
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A valid scenario must write a TOML file that reads back to the same scenario, and its
/// breakpoints (the first thing a simulation computes) must be computable.
void check_resolved(const Scenario& s) {
  const std::string text = scenario_to_toml(s);
  const fs::path file = scratch().file("resolved.toml");
  Scratch::write(file, text);
  std::optional<Scenario> again;
  try {
    again = load_scenario(file, std::nullopt, {});
  } catch (const InputError& e) {
    Scratch::broken(std::string("the resolved scenario does not read back: ") + e.what(), text);
  }
  again->source = s.source;
  if (scenario_to_toml(*again) != text)
    Scratch::broken("the resolved scenario reads back to a different one", text);
  const std::vector<double> bounds = segment_bounds(s);
  for (std::size_t i = 1; i < bounds.size(); ++i) {
    if (!(bounds[i] > bounds[i - 1])) Scratch::broken("segment bounds not increasing", text);
  }
}

}  // namespace

void scenario_file(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch().file("scenario.toml");
  Scratch::write(file, as_text(data, size));
  std::optional<Scenario> s;
  try {
    s = load_scenario(file, std::nullopt, {});
  } catch (const InputError&) {
    return;
  }
  check_resolved(*s);
}

void set_arguments(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = as_text(data, size);
  const char sep = text.find('\0') != std::string_view::npos ? '\0' : '\n';
  std::vector<std::string> sets;
  constexpr std::size_t kMaxSets = 32;  // more only repeats the same paths
  for (std::size_t b = 0; b <= text.size() && sets.size() < kMaxSets;) {
    std::size_t e = text.find(sep, b);
    if (e == std::string_view::npos) e = text.size();
    sets.emplace_back(text.substr(b, e - b));
    b = e + 1;
  }
  std::optional<Scenario> s;
  try {
    s = load_scenario(std::nullopt, std::nullopt, sets);
  } catch (const InputError&) {
    return;
  }
  check_resolved(*s);
}

void table_csv(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch().file("fuzz.csv");
  Scratch::write(file, as_text(data, size));
  std::vector<TablePoint> pts;
  try {
    pts = read_table_csv(file, "fuzz.csv");
  } catch (const InputError&) {
    return;
  }
  if (pts.empty()) Scratch::broken("an accepted table has no points", std::string(as_text(data, size)));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].time) || !std::isfinite(pts[i].value) ||
        (i > 0 && !(pts[i].time > pts[i - 1].time)))
      Scratch::broken("an accepted table is not finite and increasing",
                      std::string(as_text(data, size)));
  }
}

void path_csv(const std::uint8_t* data, std::size_t size) {
  const std::string text(as_text(data, size));
  std::vector<std::array<double, 2>> pts;
  try {
    pts = parse_path_csv(text, "fuzz.csv");
  } catch (const InputError&) {
    return;
  }
  if (pts.empty()) Scratch::broken("an accepted path file has no points", text);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i][0]) || !std::isfinite(pts[i][1]))
      Scratch::broken("an accepted path file has a value that is not finite", text);
    if (i > 0 && !(std::hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]) > 1e-9))
      Scratch::broken("an accepted path file repeats a point", text);
  }
  for (const double corner_radius : {0.0, 0.1}) {
    std::optional<Path> path;
    try {
      path = path_from_waypoints(Pose2{}, pts, corner_radius);
    } catch (const std::invalid_argument&) {
      continue;  // a refusal (corners that do not fit, distances that overflow)
    }
    const double len = path->length();
    if (!std::isfinite(len) || len < 0.0) Scratch::broken("a path of length not finite", text);
    // the end on the last point, to the rounding of the placement (relative to the path's size)
    double scale = 1.0;
    for (const auto& p : pts) scale = std::max({scale, std::abs(p[0]), std::abs(p[1])});
    const Pose2 e = path->end();
    if (!(std::hypot(e.x - pts.back()[0], e.y - pts.back()[1]) <= 1e-9 * scale * static_cast<double>(pts.size())))
      Scratch::broken("a path that does not end on its last waypoint", text);
    const Pose2 mid = path->pose_at(0.5 * len);
    const PathProjection pr = path->project(mid, 0.0, len);
    if (!std::isfinite(pr.s) || !(std::abs(pr.cross_track) <= 1e-9 * scale * static_cast<double>(pts.size())))
      Scratch::broken("a point of the path that does not project onto it", text);
  }
}

void sweep_file(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch().file("fuzz_sweep.toml");
  Scratch::write(file, as_text(data, size));
  std::optional<SweepSpec> spec;
  try {
    spec = load_sweep(file);
  } catch (const InputError&) {
    return;
  }
  // an accepted sweep has runs, and its first runs have value cells and --set flags that the
  // base resolves, or refuses with an InputError (a combination the scenario does not accept)
  if (spec->runs() == 0) Scratch::broken("an accepted sweep has no runs", std::string(as_text(data, size)));
  const ScenarioTemplate base(spec->base, std::nullopt);
  std::vector<std::string> sets;
  for (std::uint64_t i = 0; i < std::min<std::uint64_t>(spec->runs(), 4); ++i) {
    (void)spec->run_cells(i);
    spec->run_sets(i, sets);
    if (sets.size() != spec->axes.size())
      Scratch::broken("a run does not set every axis", std::string(as_text(data, size)));
    try {
      (void)base.resolve(sets);
    } catch (const InputError&) {
    }
  }
}

void data_csv(const std::uint8_t* data, std::size_t size) {
  MeasuredData d;
  try {
    d = parse_measured_data(as_text(data, size), "fuzz.csv");
  } catch (const InputError&) {
    return;
  }
  const std::string text(as_text(data, size));
  if (d.columns.empty() || d.rows() == 0 || d.output_columns().empty())
    Scratch::broken("an accepted data file has no columns, rows or outputs", text);
  for (const auto& col : d.values) {
    if (col.size() != d.rows()) Scratch::broken("an accepted data file has ragged columns", text);
    for (double v : col)
      if (!std::isfinite(v)) Scratch::broken("an accepted data file holds a non-finite value", text);
  }
  if (d.kind == DataKind::timeseries) {
    const auto& t = d.values[static_cast<std::size_t>(d.column("time_s"))];
    for (std::size_t i = 1; i < t.size(); ++i)
      if (!(t[i] > t[i - 1])) Scratch::broken("an accepted time series goes back in time", text);
  }
}

void mission_file(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch().file("fuzz_mission.toml");
  Scratch::write(file, as_text(data, size));
  std::optional<MissionSpec> m;
  try {
    m = load_mission(file);
  } catch (const InputError&) {
    return;
  }
  const std::string text(as_text(data, size));
  if (m->legs.empty()) Scratch::broken("an accepted mission has no legs", text);
  if (!(m->repeat >= 1)) Scratch::broken("an accepted mission has no rounds", text);
  for (std::size_t i = 0; i < m->legs.size(); ++i) {
    const SpeedPlan& p = *m->legs[i].plan;
    if (!std::isfinite(p.duration()) || !(p.duration() >= 0.0) ||
        !std::isfinite(p.path().length()) || !(m->legs[i].dwell_s >= 0.0))
      Scratch::broken("an accepted mission has a leg that is not finite", text);
    if (i > 0) {
      const Pose2 a = m->legs[i - 1].plan->path().end(), b = p.path().start();
      if (a.x != b.x || a.y != b.y || a.heading != b.heading)
        Scratch::broken("a leg does not start where the one before was planned to end", text);
    }
  }
}

const std::vector<NamedEntry>& entries() {
  static const std::vector<NamedEntry> all = {
      {"scenario", &scenario_file},
      {"set", &set_arguments},
      {"table_csv", &table_csv},
      {"sweep_file", &sweep_file},
      {"data_csv", &data_csv},  // ---- fit
      {"mission", &mission_file},  // ---- mission
      {"path_csv", &path_csv},  // ---- missions: path files
  };
  return all;
}

}  // namespace ddmr::fuzz
