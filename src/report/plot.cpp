#include "ddmr/report/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <exception>
#include <functional>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/io/output.hpp"

extern char** environ;

namespace ddmr {
namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Reading an output folder

namespace {

[[noreturn]] void input_error(const fs::path& file, std::uint64_t line, std::uint64_t col,
                              const std::string& key, const std::string& problem,
                              const std::string& expected = {}, const std::string& got = {}) {
  throw InputError(SourcePos{file.string(), static_cast<std::uint32_t>(line),
                             static_cast<std::uint32_t>(col)},
                   key, problem, expected, got);
}

/// A read-only memory map of a whole file.
class MappedFile {
 public:
  explicit MappedFile(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) input_error(path, 0, 0, "", "cannot open file", "", std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int err = errno;
      ::close(fd);
      input_error(path, 0, 0, "", "cannot read file", "", std::strerror(err));
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        const int err = errno;
        ::close(fd);
        input_error(path, 0, 0, "", "cannot read file", "", std::strerror(err));
      }
      ::madvise(p, size_, MADV_SEQUENTIAL);
      data_ = static_cast<const char*>(p);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const char* begin() const { return data_; }
  const char* end() const { return data_ + size_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

/// timeseries.csv: its header, and a parser of its rows.
class Csv {
 public:
  explicit Csv(fs::path path) : path_(std::move(path)), file_(path_) {
    const char* p = file_.begin();
    const char* e = file_.end();
    const char* nl = p == nullptr ? nullptr : static_cast<const char*>(std::memchr(p, '\n', e - p));
    if (p == nullptr || nl == nullptr) input_error(path_, 1, 1, "", "no header line", "the CSV header", "");
    std::string header(p, nl);
    if (!header.empty() && header.back() == '\r') header.pop_back();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = header.find(',', start);
      columns_.push_back(header.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    data_ = nl + 1;
  }

  const fs::path& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  /// The index of a column by name, or -1.
  int column(const std::string& name) const {
    const auto it = std::find(columns_.begin(), columns_.end(), name);
    return it == columns_.end() ? -1 : static_cast<int>(it - columns_.begin());
  }
  bool has(const std::string& name) const { return column(name) >= 0; }

  /// The data rows: from the first byte after the header to the end of the file.
  const char* data_begin() const { return data_; }
  const char* data_end() const { return file_.end(); }

  /// Where the row after the middle of [begin, end) starts (end if there is none).
  static const char* split_point(const char* begin, const char* end) {
    const char* mid = begin + (end - begin) / 2;
    const char* nl = static_cast<const char*>(std::memchr(mid, '\n', end - mid));
    return nl == nullptr ? end : nl + 1;
  }

  /// Calls f(values, line) for every data row in [begin, end) (whole rows; the first on line
  /// `first_line`); only the columns with wanted[i] are parsed. With validate false, a row's rest
  /// after its last wanted column is skipped unchecked (for a second pass over a checked file).
  template <class F>
  void for_each_row(const std::vector<char>& wanted, F&& f, const char* begin = nullptr,
                    const char* end = nullptr, std::uint64_t first_line = 2,
                    bool validate = true) const {
    std::vector<double> v(columns_.size(), 0.0);
    const char* p = begin != nullptr ? begin : data_;
    const char* e = end != nullptr ? end : file_.end();
    std::size_t last_wanted = 0;
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      if (wanted[i]) last_wanted = i;
    }
    std::uint64_t line = first_line;
    for (; p < e; ++line) {
      if (*p == '\n' || (*p == '\r' && p + 1 < e && p[1] == '\n')) {  // a blank line
        p += *p == '\r' ? 2 : 1;
        continue;
      }
      p = parse_row(p, e, line, wanted, v.data(), validate ? columns_.size() : last_wanted + 1);
      if (!validate) {
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', e - p));
        p = nl == nullptr ? e : nl + 1;
      }
      f(static_cast<const double*>(v.data()), line);
    }
  }

  /// The values of the first and the last data row (all columns). Throws if there is none.
  std::pair<std::vector<double>, std::vector<double>> first_and_last() const {
    const std::vector<char> all(columns_.size(), 1);
    const char* e = file_.end();
    const char* p = data_;
    while (p < e && (*p == '\n' || *p == '\r')) ++p;
    if (p >= e) input_error(path_, 2, 1, "", "no data rows", "at least one row after the header");
    std::vector<double> first(columns_.size()), last(columns_.size());
    parse_row(p, e, 2, all, first.data());
    const char* q = e;
    while (q > p && (q[-1] == '\n' || q[-1] == '\r')) --q;
    const char* s = q;
    while (s > p && s[-1] != '\n') --s;
    try {
      parse_row(s, e, 0, all, last.data());
    } catch (const InputError&) {
      for_each_row(all, [](const double*, std::uint64_t) {});  // names the line
      throw;
    }
    return {std::move(first), std::move(last)};
  }

 private:
  /// Parses the first `fields` fields of the row at p (all of them: the whole row, checked).
  const char* parse_row(const char* p, const char* e, std::uint64_t line,
                        const std::vector<char>& wanted, double* v,
                        std::size_t fields = static_cast<std::size_t>(-1)) const {
    const char* row = p;
    const std::size_t n = columns_.size();
    const std::size_t stop = std::min(n, fields);
    for (std::size_t i = 0; i < stop; ++i) {
      const char* field = p;
      if (wanted[i]) {
        const auto [q, ec] = std::from_chars(p, e, v[i]);
        const bool ends = q == e || *q == ',' || *q == '\n' || *q == '\r';
        if (ec != std::errc() || !ends || !std::isfinite(v[i])) {
          const char* fe = field;
          while (fe < e && *fe != ',' && *fe != '\n' && *fe != '\r') ++fe;
          std::string got(field, std::min<std::size_t>(fe - field, 40));
          input_error(path_, line, field - row + 1, columns_[i],
                      fe == field ? "empty field" : "not a finite number", "a number",
                      fmt::format("'{}'", got));
        }
        p = q;
      } else {
        while (p < e && *p != ',' && *p != '\n' && *p != '\r') ++p;
      }
      const bool last_field = i + 1 == n;
      if (i + 1 == stop && !last_field) break;  // the caller skips the rest of the row
      if (!last_field) {
        if (p >= e || *p != ',') {
          input_error(path_, line, p - row + 1, "", "too few fields",
                      fmt::format("{} fields", n), fmt::format("{}", i + 1));
        }
        ++p;
      } else {
        if (p < e && *p == ',') {
          input_error(path_, line, p - row + 1, "", "too many fields", fmt::format("{} fields", n),
                      "more");
        }
        if (p < e && *p == '\r') ++p;
        if (p < e && *p == '\n') ++p;
      }
    }
    return p;
  }

  fs::path path_;
  MappedFile file_;
  std::vector<std::string> columns_;
  const char* data_ = nullptr;
};

json read_json_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) input_error(path, 0, 0, "", "cannot open file", "", std::strerror(errno));
  std::ostringstream os;
  os << in.rdbuf();
  const std::string text = os.str();
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Report the line of the byte nlohmann names.
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const std::uint64_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
    input_error(path, line, 0, "", "not valid JSON", "", e.what());
  }
}

/// A number at a JSON pointer, or nullopt.
std::optional<double> number_at(const json& j, const std::string& pointer) {
  const json::json_pointer ptr(pointer);
  if (!j.contains(ptr)) return std::nullopt;
  const json& v = j.at(ptr);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

/// Models of a compare run: the MODEL of every power_MODEL_W column other than right and left.
std::vector<std::string> compare_models(const std::vector<std::string>& columns) {
  std::vector<std::string> models;
  for (const std::string& c : columns) {
    if (c.size() > 8 && c.rfind("power_", 0) == 0 && c.compare(c.size() - 2, 2, "_W") == 0) {
      const std::string m = c.substr(6, c.size() - 8);
      if (m != "right" && m != "left") models.push_back(m);
    }
  }
  return models;
}

}  // namespace

RunKind detect_run_kind(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    input_error(dir, 0, 0, "", "not an output folder", "a folder written by ddmr",
                fs::exists(dir, ec) ? "not a folder" : "does not exist");
  }
  if (fs::exists(dir / "checks.json", ec)) return RunKind::reproduce;
  const fs::path csv_path = dir / "timeseries.csv";
  if (!fs::exists(csv_path, ec)) {
    input_error(dir, 0, 0, "", "not an output folder",
                "timeseries.csv (simulate, compare) or checks.json (reproduce)", "neither");
  }
  const Csv csv(csv_path);
  if (!csv.has("time_s")) {
    input_error(csv_path, 1, 1, "time_s", "missing column", "a time_s column", "");
  }
  return compare_models(csv.columns()).empty() ? RunKind::simulate : RunKind::compare;
}

