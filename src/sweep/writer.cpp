#include "writer.hpp"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <optional>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"

namespace ddmr {

// ---------------------------------------------------------------------------------------------
// The result-column registry: every column after the axes is declared here once.

namespace {

const std::array<SweepColumn, 15> kResultColumns = {{
    {"net_J", "J", "net energy drawn from the supply, drawn - returned",
     [](const SimulationResult& r) { return r.energy.net_J; }},
    {"drawn_J", "J", "energy drawn from the supply",
     [](const SimulationResult& r) { return r.energy.drawn_J; }},
    {"returned_J", "J", "energy returned to the supply",
     [](const SimulationResult& r) { return r.energy.returned_J; }},
    {"peak_current_A", "A", "largest |i| of either motor at the solver's steps and corners",
     [](const SimulationResult& r) { return r.peak.current_A; }},
    {"final_x_m", "m", "final x of the centre",
     [](const SimulationResult& r) { return r.final.x_m; }},
    {"final_y_m", "m", "final y of the centre",
     [](const SimulationResult& r) { return r.final.y_m; }},
    {"final_heading_rad", "rad", "final heading",
     [](const SimulationResult& r) { return r.final.heading_rad; }},
    {"saturated_s", "s",
     "time either motor sat at the supply voltage (speed control of a motion; empty without one)",
     [](const SimulationResult& r) { return r.tracking->saturated_time_s; },
     [](const SimulationResult& r) { return r.tracking.has_value(); }},
    {"max_tracking_error_radps", "rad/s",
     "largest |reference - actual| wheel speed over the samples, either wheel (empty without a "
     "motion)",
     [](const SimulationResult& r) { return r.tracking->max_wheel_speed_error_radps; },
     [](const SimulationResult& r) { return r.tracking.has_value(); }},
    {"source_J", "J", "what the supply gives: drawn - supply.regen_efficiency x returned",
     [](const SimulationResult& r) { return r.energy.source_J; }},
    {"bus_J", "J", "what the bus takes: net + electronics + brake resistor",
     [](const SimulationResult& r) { return r.energy.bus_J; }},
    {"current_limited_s", "s",
     "time a driver held its current at driver.current_limit (empty without the power train's "
     "modes)",
     [](const SimulationResult& r) { return r.power_train->current_limited_s; },
     [](const SimulationResult& r) { return r.power_train.has_value(); }},
    {"charge_Ah", "Ah", "charge drawn from the battery (empty without a [battery])",
     [](const SimulationResult& r) { return r.battery->charge_Ah; },
     [](const SimulationResult& r) { return r.battery.has_value(); }},
    {"chemical_J", "J", "chemical energy the battery gave (empty without a [battery])",
     [](const SimulationResult& r) { return r.battery->chemical_energy_J; },
     [](const SimulationResult& r) { return r.battery.has_value(); }},
    {"cutoff_time_s", "s", "when the battery reached its cutoff (empty without one)",
     [](const SimulationResult& r) { return *r.battery->cutoff_time_s; },
     [](const SimulationResult& r) {
       return r.battery.has_value() && r.battery->cutoff_time_s.has_value();
     }},
}};

const std::array<sweep_detail::MissionColumn, 7> kMissionColumns = {{
    {"distance_m", "m", "path length driven, int |v| dt over every leg",
     [](const sweep_detail::MissionTotals& m) { return m.distance_m; }},
    {"duration_s", "s", "the legs' durations summed, dwell included",
     [](const sweep_detail::MissionTotals& m) { return m.duration_s; }},
    {"energy_per_m_J", "J/m", "bus_J / distance_m (empty below 1 mm driven)",
     [](const sweep_detail::MissionTotals& m) { return *m.energy_per_m_J; },
     [](const sweep_detail::MissionTotals& m) { return m.energy_per_m_J.has_value(); }},
    {"cross_track_rms_m", "m", "RMS distance to the path, the legs weighted by their durations",
     [](const sweep_detail::MissionTotals& m) { return m.cross_track_rms_m; }},
    {"cross_track_max_m", "m", "largest distance to the path",
     [](const sweep_detail::MissionTotals& m) { return m.cross_track_max_m; }},
    {"rounds", "1", "rounds of the legs begun",
     [](const sweep_detail::MissionTotals& m) { return m.rounds; }},
    {"soc_end", "1", "state of charge at the end (empty without a [battery])",
     [](const sweep_detail::MissionTotals& m) { return *m.soc_end; },
     [](const sweep_detail::MissionTotals& m) { return m.soc_end.has_value(); }},
}};

}  // namespace

std::span<const SweepColumn> sweep_result_columns() { return kResultColumns; }

namespace sweep_detail {
std::span<const MissionColumn> mission_columns() { return kMissionColumns; }
}  // namespace sweep_detail

std::string sweep_result_header() {
  std::string h;
  for (const SweepColumn& c : kResultColumns) h += std::string(c.name) + ",";
  return h + kSweepStatusColumn;
}

std::string sweep_header(const SweepSpec& spec) {
  std::string h;
  for (const auto& a : spec.axes) h += sweep_detail::csv_cell(a.key) + ",";
  if (!spec.mission) return h + sweep_result_header();
  for (const SweepColumn& c : kResultColumns) h += std::string(c.name) + ",";
  for (const auto& c : kMissionColumns) h += std::string(c.name) + ",";
  return h + kSweepStatusColumn;
}

std::string sweep_result_cells(const SimulationResult& r) { return sweep_detail::result_cells(r).text; }

namespace sweep_detail {

std::string read_input(const fs::path& p, const std::string& what) {
  std::string why;
  std::optional<std::string> text = text::read_file(p, why);
  if (!text) throw InputError(SourcePos{p.string()}, "", "cannot open " + what + " (" + why + ")");
  return std::move(*text);
}

std::string csv_cell(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

ResultCells result_cells(const SimulationResult& r, const MissionTotals* mission) {
  ResultCells cells;
  std::string cause;
  if (r.ok()) {
    for (const SweepColumn& c : kResultColumns) {
      if (c.has != nullptr && !c.has(r)) {
        cells.text += ',';  // the run has no such value: an empty cell
        continue;
      }
      const double v = c.value(r);
      if (!std::isfinite(v)) {
        // never NaN in the file: the run is reported as failed instead
        cause = fmt::format("non-finite result: {} = {}", c.name, text::num_text(v));
        break;
      }
      fmt::format_to(std::back_inserter(cells.text), "{},", text::csv_number(v));
    }
    if (mission != nullptr) {
      for (const MissionColumn& c : kMissionColumns) {
        if (!cause.empty()) break;
        if (c.has != nullptr && !c.has(*mission)) {
          cells.text += ',';
          continue;
        }
        const double v = c.value(*mission);
        if (!std::isfinite(v)) {
          cause = fmt::format("non-finite result: {} = {}", c.name, text::num_text(v));
          break;
        }
        fmt::format_to(std::back_inserter(cells.text), "{},", text::csv_number(v));
      }
    }
    if (cause.empty()) {
      cells.saturated = r.tracking && r.tracking->saturated();
      cells.text += cells.saturated ? kSweepSaturatedStatus : "ok";
      cells.ok = true;
      return cells;
    }
  } else {
    cause = r.failure_cause.empty() ? std::string("failed") : r.failure_cause;
  }
  // one empty cell per number
  cells.text.assign(kResultColumns.size() + (mission != nullptr ? kMissionColumns.size() : 0), ',');
  cells.text += csv_cell(cause);
  return cells;
}

namespace {

[[noreturn]] void folder_error(const fs::path& p, const std::string& problem, const std::string& hint) {
  throw InputError(SourcePos{p.string()}, "", problem, {}, {}, hint);
}

/// Counts the complete rows of a partial CSV (after its header) and cuts off a torn last line.
/// A row is one line: csv_cell keeps line breaks out of every cell.
std::uint64_t complete_rows(const fs::path& part, const std::string& header) {
  const std::string text = read_input(part, "partial sweep output");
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

/// The fingerprint sweep.json records, or empty.
std::string recorded_fingerprint(const fs::path& meta) {
  std::error_code ec;
  if (!fs::exists(meta, ec)) return {};
  try {
    return nlohmann::json::parse(read_input(meta, "sweep record")).value("fingerprint", "");
  } catch (const nlohmann::json::exception&) {
    return {};
  }
}

}  // namespace

SweepOutput::SweepOutput(const fs::path& dir)
    : csv_(dir / "sweep.csv"), part_(dir / "sweep.csv.part"), meta_(dir / "sweep.json") {}

SweepOutput::~SweepOutput() {
  if (out_ != nullptr) std::fclose(out_);
}

std::uint64_t SweepOutput::open(const SweepSpec& spec, const SweepOptions& opt, std::uint64_t total) {
  const std::uint64_t start = check(spec, opt, total);
  create(spec, start, total);
  return start;
}

std::uint64_t SweepOutput::check(const SweepSpec& spec, const SweepOptions& opt, std::uint64_t total) {
  prepare_output_dir(csv_.parent_path());
  const std::string header = sweep_header(spec);
  std::error_code ec;
  const bool have_csv = fs::exists(csv_, ec), have_part = fs::exists(part_, ec);
  const std::string old_fp = recorded_fingerprint(meta_);
  std::uint64_t start = 0;
  if (opt.force) {
    fs::remove(csv_, ec);
    fs::remove(part_, ec);
  } else if (have_csv) {
    if (!(opt.resume && old_fp == spec.fingerprint)) {
      folder_error(csv_, "a sweep output already exists",
                   opt.resume ? "it is a different sweep; use --force to overwrite it"
                              : "use --force to overwrite it, or another --out folder");
    }
    return total;  // already complete: nothing to do
  } else if (have_part) {
    if (!opt.resume) {
      folder_error(part_, "an interrupted sweep is in the folder",
                   "use --resume to continue it, or --force to start over");
    }
    if (old_fp != spec.fingerprint) {
      folder_error(part_, "holds a different sweep (its file or base scenario changed)",
                   "use --force to start over");
    }
    start = complete_rows(part_, header);
    if (start > total) folder_error(part_, "holds more rows than the sweep has", "use --force to start over");
  }
  return start;
}

void SweepOutput::create(const SweepSpec& spec, std::uint64_t start, std::uint64_t total) {
  const std::string header = sweep_header(spec);
  if (start < total) {
    nlohmann::json m;
    m["fingerprint"] = spec.fingerprint;
    m["sweep"] = spec.source;
    m["runs"] = total;
    m["columns"] = header;
    write_file_atomic(meta_, m.dump(2) + "\n");
    out_ = std::fopen(part_.c_str(), start == 0 ? "wb" : "ab");
    if (out_ == nullptr) folder_error(part_, "cannot create output file", "check the folder's permissions");
    if (start == 0) std::fputs((header + "\n").c_str(), out_);
  }
}

bool SweepOutput::append(const std::string& rows) {
  if (out_ == nullptr) return false;
  if (!rows.empty() && std::fwrite(rows.data(), 1, rows.size(), out_) != rows.size()) write_failed_ = true;
  if (std::fflush(out_) != 0) write_failed_ = true;
  return !write_failed_;
}

void SweepOutput::finish(bool complete) {
  if (out_ == nullptr) return;
  const bool synced = std::fflush(out_) == 0 && (::fsync(::fileno(out_)) == 0 || errno == EINVAL);
  const bool closed = std::fclose(out_) == 0;
  out_ = nullptr;
  if (write_failed_ || !synced || !closed) {
    folder_error(part_, "cannot write output file (disk full?)",
                 "the rows written so far are kept; free space and use --resume");
  }
  if (complete && std::rename(part_.c_str(), csv_.c_str()) != 0) {
    folder_error(csv_, "cannot rename output file", "the rows are in sweep.csv.part");
  }
}

}  // namespace sweep_detail
}  // namespace ddmr
