#pragma once
// The n parts' shadow maps: one depth texture array, one layer per part, rendered in a single
// instanced layered pass per mesh. Each part's frustum is fitted tightly around the shadow
// casters' projection.
#include <vector>

#include <glm/glm.hpp>

#include "fss/lights.h"
#include "gl/gl_util.h"

namespace fss {

// One part as the shaders see it (std430, mirrors FssPart in parts.glsl).
struct PartGpu {
  glm::mat4 view_proj;
  glm::vec4 origin;   // xyz position / eye, w 1 perspective, 0 orthographic
  glm::vec4 forward;  // xyz view axis, w weight
  glm::vec4 params;   // near, far, texel size (per unit depth if perspective); ortho norm,
                      // or a perspective part's LightPart::sub_light_reach
  glm::vec4 color;    // rgb light colour, w the part's sub-light width (LightPart)
  // A rectangular sub-light's half axes (LightPart::sub_light_u, _v) in the part's view: xy
  // the first's view x and y, zw the second's (world units); zero for other parts.
  glm::vec4 cell;
  // The centre of the part's cell minus the part (LightPart::sub_light_offset) in the part's
  // view: xy its view x and y (world units; per unit distance for an orthographic part), zw 0.
  // Zero on a grid; a jittered part's filters are centred on its cell with it.
  glm::vec4 cell_offset;
};

// What the parts' frusta must hold: the casters' bounding sphere and, when known, their
// vertices (world space), whose projection the frusta are fitted to.
struct CasterBounds {
  glm::vec3 center{0.0f};
  float radius = 0.0f;
  // The caster vertices that can be extremes: those on their convex hull (caster_hull.h), or
  // every one; empty = the sphere alone.
  std::vector<glm::vec3> points;
};

// Fits the shadow camera of `part` for a size x size map: a square frustum around the casters'
// projection as seen from the part (the smallest square holding every projected vertex, plus a
// margin), or around their bounding sphere where that is smaller or no vertices are given.
// Off-centre where the casters' projection is; the map's texels stay square (params.z).
// `coverage`, when given, receives the fraction of the map that the casters' projected
// bounding rectangle covers ("texels used"; 0 where it is not known: no vertices, or a part
// among the casters).
PartGpu fit_part(const LightPart& part, const CasterBounds& casters, int size,
                 float* coverage = nullptr);
PartGpu fit_part(const LightPart& part, const glm::vec3& center, float radius, int size);

// One mesh drawn into the maps, moved by `model` (world -> world; identity = as uploaded).
struct ShadowCaster {
  const gl::GpuMesh* mesh = nullptr;
  glm::mat4 model{1.0f};
};

struct ShadowMapOptions {
  int size = 1024;                  // requested side of each map, texels
  std::size_t max_bytes = 1ull << 30;  // memory cap of the array; the side shrinks to fit
  bool force_geometry_shader = false;  // use the fallback path even with the extension
};

class ShadowMaps {
 public:
  ShadowMaps(const std::vector<LightPart>& parts, const CasterBounds& casters,
             const ShadowMapOptions& options);
  // Refits the same number of parts (lights moved); the next render() uses them.
  void refit(const std::vector<LightPart>& parts, const CasterBounds& casters);
  // Renders every caster into every layer. Polygon offset: slope-scaled and constant bias.
  void render(const std::vector<ShadowCaster>& casters, float bias_slope, float bias_constant);

  // Asks for the depth-bounds pyramid (depth_bounds.comp), rebuilt after every render():
  // level 0 covers 8x8 map texels per texel, each level above halves it, down to 1x1, all of
  // them in level 0 of one texture (depth_bounds_levels says where).
  void enable_depth_bounds();
  GLuint depth_bounds() const { return bounds_.get(); }  // 0 unless enabled
  // Per pyramid level: x, y of its corner in the texture, its side, 0.
  const std::vector<glm::ivec4>& depth_bounds_levels() const { return bounds_levels_; }
  // The most levels a map can have: the size of fss_depth_bounds_level[] in visibility.glsl.
  static constexpr int kMaxDepthBoundsLevels = 16;

  GLuint texture() const { return texture_.get(); }
  GLuint parts_buffer() const { return ssbo_.get(); }
  int count() const { return static_cast<int>(parts_.size()); }
  int size() const { return size_; }
  // The depth array, plus the depth-bounds pyramid when enabled (8 bytes a texel, ~1/48 more).
  std::size_t bytes() const;
  const char* path() const;
  const std::vector<PartGpu>& parts() const { return parts_; }
  // The mean over the parts of fit_part's coverage: the share of each map the casters use.
  float coverage() const { return coverage_; }

 private:
  std::vector<PartGpu> parts_;
  float coverage_ = 0.0f;
  int size_ = 0;
  bool layered_extension_ = false;
  gl::Texture texture_;
  gl::Framebuffer fbo_;
  gl::Buffer ssbo_;
  gl::Program program_;
  gl::Texture bounds_;
  gl::Program bounds_program_;
  std::vector<glm::ivec4> bounds_levels_;
  int bounds_w_ = 0, bounds_h_ = 0;
  void build_depth_bounds();
  void fit(const std::vector<LightPart>& parts, const CasterBounds& casters);
};

}  // namespace fss
