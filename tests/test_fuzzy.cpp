// Claims about fss::FuzzySystem (include/fss/fuzzy.h) and the paper's system fis/paper.fll.
#include <fl/Headers.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <type_traits>

#include <opencv2/imgcodecs.hpp>

#include "fss/error.h"
#include "fss/features.h"
#include "fss/fuzzy.h"
#include "fss/tools/plot.h"
#include "fss/scene.h"

namespace {

const std::filesystem::path kData = std::filesystem::path(FSS_SOURCE_DIR) / "tests/data/fuzzy";

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the InputError `f` throws; fails the test when it throws nothing else.
template <class F>
std::string input_error_of(F f) {
  try {
    f();
  } catch (const fss::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("fss-test-fuzzy-" + std::to_string(std::random_device{}()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

// The normalisation makes the ends exact: only rule C fires at visibility 1 and only rule A at
// visibility 0, so raw(1, d) and raw(0, d) are the calibration bounds themselves.
TEST(FuzzyPaper, ExactlyLitAtFullVisibilityAndUmbraAtNoVisibility) {
  auto fis = fss::FuzzySystem::paper();
  EXPECT_EQ(fis.name(), "paper");
  for (int j = 0; j <= 64; ++j) {
    double d = j / 64.0;
    EXPECT_EQ(fis.evaluate(1.0, d), 0.0) << "distance " << d;
    EXPECT_EQ(fis.evaluate(0.0, d), 1.0) << "distance " << d;
  }
}

// Exact (no tolerance) on the 129 x 129 grid: shadow never decreases as visibility drops and
// never increases as distance grows.
// Steps on a 129 x 129 grid where shadow rises with visibility or with distance by more than
// `tolerance` (0: exact), with the first few reported.
int monotonicity_violations(const fss::FuzzySystem& fis, std::vector<double>& s,
                            double tolerance = 0.0) {
  const int n = 129;
  s.assign(n * n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) s[j * n + i] = fis.evaluate(i / (n - 1.0), j / (n - 1.0));
  int violations = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i + 1 < n; ++i)
      if (s[j * n + i + 1] > s[j * n + i] + tolerance) {
        if (++violations < 5)
          ADD_FAILURE() << "more shadow at higher visibility: d=" << j / 128.0
                        << " v=" << i / 128.0 << " -> " << (i + 1) / 128.0;
      }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i < n; ++i)
      if (s[(j + 1) * n + i] > s[j * n + i] + tolerance) {
        if (++violations < 5)
          ADD_FAILURE() << "more shadow farther from the occluder: v=" << i / 128.0
                        << " d=" << j / 128.0 << " -> " << (j + 1) / 128.0;
      }
  return violations;
}

TEST(FuzzyPaper, MonotoneOn129x129Grid) {
  std::vector<double> s;
  EXPECT_EQ(monotonicity_violations(fss::FuzzySystem::paper(), s), 0);
  // Sanity: the surface spans [0, 1] and the distance matters.
  const int n = 129;
  EXPECT_GT(s[0 * n + 32], s[(n - 1) * n + 32] + 0.1);  // v = 0.25: near darker than far
}

// The shipped fitted system (fss fis fit) keeps the exact ends, and monotonicity within the
// fit's own tolerance of 1e-5 (its breakpoints are not dyadic, so the centroid's plateaus carry
// rounding noise; 1e-5 is 400 times below the table's 1/256).
TEST(FuzzyFitted, KeepsTheInvariants) {
  auto fis = fss::FuzzySystem::load(std::string(FSS_SOURCE_DIR) + "/fis/fitted.fll");
  std::vector<double> s;
  EXPECT_EQ(monotonicity_violations(fis, s, 1e-5 * 1.5), 0);
  for (int j = 0; j <= 64; ++j) {
    EXPECT_EQ(fis.evaluate(1.0, j / 64.0), 0.0);
    EXPECT_EQ(fis.evaluate(0.0, j / 64.0), 1.0);
  }
}

// The paper's visibility terms form a Ruspini partition (memberships sum to 1), with
// membership(none, 0) = 1 and membership(full, 1) = 1; near and far are complementary.
TEST(FuzzyPaper, TermsArePartitionsOfUnity) {
  auto fis = fss::FuzzySystem::paper();
  auto in = fis.inputs();
  ASSERT_EQ(in.size(), 2u);
  EXPECT_EQ(in[0].name, "visibility");
  EXPECT_EQ(in[1].name, "distance");
  ASSERT_EQ(in[0].terms.size(), 5u);
  EXPECT_EQ(fis.membership(0, 0, 0.0), 1.0);
  EXPECT_EQ(fis.membership(0, 4, 1.0), 1.0);
  for (int k = 0; k <= 100; ++k) {
    double x = k / 100.0, sum_v = 0.0, sum_d = 0.0;
    for (int t = 0; t < 5; ++t) sum_v += fis.membership(0, t, x);
    for (int t = 0; t < static_cast<int>(in[1].terms.size()); ++t) sum_d += fis.membership(1, t, x);
    EXPECT_NEAR(sum_v, 1.0, 1e-12) << x;
    EXPECT_NEAR(sum_d, 1.0, 1e-12) << x;
  }
  auto out = fis.output();
  ASSERT_EQ(out.terms.size(), 5u);
  const char* names[] = {"lit", "so_much_light", "a_little_dark", "dark", "much_dark"};
  for (int t = 0; t < 5; ++t) {
    EXPECT_EQ(out.terms[t].name, names[t]);
    EXPECT_EQ(fis.membership(-1, t, 0.25 * t), 1.0) << names[t] << " peaks at " << 0.25 * t;
  }
}

// The renderer samples a baked table bilinearly; at the default size it must stay within
// 1/256 (one 8-bit step) of direct evaluation. Grid points are exact up to float rounding.
TEST(FuzzyPaper, BakedTableAgreesWithDirectEvaluation) {
  auto fis = fss::FuzzySystem::paper();
  const int size = fss::FuzzyTechniqueOptions{}.table_size;
  auto table = fis.bake(size);
  ASSERT_EQ(table.size(), static_cast<std::size_t>(size) * size);
  for (int j = 0; j < size; j += 9)
    for (int i = 0; i < size; i += 7)
      EXPECT_EQ(table[j * size + i],
                static_cast<float>(fis.evaluate(i / (size - 1.0), j / (size - 1.0))));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    double v = u(rng), d = u(rng);
    double err = std::abs(fss::FuzzySystem::sample_table(table, size, v, d) - fis.evaluate(v, d));
    worst = std::max(worst, err);
  }
  RecordProperty("max_bake_error_x1e6", static_cast<int>(std::lround(worst * 1e6)));
  EXPECT_LT(worst, 1.0 / 256.0) << "table size " << size;
}

// With 129 texels every term breakpoint of the paper's system (multiples of 1/4) is a texel
// centre, so the kinks of the surface are sampled exactly; dense check, same 1/256 bound.
TEST(FuzzyPaper, TableOf129TexelsStaysWithinOneStepDensely) {
  auto fis = fss::FuzzySystem::paper();
  auto table = fis.bake(129);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    double v = u(rng), d = u(rng);
    worst = std::max(worst, std::abs(fss::FuzzySystem::sample_table(table, 129, v, d) -
                                     fis.evaluate(v, d)));
  }
  EXPECT_LT(worst, 1.0 / 256.0);
}

// sample_table is bilinear with texel centres on the grid (GL_LINEAR, clamp to edge).
TEST(FuzzyTable, SampleTableIsBilinear) {
  std::vector<float> t = {0.0f, 1.0f, 2.0f, 3.0f};  // 2 x 2: (v,d) = (0,0) (1,0) (0,1) (1,1)
  EXPECT_DOUBLE_EQ(fss::FuzzySystem::sample_table(t, 2, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(fss::FuzzySystem::sample_table(t, 2, 1.0, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(fss::FuzzySystem::sample_table(t, 2, 0.5, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(fss::FuzzySystem::sample_table(t, 2, 0.25, 1.0), 2.25);
  EXPECT_DOUBLE_EQ(fss::FuzzySystem::sample_table(t, 2, 2.0, -1.0), 1.0);  // clamped
}

// The engine really is fuzzylite's: evaluate_raw equals an fl::Engine built in the test from
// the same file, bit for bit.
TEST(FuzzyPaper, EvaluationIsFuzzyliteEngineProcess) {
  auto fis = fss::FuzzySystem::load(std::filesystem::path(FSS_SOURCE_DIR) / "fis/paper.fll");
  std::unique_ptr<fl::Engine> engine(
      fl::FllImporter().fromString(read(std::filesystem::path(FSS_SOURCE_DIR) / "fis/paper.fll")));
  auto paper = fss::FuzzySystem::paper();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    double v = u(rng), d = u(rng);
    engine->getInputVariable("visibility")->setValue(v);
    engine->getInputVariable("distance")->setValue(d);
    engine->process();
    double expected = engine->getOutputVariable("shadow")->getValue();
    EXPECT_EQ(fis.evaluate_raw(v, d), expected);
    EXPECT_EQ(paper.evaluate_raw(v, d), expected);  // the embedded copy is the file
  }
}

// The same system written in FLL, FIS and FCL evaluates the same (within 1e-6).
TEST(FuzzyFormats, FisAndFclAgreeWithFll) {
  auto fll = fss::FuzzySystem::load(kData / "small.fll");
  auto fis = fss::FuzzySystem::load(kData / "small.fis");
  auto fcl = fss::FuzzySystem::load(kData / "small.fcl");
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i) {
      double v = i / 20.0, d = j / 20.0;
      double ref = fll.evaluate_raw(v, d);
      ASSERT_FALSE(std::isnan(ref));
      EXPECT_NEAR(fis.evaluate_raw(v, d), ref, 1e-6) << v << " " << d;
      EXPECT_NEAR(fcl.evaluate_raw(v, d), ref, 1e-6) << v << " " << d;
      EXPECT_NEAR(fis.evaluate(v, d), fll.evaluate(v, d), 1e-6);
      EXPECT_NEAR(fcl.evaluate(v, d), fll.evaluate(v, d), 1e-6);
    }
}

// The format is chosen by extension, case-insensitively.
TEST(FuzzyFormats, ExtensionIsCaseInsensitive) {
  TempDir dir;
  std::filesystem::copy_file(kData / "small.fis", dir.path / "SMALL.FIS");
  auto upper = fss::FuzzySystem::load(dir.path / "SMALL.FIS");
  auto fll = fss::FuzzySystem::load(kData / "small.fll");
  EXPECT_NEAR(upper.evaluate_raw(0.4, 0.3), fll.evaluate_raw(0.4, 0.3), 1e-6);
  std::filesystem::copy_file(kData / "small.fll", dir.path / "small.txt");
  auto msg = input_error_of([&] { fss::FuzzySystem::load(dir.path / "small.txt"); });
  EXPECT_NE(msg.find("small.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".fll, .fis or .fcl"), std::string::npos) << msg;
}

TEST(FuzzyErrors, MalformedFllNamesFileAndReason) {
  auto msg = input_error_of([] { fss::FuzzySystem::load(kData / "malformed.fll"); });
  EXPECT_EQ(msg.rfind((kData / "malformed.fll").string() + ": not a fuzzy system: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("zero"), std::string::npos) << msg;  // fuzzylite's reason
  // Text that is not FLL at all.
  auto garbage = input_error_of([] { fss::FuzzySystem::parse("hello world\n", "fll", "garbage.fll"); });
  EXPECT_EQ(garbage.rfind("garbage.fll: not a fuzzy system", 0), 0u) << garbage;
}

// One input, or no output: the count is checked first (tests/test_features.cpp has the names).
TEST(FuzzyErrors, WrongVariableCount) {
  std::string text = read(kData / "small.fll");
  auto one = text;
  one.erase(one.find("InputVariable: distance"), one.find("OutputVariable:") - one.find("InputVariable: distance"));
  one.erase(one.find("RuleBlock:"));
  auto msg = input_error_of([&] { fss::FuzzySystem::parse(one, "fll", "one.fll"); });
  EXPECT_NE(msg.find("one.fll: expected 2 to 3 input variables, each named after a feature "
                     "(visibility, distance, distance_spread"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("found 1 input and 1 output"), std::string::npos) << msg;
}

// A centroid resolution of 2e9 made every evaluation, and so the bake, take hours: refused
// with the limit, naming the file and the output.
TEST(FuzzyErrors, DefuzzifierResolutionPastTheLimit) {
  std::string text = read(std::filesystem::path(FSS_SOURCE_DIR) / "fis/paper.fll");
  const auto at = text.find("Centroid ");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "Centroid 2000000000");
  auto msg = input_error_of([&] { fss::FuzzySystem::parse(text, "fll", "huge.fll"); });
  EXPECT_NE(msg.find("huge.fll: output shadow: defuzzifier resolution 2000000000 exceeds the limit 100000"),
            std::string::npos) << msg;
}

TEST(FuzzyErrors, MissingFile) {
  auto msg = input_error_of([] { fss::FuzzySystem::load(kData / "no_such_system.fll"); });
  EXPECT_NE(msg.find("no_such_system.fll: cannot open file"), std::string::npos) << msg;
}

TEST(FuzzyErrors, ShadowMustGrowAsVisibilityDrops) {
  auto msg = input_error_of([] { fss::FuzzySystem::load(kData / "inverted.fll"); });
  EXPECT_NE(msg.find("inverted.fll: shadow does not grow as visibility drops"), std::string::npos)
      << msg;
}

TEST(FuzzyErrors, EngineNotReady) {
  // No rule block: fuzzylite's isReady() reports it.
  std::string text = read(kData / "small.fll");
  text.erase(text.find("RuleBlock:"));
  auto msg = input_error_of([&] { fss::FuzzySystem::parse(text, "fll", "norules.fll"); });
  EXPECT_EQ(msg.rfind("norules.fll: fuzzy system is not ready: ", 0), 0u) << msg;
}

// Inputs are taken by name when named visibility and distance (gaps.fll lists distance
// first), each mapped linearly onto its range (distance is 0..10 there); where no rule fires
// the raw output is NaN and the shadow is 0.
TEST(FuzzyInputs, ByNameMappedOntoRangesAndNanIsLit) {
  auto fis = fss::FuzzySystem::load(kData / "gaps.fll");
  auto in = fis.inputs();
  EXPECT_EQ(in[0].name, "visibility");
  EXPECT_EQ(in[1].name, "distance");
  EXPECT_EQ(in[1].maximum, 10.0);
  EXPECT_TRUE(std::isnan(fis.evaluate_raw(0.5, 0.3)));
  EXPECT_EQ(fis.evaluate(0.5, 0.3), 0.0);
  EXPECT_EQ(fis.evaluate(0.0, 1.0), 1.0);  // distance 1 -> 10 m, still inside "any"
  EXPECT_EQ(fis.evaluate(1.0, 0.0), 0.0);
  EXPECT_GT(fis.evaluate(0.2, 0.5), 0.0);
}

TEST(FuzzySystemApi, MovableAndUsableAfterMove) {
  static_assert(std::is_nothrow_move_constructible_v<fss::FuzzySystem>);
  static_assert(std::is_nothrow_move_assignable_v<fss::FuzzySystem>);
  auto a = fss::FuzzySystem::paper();
  double expected = a.evaluate(0.3, 0.4);
  fss::FuzzySystem b(std::move(a));
  EXPECT_EQ(b.evaluate(0.3, 0.4), expected);
  auto c = fss::FuzzySystem::load(kData / "small.fll");
  c = std::move(b);
  EXPECT_EQ(c.evaluate(0.3, 0.4), expected);
}

// to_fll is fuzzylite's FLL export; parsing it back gives the same text and the same values.
TEST(FuzzySystemApi, ToFllRoundTrips) {
  std::vector<fss::FuzzySystem> systems;
  systems.push_back(fss::FuzzySystem::paper());
  systems.push_back(fss::FuzzySystem::load(kData / "small.fis"));
  for (const auto& fis : systems) {
    std::string fll = fis.to_fll();
    auto back = fss::FuzzySystem::parse(fll, "fll", "roundtrip.fll");
    EXPECT_EQ(back.to_fll(), fll);
    for (int j = 0; j <= 16; ++j)
      for (int i = 0; i <= 16; ++i)
        EXPECT_EQ(back.evaluate(i / 16.0, j / 16.0), fis.evaluate(i / 16.0, j / 16.0));
  }
}

// parameters() lists every term's parameters; setting them back changes nothing, setting a
// shifted term changes the output, a wrong count is refused and leaves the system unchanged.
TEST(FuzzySystemApi, ParametersRoundTrip) {
  auto fis = fss::FuzzySystem::paper();
  auto p = fis.parameters();
  EXPECT_EQ(p.size(), 5u * 3 + 2u * 2 + 5u * 3);
  double before = fis.evaluate(0.3, 0.6);
  fis.set_parameters(p);
  EXPECT_EQ(fis.evaluate(0.3, 0.6), before);
  auto q = p;
  q[15 + 4 + 3 * 2 + 1] = 0.45;  // peak of a_little_dark moves left
  fis.set_parameters(q);
  EXPECT_LT(fis.evaluate(0.3, 0.6), before);
  EXPECT_EQ(fis.parameters(), q);
  q.pop_back();
  auto msg = input_error_of([&] { fis.set_parameters(q); });
  EXPECT_NE(msg.find("expected 34 fuzzy term parameters, got 33"), std::string::npos) << msg;
}

TEST(FuzzyPlot, WritesReadablePng) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot on PATH";
  TempDir dir;
  auto png = dir.path / "fis.png";
  fss::plot_fuzzy_system(fss::FuzzySystem::paper(), png, 64);
  ASSERT_TRUE(std::filesystem::exists(png));
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1400);
  EXPECT_EQ(img.rows, 900);
  // A system with points that fire no rule plots too (they are marked).
  fss::plot_fuzzy_system(fss::FuzzySystem::load(kData / "gaps.fll"), dir.path / "gaps.png", 32);
  EXPECT_FALSE(cv::imread((dir.path / "gaps.png").string()).empty());
  std::filesystem::remove(dir.path / "gaps.png");
  // Only the PNG is left in the folder: no temporary files beside it.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path),
                          std::filesystem::directory_iterator()),
            1);
}

// Shipped systems by name (fis = "paper", "paper-minmax", ...): each is compiled into the
// library, is the file in fis/ exactly, and keeps the exact ends (lit where every feature
// says fully lit, umbra where visibility and the visibility-like features say nothing seen).
TEST(FuzzyShipped, EveryShippedSystemByNameIsItsFileAndKeepsTheEnds) {
  const auto names = fss::FuzzySystem::shipped_names();
  ASSERT_GE(names.size(), 4u);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const auto fis = fss::FuzzySystem::shipped(name);
    const auto file = fss::FuzzySystem::load(std::string(FSS_SOURCE_DIR) + "/fis/" + name + ".fll");
    EXPECT_EQ(fis.to_fll(), file.to_fll());
    for (int j = 0; j <= 16; ++j) {
      std::vector<double> lit, umbra;
      for (std::size_t f : fis.features()) {
        const std::string_view feature = fss::features()[f].name;
        const bool visibility_like = feature.find("visibility") != std::string_view::npos;
        lit.push_back(visibility_like ? 1.0 : j / 16.0);
        umbra.push_back(visibility_like ? 0.0 : j / 16.0);
      }
      EXPECT_EQ(fis.evaluate(lit), 0.0);
      EXPECT_EQ(fis.evaluate(umbra), 1.0);
    }
  }
  EXPECT_THROW(fss::FuzzySystem::shipped("papr"), fss::InputError);
}

TEST(FuzzyShipped, SceneNamesAShippedSystemOrAFile) {
  auto options = [](const std::string& value) {
    const fss::Scene s = fss::parse_scene("[render]\nfis = \"" + value + "\"\n[[light]]\n",
                                          "scene.toml", FSS_SOURCE_DIR);
    return fss::FuzzyTechniqueOptions::read(s.render.technique_options);
  };
  EXPECT_EQ(options("paper-minmax").shipped, "paper-minmax");
  EXPECT_TRUE(options("paper-minmax").fis.empty());
  EXPECT_TRUE(options("fis/paper-minmax.fll").shipped.empty());
  try {
    options("papr");
    ADD_FAILURE() << "no error";
  } catch (const fss::InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("scene.toml:2:7: render.fis:", 0), 0u) << msg;
    EXPECT_NE(msg.find("paper-minmax"), std::string::npos) << msg;
  }
}
