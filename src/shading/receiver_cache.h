#pragma once
// The plane receiver's shadow kept between frames (render.shadow_cache). The shadow on a
// plane does not depend on the camera: while the maps are reused, the technique's output over
// the region where shadows fall (shadowmaps/shadow_region.h) is stored once in a texture laid
// on the plane, and the receiver's pixels read it with one bilinear lookup instead of running
// the technique (docs/rendering.md, "The receiver's shadow kept").
#include <vector>

#include <glm/glm.hpp>

#include "fss/scene.h"
#include "gl/gl_util.h"
#include "shadowmaps/shadow_maps.h"
#include "shadowmaps/shadow_region.h"

namespace fss {

// The texels of the cache over `rect` (lo.x, lo.y, hi.x, hi.y in the plane's axes): half the
// smallest footprint on the plane of any part's map texel (measured at the rectangle's centre,
// before the plane's slant stretches it), so that the bilinear lookup resolves what the maps
// resolve, but no smaller than `min_texel` (world units: what the camera can see, below);
// each side at most `max_side`, the texels staying square. {0, 0} for an empty rect.
glm::ivec2 receiver_cache_texels(const glm::vec4& rect, const ShadowRegion& region,
                                 const std::vector<PartGpu>& parts, int max_side,
                                 float min_texel = 0.0f);

class ReceiverCache {
 public:
  // The rectangle to keep: the shadow region clipped to the receiver's extent. False when it
  // is empty (nothing to keep: every receiver pixel is lit).
  // `min_texel`: the texels need be no finer than that (receiver_cache_texels).
  bool fit(const ShadowRegion& region, const Receiver& receiver,
           const std::vector<PartGpu>& parts, int max_side, float min_texel = 0.0f);
  // Runs `program` (fullscreen.vert + receiver_cache.frag with the technique bound) over every
  // texel (a core profile draws through a vertex array, here one without attributes):
  // RGBA16F shadow, visibility, distance, 1.
  void fill(GLuint program, GLuint empty_vao, const ShadowRegion& region, const glm::vec3& normal);
  void invalidate() { valid_ = false; }
  bool valid() const { return valid_; }
  GLuint texture() const { return texture_.get(); }
  const glm::vec4& rect() const { return rect_; }
  glm::ivec2 texels() const { return texels_; }
  std::size_t bytes() const { return static_cast<std::size_t>(texels_.x) * texels_.y * 8; }

 private:
  glm::vec4 rect_{0.0f};
  glm::ivec2 texels_{0};
  bool valid_ = false;
  gl::Texture texture_;
  gl::Framebuffer fbo_;
};

}  // namespace fss