// ---------------------------------------------------------------------------------------------
// Figures

namespace {

constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};  // Okabe-Ito
constexpr int kDash[] = {1, 2, 4, 5, 3, 1, 2};

/// A gnuplot double-quoted string.
std::string gp_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// Text from data (model names) shown in enhanced mode without markup.
std::string plain_label(std::string s) {
  for (char& c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') c = ' ';
  }
  return s;
}

struct SeriesSpec {
  std::string column;  ///< a CSV column or a derived one
  std::string title;
  bool y2 = false;
};

struct TimeFigureSpec {
  std::string name, title, ylabel, y2label;
  std::vector<SeriesSpec> series;
};

/// The derived columns computed while reading.
constexpr const char* kLinRight = "wheel_linear_speed_right_mps";
constexpr const char* kLinLeft = "wheel_linear_speed_left_mps";
constexpr const char* kDrawn = "energy_drawn_J";
constexpr const char* kReturned = "energy_returned_J";

std::vector<TimeFigureSpec> time_figure_specs(const std::vector<std::string>& models) {
  std::vector<TimeFigureSpec> f = {
      {"wheel_speeds", "Wheel angular speeds", "wheel angular speed ω (rad/s)", "",
       {{"wheel_speed_right_radps", "right wheel ω_{R}"}, {"wheel_speed_left_radps", "left wheel ω_{L}"}}},
      {"wheel_linear_speeds", "Wheel linear speeds, v = r ω", "wheel linear speed (m/s)", "",
       {{kLinRight, "right wheel v_{R}"}, {kLinLeft, "left wheel v_{L}"}}},
      {"speed_yaw_rate", "Robot speed and yaw rate", "speed v (m/s)", "yaw rate ω (rad/s)",
       {{"speed_mps", "speed v (left axis)"}, {"yaw_rate_radps", "yaw rate ω (right axis)", true}}},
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
  };
  if (!models.empty()) {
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
        const std::string label = plain_label(m) + " model, " + side;
        v.series.push_back({"voltage_" + m + "_" + side + "_V", label});
        i.series.push_back({"current_" + m + "_" + side + "_A", label});
      }
    }
    f.push_back(std::move(v));
    f.push_back(std::move(i));
  }
  return f;
}

