#pragma once
// The one interface every shadow technique implements. A technique decides which light parts
// get shadow maps and supplies the GLSL function that turns a receiving point into a shadow
// amount:
//   void fss_technique(vec3 P, vec3 N, out float shadow, out float visibility,
//                      out float distance);
// It may call fss_visibility / fss_part_visibility (src/visibility/visibility.glsl) and
// fss_project (src/shadowmaps/parts.glsl: a point into a part's shadow map).
// Adding a technique = one new file here plus one line in registry.cpp. A technique reads its
// own [render] keys from the Parameters it is made with (in its constructor, no GL work), so
// that a scene file is checked against every technique's keys when it is loaded.
#include <memory>
#include <string>
#include <vector>

#include "fss/lights.h"
#include "fss/scene.h"

namespace fss {

// The widest kernel any built-in technique's search or filter may take, as a fraction of the
// map's side: pcss.glsl and the fuzzy features read it as the GLSL constant
// fss_max_kernel_fraction, which the renderer compiles in, and their filter_reach_texels use it.
inline constexpr float kMaxKernelFraction = 0.125f;

class Technique {
 public:
  virtual ~Technique() = default;
  virtual std::string name() const = 0;
  // The parts that get a shadow map each.
  virtual std::vector<LightPart> parts(const Scene& scene) const = 0;
  // Embedded GLSL files (e.g. "src/techniques/sampled.glsl") defining fss_technique.
  virtual std::vector<std::string> shader_files() const = 0;
  // GLSL the technique builds in prepare() (the fuzzy technique: its system's features, from
  // src/fuzzy/features.cpp), compiled after visibility.glsl and before shader_files().
  virtual std::string generated_glsl() const { return {}; }
  // Creates the technique's GL resources; called once with the renderer's context current.
  virtual void prepare(const Scene& /*scene*/) {}
  // Binds its uniforms and textures to `program`, using texture units from `first_unit` on.
  virtual void bind(unsigned /*program*/, int /*first_unit*/) const {}
  // True when its shaders read the depth-bounds pyramid (fss_depth_bounds); known after
  // prepare(). The renderer then builds it after every shadow pass.
  virtual bool needs_depth_bounds() const { return false; }
  // How far from a part's hard shadow edge, in texels of a map of side `map_size`, the
  // technique's lookups can find a blocker (its widest filter or search, plus the bilinear
  // footprint). The renderer skips the technique on receiver points farther than that from
  // every shadow (shadowmaps/shadow_region.h). Negative: unknown, never skipped.
  virtual float filter_reach_texels(int /*map_size*/) const { return -1.0f; }
  // Shadow-map lookups (2x2 gathers, or one hardware-filtered comparison) it takes per
  // receiving point with `parts` parts, at most: what running it costs. The renderer keeps
  // the answers of techniques dearer than reading a kept answer (shading/shadow_history.h).
  virtual int lookups_per_point(int parts) const { return parts; }
  // Parts from the technique's own parameters, for the stats line ("16 parts").
  virtual std::string describe() const { return name(); }
};

// Throws InputError for an unknown name or a bad value of one of its keys.
std::unique_ptr<Technique> make_technique(const std::string& name, const Parameters& options);

// One part per light at its centre, weighted by the lights' intensities (hard, pcf, pcss;
// defined in pcf.cpp). Each stands for its whole light: its sub_light_reach is the light's
// bounding ball (light_bounding_radius), for the far-side rule.
std::vector<LightPart> light_centre_parts(const Scene& scene);

}  // namespace fss
