// docs/errors.md cannot drift: every example message in its table of error classes is produced
// here by running the tool, byte for byte, and every case run here must appear in that table.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

/// One documented error: files to create, shell commands to prepare the folder, the arguments.
struct DocCase {
  const char* name;
  std::vector<std::pair<const char*, const char*>> files;
  const char* setup;  ///< shell commands run first in the folder ("" for none); `ddmr` is the tool
  const char* args;
  int code;
};

const char* const kBadToml = "bad.toml";
/// The write-failure row, produced by AFullDiskMessageIsAsDocumented (root only).
const std::string kFullDisk =
    "out/timeseries.csv: cannot write output file; got No space left on device";

std::vector<DocCase> cases() {
  return {
      {"unknown command", {}, "", "simulat", 2},
      {"endurance without a battery", {{"nob.toml", "[motor]\nresistance = 0.7\n"}}, "",
       "endurance nob.toml", 2},
      // ---- ddmr optimize
      {"optimize: infeasible duration",
       {{"fast.toml", "[motion]\ntype = \"trapezoid\"\ndistance = 2.0\nduration = 1.0\n"
                      "accel_fraction = 0.25\n"}},
       "", "optimize fast.toml", 2},
      {"optimize: a term it does not take",
       {{"str.toml", "[motion]\ntype = \"trapezoid\"\ndistance = 2.0\nduration = 4.0\n"
                     "accel_fraction = 0.25\n[motor]\ncoulomb_friction = 0.1\n"
                     "stribeck_speed = 5.0\n"}},
       "", "optimize str.toml", 2},
      // ---- end ddmr optimize
      {"mission: a bad limit",  // ---- mission
       {{"m.toml", "[limits]\nmax_speed = -1\n[[leg]]\nwaypoints = [[1.0, 0.0]]\n"}}, "",
       "mission m.toml", 2},
      {"unknown option", {}, "", "simulate --outt x", 2},
      {"set without =", {}, "", "simulate --set motor.resistance 0.3", 2},
      {"option value", {}, "", "sweep s.toml --threads abc", 2},
      {"missing argument", {}, "", "plot", 2},
      {"extra argument", {}, "", "simulate a.toml b.toml", 2},
      {"TOML syntax", {{kBadToml, "[motor]\nresistance = = 1\n"}}, "", "simulate bad.toml", 2},
      {"unknown key", {{kBadToml, "[motor]\nresistence = 0.5\n"}}, "", "simulate bad.toml", 2},
      {"wrong type", {{kBadToml, "[motor]\nresistance = \"abc\"\n"}}, "", "simulate bad.toml", 2},
      {"out of domain", {{kBadToml, "[motor]\nresistance = -0.7\n"}}, "", "simulate bad.toml", 2},
      {"non-finite", {{kBadToml, "[motor]\nresistance = inf\n"}}, "", "simulate bad.toml", 2},
      {"missing required value",
       {{kBadToml, "[input]\nright = { type = \"trapezoid\", rising = 1.0, width = 1.0, "
                   "falling = 1.0 }\n"}},
       "", "simulate bad.toml", 2},
      {"inconsistent signal",
       {{kBadToml, "[input]\nright = { type = \"trapezoid\", amplitude = 12.0, rising = 3.0, "
                   "width = 4.0, falling = 3.0, period = 5.0 }\n"}},
       "", "simulate bad.toml", 2},
      {"non-ASCII", {{kBadToml, "[motor]\n\xc3\xa9 = 1\n"}}, "", "simulate bad.toml", 2},
      {"not UTF-8", {{kBadToml, "[motor]\nresistance = \xff\n"}}, "", "simulate bad.toml", 2},
      {"inductance below 1 ns", {{kBadToml, "[motor]\ninductance = 1e-12\n"}}, "",
       "simulate bad.toml", 2},
      {"explicit method on a stiff motor", {}, "",
       "simulate --set motor.inductance=1e-9 --set simulation.method=dopri5", 2},
      {"table file not a regular file",
       {{kBadToml, "[input]\nright = { type = \"table\", file = \"/dev/zero\" }\n"}}, "",
       "simulate bad.toml", 2},
      {"table times not increasing",
       {{kBadToml, "[input]\nright = { type = \"table\", points = [[0.0, 1.0], [1.0, 2.0], "
                   "[0.5, 3.0]] }\n"}},
       "", "simulate bad.toml", 2},
      {"too many rows", {{kBadToml, "[simulation]\noutput_interval = 1e-8\n"}}, "",
       "simulate bad.toml", 2},
      {"too many periods",
       {{kBadToml, "[simulation]\nduration = 1e7\noutput_interval = 1.0\n[input]\n"
                   "right = { type = \"trapezoid\", amplitude = 12.0, rising = 1.0, width = 1.0, "
                   "falling = 1.0, period = 3.0, nperiod = -1 }\n"}},
       "", "simulate bad.toml", 2},
      {"duration shorter than the motion",
       {{kBadToml, "[simulation]\nduration = 10.0\n[motion]\ntype = \"trapezoid\"\n"
                   "distance = 5.0\nduration = 20.0\naccel_fraction = 0.25\n"}},
       "", "simulate bad.toml", 2},
      {"no inertia",
       {{kBadToml, "[motor]\nrotor_inertia = 0.0\n[wheel]\nmass = 0.0\n[chassis]\nmass = 0.0\n"}},
       "", "simulate bad.toml", 2},
      {"battery: both OCV forms",
       {{kBadToml, "[battery]\ncapacity = 2.0\nocv_full = 4.2\nocv_empty = 3.0\n"
                   "ocv = [{ soc = 0.0, voltage = 3.0 }, { soc = 1.0, voltage = 4.2 }]\n"}},
       "", "simulate bad.toml", 2},
      {"battery: no OCV form", {}, "", "simulate --set battery.capacity=2", 2},
      {"battery: OCV table not increasing",
       {{kBadToml, "[battery]\ncapacity = 2.0\nocv = [{ soc = 0.0, voltage = 3.0 }, "
                   "{ soc = 0.5, voltage = 3.7 }, { soc = 0.3, voltage = 3.8 }, "
                   "{ soc = 1.0, voltage = 4.2 }]\n"}},
       "", "simulate bad.toml", 2},
      {"battery: OCV table not covering [0, 1]",
       {{kBadToml, "[battery]\ncapacity = 2.0\nocv = [{ soc = 0.0, voltage = 3.0 }, "
                   "{ soc = 0.9, voltage = 4.2 }]\n"}},
       "", "simulate bad.toml", 2},
      {"battery: cutoff above the OCV",
       {{kBadToml, "[battery]\ncapacity = 2.0\nocv_full = 4.2\nocv_empty = 3.0\n"
                   "initial_soc = 0.5\ncutoff_voltage = 3.7\n"}},
       "", "simulate bad.toml", 2},
      {"battery: too many RC pairs",
       {{kBadToml, "[battery]\ncapacity = 2.0\nocv_full = 4.2\nocv_empty = 3.0\n"
                   "rc = [{ resistance = 0.1, capacitance = 10 }, { resistance = 0.1, "
                   "capacitance = 10 }, { resistance = 0.1, capacitance = 10 }, "
                   "{ resistance = 0.1, capacitance = 10 }]\n"}},
       "", "simulate bad.toml", 2},
      {"efficiency outside (0, 1]", {{kBadToml, "[gear]\nefficiency = 1.5\n"}}, "",
       "simulate bad.toml", 2},
      {"slope of pi/2 or more", {{kBadToml, "[terrain]\nslope = 2.0\n"}}, "", "simulate bad.toml",
       2},
      {"static friction below the Coulomb friction",
       {{kBadToml, "[motor]\ncoulomb_friction = 0.1\nstatic_friction = 0.05\n"}}, "",
       "simulate bad.toml", 2},
      {"missing file", {}, "", "simulate missing.toml", 2},
      {"unknown preset", {}, "", "simulate --preset x", 2},
      {"output folder", {{"file", "x"}}, "", "simulate --out file/x", 2},
      {"output folder of another command", {}, "ddmr compare --quiet --set simulation.duration=0.01",
       "simulate", 2},
      {"a time series over 1 GB", {}, "", "simulate --set simulation.duration=4000", 2},
      {"plot with summary-only", {}, "", "simulate --summary-only --plot", 2},
      {"plot: no such folder", {}, "", "plot out", 2},
      {"plot: no timeseries.csv", {}, "mkdir out", "plot out", 2},
      {"plot: bad number",
       {},
       "ddmr simulate --quiet --set simulation.duration=0.01 && "
       "sed -i '4s/,[^,]*,\\([^,]*\\)$/,1.2.3,\\1/' out/timeseries.csv",
       "plot out", 2},
      {"plot: short row", {}, "ddmr simulate --quiet --set simulation.duration=0.01 && "
                              "sed -i '2s/^\\([^,]*,[^,]*,[^,]*\\),.*$/\\1/' out/timeseries.csv",
       "plot out", 2},
      {"plot: time going backwards", {},
       "ddmr simulate --quiet --set simulation.duration=0.01 && "
       "sed -i '9s/^[^,]*,/0.001,/' out/timeseries.csv",
       "plot out", 2},
      {"plot: figures folder", {}, "ddmr simulate --quiet --set simulation.duration=0.01 && "
                                   "echo x > out/figures",
       "plot out", 2},
      {"plot: a summary-only mission folder",  // ---- mission report
       {{"m.toml", "[[leg]]\nwaypoints = [[1.0, 0.0]]\n"}},
       "ddmr mission m.toml --quiet --summary-only --out out", "plot out", 2},
      // ---- fit and motor (docs/fit.md)
      {"fit: missing column", {{"log.csv", "time_s,voltage_right_V,current_right_A\n0,0,0\n"}}, "",
       "fit log.csv --fit motor.resistance", 2},
      {"fit: unit not told", {{"log.csv", "time_s,voltage_right_V,current\n0,0,0\n"}}, "",
       "fit log.csv --fit motor.resistance", 2},
      {"fit: unknown key", {{"log.csv", "speed_mps,power_W\n0.5,4\n"}}, "",
       "fit log.csv --fit motor.resistence", 2},
      {"datasheet creating energy", {}, "",
       "motor --set 'motor.datasheet={voltage=12.0, stall_torque=2.6, stall_current=105.0, "
       "free_speed_rpm=5676.0, free_current=1.8}'",
       2},
  };
}

