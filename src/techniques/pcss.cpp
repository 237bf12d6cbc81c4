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
    for (std::size_t i = 0; i < scene.lights.size(); ++i) sizes_[i] = light_width(scene.lights[i]);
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
  // Blocker search and filter are both capped at an eighth of the map (pcss.glsl).
  float filter_reach_texels(int map_size) const override { return kMaxKernelFraction * map_size + 1.0f; }
  int lookups_per_point(int parts) const override { return (blocker_ + filter_) * parts; }

 private:
  std::vector<float> sizes_;
  int blocker_, filter_;
};
}  // namespace
std::unique_ptr<Technique> make_pcss_technique(const Parameters& p) { return std::make_unique<Pcss>(p); }
}  // namespace fss
