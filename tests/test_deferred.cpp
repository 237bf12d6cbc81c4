// The deferred object pass (render.deferred_objects; docs/rendering.md, "The deferred object
// pass"): with the maps fresh and a technique of more than 8 lookups a point, the objects'
// surfaces go into a G-buffer and each object pixel runs the technique once. The picture is
// the forward pass's to the byte, in render() and in draw() into a caller's framebuffer,
// wherever an object is half under the receiver, mirrored, or an open mesh shows its inside.
#include <epoxy/gl.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "fss/renderer.h"
#include "test_util.h"

namespace fss {
namespace {

// The sphere scene seen from the side, the sphere sunk a third into the plane (the receiver
// hides its bottom), beside CGAL's bunny (an open scan, its inside seen through its holes).
Scene deferred_scene(const std::string& technique, bool deferred) {
  Scene s = test::sphere_over_plane(96, 0.15f, 0.25f, 0.8f, 16, technique);
  test::view_sphere_from_the_side(s);
  s.camera.target = {0.0f, 0.2f, 0.0f};
  Object bunny;
  bunny.mesh = test::data_dir() / "meshes" / "bunny00.off";
  bunny.fit_height = 0.4f;
  bunny.position = {0.35f, 0.0f, -0.3f};
  s.objects.push_back(bunny);
  s.render.deferred_objects = deferred;
  // The receiver's half-resolution samples skip the pixels only objects show where the
  // G-buffer is drawn first (renderer.cpp, coarse_pass): the receiver's pixels around them then
  // run the technique themselves, which a forward frame interpolates. Off here, so that the
  // two paths' pictures compare to the byte; test_coarse_receiver.cpp checks the skip.
  s.render.coarse_receiver = false;
  // The same for the objects' own samples (render.coarse_objects), which interpolate between
  // pixels; test_coarse_objects.cpp bounds what that changes.
  s.render.coarse_objects = false;
  return s;
}

void expect_same(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_EQ(differ, 0u) << what;
}

}  // namespace

TEST(Deferred, SamePictureAsTheForwardPass) {
  test::gl_context();
  for (const char* technique : {"fuzzy", "pcss"}) {
    Renderer on(deferred_scene(technique, true)), off(deferred_scene(technique, false));
    // Mirrored in x: the GL's facing turns round with the winding.
    const glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
    // Then moved half out of the picture: the deferred pass's fullscreen draws run over the
    // objects' projected box only (renderer.cpp, objects_rect).
    const glm::mat4 edge = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 0.62f)) * mirror;
    for (int pass = 0; pass < 3; ++pass) {
      const Frame a = on.render(), b = off.render();
      const std::string what = std::string(technique) + (pass == 1 ? ", mirrored" : pass == 2 ? ", at the edge" : "");
      EXPECT_TRUE(on.stats().deferred_objects) << what;
      EXPECT_FALSE(off.stats().deferred_objects) << what;
      expect_same(a.composite, b.composite, what);
      EXPECT_EQ(a.shadow, b.shadow) << what;
      EXPECT_EQ(a.visibility, b.visibility) << what;
      EXPECT_EQ(a.distance, b.distance) << what;
      EXPECT_EQ(a.mask, b.mask) << what;
      on.set_object_transform(1, pass == 0 ? mirror : edge);
      off.set_object_transform(1, pass == 0 ? mirror : edge);
      on.invalidate_shadows();
      off.invalidate_shadows();
    }
  }
}

// Where it does not run: a technique of 8 lookups a point or fewer (its passes cost more
// than they spare), a frame whose maps are reused (it reads caches, no technique),
// multisampling. `sampled` with 16 parts takes 16 lookups a point, and runs it.
TEST(Deferred, OnlyForDearTechniquesWithFreshMapsAndOneSample) {
  test::gl_context();
  for (int parts : {4, 16}) {
    Scene s = deferred_scene("sampled", true);
    s.render.parts = parts;
    Renderer r(s);
    r.render();
    EXPECT_EQ(r.stats().deferred_objects, parts == 16) << parts << " parts";
  }
  {
    Renderer r(deferred_scene("hard", true));
    r.render();
    EXPECT_FALSE(r.stats().deferred_objects);
  }
  {
    Renderer r(deferred_scene("fuzzy", true));
    r.render();
    EXPECT_TRUE(r.stats().deferred_objects);
    Camera moved = deferred_scene("fuzzy", true).camera;
    moved.position.x += 0.01f;
    r.set_camera(moved);
    r.render();
    EXPECT_EQ(r.stats().shadow_passes, 1u);
    EXPECT_FALSE(r.stats().deferred_objects);
  }
  {
    Scene s = deferred_scene("fuzzy", true);
    s.render.msaa = 2;
    Renderer r(s);
    r.render();
    EXPECT_FALSE(r.stats().deferred_objects);
  }
}

// draw() into a caller's framebuffer (24-bit depth, a depth range of its own): the same
// bytes with the pass on and off, and the caller's depth range left as it was.
TEST(Deferred, DrawIntoCallersFramebufferIsTheSame) {
  test::gl_context();
  const int size = 96;
  GLuint color[2], depth[2], fbo[2];
  glCreateTextures(GL_TEXTURE_2D, 2, color);
  glCreateRenderbuffers(2, depth);
  glCreateFramebuffers(2, fbo);
  std::vector<std::uint8_t> pixels[2];
  for (int k = 0; k < 2; ++k) {
    glTextureStorage2D(color[k], 1, GL_SRGB8_ALPHA8, size, size);
    glNamedRenderbufferStorage(depth[k], GL_DEPTH_COMPONENT24, size, size);
    glNamedFramebufferTexture(fbo[k], GL_COLOR_ATTACHMENT0, color[k], 0);
    glNamedFramebufferRenderbuffer(fbo[k], GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth[k]);
    Renderer r(deferred_scene("fuzzy", k == 0));
    glBindFramebuffer(GL_FRAMEBUFFER, fbo[k]);
    glDepthRangef(0.0f, 0.75f);
    r.draw(fbo[k], size, size, true);
    EXPECT_EQ(r.stats().deferred_objects, k == 0);
    GLfloat range[2] = {0.0f, 0.0f};
    glGetFloatv(GL_DEPTH_RANGE, range);
    EXPECT_FLOAT_EQ(range[0], 0.0f);
    EXPECT_FLOAT_EQ(range[1], 0.75f);
    glDepthRangef(0.0f, 1.0f);
    pixels[k].resize(static_cast<std::size_t>(size) * size * 4);
    glGetTextureImage(color[k], 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(pixels[k].size()),
                      pixels[k].data());
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  expect_same(pixels[0], pixels[1], "draw()");
  glDeleteFramebuffers(2, fbo);
  glDeleteTextures(2, color);
  glDeleteRenderbuffers(2, depth);
}

}  // namespace fss