/// The exit code and the output of a shell command, without its trailing line breaks.
std::pair<int, std::string> capture(const std::string& cmd) {
  testing::CliRun r = testing::run_shell(cmd);
  while (!r.out.empty() && r.out.back() == '\n') r.out.pop_back();
  return {r.code, r.out};
}

/// The tool's output (stdout and stderr) and exit code for one case, run in `dir`.
std::pair<int, std::string> run_case(const DocCase& c, const fs::path& dir) {
  for (const auto& [name, text] : c.files) testing::write_text(dir / name, text);
  const std::string tool = "'" DDMR_EXE "'";
  std::string setup = c.setup;
  for (std::size_t p = setup.find("ddmr "); p != std::string::npos; p = setup.find("ddmr ", p))
    setup.replace(p, 4, tool), p += tool.size();
  std::string cmd = "cd '" + dir.string() + "' && ";
  if (!setup.empty()) cmd += "{ " + setup + "; } >/dev/null 2>&1 && ";
  return capture(cmd + tool + " " + c.args + " 2>&1");
}

/// The code spans of the example column of the error-class table in docs/errors.md.
std::vector<std::string> documented_examples(const std::string& doc) {
  std::vector<std::string> spans;
  const auto start = doc.find("The error classes");
  const auto end = doc.find("\n\n", doc.find("|---|", start));
  std::size_t line_start = doc.find('\n', doc.find("|---|", start)) + 1;
  while (line_start < end) {
    const std::size_t line_end = doc.find('\n', line_start);
    const std::string row = doc.substr(line_start, line_end - line_start);
    // | class | example(s) |: the spans of the second cell
    const std::size_t cell = row.find(" | ");
    for (std::size_t a = row.find('`', cell); a != std::string::npos; a = row.find('`', a)) {
      const std::size_t b = row.find('`', a + 1);
      spans.push_back(row.substr(a + 1, b - a - 1));
      a = b + 1;
    }
    line_start = line_end + 1;
  }
  return spans;
}

