// (MissionSpec, MissionResult) => timeseries.csv, legs.csv, path.csv, summary.json, scenario.toml
#include "ddmr/mission/mission_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/base/version.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"

namespace ddmr {

namespace fs = std::filesystem;
using text::csv_number;

std::string mission_timeseries_header(bool with_battery) {
  std::string h;
  for (const SampleColumn& c : kSampleColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  for (std::string_view c : kMissionPathColumns) {
    h += ',';
    h += c;
  }
  if (with_battery) {
    for (const SampleColumn& c : kBatteryColumns) {
      h += ',';
      h += c.name;
    }
  }
  return h + "\n";
}

MissionCsvWriter::MissionCsvWriter(const fs::path& path, bool with_battery)
    : file_(path), with_battery_(with_battery) {
  buffer_.reserve(1 << 20);
  buffer_ += mission_timeseries_header(with_battery);
}

void MissionCsvWriter::on_row(const MissionRow& row) {
  auto out = std::back_inserter(buffer_);
  bool first = true;
  for (const SampleColumn& c : kSampleColumns) {
    if (!first) buffer_ += ',';
    fmt::format_to(out, "{}", csv_number(row.sample.*c.field));
    first = false;
  }
  fmt::format_to(out, ",{},{},{},{}", row.leg, csv_number(row.s_m), csv_number(row.cross_track_m),
                 csv_number(row.heading_error_rad));
  if (with_battery_) {
    for (const SampleColumn& c : kBatteryColumns)
      fmt::format_to(out, ",{}", csv_number(row.sample.*c.field));
  }
  buffer_ += '\n';
  if (buffer_.size() > (1u << 20)) flush_buffer();
}

void MissionCsvWriter::flush_buffer() {
  file_.write(buffer_);
  buffer_.clear();
}

void MissionCsvWriter::commit() {
  flush_buffer();
  file_.commit();
}

std::optional<double> energy_per_m(const LegResult& leg) {
  if (!(leg.distance_m >= 1e-3)) return std::nullopt;
  return leg.energy.bus_J / leg.distance_m;
}

std::string legs_csv(const MissionResult& result, bool with_battery) {
  std::string s;
  for (std::size_t i = 0; i < kLegColumns.size(); ++i) {
    if (!with_battery && kLegColumns[i] == "soc_end") continue;
    if (i) s += ',';
    s += kLegColumns[i];
  }
  s += '\n';
  auto out = std::back_inserter(s);
  for (const LegResult& l : result.legs) {
    const std::optional<double> epm = energy_per_m(l);
    fmt::format_to(out, "{},{},{},{},{},{},{},{},{},{},{}", l.leg, csv_number(l.distance_m),
                   csv_number(l.duration_s), csv_number(l.energy.net_J), csv_number(l.energy.drawn_J),
                   csv_number(l.energy.returned_J), epm ? fmt::format("{}", csv_number(*epm)) : "",
                   csv_number(l.cross_track_rms_m), csv_number(l.cross_track_max_m),
                   csv_number(l.peak_current_A), csv_number(l.saturated_s));
    if (with_battery) fmt::format_to(out, ",{}", l.soc_end ? csv_number(*l.soc_end) : 0.0);
    s += '\n';
  }
  return s;
}

std::string path_csv(const MissionSpec& m) {
  std::string s;
  for (std::string_view c : kPathColumns) {
    if (!s.empty()) s += ',';
    s += c;
  }
  s += '\n';
  auto out = std::back_inserter(s);
  for (std::size_t i = 0; i < m.legs.size(); ++i) {
    const Path& p = m.legs[i].plan->path();
    const double len = p.length();
    // n - 1 equal steps of at most kPathCsvSpacing
    const std::size_t n = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(len / kPathCsvSpacing)) + 1);
    for (std::size_t k = 0; k < n; ++k) {
      const Pose2 q = p.pose_at(len * static_cast<double>(k) / static_cast<double>(n - 1));
      fmt::format_to(out, "{},{},{}\n", i, csv_number(q.x), csv_number(q.y));
    }
  }
  return s;
}

