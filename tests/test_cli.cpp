// The command line as a user meets it: exit codes (0, 2 bad input, 1 failure), one clear
// message, outputs written atomically and never clobbered by a failed run, AOV bit depths,
// output formats by extension.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fss/version.h"
#include "test_util.h"

namespace fss {
namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
};

Result run(const std::string& args) {
  Result r;
  std::string cmd = std::string(FSS_CLI) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const char* kScene = R"([render]
width = 48
height = 48
technique = "fuzzy"
shadow_map_size = 256

[camera]
position = [0.0, 2.0, 2.0]
target = [0.0, 0.0, 0.0]

[background]
color = [0.6, 0.6, 0.6]

[receiver]
size = [3.0, 3.0]

[[object]]
shape = "sphere"
radius = 0.3
position = [0.0, 0.5, 0.0]

[[light]]
type = "rect"
center = [0.0, 2.0, 0.0]
size = [0.6, 0.6]
samples = 4
)";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = dir_ / "scene.toml";
    std::ofstream(scene_) << kScene;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  test::TempDir dir_{"fss_cli"};
  std::filesystem::path scene_;
};

TEST_F(Cli, HelpExitsZeroEverywhere) {
  for (const char* sub : {"", "render ", "fis ", "fis eval ", "fis plot ", "demo "}) {
    Result r = run(std::string(sub) + "--help");
    EXPECT_EQ(r.code, 0) << sub << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
  }
}

