// The renderer inside a caller's own GL context and framebuffer, as an AR app uses it:
// Renderer::draw gives the same composite as the offscreen render and leaves the caller's GL
// state as it found it.
#include <epoxy/gl.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>

#include "fss/renderer.h"
#include "test_util.h"

namespace fss {
namespace {

struct CallerTarget {
  GLuint fbo = 0, color = 0, depth = 0;
  CallerTarget(int w, int h, bool with_depth = true) {
    glCreateTextures(GL_TEXTURE_2D, 1, &color);
    glTextureStorage2D(color, 1, GL_SRGB8_ALPHA8, w, h);
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, color, 0);
    if (with_depth) {
      glCreateRenderbuffers(1, &depth);
      glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT24, w, h);
      glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
  }
  ~CallerTarget() {
    glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(1, &color);
    if (depth) glDeleteRenderbuffers(1, &depth);
  }
};

// The largest difference in code values between a caller's colour texture and a frame's
// composite (GL rows bottom up, the frame's top down).
int worst_difference(GLuint color, int size, const Frame& frame) {
  std::vector<std::uint8_t> rgba(size * size * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(color, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(rgba.size()), rgba.data());
  int worst = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (int c = 0; c < 3; ++c) {
        int a = rgba[4 * ((size - 1 - y) * size + x) + c];
        int b = frame.composite[3 * (y * size + x) + c];
        worst = std::max(worst, std::abs(a - b));
      }
  return worst;
}

TEST(Embedding, DrawIntoCallersFramebufferMatchesOffscreenRender) {
  test::gl_context();
  const int size = 64;
  Scene s = test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  // The second frame would read the receiver's shadow from its cache (ReceiverCache tests):
  // here both frames run the same computation.
  s.render.shadow_cache = false;
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.position = {1.5f, 1.5f, 1.5f};
  s.camera.target = {0.0f, 0.3f, 0.0f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  Renderer r(s);
  Frame offscreen = r.render();

  CallerTarget t(size, size);
  // The caller's own state, which draw() must leave as it was.
  GLuint vao;
  glCreateVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glViewport(3, 4, 20, 21);
  glEnable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);
  GLuint own_texture, own_unit2;
  glCreateTextures(GL_TEXTURE_2D, 1, &own_texture);
  glCreateTextures(GL_TEXTURE_2D, 1, &own_unit2);
  // Unit 2 is where the technique binds its own texture (the fuzzy system's table).
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, own_unit2);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, own_texture);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  // A caller that last wrote depth only: draw() still writes its colour (the receiver's
  // half-resolution samples included: this scene runs them, docs/rendering.md).
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);

  // A renderer of its own, whose first frame this is: nothing of the offscreen render's
  // (the half-resolution samples) is there to be reused.
  Renderer d(s);
  d.draw(t.fbo, size, size, true);
  GLboolean mask[4] = {GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE};
  glGetBooleanv(GL_COLOR_WRITEMASK, mask);
  EXPECT_FALSE(mask[0] || mask[1] || mask[2] || mask[3]);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

  GLint tex = 0, src = 0, dst = 0, unit2 = 0, active = 0;
  glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
  EXPECT_EQ(active, GL_TEXTURE0);
  glActiveTexture(GL_TEXTURE2);
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &unit2);
  glActiveTexture(GL_TEXTURE0);
  EXPECT_EQ(static_cast<GLuint>(unit2), own_unit2);
  glDeleteTextures(1, &own_unit2);
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &tex);
  glGetIntegerv(GL_BLEND_SRC_RGB, &src);
  glGetIntegerv(GL_BLEND_DST_RGB, &dst);
  EXPECT_EQ(static_cast<GLuint>(tex), own_texture);
  EXPECT_EQ(src, GL_SRC_ALPHA);
  EXPECT_EQ(dst, GL_ONE_MINUS_SRC_ALPHA);
  glDeleteTextures(1, &own_texture);

  GLint fbo = 0, vp[4], bound_vao = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
  glGetIntegerv(GL_VIEWPORT, vp);
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &bound_vao);
  EXPECT_EQ(static_cast<GLuint>(fbo), t.fbo);
  EXPECT_EQ(vp[0], 3);
  EXPECT_EQ(vp[3], 21);
  EXPECT_EQ(static_cast<GLuint>(bound_vao), vao);
  EXPECT_TRUE(glIsEnabled(GL_CULL_FACE));
  EXPECT_FALSE(glIsEnabled(GL_DEPTH_TEST));
  EXPECT_FALSE(glIsEnabled(GL_FRAMEBUFFER_SRGB));

  // The largest difference in code values between the caller's target and a frame.
  // The background goes through a textured draw here (sRGB decode, encode) rather than a
  // byte copy: allow one code value.
  EXPECT_LE(worst_difference(t.color, size, offscreen), 1);

  // With the shadow cache on and the camera moving, draw() reads and writes the objects'
  // records through image units 0-3 and counts through atomic counter binding 0: the caller's
  // bindings there come back too.
  s.render.shadow_cache = true;
  Renderer moving(s);
  GLuint own_image, own_counter;
  glCreateTextures(GL_TEXTURE_2D, 1, &own_image);
  glTextureStorage2D(own_image, 1, GL_R32UI, 4, 4);
  glBindImageTexture(2, own_image, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
  glCreateBuffers(1, &own_counter);
  glNamedBufferStorage(own_counter, 16, nullptr, 0);
  glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, own_counter);
  for (int k = 0; k < 3; ++k) {
    Camera c = s.camera;
    c.position.x += 0.01f * k;
    moving.set_camera(c);
    moving.draw(t.fbo, size, size, true);
  }
  // draw() reads the objects' lattices without their visibility and distance (a shader of its
  // own, renderer.cpp): its colour is render()'s, from the same lattices (a renderer of its
  // own, moved the same way: the fill is the same).
  EXPECT_GT(moving.stats().surface_cache_samples, 0u);
  EXPECT_EQ(moving.stats().shadow_cache_fills, 1u);
  {
    Renderer rendered(s);
    Frame last;
    for (int k = 0; k < 3; ++k) {
      Camera c = s.camera;
      c.position.x += 0.01f * k;
      rendered.set_camera(c);
      last = rendered.render();
    }
    EXPECT_EQ(rendered.stats().shadow_cache_fills, 1u);
    EXPECT_EQ(rendered.stats().surface_cache_samples, moving.stats().surface_cache_samples);
    EXPECT_LE(worst_difference(t.color, size, last), 1);
  }
  GLint image = 0, access = 0, format = 0, counter = 0;
  glGetIntegeri_v(GL_IMAGE_BINDING_NAME, 2, &image);
  glGetIntegeri_v(GL_IMAGE_BINDING_ACCESS, 2, &access);
  glGetIntegeri_v(GL_IMAGE_BINDING_FORMAT, 2, &format);
  glGetIntegeri_v(GL_ATOMIC_COUNTER_BUFFER_BINDING, 0, &counter);
  EXPECT_EQ(static_cast<GLuint>(image), own_image);
  EXPECT_EQ(access, GL_READ_WRITE);
  EXPECT_EQ(format, GL_R32UI);
  EXPECT_EQ(static_cast<GLuint>(counter), own_counter);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
  glDeleteTextures(1, &own_image);
  glDeleteBuffers(1, &own_counter);
  glDeleteVertexArrays(1, &vao);
}

