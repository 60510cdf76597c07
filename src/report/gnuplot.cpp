#include "gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"

extern char** environ;

namespace ddmr::plot_detail {

/// A gnuplot double-quoted string.
std::string gp_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

namespace {

/// The plot-area mapping gnuplot reports (terminal pixels, y from the bottom) and data ranges.
struct Axes {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  double term_x_min = 0, term_x_max = 0, term_y_min = 0, term_y_max = 0;
};

struct Job {
  PendingFigure* fig = nullptr;
  pid_t pid = -1;
};

/// A file gnuplot wrote (its log, the axes it reported), or empty if there is none.
std::string read_text(const fs::path& p) {
  std::string why;
  return text::read_file(p, why).value_or(std::string());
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

}  // namespace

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

}  // namespace ddmr::plot_detail
