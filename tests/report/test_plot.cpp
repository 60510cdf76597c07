// Tests of src/plot.cpp: every figure is drawn, is a valid SVG (libxml2) and PNG (libpng) of the
// asked size, and shows the run's data; bad folders give one located line and the documented
// exit code; failures leave nothing half-written.
#include "ddmr/report/plot.hpp"

#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <png.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/paper/reproduce.hpp"
#include "ddmr/scenario/load.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ddmr::testing::ScratchDir;

json read_json(const fs::path& p) { return json::parse(ddmr::testing::read_file(p)); }

/// An RGBA image decoded by libpng.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
  const unsigned char* at(int x, int y) const { return &rgba[4 * (static_cast<std::size_t>(y) * width + x)]; }
};

bool decode_png(const fs::path& p, Image& img, std::string& error) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, p.c_str())) {
    error = im.message;
    return false;
  }
  im.format = PNG_FORMAT_RGBA;
  img.width = static_cast<int>(im.width);
  img.height = static_cast<int>(im.height);
  img.rgba.resize(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, img.rgba.data(), 0, nullptr)) {
    error = im.message;
    png_image_free(&im);
    return false;
  }
  return true;
}

/// A parsed SVG document (libxml2); null if it is not well-formed XML.
struct Svg {
  explicit Svg(const fs::path& p) {
    doc = xmlReadFile(p.c_str(), nullptr, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  }
  ~Svg() {
    if (doc != nullptr) xmlFreeDoc(doc);
  }
  Svg(const Svg&) = delete;
  Svg& operator=(const Svg&) = delete;
  xmlNode* root() const { return doc != nullptr ? xmlDocGetRootElement(doc) : nullptr; }
  xmlDoc* doc = nullptr;
};

std::string attr(xmlNode* n, const char* name) {
  xmlChar* v = xmlGetProp(n, reinterpret_cast<const xmlChar*>(name));
  if (v == nullptr) return {};
  std::string s(reinterpret_cast<const char*>(v));
  xmlFree(v);
  return s;
}

/// Every element named `name` under n, in document order.
void collect(xmlNode* n, const char* name, std::vector<xmlNode*>& out) {
  for (xmlNode* c = n; c != nullptr; c = c->next) {
    if (c->type == XML_ELEMENT_NODE && std::strcmp(reinterpret_cast<const char*>(c->name), name) == 0) {
      out.push_back(c);
    }
    collect(c->children, name, out);
  }
}

/// Pixel (image coordinates, y down) -> data coordinates, from index.json's axes.
struct Axes {
  explicit Axes(const json& a)
      : x_min(a["x_min"]), x_max(a["x_max"]), y_min(a["y_min"]), y_max(a["y_max"]),
        left(a["left_px"]), right(a["right_px"]), top(a["top_px"]), bottom(a["bottom_px"]) {}
  double x_of(double px) const { return x_min + (px - left) / (right - left) * (x_max - x_min); }
  double y_of(double py) const { return y_min + (bottom - py) / (bottom - top) * (y_max - y_min); }
  double px_of(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double py_of(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
  double x_per_px() const { return (x_max - x_min) / (right - left); }
  double y_per_px() const { return (y_max - y_min) / (bottom - top); }
  double x_min, x_max, y_min, y_max, left, right, top, bottom;
};

/// A simulate run that turns (right 12 V, left 11 V trapezoid), with its figures: made once.
class PlotOfSimulation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir();
    ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                    ddmr::testing::paper_trapezoid());
    std::get<ddmr::TrapezoidSignal>(s.input_left).amplitude = 11.0;
    dir_ = scratch_->path() / "sim";
    ASSERT_TRUE(ddmr::simulate_to_dir(s, dir_).ok());
    figures_ = new std::vector<ddmr::Figure>(ddmr::write_figures(dir_));
  }
  static void TearDownTestSuite() {
    delete figures_;
    delete scratch_;
  }
  static json index() { return read_json(dir_ / "figures" / "index.json"); }
  static json figure_entry(const std::string& name) {
    const json all = index();
    for (const json& f : all["figures"]) {
      if (f["name"] == name) return f;
    }
    ADD_FAILURE() << "no figure " << name << " in index.json";
    return json::object();
  }
  static inline ScratchDir* scratch_ = nullptr;
  static inline fs::path dir_;
  static inline std::vector<ddmr::Figure>* figures_ = nullptr;
};

