#include "figure_specs.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include <fmt/format.h>

#include "ddmr/model/power_terms.hpp"

namespace ddmr::plot_detail {

namespace {

constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};  // Okabe-Ito
constexpr int kDash[] = {1, 2, 4, 5, 3, 1, 2};

/// Text from data (model names) shown in enhanced mode without markup.
std::string plain_label(std::string s) {
  for (char& c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') c = ' ';
  }
  return s;
}

std::string common_preamble(const PlotOptions& o, const FigureFiles& f) {
  std::string s;
  s += fmt::format("# ddmr figure '{}': {}\n", f.name, f.title);
  s += "# Redraw in this folder with: gnuplot " + f.name + ".gp\n";
  s += fmt::format("if (!exists(\"datafile\")) datafile = \"{}.dat\"\n", f.name);
  s += fmt::format("if (!exists(\"out_svg\")) out_svg = \"{}.svg\"\n", f.name);
  s += fmt::format("if (!exists(\"out_png\")) out_png = \"{}.png\"\n", f.name);
  s += "set encoding utf8\n";
  s += fmt::format(
      "set terminal svg size {},{} fixed enhanced font \"DejaVu Sans,16\" linewidth 1.25 "
      "background rgb \"white\"\n",
      o.width_px, o.height_px);
  s += "set output out_svg\n";
  for (int i = 0; i < 7; ++i) {
    s += fmt::format("set linetype {} lc rgb \"{}\" lw 2 dt {} pt 7\n", i + 1, kColours[i], kDash[i]);
  }
  s += "set border lw 1.2\n";
  s += "set grid xtics ytics mxtics mytics lt 1 lw 0.8 lc rgb \"#d8d8d8\", lt 1 lw 0.5 lc rgb \"#eeeeee\"\n";
  s += "set mxtics\nset mytics\nset tics out nomirror\n";
  // The key in a band of its own under the x label (gnuplot's "below" can touch the label).
  s += "set bmargin 5.5\n";
  s += "set key at screen 0.5, screen 0.012 center bottom horizontal samplen 2.5 spacing 1.1 "
       "width 2 maxrows 1 noautotitle\n";
  s += "set title font \",18\"\n";
  return s;
}

std::string common_postamble(const PlotOptions& o) {
  std::string s;
  s += "if (exists(\"out_axes\")) {\n";
  s += "  set print out_axes\n";
  s += "  print sprintf(\"%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\", GPVAL_X_MIN, "
       "GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX, GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, "
       "GPVAL_TERM_YMIN, GPVAL_TERM_YMAX)\n";
  s += "}\n";
  s += fmt::format(
      "set terminal pngcairo size {},{} enhanced font \"DejaVu Sans,14\" linewidth 1.25 "
      "background rgb \"white\"\n",
      o.width_px, o.height_px);
  s += "set output out_png\nreplot\n";
  s += "if (exists(\"out_axes\")) {\n";
  s += "  print sprintf(\"%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\", GPVAL_X_MIN, "
       "GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX, GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, "
       "GPVAL_TERM_YMIN, GPVAL_TERM_YMAX)\n";
  s += "  unset print\n";
  s += "}\n";
  s += "unset output\n";
  return s;
}

/// A y range for gnuplot: autoscaled, unless the data is flat (then centred on the value).
std::string range_for(const char* axis, double lo, double hi) {
  if (!(lo <= hi)) return fmt::format("set {}range [-1:1]\n", axis);
  const double span = hi - lo;
  const double mag = std::max({std::abs(lo), std::abs(hi), 1e-300});
  if (span <= 1e-9 * mag || span == 0.0) {
    const double half = mag > 1e-12 ? 0.1 * mag : 1.0;
    const double mid = 0.5 * (lo + hi);
    return fmt::format("set {}range [{}:{}]\n", axis, mid - half, mid + half);
  }
  return fmt::format("set autoscale {}\nset offsets 0, 0, 0, 0\n", axis);
}

/// The final times etc. needed for labels.
std::string seconds_label(double t) { return fmt::format("{:.4g} s", t); }

struct Box {
  std::string title;
  double x, lo, hi;
  std::string colour;
};

}  // namespace

