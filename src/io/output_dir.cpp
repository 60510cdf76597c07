// (folder, command) => refusal, or the stale files of an earlier run removed
#include "ddmr/io/output_dir.hpp"

#include <algorithm>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr {

namespace fs = std::filesystem;

namespace {

/// The names a command writes into its output folder (files and folders), besides the figures
/// folder and report.html of --plot.
std::vector<std::string_view> output_names(OutputKind k) {
  switch (k) {
    case OutputKind::simulate:
    case OutputKind::compare: return {"timeseries.csv", "summary.json", "scenario.toml"};
    case OutputKind::reproduce:
      return {"checks.json", "straight", "circle", "circle_planar", "trapezoid", "compare"};
    case OutputKind::sweep: return {"sweep.csv", "sweep.csv.part", "sweep.json"};
    case OutputKind::endurance: return {"endurance.json", "cycles.csv", "scenario.toml"};
    case OutputKind::optimize: return {"profile.csv", "summary.json", "scenario.toml"};
    case OutputKind::fit: return {"fit.json", "scenario.toml"};  // and fit_N.csv
    case OutputKind::mission:
      return {"timeseries.csv", "legs.csv", "path.csv", "summary.json", "scenario.toml"};
    case OutputKind::none: break;
  }
  return {};
}

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

}  // namespace

std::string_view output_kind_name(OutputKind k) {
  switch (k) {
    case OutputKind::simulate: return "simulate";
    case OutputKind::compare: return "compare";
    case OutputKind::reproduce: return "reproduce";
    case OutputKind::sweep: return "sweep";
    case OutputKind::endurance: return "endurance";
    case OutputKind::optimize: return "optimize";
    case OutputKind::fit: return "fit";
    case OutputKind::mission: return "mission";
    case OutputKind::none: break;
  }
  return "none";
}

OutputKind output_kind(const fs::path& dir) {
  if (present(dir / "checks.json")) return OutputKind::reproduce;
  if (present(dir / "sweep.csv") || present(dir / "sweep.csv.part") || present(dir / "sweep.json"))
    return OutputKind::sweep;
  if (present(dir / "endurance.json")) return OutputKind::endurance;
  if (present(dir / "fit.json")) return OutputKind::fit;
  if (present(dir / "legs.csv")) return OutputKind::mission;
  if (!present(dir / "summary.json")) return OutputKind::none;
  std::string why;
  const auto text = text::read_file(dir / "summary.json", why);
  if (!text) return OutputKind::simulate;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_object() && j.contains("optimal")) return OutputKind::optimize;
  return j.is_object() && j.contains("models") ? OutputKind::compare : OutputKind::simulate;
}

void claim_output_dir(const fs::path& dir, OutputKind mine, bool force) {
  const OutputKind there = output_kind(dir);
  if (there == OutputKind::none || there == mine || force) return;
  throw InputError(SourcePos{dir.string()}, "",
                   "holds the outputs of ddmr " + std::string(output_kind_name(there)),
                   "an empty folder, or one of ddmr " + std::string(output_kind_name(mine)),
                   {}, "give another --out, or --force to replace them");
}

void remove_stale_outputs(const fs::path& dir, OutputKind before, OutputKind mine,
                          bool wrote_timeseries, std::size_t fit_tables) {
  if (before == OutputKind::fit) {  // fit_N.csv, N = 1, 2, ...: those this run did not write
    const std::size_t kept = mine == OutputKind::fit ? fit_tables : 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() < 9 || name.rfind("fit_", 0) != 0 || !name.ends_with(".csv")) continue;
      const std::string digits = name.substr(4, name.size() - 8);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
      if (std::stoull(digits) > kept) fs::remove(e.path(), ec);
    }
  }
  std::vector<std::string_view> written = output_names(mine);
  if (!wrote_timeseries) std::erase(written, std::string_view("timeseries.csv"));
  std::vector<std::string_view> names = output_names(before);
  names.push_back("figures");
  names.push_back("report.html");
  for (const std::string_view name : names) {
    if (std::find(written.begin(), written.end(), name) != written.end()) continue;
    std::error_code ec;
    fs::remove_all(dir / name, ec);  // what cannot be removed stays; nothing of the run depends on it
  }
}

}  // namespace ddmr