TEST_F(PlotOfSimulation, EveryFigureOfThePaperSetIsDrawnAsValidSvgAndPngOfTheAskedSize) {
  const std::set<std::string> expected = {"trajectory", "wheel_speeds", "wheel_linear_speeds",
                                          "speed_yaw_rate", "voltages", "currents", "power",
                                          "energy", "energy_breakdown"};
  std::set<std::string> names;
  for (const ddmr::Figure& f : *figures_) names.insert(f.name);
  EXPECT_EQ(names, expected);
  const ddmr::PlotOptions defaults;
  for (const ddmr::Figure& f : *figures_) {
    SCOPED_TRACE(f.name);
    Svg svg(f.svg);
    ASSERT_NE(svg.root(), nullptr) << f.svg << " is not well-formed XML";
    EXPECT_STREQ(reinterpret_cast<const char*>(svg.root()->name), "svg");
    EXPECT_EQ(attr(svg.root(), "width"), std::to_string(defaults.width_px));
    EXPECT_EQ(attr(svg.root(), "height"), std::to_string(defaults.height_px));
    // Axis labels with units, and a legend entry per series, are text in the SVG.
    const std::string text = ddmr::testing::read_file(f.svg);
    EXPECT_NE(text.find("(J)") != std::string::npos || text.find("(W)") != std::string::npos ||
                  text.find("(m)") != std::string::npos || text.find("(rad/s)") != std::string::npos ||
                  text.find("(V)") != std::string::npos || text.find("(A)") != std::string::npos ||
                  text.find("(m/s)") != std::string::npos,
              false);

    Image png;
    std::string error;
    ASSERT_TRUE(decode_png(f.png, png, error)) << f.png << ": " << error;
    EXPECT_EQ(png.width, defaults.width_px);
    EXPECT_EQ(png.height, defaults.height_px);
    // Not blank: a figure has many colours (lines, text, grid), not a flat background.
    std::set<std::uint32_t> colours;
    for (std::size_t i = 0; i < png.rgba.size(); i += 4 * 7) {
      colours.insert(static_cast<std::uint32_t>(png.rgba[i]) << 16 | png.rgba[i + 1] << 8 | png.rgba[i + 2]);
    }
    EXPECT_GT(colours.size(), 20u);
  }
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir_ / "figures")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST_F(PlotOfSimulation, TrajectoryEndMarkerInTheSvgIsTheFinalPoseWithinAPixel) {
  const json summary = read_json(dir_ / "summary.json");
  const double x_end = summary["final"]["x_m"], y_end = summary["final"]["y_m"];
  const double x_start = summary["parameters"]["initial"]["x"], y_start = summary["parameters"]["initial"]["y"];
  const json entry = figure_entry("trajectory");
  const Axes axes(entry["svg_axes"]);
  // The run turns, so that the end point is many pixels from the start along both axes.
  ASSERT_GT(std::abs(y_end - y_start), 20 * axes.y_per_px());
  ASSERT_GT(std::abs(x_end - x_start), 20 * axes.x_per_px());
  // Equal scales: one pixel is the same length along x and y (to the rounding of the pixel box).
  EXPECT_NEAR(axes.x_per_px() / axes.y_per_px(), 1.0, 0.01);

  // The markers are <use> of gnuplot's filled square (end) and filled circle (start); the first of
  // each is in the plot, the second in the key.
  Svg svg(dir_ / "figures" / "trajectory.svg");
  ASSERT_NE(svg.root(), nullptr);
  std::vector<xmlNode*> uses;
  collect(svg.root(), "use", uses);
  std::map<std::string, std::pair<double, double>> first;
  const std::regex translate(R"(translate\(([-0-9.]+),([-0-9.]+)\))");
  for (xmlNode* u : uses) {
    const std::string href = attr(u, "href");
    std::smatch m;
    const std::string tr = attr(u, "transform");
    if (!std::regex_search(tr, m, translate) || first.count(href)) continue;
    first[href] = {std::stod(m[1]), std::stod(m[2])};
  }
  ASSERT_TRUE(first.count("#gpPt4")) << "no end marker in the SVG";
  ASSERT_TRUE(first.count("#gpPt6")) << "no start marker in the SVG";
  const auto [ex, ey] = first["#gpPt4"];
  EXPECT_NEAR(axes.x_of(ex), x_end, axes.x_per_px()) << "end marker x";
  EXPECT_NEAR(axes.y_of(ey), y_end, axes.y_per_px()) << "end marker y";
  const auto [sx, sy] = first["#gpPt6"];
  EXPECT_NEAR(axes.x_of(sx), x_start, axes.x_per_px()) << "start marker x";
  EXPECT_NEAR(axes.y_of(sy), y_start, axes.y_per_px()) << "start marker y";
}

