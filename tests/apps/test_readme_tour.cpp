// The README's commands run: every `ddmr ...` line of its indented code blocks (a trailing
// backslash continues a line) is run from the source folder with its outputs redirected to a
// scratch folder, and must exit 0. A command added to the README is tested without a new case.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace ddmr {
namespace {

/// The `ddmr` command lines of the README's indented code blocks, comments removed.
std::vector<std::string> readme_commands() {
  std::istringstream in(testing::read_file(std::string(DDMR_SOURCE_DIR) + "/README.md"));
  std::vector<std::string> out;
  std::string line, pending;
  while (std::getline(in, line)) {
    if (!pending.empty()) {
      pending += " " + line.substr(line.find_first_not_of(' '));
    } else if (line.rfind("    ddmr ", 0) == 0) {
      pending = line.substr(4);
    } else {
      continue;
    }
    if (!pending.empty() && pending.back() == '\\') {
      pending.pop_back();
      continue;
    }
    // a comment starts at "  #" (two blanks), not inside a value
    const auto hash = pending.find("  #");
    if (hash != std::string::npos) pending.erase(hash);
    while (!pending.empty() && pending.back() == ' ') pending.pop_back();
    out.push_back(pending);
    pending.clear();
  }
  return out;
}

TEST(ReadmeTour, EveryCommandRuns) {
  const std::vector<std::string> commands = readme_commands();
  ASSERT_GE(commands.size(), 10u) << "the README's tour has fewer commands than expected";
  testing::ScratchDir dir;
  int n = 0;
  for (std::string c : commands) {
    SCOPED_TRACE(c);
    const std::string scratch = (dir / ("run" + std::to_string(n++))).string();
    // outputs into the scratch folder: --out DIR, a redirection, or the default out/
    std::smatch m;
    if (std::regex_search(c, m, std::regex(R"(--out (\S+))"))) {
      c = m.prefix().str() + "--out '" + scratch + "'" + m.suffix().str();
    } else if (std::regex_search(c, m, std::regex(R"(> (\S+))"))) {
      c = m.prefix().str() + "> '" + scratch + "'" + m.suffix().str();
    } else if (c.rfind("ddmr simulate", 0) == 0 || c.rfind("ddmr compare", 0) == 0) {
      c += " --out '" + scratch + "'";
    }
    const std::string args = c.substr(5);  // after "ddmr "
    const testing::CliRun r = testing::run_ddmr(args);
    EXPECT_EQ(r.code, 0) << r.out;
  }
}

}  // namespace
}  // namespace ddmr
