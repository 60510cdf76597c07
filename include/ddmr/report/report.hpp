// report.html: one self-contained page (no network, everything inline) with a run's scenario,
// parameters, summary tables and figures; for a reproduce folder, every check beside the paper.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "ddmr/report/plot.hpp"

namespace ddmr {

/// One warning report.html shows at the top of the page.
struct RunWarning {
  /// "saturation" (the motors sat at the supply voltage: summary.json tracking.saturated),
  /// "unachievable" (the profile's top wheel speed is above the no-load speed V / K_e), or
  /// "balance" (|energy.balance_residual_J| > kReportBalanceRelative of energy.drawn_J).
  std::string kind;
  std::string text;  ///< one paragraph for the reader, with the numbers
};

/// The largest balance residual, relative to the energy drawn, that report.html shows without a
/// warning (a default run closes its balance to about 1e-10).
inline constexpr double kReportBalanceRelative = 1e-6;

/// The warnings of a simulate or compare folder (for compare, of its full run), from its
/// summary.json. Throws InputError for a missing or malformed summary.json.
std::vector<RunWarning> run_warnings(const std::filesystem::path& run_dir);

/// Draws the figures of DIR (write_figures) and writes DIR/report.html atomically, its warnings
/// (run_warnings; for reproduce, of every run) at the top; returns its path. DIR is a simulate, compare or reproduce folder. Throws InputError for a missing or
/// malformed folder, PlotError if gnuplot is missing or fails.
std::filesystem::path write_report(const std::filesystem::path& dir, const PlotOptions& options = {});

/// The bytes as base64 (RFC 4648, with padding), for data: URIs.
std::string base64_encode(const std::string& bytes);

/// Text escaped for HTML element content and attribute values.
std::string html_escape(const std::string& text);

// ---- the pieces of report.html, for the pages of the layers above (the mission report,
// ddmr/mission/mission_report.hpp), so that every report has one style

/// A summary.json key's quantity and unit, from its suffix: "energy_per_m_J" -> ("energy per m", "J").
std::pair<std::string, std::string> report_quantity_unit(const std::string& key);

/// A summary.json value as report.html prints it: integers whole, other numbers to 8 significant
/// digits (below 1e-3 in exponent form), strings bare, null as "–".
std::string report_value_text(const nlohmann::json& value);

/// The warnings box at the top of a page (data-warnings, one data-warning="KIND" per item, each
/// after its run folder when that is not empty); empty when there are none.
std::string report_warnings_html(const std::vector<std::pair<std::string, RunWarning>>& warnings);

/// The figures of RUN_DIR/figures/index.json, each PNG inline as a data: URI.
std::string report_figures_html(const std::filesystem::path& run_dir, const std::string& run_name);

/// A whole self-contained page: the head (no network: a Content-Security-Policy, the inline
/// style), TITLE, the line naming the folder DIR, then `top` (the warnings) and `body`.
std::string report_page(const std::string& title, const std::filesystem::path& dir,
                        const std::string& top, const std::string& body);

/// An output folder's JSON file (summary.json); throws InputError (with the line) if it is
/// missing or not valid JSON.
nlohmann::json read_output_json(const std::filesystem::path& path);
// ---- end of the pieces

}  // namespace ddmr