TEST_F(Cli, RenderWritesCompositeAndEveryAov) {
  std::string cmd = scene_.string() + " -o " + path("out.png");
  for (const char* aov : {"shadow", "visibility", "distance", "region", "mask"})
    cmd += std::string(" --aov ") + aov + "=" + path(std::string(aov) + ".png");
  Result r = run("render " + cmd + " --stats");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("gpu shadow pass"), std::string::npos);
  EXPECT_NE(r.output.find("shadow maps"), std::string::npos);
  cv::Mat comp = cv::imread(path("out.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(comp.type(), CV_8UC3);
  EXPECT_EQ(comp.cols, 48);
  for (const char* aov : {"shadow", "visibility", "distance"}) {
    cv::Mat m = cv::imread(path(std::string(aov) + ".png"), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.type(), CV_16UC1) << aov;
  }
  cv::Mat region = cv::imread(path("region.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(region.type(), CV_8UC1);
  for (auto it = region.begin<std::uint8_t>(); it != region.end<std::uint8_t>(); ++it)
    ASSERT_TRUE(*it == 0 || *it == 128 || *it == 255);
  cv::Mat shadow = cv::imread(path("shadow.png"), cv::IMREAD_UNCHANGED);
  double lo, hi;
  cv::minMaxLoc(shadow, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_GT(hi, 30000.0);  // the sphere's shadow is in view
}

TEST_F(Cli, BadInputIsExitTwoWithOneMessageAndNothingWritten) {
  std::ofstream(path("badkey.toml")) << "[render]\nwidht = 4\n[[light]]\ntype = \"point\"\n";
  std::ofstream(path("nan.toml")) << "[render]\nambient = nan\n[[light]]\ntype = \"point\"\n";
  std::ofstream(path("negsamples.toml")) << "[[light]]\ntype = \"rect\"\nsamples = -3\n";
  std::ofstream(path("badmesh.toml")) << "[[light]]\ntype = \"point\"\n[[object]]\nmesh = \"garbage.obj\"\n";
  std::ofstream(path("garbage.obj")) << "this is not a mesh\n\x01\x02";
  std::ofstream(path("badfis.toml")) << "[render]\nfis = \"bad.fll\"\n[[light]]\ntype = \"point\"\n";
  std::ofstream(path("bad.fll")) << "Engine: x\nInputVariable: visibility\n  range: 1 0 nonsense\n";
  std::ofstream(path("huge.toml")) << "[render]\nwidth = 40000\n[[light]]\ntype = \"point\"\n";
  std::ofstream(path("three.fll")) << fss::test::kThreeInputFll;
  const std::string colour = std::string(FSS_SOURCE_DIR) + "/tests/data/fuzzy/three_inputs.fll";
  std::ofstream(path("colourfis.toml")) << "[render]\nfis = \"" << colour << "\"\n[[light]]\ntype = \"point\"\n";
  struct Case {
    std::string args, expect;
  };
  const std::string out = path("never.png");
  const std::vector<Case> cases = {
      {"render " + path("missing.toml") + " -o " + out, "missing.toml"},
      {"render " + path("badkey.toml") + " -o " + out, "badkey.toml:2"},
      {"render " + path("nan.toml") + " -o " + out, "ambient"},
      {"render " + path("negsamples.toml") + " -o " + out, "samples"},
      {"render " + path("badmesh.toml") + " -o " + out, "garbage.obj"},
      {"render " + path("badfis.toml") + " -o " + out, "bad.fll"},
      {"render " + path("huge.toml") + " -o " + out, "render.width"},  // beyond this GL's limit
      {"render " + scene_.string() + " -o " + out + " --technique blurry", "blurry"},
      {"render " + scene_.string() + " -o " + out + " --samples 0", "--samples"},
      {"render " + scene_.string() + " -o " + out + " --aov depth=" + path("d.png"), "depth"},
      {"render " + scene_.string() + " -o " + out + " --aov shadow", "NAME=FILE"},
      {"render " + scene_.string() + " -o " + path("nofolder/x.png"), "nofolder"},
      {"render " + scene_.string(), "--output"},
      {"fis eval paper 1.5 0.2", "visibility"},
      {"fis eval " + path("bad.fll") + " 0.5 0.5", "bad.fll"},
      {"fis eval paper nan 0.2", "values: expected a finite number, got nan"},
      {"fis eval " + colour + " 0.5 0.5 0.5", "three_inputs.fll: input variable 'colour' names no "
                                              "feature; known features: visibility, distance"},
      {"render " + path("colourfis.toml") + " -o " + out, "'colour' names no feature"},
      {"fis eval paper 0.5", "expected 2 values (visibility, distance), got 1"},
      {"fis eval " + path("three.fll") + " 0.5 0.5", "expected 3 values (visibility, distance, "
                                                     "distance_spread), got 2"},
      {"fis eval " + path("three.fll") + " 0.5 0.5 2", "distance_spread 2"},
      {"fis fit " + scene_.string() + " --start " + path("three.fll") + " -o " + out,
       "fis fit fits systems of two inputs"},
      {"nosuchcommand", "subcommand"},
      {"ar synth-video -o " + path("never.mp4") + " --fps inf", "--fps: expected a finite number, got inf"},
      {"ar synth-video -o " + path("never.mp4") + " --fps 5000", "--fps 5000: expected a rate in (0, 1000]"},
      {"ar synth-video -o " + path("never.mp4") + " --frames 0", "--frames 0: expected 1 to 100000"},
      // Every number that sizes work has an upper bound; no option takes nan or inf.
      {"bench --scale-counts nan -o " + path("b"), "expected a finite number, got nan"},
      {"bench --scale-counts 1000 -o " + path("b"), "--scale-counts 1000: expected a factor in (0, 10]"},
      {"bench --frames 1000000 -o " + path("b"), "--frames 1000000: expected 1 to 100000"},
      {"bench --parts 5000 -o " + path("b"), "--parts 5000: expected 1 to 4096"},
      {"eval " + scene_.string() + " --frames 1000000 -o " + path("e"), "--frames 1000000: expected 1 to 100000"},
      {"eval " + scene_.string() + " --reference-samples 2000000000 -o " + path("e"), "expected 1 to 65536"},
      {"fis fit " + scene_.string() + " --max-evals 1000000 -o " + out, "--max-evals 1000000: expected 1 to 100000"},
      {"fis eval paper inf 0.2", "expected a finite number, got inf"},
      {"light estimate " + path("missing.exr") + " --rotation nan", "expected a finite number, got nan"},
      {"light estimate " + path("missing.exr") + " --count 100000", "--count 100000: expected 1 to 4096"},
  };
  for (const auto& c : cases) {
    Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
}

// An output name as long as the file system takes (255 bytes) is written: the temporary beside
// it used to add ".PID.N.tmp" to it and fail with "File name too long".
TEST_F(Cli, LongestOutputNameIsWritten) {
  const std::string name = std::string(251, 'a') + ".png";
  // The scene's own technique: with `--technique hard` the sanitizer preset's LeakSanitizer
  // crashed in its tracer (signal 11 while stopping the threads) at the exit of the render
  // spawned from this ASan binary, on every run since 2026-12-14 (and once, then passing on
  // the repeat, before); the same command from a shell passes. Not understood yet
  // (docs/reliability.md).
  Result r = run("render " + scene_.string() + " -o " + path(name));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(path(name)));
  int dotted = 0;
  for (auto& e : std::filesystem::directory_iterator(dir_.path())) dotted += e.path().filename().string()[0] == '.';
  EXPECT_EQ(dotted, 0);
}

TEST_F(Cli, FailedRunNeverClobbersAnExistingOutput) {
  const std::string out = path("keep.png");
  std::ofstream(out) << "precious";
  std::ofstream(path("badkey.toml")) << "[render]\nwidht = 4\n";
  Result r = run("render " + path("badkey.toml") + " -o " + out);
  EXPECT_EQ(r.code, 2);
  std::ifstream in(out);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  // No temporary file is left beside it either.
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir_.path())) files += e.path().filename().string()[0] == '.';
  EXPECT_EQ(files, 0);
}

// An output that is an input (the scene's photo) or another output would be lost: refused
// before any work, however the path is spelled, and the photo is left as it was.
TEST_F(Cli, OutputThatIsAnInputOrAnotherOutputIsRefused) {
  std::filesystem::copy_file(std::filesystem::path(FSS_SOURCE_DIR) / "docs/img/demo.png", path("photo.png"));
  const std::string photo = test::slurp(path("photo.png"));
  std::ofstream(path("bg.toml")) << "[render]\nwidth = 16\nheight = 12\n[background]\nimage = \"photo.png\"\n"
                                    "[[light]]\ntype = \"point\"\ncenter = [0, 3, 0]\n";
  const std::string dotted = dir_.path().string() + "/./photo.png";
  for (const std::string& args : {"render " + path("bg.toml") + " -o " + dotted,
                                  "render " + path("bg.toml") + " -o " + path("x.png") + " --aov shadow=" + path("photo.png")}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("is the background image this command reads"), std::string::npos) << r.output;
  }
  EXPECT_EQ(test::slurp(path("photo.png")), photo);
  Result twice = run("render " + path("bg.toml") + " -o " + path("y.png") + " --aov region=" + path("y.png"));
  EXPECT_EQ(twice.code, 2) << twice.output;
  EXPECT_NE(twice.output.find("--aov region " + path("y.png") + ": is also -o"), std::string::npos) << twice.output;
  EXPECT_FALSE(std::filesystem::exists(path("x.png")));
  EXPECT_FALSE(std::filesystem::exists(path("y.png")));
  // The same rule in every command that writes: its outputs against what it reads.
  const std::string env = std::string(FSS_SOURCE_DIR) + "/data/hdri/city.exr";
  const struct {
    std::string args, expect;
  } others[] = {
      {"ar synth-video -o " + path("v.mp4") + " --intrinsics-out " + path("v.mp4"), "--intrinsics-out " + path("v.mp4") + ": is also -o"},
      {"fis plot " + path("p.fll") + " -o " + path("p.fll"), "is the fuzzy system this command reads"},
      {"fis fit " + scene_.string() + " -o " + scene_.string(), "is the training scene this command reads"},
      {"bench --models " + dir_.path().string() + " -o " + dir_.path().string(), "is the --models folder"},
  };
  std::ofstream(path("p.fll")) << test::slurp(std::string(FSS_SOURCE_DIR) + "/fis/paper.fll");
  for (const auto& o : others) {
    Result r = run(o.args);
    EXPECT_EQ(r.code, 2) << o.args << "\n" << r.output;
    EXPECT_NE(r.output.find(o.expect), std::string::npos) << o.args << "\n" << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(path("v.mp4")));
  EXPECT_EQ(test::slurp(path("p.fll")), test::slurp(std::string(FSS_SOURCE_DIR) + "/fis/paper.fll"));
  if (std::filesystem::exists(env)) {
    std::filesystem::copy_file(env, path("e.exr"));
    Result r = run("light estimate " + path("e.exr") + " -o " + path("e.exr"));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("is the panorama this command reads"), std::string::npos) << r.output;
  }
}

