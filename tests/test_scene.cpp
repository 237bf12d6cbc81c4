// Scene files: every key, the defaults, every class of bad input, paths, and build_geometry.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"
#include <unistd.h>

#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/scene.h"

namespace fs = std::filesystem;

namespace {

constexpr float kTol = 1e-6f;

using TempDir = fss::test::TempDir;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A closed box with its corners at (0,0,0) and (1,2,3).
const char* kCubeOff =
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 2 0\n0 2 0\n0 0 3\n1 0 3\n1 2 3\n0 2 3\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";

void expect_vec_near(const glm::vec2& a, const glm::vec2& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
}
void expect_vec_near(const glm::vec3& a, const glm::vec3& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

fss::Scene parse(const std::string& text, const fs::path& dir = {}) {
  return fss::parse_scene(text, "scene.toml", dir);
}

}  // namespace

TEST(SceneParse, EveryKeyParsesToItsValue) {
  TempDir dir;
  write(dir.path() / "cube.off", kCubeOff);
  write(dir.path() / "photo.png", "not really a png; the parser only checks that it exists");
  write(dir.path() / "mine.fll", "Engine: mine\n");
  const std::string text = R"(
[render]
width = 320
height = 200
technique = "hard"
ambient = 0.25
shadow_map_size = 512
fis = "mine.fll"
fis_table_size = 64
bias_slope = 1.5
bias_constant = 3
normal_offset = 0.5
shadow_filter = "nearest"
samples = 9

[camera]
projection = "orthographic"
position = [1.0, 2.0, 3.0]
target = [0.0, 0.5, 0.0]
up = [0.0, 2.0, 0.0]
fov_y = 60.0
half_height = 1.5
near_plane = 0.1
far_plane = 50.0
intrinsics = [500.0, 510.0, 320.0, 240.0]
rvec = [0.1, 0.2, 0.3]
tvec = [0.4, 0.5, 0.6]

[background]
image = "photo.png"
color = [0.1, 0.2, 0.3]

[receiver]
point = [0.0, -0.5, 0.0]
normal = [0.0, 0.0, 2.0]
size = [3.0, 5.0]
enabled = false

[[object]]
mesh = "cube.off"
position = [1.0, 0.0, -1.0]
rotation_deg = [10.0, 20.0, 30.0]
scale = 2.0
fit_height = 0.75
color = [0.9, 0.1, 0.2]
cast_shadows = false

[[object]]
shape = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.3

[[object]]
shape = "box"
size = [0.5, 1.0, 2.0]

[[object]]
shape = "plane"

[[light]]
type = "disk"
center = [0.0, 3.0, 1.0]
normal = [0.0, -3.0, 4.0]
size = [0.2, 0.4]
radius = 0.6
angular_diameter_deg = 1.0
samples = 25
pattern = "jittered"
seed = 7
color = [1.0, 0.9, 0.8]
intensity = 2.5

[[light]]
type = "points"
positions = [[0.0, 2.0, 0.0], [1.0, 2.0, 0.5]]

[[light]]
type = "rect"
[[light]]
type = "point"
[[light]]
type = "directional"
)";
  fss::Scene s = parse(text, dir.path());
  EXPECT_EQ(s.file, fs::path("scene.toml"));

  EXPECT_EQ(s.render.width, 320);
  EXPECT_EQ(s.render.height, 200);
  EXPECT_EQ(s.render.technique, "hard");
  EXPECT_NEAR(s.render.ambient, 0.25f, kTol);
  EXPECT_EQ(s.render.shadow_map_size, 512);
  // Technique keys are kept for the technique, which reads its own.
  const auto fuzzy = fss::FuzzyTechniqueOptions::read(s.render.technique_options);
  EXPECT_TRUE(fs::equivalent(fuzzy.fis, dir.path() / "mine.fll"));
  EXPECT_EQ(fuzzy.table_size, 64);
  EXPECT_NEAR(s.render.bias_slope, 1.5f, kTol);
  EXPECT_NEAR(s.render.bias_constant, 3.0f, kTol);  // an integer is accepted for a float
  EXPECT_NEAR(s.render.normal_offset, 0.5f, kTol);
  EXPECT_EQ(s.render.shadow_filter, "nearest");
  ASSERT_TRUE(s.render.parts.has_value());
  EXPECT_EQ(*s.render.parts, 9);

