// Claims about the feature registry (include/fss/features.h) and fuzzy systems that bind their
// inputs to it by name: loading, N-D evaluation and tables, and rendering a three-input system.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "fss/error.h"
#include "fss/features.h"
#include "fss/fuzzy.h"
#include "fss/lights.h"
#include "fss/renderer.h"
#include "test_util.h"

namespace {

using fss::FuzzySystem;

std::string input_error_of(const std::string& text, const std::string& name) {
  try {
    FuzzySystem::parse(text, "fll", name);
  } catch (const fss::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << name;
  return {};
}

// kThreeInputFll with its input blocks in another order: distance_spread, visibility, distance.
std::string reordered_three_input_fll() {
  std::string text = fss::test::kThreeInputFll;
  auto block = [&](const std::string& var) {
    auto a = text.find("InputVariable: " + var + "\n");
    auto b = text.find("\nInputVariable: ", a + 1);
    if (b == std::string::npos) b = text.find("\nOutputVariable: ", a + 1);
    return text.substr(a, b + 1 - a);
  };
  std::string v = block("visibility"), d = block("distance"), s = block("distance_spread");
  auto head = text.substr(0, text.find("InputVariable: "));
  auto tail = text.substr(text.find("OutputVariable: "));
  return head + s + v + d + tail;
}

}  // namespace

TEST(FeatureRegistry, NamesAreUniqueVisibilityFirstAndEveryEntryComplete) {
  const auto& all = fss::features();
  ASSERT_GE(all.size(), 3u);
  EXPECT_EQ(all[0].name, "visibility");  // the normalisation axis (docs/fuzzy-system.md)
  EXPECT_EQ(all[1].name, "distance");
  std::set<std::string_view> names;
  for (const auto& f : all) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name << " twice";
    EXPECT_FALSE(f.meaning.empty()) << f.name;
    EXPECT_NE(f.glsl.find("return"), std::string_view::npos) << f.name;
    EXPECT_EQ(fss::find_feature(f.name), static_cast<std::size_t>(&f - all.data()));
  }
  EXPECT_FALSE(fss::find_feature("colour"));
  EXPECT_EQ(fss::feature_names().rfind("visibility, distance, distance_spread", 0), 0u)
      << fss::feature_names();
}

TEST(FeatureRegistry, GeneratedGlslDefinesOnlyTheNamedFeaturesInOrder) {
  const std::string two = fss::features_glsl({0, 1});
  EXPECT_NE(two.find("#define FSS_FUZZY_DIMENSIONS 2"), std::string::npos) << two;
  EXPECT_NE(two.find("return FSS_FUZZY_VEC(fss_feature_visibility(P, N, a), "
                     "fss_feature_distance(P, N, a))"),
            std::string::npos)
      << two;
  EXPECT_EQ(two.find("distance_spread"), std::string::npos) << two;
  const std::string three = fss::features_glsl({0, 1, 2});
  EXPECT_NE(three.find("#define FSS_FUZZY_VEC vec3"), std::string::npos) << three;
  EXPECT_NE(three.find("float fss_feature_distance_spread("), std::string::npos) << three;
}

// An input that names no feature is bad input naming the file, the variable and the known
// features (tests/data/fuzzy/three_inputs.fll has an input "colour").
TEST(FuzzyFeatures, UnknownInputNameListsTheKnownFeatures) {
  const auto file = std::filesystem::path(FSS_SOURCE_DIR) / "tests/data/fuzzy/three_inputs.fll";
  std::string msg;
  try {
    FuzzySystem::load(file);
  } catch (const fss::InputError& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg, file.string() + ": input variable 'colour' names no feature; known features: " +
                     fss::feature_names());
}

