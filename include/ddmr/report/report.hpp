// report.html: one self-contained page (no network, everything inline) with a run's scenario,
// parameters, summary tables and figures; for a reproduce folder, every check beside the paper.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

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

}  // namespace ddmr