  EXPECT_EQ(s.camera.projection, fss::Camera::Projection::Orthographic);
  expect_vec_near(s.camera.position, {1, 2, 3}, kTol);
  expect_vec_near(s.camera.target, {0, 0.5f, 0}, kTol);
  expect_vec_near(s.camera.up, {0, 1, 0}, kTol);  // normalised
  EXPECT_NEAR(s.camera.fov_y, 60.0f, kTol);
  EXPECT_NEAR(s.camera.half_height, 1.5f, kTol);
  EXPECT_NEAR(s.camera.near_plane, 0.1f, kTol);
  EXPECT_NEAR(s.camera.far_plane, 50.0f, kTol);
  ASSERT_TRUE(s.camera.intrinsics.has_value());
  EXPECT_NEAR(s.camera.intrinsics->x, 500.0f, kTol);
  EXPECT_NEAR(s.camera.intrinsics->y, 510.0f, kTol);
  EXPECT_NEAR(s.camera.intrinsics->z, 320.0f, kTol);
  EXPECT_NEAR(s.camera.intrinsics->w, 240.0f, kTol);
  expect_vec_near(s.camera.rvec, {0.1f, 0.2f, 0.3f}, kTol);
  expect_vec_near(s.camera.tvec, {0.4f, 0.5f, 0.6f}, kTol);

  EXPECT_TRUE(fs::equivalent(s.background.image, dir.path() / "photo.png"));
  expect_vec_near(s.background.color, {0.1f, 0.2f, 0.3f}, kTol);

  expect_vec_near(s.receiver.point, {0, -0.5f, 0}, kTol);
  expect_vec_near(s.receiver.normal, {0, 0, 1}, kTol);  // normalised
  expect_vec_near(s.receiver.size, {3, 5}, kTol);
  EXPECT_FALSE(s.receiver.enabled);

  ASSERT_EQ(s.objects.size(), 4u);
  const fss::Object& o = s.objects[0];
  EXPECT_EQ(o.shape, fss::Object::Shape::Mesh);
  EXPECT_TRUE(fs::equivalent(o.mesh, dir.path() / "cube.off"));
  expect_vec_near(o.position, {1, 0, -1}, kTol);
  expect_vec_near(o.rotation_deg, {10, 20, 30}, kTol);
  EXPECT_NEAR(o.scale, 2.0f, kTol);
  ASSERT_TRUE(o.fit_height.has_value());
  EXPECT_NEAR(*o.fit_height, 0.75f, kTol);
  expect_vec_near(o.color, {0.9f, 0.1f, 0.2f}, kTol);
  EXPECT_FALSE(o.cast_shadows);
  EXPECT_EQ(s.objects[1].shape, fss::Object::Shape::Sphere);
  expect_vec_near(s.objects[1].center, {0, 1, 0}, kTol);
  EXPECT_NEAR(s.objects[1].radius, 0.3f, kTol);
  EXPECT_EQ(s.objects[2].shape, fss::Object::Shape::Box);
  expect_vec_near(s.objects[2].size, {0.5f, 1, 2}, kTol);
  EXPECT_EQ(s.objects[3].shape, fss::Object::Shape::Plane);

  ASSERT_EQ(s.lights.size(), 5u);
  const fss::Light& l = s.lights[0];
  EXPECT_EQ(l.type, fss::Light::Type::Disk);
  expect_vec_near(l.center, {0, 3, 1}, kTol);
  expect_vec_near(l.normal, {0, -0.6f, 0.8f}, kTol);  // normalised
  expect_vec_near(l.size, {0.2f, 0.4f}, kTol);
  EXPECT_NEAR(l.radius, 0.6f, kTol);
  EXPECT_NEAR(l.angular_diameter_deg, 1.0f, kTol);
  EXPECT_EQ(l.parts, 25);
  EXPECT_EQ(l.pattern, fss::Light::Pattern::Jittered);
  EXPECT_EQ(l.seed, 7u);
  expect_vec_near(l.color, {1, 0.9f, 0.8f}, kTol);
  EXPECT_NEAR(l.intensity, 2.5f, kTol);
  EXPECT_EQ(s.lights[1].type, fss::Light::Type::Points);
  ASSERT_EQ(s.lights[1].positions.size(), 2u);
  expect_vec_near(s.lights[1].positions[1], {1, 2, 0.5f}, kTol);
  EXPECT_EQ(s.lights[2].type, fss::Light::Type::Rect);
  EXPECT_EQ(s.lights[3].type, fss::Light::Type::Point);
  EXPECT_EQ(s.lights[4].type, fss::Light::Type::Directional);
}

