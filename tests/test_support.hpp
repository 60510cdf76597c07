// Helpers shared by the tests: building scenarios without files, and collecting output rows.
#pragma once

#include <vector>

#include "ddmr/model/params.hpp"
#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr::testing {

/// The P3-DX robot of the paper's tables.
inline RobotParams p3dx() { return find_preset("p3dx")->robot; }

/// A scenario on the P3-DX with both inputs given; default solver settings.
inline Scenario make_scenario(const Signal& right, const Signal& left, double duration = 10.0) {
  Scenario s;
  s.robot = p3dx();
  s.input_right = right;
  s.input_left = left;
  s.simulation.duration = duration;
  return s;
}

/// The paper trapezoid: 12 V, 3 s rising, 4 s width, 3 s falling, one pulse.
inline Signal paper_trapezoid() {
  TrapezoidSignal t;
  t.amplitude = 12.0;
  t.rising = 3.0;
  t.width = 4.0;
  t.falling = 3.0;
  t.period = 10.0;
  t.nperiod = 1;
  return t;
}

/// Keeps every output row.
class CollectSink : public SampleSink {
 public:
  void on_sample(const Sample& s) override { rows.push_back(s); }
  std::vector<Sample> rows;
};

}  // namespace ddmr::testing

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ddmr::testing {

/// A fresh folder under the system temp folder, removed at the end of the scope.
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("ddmr_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& p) const { return path_ / p; }

 private:
  std::filesystem::path path_;
};

/// The whole content of a file ("" if it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// Writes text to a file, creating its folder.
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace ddmr::testing

#include <sys/wait.h>

#include <cstdio>

namespace ddmr::testing {

/// The exit code and the captured output of a command.
struct CliRun {
  int code = -1;
  std::string out;
};

/// Runs a shell command and captures its standard output (add 2>&1 for stderr).
inline CliRun run_shell(const std::string& cmd) {
  CliRun r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs `ddmr ARGS` in the source folder (so examples/ paths resolve); `with_stderr` adds
/// stderr to the captured text.
inline CliRun run_ddmr(const std::string& args, bool with_stderr = true) {
  return run_shell("cd '" DDMR_SOURCE_DIR "' && '" DDMR_EXE "' " + args +
                   (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

}  // namespace ddmr::testing