namespace {

nlohmann::json number_or_null(std::optional<double> v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json leg_json(const LegResult& l) {
  nlohmann::json j;
  j["leg"] = l.leg;
  j["round"] = l.round;
  j["name"] = l.name;
  j["start_time_s"] = l.start_time_s;
  j["distance_m"] = l.distance_m;
  j["path_length_m"] = l.path_length_m;
  j["duration_s"] = l.duration_s;
  j["planned_s"] = l.planned_s;
  j["payload_mass_kg"] = l.payload_mass;
  j["net_J"] = l.energy.net_J;
  j["drawn_J"] = l.energy.drawn_J;
  j["returned_J"] = l.energy.returned_J;
  j["electronics_J"] = l.energy.electronics_J;
  j["bus_J"] = l.energy.bus_J;
  j["source_J"] = l.energy.source_J;
  j["energy_per_m_J"] = number_or_null(energy_per_m(l));
  j["cross_track_rms_m"] = l.cross_track_rms_m;
  j["cross_track_max_m"] = l.cross_track_max_m;
  j["end_position_error_m"] = l.end_position_error_m;
  j["peak_current_A"] = l.peak_current_A;
  j["saturated_s"] = l.saturated_s;
  j["current_limited_s"] = l.current_limited_s;
  j["soc_end"] = number_or_null(l.soc_end);
  j["cutoff"] = l.cutoff;
  j["end_pose"] = {{"x_m", l.end_pose.x}, {"y_m", l.end_pose.y}, {"heading_rad", l.end_pose.heading}};
  // the motion run's path, as simulate's solver.path, solver.declined_by, solver.declined_reason
  j["solver"] = {{"path", l.exact ? "exact" : "integrator"},
                 {"declined_by", l.declined_by},
                 {"declined_reason", l.declined_reason}};
  return j;
}

const char* follower_name(FollowerType t) {
  switch (t) {
    case FollowerType::ideal: return "ideal";
    case FollowerType::pure_pursuit: return "pure_pursuit";
    case FollowerType::ramsete: return "ramsete";
  }
  return "ideal";
}

}  // namespace

nlohmann::json mission_summary_json(const MissionSpec& m, const MissionResult& r) {
  nlohmann::json j;
  j["ddmr_version"] = kVersion;
  j["status"] = r.ok() ? "ok" : "failed";
  nlohmann::json mission;
  mission["file"] = m.source;
  mission["legs"] = m.legs.size();
  mission["repeat"] = m.repeat;
  mission["until"] = m.until_cutoff ? nlohmann::json("cutoff") : nlohmann::json(nullptr);
  mission["max_wheel_speed_radps"] = m.max_wheel_speed_radps;
  nlohmann::json planned = nlohmann::json::array();
  for (const MissionLeg& l : m.legs) {
    planned.push_back({{"name", l.name},
                       {"follower", follower_name(l.follower.type)},
                       {"path_length_m", l.plan->path().length()},
                       {"planned_s", l.plan->duration()},
                       {"dwell_s", l.dwell_s},
                       {"peak_speed_mps", l.plan->peak_speed()},
                       {"payload_mass_kg", number_or_null(l.payload_mass)}});
  }
  mission["planned"] = planned;
  j["mission"] = mission;
  const EnergySummary e = r.energy();
  const double dist = r.distance_m();
  nlohmann::json t;
  t["distance_m"] = dist;
  t["duration_s"] = r.duration_s();
  t["net_J"] = e.net_J;
  t["drawn_J"] = e.drawn_J;
  t["returned_J"] = e.returned_J;
  t["electronics_J"] = e.electronics_J;
  t["bus_J"] = e.bus_J;
  t["source_J"] = e.source_J;
  t["energy_per_m_J"] = dist >= 1e-3 ? nlohmann::json(e.bus_J / dist) : nlohmann::json(nullptr);
  t["peak_current_A"] = r.peak_current_A();
  t["saturated_s"] = r.saturated_s();
  t["cross_track_rms_m"] = r.cross_track_rms_m();
  t["cross_track_max_m"] = r.cross_track_max_m();
  t["rounds"] = r.rounds;
  t["legs_run"] = r.legs.size();
  t["soc_start"] = m.robot.battery ? nlohmann::json(m.robot.battery->initial_soc) : nlohmann::json(nullptr);
  t["soc_end"] = r.legs.empty() ? nlohmann::json(nullptr) : number_or_null(r.legs.back().soc_end);
  t["cutoff_reached"] = r.cutoff_reached;
  j["totals"] = t;
  nlohmann::json legs = nlohmann::json::array();
  for (const LegResult& l : r.legs) legs.push_back(leg_json(l));
  j["legs"] = legs;
  j["warnings"] = r.warnings;
  nlohmann::json notes = nlohmann::json::array();
  for (std::size_t i = 0; i < m.legs.size(); ++i)
    for (const std::string& n : m.legs[i].plan->path().notes())
      notes.push_back(fmt::format("leg[{}]: {}", i, n));
  j["path_notes"] = notes;
  j["robot"] = scenario_json(m.robot);
  return j;
}

void write_mission_outputs(const MissionSpec& m, const MissionResult& r, const fs::path& dir,
                           MissionCsvWriter* timeseries) {
  // everything prepared before the first rename, so a failure leaves no mixed set behind
  AtomicFile legs(dir / "legs.csv");
  legs.write(legs_csv(r, m.robot.battery.has_value()));
  AtomicFile path(dir / "path.csv");
  path.write(path_csv(m));
  AtomicFile summary(dir / "summary.json");
  summary.write(mission_summary_json(m, r).dump(2) + "\n");
  AtomicFile scenario(dir / "scenario.toml");
  scenario.write(scenario_to_toml(m.robot));
  if (timeseries) timeseries->commit();
  legs.commit();
  path.commit();
  summary.commit();
  scenario.commit();
}

MissionResult run_mission_to_dir(const MissionSpec& m, const fs::path& dir, bool write_timeseries) {
  prepare_output_dir(dir);
  std::optional<MissionCsvWriter> csv;
  if (write_timeseries) csv.emplace(dir / "timeseries.csv", m.robot.battery.has_value());
  RunOptions options;
  options.stop = &interrupt_requested;
  MissionResult r = run_mission(m, csv ? &*csv : nullptr, options);
  if (r.ok() && interrupt_requested()) r.status = IntegrationStatus::interrupted;
  if (!r.ok()) return r;  // the writer's destructor removes its temporary file
  write_mission_outputs(m, r, dir, csv ? &*csv : nullptr);
  return r;
}

std::string mission_human_summary(const MissionSpec& m, const MissionResult& r) {
  const EnergySummary e = r.energy();
  std::string s = fmt::format(
      "mission  {} legs x {} round(s): {:.4g} m in {:.4g} s\n"
      "energy   net {:.6g} J   drawn {:.6g} J   returned {:.6g} J   electronics {:.6g} J   bus {:.6g} J\n",
      m.legs.size(), r.rounds, r.distance_m(), r.duration_s(), e.net_J, e.drawn_J, e.returned_J,
      e.electronics_J, e.bus_J);
  if (!r.legs.empty() && r.legs.back().soc_end)
    s += fmt::format("battery  soc at the end {:.4g}{}\n", *r.legs.back().soc_end,
                     r.cutoff_reached ? " (cutoff reached)" : "");
  for (const LegResult& l : r.legs) {
    const auto epm = energy_per_m(l);
    s += fmt::format("  leg[{}] r{} {:<20} {:7.3f} m {:7.2f} s  net {:9.2f} J  bus {:9.2f} J  {}  xt max {:.3f} m\n",
                     l.leg, l.round, l.name.substr(0, 20), l.distance_m, l.duration_s,
                     l.energy.net_J, l.energy.bus_J,
                     epm ? fmt::format("{:7.2f} J/m", *epm) : std::string("    – J/m"),
                     l.cross_track_max_m);
  }
  return s;
}

}  // namespace ddmr