TEST(SceneParse, AbsentKeysTakeTheDefaultsOfSceneH) {
  fss::Scene s = parse("[[light]]\n[[object]]\nshape = \"sphere\"\n");
  const fss::RenderOptions r;
  EXPECT_EQ(s.render.width, r.width);
  EXPECT_EQ(s.render.height, r.height);
  EXPECT_EQ(s.render.technique, r.technique);
  EXPECT_EQ(s.render.ambient, r.ambient);
  EXPECT_EQ(s.render.shadow_map_size, r.shadow_map_size);
  EXPECT_TRUE(s.render.technique_options.keys().empty());
  EXPECT_EQ(fss::FuzzyTechniqueOptions::read(s.render.technique_options).table_size,
            fss::FuzzyTechniqueOptions{}.table_size);
  EXPECT_EQ(s.render.bias_slope, r.bias_slope);
  EXPECT_EQ(s.render.bias_constant, r.bias_constant);
  EXPECT_EQ(s.render.normal_offset, r.normal_offset);
  EXPECT_EQ(s.render.shadow_filter, r.shadow_filter);
  EXPECT_FALSE(s.render.parts.has_value());

  const fss::Camera c;
  EXPECT_EQ(s.camera.projection, c.projection);
  EXPECT_EQ(s.camera.position, c.position);
  EXPECT_EQ(s.camera.target, c.target);
  EXPECT_EQ(s.camera.up, c.up);
  EXPECT_EQ(s.camera.fov_y, c.fov_y);
  EXPECT_EQ(s.camera.half_height, c.half_height);
  EXPECT_EQ(s.camera.near_plane, c.near_plane);
  EXPECT_EQ(s.camera.far_plane, c.far_plane);
  EXPECT_FALSE(s.camera.intrinsics.has_value());
  EXPECT_EQ(s.camera.rvec, c.rvec);
  EXPECT_EQ(s.camera.tvec, c.tvec);

  const fss::Background b;
  EXPECT_EQ(s.background.image, b.image);
  EXPECT_EQ(s.background.color, b.color);

  const fss::Receiver rc;
  EXPECT_EQ(s.receiver.point, rc.point);
  EXPECT_EQ(s.receiver.normal, rc.normal);
  EXPECT_EQ(s.receiver.size, rc.size);
  EXPECT_EQ(s.receiver.enabled, rc.enabled);

  ASSERT_EQ(s.objects.size(), 1u);
  const fss::Object o;
  const fss::Object& so = s.objects[0];
  EXPECT_EQ(so.shape, fss::Object::Shape::Sphere);
  EXPECT_EQ(so.center, o.center);
  EXPECT_EQ(so.radius, o.radius);
  EXPECT_EQ(so.size, o.size);
  EXPECT_EQ(so.position, o.position);
  EXPECT_EQ(so.rotation_deg, o.rotation_deg);
  EXPECT_EQ(so.scale, o.scale);
  EXPECT_FALSE(so.fit_height.has_value());
  EXPECT_EQ(so.color, o.color);
  EXPECT_EQ(so.cast_shadows, o.cast_shadows);

  ASSERT_EQ(s.lights.size(), 1u);
  const fss::Light l;
  const fss::Light& sl = s.lights[0];
  EXPECT_EQ(sl.type, l.type);
  EXPECT_EQ(sl.center, l.center);
  EXPECT_EQ(sl.normal, l.normal);
  EXPECT_EQ(sl.size, l.size);
  EXPECT_EQ(sl.radius, l.radius);
  EXPECT_EQ(sl.angular_diameter_deg, l.angular_diameter_deg);
  EXPECT_TRUE(sl.positions.empty());
  EXPECT_EQ(sl.parts, l.parts);
  EXPECT_EQ(sl.pattern, l.pattern);
  EXPECT_EQ(sl.seed, l.seed);
  EXPECT_EQ(sl.color, l.color);
  EXPECT_EQ(sl.intensity, l.intensity);
}

// One bad input: the scene text, the line the message must point at, the key it must name
// and, optionally, more text the message must contain.
struct BadCase {
  const char* what;
  std::string text;
  int line;
  std::string key;
  std::string also = "";
};