/// Where the files of one figure are written before they are renamed into place.
struct FigureFiles {
  std::string name, title;
  fs::path dir;
  std::string tmp_suffix;
  fs::path final_path(const std::string& ext) const { return dir / (name + ext); }
  std::string tmp_name(const std::string& ext) const { return "." + name + ext + tmp_suffix; }
  fs::path tmp_path(const std::string& ext) const { return dir / tmp_name(ext); }
};

/// The plot-area mapping gnuplot reports (terminal pixels, y from the bottom) and data ranges.
struct Axes {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  double term_x_min = 0, term_x_max = 0, term_y_min = 0, term_y_max = 0;
};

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

/// A figure ready to run: its script and data, and the files it will produce.
struct PendingFigure {
  FigureFiles files;
  std::string script, data;
};

/// The final times etc. needed for labels.
std::string seconds_label(double t) { return fmt::format("{:.4g} s", t); }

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

struct Box {
  std::string title;
  double x, lo, hi;
  const char* colour;
};

PendingFigure breakdown_figure(const PlotOptions& o, const FigureFiles& ff, const json& summary) {
  auto e = [&](const char* key) { return number_at(summary, std::string("/energy/") + key).value_or(0.0); };
  const double drawn = e("drawn_J"), kin0 = e("kinetic_initial_J");
  const double base = drawn + kin0;
  auto pct = [&](double v) { return base > 0.0 ? fmt::format(" ({:.1f} %)", 100.0 * v / base) : std::string(); };
  std::vector<Box> boxes;
  boxes.push_back({fmt::format("drawn from the supply {:.4g} J", drawn), 1.0, 0.0, drawn, "#7f7f7f"});
  if (kin0 > 0.0) {
    boxes.push_back({fmt::format("kinetic energy at start {:.4g} J", kin0), 1.0, drawn, base, "#bbbbbb"});
  }
  struct Part {
    const char* key;
    const char* label;
    const char* colour;
    bool always;
  };
  const Part parts[] = {{"copper_loss_J", "copper loss R i²", "#D55E00", true},
                        {"friction_loss_J", "friction loss B ω²", "#E69F00", true},
                        {"kinetic_final_J", "kinetic energy left", "#0072B2", true},
                        {"magnetic_final_J", "magnetic energy left ½ L i²", "#56B4E9", false},
                        {"conversion_mismatch_J", "K_t ≠ K_e mismatch", "#CC79A7", false},
                        {"returned_J", "returned to the supply", "#009E73", true}};
  double top = 0.0;
  for (const Part& p : parts) {
    const double v = e(p.key);
    if (!p.always && !(v > 1e-12 * std::max(base, 1e-300))) continue;
    const double h = std::max(v, 0.0);
    boxes.push_back({fmt::format("{} {:.4g} J{}", p.label, v, pct(v)), 2.0, top, top + h, p.colour});
    top += h;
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
       gp_quote(fmt::format("Energy breakdown (balance residual {:.3g} J)", residual)) + "\n";
  s += "set bmargin 3\n";
  s += "set key default\n";
  s += "set key outside right center vertical Left reverse samplen 1.5 spacing 1.4 width 1 maxrows 20\n";
  s += "set ylabel \"energy (J)\"\n";
  s += "set xrange [0.4:2.6]\n";
  // A run that moves no energy still gets a readable axis.
  const double y_top = std::max(base, top);
  s += fmt::format("set yrange [0:{}]\n", y_top > 0.0 ? 1.08 * y_top : 1.0);
  s += "set xtics (\"energy in\" 1, \"where it went\" 2) scale 0\n";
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

/// Padded ranges of the plane with the aspect of the plot area, so equal scales fill the figure.
struct PlaneRange {
  double x0, x1, y0, y1;
};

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

// ---------------------------------------------------------------------------------------------
// Running gnuplot

struct Job {
  PendingFigure* fig = nullptr;
  pid_t pid = -1;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// gnuplot's message on one line: its lines joined with " | ", blank ones dropped, capped.
std::string one_line(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r");
    if (!out.empty()) out += " | ";
    out += line.substr(b, e - b + 1);
  }
  if (out.size() > 400) out = out.substr(0, 400) + " ...";
  return out;
}

void remove_quiet(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

void remove_temps(const FigureFiles& f) {
  for (const char* ext : {".svg", ".png", ".dat", ".gp", ".axes", ".log"}) remove_quiet(f.tmp_path(ext));
}

pid_t spawn_gnuplot(const PlotOptions& o, const FigureFiles& f) {
  const std::string log = f.tmp_path(".log").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // The log's path is relative to our folder: open it before changing into the figure folder.
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addchdir_np(&fa, f.dir.c_str());
  const std::string vars = fmt::format(
      "datafile={}; out_svg={}; out_png={}; out_axes={}", gp_quote(f.tmp_name(".dat")),
      gp_quote(f.tmp_name(".svg")), gp_quote(f.tmp_name(".png")), gp_quote(f.tmp_name(".axes")));
  const std::string script = f.tmp_name(".gp");
  std::vector<std::string> args = {o.gnuplot, "-d", "-e", vars, script};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The C numeric locale (decimal points) with UTF-8 text.
  std::vector<std::string> env_store;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string kv(*e);
    if (kv.rfind("LC_", 0) == 0 || kv.rfind("LANG=", 0) == 0) continue;
    env_store.push_back(kv);
  }
  env_store.push_back("LC_ALL=C.UTF-8");
  std::vector<char*> envp;
  for (std::string& kv : env_store) envp.push_back(kv.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = o.gnuplot.find('/') == std::string::npos
                     ? posix_spawnp(&pid, o.gnuplot.c_str(), &fa, nullptr, argv.data(), envp.data())
                     : posix_spawn(&pid, o.gnuplot.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    remove_temps(f);
    if (rc == ENOENT) {
      throw PlotError(fmt::format(
          "cannot draw figures: {} not found; run scripts/install-deps.sh (Debian package "
          "gnuplot-nox)",
          o.gnuplot));
    }
    throw PlotError(fmt::format("cannot draw figures: cannot run {}: {}", o.gnuplot,
                                std::strerror(rc)));
  }
  return pid;
}

std::optional<Axes> parse_axes_line(const std::string& line) {
  std::istringstream is(line);
  Axes a;
  if (is >> a.x_min >> a.x_max >> a.y_min >> a.y_max >> a.term_x_min >> a.term_x_max >>
      a.term_y_min >> a.term_y_max) {
    return a;
  }
  return std::nullopt;
}

json axes_json(const Axes& a, int height_px) {
  return {{"x_min", a.x_min},
          {"x_max", a.x_max},
          {"y_min", a.y_min},
          {"y_max", a.y_max},
          // The plot area in image pixels, y down from the top edge.
          {"left_px", a.term_x_min},
          {"right_px", a.term_x_max},
          {"top_px", height_px - a.term_y_max},
          {"bottom_px", height_px - a.term_y_min}};
}

/// Waits for one job; on success renames its files into place and returns its index entry.
json finish_job(const PlotOptions& o, Job& job) {
  int status = 0;
  while (::waitpid(job.pid, &status, 0) < 0) {
    if (errno != EINTR) break;
  }
  const FigureFiles& f = job.fig->files;
  const std::string log = read_text(f.tmp_path(".log"));
  const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::error_code ec;
  const bool have = fs::file_size(f.tmp_path(".svg"), ec) > 0 && !ec &&
                    fs::file_size(f.tmp_path(".png"), ec) > 0 && !ec;
  if (!exited_ok || !have) {
    remove_temps(f);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      throw PlotError(fmt::format("cannot draw figures: {} not found; run scripts/install-deps.sh",
                                  o.gnuplot));
    }
    throw PlotError(fmt::format("gnuplot failed on figure {} ({}): {}", f.name,
                                WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status))
                                                  : std::string("killed"),
                                log.empty() ? std::string("no output file") : one_line(log)));
  }
  std::istringstream axes_text(read_text(f.tmp_path(".axes")));
  std::string svg_line, png_line;
  std::getline(axes_text, svg_line);
  std::getline(axes_text, png_line);
  json entry = {{"name", f.name},
                {"title", f.title},
                {"svg", f.name + ".svg"},
                {"png", f.name + ".png"},
                {"data", f.name + ".dat"},
                {"script", f.name + ".gp"},
                {"width_px", o.width_px},
                {"height_px", o.height_px}};
  if (auto a = parse_axes_line(svg_line)) entry["svg_axes"] = axes_json(*a, o.height_px);
  if (auto a = parse_axes_line(png_line)) entry["png_axes"] = axes_json(*a, o.height_px);
  for (const char* ext : {".dat", ".gp", ".svg", ".png"}) {
    if (std::rename(f.tmp_path(ext).c_str(), f.final_path(ext).c_str()) != 0) {
      const int err = errno;
      remove_temps(f);
      throw InputError(SourcePos{f.final_path(ext).string(), 0, 0}, "",
                       "cannot rename output file", "", std::strerror(err));
    }
  }
  remove_quiet(f.tmp_path(".axes"));
  remove_quiet(f.tmp_path(".log"));
  return entry;
}