TEST(FuzzyFeatures, CountDuplicatesAndMissingVisibilityAreInputErrors) {
  std::string text = fss::test::kThreeInputFll;
  const std::string extra = "InputVariable: colour\n  range: 0 1\n  term: red Triangle 0 0 1\n";
  std::string four = text;
  four.insert(four.find("OutputVariable:"), extra);
  EXPECT_NE(input_error_of(four, "four.fll")
                .find("four.fll: expected 2 to 3 input variables, each named after a feature"),
            std::string::npos);

  // Without rules: the names are checked before fuzzylite's readiness.
  auto minimal = [](const std::string& a, const std::string& b) {
    return "Engine: m\nInputVariable: " + a + "\n  range: 0 1\n  term: t Ramp 1 0\nInputVariable: " +
           b + "\n  range: 0 1\n  term: t Ramp 1 0\nOutputVariable: shadow\n  range: 0 1\n  term: "
           "lit Triangle 0 0 1\n";
  };
  EXPECT_EQ(input_error_of(minimal("visibility", "visibility"), "twice.fll"),
            "twice.fll: input variable 'visibility' appears twice");
  EXPECT_EQ(input_error_of(minimal("distance", "distance_spread"), "novis.fll"),
            "novis.fll: needs an input variable named 'visibility' (the shadow is normalised "
            "along it)");
}

// Axes follow the registry, not the file: a file listing distance_spread first evaluates and
// bakes the same, and reports its inputs in registry order.
TEST(FuzzyFeatures, AxesFollowTheRegistryWhateverTheFileOrder) {
  auto a = FuzzySystem::parse(fss::test::kThreeInputFll, "fll", "three.fll");
  auto b = FuzzySystem::parse(reordered_three_input_fll(), "fll", "reordered.fll");
  ASSERT_EQ(a.dimensions(), 3);
  ASSERT_EQ(b.dimensions(), 3);
  EXPECT_EQ(b.features(), (std::vector<std::size_t>{0, 1, 2}));
  auto in = b.inputs();
  ASSERT_EQ(in.size(), 3u);
  EXPECT_EQ(in[0].name, "visibility");
  EXPECT_EQ(in[2].name, "distance_spread");
  EXPECT_EQ(a.bake(9), b.bake(9));
}

// Three inputs: exact ends on a grid of the other two, a 3D table equal to evaluate at its
// nodes, the lookup reproducing the nodes and lying between them, and a real third axis.
TEST(FuzzyFeatures, ThreeInputSystemEvaluatesAndBakes) {
  auto fis = FuzzySystem::parse(fss::test::kThreeInputFll, "fll", "three.fll");
  for (int j = 0; j <= 8; ++j)
    for (int k = 0; k <= 8; ++k) {
      const double lit[] = {1.0, j / 8.0, k / 8.0}, umbra[] = {0.0, j / 8.0, k / 8.0};
      EXPECT_EQ(fis.evaluate(lit), 0.0) << j << " " << k;
      EXPECT_EQ(fis.evaluate(umbra), 1.0) << j << " " << k;
    }
  const int size = 9;
  auto table = fis.bake(size);
  ASSERT_EQ(table.size(), 9u * 9u * 9u);
  for (int k = 0; k < size; ++k)
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        const double x[] = {i / 8.0, j / 8.0, k / 8.0};
        const float want = static_cast<float>(fis.evaluate(x));
        ASSERT_EQ(table[(static_cast<std::size_t>(k) * size + j) * size + i], want) << i << j << k;
        EXPECT_NEAR(FuzzySystem::sample_table(table, size, x), want, 1e-7);
      }
  // Half-way between nodes the lookup is the mean of the two neighbours along that axis.
  const double mid[] = {0.5, 0.5, 1.0 / 16.0}, lo[] = {0.5, 0.5, 0.0}, hi[] = {0.5, 0.5, 1.0 / 8.0};
  EXPECT_NEAR(FuzzySystem::sample_table(table, size, mid),
              0.5 * (FuzzySystem::sample_table(table, size, lo) + FuzzySystem::sample_table(table, size, hi)),
              1e-7);
  // The spread lightens a partly visible point near its occluder.
  const double narrow[] = {0.5, 0.0, 0.0}, wide[] = {0.5, 0.0, 1.0};
  EXPECT_GT(fis.evaluate(narrow), fis.evaluate(wide) + 0.1);
  // The two-value shorthands refuse a three-input system.
  EXPECT_THROW(fis.evaluate(0.5, 0.5), std::invalid_argument);
}