TEST(SceneParse, EveryClassOfBadInputThrowsInputErrorNamingFileLineAndKey) {
  TempDir dir;
  write(dir.path() / "cube.off", kCubeOff);
  const std::string L = "[[light]]\n";  // the light every scene needs, on line 1
  const std::vector<BadCase> cases = {
      {"toml syntax", "[[light]]\n[render\nwidth = 3\n", 2, "", ""},
      {"unknown table", L + "[rendr]\nwidth = 3\n", 2, "rendr", "unknown table [rendr]"},
      {"unknown top-level key", "widht = 3\n" + L, 1, "widht", "unknown key 'widht'"},
      {"unknown key in [render]", L + "[render]\nwidht = 3\n", 3, "widht",
       "unknown key 'widht' in [render]"},
      {"unknown key in [camera]", L + "[camera]\nfov = 3\n", 3, "fov", "in [camera]"},
      {"unknown key in [background]", L + "[background]\ncolour = [1, 1, 1]\n", 3, "colour",
       "in [background]"},
      {"unknown key in [receiver]", L + "[receiver]\nnormals = [0, 1, 0]\n", 3, "normals",
       "in [receiver]"},
      {"unknown key in [[object]]", L + "[[object]]\nshape = \"box\"\nrotation = [0, 0, 0]\n", 4,
       "rotation", "in [[object]]"},
      {"unknown key in [[light]]", "[[light]]\n[[light]]\nsampels = 4\n", 3, "light[1]",
       "unknown key 'sampels' in [[light]]"},
      {"[light] instead of [[light]]", "[light]\nsamples = 4\n", 1, "light", "[[light]]"},
      {"wrong type: string for int", L + "[render]\nwidth = \"640\"\n", 3, "render.width",
       "expected a positive integer, got \"640\""},
      {"wrong type: float for int", "[[light]]\nsamples = 16.0\n", 2, "light[0].samples",
       "float"},
      {"wrong type: string for number", L + "[render]\nambient = \"dim\"\n", 3, "render.ambient"},
      {"wrong type: number for string", L + "[render]\ntechnique = 3\n", 3, "render.technique"},
      {"wrong type: int for bool", L + "[receiver]\nenabled = 1\n", 3, "receiver.enabled",
       "true or false"},
      {"wrong type: number for array", L + "[camera]\nposition = 3\n", 3, "camera.position"},
      {"wrong type: [render] = value", "render = 3\n" + L, 1, "render", "table"},
      {"nan", L + "[render]\nambient = nan\n", 3, "render.ambient", "finite"},
      {"inf in an array", L + "[camera]\nposition = [0, inf, 1]\n", 3, "camera.position[1]",
       "finite"},
      {"-inf", "[[light]]\nintensity = -inf\n", 2, "light[0].intensity", "finite"},
      {"width 0", L + "[render]\nwidth = 0\n", 3, "render.width", "positive integer, got 0"},
      {"height -1", L + "[render]\nheight = -1\n", 3, "render.height", "positive"},
      {"shadow_map_size 0", L + "[render]\nshadow_map_size = 0\n", 3, "render.shadow_map_size"},
      {"fis_table_size 0", L + "[render]\nfis_table_size = 0\n", 3, "render.fis_table_size"},
      {"render.samples 0", L + "[render]\nsamples = 0\n", 3, "render.samples"},
      {"light samples -3", "[[light]]\n[[light]]\n[[light]]\nsamples = -3\n", 4,
       "light[2].samples", "expected a positive integer <= 4096, got -3"},
      {"light size", "[[light]]\nsize = [0.5, 0]\n", 2, "light[0].size[1]", "positive"},
      {"light radius", "[[light]]\nradius = 0\n", 2, "light[0].radius", "positive"},
      {"object radius", L + "[[object]]\nshape = \"sphere\"\nradius = -1\n", 4, "object[0].radius"},
      {"object size", L + "[[object]]\nshape = \"box\"\nsize = [1, 0, 1]\n", 4,
       "object[0].size[1]"},
      {"object scale", L + "[[object]]\nshape = \"box\"\nscale = 0\n", 4, "object[0].scale"},
      {"object fit_height", L + "[[object]]\nshape = \"box\"\nfit_height = -2\n", 4,
       "object[0].fit_height"},
      {"receiver size", L + "[receiver]\nsize = [4, -4]\n", 3, "receiver.size[1]"},
      {"fov 0", L + "[camera]\nfov_y = 0\n", 3, "camera.fov_y", "(0, 180)"},
      {"fov 180", L + "[camera]\nfov_y = 180\n", 3, "camera.fov_y", "(0, 180)"},
      {"half_height 0", L + "[camera]\nhalf_height = 0\n", 3, "camera.half_height"},
      {"near_plane 0", L + "[camera]\nnear_plane = 0\n", 3, "camera.near_plane"},
      {"far before near", L + "[camera]\nnear_plane = 1\nfar_plane = 0.5\n", 4, "camera.far_plane"},
      {"intrinsics fx 0", L + "[camera]\nintrinsics = [0, 500, 320, 240]\n", 3,
       "camera.intrinsics"},
      {"ambient 1.5", L + "[render]\nambient = 1.5\n", 3, "render.ambient", "[0, 1]"},
      {"ambient -0.1", L + "[render]\nambient = -0.1\n", 3, "render.ambient", "[0, 1]"},
      {"colour above 1", L + "[[object]]\nshape = \"box\"\ncolor = [1, 2, 0]\n", 4,
       "object[0].color[1]"},
      {"negative light colour", "[[light]]\ncolor = [1, -1, 0]\n", 2, "light[0].color[1]"},
      {"zero receiver normal", L + "[receiver]\nnormal = [0, 0, 0]\n", 3, "receiver.normal",
       "non-zero"},
      {"zero light normal", "[[light]]\nnormal = [0, 0, 0]\n", 2, "light[0].normal", "non-zero"},
      {"zero up", L + "[camera]\nup = [0, 0, 0]\n", 3, "camera.up", "non-zero"},
      {"up parallel to view",
       L + "[camera]\nposition = [0, 2, 0]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\n", 5, "camera.up",
       "parallel"},
      {"position == target", L + "[camera]\nposition = [1, 1, 1]\ntarget = [1, 1, 1]\n", 4,
       "camera.target"},
      {"unknown technique", L + "[render]\ntechnique = \"blurry\"\n", 3, "render.technique",
       "\"blurry\""},
      {"reference rays past the limit", L + "[render]\nreference_samples = 2000000000\n", 3,
       "render.reference_samples", "<= 65536"},
      {"map size past the limit", L + "[render]\nshadow_map_size = 1000000000\n", 3,
       "render.shadow_map_size", "<= 16384"},
      {"parts past the limit", "[[light]]\nparts = 2147483647\n", 2, "light[0].parts", "<= 4096"},
      {"unknown projection", L + "[camera]\nprojection = \"fisheye\"\n", 3, "camera.projection",
       "\"perspective\", \"orthographic\""},
      {"unknown light type", "[[light]]\ntype = \"spot\"\n", 2, "light[0].type", "\"spot\""},
      {"unknown pattern", "[[light]]\npattern = \"random\"\n", 2, "light[0].pattern"},
      {"unknown shape", L + "[[object]]\nshape = \"cone\"\n", 3, "object[0].shape", "\"cone\""},
      {"unknown shadow_filter", L + "[render]\nshadow_filter = \"linear\"\n", 3,
       "render.shadow_filter"},
      {"mesh and shape", L + "[[object]]\nmesh = \"cube.off\"\nshape = \"box\"\n", 4,
       "object[0].shape", "both"},
      {"neither mesh nor shape", L + "[[object]]\nscale = 2\n", 2, "object[0].mesh", "neither"},
      {"missing mesh", L + "[[object]]\nmesh = \"nope.obj\"\n", 3, "object[0].mesh",
       "nope.obj"},
      {"missing image", L + "[background]\nimage = \"nope.jpg\"\n", 3, "background.image",
       "nope.jpg"},
      {"missing fis", L + "[render]\nfis = \"nope.fll\"\n", 3, "render.fis", "nope.fll"},
      // Technique keys are checked by the technique that reads them, still at load time.
      {"pcss taps 65", L + "[render]\npcss_filter_samples = 65\n", 3,
       "render.pcss_filter_samples", "expected a positive integer <= 64, got 65"},
      {"pcf_radius a string", L + "[render]\npcf_radius = \"wide\"\n", 3, "render.pcf_radius",
       "expected a non-negative number, got \"wide\""},
      {"technique key typo", L + "[render]\nwidth = 64\npcf_radus = 3.0\n", 4, "pcf_radus",
       "unknown key 'pcf_radus' in [render]"},
      {"technique key of an array", L + "[render]\npcf_radius = [1, 2]\n", 3, "render.pcf_radius",
       "expected a number, string or boolean"},
      {"points without positions", "[[light]]\n[[light]]\ntype = \"points\"\n", 2,
       "light[1].positions"},
      {"points with empty positions", "[[light]]\ntype = \"points\"\npositions = []\n", 3,
       "light[0].positions"},
      {"no light", "[render]\nwidth = 3\n", 1, "light", "at least one [[light]]"},
      {"array of 2 for 3", L + "[camera]\nposition = [1, 2]\n", 3, "camera.position",
       "an array of 3 numbers"},
      {"array of 3 for 4", L + "[camera]\nintrinsics = [1, 2, 3]\n", 3, "camera.intrinsics",
       "an array of 4 numbers"},
      {"array of 3 for 2", L + "[receiver]\nsize = [1, 2, 3]\n", 3, "receiver.size",
       "an array of 2 numbers"},
      {"point of 2", "[[light]]\ntype = \"points\"\npositions = [[1, 2, 3],\n [1, 2]]\n", 4,
       "light[0].positions[1]", "an array of 3 numbers"},
      {"negative seed", "[[light]]\nseed = -1\n", 2, "light[0].seed", "non-negative integer"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      parse(c.text, dir.path());
      ADD_FAILURE() << "no InputError for: " << c.what;
    } catch (const fss::InputError& e) {
      const std::string msg = e.what();
      const std::string where = "scene.toml:" + std::to_string(c.line) + ":";
      EXPECT_EQ(msg.rfind(where, 0), 0u) << msg;
      EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.also), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
  }
}