TEST(ErrorDocs, EveryExampleIsWhatTheToolPrints) {
  const std::string doc = testing::read_file(fs::path(DDMR_SOURCE_DIR) / "docs" / "errors.md");
  const std::vector<std::string> documented = documented_examples(doc);
  ASSERT_GT(documented.size(), 25u);
  std::set<std::string> produced;
  for (const DocCase& c : cases()) {
    SCOPED_TRACE(c.name);
    testing::ScratchDir dir;
    const auto [code, out] = run_case(c, dir.path());
    EXPECT_EQ(code, c.code) << out;
    EXPECT_EQ(out.find('\n'), std::string::npos) << "not one line: " << out;
    produced.insert(out);
    EXPECT_NE(std::find(documented.begin(), documented.end(), out), documented.end())
        << "docs/errors.md does not show this message of \"" << c.name << "\":\n  " << out;
  }
  for (const std::string& d : documented) {
    EXPECT_TRUE(produced.count(d) > 0 || d == kFullDisk)
        << "docs/errors.md shows a message no case produces:\n  " << d;
  }
}

TEST(ErrorDocs, AFullDiskMessageIsAsDocumented) {
  // the write-failure row: a 1 MiB tmpfs (root only, as in CI; tests/apps/test_faults.cpp runs
  // the same failure under a file-size limit otherwise)
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a tmpfs";
  testing::ScratchDir dir;
  fs::create_directories(dir / "disk");
  ASSERT_EQ(::mount("tmpfs", (dir / "disk").c_str(), "tmpfs", 0, "size=1m"), 0);
  const auto [code, out] =
      capture("cd '" + (dir / "disk").string() + "' && '" DDMR_EXE "' simulate 2>&1");
  ::umount2((dir / "disk").c_str(), MNT_DETACH);
  EXPECT_EQ(code, 2);
  const std::string doc = testing::read_file(fs::path(DDMR_SOURCE_DIR) / "docs" / "errors.md");
  EXPECT_EQ(out, kFullDisk);
  EXPECT_NE(doc.find("`" + out + "`"), std::string::npos) << out;
}

}  // namespace
}  // namespace ddmr