namespace {
fss::Scene scene_with_system(const fss::test::TempDir& dir, const std::string& fll_text, int size) {
  const auto file = dir / "system.fll";
  std::ofstream(file) << fll_text;
  fss::Scene s = fss::test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  s.render.technique_options.set("fis", file.string());
  return s;
}

// The invariants on the GPU: m = n gives exactly no shadow, m = 0 exactly full shadow. Returns
// how many pixels are at either end (a failure is reported per wrong pixel, at most 5).
int exact_ends(const fss::Frame& f) {
  int ends = 0, wrong = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    if (!f.mask[i] || (f.visibility[i] != 1.0f && f.visibility[i] != 0.0f)) continue;
    ++ends;
    const float want = f.visibility[i] == 1.0f ? 0.0f : 1.0f;
    if (f.shadow[i] != want && wrong++ < 5)
      ADD_FAILURE() << "pixel " << i << ": visibility " << f.visibility[i] << ", shadow " << f.shadow[i];
  }
  EXPECT_EQ(wrong, 0);
  return ends;
}
}  // namespace

// A bake of size^inputs entries is bounded (2^24): fis_table_size 4000 on a three-input system
// (64 G evaluations) is refused when the technique is prepared, naming the key and the most
// per side.
TEST(FuzzyFeatures, BakedTableBeyondTheLimitIsRefused) {
  fss::test::gl_context();
  fss::test::TempDir dir("fss_features");
  fss::Scene s = scene_with_system(dir, fss::test::kThreeInputFll, 16);
  s.render.technique_options.set("fis_table_size", std::int64_t{4000});
  try {
    fss::Renderer r(s);
    ADD_FAILURE() << "a 4000^3 table was accepted";
  } catch (const fss::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("fis_table_size 4000: a 3-input system bakes 4000^3 entries"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at most 256 per side"), std::string::npos) << msg;
  }
}

// The paper's system with a third input that no rule reads: the GPU's 3D lookup at the AOVs'
// visibility and distance equals the CPU's (the table is constant along the third axis), so
// the axes and the generated GLSL line up; the ends stay exact.
TEST(FuzzyFeatures, ThreeInputPaperSystemRendersAsItsTable) {
  fss::test::gl_context();
  fss::test::TempDir dir("fss_features");
  std::string text = fss::test::slurp(std::filesystem::path(FSS_SOURCE_DIR) / "fis/paper.fll");
  text.insert(text.find("OutputVariable:"),
              "InputVariable: distance_spread\n  enabled: true\n  range: 0.000 1.000\n"
              "  lock-range: true\n  term: any Rectangle 0.000 1.000\n");
  fss::Scene s = scene_with_system(dir, text, 64);
  fss::Frame f = fss::Renderer(s).render();
  auto fis = FuzzySystem::load(dir / "system.fll");
  ASSERT_EQ(fis.dimensions(), 3);
  const int size = fss::FuzzyTechniqueOptions::default_table_size(3);
  auto table = fis.bake(size);
  double worst = 0.0;
  const int ends = exact_ends(f);
  int penumbra = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    if (!f.mask[i]) continue;
    const double x[] = {f.visibility[i], f.distance[i], 0.5};
    worst = std::max(worst, std::abs(f.shadow[i] - FuzzySystem::sample_table(table, size, x)));
    if (f.shadow[i] > 0.0f && f.shadow[i] < 1.0f) ++penumbra;
  }
  EXPECT_GT(ends, 0);
  EXPECT_GT(penumbra, 20);
  EXPECT_LT(worst, 1e-5);  // float on the GPU against double here
}

// A system whose third input matters renders with exact ends, and every shadow lies between
// the table's values at the pixel's visibility and distance over the third axis's nodes (the
// GPU's distance_spread is some value in [0, 1]); on some penumbra pixels it is not 0.
TEST(FuzzyFeatures, ThreeInputSystemRendersWithExactEnds) {
  fss::test::gl_context();
  fss::test::TempDir dir("fss_features");
  fss::Scene s = scene_with_system(dir, fss::test::kThreeInputFll, 64);
  fss::Frame f = fss::Renderer(s).render();
  auto fis = FuzzySystem::parse(fss::test::kThreeInputFll, "fll", "three.fll");
  const int size = fss::FuzzyTechniqueOptions::default_table_size(3);
  auto table = fis.bake(size);
  const int ends = exact_ends(f);
  int spread = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    if (!f.mask[i]) continue;
    double lo = 1.0, hi = 0.0;
    for (int k = 0; k < size; ++k) {
      const double x[] = {f.visibility[i], f.distance[i], k / (size - 1.0)};
      const double t = FuzzySystem::sample_table(table, size, x);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    ASSERT_GE(f.shadow[i], lo - 1e-5) << i;
    ASSERT_LE(f.shadow[i], hi + 1e-5) << i;
    const double zero[] = {f.visibility[i], f.distance[i], 0.0};
    if (std::abs(f.shadow[i] - FuzzySystem::sample_table(table, size, zero)) > 1e-3) ++spread;
  }
  EXPECT_GT(ends, 0);
  EXPECT_GT(spread, 0);
}