std::vector<TimeFigureSpec> time_figure_specs(const std::vector<std::string>& models) {
  std::vector<TimeFigureSpec> f = {
      {"wheel_speeds", "Wheel angular speeds", "wheel angular speed ω (rad/s)", "",
       {{"wheel_speed_right_radps", "right wheel ω_{R}"}, {"wheel_speed_left_radps", "left wheel ω_{L}"}}},
      {"wheel_linear_speeds", "Wheel linear speeds, v = r ω", "wheel linear speed (m/s)", "",
       {{kLinRight, "right wheel v_{R}"}, {kLinLeft, "left wheel v_{L}"}}},
      {"speed_yaw_rate", "Robot speed and yaw rate", "speed v (m/s)", "yaw rate ω (rad/s)",
       {{"speed_mps", "speed v (scale on the left)"}, {"yaw_rate_radps", "yaw rate ω (scale on the right)", true}}},
      {"voltages", "Motor voltages", "voltage (V)", "",
       {{"voltage_right_V", "right motor V_{R}"}, {"voltage_left_V", "left motor V_{L}"}}},
      {"currents", "Motor currents", "current (A)", "",
       {{"current_right_A", "right motor i_{R}"}, {"current_left_A", "left motor i_{L}"}}},
      {"power", "Electrical power of the motors and the bus", "power (W)", "",
       {{"power_right_W", "right motor P_{R} = V_{R} i_{R}"},
        {"power_left_W", "left motor P_{L} = V_{L} i_{L}"},
        {"power_W", "bus P = P_{R} + P_{L}"}}},
      {"energy", "Energy over time: net, drawn and returned", "energy (J)", "",
       {{"energy_J", "net ∫ P dt"}, {kDrawn, "drawn ∫ max(P, 0) dt"},
        {kReturned, "returned ∫ max(−P, 0) dt"}}},
      // a run with a [battery] (timeseries.csv's battery columns; absent otherwise)
      {"battery_soc", "Battery state of charge", "state of charge s", "",
       {{"soc", "state of charge s"}}},
      {"battery_voltage", "Battery terminal voltage", "voltage (V)", "",
       {{"battery_voltage_V", "terminal voltage V_{t}"}}},
      {"battery_current", "Battery current (> 0 discharge)", "current (A)", "",
       {{"battery_current_A", "battery current I"}}},
  };
  if (!models.empty()) {
    // A comparison: wheel_speed_SIDE_radps is the motion the mixed and motor models are given
    // (a profile's reference); the full model's own speeds lag behind it under speed control.
    TimeFigureSpec& w = f.front();
    w.title = "Wheel angular speeds: reference (mixed and motor models) and full model";
    w.series = {{"wheel_speed_right_radps", "right wheel ω_{R}, reference"},
                {"wheel_speed_left_radps", "left wheel ω_{L}, reference"},
                {"wheel_speed_full_right_radps", "right wheel ω_{R}, full model"},
                {"wheel_speed_full_left_radps", "left wheel ω_{L}, full model"}};
    TimeFigureSpec p{"compare_power", "Power of the energy models", "power (W)", "", {}};
    TimeFigureSpec e{"compare_energy", "Energy of the energy models", "energy (J)", "", {}};
    for (const std::string& m : models) {
      p.series.push_back({"power_" + m + "_W", plain_label(m) + " model"});
      e.series.push_back({"energy_" + m + "_J", plain_label(m) + " model"});
    }
    f.push_back(std::move(p));
    f.push_back(std::move(e));
    // Each model's voltages and currents, right and left (a comparison has no motor_* columns).
    TimeFigureSpec v{"compare_voltages", "Motor voltages of the energy models", "voltage (V)", "", {}};
    TimeFigureSpec i{"compare_currents", "Motor currents of the energy models", "current (A)", "", {}};
    for (const std::string& m : models) {
      for (const char* side : {"right", "left"}) {
        const std::string label = plain_label(m) + " model, " + side + " motor";
        v.series.push_back({"voltage_" + m + "_" + side + "_V", label});
        i.series.push_back({"current_" + m + "_" + side + "_A", label});
      }
    }
    f.push_back(std::move(v));
    f.push_back(std::move(i));
  }
  return f;
}

