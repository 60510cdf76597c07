// Faults that must lose nothing, on the real executable: a SIGINT or SIGTERM during a long run,
// and a full disk. Each leaves the earlier outputs complete (or no outputs), never a truncated
// file or a stray temporary, and exits with its documented code and message.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A started `ddmr` process whose stderr goes to a file.
struct Child {
  pid_t pid = -1;
  fs::path stderr_file;
};

/// Starts `ddmr ARGS...`; `file_size_limit` > 0 caps the size of any file it writes (an injected
/// write failure, EFBIG), with SIGXFSZ ignored so that the write fails instead of killing it.
Child start(const std::vector<std::string>& args, const fs::path& stderr_file,
            rlim_t file_size_limit = 0) {
  Child c;
  c.stderr_file = stderr_file;
  std::vector<std::string> argv_s = {DDMR_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDERR_FILENO);
      ::dup2(fd, STDOUT_FILENO);
    }
    if (file_size_limit > 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit lim{file_size_limit, file_size_limit};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

/// Waits for the child at most `limit`; returns its exit code, or -1 (killed if still running).
int wait_exit(const Child& c, std::chrono::seconds limit) {
  const auto end = Clock::now() + limit;
  int status = 0;
  while (Clock::now() < end) {
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(c.pid, SIGKILL);
  ::waitpid(c.pid, &status, 0);
  return -1;
}

int run(const std::vector<std::string>& args, const fs::path& stderr_file, rlim_t limit = 0) {
  return wait_exit(start(args, stderr_file, limit), std::chrono::seconds(300));
}

/// The folder's files (names to contents), hidden ones included.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    files[e.path().filename().string()] = testing::read_file(e.path());
  }
  return files;
}

/// A run that takes tens of seconds: 1e5 s of a repeating trapezoid on an inductive motor under
/// dopri5 (3e7 steps), with only 1e5 rows so that an unstopped run cannot fill the disk.
std::vector<std::string> long_run(const fs::path& out) {
  return {"simulate",
          "--set", "input.right={ type = \"trapezoid\", amplitude = 12, rising = 3, width = 4, "
                   "falling = 3, period = 10, nperiod = -1 }",
          "--set", "motor.inductance=0.00066",
          "--set", "simulation.method=dopri5",
          "--set", "simulation.duration=1e5",
          "--set", "simulation.output_interval=1",
          "--quiet", "--out", out.string()};
}

/// Starts the long run into `out`, waits until it is writing (its temporary CSV exists), then
/// sends `sig`; returns the exit code.
int interrupt_long_run(const fs::path& out, const fs::path& err, int sig) {
  const Child c = start(long_run(out), err);
  const fs::path temp = out / (".timeseries.csv.tmp-" + std::to_string(c.pid));
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (!fs::exists(temp) && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(fs::exists(temp)) << "the run never started writing";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well inside the integration
  ::kill(c.pid, sig);
  return wait_exit(c, std::chrono::seconds(60));
}

TEST(FaultsInterrupt, SigintLeavesTheEarlierOutputsWhole) {
  testing::ScratchDir dir;
  const fs::path out = dir / "out";
  ASSERT_EQ(run({"simulate", "--quiet", "--out", out.string()}, dir / "first.txt"), 0);
  const auto before = snapshot(out);
  ASSERT_EQ(before.size(), 3u);

  EXPECT_EQ(interrupt_long_run(out, dir / "err.txt", SIGINT), 130);
  const std::string err = testing::read_file(dir / "err.txt");
  EXPECT_NE(err.find("ddmr: interrupted by SIGINT at t = "), std::string::npos) << err;
  EXPECT_NE(err.find(" s of 100000 s; nothing was written to " + out.string() +
                     " (earlier outputs there are unchanged)"),
            std::string::npos)
      << err;
  EXPECT_EQ(snapshot(out), before);  // same names (no temporary), same bytes
}

TEST(FaultsInterrupt, SigtermInAFreshFolderLeavesNoFile) {
  testing::ScratchDir dir;
  const fs::path out = dir / "out";
  EXPECT_EQ(interrupt_long_run(out, dir / "err.txt", SIGTERM), 143);
  const std::string err = testing::read_file(dir / "err.txt");
  EXPECT_NE(err.find("ddmr: interrupted by SIGTERM at t = "), std::string::npos) << err;
  EXPECT_TRUE(snapshot(out).empty());
}

TEST(FaultsInterrupt, HelpDocumentsTheExitCodes) {
  testing::ScratchDir dir;
  EXPECT_EQ(run({"simulate", "--help"}, dir / "help.txt"), 0);
  const std::string help = testing::read_file(dir / "help.txt");
  EXPECT_NE(help.find("130, 143  interrupted by SIGINT or SIGTERM"), std::string::npos) << help;
}

/// A 1 MiB tmpfs at `dir` (root only), or nothing.
struct SmallDisk {
  explicit SmallDisk(const fs::path& dir) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = ::geteuid() == 0 && ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=1m") == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

TEST(FaultsFullDisk, WriteFailureLeavesTheEarlierOutputsWhole) {
  testing::ScratchDir dir;
  const fs::path out = dir / "disk" / "out";
  SmallDisk disk(dir / "disk");
  // Without the mount (not root, or no permission), the same failure is injected with a file size
  // limit of 1 MiB on the process.
  const rlim_t limit = disk.mounted() ? 0 : (rlim_t{1} << 20);
  const std::string reason = disk.mounted() ? "No space left on device" : "File too large";
  // a small run fits: 101 rows
  ASSERT_EQ(run({"simulate", "--quiet", "--set", "simulation.duration=1", "--set",
                 "simulation.output_interval=0.01", "--out", out.string()},
                dir / "first.txt", limit),
            0)
      << testing::read_file(dir / "first.txt");
  const auto before = snapshot(out);
  ASSERT_EQ(before.size(), 3u);
  // the default run's 10,001 rows (about 3 MB) do not
  EXPECT_EQ(run({"simulate", "--quiet", "--out", out.string()}, dir / "err.txt", limit), 2);
  const std::string err = testing::read_file(dir / "err.txt");
  EXPECT_NE(err.find(out.string() + "/timeseries.csv: cannot write output file; got " + reason),
            std::string::npos)
      << err;
  EXPECT_EQ(snapshot(out), before);
}

}  // namespace
}  // namespace ddmr