/// Runs gnuplot on every pending figure, a few at a time; returns their index entries in order.
std::vector<json> run_all(const PlotOptions& o, std::vector<PendingFigure>& figs) {
  for (PendingFigure& p : figs) {
    write_file_atomic(p.files.tmp_path(".dat"), p.data);
    write_file_atomic(p.files.tmp_path(".gp"), p.script);
  }
  std::vector<json> entries(figs.size());
  std::vector<std::pair<std::size_t, Job>> running;
  const std::size_t limit = static_cast<std::size_t>(std::max(1, o.jobs));
  std::size_t next = 0;
  try {
    while (next < figs.size() || !running.empty()) {
      while (next < figs.size() && running.size() < limit) {
        Job j{&figs[next], spawn_gnuplot(o, figs[next].files)};
        running.emplace_back(next, j);
        ++next;
      }
      auto [i, job] = running.front();
      running.erase(running.begin());
      entries[i] = finish_job(o, job);
    }
  } catch (...) {
    for (auto& [i, job] : running) {
      int st = 0;
      ::waitpid(job.pid, &st, 0);
      remove_temps(job.fig->files);
    }
    for (std::size_t k = next; k < figs.size(); ++k) remove_temps(figs[k].files);
    throw;
  }
  return entries;
}

// ---------------------------------------------------------------------------------------------
// One simulate or compare folder

