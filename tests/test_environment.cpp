// Light estimation from HDR panoramas: the pixel <-> direction mapping, median cut, a synthetic
// sun of known direction and size, the [environment] table, the real Blender HDRIs (skipped
// when data/ is absent), views out of a panorama and bad input.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/scene.h"

namespace fs = std::filesystem;

namespace {

constexpr float kPi = 3.14159265358979323846f;

using TempDir = fss::test::TempDir;

glm::vec3 from_angles(float azimuth_deg, float elevation_deg) {
  const float a = glm::radians(azimuth_deg), e = glm::radians(elevation_deg);
  return {std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a)};
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

// A dim sky (0.5 above the horizon, 0.15 below) with a sun disk of the given direction and
// angular diameter and radiance, each pixel supersampled 4x4 so the disk's edge is antialiased.
fss::EnvironmentMap synthetic_sun(int width, const glm::vec3& sun, float diameter_deg,
                                  float radiance) {
  fss::EnvironmentMap env;
  env.width = width;
  env.height = width / 2;
  env.pixels.resize(static_cast<std::size_t>(env.width) * env.height);
  const float cos_r = std::cos(glm::radians(0.5f * diameter_deg));
  for (int y = 0; y < env.height; ++y)
    for (int x = 0; x < env.width; ++x) {
      const glm::vec3 d = fss::equirect_direction({x + 0.5f, y + 0.5f}, env.width, env.height);
      glm::vec3 c = d.y > 0.0f ? glm::vec3(0.4f, 0.5f, 0.7f) : glm::vec3(0.15f);
      if (glm::dot(d, sun) > std::cos(glm::radians(0.5f * diameter_deg + 1.0f))) {
        int inside = 0;
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < 4; ++i)
            inside += glm::dot(fss::equirect_direction({x + (i + 0.5f) / 4, y + (j + 0.5f) / 4},
                                                       env.width, env.height),
                               sun) >= cos_r;
        c = glm::mix(c, glm::vec3(radiance, radiance * 0.95f, radiance * 0.85f), inside / 16.0f);
      }
      env.pixels[static_cast<std::size_t>(y) * env.width + x] = c;
    }
  return env;
}

}  // namespace