PendingFigure time_figure(const PlotOptions& o, const FigureFiles& ff, const TimeFigureSpec& spec,
                          const std::vector<std::vector<ReducedPoint>>& series, double t0,
                          double t1) {
  PendingFigure pf{ff, {}, {}};
  std::string& d = pf.data;
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  for (std::size_t k = 0; k < series.size(); ++k) {
    const int ax = spec.series[k].y2 ? 1 : 0;
    d += fmt::format("# {}: {} (t in s)\n", spec.series[k].column, spec.series[k].title);
    for (const ReducedPoint& p : series[k]) {
      fmt::format_to(std::back_inserter(d), "{} {}\n", p.t, p.y);
      lo[ax] = std::min(lo[ax], p.y);
      hi[ax] = std::max(hi[ax], p.y);
    }
    d += "\n\n";
  }
  std::string& s = pf.script;
  s = common_preamble(o, ff);
  s += "set title " + gp_quote(spec.title) + "\n";
  if (series.size() > 3) s += "set bmargin 7\nset key maxrows 2\n";  // the key takes two rows
  s += "set xlabel \"time t (s)\"\n";
  s += "set ylabel " + gp_quote(spec.ylabel) + "\n";
  if (t1 > t0) {
    s += fmt::format("set xrange [{}:{}]\n", t0, t1);
  } else {
    s += fmt::format("set xrange [{}:{}]\n", t0 - 0.5, t0 + 0.5);
  }
  s += range_for("y", lo[0], hi[0]);
  const bool has_y2 = !spec.y2label.empty();
  if (has_y2) {
    s += "set ytics nomirror\nset y2tics\nset my2tics\n";
    s += "set y2label " + gp_quote(spec.y2label) + "\n";
    s += range_for("y2", lo[1], hi[1]);
  }
  s += "plot ";
  for (std::size_t k = 0; k < series.size(); ++k) {
    if (k > 0) s += ", \\\n     ";
    s += fmt::format("datafile index {} using 1:2 with lines lt {} title {}{}", k, k + 1,
                     gp_quote(spec.series[k].title), spec.series[k].y2 ? " axes x1y2" : "");
  }
  s += "\n";
  s += common_postamble(o);
  return pf;
}