// eval, fis fit and bench check their input before they create their folders.
TEST_F(Cli, BadInputCreatesNoFolder) {
  const std::string dir = path("created");
  for (const std::string& args : {"eval " + scene_.string() + " --techniques nosuch -o " + dir,
                                  "eval " + path("missing.toml") + " -o " + dir,
                                  "fis fit " + path("missing.toml") + " -o " + path("f.fll") + " --cache " + dir,
                                  "bench --techniques sampled:zero -o " + dir}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir)) << args;
  }
}

// The extension decides the format: .exr is float, read back by OpenCV with the values the
// PNGs of the same render quantise.
TEST_F(Cli, ExrOutputsAreFloatAndAgreeWithThePngs) {
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);  // this process reads EXR too
  Result r = run("render " + scene_.string() + " -o " + path("c.exr") + " --aov shadow=" +
                 path("s.EXR") + " --aov shadow=" + path("s.png") + " --aov region=" +
                 path("r.exr") + " --aov region=" + path("r.png"));
  ASSERT_EQ(r.code, 0) << r.output;
  Result p = run("render " + scene_.string() + " -o " + path("c.png"));
  ASSERT_EQ(p.code, 0) << p.output;
  cv::Mat c = cv::imread(path("c.exr"), cv::IMREAD_UNCHANGED);
  cv::Mat c8 = cv::imread(path("c.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(c.type(), CV_32FC3);
  ASSERT_EQ(c8.type(), CV_8UC3);
  ASSERT_EQ(c.size(), c8.size());
  // The same scene renders the same 8-bit composite; the EXR holds its sRGB decode.
  double worst = 0.0;
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x)
      for (int k = 0; k < 3; ++k) {
        const double v = c8.at<cv::Vec3b>(y, x)[k] / 255.0;
        const double linear = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
        worst = std::max(worst, std::abs(c.at<cv::Vec3f>(y, x)[k] - linear));
      }
  EXPECT_LE(worst, 1e-6);
  cv::Mat s = cv::imread(path("s.EXR"), cv::IMREAD_UNCHANGED);
  cv::Mat s16 = cv::imread(path("s.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(s.type(), CV_32FC1);
  ASSERT_EQ(s16.type(), CV_16UC1);
  double hi = 0.0;
  for (int y = 0; y < s.rows; ++y)
    for (int x = 0; x < s.cols; ++x) {
      // The PNG rounds value * 65535: half a step apart at most.
      EXPECT_NEAR(s.at<float>(y, x), s16.at<std::uint16_t>(y, x) / 65535.0, 0.5 / 65535 + 1e-7);
      hi = std::max(hi, static_cast<double>(s.at<float>(y, x)));
    }
  EXPECT_GT(hi, 0.5);  // the sphere's shadow is in view
  cv::Mat region = cv::imread(path("r.exr"), cv::IMREAD_UNCHANGED);
  cv::Mat region8 = cv::imread(path("r.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(region.type(), CV_32FC1);
  for (int y = 0; y < region.rows; ++y)
    for (int x = 0; x < region.cols; ++x)
      ASSERT_EQ(std::min(255.0f, region.at<float>(y, x) * 128), region8.at<std::uint8_t>(y, x));
}

TEST_F(Cli, OtherOutputNamesAreRefusedBeforeAnyWork) {
  std::ofstream(path("keep.jpg")) << "precious";
  struct Case {
    std::string args, option, file;
  };
  const std::vector<Case> cases = {
      {"render " + scene_.string() + " -o " + path("keep.jpg"), "-o", "keep.jpg"},
      {"render " + scene_.string() + " -o " + path("x.jpg"), "-o", "x.jpg"},
      {"render " + scene_.string() + " -o " + path("noext"), "-o", "noext"},
      {"render " + scene_.string() + " -o " + path("c.png") + " --aov shadow=" + path("s.jpg"),
       "--aov shadow", "s.jpg"},
      {"render " + scene_.string() + " -o " + path("c.png") + " --aov shadow=" + path("keep.jpg"),
       "--aov shadow", "keep.jpg"},
      {"render " + scene_.string() + " --technique reference -o " + path("c.tif"), "-o", "c.tif"},
      {"demo -o " + path("newfolder/demo.jpg"), "-o", "demo.jpg"},
      {"ar " + std::string(FSS_SOURCE_DIR) + "/scenes/ar/bunny_left01.toml -o " + path("ar.jpg"),
       "-o", "ar.jpg"},
  };
  for (const auto& c : cases) {
    Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.option + " "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.file), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(".png or .exr"), std::string::npos) << r.output;
  }
  // Nothing written, nothing clobbered, no folder made, no temporary left.
  std::ifstream in(path("keep.jpg"));
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  int files = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir_.path())) ++files;
  EXPECT_EQ(files, 2);  // scene.toml and keep.jpg
}