// smooth_visibility's ends are exact on the GPU: fis/smooth-visibility.fll renders
// 1 - smooth_visibility, so a plane point that sees the whole light (every tap of every part
// lit) has no shadow at all and one that sees none of it is fully dark. Which points those are
// is decided here (on the plane, where the sphere does not hide it) by rays to an 8x8 grid
// over the light grown by half (the filters reach a
// little past the true penumbra: bilinear taps and the 0.5-texel minimum radius); and the
// feature is not the hard count: it has values strictly between the ends.
TEST(FuzzyFeatures, SmoothVisibilityEndsAreExactOnTheSphere) {
  fss::test::gl_context();
  const int size = 64;
  const float light = 0.8f;
  fss::Scene s = fss::test::sphere_over_plane(size, 0.5f, 0.25f, light, 16, "fuzzy");
  // The light off to the side, so that the umbra is not hidden under the sphere in this
  // top-down view.
  const glm::vec3 lc(1.2f, 2.0f, 0.0f);
  s.lights[0].center = lc;
  s.render.technique_options.set(
      "fis", (std::filesystem::path(FSS_SOURCE_DIR) / "fis/smooth-visibility.fll").string());
  fss::Frame f = fss::Renderer(s).render();
  const glm::vec3 centre(0.0f, 0.5f, 0.0f);
  int lit = 0, umbra = 0, between = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * size + x;
      if (!f.mask[i]) continue;
      const glm::vec3 p = fss::test::plane_point(x, y, size);
      if (fss::test::segment_hits_sphere(p, p + glm::vec3(0.0f, 5.0f, 0.0f), centre, 0.25f)) continue;
      int hits = 0;
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const glm::vec3 q = lc + glm::vec3(1.5f * light * ((a + 0.5f) / 8.0f - 0.5f), 0.0f,
                                             1.5f * light * ((b + 0.5f) / 8.0f - 0.5f));
          hits += fss::test::segment_hits_sphere(p, q, centre, 0.25f);
        }
      if (hits == 0) {
        ++lit;
        EXPECT_EQ(f.shadow[i], 0.0f) << "lit pixel " << x << "," << y;
      } else if (hits == 64) {
        ++umbra;
        EXPECT_EQ(f.shadow[i], 1.0f) << "umbra pixel " << x << "," << y;
      }
      if (f.shadow[i] > 0.0f && f.shadow[i] < 1.0f) ++between;
    }
  std::printf("smooth_visibility ends: %d lit, %d umbra, %d between\n", lit, umbra, between);
  EXPECT_GT(lit, 500);
  EXPECT_GT(umbra, 20);
  EXPECT_GT(between, 100);
}