PendingFigure breakdown_figure(const PlotOptions& o, const FigureFiles& ff, const json& summary) {
  auto e = [&](const char* key) { return number_at(summary, std::string("/energy/") + key).value_or(0.0); };
  const double drawn = e("drawn_J"), kin0 = e("kinetic_initial_J");
  // the bus side (outside E_net): the electronics draw from the supply beside the motors, and the
  // brake resistor burns a part of what the motors return
  const double electronics = e("electronics_J"), brake = e("brake_loss_J");
  const double base = drawn + kin0 + electronics;
  auto pct = [&](double v) { return base > 0.0 ? fmt::format(" ({:.1f} %)", 100.0 * v / base) : std::string(); };
  std::vector<Box> boxes;
  boxes.push_back({fmt::format("drawn from the supply {:.4g} J", drawn), 1.0, 0.0, drawn, "#7f7f7f"});
  if (kin0 > 0.0) {
    boxes.push_back({fmt::format("kinetic energy at start {:.4g} J", kin0), 1.0, drawn, drawn + kin0, "#bbbbbb"});
  }
  if (electronics > 0.0) {
    boxes.push_back({fmt::format("drawn by the electronics {:.4g} J", electronics), 1.0,
                     drawn + kin0, base, "#8E8CC2"});
  }
  // "where it went": the ledger's terms in their figure order, then what went back to the supply
  struct Part {
    std::string key, label, colour;
    bool always;
  };
  std::vector<std::pair<int, Part>> ranked;
  for (const PowerTerm& t : kPowerTerms) {
    ranked.push_back({t.figure_rank, {std::string(t.key), std::string(t.figure_label),
                                      std::string(t.colour), t.figure_always}});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Part> parts;
  for (auto& [rank, part] : ranked) parts.push_back(std::move(part));
  parts.push_back({"returned_J", "returned to the bus", "#009E73", true});
  double top = 0.0;
  for (const Part& p : parts) {
    // what the motors returned less what the brake resistor burnt of it (a box of its own)
    const double v = p.key == "returned_J" ? std::max(e("returned_J") - brake, 0.0) : e(p.key.c_str());
    if (!p.always && !(v > 1e-12 * std::max(base, 1e-300))) continue;
    const double h = std::max(v, 0.0);
    boxes.push_back({fmt::format("{} {:.4g} J{}", p.label, v, pct(v)), 2.0, top, top + h, p.colour});
    top += h;
  }
  // a run with a battery: the battery's chain, chemical = terminal + R0 + RC + coulombic + the
  // energy left in the RC pairs (summary.json battery.*), as two more bars
  const bool battery = summary.contains("battery") && summary["battery"].is_object();
  double battery_top = 0.0;
  if (battery) {
    auto bv = [&](const char* key) {
      return number_at(summary, std::string("/battery/") + key).value_or(0.0);
    };
    const double chem = bv("chemical_energy_J");
    boxes.push_back({fmt::format("battery: chemical {:.4g} J", chem), 3.0, 0.0, std::max(chem, 0.0),
                     "#5a5a5a"});
    const std::pair<const char*, const char*> chain[] = {
        {"terminal_energy_J", "battery: at its terminals"},
        {"r0_loss_J", "battery: R0 loss"},
        {"rc_loss_J", "battery: RC pair loss"},
        {"coulombic_loss_J", "battery: coulombic loss"},
        {"rc_stored_J", "battery: left in the RC pairs (ΔE_RC)"}};
    const char* colours[] = {"#56B4E9", "#D55E00", "#E69F00", "#CC79A7", "#F0E442"};
    double top_b = 0.0;
    for (std::size_t k = 0; k < std::size(chain); ++k) {
      const double v = bv(chain[k].first);
      const double h = std::max(v, 0.0);
      const std::string share =
          chem > 0.0 ? fmt::format(" ({:.1f} %)", 100.0 * v / chem) : std::string();
      boxes.push_back({fmt::format("{} {:.4g} J{}", chain[k].second, v, share), 4.0, top_b,
                       top_b + h, colours[k]});
      top_b += h;
    }
    battery_top = std::max(chem, top_b);
  }
  PendingFigure pf{ff, {}, {}};
  for (const Box& b : boxes) {
    pf.data += fmt::format("# {}\n{} {} {} {} {} {}\n\n\n", b.title, b.x, 0.5 * (b.lo + b.hi),
                           b.x - 0.3, b.x + 0.3, b.lo, b.hi);
  }
  const double residual = e("balance_residual_J");
  std::string& s = pf.script;
  s = common_preamble(o, ff);
  s += "set title " +
       gp_quote(fmt::format("Energy breakdown (residual {:.3g} J)", residual)) + "\n";
  s += "set bmargin 3\n";
  s += "set key default\n";
  s += "set key outside right center vertical Left reverse samplen 1.5 spacing 1.4 width 1 maxrows 20\n";
  s += "set ylabel \"energy (J)\"\n";
  s += battery ? "set xrange [0.4:4.6]\n" : "set xrange [0.4:2.6]\n";
  // A run that moves no energy still gets a readable axis.
  const double y_top = std::max({base, top, battery_top});
  s += fmt::format("set yrange [0:{}]\n", y_top > 0.0 ? 1.08 * y_top : 1.0);
  s += battery ? "set xtics (\"energy\\nin\" 1, \"where it\\nwent\" 2, \"battery\\nchemical\" 3, "
                 "\"where it\\nwent\" 4) scale 0\n"
               : "set xtics (\"energy in\" 1, \"where it went\" 2) scale 0\n";
  s += "unset mxtics\nset grid noxtics nomxtics\n";
  s += "set style fill solid 0.9 border lc rgb \"#333333\"\n";
  s += "plot ";
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (k > 0) s += ", \\\n     ";
    s += fmt::format("datafile index {} using 1:2:3:4:5:6 with boxxyerror lc rgb \"{}\" dt solid title {}",
                     k, boxes[k].colour, gp_quote(boxes[k].title));
  }
  s += "\n";
  s += common_postamble(o);
  return pf;
}

