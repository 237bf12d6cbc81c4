// "hard": one shadow map from each light's centre, the classic hard shadow (paper, 2.1).
#include "techniques/technique.h"

namespace fss {
namespace {
class Hard final : public Technique {
 public:
  std::string name() const override { return "hard"; }
  std::vector<LightPart> parts(const Scene& scene) const override {
    std::vector<LightPart> parts;
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
      LightPart p = light_centre_part(scene.lights[i]);
      p.light_index = static_cast<int>(i);
      p.weight = scene.lights[i].intensity;
      // A point: where it lies behind the point's tangent plane the part is exactly blocked
      // (fss_part_behind), as for any part whose reach is known.
      if (!p.directional) p.sub_light_reach = 0.0f;
      parts.push_back(p);
    }
    float total = 0.0f;
    for (auto& p : parts) total += p.weight;
    for (auto& p : parts) p.weight = total > 0.0f ? p.weight / total : 1.0f / parts.size();
    return parts;
  }
  std::vector<std::string> shader_files() const override { return {"src/techniques/sampled.glsl"}; }
  // One bilinear 2x2 comparison per part (visibility.glsl).
  float filter_reach_texels(int) const override { return 1.0f; }
};
}  // namespace
std::unique_ptr<Technique> make_hard_technique(const Parameters&) { return std::make_unique<Hard>(); }
}  // namespace fss
