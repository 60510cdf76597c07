// report.html: one self-contained page (no network, everything inline) with a run's scenario,
// parameters, summary tables and figures; for a reproduce folder, every check beside the paper.
#pragma once

#include <filesystem>
#include <string>

#include "ddmr/report/plot.hpp"

namespace ddmr {

/// Draws the figures of DIR (write_figures) and writes DIR/report.html atomically; returns its
/// path. DIR is a simulate, compare or reproduce folder. Throws InputError for a missing or
/// malformed folder, PlotError if gnuplot is missing or fails.
std::filesystem::path write_report(const std::filesystem::path& dir, const PlotOptions& options = {});

/// The bytes as base64 (RFC 4648, with padding), for data: URIs.
std::string base64_encode(const std::string& bytes);

/// Text escaped for HTML element content and attribute values.
std::string html_escape(const std::string& text);

}  // namespace ddmr