TEST_F(PlotOfSimulation, TrajectoryEndMarkerInThePngSitsOnTheFinalPose) {
  const json summary = read_json(dir_ / "summary.json");
  const Axes axes(figure_entry("trajectory")["png_axes"]);
  Image png;
  std::string error;
  ASSERT_TRUE(decode_png(dir_ / "figures" / "trajectory.png", png, error)) << error;
  const int px = static_cast<int>(std::lround(axes.px_of(summary["final"]["x_m"])));
  const int py = static_cast<int>(std::lround(axes.py_of(summary["final"]["y_m"])));
  ASSERT_TRUE(px >= 0 && px < png.width && py >= 0 && py < png.height);
  // The end marker is #D55E00 (213, 94, 0); a filled square of ~12 px, so its centre is solid.
  const unsigned char* c = png.at(px, py);
  EXPECT_NEAR(c[0], 213, 12);
  EXPECT_NEAR(c[1], 94, 12);
  EXPECT_NEAR(c[2], 0, 12);
}

TEST_F(PlotOfSimulation, DrawnDataIsTheRunsData) {
  // The path's last point is the final pose exactly; the power figure reaches the CSV's extremes.
  const json summary = read_json(dir_ / "summary.json");
  std::istringstream dat(ddmr::testing::read_file(dir_ / "figures" / "trajectory.dat"));
  std::string line;
  std::vector<std::pair<double, double>> path;
  while (std::getline(dat, line)) {
    if (line.rfind("# start", 0) == 0) break;  // the path is the first block
    if (line.empty() || line[0] == '#') continue;  // a blank line is a gap in the drawn path
    std::istringstream ls(line);
    double x = 0, y = 0;
    ls >> x >> y;
    path.emplace_back(x, y);
  }
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.back().first, summary["final"]["x_m"].get<double>());
  EXPECT_EQ(path.back().second, summary["final"]["y_m"].get<double>());

  // The CSV's power_W extremes, and those of the bus series (the third block) of power.dat.
  std::istringstream csv(ddmr::testing::read_file(dir_ / "timeseries.csv"));
  std::getline(csv, line);
  double lo = INFINITY, hi = -INFINITY;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    const double p = std::stod(f[14]);
    lo = std::min(lo, p);
    hi = std::max(hi, p);
    ++rows;
  }
  std::istringstream pd(ddmr::testing::read_file(dir_ / "figures" / "power.dat"));
  int block = 0;
  double dlo = INFINITY, dhi = -INFINITY;
  std::size_t points = 0;
  while (std::getline(pd, line)) {
    if (line.rfind("# power_W", 0) == 0) block = 3;
    if (block != 3 || line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t = 0, p = 0;
    ls >> t >> p;
    dlo = std::min(dlo, p);
    dhi = std::max(dhi, p);
    ++points;
  }
  EXPECT_EQ(dlo, lo);
  EXPECT_EQ(dhi, hi);
  EXPECT_LT(lo, 0.0) << "the paper trapezoid regenerates";
  EXPECT_GT(points, 100u);
  EXPECT_LE(points, rows);
}

