// "sampled": shadow = 1 - m/n over the light's n parts, the paper's baseline without fuzzy
// logic (the average of n hard shadows).
#include "techniques/technique.h"

namespace fss {
namespace {
class Sampled final : public Technique {
 public:
  std::string name() const override { return "sampled"; }
  std::vector<LightPart> parts(const Scene& scene) const override {
    return split_lights(scene.lights, scene.render.parts.value_or(0));
  }
  std::vector<std::string> shader_files() const override { return {"src/techniques/sampled.glsl"}; }
  // One bilinear 2x2 comparison per part (visibility.glsl).
  float filter_reach_texels(int) const override { return 1.0f; }
};
}  // namespace
std::unique_ptr<Technique> make_sampled_technique(const Parameters&) {
  return std::make_unique<Sampled>();
}
}  // namespace fss
