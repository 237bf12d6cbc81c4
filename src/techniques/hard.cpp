// "hard": one shadow map from each light's centre, the classic hard shadow (paper, 2.1).
#include "techniques/technique.h"

namespace fss {
namespace {
class Hard final : public Technique {
 public:
  std::string name() const override { return "hard"; }
  std::vector<LightPart> parts(const Scene& scene) const override {
    std::vector<LightPart> parts = light_centre_parts(scene);
    // The hard shadow is a point's: where the centre lies behind the point's tangent plane
    // the part is exactly blocked (fss_part_behind).
    for (auto& p : parts)
      if (!p.directional) p.sub_light_reach = 0.0f;
    return parts;
  }
  std::vector<std::string> shader_files() const override { return {"src/techniques/sampled.glsl"}; }
  // One bilinear 2x2 comparison per part (visibility.glsl).
  float filter_reach_texels(int) const override { return 1.0f; }
};
}  // namespace
std::unique_ptr<Technique> make_hard_technique(const Parameters&) { return std::make_unique<Hard>(); }
}  // namespace fss