// A sphere point whose tangent plane has the whole light behind it sees none of it: every part
// is exactly blocked (fss_part_behind, LightPart::sub_light_reach), so the shadow is exactly 1
// there, with no taps that could reach lit texels past the silhouette: smooth_visibility (fis
// smooth-visibility.fll renders 1 - smooth_visibility), averaging, and the peers whose one part
// stands for the whole light (PCF, PCSS: the light's bounding ball). Here those points are the
// crescent of the sphere's top facing away from a light low at its side.
TEST(FuzzyFeatures, SmoothVisibilityIsExactlyZeroWhereTheLightIsBehindTheSurface) {
  fss::test::gl_context();
  const int size = 96;
  const float light = 0.4f, radius = 0.25f;
  for (const char* technique : {"fuzzy", "sampled", "pcf", "pcss"}) {
    SCOPED_TRACE(technique);
    fss::Scene s = fss::test::sphere_over_plane(size, 0.5f, radius, light, 4, technique, 0.4f);
    const glm::vec3 lc(1.2f, 0.9f, 0.0f);
    s.lights[0].center = lc;
    if (std::string(technique) == "fuzzy")
      s.render.technique_options.set(
          "fis", (std::filesystem::path(FSS_SOURCE_DIR) / "fis/smooth-visibility.fll").string());
    fss::Frame f = fss::Renderer(s).render();
    const glm::vec3 centre(0.0f, 0.5f, 0.0f);
    const float ball = 0.5f * std::sqrt(2.0f) * light;  // holds the whole square light
    int behind = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const glm::vec3 q = fss::test::plane_point(x, y, size, 0.4f);
        const float r2 = q.x * q.x + q.z * q.z;
        if (r2 > 0.9f * radius * radius) continue;  // off the rim, where pixels mix
        const glm::vec3 P(q.x, centre.y + std::sqrt(radius * radius - r2), q.z);
        const glm::vec3 N = (P - centre) / radius;
        if (glm::dot(N, lc - P) > -ball - 0.01f) continue;
        ++behind;
        const std::size_t i = static_cast<std::size_t>(y) * size + x;
        ASSERT_EQ(f.shadow[i], 1.0f) << "pixel " << x << "," << y;
      }
    std::printf("%s: sphere pixels with the light behind them: %d\n", technique, behind);
    EXPECT_GT(behind, 30);
  }
}

// Each part's sub_light_reach is a ball about it that holds its whole cell of the light: the
// cells tile the light, so every point of the light lies within some part's reach, and for a
// Rect light it is the cell's farthest corner (the half diagonal for a centred part). Points
// are 0, Directional parts unknown (negative).
TEST(FuzzyFeatures, EveryPartsReachHoldsItsCell) {
  for (const auto type : {fss::Light::Type::Rect, fss::Light::Type::Disk})
    for (const auto pattern : {fss::Light::Pattern::Grid, fss::Light::Pattern::Jittered})
      for (const int n : {4, 6, 16}) {
        SCOPED_TRACE(::testing::Message() << int(type) << " " << int(pattern) << " " << n);
        fss::Light light;
        light.type = type;
        light.pattern = pattern;
        light.center = glm::vec3(0.3f, 1.5f, -0.2f);
        light.normal = glm::vec3(0.0f, -1.0f, 0.0f);
        light.size = glm::vec2(0.9f, 0.4f);
        light.radius = 0.35f;
        const auto parts = fss::split_light(light, n);
        for (const auto& p : parts) {
          ASSERT_GT(p.sub_light_reach, 0.0f);
          // No wider than the light itself.
          EXPECT_LE(p.sub_light_reach, type == fss::Light::Type::Rect ? glm::length(light.size) : 2.0f * light.radius);
          if (type == fss::Light::Type::Rect && pattern == fss::Light::Pattern::Grid)
            EXPECT_NEAR(p.sub_light_reach, glm::length(p.sub_light_u + p.sub_light_v), 1e-5f);
        }
        for (int j = 0; j < 41; ++j)
          for (int i = 0; i < 41; ++i) {
            const float a = (i + 0.5f) / 41.0f * 2.0f - 1.0f, b = (j + 0.5f) / 41.0f * 2.0f - 1.0f;
            if (type == fss::Light::Type::Disk && a * a + b * b > 1.0f) continue;
            const glm::vec3 q = light.center + (type == fss::Light::Type::Rect
                                                    ? glm::vec3(0.5f * light.size.x * a, 0.0f, 0.5f * light.size.y * b)
                                                    : glm::vec3(light.radius * a, 0.0f, light.radius * b));
            bool held = false;
            for (const auto& p : parts) held = held || glm::length(q - p.position) <= p.sub_light_reach;
            ASSERT_TRUE(held) << i << "," << j;
            // The whole light's ball about its centre (PCF's and PCSS's one part) holds it too.
            ASSERT_LE(glm::length(q - light.center), fss::light_bounding_radius(light) + 1e-6f);
          }
      }
  fss::Light point;
  point.type = fss::Light::Type::Point;
  EXPECT_EQ(fss::split_light(point, 1)[0].sub_light_reach, 0.0f);
  fss::Light sun;
  sun.type = fss::Light::Type::Directional;
  EXPECT_LT(fss::split_light(sun, 4)[0].sub_light_reach, 0.0f);
}