TEST_F(Cli, RenderRefusesAnArSceneAndPointsAtFssAr) {
  std::ofstream(path("ar.toml")) << kScene << "\n[ar]\nimage = \"photo.jpg\"\n";
  std::ofstream(path("photo.jpg")) << "not read";
  Result r = run("render " + path("ar.toml") + " -o " + path("ar.png"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("ar.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[ar]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fss ar"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("ar.png")));
}

// EXR needs OpenCV's OpenEXR codec; switched off by the user, the write fails as a runtime
// error naming the file, and nothing is written.
TEST_F(Cli, ExrWithTheCodecSwitchedOffIsExitOneAndNothingWritten) {
  const char* before = std::getenv("OPENCV_IO_ENABLE_OPENEXR");
  const std::string saved = before ? before : "";
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "0", 1);
  Result r = run("render " + scene_.string() + " -o " + path("c.exr"));
  if (before) ::setenv("OPENCV_IO_ENABLE_OPENEXR", saved.c_str(), 1);
  else ::unsetenv("OPENCV_IO_ENABLE_OPENEXR");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("c.exr"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("OPENCV_IO_ENABLE_OPENEXR"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("c.exr")));
}

// No GL: glvnd pointed at no EGL vendor. One line naming the problem, exit 1, no output.
TEST_F(Cli, NoGlContextIsOneLineAndExitOne) {
  const std::string out = path("noctx.png");
  Result r = run("render " + scene_.string() + " -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;  // the scene itself renders
  std::filesystem::remove(out);
  ::setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/fss-test.json", 1);
  r = run("render " + scene_.string() + " -o " + out);
  ::unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no OpenGL 4.5 core context"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(Cli, FisEvalGivesTheInvariantEnds) {
  Result lit = run("fis eval paper 1 0.3");
  ASSERT_EQ(lit.code, 0) << lit.output;
  EXPECT_NE(lit.output.find("shadow 0.000000"), std::string::npos) << lit.output;
  EXPECT_NE(lit.output.find("region lit"), std::string::npos);
  Result umbra = run("fis eval " + std::string(FSS_SOURCE_DIR) + "/fis/paper.fll 0 0.7");
  ASSERT_EQ(umbra.code, 0) << umbra.output;
  EXPECT_NE(umbra.output.find("shadow 1.000000"), std::string::npos) << umbra.output;
  Result pen = run("fis eval paper 0.5 0.5");
  EXPECT_NE(pen.output.find("region penumbra"), std::string::npos) << pen.output;
  // A three-input system takes three values, in registry order.
  std::ofstream(path("three.fll")) << fss::test::kThreeInputFll;
  Result three = run("fis eval " + path("three.fll") + " 1 0.2 0.7");
  ASSERT_EQ(three.code, 0) << three.output;
  EXPECT_NE(three.output.find("shadow 0.000000"), std::string::npos) << three.output;
  Result three_umbra = run("fis eval " + path("three.fll") + " 0 0.2 0.7");
  EXPECT_NE(three_umbra.output.find("shadow 1.000000"), std::string::npos) << three_umbra.output;
}

// A tiny equirectangular Radiance HDR (flat RGBE scanlines, which every reader accepts under
// 8 pixels wide): a dim uniform sky with one bright pixel.
void write_tiny_hdr(const std::string& file) {
  std::ofstream out(file, std::ios::binary);
  const int w = 4, h = 2;
  out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " << h << " +X " << w << "\n";
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char bright[4] = {200, 200, 200, 136}, dim[4] = {128, 128, 128, 128};
      out.write(reinterpret_cast<const char*>(x == 1 && y == 0 ? bright : dim), 4);
    }
}

