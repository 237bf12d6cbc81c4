// "pcf": percentage-closer filtering (Reeves, Salesin, Cook 1987) with a fixed 16-tap
// Poisson-disk kernel of pcf_radius texels on each light's centre map.
//
// [render] keys it reads:
//   pcf_radius = 2.0   radius of the kernel, shadow-map texels (>= 0)
#include <epoxy/gl.h>

#include <fmt/format.h>

#include "techniques/poisson.h"
#include "techniques/technique.h"

namespace fss {

std::vector<LightPart> light_centre_parts(const Scene& scene) {
  std::vector<LightPart> parts;
  float total = 0.0f;
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    LightPart p = light_centre_part(scene.lights[i]);
    p.light_index = static_cast<int>(i);
    p.weight = scene.lights[i].intensity;
    // The part stands for the whole light (PCSS's search, PCF's blur): the ball that holds it,
    // for the far-side rule (fss_part_behind).
    if (!p.directional) p.sub_light_reach = light_bounding_radius(scene.lights[i]);
    total += p.weight;
    parts.push_back(p);
  }
  for (auto& p : parts) p.weight = total > 0.0f ? p.weight / total : 1.0f / parts.size();
  return parts;
}

namespace {
class Pcf final : public Technique {
 public:
  explicit Pcf(const Parameters& p)
      : radius_(static_cast<float>(p.number("pcf_radius", 2.0, 0.0, 1e30, "a non-negative number"))) {}
  std::string name() const override { return "pcf"; }
  std::vector<LightPart> parts(const Scene& scene) const override { return light_centre_parts(scene); }
  std::vector<std::string> shader_files() const override {
    return {"src/techniques/poisson.glsl", "src/techniques/pcf.glsl"};
  }
  void bind(unsigned program, int /*first_unit*/) const override {
    bind_poisson(program);
    glProgramUniform1f(program, glGetUniformLocation(program, "fss_pcf_radius"), radius_);
  }
  std::string describe() const override { return fmt::format("pcf (16 taps, {} texels)", radius_); }
  // The kernel's radius plus the bilinear footprint of its taps.
  float filter_reach_texels(int) const override { return radius_ + 1.0f; }
  int lookups_per_point(int parts) const override { return 16 * parts; }

 private:
  float radius_;
};
}  // namespace
std::unique_ptr<Technique> make_pcf_technique(const Parameters& p) { return std::make_unique<Pcf>(p); }
}  // namespace fss