TEST(FuzzyFeatures, EveryPartsOffsetPointsAtItsCellsCentre) {
  // sub_light_offset takes a part to the centre of its cell, where the grid's part sits: a
  // jittered part plus its offset is the grid part of the same cell, and a grid part's offset
  // is zero. For a directional light the offset is where the light comes from per unit
  // distance, against the change of travel direction.
  for (const auto type : {fss::Light::Type::Rect, fss::Light::Type::Disk, fss::Light::Type::Directional})
    for (const int n : {4, 6, 16}) {
      SCOPED_TRACE(::testing::Message() << int(type) << " " << n);
      fss::Light light;
      light.type = type;
      light.center = glm::vec3(0.3f, 1.5f, -0.2f);
      light.normal = glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f));
      light.size = glm::vec2(0.9f, 0.4f);
      light.radius = 0.35f;
      light.angular_diameter_deg = 8.0f;
      const auto grid = fss::split_light(light, n);
      light.pattern = fss::Light::Pattern::Jittered;
      const auto jittered = fss::split_light(light, n);
      ASSERT_EQ(grid.size(), jittered.size());
      double moved = 0.0;
      for (std::size_t k = 0; k < grid.size(); ++k) {
        EXPECT_LT(glm::length(grid[k].sub_light_offset), 1e-6f);
        if (type == fss::Light::Type::Directional) {
          // The source direction (against travel) of the jittered part, moved by its offset,
          // is the grid part's, to first order in the small angles.
          const glm::vec3 src = -jittered[k].direction + jittered[k].sub_light_offset;
          EXPECT_LT(glm::length(glm::normalize(src) + grid[k].direction), 2e-3f) << k;
          moved += glm::length(jittered[k].direction - grid[k].direction);
        } else {
          EXPECT_LT(glm::length(jittered[k].position + jittered[k].sub_light_offset - grid[k].position), 1e-5f) << k;
          moved += glm::length(jittered[k].position - grid[k].position);
        }
      }
      EXPECT_GT(moved, 0.0) << "the jitter moved no part";
    }
}

// smooth_visibility filters a Rect light's part over its cell (LightPart::sub_light_u, _v):
// the cells, each the rectangle of its half axes around its part, tile the light exactly, so
// that the parts' filtered shadows tile the convolution with the whole light. Disk parts carry
// none (their cells are no rectangles) and keep the disk.
TEST(FuzzyFeatures, RectPartsCarryTheCellsThatTileTheLight) {
  for (const int n : {4, 6, 16}) {
    SCOPED_TRACE(n);
    fss::Light light;
    light.type = fss::Light::Type::Rect;
    light.center = glm::vec3(0.3f, 1.5f, -0.2f);
    light.normal = glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f));
    light.size = glm::vec2(0.9f, 0.4f);
    const std::vector<fss::LightPart> parts = fss::split_light(light, n);
    ASSERT_EQ(static_cast<int>(parts.size()), n);
    double area = 0.0;
    for (const auto& p : parts) {
      // The axes lie in the light's plane and are perpendicular.
      EXPECT_NEAR(glm::dot(p.sub_light_u, light.normal), 0.0f, 1e-6f);
      EXPECT_NEAR(glm::dot(p.sub_light_v, light.normal), 0.0f, 1e-6f);
      EXPECT_NEAR(glm::dot(p.sub_light_u, p.sub_light_v), 0.0f, 1e-6f);
      area += 4.0 * glm::length(glm::cross(p.sub_light_u, p.sub_light_v));
    }
    EXPECT_NEAR(area, light.size.x * light.size.y, 1e-5);
    // Every point of a grid over the light lies in exactly one cell.
    glm::vec3 u = glm::normalize(parts[0].sub_light_u), v = glm::normalize(parts[0].sub_light_v);
    for (int j = 0; j < 23; ++j)
      for (int i = 0; i < 37; ++i) {
        const float a = ((i + 0.37f) / 37.0f - 0.5f) * light.size.x;  // off the cells' edges
        const float b = ((j + 0.37f) / 23.0f - 0.5f) * light.size.y;
        const glm::vec3 q = light.center + u * a + v * b;
        int inside = 0;
        for (const auto& p : parts) {
          const glm::vec3 d = q - p.position;
          const float lu = glm::dot(d, p.sub_light_u) / glm::dot(p.sub_light_u, p.sub_light_u);
          const float lv = glm::dot(d, p.sub_light_v) / glm::dot(p.sub_light_v, p.sub_light_v);
          inside += std::abs(lu) <= 1.0f && std::abs(lv) <= 1.0f;
        }
        ASSERT_EQ(inside, 1) << i << "," << j;
      }
  }
  fss::Light disk;
  disk.type = fss::Light::Type::Disk;
  disk.radius = 0.3f;
  for (const auto& p : fss::split_light(disk, 16)) {
    EXPECT_EQ(p.sub_light_u, glm::vec3(0.0f));
    EXPECT_EQ(p.sub_light_v, glm::vec3(0.0f));
  }
}

