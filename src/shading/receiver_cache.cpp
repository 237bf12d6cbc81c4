#include "shading/receiver_cache.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/type_ptr.hpp>

namespace fss {

glm::ivec2 receiver_cache_texels(const glm::vec4& rect, const ShadowRegion& region,
                                 const std::vector<PartGpu>& parts, int max_side, float min_texel) {
  const glm::vec2 extent(rect.z - rect.x, rect.w - rect.y);
  if (!(extent.x > 0.0f && extent.y > 0.0f) || parts.empty() || max_side < 1) return {0, 0};
  const glm::vec2 mid(0.5f * (rect.x + rect.z), 0.5f * (rect.y + rect.w));
  const glm::vec3 centre = region.origin + mid.x * region.u + mid.y * region.v;
  float footprint = std::numeric_limits<float>::max();
  for (const PartGpu& p : parts) {
    // params.z: texel size per unit depth (perspective) or in world units (orthographic).
    const float depth =
        p.origin.w == 1.0f ? glm::dot(centre - glm::vec3(p.origin), glm::vec3(p.forward)) : 1.0f;
    if (depth > 0.0f) footprint = std::min(footprint, p.params.z * depth);
  }
  float texel = std::max(0.5f * footprint, min_texel);
  // Square texels, each side within max_side.
  texel = std::max({texel, extent.x / max_side, extent.y / max_side});
  if (!(texel > 0.0f) || !std::isfinite(texel)) return {0, 0};
  return {std::clamp(static_cast<int>(std::ceil(extent.x / texel)), 1, max_side),
          std::clamp(static_cast<int>(std::ceil(extent.y / texel)), 1, max_side)};
}

bool ReceiverCache::fit(const ShadowRegion& region, const Receiver& receiver,
                        const std::vector<PartGpu>& parts, int max_side, float min_texel) {
  valid_ = false;
  rect_ = region_on_receiver(region, receiver);
  const glm::ivec2 t = receiver_cache_texels(rect_, region, parts, max_side, min_texel);
  if (t.x == 0) {
    texels_ = t;
    return false;
  }
  if (t != texels_ || !texture_) {
    // Half floats hold 0 and 1 exactly (lit stays lit, umbra umbra) and penumbra values to
    // 2^-11: far below any error the evaluation judges.
    texture_ = gl::make_linear_texture(GL_RGBA16F, t.x, t.y);
    fbo_ = gl::make_color_framebuffer(texture_.get(), "receiver cache", t.x, t.y);
    texels_ = t;
  }
  return true;
}

void ReceiverCache::fill(GLuint program, GLuint empty_vao, const ShadowRegion& region,
                         const glm::vec3& normal) {
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_.get());
  glViewport(0, 0, texels_.x, texels_.y);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_FRAMEBUFFER_SRGB);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);  // whatever a caller left (the guard restores it)
  glUseProgram(program);
  glProgramUniform3fv(program, glGetUniformLocation(program, "u_region_origin"), 1,
                      glm::value_ptr(region.origin));
  glProgramUniform3fv(program, glGetUniformLocation(program, "u_region_u"), 1, glm::value_ptr(region.u));
  glProgramUniform3fv(program, glGetUniformLocation(program, "u_region_v"), 1, glm::value_ptr(region.v));
  glProgramUniform3fv(program, glGetUniformLocation(program, "u_normal"), 1, glm::value_ptr(normal));
  glProgramUniform4fv(program, glGetUniformLocation(program, "u_cache_rect"), 1, glm::value_ptr(rect_));
  glProgramUniform2f(program, glGetUniformLocation(program, "u_cache_texels"),
                     static_cast<float>(texels_.x), static_cast<float>(texels_.y));
  glBindVertexArray(empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  valid_ = true;
}

}  // namespace fss
