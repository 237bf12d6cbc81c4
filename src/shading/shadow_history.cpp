#include "shading/shadow_history.h"

#include <glm/gtc/type_ptr.hpp>

namespace fss {

namespace {

gl::Texture make_image(GLenum format, int width, int height) {
  GLuint id;
  glCreateTextures(GL_TEXTURE_2D, 1, &id);
  glTextureStorage2D(id, 1, format, width, height);
  return gl::Texture(id);
}

}  // namespace

void ShadowHistory::ensure(int width, int height) {
  if (width == width_ && height == height_ && records_[0]) return;
  for (int k = 0; k < 2; ++k) {
    records_[k] = make_image(GL_RGBA32F, width, height);
    aux_[k] = make_image(GL_RG16, width, height);
  }
  width_ = width;
  height_ = height;
  valid_ = false;
}

void ShadowHistory::bind_counters() {
  if (!counters_) {
    GLuint id;
    glCreateBuffers(1, &id);
    counters_ = gl::Buffer(id);
    const GLuint zero[2] = {0, 0};
    glNamedBufferStorage(id, sizeof(zero), zero, GL_DYNAMIC_STORAGE_BIT);
  }
  glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, kCounterBinding, counters_.get());
}

void ShadowHistory::begin(bool aux, bool count) {
  keep_aux_ = aux;
  count_ = count;
  if (!valid_) {
    // w = -1 marks "no record"; the point is never looked at then.
    const float empty[4] = {0.0f, 0.0f, 0.0f, -1.0f};
    for (auto& r : records_) glClearTexImage(r.get(), 0, GL_RGBA, GL_FLOAT, empty);
    valid_ = true;
    have_previous_ = false;
  }
  const int write = 1 - read_;
  glBindImageTexture(kReadUnit, records_[read_].get(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
  glBindImageTexture(kWriteUnit, records_[write].get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindImageTexture(kReadAuxUnit, aux_[read_].get(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_RG16);
  glBindImageTexture(kWriteAuxUnit, aux_[write].get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RG16);
  bind_counters();
  if (count) {
    const GLuint zero[2] = {0, 0};
    glNamedBufferSubData(counters_.get(), 0, sizeof(zero), zero);
  }
}

void ShadowHistory::set_uniforms(GLuint program, const glm::mat4& view_proj,
                                 const glm::mat4& projection) const {
  // Where last frame's camera saw a point: records are looked up there. Before any frame
  // (have_previous_ false) every record is empty, so any matrix would do.
  const glm::mat4& previous = have_previous_ ? previous_view_proj_ : view_proj;
  glProgramUniformMatrix4fv(program, glGetUniformLocation(program, "u_history_view_proj"), 1,
                            GL_FALSE, glm::value_ptr(previous));
  // One pixel's world size per unit of clip w: 2 / (P[1][1] * height) for a perspective
  // camera (clip w = view depth) and for an orthographic one (clip w = 1).
  glProgramUniform1f(program, glGetUniformLocation(program, "u_history_pixel"),
                     2.0f / (projection[1][1] * static_cast<float>(height_)));
  glProgramUniform1i(program, glGetUniformLocation(program, "u_history_aux"), keep_aux_);
  glProgramUniform1i(program, glGetUniformLocation(program, "u_history_count"), count_);
}

void ShadowHistory::swap(const glm::mat4& view_proj) {
  // The next pass reads what this one wrote through image loads: make the stores visible.
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_ATOMIC_COUNTER_BARRIER_BIT);
  for (int unit = kReadUnit; unit <= kWriteAuxUnit; ++unit)
    glBindImageTexture(unit, 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32F);
  read_ = 1 - read_;
  previous_view_proj_ = view_proj;
  have_previous_ = true;
}

void ShadowHistory::read_counts(std::uint64_t& reused, std::uint64_t& computed) const {
  GLuint c[2] = {0, 0};
  if (counters_) glGetNamedBufferSubData(counters_.get(), 0, sizeof(c), c);
  reused = c[0];
  computed = c[1];
}

}  // namespace fss