TEST_F(PlotOfSimulation, EnergyBreakdownAddsUpToTheEnergyDrawn) {
  const json summary = read_json(dir_ / "summary.json");
  const json& e = summary["energy"];
  std::istringstream dat(ddmr::testing::read_file(dir_ / "figures" / "energy_breakdown.dat"));
  // Each box: x y x_lo x_hi y_lo y_hi; the tallest "where it went" box ends at the energy in.
  std::string line;
  double top_out = 0.0, top_in = 0.0;
  while (std::getline(dat, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double x, y, x0, x1, y0, y1;
    ls >> x >> y >> x0 >> x1 >> y0 >> y1;
    (x == 1.0 ? top_in : top_out) = std::max(x == 1.0 ? top_in : top_out, y1);
  }
  const double in = e["drawn_J"].get<double>() + e["kinetic_initial_J"].get<double>();
  EXPECT_NEAR(top_in, in, 1e-9 * in);
  // The parts close the balance to its residual (about 1e-10 of the energy drawn).
  EXPECT_NEAR(top_out, in, 1e-6 * in);
}

TEST(Plot, CompareFolderDrawsTheThreeModelsOnOnePlotEach) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  const fs::path dir = scratch.path() / "cmp";
  ASSERT_TRUE(ddmr::compare_to_dir(s, dir).ok());
  EXPECT_EQ(ddmr::detect_run_kind(dir), ddmr::RunKind::compare);
  const std::vector<ddmr::Figure> figs = ddmr::write_figures(dir);
  std::set<std::string> names;
  for (const ddmr::Figure& f : figs) names.insert(f.name);
  for (const char* name : {"compare_power", "compare_energy", "compare_voltages", "compare_currents",
                           "wheel_speeds", "wheel_linear_speeds", "energy_breakdown"}) {
    EXPECT_TRUE(names.count(name)) << name;
  }
  for (const char* name : {"compare_power", "compare_energy"}) {
    const std::string svg = ddmr::testing::read_file(dir / "figures" / (std::string(name) + ".svg"));
    for (const char* model : {"full model", "mixed model", "motor model"}) {
      EXPECT_NE(svg.find(model), std::string::npos) << name << " has no legend entry " << model;
    }
  }
}

/// Every text a figure shows (titles, axis labels, legend entries, tic labels): the quoted
/// strings of its gnuplot script.
std::vector<std::string> figure_texts(const fs::path& gp) {
  const std::string script = ddmr::testing::read_file(gp);
  std::vector<std::string> out;
  const std::regex quoted(R"re("((?:[^"\\]|\\.)*)")re");
  for (auto it = std::sregex_iterator(script.begin(), script.end(), quoted); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1].str());
  }
  return out;
}

/// A "left" or "right" in a label must say what it is the side of (the wheel or the motor, or
/// the scale "on the left"): "kinetic energy left" or "speed (left axis)" reads like the left
/// motor. Returns the offending use, or empty.
std::string misreadable_side(const std::string& label) {
  const std::regex side(R"re(\b(left|right)\b)re");
  for (auto it = std::sregex_iterator(label.begin(), label.end(), side); it != std::sregex_iterator(); ++it) {
    const std::string after = label.substr(static_cast<std::size_t>(it->position() + it->length()));
    const std::string before = label.substr(0, static_cast<std::size_t>(it->position()));
    const bool names_a_part = after.rfind(" wheel", 0) == 0 || after.rfind(" motor", 0) == 0;
    const bool names_a_place = before.size() >= 7 && before.substr(before.size() - 7) == "on the ";
    if (!names_a_part && !names_a_place) return label;
  }
  return {};
}

TEST(Plot, NoLabelReadsLikeAWheelOrMotorSideWhenItIsNot) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  std::get<ddmr::TrapezoidSignal>(s.input_left).amplitude = 11.0;
  ASSERT_TRUE(ddmr::simulate_to_dir(s, scratch.path() / "sim").ok());
  ASSERT_TRUE(ddmr::compare_to_dir(s, scratch.path() / "cmp").ok());
  std::size_t labels = 0;
  std::string breakdown;
  for (const char* run : {"sim", "cmp"}) {
    for (const ddmr::Figure& f : ddmr::write_figures(scratch.path() / run)) {
      fs::path gp = f.svg;
      gp.replace_extension(".gp");
      for (const std::string& text : figure_texts(gp)) {
        ++labels;
        EXPECT_EQ(misreadable_side(text), "") << run << "/" << f.name;
        if (f.name == "energy_breakdown") breakdown += text + "\n";
      }
    }
  }
  EXPECT_GT(labels, 50u);
  // what the energy breakdown says instead
  EXPECT_NE(breakdown.find("kinetic energy at the end"), std::string::npos) << breakdown;
  // the rule itself
  EXPECT_NE(misreadable_side("kinetic energy left 0.1 J"), "");
  EXPECT_NE(misreadable_side("speed v (left axis)"), "");
  EXPECT_NE(misreadable_side("full model, right"), "");
  EXPECT_EQ(misreadable_side("left wheel ω_{L}"), "");
  EXPECT_EQ(misreadable_side("yaw rate ω (scale on the right)"), "");
}