/// Adds the exact integrals of the positive and negative parts of the linear interpolant of the
/// power between two rows, dt apart, to drawn and returned.
void add_power_parts(double p0, double p1, double dt, double& drawn, double& returned) {
  if (p0 >= 0.0 && p1 >= 0.0) {
    drawn += 0.5 * (p0 + p1) * dt;
  } else if (p0 <= 0.0 && p1 <= 0.0) {
    returned -= 0.5 * (p0 + p1) * dt;
  } else {
    const double f = p0 / (p0 - p1);  // where the line crosses 0, in (0, 1)
    const double a = 0.5 * p0 * f * dt, b = 0.5 * p1 * (1.0 - f) * dt;
    if (p0 > 0.0) {
      drawn += a;
      returned -= b;
    } else {
      returned -= a;
      drawn += b;
    }
  }
}

std::vector<Figure> figures_of_run(const fs::path& dir, const PlotOptions& o) {
  const fs::path csv_path = dir / "timeseries.csv";
  const fs::path summary_path = dir / "summary.json";
  std::error_code ec;
  if (!fs::exists(csv_path, ec)) {
    input_error(dir, 0, 0, "", "not an output folder", "timeseries.csv", "missing");
  }
  const json file_summary =
      fs::exists(summary_path, ec) ? read_json_file(summary_path) : json::object();
  // A compare folder keeps the forward simulation's summary under full_run.
  const json& summary = file_summary.contains("full_run") ? file_summary["full_run"] : file_summary;
  const Csv csv(csv_path);
  const int n = static_cast<int>(csv.columns().size());
  const int c_time = csv.column("time_s");
  if (c_time < 0) input_error(csv_path, 1, 1, "time_s", "missing column", "a time_s column", "");
  const std::vector<std::string> models = compare_models(csv.columns());

  // Derived columns live after the CSV's own.
  std::map<std::string, int> slot;
  for (int i = 0; i < n; ++i) slot[csv.columns()[i]] = i;
  const std::optional<double> radius = number_at(summary, "/parameters/wheel/radius");
  int next_slot = n;
  const int c_wr = csv.column("wheel_speed_right_radps"), c_wl = csv.column("wheel_speed_left_radps");
  const int c_p = csv.column("power_W");
  if (radius && c_wr >= 0) slot[kLinRight] = next_slot++;
  if (radius && c_wl >= 0) slot[kLinLeft] = next_slot++;
  if (c_p >= 0) {
    slot[kDrawn] = next_slot++;
    slot[kReturned] = next_slot++;
  }

  const int columns = std::max(1, o.width_px);
  const auto [first, last] = csv.first_and_last();
  const double t0 = first[c_time], t1 = last[c_time];

  struct ActiveFigure {
    TimeFigureSpec spec;
    std::vector<int> slots;
    std::vector<MinMaxReducer> reducers;
  };
  std::vector<ActiveFigure> active;
  std::vector<char> wanted(n, 0);
  wanted[c_time] = 1;
  for (TimeFigureSpec& spec : time_figure_specs(models)) {
    ActiveFigure a;
    for (const SeriesSpec& s : spec.series) {
      const auto it = slot.find(s.column);
      if (it == slot.end()) continue;
      a.spec.series.push_back(s);
      a.slots.push_back(it->second);
      a.reducers.emplace_back(t0, t1, columns);
    }
    if (a.slots.empty()) continue;
    a.spec.name = spec.name;
    a.spec.title = spec.title;
    a.spec.ylabel = spec.ylabel;
    const bool any_y2 = std::any_of(a.spec.series.begin(), a.spec.series.end(),
                                    [](const SeriesSpec& s) { return s.y2; });
    a.spec.y2label = any_y2 ? spec.y2label : "";
    active.push_back(std::move(a));
  }
  for (const ActiveFigure& a : active) {
    for (int s : a.slots) {
      if (s < n) wanted[s] = 1;
    }
  }
  if (radius && c_wr >= 0) wanted[c_wr] = 1;
  if (radius && c_wl >= 0) wanted[c_wl] = 1;
  if (c_p >= 0) wanted[c_p] = 1;
  const int c_x = csv.column("x_m"), c_y = csv.column("y_m");
  const bool plane = c_x >= 0 && c_y >= 0;
  if (plane) wanted[c_x] = wanted[c_y] = 1;

  // Pass 1: every time series, the extent of the path; a large file in two halves at once.
  const int s_lr = slot.count(kLinRight) ? slot[kLinRight] : -1;
  const int s_ll = slot.count(kLinLeft) ? slot[kLinLeft] : -1;
  const int s_dr = slot.count(kDrawn) ? slot[kDrawn] : -1;
  const int s_re = slot.count(kReturned) ? slot[kReturned] : -1;
  struct Scan {
    std::vector<std::vector<MinMaxReducer>> reducers;  // per active figure, per series
    double drawn = 0.0, returned = 0.0;                // from the first row of the part
    double t_first = 0.0, p_first = 0.0, t_last = 0.0, p_last = 0.0;
    std::uint64_t rows = 0;
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
    std::exception_ptr error;
  };
  auto scan = [&](const char* begin, const char* end, std::uint64_t first_line, Scan& out) {
    try {
      for (const ActiveFigure& a : active) out.reducers.push_back(a.reducers);
      std::vector<double> ext(next_slot, 0.0);
      double t_prev = -std::numeric_limits<double>::infinity(), p_prev = 0.0;
      csv.for_each_row(wanted, [&](const double* v, std::uint64_t line) {
        const double t = v[c_time];
        if (t < t_prev) {
          input_error(csv_path, line, 1, "time_s", "time goes backwards",
                      fmt::format(">= {}", t_prev), fmt::format("{}", t));
        }
        std::copy(v, v + n, ext.begin());
        if (s_lr >= 0) ext[s_lr] = *radius * v[c_wr];
        if (s_ll >= 0) ext[s_ll] = *radius * v[c_wl];
        if (c_p >= 0) {
          const double p = v[c_p];
          if (out.rows > 0) add_power_parts(p_prev, p, t - t_prev, out.drawn, out.returned);
          ext[s_dr] = out.drawn;
          ext[s_re] = out.returned;
          p_prev = p;
          if (out.rows == 0) out.p_first = p;
          out.p_last = p;
        }
        for (std::size_t f = 0; f < active.size(); ++f) {
          const ActiveFigure& a = active[f];
          for (std::size_t k = 0; k < a.slots.size(); ++k) out.reducers[f][k].add(t, ext[a.slots[k]]);
        }
        if (plane) {
          out.xmin = std::min(out.xmin, v[c_x]);
          out.xmax = std::max(out.xmax, v[c_x]);
          out.ymin = std::min(out.ymin, v[c_y]);
          out.ymax = std::max(out.ymax, v[c_y]);
        }
        if (out.rows == 0) out.t_first = t;
        out.t_last = t;
        t_prev = t;
        ++out.rows;
      }, begin, end, first_line);
    } catch (...) {
      out.error = std::current_exception();
    }
  };
  const char* data_begin = csv.data_begin();
  const char* data_end = csv.data_end();
  const bool split = o.jobs > 1 && static_cast<std::size_t>(data_end - data_begin) >= o.split_min_bytes;
  const char* middle = split ? Csv::split_point(data_begin, data_end) : data_end;
  Scan head, tail;
  {
    // The tail numbers its lines from 1 until its offset is known (only an error needs it).
    std::thread worker;
    if (middle < data_end) worker = std::thread(scan, middle, data_end, 1, std::ref(tail));
    scan(data_begin, middle, 2, head);
    if (worker.joinable()) worker.join();
  }
  if (head.error) std::rethrow_exception(head.error);
  const std::uint64_t tail_line0 = 2 + static_cast<std::uint64_t>(std::count(data_begin, middle, '\n'));
  if (tail.error) {
    try {
      std::rethrow_exception(tail.error);
    } catch (const InputError& e) {
      const SourcePos& w = e.where();
      throw InputError(SourcePos{w.file, static_cast<std::uint32_t>(w.line + tail_line0 - 1), w.column},
                       e.key(), e.problem(), e.expected(), e.got(), e.hint());
    }
  }
  if (tail.rows > 0 && head.rows > 0 && tail.t_first < head.t_last) {
    input_error(csv_path, tail_line0, 1, "time_s", "time goes backwards",
                fmt::format(">= {}", head.t_last), fmt::format("{}", tail.t_first));
  }
  // Join the halves: the tail's running energies start where the head's end, and its rows
  // follow the head's. A pixel column cut by the split keeps up to 8 points instead of 4.
  double tail_drawn0 = head.drawn, tail_returned0 = head.returned;
  if (tail.rows > 0 && c_p >= 0) {
    add_power_parts(head.p_last, tail.p_first, tail.t_first - head.t_last, tail_drawn0, tail_returned0);
  }
  std::vector<std::vector<std::vector<ReducedPoint>>> reduced(active.size());
  for (std::size_t f = 0; f < active.size(); ++f) {
    for (std::size_t k = 0; k < active[f].slots.size(); ++k) {
      std::vector<ReducedPoint> pts = head.reducers[f][k].finish();
      if (tail.rows > 0) {
        const int slot_k = active[f].slots[k];
        const double offset = slot_k == s_dr ? tail_drawn0 : slot_k == s_re ? tail_returned0 : 0.0;
        for (ReducedPoint q : tail.reducers[f][k].finish()) {
          q.index += head.rows;
          q.y += offset;
          pts.push_back(q);
        }
      }
      reduced[f].push_back(std::move(pts));
    }
  }
  const double xmin = std::min(head.xmin, tail.xmin), xmax = std::max(head.xmax, tail.xmax);
  const double ymin = std::min(head.ymin, tail.ymin), ymax = std::max(head.ymax, tail.ymax);

  const fs::path fig_dir = dir / "figures";
  prepare_output_dir(fig_dir);
  const std::string suffix = fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  std::vector<PendingFigure> pending;

  if (plane) {
    // Pass 2: the path, on a grid of half the smallest pixel the equal-scale plot can have.
    const PlaneRange r = plane_range(xmin, xmax, ymin, ymax, o);
    const double cell = 0.5 * std::max((r.x1 - r.x0) / o.width_px, (r.y1 - r.y0) / o.height_px);
    PathReducer path(cell);
    std::vector<char> xy(n, 0);
    xy[c_x] = xy[c_y] = 1;
    csv.for_each_row(xy, [&](const double* v, std::uint64_t) { path.add(v[c_x], v[c_y]); },
                     nullptr, nullptr, 2, false);
    pending.push_back(trajectory_figure(o, {"trajectory", "Trajectory of the centre", fig_dir, suffix},
                                        path.finish(), r, t0, t1));
  }
  for (std::size_t f = 0; f < active.size(); ++f) {
    const ActiveFigure& a = active[f];
    pending.push_back(
        time_figure(o, {a.spec.name, a.spec.title, fig_dir, suffix}, a.spec, reduced[f], t0, t1));
  }
  if (number_at(summary, "/energy/copper_loss_J")) {
    pending.push_back(breakdown_figure(o, {"energy_breakdown", "Energy breakdown", fig_dir, suffix},
                                       summary));
  }

  std::vector<json> entries = run_all(o, pending);
  json index = {{"run", dir.filename().string()},
                {"rows_start_s", t0},
                {"rows_end_s", t1},
                {"figures", entries}};
  write_file_atomic(fig_dir / "index.json", index.dump(2) + "\n");
  std::vector<Figure> out;
  for (const PendingFigure& p : pending) {
    out.push_back({p.files.name, p.files.title, p.files.final_path(".svg"),
                   p.files.final_path(".png"), p.files.final_path(".dat")});
  }
  return out;
}