// A caller's framebuffer without a depth buffer (a colour-only target an app composites
// itself): the receiver's two draws with the half-resolution samples tell their pixels apart
// by depth (docs/rendering.md), so there it is drawn once; the composite is render()'s. One
// object over the plane, so that no depth test is needed to order them, and a penumbra tens
// of pixels wide, where most pixels take the samples' answer (CoarseReceiver tests).
TEST(Embedding, CallersFramebufferWithoutDepthGetsTheSameComposite) {
  test::gl_context();
  const int size = 160;
  Scene s = test::sphere_wide_penumbra(size, "fuzzy");
  s.render.shadow_cache = false;
  Renderer r(s);
  const Frame offscreen = r.render();
  ASSERT_TRUE(r.stats().coarse_receiver);
  CallerTarget t(size, size, /*with_depth=*/false);
  Renderer d(s);
  d.draw(t.fbo, size, size, true);
  EXPECT_LE(worst_difference(t.color, size, offscreen), 1);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// A caller's stencil test, on and closed (function GL_EQUAL 1, write mask 0), over a target
// without a stencil buffer, where it passes everything: the objects' shading, whose G-buffer
// has a stencil (the two draws with the objects' half-resolution samples), turns it off for
// its own passes, so the composite is the offscreen frame's, and draw() leaves the caller's
// stencil state as it found it.
TEST(Embedding, CallersStencilStateNeitherBlocksNorIsLost) {
  test::gl_context();
  const int size = 96;
  Scene s = test::sphere_over_plane(size, 0.45f, 0.25f, 0.8f, 16, "fuzzy");
  test::view_sphere_from_the_side(s);
  s.render.shadow_cache = false;
  Renderer r(s);
  const Frame offscreen = r.render();
  ASSERT_TRUE(r.stats().deferred_objects && r.stats().coarse_objects);
  CallerTarget t(size, size);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_EQUAL, 1, 0x0F);
  glStencilMask(0x00);
  glStencilOp(GL_KEEP, GL_INCR, GL_DECR);
  // As the GL reports them before draw() (a reference is read back clamped to the bound
  // framebuffer's stencil bits, none here).
  const GLenum names[7] = {GL_STENCIL_FUNC, GL_STENCIL_REF, GL_STENCIL_VALUE_MASK, GL_STENCIL_WRITEMASK,
                           GL_STENCIL_FAIL, GL_STENCIL_PASS_DEPTH_FAIL, GL_STENCIL_PASS_DEPTH_PASS};
  GLint before[7], after[7];
  for (int k = 0; k < 7; ++k) glGetIntegerv(names[k], &before[k]);
  EXPECT_EQ(before[0], GL_EQUAL);
  EXPECT_EQ(before[3], 0);
  Renderer d(s);
  d.draw(t.fbo, size, size, true);
  ASSERT_TRUE(d.stats().coarse_objects);
  EXPECT_LE(worst_difference(t.color, size, offscreen), 1);
  EXPECT_TRUE(glIsEnabled(GL_STENCIL_TEST));
  for (int k = 0; k < 7; ++k) {
    glGetIntegerv(names[k], &after[k]);
    EXPECT_EQ(after[k], before[k]) << "stencil state " << k;
  }
  glDisable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 0, 0xFF);
  glStencilMask(0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// A caller's target of another size than the scene's: the photo (kept at the scene's size) is
// stretched over it, each pixel sampling it at its own place. A photo of two flat halves, and a
// target twice the scene's size: where the frame is flat 2 pixels all round, the target's 2x2
// pixels over it are the frame's, give or take a code value (sRGB decode and encode).
TEST(Embedding, TargetOfAnotherSizeStretchesThePhoto) {
  test::gl_context();
  const int size = 64;
  Scene s = test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  std::vector<std::uint8_t> photo(size * size * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool left = x < size / 2;
      std::uint8_t* p = &photo[3 * (y * size + x)];
      p[0] = left ? 40 : 200;
      p[1] = left ? 80 : 150;
      p[2] = left ? 120 : 100;
    }
  Renderer r(s);
  r.set_background(photo.data(), size, size);
  const Frame frame = r.render();
  const int big = 2 * size;
  CallerTarget t(big, big);
  Renderer d(s);
  d.set_background(photo.data(), size, size);
  d.draw(t.fbo, big, big, true);
  std::vector<std::uint8_t> rgba(big * big * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(t.color, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(rgba.size()), rgba.data());
  int flat = 0, worst = 0, photo_pixels = 0;
  for (int y = 2; y + 2 < size; ++y)
    for (int x = 2; x + 2 < size; ++x) {
      const std::uint8_t* f = &frame.composite[3 * (y * size + x)];
      bool same = true;
      for (int dy = -2; same && dy <= 2; ++dy)
        for (int dx = -2; same && dx <= 2; ++dx)
          same = std::equal(f, f + 3, &frame.composite[3 * ((y + dy) * size + x + dx)]);
      if (!same) continue;
      ++flat;
      photo_pixels += std::equal(f, f + 3, &photo[3 * (y * size + x)]);
      for (int sy = 0; sy < 2; ++sy)
        for (int sx = 0; sx < 2; ++sx)
          for (int c = 0; c < 3; ++c) {
            const int gy = big - 1 - (2 * y + sy);  // GL rows bottom up
            worst = std::max(worst, std::abs(rgba[4 * (gy * big + 2 * x + sx) + c] - f[c]));
          }
    }
  EXPECT_GT(flat, size * size / 2);
  EXPECT_GT(photo_pixels, size * size / 4);  // the lit photo itself, on both halves
  EXPECT_LE(worst, 1);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// A caller's scissor clips what draw() writes into the caller's framebuffer and nothing of
// fss's own passes: inside the box the pixels are those of a draw without it (the shadow maps,
// the half-resolution receiver's samples and the deferred G-buffer drawn whole), outside it the
// caller's pixels stay, and the scissor is the caller's again after. Every technique path
// that draws into a texture of its own: the default fuzzy (deferred, half-resolution
// receiver) and `hard` (forward).
TEST(Embedding, CallersScissorClipsOnlyItsFramebuffer) {
  test::gl_context();
  const int size = 64;
  for (const char* technique : {"fuzzy", "hard"}) {
    Scene s = test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, technique);
    s.camera.projection = Camera::Projection::Perspective;
    s.camera.position = {1.5f, 1.5f, 1.5f};
    s.camera.target = {0.0f, 0.3f, 0.0f};
    s.camera.up = {0.0f, 1.0f, 0.0f};
    std::vector<std::uint8_t> pixels[2];
    for (int k = 0; k < 2; ++k) {
      CallerTarget t(size, size);
      const float caller_colour[4] = {0.25f, 0.5f, 0.75f, 1.0f};
      glClearNamedFramebufferfv(t.fbo, GL_COLOR, 0, caller_colour);
      glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
      if (k == 1) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(8, 12, 30, 40);
      }
      Renderer r(s);
      r.draw(t.fbo, size, size, true);
      if (k == 1) {
        EXPECT_TRUE(glIsEnabled(GL_SCISSOR_TEST)) << technique;
        GLint box[4] = {0, 0, 0, 0};
        glGetIntegerv(GL_SCISSOR_BOX, box);
        EXPECT_EQ(box[0], 8);
        EXPECT_EQ(box[1], 12);
        EXPECT_EQ(box[2], 30);
        EXPECT_EQ(box[3], 40);
        EXPECT_TRUE(r.stats().deferred_objects == (std::string(technique) == "fuzzy")) << technique;
        glDisable(GL_SCISSOR_TEST);
      }
      pixels[k].resize(static_cast<std::size_t>(size) * size * 4);
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glGetTextureImage(t.color, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(pixels[k].size()),
                        pixels[k].data());
    }
    // The caller's clear colour in its target's bytes (sRGB-encoded), read from a pixel the
    // box leaves out.
    const std::uint8_t* outside = &pixels[1][0];
    int inside_differ = 0, outside_kept = 0, outside_count = 0, drawn = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const std::size_t i = 4 * (static_cast<std::size_t>(y) * size + x);
        const bool in = x >= 8 && x < 38 && y >= 12 && y < 52;
        bool same = true, caller = true;
        for (int c = 0; c < 3; ++c) {
          same = same && pixels[0][i + c] == pixels[1][i + c];
          caller = caller && pixels[1][i + c] == outside[c];
        }
        if (in) {
          inside_differ += !same;
          drawn += !caller;
        } else {
          ++outside_count;
          outside_kept += caller;
        }
      }
    EXPECT_EQ(inside_differ, 0) << technique;
    EXPECT_EQ(outside_kept, outside_count) << technique;
    EXPECT_GT(drawn, 200) << technique;  // the box holds the sphere and its shadow
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

}  // namespace
}  // namespace fss