TEST(SceneParse, ErrorMessageHasTheDocumentedForm) {
  try {
    parse("[[light]]\n[[light]]\n[[light]]\n    samples = -3\n");
    FAIL() << "no InputError";
  } catch (const fss::InputError& e) {
    // Line and column of the offending value.
    EXPECT_STREQ(e.what(), "scene.toml:4:15: light[2].samples: expected a positive integer <= 4096, got -3");
  }
}

TEST(SceneLoad, RelativePathsResolveAgainstTheSceneFolder) {
  TempDir dir;
  write(dir.path() / "meshes" / "cube.off", kCubeOff);
  write(dir.path() / "photos" / "table.jpg", "x");
  write(dir.path() / "scenes" / "a.toml",
        "[background]\nimage = \"../photos/table.jpg\"\n"
        "[[object]]\nmesh = \"../meshes/cube.off\"\n"
        "[[object]]\nmesh = \"" + (dir.path() / "meshes" / "cube.off").string() + "\"\n"
        "[[light]]\n");
  fss::Scene s = fss::load_scene(dir.path() / "scenes" / "a.toml");
  EXPECT_EQ(s.file, dir.path() / "scenes" / "a.toml");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_TRUE(fs::equivalent(s.objects[0].mesh, dir.path() / "meshes" / "cube.off"));
  EXPECT_TRUE(fs::equivalent(s.objects[1].mesh, dir.path() / "meshes" / "cube.off"));
  EXPECT_TRUE(fs::equivalent(s.background.image, dir.path() / "photos" / "table.jpg"));
  // A missing file named relative to the scene is reported with the resolved path.
  write(dir.path() / "scenes" / "b.toml", "[[light]]\n[[object]]\nmesh = \"cube.off\"\n");
  try {
    fss::load_scene(dir.path() / "scenes" / "b.toml");
    ADD_FAILURE() << "no InputError";
  } catch (const fss::InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind((dir.path() / "scenes" / "b.toml").string() + ":3:", 0), 0u) << msg;
    EXPECT_NE(msg.find((dir.path() / "scenes" / "cube.off").string()), std::string::npos) << msg;
  }
}

