#pragma once
// Shared test helpers: temporary folders, one headless GL context per test process, and the
// sphere-over-plane scene the renderer tests measure against exact computations.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <glm/glm.hpp>

#include "fss/context.h"
#include "fss/scene.h"

namespace fss::test {

class TempDir {
 public:
  explicit TempDir(const std::string& tag = "fss_test") {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            (tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The first "KEY": [x, y, z] of a JSON file (fss's pose and truth files), or NaNs when it is
// not there.
inline glm::dvec3 json_vec3(const std::filesystem::path& file, const std::string& key) {
  const std::string json = slurp(file);
  glm::dvec3 v(std::nan(""));
  const std::size_t at = json.find("\"" + key + "\": [");
  if (at != std::string::npos)
    std::sscanf(json.c_str() + at + key.size() + 5, "%lf, %lf, %lf", &v.x, &v.y, &v.z);
  return v;
}

// The process's headless context, made on first use and kept current.
// The fetched data (scripts/setup.sh): FSS_DATA_DIR, else the checkout's data/.
inline std::filesystem::path data_dir() {
  if (const char* d = std::getenv("FSS_DATA_DIR"); d && *d) return d;
  return std::filesystem::path(FSS_SOURCE_DIR) / "data";
}

inline HeadlessContext& gl_context() {
  static HeadlessContext ctx;
  return ctx;
}

// A three-input system (visibility, distance, distance_spread) whose ends are exact: at
// visibility 1 only "lit" fires and at 0 only "umbra", whatever the other inputs; in between
// the spread of the occluder distances lightens the shadow.
inline const char* kThreeInputFll = R"(Engine: three
InputVariable: visibility
  enabled: true
  range: 0.000 1.000
  lock-range: true
  term: none Triangle 0.000 0.000 0.500
  term: partial Triangle 0.000 0.500 1.000
  term: full Triangle 0.500 1.000 1.000
InputVariable: distance
  enabled: true
  range: 0.000 1.000
  lock-range: true
  term: near Ramp 1.000 0.000
  term: far Ramp 0.000 1.000
InputVariable: distance_spread
  enabled: true
  range: 0.000 1.000
  lock-range: true
  term: narrow Ramp 0.250 0.000
  term: wide Ramp 0.000 0.250
OutputVariable: shadow
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: AlgebraicSum
  defuzzifier: Centroid 200
  default: nan
  lock-previous: false
  term: lit Triangle 0.000 0.000 0.250
  term: light Triangle 0.000 0.250 0.500
  term: dark Triangle 0.500 0.750 1.000
  term: umbra Triangle 0.750 1.000 1.000
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: AlgebraicSum
  implication: Minimum
  activation: General
  rule: if visibility is none then shadow is umbra
  rule: if visibility is full then shadow is lit
  rule: if visibility is partial and distance is near and distance_spread is narrow then shadow is dark
  rule: if visibility is partial and distance is far then shadow is light
  rule: if visibility is partial and distance_spread is wide then shadow is light
)";

// A sphere of radius `radius` whose centre is `height` above the plane y = 0, a 4 m square
// receiver, a `light_size` square light 2 m up facing down with `samples` parts, seen straight
// down by an orthographic camera (image right = +x, image top = -z) covering [-h, h]^2.
inline Scene sphere_over_plane(int size, float height, float radius, float light_size, int samples,
                               const std::string& technique, float h = 1.0f) {
  Scene s;
  s.file = "sphere_over_plane";
  s.render.width = size;
  s.render.height = size;
  s.render.technique = technique;
  s.render.shadow_map_size = 1024;
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.position = {0.0f, 5.0f, 0.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.half_height = h;
  s.background.color = {0.5f, 0.5f, 0.5f};
  s.receiver.size = {4.0f, 4.0f};
  Object o;
  o.shape = Object::Shape::Sphere;
  o.radius = radius;
  o.position = {0.0f, height, 0.0f};
  s.objects.push_back(o);
  Light l;
  l.type = Light::Type::Rect;
  l.center = {0.0f, 2.0f, 0.0f};
  l.normal = {0.0f, -1.0f, 0.0f};
  l.size = {light_size, light_size};
  l.parts = samples;
  s.lights.push_back(l);
  return s;
}

// sphere_over_plane's sphere seen from the side and a little above (perspective, 30°): its lit
// top, its self-shadowed underside and the terminator's penumbra between them.
inline void view_sphere_from_the_side(Scene& s) {
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.position = {0.9f, 0.6f, 0.9f};
  s.camera.target = {0.0f, 0.45f, 0.0f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.camera.fov_y = 30.0f;
}

// sphere_over_plane (size x size, 16 parts) seen from above and aside in perspective under a
// wide light moved off centre: a penumbra tens of pixels wide around a contact-free umbra,
// where most of the plane receiver's pixels take its half-resolution samples' answer
// (docs/rendering.md, "The receiver at half resolution").
inline Scene sphere_wide_penumbra(int size, const std::string& technique) {
  Scene s = sphere_over_plane(size, 0.45f, 0.25f, 0.8f, 16, technique);
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.position = {0.4f, 3.0f, 1.6f};
  s.camera.target = {0.2f, 0.0f, 0.0f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.camera.fov_y = 45.0f;
  s.lights[0].center = {0.6f, 2.0f, 0.0f};
  return s;
}

// World point on the plane y = 0 under pixel (x, y) (top row first) of that camera.
inline glm::vec3 plane_point(int x, int y, int size, float h = 1.0f) {
  float px = (-1.0f + 2.0f * (x + 0.5f) / size) * h;
  float pz = (-1.0f + 2.0f * (y + 0.5f) / size) * h;
  return {px, 0.0f, pz};
}

// Does the open segment a -> b hit the sphere (c, r)?
inline bool segment_hits_sphere(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, float r) {
  glm::vec3 d = b - a;
  glm::vec3 m = a - c;
  float A = glm::dot(d, d), B = glm::dot(m, d), C = glm::dot(m, m) - r * r;
  float disc = B * B - A * C;
  if (disc < 0.0f) return false;
  float s = std::sqrt(disc);
  float t0 = (-B - s) / A, t1 = (-B + s) / A;
  return (t0 > 0.0f && t0 < 1.0f) || (t1 > 0.0f && t1 < 1.0f) || (t0 < 0.0f && t1 > 1.0f);
}

}  // namespace fss::test