// A quick `fss eval` of `scene` (the hard technique against a 4-ray reference) into the folder
// `dir`, given with `flag`; it must write results.csv there.
void expect_eval_writes_into(const std::string& scene, const std::string& flag, const std::string& dir) {
  Result r = run("eval " + scene + " --techniques hard --reference-samples 4 --frames 1 --no-plots " +
                 flag + " " + dir);
  EXPECT_EQ(r.code, 0) << flag << "\n" << r.output;
  EXPECT_EQ(test::slurp(dir + "/results.csv").rfind("scene,technique,parts,", 0), 0u) << flag;
}

// `fss bench` checks its output folder before any (slow) GL work and names the value it was
// given with `flag`: a file is not a folder.
void expect_bench_names_its_folder(const std::string& models, const std::string& flag,
                                   const std::string& file) {
  std::ofstream(file) << "x";
  Result r = run("bench --models " + models + " " + flag + " " + file);
  EXPECT_EQ(r.code, 2) << flag << "\n" << r.output;
  EXPECT_NE(r.output.find("-o " + file + ": exists and is not a folder"), std::string::npos)
      << flag << "\n" << r.output;
}

TEST_F(Cli, VersionPrintsTheProjectVersionBeforeOrAfterAnySubcommand) {
  const std::string expected = std::string("fss ") + FSS_VERSION_STRING + "\n";
  for (const char* args : {"--version", "render --version", "fis plot --version",
                           "light estimate --version"}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.output;
    EXPECT_EQ(r.output, expected) << args;
  }
}

