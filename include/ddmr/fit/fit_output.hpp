// The output folder of `ddmr fit` (docs/fit.md, "Outputs"):
//
//   DIR/fit.json       each parameter with its standard error, the correlation matrix, the
//                      residual RMS per column, the warnings, the solver's report
//   DIR/scenario.toml  the base scenario with the fitted values (`ddmr simulate` reruns it)
//   DIR/fit_N.csv      per data file N: the measured and fitted columns and the residuals
//   DIR/figures/, DIR/report.html (--plot): measured against fitted, and the residuals
//
// (FitResult, data) => (files in DIR)
#pragma once

#include <filesystem>
#include <vector>

#include "ddmr/fit/fit.hpp"
#include "ddmr/report/xy_plot.hpp"

namespace ddmr {

/// fit.json's text.
std::string fit_json(const FitResult& r);

/// Writes fit.json, scenario.toml and fit_N.csv into `dir` (made if missing; each file appears
/// whole or not at all).
void write_fit_outputs(const std::filesystem::path& dir, const FitResult& r,
                       const std::vector<MeasuredData>& data);

/// The figures of a fit: per file and output column, measured against fitted, and the residuals.
std::vector<XyFigure> fit_figures(const FitResult& r, const std::vector<MeasuredData>& data);

/// Draws the figures and writes DIR/report.html with the fit's section (the table of parameters,
/// the correlations, the RMS per column, the warnings and the figures). Throws PlotError.
std::filesystem::path write_fit_report(const std::filesystem::path& dir, const FitResult& r,
                                       const std::vector<MeasuredData>& data);

}  // namespace ddmr
