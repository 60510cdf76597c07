// Tests of src/report.cpp: report.html is one self-contained file holding every figure (the PNG
// bytes themselves), every table and, for reproduce, every check beside the paper; it is written
// whole or not at all. tests/browser/report.test.mjs opens it in a real browser.
#include "ddmr/report/report.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "ddmr/base/error.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/paper/reproduce.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ddmr::testing::ScratchDir;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Report, Base64MatchesRfc4648TestVectors) {
  EXPECT_EQ(ddmr::base64_encode(""), "");
  EXPECT_EQ(ddmr::base64_encode("f"), "Zg==");
  EXPECT_EQ(ddmr::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(ddmr::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(ddmr::base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(ddmr::base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(ddmr::base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(ddmr::base64_encode(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(Report, HtmlEscapeCoversMarkupAndQuotes) {
  EXPECT_EQ(ddmr::html_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
}

TEST(Report, SimulateReportIsSelfContainedWithEveryFigureAndTable) {
  ScratchDir scratch;
  const ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                        ddmr::testing::paper_trapezoid());
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  const fs::path report = ddmr::write_report(dir);
  EXPECT_EQ(report, dir / "report.html");
  const std::string html = ddmr::testing::read_file(report);
  ASSERT_FALSE(html.empty());

  // Every figure, as the exact bytes of its PNG.
  const std::vector<ddmr::Figure> figs = ddmr::read_figure_index(dir);
  ASSERT_GE(figs.size(), 9u);
  for (const ddmr::Figure& f : figs) {
    const std::string uri = "data:image/png;base64," +
                            ddmr::base64_encode(ddmr::testing::read_file(f.png));
    EXPECT_TRUE(contains(html, "data-figure=\"run/" + f.name + "\"")) << f.name;
    EXPECT_TRUE(contains(html, uri)) << f.name << ": the page does not hold this PNG";
  }
  for (const char* table : {"energy", "balance", "peak", "final", "solver", "derived", "parameters"}) {
    EXPECT_TRUE(contains(html, std::string("data-table=\"") + table + "\"")) << table;
  }
  EXPECT_TRUE(contains(html, "<pre data-scenario>"));
  EXPECT_TRUE(contains(html, "copper loss"));
  EXPECT_TRUE(contains(html, "<code>parameters.motor.resistance</code>") ||
              contains(html, "<code>motor.resistance</code>"));

  // Nothing to fetch: every src is inline data, no script, no stylesheet link, no web address.
  const std::regex src(R"re(\bsrc="([^"]{0,20}))re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str().rfind("data:", 0), 0u) << "src=\"" << (*it)[1].str() << "...";
  }
  EXPECT_FALSE(contains(html, "<script"));
  EXPECT_FALSE(contains(html, "<link"));
  EXPECT_FALSE(contains(html, "http://"));
  EXPECT_FALSE(contains(html, "https://"));
  EXPECT_FALSE(contains(html, "@import"));
  EXPECT_FALSE(contains(html, "url("));
}

TEST(Report, ReproduceReportShowsEveryCheckBesideThePaper) {
  ScratchDir scratch;
  const ddmr::ReproduceReport rep = ddmr::reproduce(scratch.path());
  ASSERT_TRUE(rep.all_passed());
  const std::string html = ddmr::testing::read_file(ddmr::write_report(scratch.path()));
  EXPECT_TRUE(contains(html, "data-all-passed=\"true\""));
  for (const ddmr::Check& c : rep.checks) {
    EXPECT_TRUE(contains(html, ddmr::html_escape(c.name))) << c.name;
    if (!c.paper.empty()) {
      EXPECT_TRUE(contains(html, ddmr::html_escape(c.paper))) << c.paper;
    }
  }
  const std::regex pass_cell(R"(<td class="pass">PASS</td>)");
  const auto passes = std::distance(std::sregex_iterator(html.begin(), html.end(), pass_cell),
                                    std::sregex_iterator());
  EXPECT_EQ(static_cast<std::size_t>(passes), rep.checks.size());
  for (const ddmr::ReproduceRun& run : rep.runs) {
    EXPECT_TRUE(contains(html, "data-run=\"" + run.name + "\"")) << run.name;
    const std::string figure = run.comparison ? "/compare_power" : "/trajectory";
    EXPECT_TRUE(contains(html, "data-figure=\"" + run.name + figure + "\"")) << run.name;
  }
}

/// A scenario file: a 5 m move under speed control at 12 V in `duration_s`.
fs::path five_metre_move(const ScratchDir& scratch, double duration_s) {
  const fs::path file = scratch.path() / "move.toml";
  std::FILE* f = std::fopen(file.c_str(), "wb");
  EXPECT_NE(f, nullptr);
  std::fprintf(f, "[motion]\ntype = \"trapezoid\"\ndistance = 5.0\nduration = %g\naccel_fraction = 0.25\n"
                  "[supply]\nvoltage = 12.0\n", duration_s);
  std::fclose(f);
  return file;
}

/// The part of a report page before the first run section: where its warnings must be.
std::string page_top(const std::string& html) { return html.substr(0, html.find("<section")); }

TEST(Report, WarningsOfASaturatedUnachievableProfileAreAtTheTopOfThePage) {
  ScratchDir scratch;
  // 5 m in 2 s asks 35.1 rad/s of the wheels, above what 12 V gives: both warnings, for compare
  // (from full_run) and for simulate
  const ddmr::Scenario s = ddmr::load_scenario(five_metre_move(scratch, 2.0), std::nullopt, {});
  const fs::path cmp = scratch.path() / "cmp", sim = scratch.path() / "sim";
  ASSERT_TRUE(ddmr::compare_to_dir(s, cmp).ok());
  ASSERT_TRUE(ddmr::simulate_to_dir(s, sim).ok());
  for (const fs::path& dir : {cmp, sim}) {
    SCOPED_TRACE(dir.filename().string());
    const std::vector<ddmr::RunWarning> w = ddmr::run_warnings(dir);
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0].kind, "saturation");
    EXPECT_TRUE(contains(w[0].text, "sat at the supply voltage (12 V)")) << w[0].text;
    EXPECT_EQ(w[1].kind, "unachievable");
    // 5 / (2 (1 - 0.25)) m/s on wheels of 0.095 m; the no-load speed 12 V / K_e, K_e = 0.88 V s/rad
    EXPECT_TRUE(contains(w[1].text, "top wheel speed 35.09 rad/s")) << w[1].text;
    EXPECT_TRUE(contains(w[1].text, "= 13.64 rad/s")) << w[1].text;
    const std::string top = page_top(ddmr::testing::read_file(ddmr::write_report(dir)));
    EXPECT_TRUE(contains(top, "data-warnings=\"2\"")) << top;
    EXPECT_TRUE(contains(top, "data-warning=\"saturation\"")) << top;
    EXPECT_TRUE(contains(top, "data-warning=\"unachievable\"")) << top;
    EXPECT_TRUE(contains(top, ddmr::html_escape(w[0].text))) << top;
  }
  // 5 m in 10 s is followed: no warning, no warnings block
  ScratchDir scratch2;
  const fs::path ok = scratch2.path() / "ok";
  ASSERT_TRUE(ddmr::compare_to_dir(ddmr::load_scenario(five_metre_move(scratch2, 10.0), std::nullopt, {}), ok).ok());
  EXPECT_TRUE(ddmr::run_warnings(ok).empty());
  EXPECT_FALSE(contains(ddmr::testing::read_file(ddmr::write_report(ok)), "data-warnings"));
}

TEST(Report, ABalanceResidualAboveOnePpmOfTheEnergyDrawnIsAWarning) {
  ScratchDir scratch;
  const ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                        ddmr::testing::paper_trapezoid(), 0.5);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  EXPECT_TRUE(ddmr::run_warnings(dir).empty());  // a default run closes to about 1e-10
  json summary = json::parse(ddmr::testing::read_file(dir / "summary.json"));
  const double drawn = summary["energy"]["drawn_J"].get<double>();
  ASSERT_GT(drawn, 0.0);
  for (const double rel : {0.9e-6, 1.1e-6, -2e-3}) {
    summary["energy"]["balance_residual_J"] = rel * drawn;
    ddmr::write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
    const std::vector<ddmr::RunWarning> w = ddmr::run_warnings(dir);
    if (std::abs(rel) <= ddmr::kReportBalanceRelative) {
      EXPECT_TRUE(w.empty()) << rel;
      continue;
    }
    ASSERT_EQ(w.size(), 1u) << rel;
    EXPECT_EQ(w[0].kind, "balance");
    EXPECT_TRUE(contains(w[0].text, fmt::format("{:.3g} of the energy drawn", std::abs(rel)))) << w[0].text;
  }
  const std::string top = page_top(ddmr::testing::read_file(ddmr::write_report(dir)));
  EXPECT_TRUE(contains(top, "data-warning=\"balance\"")) << top;
}

TEST(Report, AFailedDrawingLeavesTheEarlierReportAsItWas) {
  ScratchDir scratch;
  const ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                        ddmr::testing::paper_trapezoid(), 0.5);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  ddmr::write_report(dir);
  const std::string before = ddmr::testing::read_file(dir / "report.html");
  ASSERT_FALSE(before.empty());
  ddmr::PlotOptions missing;
  missing.gnuplot = (scratch.path() / "no-such-gnuplot").string();
  EXPECT_THROW(ddmr::write_report(dir, missing), ddmr::PlotError);
  EXPECT_EQ(ddmr::testing::read_file(dir / "report.html"), before);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

}  // namespace

namespace {

TEST(Report, ABatteryRunShowsTheBatteryChainAndItsFigures) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  ddmr::BatteryParams b;
  b.capacity_Ah = 1.0;
  b.ocv = {{0.0, 11.8}, {1.0, 12.7}};
  b.resistance = 0.02;
  b.rc = {{0.01, 1000.0}};
  s.battery = b;
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  const std::string html = ddmr::testing::read_file(ddmr::write_report(dir));
  EXPECT_NE(html.find("data-table=\"battery_chain\""), std::string::npos);
  for (const char* key : {"battery.chemical_energy_J", "battery.terminal_energy_J",
                          "battery.r0_loss_J", "battery.rc_loss_J", "battery.coulombic_loss_J",
                          "battery.rc_stored_J"})
    EXPECT_NE(html.find(key), std::string::npos) << key;
  for (const char* fig : {"battery_soc", "battery_voltage", "battery_current"})
    EXPECT_NE(html.find(fig), std::string::npos) << fig;
}

TEST(Report, ARunWithoutABatteryHasNoBatteryChain) {
  ScratchDir scratch;
  const ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                        ddmr::testing::paper_trapezoid());
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  const std::string html = ddmr::testing::read_file(ddmr::write_report(dir));
  EXPECT_EQ(html.find("battery_chain"), std::string::npos);
}

}  // namespace