/// The series of a figure's .dat, by column: each "# COLUMN: title" block of "t y" lines.
std::map<std::string, std::vector<std::pair<double, double>>> dat_series(const fs::path& dat) {
  std::map<std::string, std::vector<std::pair<double, double>>> out;
  std::istringstream in(ddmr::testing::read_file(dat));
  std::string line, column;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      column = line.substr(2, line.find(':') - 2);
    } else if (!line.empty() && !column.empty()) {
      std::istringstream ls(line);
      double t = 0.0, y = 0.0;
      ls >> t >> y;
      out[column].emplace_back(t, y);
    }
  }
  return out;
}

/// The value of a series at the point nearest to t.
double value_near(const std::vector<std::pair<double, double>>& points, double t) {
  double best = std::numeric_limits<double>::infinity(), y = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [pt, py] : points) {
    if (std::abs(pt - t) < best) best = std::abs(pt - t), y = py;
  }
  return y;
}

TEST(Plot, CompareOfAProfileDrawsTheReferenceAndTheFullModelsLaggingWheelSpeeds) {
  ScratchDir scratch;
  const fs::path file = scratch.path() / "move.toml";
  {
    std::ofstream out(file);
    out << "[motion]\ntype = \"trapezoid\"\ndistance = 5.0\nduration = 2.0\naccel_fraction = 0.25\n"
           "[supply]\nvoltage = 12.0\n";
  }
  const fs::path dir = scratch.path() / "cmp";
  ASSERT_TRUE(ddmr::compare_to_dir(ddmr::load_scenario(file, std::nullopt, {}), dir).ok());
  (void)ddmr::write_figures(dir);
  const auto series = dat_series(dir / "figures" / "wheel_speeds.dat");
  for (const char* c : {"wheel_speed_right_radps", "wheel_speed_left_radps", "wheel_speed_full_right_radps",
                        "wheel_speed_full_left_radps"}) {
    ASSERT_TRUE(series.count(c)) << c << " is not drawn";
  }
  // the reference at 1 s is the profile's plateau, d / (T (1 - f)) / r = 5 / 1.5 / 0.1 rad/s
  const double r = read_json(dir / "summary.json")["full_run"]["parameters"]["wheel"]["radius"].get<double>();
  const double plateau = 5.0 / (2.0 * (1.0 - 0.25)) / r;
  EXPECT_NEAR(value_near(series.at("wheel_speed_right_radps"), 1.0), plateau, 1e-9 * plateau);
  // the full model's own speed lags far behind it: the motors sit at V = 12 V, and at 1 s the
  // wheel is within 0.01 rad/s of the steady state of a motor at V against its viscous friction,
  // ω = K V / (R B + K²) (P3-DX: K = 0.88 V s/rad, R = 0.7 Ω, B = 0.035 N m s/rad, gear 1)
  const json p = read_json(dir / "summary.json")["full_run"]["parameters"];
  const double K = p["motor"]["torque_constant"].get<double>(), R = p["motor"]["resistance"].get<double>();
  const double B = p["motor"]["viscous_friction"].get<double>();
  ASSERT_EQ(p["gear"]["ratio"].get<double>(), 1.0);
  const double steady = K * 12.0 / (R * B + K * K);
  const double full = value_near(series.at("wheel_speed_full_right_radps"), 1.0);
  EXPECT_NEAR(full, steady, 0.01) << full;
  EXPECT_LT(full, 0.5 * plateau) << full;
  std::printf("[ info     ] at 1 s: reference %.4g rad/s, full model %.4g rad/s\n",
              value_near(series.at("wheel_speed_right_radps"), 1.0), full);
  // and the legend names both
  const std::string svg = ddmr::testing::read_file(dir / "figures" / "wheel_speeds.svg");
  EXPECT_NE(svg.find("reference"), std::string::npos);
  EXPECT_NE(svg.find("full model"), std::string::npos);
}