/// The run folders of a reproduce folder, from checks.json (runs[].dir).
std::vector<fs::path> reproduce_runs(const fs::path& dir) {
  const fs::path checks_path = dir / "checks.json";
  const json checks = read_json_file(checks_path);
  std::vector<fs::path> runs;
  if (checks.contains("runs") && checks["runs"].is_array()) {
    for (const json& r : checks["runs"]) {
      if (r.contains("dir") && r["dir"].is_string()) runs.push_back(dir / r["dir"].get<std::string>());
    }
  }
  if (runs.empty()) input_error(checks_path, 0, 0, "runs", "no runs listed", "runs[].dir", "");
  return runs;
}

}  // namespace

std::vector<Figure> write_figures(const fs::path& dir, const PlotOptions& options) {
  if (options.width_px < 200 || options.height_px < 150 || options.width_px > 20000 ||
      options.height_px > 20000) {
    throw InputError(SourcePos{}, "plot.size", "figure size out of range",
                     "200..20000 x 150..20000 px",
                     fmt::format("{} x {}", options.width_px, options.height_px));
  }
  if (detect_run_kind(dir) != RunKind::reproduce) return figures_of_run(dir, options);
  std::vector<Figure> all;
  for (const fs::path& run : reproduce_runs(dir)) {
    std::vector<Figure> f = figures_of_run(run, options);
    all.insert(all.end(), f.begin(), f.end());
  }
  return all;
}

std::vector<Figure> read_figure_index(const fs::path& run_dir) {
  const fs::path fig_dir = run_dir / "figures";
  const fs::path index_path = fig_dir / "index.json";
  const json index = read_json_file(index_path);
  std::vector<Figure> out;
  if (!index.contains("figures") || !index["figures"].is_array()) {
    input_error(index_path, 0, 0, "figures", "missing list", "figures[]", "");
  }
  for (const json& f : index["figures"]) {
    out.push_back({f.value("name", ""), f.value("title", ""), fig_dir / f.value("svg", ""),
                   fig_dir / f.value("png", ""), fig_dir / f.value("data", "")});
  }
  return out;
}

}  // namespace ddmr