TEST_F(Cli, VerboseIsAcceptedBeforeOrAfterTheSubcommand) {
  const std::string render = "render " + scene_.string() + " -o " + path("v.png");
  Result quiet = run(render);
  ASSERT_EQ(quiet.code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("info:"), std::string::npos) << quiet.output;
  for (const std::string& args : {"-v " + render, render + " -v", render + " --verbose"}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("info: GL:"), std::string::npos) << args << "\n" << r.output;
  }
  // Nested subcommands hand it up two levels.
  write_tiny_hdr(path("env.hdr"));
  for (const std::string& args :
       {std::string("fis eval paper 0.5 0.2 -v"), "light estimate " + path("env.hdr") + " -v"}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.output;
  }
  // A global flag is not a licence for anything: unknown options are still bad input.
  Result bad = run(render + " --verbosity");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--verbosity"), std::string::npos) << bad.output;
}

// Every command that writes a file or folder takes -o and --output; the cheap ones are run.
TEST_F(Cli, EveryCommandThatWritesTakesDashOAndOutput) {
  for (const char* cmd : {"render", "demo", "eval", "bench", "fis plot", "fis fit",
                          "light estimate", "ar", "ar synth-video"}) {
    Result r = run(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("-o,--output"), std::string::npos) << cmd << "\n" << r.output;
  }
  write_tiny_hdr(path("env.hdr"));
  const bool gnuplot = std::system("gnuplot --version >/dev/null 2>&1") == 0;
  for (const std::string f : {"-o", "--output"}) {
    Result r = run("render " + scene_.string() + " " + f + " " + path("render" + f + ".png"));
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(std::filesystem::exists(path("render" + f + ".png"))) << f;

    r = run("light estimate " + path("env.hdr") + " --count 1 " + f + " " + path("lights" + f + ".toml"));
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(test::slurp(path("lights" + f + ".toml")).find("[[light]]"), std::string::npos) << f;

    expect_eval_writes_into(scene_.string(), f, path("eval" + f));
    expect_bench_names_its_folder(dir_.path().string(), f, path("bench" + f));

    if (!gnuplot) continue;  // fis plot draws with gnuplot
    const std::string png = path("fis" + f + ".png");
    r = run("fis plot " + std::string(FSS_SOURCE_DIR) + "/fis/paper.fll " + f + " " + png);
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_FALSE(cv::imread(png).empty()) << f;
  }
}

// The older spellings keep working: --samples for --parts, --out for -o.
TEST_F(Cli, OldSpellingsStillWork) {
  write_tiny_hdr(path("env.hdr"));
  for (const std::string flag : {"--parts", "--samples"}) {
    Result r = run("light estimate " + path("env.hdr") + " --count 1 " + flag + " 5");
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("\nparts = 5\n"), std::string::npos) << flag << "\n" << r.output;
    r = run("light estimate " + path("env.hdr") + " " + flag + " 0");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--parts/--samples 0"), std::string::npos) << r.output;

    r = run("render " + scene_.string() + " -o " + path("s.png") + " " + flag + " 9 --stats");
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("light parts      9 "), std::string::npos) << flag << "\n" << r.output;
  }
  expect_eval_writes_into(scene_.string(), "--out", path("eval-out"));
  expect_bench_names_its_folder(dir_.path().string(), "--out", path("bench-out"));
}

}  // namespace
}  // namespace fss