TEST(Plot, ReproduceFolderGetsFiguresInEachRunFolder) {
  ScratchDir scratch;
  const ddmr::ReproduceReport rep = ddmr::reproduce(scratch.path());
  ASSERT_TRUE(rep.all_passed());
  EXPECT_EQ(ddmr::detect_run_kind(scratch.path()), ddmr::RunKind::reproduce);
  ddmr::write_figures(scratch.path());
  for (const ddmr::ReproduceRun& run : rep.runs) {
    // the Fig. 11/12 run is a comparison: its figures are the three models' power and energy
    const char* figure = run.comparison ? "compare_power.png" : "trajectory.png";
    EXPECT_TRUE(fs::exists(run.dir / "figures" / figure)) << run.dir;
    if (run.comparison) {
      EXPECT_TRUE(fs::exists(run.dir / "figures" / "compare_energy.png"));
    }
    EXPECT_TRUE(fs::exists(run.dir / "figures" / "index.json")) << run.dir;
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input and failures

/// Runs the CLI with stderr and stdout together.
std::pair<int, std::string> cli(const std::string& args) {
  const std::string cmd = "'" DDMR_EXE "' " + args + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(PlotErrors, MissingFolderIsBadInputNamingIt) {
  ScratchDir scratch;
  const fs::path missing = scratch.path() / "nowhere";
  auto [code, out] = cli("plot '" + missing.string() + "'");
  EXPECT_EQ(code, 2);
  EXPECT_EQ(lines(out), 1u) << out;
  EXPECT_EQ(out, missing.string() + ": not an output folder; expected a folder written by ddmr, got "
                                    "does not exist\n");
}

TEST(PlotErrors, FolderWithoutTimeseriesIsBadInputNamingIt) {
  ScratchDir scratch;
  auto [code, out] = cli("plot '" + scratch.path().string() + "'");
  EXPECT_EQ(code, 2);
  EXPECT_EQ(lines(out), 1u) << out;
  EXPECT_NE(out.find(scratch.path().string() + ": not an output folder; expected timeseries.csv"),
            std::string::npos)
      << out;
}

TEST(PlotErrors, MalformedCsvNamesTheFileLineColumnAndColumnName) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid(), 0.01);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  // Break the power_W field (column 15) of the third data row (line 4).
  const fs::path csv = dir / "timeseries.csv";
  std::istringstream in(ddmr::testing::read_file(csv));
  std::string text, line;
  int n = 0;
  std::size_t col = 0;
  while (std::getline(in, line)) {
    if (++n == 4) {
      std::size_t pos = 0;
      for (int k = 0; k < 14; ++k) pos = line.find(',', pos) + 1;
      const std::size_t end = line.find(',', pos);
      line = line.substr(0, pos) + "1.2.3" + line.substr(end);
      col = pos + 1;
    }
    text += line + "\n";
  }
  ddmr::testing::write_text(csv, text);
  auto [code, out] = cli("plot '" + dir.string() + "'");
  EXPECT_EQ(code, 2);
  EXPECT_EQ(lines(out), 1u) << out;
  EXPECT_EQ(out, csv.string() + ":4:" + std::to_string(col) +
                     ": power_W: not a finite number; expected a number, got '1.2.3'\n");
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  // Too few fields.
  ddmr::testing::write_text(csv, ddmr::timeseries_header() + "0,1,2\n");
  std::tie(code, out) = cli("plot '" + dir.string() + "'");
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find(csv.string() + ":2:"), std::string::npos) << out;
  EXPECT_NE(out.find("too few fields"), std::string::npos) << out;
}

TEST(PlotErrors, UnwritableFiguresFolderIsBadInputAndWritesNothing) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid(), 0.5);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  // A file where the figures folder should be: it cannot be created (root or not).
  ddmr::testing::write_text(dir / "figures", "in the way\n");
  auto [code, out] = cli("plot '" + dir.string() + "'");
  EXPECT_EQ(code, 2);
  EXPECT_EQ(lines(out), 1u) << out;
  EXPECT_NE(out.find((dir / "figures").string() + ": cannot create output folder"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"figures", "scenario.toml", "summary.json", "timeseries.csv"}));
}

