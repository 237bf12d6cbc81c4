// "pcss": percentage-closer soft shadows (Fernando 2005) on each light's centre map.
//
// [render] keys it reads:
//   pcss_blocker_samples = 16   taps of the blocker search (1 to 64)
//   pcss_filter_samples = 32    taps of the variable-width filter (1 to 64)
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fss/error.h"
#include "techniques/poisson.h"
#include "techniques/technique.h"

namespace fss {

std::vector<LightPart> light_centre_parts(const Scene& scene);

// The light's width w_light of Fernando's similar triangles: the side of the square of the
// same area for a rect, the diameter for a disk, the extent of a point set, 0 for a point; for
// a directional light the width per unit distance, 2 tan(angular radius).
float pcss_light_size(const Light& l) {
  switch (l.type) {
    case Light::Type::Rect: return std::sqrt(l.size.x * l.size.y);
    case Light::Type::Disk: return 2.0f * l.radius;
    case Light::Type::Point: return 0.0f;
    case Light::Type::Points: {
      if (l.positions.empty()) return 0.0f;
      glm::vec3 lo = l.positions[0], hi = lo;
      for (auto& p : l.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      return glm::length(hi - lo);
    }
    case Light::Type::Directional: return 2.0f * std::tan(glm::radians(0.5f * l.angular_diameter_deg));
  }
  return 0.0f;
}

namespace {
class Pcss final : public Technique {
 public:
  explicit Pcss(const Parameters& p)
      : blocker_(p.integer("pcss_blocker_samples", 16, 1, 64, "a positive integer <= 64")),
        filter_(p.integer("pcss_filter_samples", 32, 1, 64, "a positive integer <= 64")) {}
  std::string name() const override { return "pcss"; }
  std::vector<LightPart> parts(const Scene& scene) const override { return light_centre_parts(scene); }
  std::vector<std::string> shader_files() const override {
    return {"src/techniques/poisson.glsl", "src/techniques/pcss.glsl"};
  }
  void prepare(const Scene& scene) override {
    if (scene.lights.size() > 16)
      throw InputError(fmt::format("pcss: at most 16 lights, the scene has {}", scene.lights.size()));
    sizes_.assign(16, 0.0f);
    for (std::size_t i = 0; i < scene.lights.size(); ++i) sizes_[i] = pcss_light_size(scene.lights[i]);
  }
  void bind(unsigned program, int /*first_unit*/) const override {
    bind_poisson(program);
    glProgramUniform1fv(program, glGetUniformLocation(program, "fss_light_size"), 16, sizes_.data());
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_pcss_blocker_taps"), blocker_);
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_pcss_filter_taps"), filter_);
  }
  std::string describe() const override {
    return fmt::format("pcss ({} blocker, {} filter taps)", blocker_, filter_);
  }

 private:
  std::vector<float> sizes_;
  int blocker_, filter_;
};
}  // namespace
std::unique_ptr<Technique> make_pcss_technique(const Parameters& p) { return std::make_unique<Pcss>(p); }
}  // namespace fss
