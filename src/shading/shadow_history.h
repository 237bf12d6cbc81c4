#pragma once
// A receiver's shadow kept from earlier frames while the maps are reused (render.shadow_cache),
// where its texture cache does not answer (a depth receiver, an unbounded shadow region): a
// reverse reprojection cache (Nehab, Sander, Lawrence, Tatarchuk and Isidoro 2007,
// "Accelerating real-time shading with reverse reprojection caching", Graphics Hardware).
// With the lights and casters still, the technique's answer at a world point does not depend
// on the camera, so a pixel whose surface point was shaded in an earlier frame can take that
// answer instead of running the technique again. Each record holds the world point the
// technique ran at and its answer; a pixel takes a record only where the shadow is smooth at
// the pixel's scale and the record's point lies on its surface within 0.75 pixels of its centre
// (shadow_history.glsl), so a reused answer is the technique's value at a point of the pixel's
// neighbourhood, as a jittered sample would be, and records never drift: a record reused is
// stored again with its own point (docs/rendering.md, "The objects' shadow kept on their
// surfaces", whose lattices replaced these records on the objects).
#include <cstdint>

#include <glm/glm.hpp>

#include "gl/gl_util.h"

namespace fss {

class ShadowHistory {
 public:
  // Image units the passes with the history read and write (shadow_history.glsl).
  static constexpr int kReadUnit = 0, kWriteUnit = 1, kReadAuxUnit = 2, kWriteAuxUnit = 3;
  // What reading the records costs a pixel, in shadow-map lookups: four 16-byte loads, about
  // the texels of four 2x2 gathers, and a store. A technique taking no more per point (hard:
  // one; sampled with 4 parts: four) runs instead.
  static constexpr int kLookupCost = 4;
  // Atomic counter binding of the reused / recomputed pixel counts.
  static constexpr int kCounterBinding = 0;

  // Records for a width x height target; a new size drops the old ones.
  void ensure(int width, int height);
  // Every record dropped (new maps, a moved object, another technique).
  void invalidate() { valid_ = false; }
  // Binds the records written last frame for reading and the others for writing, empties
  // both first if they were dropped. `aux`: the visibility and distance AOVs are kept too
  // (someone reads them); `count`: count the pixels that reused a record and those that ran
  // the technique (read back after the frame).
  void begin(bool aux, bool count);
  // shadow_history.glsl's uniforms on `program`, a pass of the frame begin() started.
  void set_uniforms(GLuint program, const glm::mat4& view_proj, const glm::mat4& projection) const;
  // After the object pass: this frame's records become the next frame's to read.
  void swap(const glm::mat4& view_proj);
  // The counts of the last frame bound with `count` (a read back: the caller waits for it).
  void read_counts(std::uint64_t& reused, std::uint64_t& computed) const;
  std::size_t bytes() const { return static_cast<std::size_t>(width_) * height_ * 2 * (16 + 4); }

 private:
  void bind_counters();  // made on first use
  bool keep_aux_ = false, count_ = false;  // this frame's, from begin()
  int width_ = 0, height_ = 0;
  int read_ = 0;  // index of the records to read
  bool valid_ = false;
  bool have_previous_ = false;
  glm::mat4 previous_view_proj_{1.0f};
  gl::Texture records_[2];  // RGBA32F: world point (xyz), shadow (w; -1 = no record)
  gl::Texture aux_[2];      // RG16: visibility, distance
  gl::Buffer counters_;     // two atomic uints
};

}  // namespace fss