TEST(PlotErrors, MissingOrFailingGnuplotIsAPlotErrorAndLeavesEarlierFiguresIntact) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid(), 0.5);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  ddmr::write_figures(dir);
  const std::string before = ddmr::testing::read_file(dir / "figures" / "power.svg");
  ASSERT_FALSE(before.empty());

  ddmr::PlotOptions missing;
  missing.gnuplot = (scratch.path() / "no-such-gnuplot").string();
  try {
    ddmr::write_figures(dir, missing);
    ADD_FAILURE() << "expected a PlotError";
  } catch (const ddmr::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
  // A gnuplot that fails.
  const fs::path failing = scratch.path() / "failing-gnuplot";
  ddmr::testing::write_text(failing, "#!/bin/sh\necho '  plot x' >&2\necho 'line 1: broken' >&2\nexit 3\n");
  fs::permissions(failing, fs::perms::owner_all);
  ddmr::PlotOptions bad;
  bad.gnuplot = failing.string();
  try {
    ddmr::write_figures(dir, bad);
    ADD_FAILURE() << "expected a PlotError";
  } catch (const ddmr::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot failed on figure"), std::string::npos) << e.what();
    // gnuplot's two lines of message become one.
    EXPECT_NE(std::string(e.what()).find("(exit 3): plot x | line 1: broken"), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  EXPECT_EQ(ddmr::testing::read_file(dir / "figures" / "power.svg"), before);
  for (const auto& e : fs::directory_iterator(dir / "figures")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

}  // namespace

namespace {

/// Each block of a figure's .dat file (series in order) as (t, y) points.
std::vector<std::vector<std::pair<double, double>>> dat_blocks(const fs::path& p) {
  std::vector<std::vector<std::pair<double, double>>> blocks(1);
  std::istringstream in(ddmr::testing::read_file(p));
  std::string line;
  int blank = 0;
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    std::istringstream ls(line);
    double t = 0, y = 0;
    ls >> t >> y;
    blocks.back().emplace_back(t, y);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

TEST(Plot, ReadingInTwoHalvesDrawsTheSameSeries) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  ddmr::PlotOptions one;
  one.jobs = 1;
  ddmr::write_figures(dir, one);
  std::map<std::string, std::vector<std::vector<std::pair<double, double>>>> whole;
  for (const char* name : {"power", "energy", "currents", "wheel_speeds"}) {
    whole[name] = dat_blocks(dir / "figures" / (std::string(name) + ".dat"));
  }
  ddmr::PlotOptions two;
  two.jobs = 2;
  two.split_min_bytes = 0;  // split even this small file
  ddmr::write_figures(dir, two);
  for (const auto& [name, blocks] : whole) {
    const auto halves = dat_blocks(dir / "figures" / (name + ".dat"));
    ASSERT_EQ(halves.size(), blocks.size()) << name;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      SCOPED_TRACE(name + " series " + std::to_string(b));
      auto minmax = [](const std::vector<std::pair<double, double>>& v) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& p : v) lo = std::min(lo, p.second), hi = std::max(hi, p.second);
        return std::pair{lo, hi};
      };
      // Same extremes and ends; the running energies continue across the split (to rounding).
      const double scale = std::max(1.0, std::abs(minmax(blocks[b]).second));
      EXPECT_NEAR(minmax(halves[b]).first, minmax(blocks[b]).first, 1e-12 * scale);
      EXPECT_NEAR(minmax(halves[b]).second, minmax(blocks[b]).second, 1e-12 * scale);
      EXPECT_EQ(halves[b].front(), blocks[b].front());
      EXPECT_EQ(halves[b].back().first, blocks[b].back().first);
      EXPECT_NEAR(halves[b].back().second, blocks[b].back().second, 1e-12 * scale);
      // The column cut by the split may keep up to 4 more points.
      EXPECT_LE(halves[b].size(), blocks[b].size() + 4);
    }
  }
}

TEST(PlotErrors, ControlCharactersOfABadFieldAreEscaped) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid(), 1.0);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  const fs::path csv = dir / "timeseries.csv";
  std::istringstream in(ddmr::testing::read_file(csv));
  std::string text, line;
  int n = 0;
  while (std::getline(in, line)) {
    if (++n == 3) line = "1\x01\t" + line.substr(line.find(','));
    text += line + "\n";
  }
  ddmr::testing::write_text(csv, text);
  try {
    ddmr::write_figures(dir);
    ADD_FAILURE() << "expected an InputError";
  } catch (const ddmr::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              csv.string() + ":3:1: time_s: not a finite number; expected a number, got '1\\x01\\t'");
  }
}