TEST(SceneLoad, MissingSceneFileThrowsInputErrorNamingIt) {
  TempDir dir;
  const fs::path file = dir.path() / "absent.toml";
  try {
    fss::load_scene(file);
    FAIL() << "no InputError";
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

// Every scene shipped in the repository parses and its geometry builds. Scenes may use the
// CGAL meshes of data/ or the models `fss bench` builds in out/ (both git-ignored); those are
// skipped where the meshes are absent.
TEST(SceneExamples, EveryRepositorySceneParses) {
  const fs::path root = fs::path(FSS_SOURCE_DIR) / "scenes";
  int parsed = 0, skipped = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    try {
      fss::Scene s = fss::load_scene(entry.path());
      fss::SceneGeometry g = fss::build_geometry(s);
      EXPECT_EQ(g.items.size(), s.objects.size());
      ++parsed;
    } catch (const fss::InputError& e) {
      const std::string msg = e.what();
      const std::string data = (fs::path(FSS_SOURCE_DIR) / "data").lexically_normal().string();
      const std::string out = (fs::path(FSS_SOURCE_DIR) / "out").lexically_normal().string();
      if (msg.find("file not found: " + data) != std::string::npos ||
          msg.find("file not found: " + out) != std::string::npos) {
        ++skipped;
        continue;
      }
      ADD_FAILURE() << msg;
    }
  }
  EXPECT_GE(parsed + skipped, 3) << "expected the example scenes in " << root;
  if (skipped) std::printf("[   INFO   ] %d scene(s) skipped: they use meshes from data/\n", skipped);
}

// ---- build_geometry ----

TEST(SceneGeometry, ModelMatrixIsTranslateRotZYXScaleWithXFirst) {
  fss::Scene s;
  fss::Object o;
  o.shape = fss::Object::Shape::Box;
  o.size = {2.0f, 1.0f, 1.0f};  // long along x
  o.rotation_deg = {90.0f, 90.0f, 0.0f};
  o.scale = 2.0f;
  o.position = {1.0f, 0.0f, 0.0f};
  s.objects.push_back(o);
  fss::SceneGeometry g = fss::build_geometry(s);
  ASSERT_EQ(g.items.size(), 1u);
  // Rx(90) keeps the long axis on x, Ry(90) then turns x into -z: (4,2,2) becomes (2,2,4).
  expect_vec_near(g.items[0].mesh.min_corner(), {0, -1, -2}, 1e-5f);
  expect_vec_near(g.items[0].mesh.max_corner(), {2, 1, 2}, 1e-5f);
}

TEST(SceneGeometry, PrimitivesSitAtTheirCentre) {
  fss::Scene s;
  fss::Object sphere;
  sphere.shape = fss::Object::Shape::Sphere;
  sphere.center = {0, 1, 0};
  sphere.radius = 0.25f;
  fss::Object plane;
  plane.shape = fss::Object::Shape::Plane;
  plane.size = {2, 7, 4};
  plane.center = {0, 0.5f, 0};
  s.objects = {sphere, plane};
  fss::SceneGeometry g = fss::build_geometry(s);
  expect_vec_near(g.items[0].mesh.min_corner(), {-0.25f, 0.75f, -0.25f}, 1e-5f);
  expect_vec_near(g.items[0].mesh.max_corner(), {0.25f, 1.25f, 0.25f}, 1e-5f);
  expect_vec_near(g.items[1].mesh.min_corner(), {-1, 0.5f, -2}, 1e-5f);
  expect_vec_near(g.items[1].mesh.max_corner(), {1, 0.5f, 2}, 1e-5f);
}

TEST(SceneGeometry, FitHeightScalesAndStandsOnAFlatReceiver) {
  TempDir dir;
  write(dir.path() / "cube.off", kCubeOff);  // (0,0,0)-(1,2,3), far from the origin
  fss::Scene s;
  s.receiver.point = {0.0f, 0.3f, 0.0f};
  fss::Object o;
  o.mesh = dir.path() / "cube.off";
  o.position = {1.0f, 5.0f, -2.0f};
  o.rotation_deg = {0.0f, 90.0f, 0.0f};
  o.scale = 10.0f;  // overridden by fit_height
  o.fit_height = 0.5f;
  s.objects.push_back(o);
  fss::SceneGeometry g = fss::build_geometry(s);
  const glm::vec3 lo = g.items[0].mesh.min_corner(), hi = g.items[0].mesh.max_corner();
  EXPECT_NEAR(hi.y - lo.y, 0.5f, 1e-4f);
  EXPECT_NEAR(lo.y, 0.3f, 1e-4f);
  EXPECT_NEAR(0.5f * (lo.x + hi.x), 1.0f, 1e-4f);
  EXPECT_NEAR(0.5f * (lo.z + hi.z), -2.0f, 1e-4f);
  // Uniform scale: the 2-high box became 0.5 high, so its 1 x 3 footprint is 0.25 x 0.75,
  // turned by Ry(90) into 0.75 along x and 0.25 along z.
  EXPECT_NEAR(hi.x - lo.x, 0.75f, 1e-4f);
  EXPECT_NEAR(hi.z - lo.z, 0.25f, 1e-4f);
}

TEST(SceneGeometry, FitHeightFollowsATiltedReceiverNormal) {
  fss::Scene s;
  const glm::vec3 n = glm::normalize(glm::vec3(0.0f, 1.0f, 1.0f));
  s.receiver.point = {0.5f, -1.0f, 0.2f};
  s.receiver.normal = n;
  fss::Object o;
  o.shape = fss::Object::Shape::Box;
  o.size = {0.3f, 1.0f, 0.6f};
  o.rotation_deg = {20.0f, 35.0f, -10.0f};
  o.position = {2.0f, 3.0f, -1.0f};
  o.fit_height = 1.2f;
  s.objects.push_back(o);
  fss::SceneGeometry g = fss::build_geometry(s);
  const fss::Mesh& m = g.items[0].mesh;
  float lo = 1e30f, hi = -1e30f;
  for (const auto& p : m.positions) {
    lo = std::min(lo, glm::dot(p - s.receiver.point, n));
    hi = std::max(hi, glm::dot(p - s.receiver.point, n));
  }
  EXPECT_NEAR(hi - lo, 1.2f, 1e-4f);
  EXPECT_NEAR(lo, 0.0f, 1e-4f);  // stands on the plane
  auto project = [&](glm::vec3 p) { return p - glm::dot(p - s.receiver.point, n) * n; };
  const glm::vec3 centre = 0.5f * (m.min_corner() + m.max_corner());
  expect_vec_near(project(centre), project(o.position), 1e-4f);
}

TEST(SceneGeometry, FitHeightOfAFlatObjectIsBadInput) {
  fss::Scene s;
  s.file = "flat.toml";
  fss::Object o;
  o.shape = fss::Object::Shape::Plane;
  o.fit_height = 1.0f;
  s.objects.push_back(o);
  try {
    fss::build_geometry(s);
    FAIL() << "no InputError";
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flat.toml: object[0].fit_height"), std::string::npos)
        << e.what();
  }
}

TEST(SceneGeometry, ColoursAreConvertedFromSrgbToLinear) {
  fss::Scene s;
  fss::Object o;
  o.shape = fss::Object::Shape::Box;
  o.color = {0.5f, 0.04f, 1.0f};
  s.objects.push_back(o);
  o.color = {0.0f, 0.2f, 0.04045f};
  s.objects.push_back(o);
  fss::SceneGeometry g = fss::build_geometry(s);
  // ((0.5 + 0.055) / 1.055)^2.4 = 0.2140411; 0.04 / 12.92 = 0.0030960; 0.2 -> 0.0331048.
  expect_vec_near(g.items[0].color, {0.2140411f, 0.0030960f, 1.0f}, 1e-6f);
  expect_vec_near(g.items[1].color, {0.0f, 0.0331048f, 0.04045f / 12.92f}, 1e-6f);
}

TEST(SceneGeometry, CasterSphereBoundsOnlyTheCasters) {
  fss::Scene s;
  fss::Object a;
  a.shape = fss::Object::Shape::Sphere;
  a.radius = 0.5f;
  a.position = {1.0f, 2.0f, 3.0f};
  fss::Object b = a;
  b.position = {-10.0f, 0.0f, 0.0f};
  b.cast_shadows = false;
  s.objects = {a, b};
  fss::SceneGeometry g = fss::build_geometry(s);
  EXPECT_TRUE(g.items[0].cast_shadows);
  EXPECT_FALSE(g.items[1].cast_shadows);
  expect_vec_near(g.caster_center, {1, 2, 3}, 1e-5f);
  EXPECT_NEAR(g.caster_radius, 0.5f, 1e-5f);
  for (const auto& item : g.items) {
    if (!item.cast_shadows) continue;
    for (const auto& p : item.mesh.positions)
      ASSERT_LE(glm::length(p - g.caster_center), g.caster_radius + 1e-5f);
  }

  s.objects = {b};
  g = fss::build_geometry(s);
  EXPECT_EQ(g.caster_radius, 0.0f);
}

TEST(SceneGeometry, UnreadableMeshIsBadInput) {
  fss::Scene s;
  fss::Object o;
  o.mesh = "/nonexistent/fss/mesh.obj";
  s.objects.push_back(o);
  EXPECT_THROW(fss::build_geometry(s), fss::InputError);
}

// toml++ 3.3 reaches undefined behaviour for some non-ASCII code points where it looks for
// whitespace (marzer/tomlplusplus #190, #295): the guard refuses them there, with the line
// and column, and keeps non-ASCII text in comments and strings.
TEST(SceneGuard, NonAsciiOutsideStringsAndCommentsIsBadInputWithItsPlace) {
  auto message = [](const std::string& text) {
    try {
      fss::parse_scene(text, "s.toml", ".");
    } catch (const fss::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // A value followed by U+2001 (EM QUAD), the fuzzer's find; U+032A at the start (#295).
  EXPECT_EQ(message("[render]\nwidth = 64\xE2\x80\x81\n").rfind("s.toml:2:11: a non-ASCII character outside", 0), 0u)
      << message("[render]\nwidth = 64\xE2\x80\x81\n");
  EXPECT_EQ(message("\xCC\xAA").rfind("s.toml:1:1: a non-ASCII", 0), 0u);
  // #190: a line-ending backslash in a multi-line string, then U+00A7.
  EXPECT_NE(message("x = \"\"\"\\\n\xC2\xA7\"\"\"\n").find("s.toml:2:1: a non-ASCII character right after a line-ending backslash"),
            std::string::npos);
  // Not UTF-8: a lone continuation byte, an overlong '/', a surrogate, a cut sequence.
  for (std::string bad : {"# \x80\n", "# \xC0\xAF\n", "# \xED\xA0\x80\n", "# \xE2\x80"})
    EXPECT_NE(message(bad).find("s.toml:1:3: not UTF-8 text"), std::string::npos) << message(bad);
  // Comments, strings of every kind and a byte-order mark keep their text; the scene reads.
  const std::string ok =
      "\xEF\xBB\xBF# Caf\xC3\xA9 \xE2\x80\x81 sc\xC3\xA8ne\n"
      "[render]\n"
      "technique = \"hard\" # \xE6\x97\xA5\xE6\x9C\xAC\n"
      "[[object]]\nshape = \"sphere\"\nradius = 0.5\nposition = [0.0, 1.0, 0.0]\n"
      "name = 'caf\xC3\xA9'\n"
      "[[light]]\ntype = \"point\"\nposition = [0.0, 3.0, 0.0]\n";
  const std::string m = message(ok);
  // The guard lets it through: whatever toml++ or the scene reader says is not about UTF-8.
  EXPECT_EQ(m.find("non-ASCII"), std::string::npos) << m;
  EXPECT_EQ(m.find("UTF-8"), std::string::npos) << m;
}