PlaneRange plane_range(double xmin, double xmax, double ymin, double ymax, const PlotOptions& o) {
  double sx = xmax - xmin, sy = ymax - ymin;
  const double span = std::max({sx, sy, 1e-3});
  sx = std::max(sx, 1e-9 * span);
  sy = std::max(sy, 1e-9 * span);
  // Margins: labels on the left and bottom, title and key on top (pixels, approximate).
  const double aspect = std::max(1.0, static_cast<double>(o.width_px) - 170.0) /
                        std::max(1.0, static_cast<double>(o.height_px) - 170.0);
  double w = sx * 1.1 + 0.02 * span, h = sy * 1.1 + 0.02 * span;
  if (w / h > aspect) {
    h = w / aspect;
  } else {
    w = h * aspect;
  }
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  return {cx - 0.5 * w, cx + 0.5 * w, cy - 0.5 * h, cy + 0.5 * h};
}

PendingFigure trajectory_figure(const PlotOptions& o, const FigureFiles& ff,
                                const std::vector<PathPoint>& path, const PlaneRange& r,
                                double t0, double t1) {
  PendingFigure pf{ff, {}, {}};
  std::string& d = pf.data;
  d += "# path of the centre: x_m y_m\n";
  for (const PathPoint& p : path) {
    if (p.gap_before) d += "\n";
    fmt::format_to(std::back_inserter(d), "{} {}\n", p.x, p.y);
  }
  d += "\n\n";
  if (!path.empty()) {
    d += fmt::format("# start\n{} {}\n\n\n", path.front().x, path.front().y);
    d += fmt::format("# end\n{} {}\n\n\n", path.back().x, path.back().y);
  }
  std::string& s = pf.script;
  s = common_preamble(o, ff);
  s += "set title \"Trajectory of the centre (equal scales)\"\n";
  s += "set xlabel \"x (m)\"\nset ylabel \"y (m)\"\n";
  s += "set size ratio -1\n";
  s += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", r.x0, r.x1, r.y0, r.y1);
  s += "plot datafile index 0 using 1:2 with lines lt 1 title \"path of the centre\"";
  if (!path.empty()) {
    s += ", \\\n     datafile index 1 using 1:2 with points pt 7 ps 2.2 lc rgb \"#009E73\" notitle";
    s += ", \\\n     datafile index 2 using 1:2 with points pt 5 ps 2.0 lc rgb \"#D55E00\" notitle";
    s += ", \\\n     keyentry with points pt 7 ps 2.2 lc rgb \"#009E73\" title " +
         gp_quote("start, t = " + seconds_label(t0));
    s += ", \\\n     keyentry with points pt 5 ps 2.0 lc rgb \"#D55E00\" title " +
         gp_quote("end, t = " + seconds_label(t1));
  }
  s += "\n";
  s += common_postamble(o);
  return pf;
}

}  // namespace ddmr::plot_detail

namespace ddmr::plot_detail {

std::string figure_preamble(const PlotOptions& o, const FigureFiles& f) {
  return common_preamble(o, f);
}

std::string figure_postamble(const PlotOptions& o) { return common_postamble(o); }

}  // namespace ddmr::plot_detail