TEST(PlotErrors, AnErrorInTheSecondHalfNamesItsLine) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid(), 1.0);
  const fs::path dir = scratch.path() / "run";
  ASSERT_TRUE(ddmr::simulate_to_dir(s, dir).ok());
  const fs::path csv = dir / "timeseries.csv";
  std::istringstream in(ddmr::testing::read_file(csv));
  std::string text, line;
  int n = 0;
  while (std::getline(in, line)) {
    if (++n == 900) line = "oops" + line.substr(line.find(','));  // line 900 of 1002
    text += line + "\n";
  }
  ddmr::testing::write_text(csv, text);
  ddmr::PlotOptions two;
  two.split_min_bytes = 0;
  try {
    ddmr::write_figures(dir, two);
    ADD_FAILURE() << "expected an InputError";
  } catch (const ddmr::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              csv.string() + ":900:1: time_s: not a finite number; expected a number, got 'oops'");
  }
}

}  // namespace

namespace {

TEST(PlotCli, SimulateAndComparePlotWriteFiguresAndReport) {
  ScratchDir scratch;
  const fs::path sim = scratch.path() / "sim";
  auto [code, out] = cli("simulate --plot --out '" + sim.string() + "' --set simulation.duration=2");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("wrote " + (sim / "report.html").string()), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(sim / "figures" / "trajectory.svg"));
  EXPECT_TRUE(fs::exists(sim / "figures" / "energy_breakdown.png"));
  const fs::path cmp = scratch.path() / "cmp";
  std::tie(code, out) = cli("compare --plot --quiet --out '" + cmp.string() + "'");
  EXPECT_EQ(code, 0) << out;
  EXPECT_EQ(out, "");
  EXPECT_TRUE(fs::exists(cmp / "figures" / "compare_power.png"));
  EXPECT_TRUE(fs::exists(cmp / "report.html"));
  // ddmr plot redraws from the files alone.
  fs::remove_all(sim / "figures");
  fs::remove(sim / "report.html");
  std::tie(code, out) = cli("plot --quiet '" + sim.string() + "'");
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(fs::exists(sim / "figures" / "power.svg"));
  EXPECT_TRUE(fs::exists(sim / "report.html"));
  std::tie(code, out) = cli("plot");
  EXPECT_EQ(code, 2) << out;
}

}  // namespace

namespace {

TEST(Plot, ABatteryRunAddsItsStateOfChargeVoltageAndCurrentFigures) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  ddmr::BatteryParams b;
  b.capacity_Ah = 1.0;
  b.ocv = {{0.0, 11.8}, {1.0, 12.7}};
  b.resistance = 0.02;
  s.battery = b;
  ASSERT_TRUE(ddmr::simulate_to_dir(s, scratch.path() / "sim").ok());
  std::map<std::string, std::string> labels;
  for (const ddmr::Figure& f : ddmr::write_figures(scratch.path() / "sim"))
    labels[f.name] = ddmr::testing::read_file(f.svg);
  ASSERT_EQ(labels.count("battery_soc"), 1u);
  ASSERT_EQ(labels.count("battery_voltage"), 1u);
  ASSERT_EQ(labels.count("battery_current"), 1u);
  EXPECT_NE(labels["battery_soc"].find("state of charge"), std::string::npos);
  EXPECT_NE(labels["battery_voltage"].find("voltage (V)"), std::string::npos);
  EXPECT_NE(labels["battery_current"].find("current (A)"), std::string::npos);
  // the breakdown shows the battery's chain: chemical = terminal + R0 + RC + coulombic + ΔE_RC
  ASSERT_EQ(labels.count("energy_breakdown"), 1u);
  for (const char* l : {"battery: chemical", "battery: at its terminals", "battery: R0 loss",
                        "battery: RC pair loss", "battery: coulombic loss",
                        "battery: left in the RC pairs"})
    EXPECT_NE(labels["energy_breakdown"].find(l), std::string::npos) << l;
}

TEST(Plot, ARunWithoutABatteryHasNoBatteryFigures) {
  ScratchDir scratch;
  ddmr::Scenario s = ddmr::testing::make_scenario(ddmr::testing::paper_trapezoid(),
                                                  ddmr::testing::paper_trapezoid());
  ASSERT_TRUE(ddmr::simulate_to_dir(s, scratch.path() / "sim").ok());
  for (const ddmr::Figure& f : ddmr::write_figures(scratch.path() / "sim"))
    EXPECT_EQ(f.name.rfind("battery_", 0), std::string::npos) << f.name;
}

}  // namespace
