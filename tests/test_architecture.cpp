// The walls between the targets (docs/architecture.md): no core source or public core header
// includes a header of the outputs, AR or tools layers, or a library only they may use.
// CMake's target_link_libraries says the same for linking; this catches an #include that would
// compile only because the include path happens to be shared.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace fs = std::filesystem;

namespace {

// The core's stage folders under src/ (CMakeLists.txt, fss_core).
const std::vector<std::string> kCoreDirs = {"scene",      "receivers", "lights", "shadowmaps",
                                            "visibility", "fuzzy",     "techniques", "shading",
                                            "io",         "gl",        "detail"};

// "file:line: the include" for every include in `files` that reaches above the core.
std::vector<std::string> wall_violations(const std::vector<fs::path>& files) {
  // Layers above the core, by public header folder or private source folder, and libraries
  // only those layers link.
  static const std::regex above(
      R"(^\s*#\s*include\s*[<"]((fss/(ar|tools|outputs)/)|((ar|environment|outputs|reference|eval|fit|bench|tools|cli)/)|(opencv2/)|(embree3/)|(nlopt)|(CLI/)))");
  std::vector<std::string> out;
  for (const fs::path& f : files) {
    std::ifstream in(f);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (std::regex_search(line, above)) out.push_back(f.string() + ":" + std::to_string(n) + ": " + line);
  }
  return out;
}

std::vector<fs::path> core_files(const fs::path& root) {
  std::vector<fs::path> files;
  auto add_dir = [&](const fs::path& dir, bool recursive) {
    if (!fs::is_directory(dir)) return;
    auto add = [&](const fs::directory_entry& e) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".cpp" || ext == ".h" || ext == ".glsl" || ext == ".vert" ||
                                  ext == ".frag" || ext == ".geom"))
        files.push_back(e.path());
    };
    if (recursive)
      for (auto& e : fs::recursive_directory_iterator(dir)) add(e);
    else
      for (auto& e : fs::directory_iterator(dir)) add(e);
  };
  for (const auto& d : kCoreDirs) add_dir(root / "src" / d, true);
  add_dir(root / "include" / "fss", false);  // the core's public headers, not fss/ar/ etc.
  return files;
}

}  // namespace

TEST(Architecture, NoCoreSourceIncludesAnOutputsArOrToolHeader) {
  const auto files = core_files(FSS_SOURCE_DIR);
  ASSERT_GT(files.size(), 40u) << "the core's sources were not found under " << FSS_SOURCE_DIR;
  const auto bad = wall_violations(files);
  std::string list;
  for (const auto& b : bad) list += "\n  " + b;
  EXPECT_TRUE(bad.empty()) << "core files that include above the core:" << list;
}

TEST(Architecture, TheCheckSeesAViolation) {
  // The scan itself: a core-like file with a tool include is found, one without is not.
  fss::test::TempDir dir;
  std::ofstream(dir.path() / "bad.cpp") << "#include <vector>\n  #include \"fss/tools/eval.h\"\n";
  std::ofstream(dir.path() / "bad2.cpp") << "#include <opencv2/imgproc.hpp>\n";
  std::ofstream(dir.path() / "good.cpp") << "#include \"fss/renderer.h\"\n#include <epoxy/gl.h>\n";
  const auto bad = wall_violations({dir.path() / "bad.cpp", dir.path() / "bad2.cpp", dir.path() / "good.cpp"});
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_NE(bad[0].find("bad.cpp:2"), std::string::npos) << bad[0];
  EXPECT_NE(bad[1].find("bad2.cpp:1"), std::string::npos) << bad[1];
}
