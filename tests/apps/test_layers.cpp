// The layers of docs/design.md ("Layers"): every header and source of a layer includes only
// ddmr headers of its own layer or of a layer below it. A higher include fails here, naming the
// file, the line and both layers.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

/// The layers, lowest first (the order of the CMake targets).
const std::vector<std::string> kLayers = {"base",     "numerics", "model",  "inputs",
                                          "sim",      "scenario", "io",     "report",
                                          "optimize",
                                          "mission",  // ---- mission: between optimize and sweep
                                          "sweep",    "paper",
                                          "fit",  // ---- fit: above report (docs/fit.md)
                                          "apps"};

int rank_of(const std::string& layer) {
  const auto it = std::find(kLayers.begin(), kLayers.end(), layer);
  return it == kLayers.end() ? -1 : static_cast<int>(it - kLayers.begin());
}

struct Violation {
  std::string file;
  int line;
  std::string text;
};

/// The includes of `dir` (one layer's folder) that reach a higher layer or no known layer.
std::vector<Violation> violations_in(const fs::path& dir, const std::string& layer) {
  std::vector<Violation> out;
  if (!fs::exists(dir)) return out;
  const std::regex include_re(R"(^\s*#\s*include\s*"ddmr/([a-z_]+)/)");
  const int own = rank_of(layer);
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension();
    if (ext != ".hpp" && ext != ".cpp" && ext != ".in") continue;
    std::ifstream in(entry.path());
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
      ++line;
      std::smatch m;
      if (!std::regex_search(text, m, include_re)) {
        // a ddmr include without a layer folder is a violation too
        if (text.find("#include \"ddmr/") != std::string::npos)
          out.push_back({entry.path().string(), line, text + "  (no layer folder)"});
        continue;
      }
      const int target = rank_of(m[1].str());
      if (target < 0 || target > own)
        out.push_back({entry.path().string(), line,
                       text + "  (" + layer + " includes " + m[1].str() + ")"});
    }
  }
  return out;
}

TEST(Layers, EveryLayerHasItsFolders) {
  const fs::path root = DDMR_SOURCE_DIR;
  for (const auto& layer : kLayers) {
    if (layer == "apps") continue;
    EXPECT_TRUE(fs::is_directory(root / "include" / "ddmr" / layer)) << layer;
    EXPECT_TRUE(fs::is_directory(root / "tests" / layer)) << layer;
  }
}

TEST(Layers, NoFileIncludesAHigherLayer) {
  const fs::path root = DDMR_SOURCE_DIR;
  std::vector<Violation> all;
  for (const auto& layer : kLayers) {
    for (const fs::path& dir : {root / "include" / "ddmr" / layer, root / "src" / layer}) {
      auto v = violations_in(dir, layer);
      all.insert(all.end(), v.begin(), v.end());
    }
  }
  for (const auto& v : all) ADD_FAILURE() << v.file << ":" << v.line << ": " << v.text;
  EXPECT_TRUE(all.empty());
}

TEST(Layers, TheCheckCatchesAnUpwardInclude) {
  // the check itself: a model file that includes the scenario layer is reported
  const fs::path dir = fs::temp_directory_path() / "ddmr_layers_probe" / "model";
  fs::create_directories(dir);
  std::ofstream(dir / "probe.hpp") << "#pragma once\n#include \"ddmr/scenario/load.hpp\"\n"
                                   << "#include \"ddmr/base/error.hpp\"\n";
  const auto v = violations_in(dir, "model");
  fs::remove_all(dir.parent_path());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].line, 2);
}

}  // namespace