TEST(Equirect, KnownPixelsAndAxes) {
  const int W = 1024, H = 512;
  // Centre column looks along +x, three quarters along +z, the top row straight up.
  EXPECT_NEAR(glm::length(fss::equirect_direction({512.0f, 256.0f}, W, H) - glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(fss::equirect_direction({768.0f, 256.0f}, W, H) - glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(fss::equirect_direction({256.0f, 256.0f}, W, H) - glm::vec3(0, 0, -1)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(fss::equirect_direction({0.0f, 256.0f}, W, H) - glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(fss::equirect_direction({100.0f, 0.0f}, W, H).y, 1.0f, 1e-6f);
  EXPECT_NEAR(fss::equirect_direction({100.0f, 512.0f}, W, H).y, -1.0f, 1e-6f);
}

TEST(Equirect, PixelDirectionRoundTrips) {
  const int W = 2048, H = 1024;
  float worst = 0.0f;
  for (int y = 1; y < H; y += 37)
    for (int x = 0; x < W; x += 53) {
      const glm::vec2 p(x + 0.25f, y + 0.75f);
      const glm::vec2 q = fss::equirect_pixel(fss::equirect_direction(p, W, H), W, H);
      worst = std::max(worst, glm::length(p - q));
    }
  EXPECT_LT(worst, 1e-3f) << "pixels";  // float round off at 2048 columns
}

TEST(MedianCut, RegionsTileThePanoramaWithEqualEnergy) {
  // A smooth sky brighter towards a point: cuts at pixel steps barely change the energies.
  fss::EnvironmentMap env;
  env.width = 512;
  env.height = 256;
  const glm::vec3 bright = from_angles(30.0f, 40.0f);
  for (int y = 0; y < env.height; ++y)
    for (int x = 0; x < env.width; ++x) {
      const glm::vec3 d = fss::equirect_direction({x + 0.5f, y + 0.5f}, env.width, env.height);
      env.pixels.push_back(glm::vec3(0.2f + std::exp(4.0f * glm::dot(d, bright))));
    }
  const auto regions = fss::median_cut(env, 6);
  ASSERT_EQ(regions.size(), 64u);
  long area = 0;
  double total = 0.0, omega = 0.0, lo = 1e30, hi = 0.0;
  for (const auto& r : regions) {
    area += static_cast<long>(r.x1 - r.x0) * (r.y1 - r.y0);
    total += r.energy;
    omega += r.solid_angle;
    lo = std::min(lo, r.energy);
    hi = std::max(hi, r.energy);
  }
  EXPECT_EQ(area, 512L * 256L);
  EXPECT_NEAR(omega, 4.0 * kPi, 1e-6);
  EXPECT_GT(lo, 0.9 * total / 64) << "smallest region energy";
  EXPECT_LT(hi, 1.1 * total / 64) << "largest region energy";
  // The bright side is cut finer: the region around the peak is the smallest.
  std::size_t smallest = 0;
  for (std::size_t i = 1; i < regions.size(); ++i)
    if (regions[i].solid_angle < regions[smallest].solid_angle) smallest = i;
  EXPECT_LT(angle_deg(fss::equirect_direction(regions[smallest].centroid, 512, 256), bright), 15.0f);
}

// Item 6: a synthetic panorama with a known sun disk gives its direction within 1 degree and
// its angular size within 20%.
struct SunCase { float azimuth, elevation, diameter; };
class SyntheticSun : public ::testing::TestWithParam<SunCase> {};

TEST_P(SyntheticSun, DirectionWithinOneDegreeSizeWithinTwentyPercent) {
  const SunCase c = GetParam();
  const glm::vec3 sun = from_angles(c.azimuth, c.elevation);
  const fss::EnvironmentMap env = synthetic_sun(1024, sun, c.diameter, 5000.0f);
  const fss::LightEstimate est = fss::estimate_lights(env, {});
  ASSERT_EQ(est.lights.size(), 1u);
  const auto& l = est.lights[0];
  const float dir_err = angle_deg(l.direction, sun);
  const float size_err = std::abs(l.angular_diameter_deg - c.diameter) / c.diameter;
  std::printf("  sun az %.0f el %.0f d %.1f deg: direction error %.3f deg, size %.3f deg (%.1f%%), "
              "ambient %.3f, %d regions\n", c.azimuth, c.elevation, c.diameter, dir_err,
              l.angular_diameter_deg, 100.0f * size_err, est.ambient, l.regions);
  RecordProperty("direction_error_deg", std::to_string(dir_err));
  RecordProperty("size_error_percent", std::to_string(100.0f * size_err));
  EXPECT_LT(dir_err, 1.0f);
  EXPECT_LT(size_err, 0.2f);
  // The pixel it reports is where the sun is in the panorama.
  EXPECT_LT(angle_deg(fss::equirect_direction(l.pixel, env.width, env.height), sun), 1.0f);
  // The sun dominates the light on the ground; the sky is the ambient rest.
  EXPECT_GT(est.ambient, 0.0f);
  EXPECT_LT(est.ambient, 0.5f);
  EXPECT_GT(l.color.r, l.color.b);  // a warm sun
}

INSTANTIATE_TEST_SUITE_P(Cases, SyntheticSun,
                         ::testing::Values(SunCase{40.0f, 35.0f, 5.0f}, SunCase{-120.0f, 10.0f, 4.0f},
                                           SunCase{179.0f, 60.0f, 8.0f},  // across the seam
                                           SunCase{0.0f, 80.0f, 6.0f}));  // near the zenith

TEST(LightEstimate, RotationTurnsTheLightAboutY) {
  const glm::vec3 sun = from_angles(20.0f, 30.0f);
  const fss::EnvironmentMap env = synthetic_sun(512, sun, 8.0f, 2000.0f);
  fss::LightEstimateOptions o;
  o.rotation_deg = 90.0f;  // counter-clockwise seen from above: +x goes to -z
  const auto est = fss::estimate_lights(env, o);
  ASSERT_FALSE(est.lights.empty());
  EXPECT_LT(angle_deg(est.lights[0].direction, from_angles(20.0f - 90.0f, 30.0f)), 1.5f);
}

TEST(LightEstimate, TwoSunsStrongestFirst) {
  fss::EnvironmentMap env = synthetic_sun(1024, from_angles(-60.0f, 45.0f), 6.0f, 1000.0f);
  const fss::EnvironmentMap other = synthetic_sun(1024, from_angles(90.0f, 20.0f), 6.0f, 3000.0f);
  for (std::size_t i = 0; i < env.pixels.size(); ++i)
    env.pixels[i] = glm::max(env.pixels[i], other.pixels[i]);
  fss::LightEstimateOptions o;
  o.count = 2;
  const auto est = fss::estimate_lights(env, o);
  ASSERT_EQ(est.lights.size(), 2u);
  EXPECT_LT(angle_deg(est.lights[0].direction, from_angles(90.0f, 20.0f)), 1.0f);
  EXPECT_LT(angle_deg(est.lights[1].direction, from_angles(-60.0f, 45.0f)), 1.0f);
  // Only one asked for: the second sun's light goes to the ambient term.
  o.count = 1;
  EXPECT_GT(fss::estimate_lights(env, o).ambient, est.ambient);
}

TEST(LightEstimate, TomlIsASceneFragmentWithPixels) {
  const glm::vec3 sun = from_angles(40.0f, 35.0f);
  const auto est = fss::estimate_lights(synthetic_sun(512, sun, 8.0f, 2000.0f), {});
  const std::string text = fss::estimate_to_toml(est, "synthetic", 9);
  const fss::Scene s = fss::parse_scene(text, "lights.toml", {});
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, fss::Light::Type::Directional);
  EXPECT_EQ(s.lights[0].parts, 9);
  ASSERT_TRUE(s.lights[0].pixel.has_value());
  EXPECT_NEAR(s.lights[0].pixel->x, est.lights[0].pixel.x, 0.01f);
  EXPECT_LT(angle_deg(-s.lights[0].normal, sun), 1.0f);
  EXPECT_NE(text.find("ambient = "), std::string::npos);
}

TEST(EnvironmentView, LooksUpTheRightDirection) {
  // Colour encodes the direction: r = (x+1)/2 etc. The centre of a view along d shows d.
  fss::EnvironmentMap env;
  env.width = 512;
  env.height = 256;
  for (int y = 0; y < env.height; ++y)
    for (int x = 0; x < env.width; ++x)
      env.pixels.push_back(0.5f * (fss::equirect_direction({x + 0.5f, y + 0.5f}, 512, 256) + 1.0f));
  fss::Camera cam;
  cam.position = {0, 0, 0};
  for (const glm::vec3 d : {glm::vec3(1, 0, 0), glm::vec3(0, 0, 1), glm::normalize(glm::vec3(-1, 0.5f, -1))}) {
    cam.target = d;
    const auto rgb = fss::environment_view(env, cam, 33, 33, 0.0f, 0.0f);
    const std::uint8_t* c = rgb.data() + (16 * 33 + 16) * 3;
    auto lin = [](std::uint8_t v) {
      float s = v / 255.0f;
      return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
    };
    const glm::vec3 seen(2.0f * lin(c[0]) - 1.0f, 2.0f * lin(c[1]) - 1.0f, 2.0f * lin(c[2]) - 1.0f);
    EXPECT_LT(glm::length(seen - d), 0.03f) << d.x << " " << d.y << " " << d.z;
  }
}

TEST(EnvironmentScene, TableParsesAndResolvesToLights) {
  TempDir dir;
  const auto env = synthetic_sun(256, from_angles(40.0f, 35.0f), 10.0f, 1000.0f);
  cv::Mat m(env.height, env.width, CV_32FC3);
  for (int y = 0; y < env.height; ++y)
    for (int x = 0; x < env.width; ++x) {
      const glm::vec3& c = env.at(x, y);
      m.at<cv::Vec3f>(y, x) = cv::Vec3f(c.b, c.g, c.r);
    }
  ASSERT_TRUE(cv::imwrite((dir.path() / "sky.hdr").string(), m));
  fss::Scene s = fss::parse_scene(R"(
[render]
width = 64
height = 48
[environment]
image = "sky.hdr"
count = 2
samples = 4
exposure = -1.0
background = true
)", "scene.toml", dir.path());
  EXPECT_TRUE(s.lights.empty());
  EXPECT_EQ(s.environment.count, 2);
  const fss::PreparedScene p = fss::prepare_scene_with_environment(s);
  ASSERT_EQ(p.scene.lights.size(), 1u);  // one sun in the sky
  EXPECT_EQ(p.scene.lights[0].parts, 4);
  EXPECT_LT(angle_deg(-p.scene.lights[0].normal, from_angles(40.0f, 35.0f)), 1.5f);
  EXPECT_LT(p.scene.render.ambient, 0.5f);
  EXPECT_EQ(p.background.pixels.size(), 64u * 48u * 3u);
  EXPECT_TRUE(s.lights.empty());  // the configuration itself is left as the file says
  // The core alone cannot read a panorama: it says which key needs the AR layer.
  try {
    fss::prepare_scene(s);
    ADD_FAILURE() << "no error without the AR layer's environment step";
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("environment.image"), std::string::npos) << e.what();
  }
}

TEST(EnvironmentScene, BadTablesNameFileLineAndKey) {
  TempDir dir;
  auto fails_with = [&](const std::string& text, const std::string& what) {
    try {
      fss::parse_scene(text, "scene.toml", dir.path());
      ADD_FAILURE() << "no error for: " << text;
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails_with("[environment]\ncount = 2\n", "environment.image");
  fails_with("[environment]\nimage = \"nope.exr\"\n", "file not found");
  fails_with("[environment]\nimage = \"x.exr\"\nbogus = 1\n", "unknown key 'bogus'");
}

TEST(EnvironmentLoad, BadFilesAreInputErrorsNamingTheFile) {
  TempDir dir;
  auto expect_error = [](const fs::path& p, const std::string& what) {
    try {
      fss::load_environment(p);
      ADD_FAILURE() << "no error for " << p;
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error(dir.path() / "missing.exr", "not found");
  {
    std::ofstream(dir.path() / "corrupt.exr") << "this is not an OpenEXR file";
  }
  expect_error(dir.path() / "corrupt.exr", "cannot read");
  cv::Mat square(64, 64, CV_32FC3, cv::Scalar(1, 1, 1));
  ASSERT_TRUE(cv::imwrite((dir.path() / "square.hdr").string(), square));
  expect_error(dir.path() / "square.hdr", "twice as wide");
}

// The Blender studio-light worlds (Debian blender-data), when scripts/setup.sh fetched them.
TEST(RealHdri, EveryWorldGivesALightAboveTheHorizon) {
  const fs::path dir = fs::path(FSS_SOURCE_DIR) / "data" / "hdri";
  if (!fs::exists(dir / "courtyard.exr")) GTEST_SKIP() << "data/hdri missing (scripts/setup.sh)";
  for (const char* name : {"city", "courtyard", "forest", "interior", "night", "studio",
                           "sunrise", "sunset"}) {
    const fs::path p = dir / (std::string(name) + ".exr");
    if (!fs::exists(p)) continue;
    const fss::EnvironmentMap env = fss::load_environment(p);
    fss::LightEstimateOptions o;
    o.count = 3;
    const auto est = fss::estimate_lights(env, o);
    ASSERT_FALSE(est.lights.empty()) << name;
    for (const auto& l : est.lights) {
      const float el = glm::degrees(std::asin(l.direction.y));
      std::printf("  %-9s %dx%d: light az %7.2f el %6.2f deg, diameter %6.2f deg, %5.1f%% energy, "
                  "%5.1f%% irradiance, colour [%.2f %.2f %.2f], pixel [%.0f %.0f]\n",
                  name, env.width, env.height,
                  glm::degrees(std::atan2(l.direction.z, l.direction.x)), el,
                  l.angular_diameter_deg, 100 * l.share, 100 * l.irradiance_share, l.color.r,
                  l.color.g, l.color.b, l.pixel.x, l.pixel.y);
      EXPECT_GT(el, 0.0f) << name;
      EXPECT_GT(l.angular_diameter_deg, 0.0f) << name;
    }
    std::printf("  %-9s ambient %.3f\n", name, est.ambient);
    EXPECT_GE(est.ambient, 0.0f);
    EXPECT_LE(est.ambient, 1.0f);
  }
}