// Which inputs a system's rules read: the smooth systems' visibility is a placeholder (its one
// term `any` is in no rule), so the renderer need not compute it; the paper's reads both.
TEST(FuzzyFeatures, ReadsSaysWhichInputsTheRulesName) {
  EXPECT_EQ(FuzzySystem::shipped("paper").reads(), (std::vector<bool>{true, true}));
  for (const char* name : {"smooth-16", "smooth-4", "smooth-visibility"})
    EXPECT_EQ(FuzzySystem::shipped(name).reads(), (std::vector<bool>{false, true})) << name;
  // A placeholder feature compiles to the constant 1, its GLSL left out.
  const std::string glsl = fss::features_glsl({0, 3}, {false, true});
  EXPECT_NE(glsl.find("fss_feature_visibility(vec3 P, vec3 N, FssAccum a) { return 1.0;"),
            std::string::npos) << glsl;
  EXPECT_EQ(glsl.find("fss_accum_end"), std::string::npos) << glsl;
}

// fis_aov for the default system, which reads smooth_visibility only: "system" (the default)
// leaves out the per-part accumulator and takes its AOVs from the filter (exactly 1 and 0 at
// the ends, with the shadow), "paper" runs it for m / n. The shadow is the same either way:
// the table does not change along the placeholder axis.
TEST(FuzzyFeatures, DefaultSystemsAovsComeFromTheFilterUnlessThePapersAreAsked) {
  fss::test::gl_context();
  const int size = 64;
  fss::Scene s = fss::test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  s.lights[0].center = {1.2f, 2.0f, 0.0f};
  const fss::Frame own = fss::Renderer(s).render();
  s.render.technique_options.set("fis_aov", "paper");
  const fss::Frame paper = fss::Renderer(s).render();
  int lit = 0, umbra = 0, differ = 0;
  float largest = 0.0f;
  for (std::size_t i = 0; i < own.shadow.size(); ++i) {
    if (!own.mask[i]) continue;
    largest = std::max(largest, std::abs(own.shadow[i] - paper.shadow[i]));
    if (own.shadow[i] == 0.0f) {
      ++lit;
      EXPECT_EQ(own.visibility[i], 1.0f) << i;
      EXPECT_EQ(own.distance[i], 1.0f) << i;  // no blocked part
    }
    if (own.shadow[i] == 1.0f) {
      ++umbra;
      EXPECT_EQ(own.visibility[i], 0.0f) << i;
    }
    // Between the ends the filtered visibility is what the shadow is made of: the smooth
    // systems are close to the identity shadow = 1 - smooth_visibility (docs/fuzzy-system.md).
    if (own.shadow[i] > 0.0f && own.shadow[i] < 1.0f)
      EXPECT_NEAR(own.visibility[i], 1.0f - own.shadow[i], 0.05f) << i;
    differ += own.visibility[i] != paper.visibility[i];
  }
  EXPECT_LE(largest, 1e-6f);
  EXPECT_GT(lit, 500);
  EXPECT_GT(umbra, 20);
  EXPECT_GT(differ, 100);  // m / n steps where the filter does not
}
