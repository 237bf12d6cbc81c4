#include "fss/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <utility>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "fss/context.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/lights.h"
#include "gl/gl_util.h"
#include "shading/clusters.h"
#include "shading/receiver_cache.h"
#include "shading/shadow_history.h"
#include "shading/surface_cache.h"
#include "shadowmaps/caster_lod.h"
#include "shadowmaps/caster_hull.h"
#include "shadowmaps/shadow_maps.h"
#include "shadowmaps/shadow_region.h"
#include "techniques/technique.h"

namespace fss {

int Frame::region(std::size_t i) const {
  // Exact ends: the techniques give exactly 0 where every part is seen and exactly 1 where
  // none is (see visibility.glsl and docs/fuzzy-system.md).
  float s = shadow[i];
  if (s <= 0.0f) return 0;
  if (s >= 1.0f) return 2;
  return 1;
}

void camera_matrices(const Camera& cam, int width, int height, glm::mat4& view, glm::mat4& proj) {
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  if (cam.intrinsics) {
    // OpenCV: x_cam = R * X + t, camera x right, y down, z forward; GL eye: y up, z backward.
    // Rodrigues: rvec is the rotation axis times the angle in radians.
    const float angle = glm::length(cam.rvec);
    glm::mat4 rt = angle > 0.0f ? glm::rotate(glm::mat4(1.0f), angle, cam.rvec / angle)
                                : glm::mat4(1.0f);
    rt[3] = glm::vec4(cam.tvec, 1.0f);
    view = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, -1.0f)) * rt;
    // Pinhole projection with OpenCV's pixel centres (pixel i is centred on u = i, GL's on
    // x = i + 0.5): ndc_x = 2 (u + 0.5) / w - 1, ndc_y = 1 - 2 (v + 0.5) / h.
    const float fx = cam.intrinsics->x, fy = cam.intrinsics->y;
    const float cx = cam.intrinsics->z + 0.5f, cy = cam.intrinsics->w + 0.5f;
    const float n = cam.near_plane, f = cam.far_plane;
    proj = glm::mat4(0.0f);
    proj[0][0] = 2.0f * fx / width;
    proj[1][1] = 2.0f * fy / height;
    proj[2][0] = 1.0f - 2.0f * cx / width;
    proj[2][1] = 2.0f * cy / height - 1.0f;
    proj[2][2] = -(f + n) / (f - n);
    proj[2][3] = -1.0f;
    proj[3][2] = -2.0f * f * n / (f - n);
    return;
  }
  view = glm::lookAt(cam.position, cam.target, cam.up);
  if (cam.projection == Camera::Projection::Orthographic) {
    const float h = cam.half_height;
    proj = glm::ortho(-h * aspect, h * aspect, -h, h, cam.near_plane, cam.far_plane);
  } else {
    proj = glm::perspective(glm::radians(cam.fov_y), aspect, cam.near_plane, cam.far_plane);
  }
}

namespace {

// RGB8 top-first -> RGBA8 bottom-first (GL's row order).
std::vector<std::uint8_t> to_gl_rows(const std::uint8_t* rgb, int w, int h) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = rgb + static_cast<std::size_t>(h - 1 - y) * w * 3;
    std::uint8_t* dst = out.data() + static_cast<std::size_t>(y) * w * 4;
    for (int x = 0; x < w; ++x) {
      dst[4 * x] = src[3 * x];
      dst[4 * x + 1] = src[3 * x + 1];
      dst[4 * x + 2] = src[3 * x + 2];
      dst[4 * x + 3] = 255;
    }
  }
  return out;
}

// Texture unit of an object's base colour texture: above the shadow maps (0) and the
// technique's units (1 on).
constexpr int kBaseColorUnit = 8;
// The receiver's shadow cache (shading/receiver_cache.h).
constexpr int kReceiverCacheUnit = 9;
// The deferred object pass's six textures: the G-buffer's world, normal, albedo and depth, then
// the shaded colour and AOVs (bind_gbuffer_textures).
constexpr int kGbufferUnit = 10;
// The coarse receiver's per-part classes (receiver.frag, u_coarse_parts): after those six.
constexpr int kCoarsePartsUnit = kGbufferUnit + 6;
// Its longest side: twice the maps' side (half a texel at the finest footprint over one
// part's shadow), but no more than the output's longest side: the fill runs the technique once
// per texel, and a cache of more texels than the picture has pixels would cost more than the
// frames it saves (on llvmpipe a 2048 x 2048 fuzzy fill takes seconds).
int receiver_cache_max_side(int map_size, int width, int height) {
  return std::clamp(std::min(2 * map_size, 2 * std::max(width, height)), 16, 4096);
}

// The scissor test and box: a caller's (draw() into its framebuffer) clips only the passes
// into that framebuffer, never fss's own (the shadow maps, caches, G-buffer), which would
// otherwise be drawn in part and shade the whole picture wrongly.
struct ScissorState {
  GLboolean enabled = GL_FALSE;
  GLint box[4] = {0, 0, 0, 0};
  static ScissorState current() {
    ScissorState s;
    s.enabled = glIsEnabled(GL_SCISSOR_TEST);
    glGetIntegerv(GL_SCISSOR_BOX, s.box);
    return s;
  }
  void apply() const {
    glScissor(box[0], box[1], box[2], box[3]);
    enabled ? glEnable(GL_SCISSOR_TEST) : glDisable(GL_SCISSOR_TEST);
  }
};

// The stencil test, front and back: whether it is on, then per face the function, reference,
// value mask, write mask and the three operations. fss's G-buffer has a stencil (the deferred
// object pass's two draws), so its passes into it turn a caller's test off and put it back.
struct StencilState {
  static constexpr GLenum kFront[7] = {GL_STENCIL_FUNC, GL_STENCIL_REF, GL_STENCIL_VALUE_MASK,
                                       GL_STENCIL_WRITEMASK, GL_STENCIL_FAIL,
                                       GL_STENCIL_PASS_DEPTH_FAIL, GL_STENCIL_PASS_DEPTH_PASS};
  static constexpr GLenum kBack[7] = {GL_STENCIL_BACK_FUNC, GL_STENCIL_BACK_REF,
                                      GL_STENCIL_BACK_VALUE_MASK, GL_STENCIL_BACK_WRITEMASK,
                                      GL_STENCIL_BACK_FAIL, GL_STENCIL_BACK_PASS_DEPTH_FAIL,
                                      GL_STENCIL_BACK_PASS_DEPTH_PASS};
  GLboolean enabled = 0;
  GLint front[7] = {}, back[7] = {};
  static StencilState current() {
    StencilState s;
    s.enabled = glIsEnabled(GL_STENCIL_TEST);
    for (int k = 0; k < 7; ++k) {
      glGetIntegerv(kFront[k], &s.front[k]);
      glGetIntegerv(kBack[k], &s.back[k]);
    }
    return s;
  }
  void apply() const {
    enabled ? glEnable(GL_STENCIL_TEST) : glDisable(GL_STENCIL_TEST);
    for (const auto& [face, v] : {std::pair{GL_FRONT, front}, std::pair{GL_BACK, back}}) {
      glStencilFuncSeparate(face, v[0], v[1], static_cast<GLuint>(v[2]));
      glStencilMaskSeparate(face, static_cast<GLuint>(v[3]));
      glStencilOpSeparate(face, v[4], v[5], v[6]);
    }
  }
};

// Saves and restores the GL state that draw() changes, so that the library behaves inside a
// caller's context.
struct StateGuard {
  // fss's units: the maps, the depth bounds, the technique's first (Technique::bind: the
  // fuzzy table, 2D or 3D), the base colour, the receiver cache, the deferred object pass's
  // six textures and the coarse receiver's parts.
  static constexpr int kUnitCount = 12;
  static constexpr int kUnits[kUnitCount] = {0, 1, 2, kBaseColorUnit, kReceiverCacheUnit,
                                             kGbufferUnit, kGbufferUnit + 1, kGbufferUnit + 2,
                                             kGbufferUnit + 3, kGbufferUnit + 4, kGbufferUnit + 5,
                                             kCoarsePartsUnit};
  GLint fbo = 0, read_fbo = 0, program = 0, vao = 0, viewport[4] = {0, 0, 0, 0}, active = 0;
  // Shader storage: the parts (0), the vertex cache (1) and the surface cache's (2-6).
  static constexpr int kStorageBindings = 7;
  GLint ssbo = 0, ssbos[kStorageBindings] = {}, depth_func = GL_LESS, cull_mode = GL_BACK;
  // The shadow history's image units and atomic counter binding (shading/shadow_history.h).
  struct ImageUnit {
    GLint name = 0, level = 0, layered = 0, layer = 0, access = GL_READ_ONLY, format = GL_R32F;
  } images[4];
  GLint atomic = 0, atomic0 = 0;
  GLint tex2d[kUnitCount] = {}, tex_array[kUnitCount] = {}, tex3d[kUnitCount] = {};
  GLint blend_src_rgb = GL_ONE, blend_dst_rgb = GL_ZERO, blend_src_a = GL_ONE, blend_dst_a = GL_ZERO;
  GLfloat offset_factor = 0.0f, offset_units = 0.0f;
  GLboolean depth = 0, blend = 0, cull = 0, srgb = 0, depth_mask = 1, offset_fill = 0;
  GLboolean color_mask[4] = {1, 1, 1, 1};
  StencilState stencil = StencilState::current();
  ScissorState scissor = ScissorState::current();
  StateGuard() {
    glGetBooleanv(GL_COLOR_WRITEMASK, color_mask);
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo);
    glGetIntegerv(GL_CURRENT_PROGRAM, &program);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
    glGetIntegerv(GL_VIEWPORT, viewport);
    glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
    for (int u = 0; u < kUnitCount; ++u) {
      glActiveTexture(GL_TEXTURE0 + kUnits[u]);
      glGetIntegerv(GL_TEXTURE_BINDING_2D, &tex2d[u]);
      glGetIntegerv(GL_TEXTURE_BINDING_2D_ARRAY, &tex_array[u]);
      glGetIntegerv(GL_TEXTURE_BINDING_3D, &tex3d[u]);
    }
    glActiveTexture(active);
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_BINDING, &ssbo);
    for (int b = 0; b < kStorageBindings; ++b)
      glGetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, b, &ssbos[b]);
    for (GLuint u = 0; u < 4; ++u) {
      ImageUnit& i = images[u];
      glGetIntegeri_v(GL_IMAGE_BINDING_NAME, u, &i.name);
      glGetIntegeri_v(GL_IMAGE_BINDING_LEVEL, u, &i.level);
      glGetIntegeri_v(GL_IMAGE_BINDING_LAYERED, u, &i.layered);
      glGetIntegeri_v(GL_IMAGE_BINDING_LAYER, u, &i.layer);
      glGetIntegeri_v(GL_IMAGE_BINDING_ACCESS, u, &i.access);
      glGetIntegeri_v(GL_IMAGE_BINDING_FORMAT, u, &i.format);
    }
    glGetIntegerv(GL_ATOMIC_COUNTER_BUFFER_BINDING, &atomic);
    glGetIntegeri_v(GL_ATOMIC_COUNTER_BUFFER_BINDING, 0, &atomic0);
    glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
    glGetIntegerv(GL_CULL_FACE_MODE, &cull_mode);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask);
    glGetIntegerv(GL_BLEND_SRC_RGB, &blend_src_rgb);
    glGetIntegerv(GL_BLEND_DST_RGB, &blend_dst_rgb);
    glGetIntegerv(GL_BLEND_SRC_ALPHA, &blend_src_a);
    glGetIntegerv(GL_BLEND_DST_ALPHA, &blend_dst_a);
    glGetFloatv(GL_POLYGON_OFFSET_FACTOR, &offset_factor);
    glGetFloatv(GL_POLYGON_OFFSET_UNITS, &offset_units);
    depth = glIsEnabled(GL_DEPTH_TEST);
    blend = glIsEnabled(GL_BLEND);
    cull = glIsEnabled(GL_CULL_FACE);
    srgb = glIsEnabled(GL_FRAMEBUFFER_SRGB);
    offset_fill = glIsEnabled(GL_POLYGON_OFFSET_FILL);
  }
  ~StateGuard() {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo);
    glUseProgram(program);
    glBindVertexArray(vao);
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    for (int u = 0; u < kUnitCount; ++u) {
      glActiveTexture(GL_TEXTURE0 + kUnits[u]);
      glBindTexture(GL_TEXTURE_2D, tex2d[u]);
      glBindTexture(GL_TEXTURE_2D_ARRAY, tex_array[u]);
      glBindTexture(GL_TEXTURE_3D, tex3d[u]);
    }
    glActiveTexture(active);
    for (int b = 0; b < kStorageBindings; ++b)
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, b, ssbos[b]);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, ssbo);
    for (GLuint u = 0; u < 4; ++u) {
      const ImageUnit& i = images[u];
      glBindImageTexture(u, i.name, i.level, i.layered ? GL_TRUE : GL_FALSE, i.layer, i.access, i.format);
    }
    glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, atomic0);
    glBindBuffer(GL_ATOMIC_COUNTER_BUFFER, atomic);
    glDepthFunc(depth_func);
    glCullFace(cull_mode);
    glDepthMask(depth_mask);
    glColorMask(color_mask[0], color_mask[1], color_mask[2], color_mask[3]);
    glBlendFuncSeparate(blend_src_rgb, blend_dst_rgb, blend_src_a, blend_dst_a);
    glPolygonOffset(offset_factor, offset_units);
    depth ? glEnable(GL_DEPTH_TEST) : glDisable(GL_DEPTH_TEST);
    blend ? glEnable(GL_BLEND) : glDisable(GL_BLEND);
    cull ? glEnable(GL_CULL_FACE) : glDisable(GL_CULL_FACE);
    srgb ? glEnable(GL_FRAMEBUFFER_SRGB) : glDisable(GL_FRAMEBUFFER_SRGB);
    offset_fill ? glEnable(GL_POLYGON_OFFSET_FILL) : glDisable(GL_POLYGON_OFFSET_FILL);
    stencil.apply();
    scissor.apply();
  }
};

// What a stage that runs the technique needs besides it (Renderer::Impl::with_technique).
struct Stage {
  bool history = false;  // it keeps the technique's answers between frames
  bool plane = false;    // it is a pass over the plane receiver
};

}  // namespace

struct Renderer::Impl {
  Scene scene;
  // The objects' world-space meshes: the casters' level of detail is remade from them when the
  // lights move (the maps' texels change size).
  SceneGeometry geometry;
  CasterBounds caster_bounds;  // what every part's frustum is fitted to
  // Where on a plane receiver a shadow can fall; outside it the receiver skips the technique.
  bool region_cull = false;
  ShadowRegion region;
  RenderStats stats;
  std::unique_ptr<Technique> technique;
  std::unique_ptr<ShadowMaps> maps;
  std::vector<gl::GpuMesh> objects;
  // Per object, the face the camera never sees (GL_BACK for a closed mesh facing out,
  // GL_FRONT for one facing in), or 0 for an open mesh whose inside may show.
  std::vector<GLenum> cull;
  // Per object its camera clusters (clusters.h; the index buffer is in their order) and the
  // ranges of them that this frame's camera pass draws (pre-pass and object pass alike).
  std::vector<std::vector<shading::Cluster>> clusters;
  std::vector<shading::ClusterDraw> cluster_draws;
  // Per object its mesh's bounding box (lo, hi), object space: what the deferred pass's
  // fullscreen draws are scissored to (objects_rect).
  std::vector<std::pair<glm::vec3, glm::vec3>> object_box;
  shading::ClusterDraw plain_draw;  // the surface cache's plain triangles, this object
  std::vector<glm::vec3> albedo;
  // Per object its base colour texture, or `white` (1x1, samples as exactly 1.0) when it has
  // none, so that the untextured path computes factor * 1.
  std::vector<GLuint> base_color;
  std::vector<gl::Texture> textures;
  gl::Texture white;
  // Per geometry item its motion (set_object_transform; identity = where the file puts it)
  // and the inverse transpose that moves its normals.
  std::vector<glm::mat4> motion;
  std::vector<glm::mat3> normal_matrix;
  std::vector<ShadowCaster> casters;
  // Shadow-pass copies of the casters that the level of detail reduced (positions only), and
  // the levels of detail they were uploaded from.
  std::vector<gl::GpuMesh> caster_lods;
  std::vector<std::shared_ptr<const CasterLod>> caster_lod_sources;
  gl::GpuMesh receiver;
  gl::Program receiver_program, object_program, background_program, depth_program;
  gl::Program background_exact_program;  // background.frag, FSS_BACKGROUND_EXACT
  // The deferred object pass (object.frag's FSS_OBJECT_GBUFFER and FSS_OBJECT_DEFERRED,
  // gbuffer_depth.frag) and its surfaces: world position, normal, albedo (RGBA32F: the forward
  // pass's floats exactly) and depth.
  gl::Program object_gbuffer_program, object_deferred_program, gbuffer_depth_program,
      gbuffer_copy_program;
  gl::Framebuffer gbuffer_fbo, shaded_fbo;
  glm::ivec4 deferred_rect{0};  // this frame's objects_rect, the deferred draws' scissor
  gl::Texture gbuffer_world, gbuffer_normal, gbuffer_albedo, gbuffer_depth;
  // The shaded objects (colour and AOVs, floats) before they go into the target.
  gl::Texture shaded_color, shaded_aov;
  int gbuffer_w = 0, gbuffer_h = 0;
  // The scissor the frame's target passes use: the caller's in draw() (passes()).
  ScissorState target_scissor;
  // The receiver with the shadow history (shadow_history.glsl), compiled when first needed: a
  // receiver without its texture cache (a depth receiver). The plain one declares no images
  // nor counters: with them llvmpipe took 1.26x longer over a reused fuzzy frame (Elephant 106
  // against 84 ms), though the history's branch never ran.
  gl::Program receiver_history_program;
  // The receiver's first draw with the coarse samples: the pixels they answer, no technique
  // (receiver.frag, FSS_RECEIVER_SETTLE), compiled when first needed.
  gl::Program receiver_settle_program;
  // The plane receiver outside its shadow region's window rectangle (receiver_lit.frag),
  // compiled when first needed.
  gl::Program receiver_lit_program;
  // The objects while their surface cache answers (shading/surface_cache.h), the triangles
  // without a lattice: their vertices' values, no technique in the shader. Only while the maps are reused, so that a frame
  // whose maps were just drawn (the paper's frame) runs the shader it always ran.
  gl::Program object_cached_program;
  // The same for the triangles with a lattice (SurfaceCache::Draw), for render() and for
  // draw(), which writes only the colour: there the lattice reads skip the samples' visibility
  // and distance (a third fewer fetches).
  gl::Program object_lattice_program, object_lattice_composite_program;
  // The receiver while its texture cache answers: the cache or lit, no technique in the shader
  // at all. With the technique behind a branch that never ran there, the two-round blocker
  // search (src/fuzzy/features.cpp) made llvmpipe's reused fuzzy frame 1.15-1.2x longer on the
  // Bunny (164 and 174 against 143 and 142 ms, 20 frames): what a shader holds costs there
  // even where it does not run. With this variant: 140 and 137 ms.
  gl::Program receiver_cached_program;
  // The technique's output kept while the maps are reused (render.shadow_cache): filled on
  // the first frame that reuses them, read from then on until the maps are redrawn. The
  // receiver's over its shadow region, the objects' per vertex (one vec4 a vertex each).
  ReceiverCache receiver_cache;
  SurfaceCache::View receiver_view;  // the camera the texture was sized for, and its
  float receiver_nearest = 0.0f;     // distance to the texture's nearest point
  gl::Program cache_program, vertex_cache_program, surface_cache_program;
  bool cache_fitted = false;
  std::vector<gl::Buffer> vertex_shadow;
  bool vertex_cache_valid = false;
  // The objects' shadow on their surfaces, for techniques dearer than a few lookups a point.
  SurfaceCache surface_cache;
  ShadowHistory history;  // a depth receiver's per-pixel shadow from earlier frames
  // The plane receiver's technique at half resolution while the maps are fresh
  // (render.coarse_receiver, receiver_coarse.frag): RGBA16F at ceil(w / 2) x ceil(h / 2),
  // compiled and allocated on first use.
  gl::Program coarse_program;
  gl::Texture coarse_tex;
  gl::Texture coarse_parts;  // RG32UI, the same size: the parts each sample settled
  gl::Texture coarse_depth;  // what keeps the samples off the pixels only objects show
  gl::Framebuffer coarse_fbo;
  int coarse_w = 0, coarse_h = 0;
  gl::Program gbuffer_coarse_depth_program;
  // The objects' technique at half resolution from their G-buffer while they are shaded
  // deferred (render.coarse_objects, object_coarse.frag): the same size as the receiver's
  // samples, with their depth test (coarse_depth, the farthest G-buffer depth of a sample's
  // four pixels). The deferred pass's first draw takes the pixels they answer
  // (object.frag, FSS_OBJECT_SETTLE); all compiled and allocated on first use.
  gl::Program object_coarse_program, object_settle_program;
  gl::Texture object_coarse_tex, object_coarse_parts;
  gl::Framebuffer object_coarse_fbo;
  bool object_coarse_drawn = false;  // this frame's samples are there
  glm::vec3 camera_eye{0.0f};        // this frame's camera position, the samples' surface key
  bool history_counted = false;
  gl::Texture photo;  // SRGB8_ALPHA8 at the output size, GL row order
  int photo_w = 0, photo_h = 0;
  gl::VertexArray empty_vao;
  gl::GpuTimer shadow_timer, main_timer, cache_timer;
  bool shadows_dirty = true;
  // Offscreen target.
  gl::Framebuffer fbo;
  gl::Texture color, aov, depth;
  int target_w = 0, target_h = 0;
  // Multisampled target (render.msaa > 1), resolved into `fbo`; `photo_fbo` reads the photo
  // for the blit that fills every sample with it.
  gl::Framebuffer ms_fbo, photo_fbo;
  gl::Texture ms_color, ms_aov, ms_depth;

  void ensure_ms_target(int w, int h, int samples) {
    GLuint id;
    auto make = [&](gl::Texture& t, GLenum format) {
      glCreateTextures(GL_TEXTURE_2D_MULTISAMPLE, 1, &id);
      t = gl::Texture(id);
      glTextureStorage2DMultisample(id, samples, format, w, h, GL_TRUE);
    };
    make(ms_color, GL_SRGB8_ALPHA8);
    make(ms_aov, GL_RGBA32F);
    make(ms_depth, GL_DEPTH_COMPONENT32F);
    ms_fbo = gl::make_framebuffer({ms_color.get(), ms_aov.get()}, ms_depth.get(),
                                  fmt::format("multisampled ({} samples)", samples).c_str(), w, h);
    glCreateFramebuffers(1, &id);
    photo_fbo = gl::Framebuffer(id);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, photo.get(), 0);
    glNamedFramebufferReadBuffer(id, GL_COLOR_ATTACHMENT0);
  }

  // Every sample of the multisampled target starts as the photo's bytes (sRGB conversion
  // off: a raw copy), then the AOVs and depth are cleared.
  void fill_ms_with_photo(int w, int h) {
    glDisable(GL_FRAMEBUFFER_SRGB);
    glBlitNamedFramebuffer(photo_fbo.get(), ms_fbo.get(), 0, 0, w, h, 0, 0, w, h,
                           GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glEnable(GL_FRAMEBUFFER_SRGB);
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(ms_fbo.get(), GL_COLOR, 1, zero);
    const float one = 1.0f;
    glClearNamedFramebufferfv(ms_fbo.get(), GL_DEPTH, 0, &one);
  }

  // Resolves the samples into the single-sample target: the composite with sRGB conversion on
  // (averaged in linear space), the AOVs as plain averages.
  void resolve_ms(int w, int h) {
    for (int a = 0; a < 2; ++a) {
      const GLenum att = GL_COLOR_ATTACHMENT0 + a;
      glNamedFramebufferReadBuffer(ms_fbo.get(), att);
      glNamedFramebufferDrawBuffer(fbo.get(), att);
      glBlitNamedFramebuffer(ms_fbo.get(), fbo.get(), 0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT,
                             GL_NEAREST);
    }
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(fbo.get(), 2, bufs);
  }

  void ensure_target(int w, int h) {
    if (fbo && w == target_w && h == target_h) return;
    color = gl::make_texture(GL_SRGB8_ALPHA8, w, h);
    aov = gl::make_texture(GL_RGBA32F, w, h);
    depth = gl::make_texture(GL_DEPTH_COMPONENT32F, w, h);
    fbo = gl::make_framebuffer({color.get(), aov.get()}, depth.get(), "offscreen", w, h);
    target_w = w;
    target_h = h;
  }

  void set_photo(const std::uint8_t* rgb, int w, int h) {
    const int W = scene.render.width, H = scene.render.height;
    Image fitted;
    if (w != W || h != H) {
      Image src{w, h, 3, std::vector<std::uint8_t>(rgb, rgb + static_cast<std::size_t>(w) * h * 3)};
      fitted = resize_rgb(src, W, H);
      rgb = fitted.pixels.data();
    }
    std::vector<std::uint8_t> rows = to_gl_rows(rgb, W, H);
    if (!photo || photo_w != W || photo_h != H) {
      photo = gl::make_linear_texture(GL_SRGB8_ALPHA8, W, H);
      photo_w = W;
      photo_h = H;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(photo.get(), 0, 0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  }

  // The shared GLSL, the technique's and then `main`: every stage that runs the technique,
  // with shadow_history.glsl for a history stage and receiver_plane.glsl (the plane
  // receiver's rectangle and shadow region) for a plane one.
  std::vector<gl::ShaderSource> with_technique(const char* main, Stage stage = {}) const {
    std::vector<gl::ShaderSource> files = {
        "src/shadowmaps/parts.glsl", "src/visibility/visibility.glsl",
        {"the techniques' widest kernel (techniques/technique.h)",
         fmt::format("const float fss_max_kernel_fraction = {:.9g};\n", kMaxKernelFraction)},
        // The programs are built again whenever the part count changes (build_shadowing), so
        // a technique may choose its code by it at compile time: on llvmpipe a branch on the
        // uniform fss_part_count made both sides cost (smooth_visibility's blocker search).
        {"the part count the programs are built for",
         fmt::format("#define FSS_PART_COUNT {}\n", maps->count())}};
    if (std::string g = technique->generated_glsl(); !g.empty())
      files.emplace_back(technique->name() + " technique's generated GLSL", std::move(g));
    for (auto& f : technique->shader_files()) files.push_back(f);
    if (stage.history) files.push_back("src/shading/shadow_history.glsl");
    // The plane receiver's passes share its rectangle and region (set_plane_uniforms).
    if (stage.plane) files.push_back("src/shading/receiver_plane.glsl");
    // The half-resolution samples' lookups (receiver.frag, object.frag, object_coarse.frag).
    files.push_back("src/shading/coarse_samples.glsl");
    files.push_back(main);
    return files;
  }

  void build_programs() {
    // The plain receiver is the one a frame with fresh maps draws (the cached and history
    // variants answer the others): it holds the half-resolution lookup only where the
    // technique uses it, which the programs are rebuilt for when it changes.
    receiver_program = gl::make_program(
        {{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
         {GL_FRAGMENT_SHADER, with_technique("src/shading/receiver.frag", {.plane = true})}},
        std::string(kReceiverDefines) +
            (coarse_receiver() ? "#define FSS_RECEIVER_COARSE 1\n#define FSS_PART_SKIP 1\n" : ""));
    receiver_history_program = gl::Program();
    receiver_cached_program = gl::Program();
    receiver_settle_program = gl::Program();
    receiver_lit_program = gl::Program();
    object_program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
                                       {GL_FRAGMENT_SHADER, with_technique("src/shading/object.frag")}},
                                      object_defines());
    object_cached_program = gl::Program();
    object_gbuffer_program = gl::Program();
    object_deferred_program = gl::Program();
    object_lattice_program = gl::Program();
    object_lattice_composite_program = gl::Program();
    background_program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
                                           {GL_FRAGMENT_SHADER, {"src/shading/background.frag"}}});
    background_exact_program = gl::Program();  // compiled on the first draw() that needs it
    depth_program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
                                      {GL_FRAGMENT_SHADER, {"src/shading/depth_only.frag"}}});
    // Compiled on the first fill (ensure_cache_programs): a still never needs them.
    cache_program = gl::Program();
    vertex_cache_program = gl::Program();
    surface_cache_program = gl::Program();
    coarse_program = gl::Program();
    gbuffer_coarse_depth_program = gl::Program();
    object_coarse_program = gl::Program();
    object_settle_program = gl::Program();
  }

  // A variant of the `pass` ("object" or "receiver") shader, compiled on first use into
  // `program`: src/shading/<pass>.frag with FSS_<PASS>_<WHAT> defined ("HISTORY": with the
  // shadow history; "CACHED": the receiver from its texture cache alone, the objects from
  // their surface lattices and vertices).
  GLuint pass_variant(gl::Program& program, const std::string& pass, const char* what,
                      const char* extra = "") {
    if (!program) {
      std::string define = pass;
      for (char& c : define) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      const std::string frag = "src/shading/" + pass + ".frag";
      const Stage stage{.history = std::string_view(what) == "HISTORY", .plane = pass == "receiver"};
      program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
                                  {GL_FRAGMENT_SHADER, with_technique(frag.c_str(), stage)}},
                                 fmt::format("#define FSS_{}_{} 1\n{}", define, what, extra) +
                                     (pass == "object" ? object_defines() : kReceiverDefines));
    }
    return program.get();
  }

  // The receiver shaders' (receiver.frag and its cache's fill): the receivers are in no
  // shadow map (only the objects are casters, scene/geometry.cpp), which a technique may use
  // (smooth_visibility leaves its plane bias out).
  static constexpr const char* kReceiverDefines = "#define FSS_SURFACE_OFF_MAPS 1\n";

  // Whether framebuffer `fbo` (0: the default one) has a depth buffer.
  static bool has_depth_buffer(GLuint fbo) {
    const GLenum attachment = fbo == 0 ? GL_DEPTH : GL_DEPTH_ATTACHMENT;
    GLint type = GL_NONE, bits = 0;
    glGetNamedFramebufferAttachmentParameteriv(fbo, attachment, GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &type);
    if (type == GL_NONE) return false;
    glGetNamedFramebufferAttachmentParameteriv(fbo, attachment, GL_FRAMEBUFFER_ATTACHMENT_DEPTH_SIZE, &bits);
    return bits > 0;
  }

  // The object shaders' choices that depend on the technique: the cached frames' direct light
  // from the vertices (object.frag) for techniques of at most one lookup a part.
  std::string object_defines() const {
    return one_lookup_a_part() ? "#define FSS_VERTEX_DIRECT 1\n" : "";
  }

  // A technique of at most one lookup a part (hard, sampled, the paper's fuzzy system).
  bool one_lookup_a_part() const {
    return technique->lookups_per_point(maps->count()) <= maps->count();
  }

  void ensure_cache_programs() {
    if (cache_program) return;
    cache_program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
                                      {GL_FRAGMENT_SHADER, with_technique("src/shading/receiver_cache.frag")}},
                                     kReceiverDefines);
    // A vertex has no window position to key the techniques' per-pixel noise to: its index.
    vertex_cache_program = gl::make_program(
        {{GL_VERTEX_SHADER, with_technique("src/shading/vertex_cache.vert")}},
        "#define FSS_NOISE_COORD vec2(float(gl_VertexID % 4096), float(gl_VertexID / 4096))\n");
    // The surface lattices' samples likewise by their index (declared first: the noise key
    // needs it).
    surface_cache_program = gl::make_program(
        {{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
         {GL_FRAGMENT_SHADER, with_technique("src/shading/surface_cache.frag")}},
        "uniform uint u_sample_base;\n"
        "uniform int u_fill_width;\n"
        "#define FSS_FILL_ID (uint(gl_FragCoord.y) * uint(u_fill_width) + uint(gl_FragCoord.x))\n"
        "#define FSS_NOISE_KEY (u_sample_base + FSS_FILL_ID)\n"
        "#define FSS_NOISE_COORD vec2(float(FSS_NOISE_KEY % 4096u), float(FSS_NOISE_KEY / 4096u))\n");
  }

  void bind_shadowing(GLuint program, const glm::mat4& view_proj) {
    glUseProgram(program);
    glProgramUniformMatrix4fv(program, glGetUniformLocation(program, "u_view_proj"), 1, GL_FALSE,
                              glm::value_ptr(view_proj));
    glProgramUniform1f(program, glGetUniformLocation(program, "u_ambient"), scene.render.ambient);
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_part_count"), maps->count());
    glProgramUniform1f(program, glGetUniformLocation(program, "fss_normal_offset"),
                       scene.render.normal_offset);
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_filter_nearest"),
                       scene.render.shadow_filter == "nearest");
    glBindTextureUnit(0, maps->texture());
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_shadow_maps"), 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, maps->parts_buffer());
    if (maps->depth_bounds() != 0) {
      glBindTextureUnit(1, maps->depth_bounds());
      glProgramUniform1i(program, glGetUniformLocation(program, "fss_depth_bounds"), 1);
      const auto& levels = maps->depth_bounds_levels();
      glProgramUniform4iv(program, glGetUniformLocation(program, "fss_depth_bounds_level"),
                          static_cast<GLsizei>(levels.size()), glm::value_ptr(levels[0]));
      glProgramUniform1i(program, glGetUniformLocation(program, "fss_depth_bounds_levels"),
                         static_cast<int>(levels.size()));
    }
    technique->bind(program, 2);
  }

  std::size_t receiver_triangles = 0;
  void update_map_stats() {
    stats.triangles_drawn = stats.caster_triangles * maps->count() + stats.scene_triangles +
                            receiver_triangles;
    stats.shadow_map_bytes = maps->bytes();
    // A depth receiver is no plane; FSS_NO_REGION_CULL=1 turns the cull off (tests compare).
    const char* off = std::getenv("FSS_NO_REGION_CULL");
    region_cull = scene.receiver.depth.empty() && !(off && *off && *off != '0') &&
                  receiver_shadow_region(scene.receiver, maps->parts(), caster_bounds,
                                         technique->filter_reach_texels(maps->size()),
                                         scene.render.normal_offset, region);
    stats.shadow_region_w = region_cull ? std::max(region.hi.x - region.lo.x, 0.0f) : 0.0f;
    stats.shadow_region_h = region_cull ? std::max(region.hi.y - region.lo.y, 0.0f) : 0.0f;
    cache_fitted = region_cull && scene.render.shadow_cache && scene.receiver.enabled &&
                   receiver_cache.fit(region, scene.receiver, maps->parts(),
                                      receiver_cache_max_side(maps->size(), scene.render.width,
                                                              scene.render.height));
    if (!cache_fitted) receiver_cache.invalidate();
    stats.receiver_cache_w = cache_fitted ? receiver_cache.texels().x : 0;
    stats.receiver_cache_h = cache_fitted ? receiver_cache.texels().y : 0;
    stats.map_coverage = maps->coverage();
    stats.parts = maps->count();
    stats.shadow_map_size = maps->size();
    stats.layered_path = maps->path();
  }

  // The technique, its parts' shadow maps, the casters drawn into them and the programs that
  // read them: made for the scene's lights, again when set_lights changes the part count.
  void build_shadowing() {
    ShadowMapOptions mo;
    mo.size = scene.render.shadow_map_size;
    if (const char* gs = std::getenv("FSS_FORCE_GEOMETRY_SHADER"); gs && *gs && *gs != '0')
      mo.force_geometry_shader = true;
    maps = std::make_unique<ShadowMaps>(technique->parts(scene), caster_bounds, mo);
    build_casters();
    technique->prepare(scene);
    if (technique->needs_depth_bounds()) maps->enable_depth_bounds();
    build_programs();
  }

  // set_technique and set_lights with a new part count: `made` takes the technique's place and
  // everything made from it (maps, casters, programs) is built again for the scene as it is now.
  // Any failure (no parts, a system that does not compile) puts back the technique, the render
  // options and the lights it was given, rebuilt as they were, and rethrows: the renderer is
  // never left half-built.
  void rebuild(const char* caller, std::unique_ptr<Technique> made, RenderOptions old_render,
               std::vector<Light> old_lights) {
    StateGuard guard;
    std::unique_ptr<Technique> previous = std::exchange(technique, std::move(made));
    try {
      if (technique->parts(scene).empty())
        throw InputError(fmt::format("{}: {} gives no light parts for these lights", caller,
                                     scene.render.technique));
      build_shadowing();
    } catch (...) {
      scene.render = std::move(old_render);
      scene.lights = std::move(old_lights);
      technique = std::move(previous);
      build_shadowing();
      update_map_stats();
      throw;
    }
    ++stats.technique_builds;
    update_map_stats();
    stats.technique = technique->name();
    shadows_dirty = true;
  }

  // Per item, its vertices on its convex hull (shadowmaps/caster_hull.h), found once: a
  // motion is affine, so the moved hull's vertices are the moved mesh's hull's.
  std::vector<std::vector<std::uint32_t>> caster_hull;

  // What every part's frustum is fitted to: the casters' hull vertices where their motions put
  // them. The frusta, the bounding sphere and the shadow region are extremes of these points,
  // the same over the hull's vertices as over every vertex.
  void update_caster_bounds() {
    caster_bounds.points.clear();
    if (caster_hull.size() != geometry.items.size()) {
      caster_hull.assign(geometry.items.size(), {});
      for (std::size_t i = 0; i < geometry.items.size(); ++i)
        if (geometry.items[i].cast_shadows)
          caster_hull[i] = convex_hull_vertices(geometry.items[i].mesh.positions);
    }
    for (std::size_t i = 0; i < geometry.items.size(); ++i) {
      if (!geometry.items[i].cast_shadows) continue;
      const std::vector<glm::vec3>& positions = geometry.items[i].mesh.positions;
      for (const std::uint32_t k : caster_hull[i])
        caster_bounds.points.emplace_back(motion[i] * glm::vec4(positions[k], 1.0f));
    }
    const std::vector<glm::vec3>* all[1] = {&caster_bounds.points};
    bounding_sphere(all, caster_bounds.center, caster_bounds.radius);
  }

  // The shadow pass's casters: each caster object's own mesh, or its level of detail for
  // these parts' maps where that reduces it (shadowmaps/caster_lod.h). A level of detail that
  // was drawn before (lights moved within one tolerance step) keeps its GPU buffers.
  void build_casters() {
    std::vector<std::shared_ptr<const CasterLod>> lods;
    std::vector<gl::GpuMesh> uploads;
    uploads.reserve(geometry.items.size());  // `casters` points into it
    casters.clear();
    stats.caster_triangles = stats.caster_source_triangles = 0;
    stats.lod_tolerance = caster_tolerance(maps->parts(), scene.render.shadow_lod);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < geometry.items.size(); ++i) {
      if (!geometry.items[i].cast_shadows) continue;
      const Mesh& mesh = geometry.items[i].mesh;
      stats.caster_source_triangles += mesh.triangle_count();
      std::shared_ptr<const CasterLod> lod;
      // The level of detail is made in the mesh's own (uploaded) space: a motion that scales it
      // by s scales its deviation too.
      const glm::mat3 m(motion[i]);
      const float scale = std::max({glm::length(m[0]), glm::length(m[1]), glm::length(m[2])});
      if (stats.lod_tolerance > 0.0f && mesh.triangle_count() >= kMinLodTriangles)
        lod = cached_caster_lod(mesh, stats.lod_tolerance / scale);
      if (lod && lod->reduced) {
        const auto old = std::find(caster_lod_sources.begin(), caster_lod_sources.end(), lod);
        uploads.push_back(old != caster_lod_sources.end()
                              ? std::move(caster_lods[old - caster_lod_sources.begin()])
                              : gl::upload_positions(lod->mesh));
        lods.push_back(std::move(lod));
        casters.push_back({&uploads.back(), motion[i]});
        stats.caster_triangles += lods.back()->mesh.triangle_count();
      } else {
        casters.push_back({&objects[i], motion[i]});
        stats.caster_triangles += mesh.triangle_count();
      }
    }
    caster_lods = std::move(uploads);
    caster_lod_sources = std::move(lods);
    stats.lod_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    shadows_dirty = true;
  }

  // Every object's vertices through the technique (vertex_cache.vert), drawn as points with
  // the rasteriser off; the object pass reads them after the barrier.
  void fill_vertex_cache() {
    // Per object its vertices' shadow, written and read on the GPU only; made on the first fill.
    for (std::size_t i = vertex_shadow.size(); i < objects.size(); ++i) {
      GLuint id;
      glCreateBuffers(1, &id);
      vertex_shadow.emplace_back(id);
      // Two vec4 a vertex (vertex_cache.vert): shadow, visibility, distance; direct light.
      glNamedBufferStorage(id, static_cast<GLsizeiptr>(std::max(objects[i].vertex_count, 1)) * 32,
                           nullptr, 0);
    }
    const GLuint prog = vertex_cache_program.get();
    bind_shadowing(prog, glm::mat4(1.0f));
    glEnable(GL_RASTERIZER_DISCARD);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      set_model(prog, i);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, vertex_shadow[i].get());
      glBindVertexArray(objects[i].vao.get());
      glDrawArrays(GL_POINTS, 0, objects[i].vertex_count);
    }
    glDisable(GL_RASTERIZER_DISCARD);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    vertex_cache_valid = true;
  }

  // The objects' vertex cache, for a technique of more than one lookup a point. For one
  // (`hard`) the object pass's own lookup costs less than the cache's loads in the vertex
  // shader, which llvmpipe runs on one thread: paired runs at 1280x720, `hard` with its map
  // reused, Boboboy 95-101 -> 80-86 ms, Dog 84 -> 78, Elephant unchanged (22.7-25.0 against
  // 23.4-23.6).
  bool vertex_cache_pays() const { return technique->lookups_per_point(maps->count()) > 1; }

  // A technique dearer per point than reading a cache (ShadowHistory::kLookupCost): while the
  // maps are reused it gets the objects' lattices and a receiver texture sized by the camera.
  bool dear_technique() const {
    return technique->lookups_per_point(maps->count()) > ShadowHistory::kLookupCost;
  }

  // The receiver's texture sized for the camera at `eye`: for a technique dearer than a few
  // lookups a point its texels need be no finer than the samples of the objects' lattices,
  // 0.75 pixels where the cached rectangle comes nearest the camera (nor finer than
  // receiver_cache_texels makes them). A camera far from a large region no longer fills
  // texels it cannot tell apart: at 1280x720 the default fuzzy's 2048^2 texture took llvmpipe
  // 4.4 s to fill. The cheap techniques keep the maps' resolution: their fill is cheap, and
  // their hard steps blur across a texel (hard: shadow RMSE 0.023 against the direct frame
  // with 0.75-pixel texels at 128 pixels, 0.00002 with the maps').
  void fit_receiver_cache(const SurfaceCache::View& eye) {
    const bool dear = dear_technique();
    const glm::vec4 r = receiver_cache.rect();
    float nearest = 1.0f;
    if (!eye.orthographic) {
      const glm::vec3 d = eye.eye - region.origin;
      const glm::vec2 q(std::clamp(glm::dot(d, region.u), r.x, r.z),
                        std::clamp(glm::dot(d, region.v), r.y, r.w));
      nearest = std::max(glm::length(eye.eye - (region.origin + q.x * region.u + q.y * region.v)), 1e-4f);
    }
    receiver_cache.fit(region, scene.receiver, maps->parts(),
                       receiver_cache_max_side(maps->size(), scene.render.width, scene.render.height),
                       dear ? SurfaceCache::kSpacing * eye.pixel * nearest : 0.0f);
    receiver_view = eye;
    receiver_nearest = nearest;
    stats.receiver_cache_w = receiver_cache.texels().x;
    stats.receiver_cache_h = receiver_cache.texels().y;
  }

  // Every object's surface lattices laid out for the camera at `eye` and filled
  // (surface_cache.frag, after the vertex cache: the layout reads it).
  void fill_surface_cache(const SurfaceCache::View& eye) {
    std::vector<SurfaceCache::Object> list(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i)
      list[i] = {&geometry.items[i].mesh, &objects[i], motion[i], cull[i] == 0,
                 vertex_shadow[i].get(), &clusters[i]};
    surface_cache.layout(list, eye);
    bind_shadowing(surface_cache_program.get(), glm::mat4(1.0f));
    surface_cache.fill(surface_cache_program.get(), empty_vao.get(),
                       [this](GLuint program, std::size_t i) { set_model(program, i); });
    stats.surface_cache_samples = surface_cache.samples();
    stats.surface_cache_bytes = surface_cache.bytes();
    stats.surface_cache_triangles = surface_cache.lattice_triangles();
  }

  // Whether this frame shades the objects deferred (draw_gbuffer, draw_deferred_objects): while
  // the maps are fresh (the reused frames read caches, no technique), for a technique of more
  // than 8 lookups a point, into a single-sample target (a G-buffer texel is one pixel, not one
  // sample), unless render.deferred_objects is off. A forward pass runs the technique over
  // every small triangle's whole block of pixels (a 2x2 quad on a GPU, larger on llvmpipe);
  // this runs it once a pixel. Paired runs at 1280x720, maps re-rendered, on llvmpipe
  // (docs/rendering.md, "The deferred object pass"): fuzzy:16 Elephant 329-340 -> 275-292 ms,
  // Boboboy 488-513 -> 317-332; sampled:64 Elephant 589-608 -> 552-565, Boboboy 726-746 ->
  // 603-607; sampled:16 neutral on the Elephant (169-185 against 168-176), Boboboy 236-248 ->
  // 211-216. For `hard` (one lookup) its passes cost more than they spare: Elephant 29-30 ->
  // 38-41 ms.
  static constexpr int kDeferredFromLookups = 8;
  bool deferred_objects(GLuint target, bool offscreen, bool surface_cached, bool use_history) const {
    if (!scene.render.deferred_objects || objects.empty() || surface_cached || use_history) return false;
    if (technique->lookups_per_point(maps->count()) <= kDeferredFromLookups) return false;
    if (offscreen) return !ms_fbo;
    GLint samples = 0;
    glGetNamedFramebufferParameteriv(target, GL_SAMPLES, &samples);
    return samples <= 1;
  }

  void ensure_gbuffer(int w, int h) {
    if (gbuffer_fbo && w == gbuffer_w && h == gbuffer_h) return;
    gbuffer_world = gl::make_texture(GL_RGBA32F, w, h);
    gbuffer_normal = gl::make_texture(GL_RGBA32F, w, h);
    gbuffer_albedo = gl::make_texture(GL_RGBA32F, w, h);
    // With a stencil: the deferred pass's two draws with the objects' coarse samples
    // (shade_gbuffer) mark there the pixels the first one answered.
    gbuffer_depth = gl::make_texture(GL_DEPTH32F_STENCIL8, w, h);
    gbuffer_fbo = gl::make_framebuffer({gbuffer_world.get(), gbuffer_normal.get(), gbuffer_albedo.get()},
                                       gbuffer_depth.get(), "deferred object pass", w, h);
    shaded_color = gl::make_texture(GL_RGBA32F, w, h);
    shaded_aov = gl::make_texture(GL_RGBA32F, w, h);
    // Its depth test reads the G-buffer's depth (draw_gbuffer).
    shaded_fbo = gl::make_framebuffer({shaded_color.get(), shaded_aov.get()}, gbuffer_depth.get(),
                                      "deferred shading", w, h);
    gbuffer_w = w;
    gbuffer_h = h;
  }

  // The first `count` of the G-buffer's and shaded textures on units kGbufferUnit on, and
  // `program`'s samplers of their names.
  void bind_gbuffer_textures(GLuint program, int count) const {
    const GLuint textures[6] = {gbuffer_world.get(), gbuffer_normal.get(), gbuffer_albedo.get(),
                                gbuffer_depth.get(), shaded_color.get(), shaded_aov.get()};
    const char* names[6] = {"u_gbuffer_world", "u_gbuffer_normal", "u_gbuffer_albedo",
                            "u_gbuffer_depth", "u_shaded_color", "u_shaded_aov"};
    for (int k = 0; k < count; ++k) {
      glBindTextureUnit(kGbufferUnit + k, textures[k]);
      glProgramUniform1i(program, glGetUniformLocation(program, names[k]), kGbufferUnit + k);
    }
  }

  // A fullscreen pass of `frag` (compiled into `program` on first use) made current, reading
  // the first `textures` of the G-buffer's (bind_gbuffer_textures).
  void use_gbuffer_program(gl::Program& program, const char* frag, int textures) {
    if (!program)
      program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
                                  {GL_FRAGMENT_SHADER, {frag}}});
    glUseProgram(program.get());
    bind_gbuffer_textures(program.get(), textures);
  }

  // The window rectangle (x0, y0, x1, y1) of a w x h target that every object's box,
  // where its motion puts it, projects into at `vp`, a pixel of margin around it; the whole
  // target when a corner lies behind the eye. The deferred pass's fullscreen draws run over
  // it only: llvmpipe runs a fullscreen shader that writes gl_FragDepth (the depth copy, the
  // shaded pixels' copy) over every pixel, and the objects seldom fill the picture (Elephant
  // at 1280x720: both copies 10 -> 3 ms).
  glm::ivec4 objects_rect(const glm::mat4& vp, int w, int h) const {
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (std::size_t i = 0; i < object_box.size(); ++i) {
      const auto& [a, b] = object_box[i];
      const glm::mat4 to_clip = vp * motion[i];
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 corner((k & 1) ? b.x : a.x, (k & 2) ? b.y : a.y, (k & 4) ? b.z : a.z);
        const glm::vec4 clip = to_clip * glm::vec4(corner, 1.0f);
        if (clip.w <= 1e-6f) return glm::ivec4(0, 0, w, h);
        const glm::vec2 ndc = glm::vec2(clip) / clip.w;
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
      }
    }
    if (hi.x < lo.x) return glm::ivec4(0);
    // Clamped before the conversion: NDC may be huge near the eye.
    const glm::vec2 size(w, h);
    const glm::vec2 x0 = glm::clamp(glm::floor((glm::clamp(lo, -2.0f, 2.0f) * 0.5f + 0.5f) * size) - 1.0f,
                                    glm::vec2(0.0f), size);
    const glm::vec2 x1 = glm::clamp(glm::ceil((glm::clamp(hi, -2.0f, 2.0f) * 0.5f + 0.5f) * size) + 1.0f,
                                    glm::vec2(0.0f), size);
    return glm::ivec4(x0.x, x0.y, x1.x, x1.y);
  }

  // The scissor set to the window rectangle `box` (x0, y0, x1, y1), within a caller's own
  // (target_scissor) when `in_target`: the pass draws into the caller's framebuffer.
  void scissor_box(const glm::ivec4& box, bool in_target) const {
    glm::ivec2 a(box.x, box.y), b(box.z, box.w);
    if (in_target && target_scissor.enabled) {
      const ScissorState& c = target_scissor;
      a = glm::max(a, glm::ivec2(c.box[0], c.box[1]));
      b = glm::min(b, glm::ivec2(c.box[0] + c.box[2], c.box[1] + c.box[3]));
    }
    glEnable(GL_SCISSOR_TEST);
    glScissor(a.x, a.y, std::max(0, b.x - a.x), std::max(0, b.y - a.y));
  }

  // The deferred pass's first half: every object's seen surface into the G-buffer (one pass
  // over the triangles, which the forward path makes twice with its depth pre-pass), before
  // the receiver's half-resolution samples, which skip what only objects show (coarse_pass).
  void draw_gbuffer(int w, int h, const glm::mat4& vp) {
    ensure_gbuffer(w, h);
    const StencilState callers = StencilState::current();
    glDisable(GL_STENCIL_TEST);
    glViewport(0, 0, w, h);
    glDisable(GL_SCISSOR_TEST);  // the G-buffer is fss's own: whole
    const GLuint gp = pass_variant(object_gbuffer_program, "object", "GBUFFER");
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, gbuffer_fbo.get());
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    // Only the depth is cleared: every reader of the G-buffer's colours (the shading pass's
    // early GL_GREATER test, gbuffer_copy.frag's depth == 1 discard) reads them only where a
    // surface was drawn this frame. Clearing the three RGBA32F textures cost llvmpipe 5-7 ms a
    // frame at 1280x720 (Elephant, median of 5 frames, glFinish around it).
    // A clear writes through the depth and stencil masks: both opened first (a caller's
    // may be closed: callers.apply() puts its stencil state back, draw()'s StateGuard its
    // depth mask).
    glDepthMask(GL_TRUE);
    glStencilMask(0xFF);
    glClearNamedFramebufferfi(gbuffer_fbo.get(), GL_DEPTH_STENCIL, 0, 1.0f, 0);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glUseProgram(gp);
    glProgramUniformMatrix4fv(gp, glGetUniformLocation(gp, "u_view_proj"), 1, GL_FALSE,
                              glm::value_ptr(vp));
    glProgramUniform1i(gp, glGetUniformLocation(gp, "u_vertex_cached"), 0);
    glProgramUniform1i(gp, glGetUniformLocation(gp, "u_base_color"), kBaseColorUnit);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      glBindTextureUnit(kBaseColorUnit, base_color[i]);
      use_object_program(gp, i);
      set_cull(cull_face(i));
      glBindVertexArray(objects[i].vao.get());
      draw_ranges(cluster_draws[i]);
    }
    glDisable(GL_CULL_FACE);
    callers.apply();
  }

  // The deferred pass's rest, after the receiver's half-resolution samples (which read the
  // G-buffer's depth): the objects' pixels shaded, then their depth into `target`, so that the
  // receiver runs its technique only where it is seen.
  void shade_gbuffer(GLuint target, int w, int h, const glm::mat4& vp, bool offscreen) {
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    // Each seen object pixel shaded once: the fullscreen triangle at the far plane
    // (FSS_FULLSCREEN_FAR) passes the early depth test (GL_GREATER) only where the G-buffer's depth holds a surface, so the rest of
    // the picture runs no shader at all (llvmpipe runs a shader's every line over a block
    // whose pixels all discard).
    // With the objects' coarse samples (object_coarse_pass), two draws, as the receiver's:
    // first every pixel the samples answer, with a shader that holds no technique, marked 1 in
    // the stencil (it discards the rest, so that its tests come after it); then the
    // technique's shader, whose early stencil test passes only where the first discarded.
    // llvmpipe runs every line of a shader over a block of pixels whatever its lanes' mask
    // unless all fail the early tests (docs/rendering.md, "The objects at half resolution").
    const bool coarse = object_coarse_drawn;
    const char* deferred_defines = "#define FSS_OBJECT_DEFERRED 1\n#define FSS_FULLSCREEN_FAR 1\n";
    const std::string coarse_defines = coarse_objects() ? "#define FSS_OBJECT_COARSE 1\n" : "";
    if (!object_deferred_program)
      object_deferred_program = gl::make_program(
          {{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
           {GL_FRAGMENT_SHADER, with_technique("src/shading/object.frag")}},
          deferred_defines + coarse_defines + (coarse_objects() ? "#define FSS_PART_SKIP 1\n" : "") +
              object_defines());
    if (coarse && !object_settle_program)
      object_settle_program = gl::make_program(
          {{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
           {GL_FRAGMENT_SHADER, with_technique("src/shading/object.frag")}},
          deferred_defines + coarse_defines + "#define FSS_OBJECT_SETTLE 1\n" + object_defines());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, shaded_fbo.get());
    deferred_rect = objects_rect(vp, w, h);
    scissor_box(deferred_rect, false);
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_FALSE);
    GLfloat range[2] = {0.0f, 1.0f};
    glGetFloatv(GL_DEPTH_RANGE, range);  // a caller's (draw()), put back after
    glDepthRangef(0.0f, 1.0f);  // FSS_FULLSCREEN_FAR's depth 1 is the far plane
    glBindVertexArray(empty_vao.get());
    // The stencil test only with the samples; a caller's may be on (draw()), and is put back.
    const StencilState callers = StencilState::current();
    coarse ? glEnable(GL_STENCIL_TEST) : glDisable(GL_STENCIL_TEST);
    for (const GLuint sp : {coarse ? object_settle_program.get() : 0u, object_deferred_program.get()}) {
      if (sp == 0) continue;
      bind_shadowing(sp, vp);
      bind_gbuffer_textures(sp, 3);
      glProgramUniform1i(sp, glGetUniformLocation(sp, "u_vertex_cached"), 0);
      glProgramUniform1i(sp, glGetUniformLocation(sp, "u_composite_only"), !offscreen);
      if (coarse) {
        bind_coarse_samples(sp, object_coarse_tex.get(), object_coarse_parts.get(), kObjectCoarseTolerance);
        glProgramUniform3fv(sp, glGetUniformLocation(sp, "u_eye"), 1, glm::value_ptr(camera_eye));
        const bool settle = sp == object_settle_program.get();
        glStencilFunc(settle ? GL_ALWAYS : GL_EQUAL, settle ? 1 : 0, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, settle ? GL_REPLACE : GL_KEEP);
        glStencilMask(settle ? 0xFF : 0x00);
      }
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    callers.apply();
    glDepthRangef(range[0], range[1]);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    // The objects' depth into the target.
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    scissor_box(deferred_rect, true);
    use_gbuffer_program(gbuffer_depth_program, "src/shading/gbuffer_depth.frag", 4);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    target_scissor.apply();
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, offscreen ? GL_TRUE : GL_FALSE);
  }

  // The deferred pass's last step, after the receiver: the shaded object pixels into the
  // target where their depth equals the target's (not behind the receiver).
  void draw_deferred_objects() {
    use_gbuffer_program(gbuffer_copy_program, "src/shading/gbuffer_copy.frag", 6);
    glDisable(GL_BLEND);
    glDepthFunc(GL_EQUAL);
    glDepthMask(GL_FALSE);
    glBindVertexArray(empty_vao.get());
    scissor_box(deferred_rect, true);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    target_scissor.apply();
  }

  // The clusters of each object that can show to the camera at `vp` (clusters.h): back faces
  // are culled by cluster only where the GL culls the object's back faces (a closed mesh facing
  // out; a mirroring motion flips the GL's face and the winding together, so the object-space
  // test stands). render.cluster_culling = false draws every cluster.
  void select_camera_clusters(const glm::mat4& vp) {
    cluster_draws.resize(objects.size());
    stats.camera_triangles = 0;
    for (std::size_t i = 0; i < objects.size(); ++i)
      camera_ranges(clusters[i], objects[i].index_count, i, vp, cluster_draws[i]);
  }

  // Into `out`, the ranges of object i's `list` of clusters (over an index buffer of `count`
  // indices from its start) that show to the camera at `vp`; the whole buffer as one range
  // with render.cluster_culling off or no clusters.
  void camera_ranges(const std::vector<shading::Cluster>& list, GLsizei count, std::size_t i,
                     const glm::mat4& vp, shading::ClusterDraw& out) const {
    if (scene.render.cluster_culling && !list.empty()) {
      shading::select_clusters(list, vp * motion[i], cull[i] == GL_BACK, out);
      return;
    }
    out.counts.assign(1, count);
    out.offsets.assign(1, nullptr);
    out.triangles = static_cast<std::size_t>(count) / 3;
  }

  static void draw_ranges(const shading::ClusterDraw& d) {
    if (d.counts.empty()) return;
    glMultiDrawElements(GL_TRIANGLES, d.counts.data(), GL_UNSIGNED_INT, d.offsets.data(),
                        static_cast<GLsizei>(d.counts.size()));
  }

  // Object i's uniforms on `program`, made current for its draw.
  void use_object_program(GLuint program, std::size_t i) const {
    glUseProgram(program);
    glProgramUniform3fv(program, glGetUniformLocation(program, "u_albedo"), 1,
                        glm::value_ptr(albedo[i]));
    set_model(program, i);
    glProgramUniform1i(program, glGetUniformLocation(program, "u_flip_facing"),
                       glm::determinant(glm::mat3(motion[i])) < 0.0f);
  }

  // A motion that mirrors (negative determinant) turns the mesh's winding around.
  GLenum cull_face(std::size_t i) const {
    if (cull[i] == 0 || glm::determinant(glm::mat3(motion[i])) >= 0.0f) return cull[i];
    return cull[i] == GL_BACK ? GL_FRONT : GL_BACK;
  }

  void set_model(GLuint program, std::size_t i) const {
    static const glm::mat4 identity(1.0f);
    static const glm::mat3 identity3(1.0f);
    const bool object = i < motion.size();
    glProgramUniformMatrix4fv(program, glGetUniformLocation(program, "u_model"), 1, GL_FALSE,
                              glm::value_ptr(object ? motion[i] : identity));
    glProgramUniformMatrix3fv(program, glGetUniformLocation(program, "u_normal_matrix"), 1,
                              GL_FALSE, glm::value_ptr(object ? normal_matrix[i] : identity3));
  }

  static void set_cull(GLenum face) {
    if (face == 0) {
      glDisable(GL_CULL_FACE);
      return;
    }
    glEnable(GL_CULL_FACE);
    glCullFace(face);
  }

  // The shadows of two neighbouring coarse samples (two pixels apart) may differ by this much
  // and the pixels between them still interpolate: a penumbra at least about 32 pixels wide.
  // The interpolation's error there is of the order of the profile's curvature over two
  // pixels, far below what the evaluation judges; narrower penumbrae (contacts) and every
  // edge of the receiver run the technique per pixel (docs/rendering.md, "The receiver at
  // half resolution").
  static constexpr float kCoarseTolerance = 1.0f / 16.0f;

  // The plane receiver runs its technique at half resolution first where that spares
  // anything: a plane (not a depth receiver), for a technique dearer than a few lookups a point,
  // in the frames that draw it with receiver_program (its shadow kept in no texture nor
  // history).
  bool coarse_receiver() const {
    return scene.render.coarse_receiver && scene.receiver.enabled && scene.receiver.depth.empty() &&
           dear_technique();
  }

  // The half-resolution targets of the receiver's samples and of the objects', cw x ch.
  void ensure_coarse_targets(int cw, int ch) {
    if (coarse_tex && cw == coarse_w && ch == coarse_h) return;
    // Half floats, as the receiver's cache: 0 and 1 exactly.
    coarse_tex = gl::make_linear_texture(GL_RGBA16F, cw, ch);
    // The parts each sample settled (receiver_coarse.frag, o_parts): integers, so nearest.
    coarse_parts = gl::make_texture(GL_RG32UI, cw, ch);
    gl::set_filter_clamped(coarse_parts.get(), GL_NEAREST, GL_NEAREST);
    coarse_depth = gl::make_texture(GL_DEPTH_COMPONENT32F, cw, ch);
    coarse_fbo = gl::make_framebuffer({coarse_tex.get(), coarse_parts.get()}, coarse_depth.get(),
                                      "coarse receiver", cw, ch);
    object_coarse_tex = gl::make_linear_texture(GL_RGBA16F, cw, ch);
    object_coarse_parts = gl::make_texture(GL_RG32UI, cw, ch);
    gl::set_filter_clamped(object_coarse_parts.get(), GL_NEAREST, GL_NEAREST);
    object_coarse_fbo = gl::make_framebuffer({object_coarse_tex.get(), object_coarse_parts.get()},
                                             coarse_depth.get(), "coarse objects", cw, ch);
    coarse_w = cw;
    coarse_h = ch;
  }

  // Half-resolution samples `tex` and their parts `parts` for `program`'s lookups
  // (coarse_samples.glsl), agreeing within `tolerance`. The samples share the receiver
  // cache's unit: a frame reads one or the other.
  static void bind_coarse_samples(GLuint program, GLuint tex, GLuint parts, float tolerance) {
    glProgramUniform1i(program, glGetUniformLocation(program, "u_coarse_tex"), kReceiverCacheUnit);
    glBindTextureUnit(kReceiverCacheUnit, tex);
    glProgramUniform1i(program, glGetUniformLocation(program, "u_coarse_parts"), kCoarsePartsUnit);
    glBindTextureUnit(kCoarsePartsUnit, parts);
    glProgramUniform1f(program, glGetUniformLocation(program, "u_coarse_tolerance"), tolerance);
  }

  // `fbo` (a half-resolution target of samples and their parts) bound and cleared to "no
  // sample": a shadow of -2, `alpha` in the fourth channel, no parts settled. The clear and
  // the draws after it write every channel whatever mask a caller left (the guard puts it
  // back).
  static void begin_coarse(GLuint fbo, int cw, int ch, float alpha) {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    glViewport(0, 0, cw, ch);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    const float none[4] = {-2.0f, 1.0f, 1.0f, alpha};
    glClearNamedFramebufferfv(fbo, GL_COLOR, 0, none);
    const GLuint no_parts[4] = {0u, 0u, 0u, 0u};
    glClearNamedFramebufferuiv(fbo, GL_COLOR, 1, no_parts);
  }

  // The objects' samples may differ by this much and the pixels between them still
  // interpolate: four times the receiver's. On an object the technique's own per-pixel noise
  // near a terminator often exceeds 1/16 between samples two pixels apart, and there 1/16 sent
  // most of the dear pixels back to the technique (Bunny, 16 parts: its draw 45 ms, against 29
  // with 1/4), while averaging that noise moved the objects' penumbra RMSE by -0.003 to
  // +0.0003 on the analytic and mesh scenes (docs/rendering.md, "The objects at half
  // resolution").
  static constexpr float kObjectCoarseTolerance = 1.0f / 4.0f;
  // The objects run their technique at half resolution first only for a technique dearer than
  // 1024 lookups a point (the default fuzzy with 16 parts: 128 a part), while they are shaded
  // deferred (maps fresh). The samples and the first draw cost 20-25 ms on the mesh bench's
  // views (1280x720, llvmpipe): the default with 16 parts gained 25-39 ms of main pass on the
  // Bunny and the Dog and lost 5-7 on the Elephant (summed over the five models 759 -> 693-721
  // ms), while with 4 parts (512 lookups) it came out even (478 -> 481-486), sampled:64 even
  // (Elephant 9-17 ms dearer, Bunny 9-27 cheaper) and sampled:16 lost 2-18 ms
  // (docs/rendering.md, "The objects at half resolution").
  static constexpr int kCoarseObjectsFromLookups = 1024;
  bool coarse_objects() const {
    return scene.render.coarse_objects &&
           technique->lookups_per_point(maps->count()) > kCoarseObjectsFromLookups;
  }

  // The objects' half-resolution samples (object_coarse.frag) over the coarse texels of their
  // window rectangle, from the G-buffer just drawn. Each texel's depth is the farthest of its
  // four pixels' (gbuffer_coarse_depth.frag), and the samples are drawn at depth 1, GL_GREATER
  // against it: a sample runs only where all four pixels show an object.
  void object_coarse_pass(int w, int h, const glm::mat4& vp, bool offscreen) {
    const int cw = (w + 1) / 2, ch = (h + 1) / 2;
    ensure_coarse_targets(cw, ch);
    if (!object_coarse_program)
      object_coarse_program = gl::make_program(
          {{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
           {GL_FRAGMENT_SHADER, with_technique("src/shading/object_coarse.frag")}},
          "#define FSS_FULLSCREEN_FAR 1\n#define FSS_PART_MASKS 1\n" + object_defines());
    // Alpha 0: no sample's distance from the eye matches a pixel's (object.frag).
    begin_coarse(object_coarse_fbo.get(), cw, ch, 0.0f);
    object_coarse_drawn = true;
    // The objects' rectangle in coarse texels, a texel of margin for the bilinear footprint.
    const glm::ivec4 r = objects_rect(vp, w, h);
    const glm::ivec4 box(std::max(r.x / 2 - 1, 0), std::max(r.y / 2 - 1, 0),
                         std::min((r.z + 1) / 2 + 1, cw), std::min((r.w + 1) / 2 + 1, ch));
    if (box.z <= box.x || box.w <= box.y) return;
    glEnable(GL_SCISSOR_TEST);
    glScissor(box.x, box.y, box.z - box.x, box.w - box.y);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_FRAMEBUFFER_SRGB);
    glBindVertexArray(empty_vao.get());
    // The depth test's texels (also the receiver's, which has read them by now).
    use_gbuffer_program(gbuffer_coarse_depth_program, "src/shading/gbuffer_coarse_depth.frag", 4);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_ALWAYS);
    glDepthMask(GL_TRUE);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    const GLuint p = object_coarse_program.get();
    bind_shadowing(p, vp);
    bind_gbuffer_textures(p, 2);
    glProgramUniform3fv(p, glGetUniformLocation(p, "u_eye"), 1, glm::value_ptr(camera_eye));
    glProgramUniform1i(p, glGetUniformLocation(p, "u_composite_only"), !offscreen);
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_FALSE);
    GLfloat range[2] = {0.0f, 1.0f};
    glGetFloatv(GL_DEPTH_RANGE, range);  // a caller's (draw()), put back after
    glDepthRangef(0.0f, 1.0f);           // FSS_FULLSCREEN_FAR's depth 1 is the far plane
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDepthRangef(range[0], range[1]);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
  }

  void coarse_pass(int w, int h, const glm::mat4& vp, bool objects_drawn) {
    if (!coarse_program)
      coarse_program = gl::make_program(
          {{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
           {GL_FRAGMENT_SHADER, with_technique("src/shading/receiver_coarse.frag", {.plane = true})}},
          std::string(kReceiverDefines) + "#define FSS_PART_MASKS 1\n");
    const int cw = (w + 1) / 2, ch = (h + 1) / 2;
    ensure_coarse_targets(cw, ch);
    // No sample (receiver_coarse.frag) wherever the pass does not run: it runs only over the
    // window rectangle that the receiver's part where shadows fall projects to.
    // The scissor is off here (passes()); draw_coarse sets its own box.
    begin_coarse(coarse_fbo.get(), cw, ch, 1.0f);
    const glm::ivec4 box = coarse_box(cw, ch, vp);
    if (box.z <= box.x || box.w <= box.y) return;
    // Where the objects' G-buffer is drawn already (the deferred pass), no sample is taken
    // that no pixel of the receiver reads: each texel's depth is the farthest of the G-buffer's
    // over the four pixels around its sample (gbuffer_coarse_depth.frag), and the samples are
    // drawn as the receiver's plane, at its depth, GL_LESS against it: a sample runs only where
    // the plane lies in front of one of those pixels' objects or where one shows none. A
    // sample wrongly left out would only make the pixels around it run the technique
    // themselves (receiver.frag: a shadow of -2 is a sample missed).
    glEnable(GL_SCISSOR_TEST);
    glScissor(box.x, box.y, box.z - box.x, box.w - box.y);
    if (objects_drawn) {
      use_gbuffer_program(gbuffer_coarse_depth_program, "src/shading/gbuffer_coarse_depth.frag", 4);
      glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_ALWAYS);
      glDepthMask(GL_TRUE);
      glBindVertexArray(empty_vao.get());
      glDrawArrays(GL_TRIANGLES, 0, 3);
      glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      glDepthFunc(GL_LESS);
      glDepthMask(GL_FALSE);
    }
    draw_coarse(w, h, vp, objects_drawn);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
  }

  // receiver_coarse.frag over the bound level, within the scissor coarse_pass set (the
  // shadow region's coarse texels).
  void draw_coarse(int w, int h, const glm::mat4& vp, bool depth_test) {
    const GLuint p = coarse_program.get();
    depth_test ? glEnable(GL_DEPTH_TEST) : glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_FRAMEBUFFER_SRGB);
    glUseProgram(p);
    bind_shadowing(p, vp);
    const glm::mat4 clip_to_world = glm::inverse(vp);
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_clip_to_world"), 1, GL_FALSE,
                              glm::value_ptr(clip_to_world));
    glProgramUniform2f(p, glGetUniformLocation(p, "u_full_size"), static_cast<float>(w),
                       static_cast<float>(h));
    const glm::vec3 n = glm::normalize(scene.receiver.normal);
    glProgramUniform3fv(p, glGetUniformLocation(p, "u_plane_point"), 1, glm::value_ptr(scene.receiver.point));
    glProgramUniform3fv(p, glGetUniformLocation(p, "u_plane_normal"), 1, glm::value_ptr(n));
    set_plane_uniforms(p);
    set_model(p, motion.size());  // the receiver never moves: identity
    // The receiver's plane (its window depth for the test above); receiver_coarse.frag finds
    // each sample's point on it from the camera ray, and says "no sample" off its rectangle.
    glBindVertexArray(receiver.vao.get());
    glDrawElements(GL_TRIANGLES, receiver.index_count, GL_UNSIGNED_INT, nullptr);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
  }

  // The coarse texels (x0, y0, x1, y1: [x0, x1) x [y0, y1)) over which the receiver's
  // rectangle, clipped to the shadow region, lies on screen; all of them when a corner is
  // behind the eye.
  glm::ivec4 coarse_box(int cw, int ch, const glm::mat4& vp) const {
    const glm::vec3 n = glm::normalize(scene.receiver.normal);
    glm::vec3 u, v;
    light_axes(n, u, v);
    const glm::vec2 half = 0.5f * scene.receiver.size;
    glm::vec3 corners[4];
    if (region_cull) {
      const glm::vec4 rect = region_on_receiver(region, scene.receiver);
      const glm::vec2 lo(rect.x, rect.y), hi(rect.z, rect.w);
      if (hi.x <= lo.x || hi.y <= lo.y) return glm::ivec4(0);  // no shadow on the receiver
      for (int i = 0; i < 4; ++i)
        corners[i] = region.origin + ((i & 1) ? hi.x : lo.x) * region.u + ((i & 2) ? hi.y : lo.y) * region.v;
    } else {
      for (int i = 0; i < 4; ++i)
        corners[i] = scene.receiver.point + ((i & 1) ? half.x : -half.x) * u + ((i & 2) ? half.y : -half.y) * v;
    }
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& c : corners) {
      const glm::vec4 clip = vp * glm::vec4(c, 1.0f);
      if (clip.w <= 1e-6f) return glm::ivec4(0, 0, cw, ch);
      const glm::vec2 ndc = glm::vec2(clip) / clip.w;
      lo = glm::min(lo, ndc);
      hi = glm::max(hi, ndc);
    }
    // NDC to coarse texels (a texel is two window pixels), with a texel of margin for the
    // bilinear footprint; clamped before the conversion, NDC may be huge near the eye.
    const glm::vec2 size(cw, ch);
    const glm::vec2 a = glm::clamp(glm::floor((lo * 0.5f + 0.5f) * size) - 1.0f, glm::vec2(0.0f), size);
    const glm::vec2 b = glm::clamp(glm::ceil((hi * 0.5f + 0.5f) * size) + 1.0f, glm::vec2(0.0f), size);
    return glm::ivec4(a.x, a.y, b.x, b.y);
  }

  // The receiver's rectangle and shadow region, as receiver.frag and receiver_coarse.frag
  // read them (receiver_plane.glsl).
  void set_plane_uniforms(GLuint rp) const {
    const glm::vec3 n = glm::normalize(scene.receiver.normal);
    glm::vec3 u, v;
    light_axes(n, u, v);  // the axes receiver_mesh spans the rectangle with
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_rect_center"), 1, glm::value_ptr(scene.receiver.point));
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_rect_u"), 1, glm::value_ptr(u));
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_rect_v"), 1, glm::value_ptr(v));
    glProgramUniform2f(rp, glGetUniformLocation(rp, "u_rect_half"), 0.5f * scene.receiver.size.x,
                       0.5f * scene.receiver.size.y);
    glProgramUniform1i(rp, glGetUniformLocation(rp, "u_region_cull"), region_cull);
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_region_origin"), 1, glm::value_ptr(region.origin));
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_region_u"), 1, glm::value_ptr(region.u));
    glProgramUniform3fv(rp, glGetUniformLocation(rp, "u_region_v"), 1, glm::value_ptr(region.v));
    glProgramUniform4f(rp, glGetUniformLocation(rp, "u_region"), region.lo.x, region.lo.y,
                       region.hi.x, region.hi.y);
  }

  // The window rectangle (x0, y0, x1, y1) of a w x h target outside which a plane receiver
  // is lit whatever the technique: where its rectangle, clipped to the shadow region, projects
  // (coarse_box at full resolution). The whole target for a depth receiver.
  glm::ivec4 plane_shading_box(int w, int h, const glm::mat4& vp) const {
    if (!scene.receiver.depth.empty()) return glm::ivec4(0, 0, w, h);
    return coarse_box(w, h, vp);
  }

  // The plane receiver where it is lit (receiver_lit.frag): the four bands of the target
  // around `box`, its depth and AOV only. On llvmpipe the technique's receiver shader ran its
  // every line over these pixels too (the bench's Elephant at 1280x720, median of 5 frames:
  // the receiver's first draw took 14.4 ms; now that draw 2-4 ms and this one 1-1.5).
  void draw_lit_receiver(const glm::ivec4& box, int w, int h, const glm::mat4& vp, bool offscreen) {
    if (!receiver_lit_program)
      receiver_lit_program = gl::make_program({{GL_VERTEX_SHADER, {"src/shading/surface.vert"}},
                                               {GL_FRAGMENT_SHADER, {"src/shading/receiver_lit.frag"}}});
    const GLuint p = receiver_lit_program.get();
    glUseProgram(p);
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    set_model(p, motion.size());
    glColorMaski(0, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glBindVertexArray(receiver.vao.get());
    const glm::ivec4 bands[4] = {{0, 0, w, box.y},
                                 {0, box.w, w, h},
                                 {0, box.y, box.x, box.w},
                                 {box.z, box.y, w, box.w}};
    for (const glm::ivec4& band : bands) {
      if (band.z <= band.x || band.w <= band.y) continue;
      scissor_box(band, true);
      glDrawElements(GL_TRIANGLES, receiver.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, offscreen ? GL_TRUE : GL_FALSE);
  }

  // The passes; `offscreen` also writes the AOV attachment and copies the photo exactly.
  void passes(GLuint target, int w, int h, bool background, bool offscreen) {
    // fss's own passes run unclipped; a caller's scissor (draw() into its framebuffer; render()
    // writes a whole Frame) is put back for the passes into that framebuffer (below, and
    // draw_gbuffer) and by the StateGuard after.
    target_scissor = offscreen ? ScissorState{} : ScissorState::current();
    glDisable(GL_SCISSOR_TEST);
    const bool fresh_maps = shadows_dirty;
    if (shadows_dirty) {
      shadow_timer.begin();
      maps->render(casters, scene.render.bias_slope, scene.render.bias_constant);
      shadow_timer.end();
      shadows_dirty = false;
      ++stats.shadow_passes;
      receiver_cache.invalidate();
      vertex_cache_valid = false;
      surface_cache.invalidate();
      history.invalidate();
    }
    glm::mat4 view, proj;
    camera_matrices(scene.camera, w, h, view, proj);
    const glm::mat4 vp = proj * view;
    // A pixel's world size at unit distance (proj[1][1] is 2 fy / h), or orthographic (w = 1:
    // proj[1][1] is 2 / the view's height) its world size.
    const glm::mat4 eye_to_world = glm::inverse(view);
    const SurfaceCache::View eye{glm::vec3(eye_to_world[3]), 2.0f / (proj[1][1] * h),
                                 proj[3][3] == 1.0f, glm::normalize(glm::vec3(eye_to_world[2]))};
    camera_eye = eye.eye;
    // The maps are reused for the first time: keep the technique's output from now on
    // (cache_fitted already says render.shadow_cache); again when the camera has come much
    // closer than the texture was sized for.
    const bool fill_receiver =
        !fresh_maps && cache_fitted &&
        (!receiver_cache.valid() ||
         (dear_technique() && SurfaceCache::moved_too_far(eye, receiver_view, receiver_nearest)));
    const bool fill_vertices = !fresh_maps && scene.render.shadow_cache && !vertex_cache_valid &&
                               !objects.empty() && vertex_cache_pays();
    // The objects' surfaces too, for a technique dearer per point than reading them; laid out
    // again when the camera comes much closer than it was (surface_cache.h).
    const bool surface_cached =
        !fresh_maps && scene.render.shadow_cache && !objects.empty() && dear_technique();
    const bool fill_surfaces =
        surface_cached && (!surface_cache.valid() || surface_cache.needs_layout(eye));
    if (fill_receiver || fill_vertices || fill_surfaces) {
      ensure_cache_programs();
      cache_timer.begin();
    }
    if (fill_receiver) {
      fit_receiver_cache(eye);
      bind_shadowing(cache_program.get(), glm::mat4(1.0f));
      receiver_cache.fill(cache_program.get(), empty_vao.get(), region,
                          glm::normalize(scene.receiver.normal));
    }

    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    // Drawn with the rasteriser off, but a draw needs a complete framebuffer all the same (a
    // headless context's default one is not).
    if (fill_vertices) fill_vertex_cache();
    if (fill_surfaces) {
      fill_surface_cache(eye);  // its own framebuffer
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    }
    if (fill_receiver || fill_vertices || fill_surfaces) {
      cache_timer.end();
      ++stats.shadow_cache_fills;
    }
    main_timer.begin();
    // Part of the main pass: timed with it.
    const bool use_history = surface_cached && scene.receiver.enabled && !receiver_cache.valid();
    const bool coarse = coarse_receiver() && !receiver_cache.valid() && !use_history;
    stats.coarse_receiver = coarse;
    // The objects' surfaces first where they are shaded deferred (their G-buffer is fss's
    // own): the receiver's half-resolution samples then skip what only objects show.
    select_camera_clusters(vp);
    const bool all_cached = surface_cached && receiver_cache.valid();
    const bool deferred = deferred_objects(target, offscreen, surface_cached, use_history);
    stats.deferred_objects = deferred;
    if (deferred) draw_gbuffer(w, h, vp);
    if (coarse) coarse_pass(w, h, vp, deferred);
    object_coarse_drawn = false;
    if (deferred && coarse_objects()) object_coarse_pass(w, h, vp, offscreen);
    stats.coarse_objects = object_coarse_drawn;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    glViewport(0, 0, w, h);
    target_scissor.apply();  // from here on the passes draw into the target
    // Whatever colour mask a caller left (draw(); the guard puts it back): the background
    // and the passes below write colour, and alpha only offscreen.
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, offscreen ? GL_TRUE : GL_FALSE);
    glDisable(GL_CULL_FACE);
    glEnable(GL_FRAMEBUFFER_SRGB);
    if (offscreen && ms_fbo) {
      fill_ms_with_photo(w, h);
    } else if (offscreen) {
      const float zero[4] = {0, 0, 0, 0};
      glClearBufferfv(GL_COLOR, 1, zero);
      const float one = 1.0f;
      glClearBufferfv(GL_DEPTH, 0, &one);
      // The photo's bytes go in unchanged: where nothing is drawn the composite is the photo.
      glCopyImageSubData(photo.get(), GL_TEXTURE_2D, 0, 0, 0, 0, color.get(), GL_TEXTURE_2D, 0, 0,
                         0, 0, w, h, 1);
    } else {
      glClear(GL_DEPTH_BUFFER_BIT);
      if (background) {
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
        // The photo is kept at the scene's size: where the caller's target has that size too,
        // each pixel takes its own texel (background.frag).
        const bool exact = photo_w == w && photo_h == h;
        if (exact && !background_exact_program)
          background_exact_program =
              gl::make_program({{GL_VERTEX_SHADER, {"src/shading/fullscreen.vert"}},
                                {GL_FRAGMENT_SHADER, {"src/shading/background.frag"}}},
                               "#define FSS_BACKGROUND_EXACT 1\n");
        const GLuint bp = exact ? background_exact_program.get() : background_program.get();
        glUseProgram(bp);
        glBindTextureUnit(0, photo.get());
        glProgramUniform1i(bp, glGetUniformLocation(bp, "u_photo"), 0);
        glBindVertexArray(empty_vao.get());
        glDrawArrays(GL_TRIANGLES, 0, 3);
      }
    }
    // Records from earlier frames (shadow_history.h): only while the maps are reused, as the
    // caches above, and for a technique dearer than a lookup of them, on a receiver whose
    // texture cache does not answer (a depth receiver). A render() keeps the AOVs and counts;
    // a draw() keeps only what the composite needs.
    if (use_history) {
      history.ensure(w, h);
      history.begin(offscreen, offscreen);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    // Depth pre-pass: the objects' nearest surfaces first, so that the technique runs only
    // where it is seen (the receiver under an object and hidden layers are rejected). Left
    // out where it spares nothing dear: the objects have more triangles than half the picture
    // has pixels (the pass is then triangle setup, not fragments) and no pixel runs a
    // technique dearer than one lookup a part (a cheap technique, or maps reused with both
    // caches answering). Kept with the shadow history, whose image stores must come from the
    // visible surface only. 1280x720, 16 parts, llvmpipe, paired runs, Boboboy (1.26M
    // triangles): maps re-rendered, hard 244 -> 126 ms, sampled 345 -> 305; maps reused, hard
    // 257 -> 94, sampled 314 -> 129, fuzzy 310 -> 152 (docs/benchmarks.md). The Elephant (39K)
    // keeps it: leaving it out there cost sampled 3-12%.
    if (deferred) shade_gbuffer(target, w, h, vp, offscreen);
    const bool prepass = !deferred && (use_history ||
                         stats.scene_triangles * 2 <= static_cast<std::size_t>(w) * h ||
                         (!all_cached && !one_lookup_a_part()));
    glDisable(GL_BLEND);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glUseProgram(depth_program.get());
    glProgramUniformMatrix4fv(depth_program.get(),
                              glGetUniformLocation(depth_program.get(), "u_view_proj"), 1, GL_FALSE,
                              glm::value_ptr(vp));
    for (std::size_t i = 0; prepass && i < objects.size(); ++i) {
      set_model(depth_program.get(), i);
      set_cull(cull_face(i));
      glBindVertexArray(objects[i].vao.get());
      draw_ranges(cluster_draws[i]);
    }
    glDisable(GL_CULL_FACE);
    // Offscreen, alpha carries the photo's transmittance (Frame::transmittance); a caller's
    // framebuffer keeps its own alpha.
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, offscreen ? GL_TRUE : GL_FALSE);
    if (scene.receiver.enabled) {
      // Multiply the photo by the receiver's attenuation (linear space, sRGB framebuffer).
      glEnablei(GL_BLEND, 0);
      glBlendFunci(0, GL_DST_COLOR, GL_ZERO);
      glDisablei(GL_BLEND, 1);
      const bool cached = receiver_cache.valid();  // never filled unless fitted
      const bool receiver_history = use_history && !cached;
      const GLuint main_rp = receiver_history ? pass_variant(receiver_history_program, "receiver", "HISTORY")
                             : cached         ? pass_variant(receiver_cached_program, "receiver", "CACHED")
                                              : receiver_program.get();
      // With the coarse samples, two draws: first every pixel that needs no technique (outside
      // the region, or where the samples around it agree), with a shader that holds none and
      // discards the rest; then the technique's shader, whose early depth test (GL_LESS against
      // the depth the first draw wrote) passes only where the first discarded. llvmpipe runs
      // every line of a shader over a block of pixels whatever its mask, one pass of each loop
      // included, unless the block's pixels all fail the depth test first: with one draw, the
      // whole receiver paid a pass of the technique's loops (docs/rendering.md, "The receiver
      // at half resolution"). A caller's framebuffer without a depth buffer passes every
      // depth test: there the receiver is drawn once, the technique's shader taking the
      // samples' answer where they agree.
      const GLuint settle_rp =
          coarse && (offscreen || has_depth_buffer(target))
              ? pass_variant(receiver_settle_program, "receiver", "SETTLE", "#define FSS_RECEIVER_COARSE 1\n")
              : 0;
      // Outside the window rectangle that the receiver's part where shadows fall projects
      // into, the receiver is lit: drawn apart with no technique (draw_lit_receiver), and the
      // technique's draws scissored to the rectangle.
      const glm::ivec4 shading_box = plane_shading_box(w, h, vp);
      if (shading_box != glm::ivec4(0, 0, w, h)) draw_lit_receiver(shading_box, w, h, vp, offscreen);
      for (const GLuint rp : {settle_rp, main_rp}) {
        if (rp == 0) continue;
        scissor_box(shading_box, true);
        bind_shadowing(rp, vp);
        set_model(rp, motion.size());  // the receiver never moves: identity
        set_plane_uniforms(rp);
        const bool fade = scene.receiver.fade > 0.0f && scene.receiver.depth.empty();
        glProgramUniform1f(rp, glGetUniformLocation(rp, "u_fade"), fade ? scene.receiver.fade : 0.0f);
        glProgramUniform1i(rp, glGetUniformLocation(rp, "u_cached"), cached);
        // The coarse samples share the cache's unit: a frame reads one or the other.
        if (coarse) {
          bind_coarse_samples(rp, coarse_tex.get(), coarse_parts.get(), kCoarseTolerance);
        }
        if (receiver_history) history.set_uniforms(rp, vp, proj);
        // Its own unit even when unused: a sampler left on unit 0 (the shadow maps' array, another
        // sampler type) makes the draw invalid.
        glProgramUniform1i(rp, glGetUniformLocation(rp, "u_cache"), kReceiverCacheUnit);
        if (cached) {
          glBindTextureUnit(kReceiverCacheUnit, receiver_cache.texture());
          glProgramUniform4fv(rp, glGetUniformLocation(rp, "u_cache_rect"), 1,
                              glm::value_ptr(receiver_cache.rect()));
        }
        glBindVertexArray(receiver.vao.get());
        glDrawElements(GL_TRIANGLES, receiver.index_count, GL_UNSIGNED_INT, nullptr);
      }
      target_scissor.apply();
    }
    glDisable(GL_BLEND);
    // After the pre-pass only the visible surface passes; without it the objects test and
    // write depth themselves.
    glDepthFunc(prepass ? GL_EQUAL : GL_LESS);
    glDepthMask(prepass ? GL_FALSE : GL_TRUE);
    // While the surface cache answers, an object is two draws (SurfaceCache::Draw): the
    // triangles its vertices answer, then those with a lattice. A draw() reads only the
    // colour: its lattice reads skip the visibility and distance.
    const GLuint op = surface_cached ? pass_variant(object_cached_program, "object", "CACHED")
                                     : object_program.get();
    const GLuint lattice_op =
        !surface_cached ? 0
        : offscreen     ? pass_variant(object_lattice_program, "object", "CACHED",
                                       "#define FSS_OBJECT_LATTICE 1\n")
                        : pass_variant(object_lattice_composite_program, "object", "CACHED",
                                       "#define FSS_OBJECT_LATTICE 1\n#define FSS_OBJECT_COMPOSITE 1\n");
    const bool vertex_cached = vertex_cache_valid;  // never filled with the cache off
    for (GLuint program : {op, lattice_op}) {
      if (program == 0) continue;
      bind_shadowing(program, vp);
      glProgramUniform1i(program, glGetUniformLocation(program, "u_vertex_cached"), vertex_cached);
      glProgramUniform1i(program, glGetUniformLocation(program, "u_composite_only"), !offscreen);
      if (use_history) history.set_uniforms(program, vp, proj);
      glProgramUniform1i(program, glGetUniformLocation(program, "u_base_color"), kBaseColorUnit);
    }
    if (deferred) {
      draw_deferred_objects();
      for (const shading::ClusterDraw& d : cluster_draws) stats.camera_triangles += d.triangles;
    }
    for (std::size_t i = 0; !deferred && i < objects.size(); ++i) {
      glBindTextureUnit(kBaseColorUnit, base_color[i]);
      if (vertex_cached) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, vertex_shadow[i].get());
      set_cull(cull_face(i));
      const GLuint vao = objects[i].vao.get();
      glBindVertexArray(vao);
      if (!surface_cached) {
        use_object_program(op, i);
        draw_ranges(cluster_draws[i]);
        stats.camera_triangles += cluster_draws[i].triangles;
        continue;
      }
      const SurfaceCache::Draw d = surface_cache.bind(i);
      glVertexArrayElementBuffer(vao, d.indices);
      if (d.plain > 0) {
        use_object_program(op, i);
        camera_ranges(*d.plain_clusters, d.plain, i, vp, plain_draw);
        draw_ranges(plain_draw);
        stats.camera_triangles += plain_draw.triangles;
      }
      stats.camera_triangles += static_cast<std::size_t>(d.lattice) / 3;
      if (d.lattice > 0) {
        use_object_program(lattice_op, i);
        glDrawElements(GL_TRIANGLES, d.lattice, GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(static_cast<std::uintptr_t>(d.plain) * sizeof(GLuint)));
      }
      glVertexArrayElementBuffer(vao, objects[i].indices.get());
    }
    glDisable(GL_CULL_FACE);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    if (use_history) history.swap(vp);
    main_timer.end();
    stats.history_reused = stats.history_computed = 0;
    history_counted = use_history && offscreen;  // read after render()'s read-back: no extra wait
  }
};

Renderer::Renderer(const Scene& scene) : Renderer(prepare_scene(scene)) {}

Renderer::Renderer(PreparedScene prepared) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.scene = std::move(prepared.scene);
  s.technique = make_technique(s.scene.render.technique, s.scene.render.technique_options);
  ++s.stats.technique_builds;
  // Limits of this GL that the scene file cannot know: bad input, not a GL failure.
  GLint max_size = 0, max_samples = 0, fb_w = 0, fb_h = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  glGetIntegerv(GL_MAX_FRAMEBUFFER_WIDTH, &fb_w);
  glGetIntegerv(GL_MAX_FRAMEBUFFER_HEIGHT, &fb_h);
  max_size = std::min({max_size, fb_w, fb_h});
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const RenderOptions& ro = s.scene.render;
  if (ro.width > max_size || ro.height > max_size)
    throw InputError(fmt::format("{}: render.width x height {} x {}: expected at most {} x {} on this GL",
                                 s.scene.file.string(), ro.width, ro.height, max_size, max_size));
  if (ro.msaa > max_samples)
    throw InputError(fmt::format("{}: render.msaa {}: this GL allows at most {} samples",
                                 s.scene.file.string(), ro.msaa, max_samples));
  s.geometry = std::move(prepared.geometry);
  const SceneGeometry& geo = s.geometry;
  s.motion.assign(geo.items.size(), glm::mat4(1.0f));
  s.normal_matrix.assign(geo.items.size(), glm::mat3(1.0f));
  s.update_caster_bounds();
  s.white = gl::upload_srgb_texture(Image{1, 1, 3, {255, 255, 255}});
  std::map<const Image*, GLuint> uploaded;  // a file's texture is shared by its parts and copies
  for (auto& item : geo.items) {
    shading::ClusteredMesh clustered = shading::build_clusters(item.mesh);
    s.objects.push_back(gl::upload_mesh(item.mesh, &clustered.indices));
    s.clusters.push_back(std::move(clustered.clusters));
    s.object_box.emplace_back(item.mesh.min_corner(), item.mesh.max_corner());
    ++s.stats.mesh_uploads;
    const Closure closure = mesh_closure(item.mesh);
    s.cull.push_back(closure == Closure::Outward ? GL_BACK : closure == Closure::Inward ? GL_FRONT : 0);
    s.albedo.push_back(item.color);
    GLuint tex = s.white.get();
    if (item.texture) {
      auto [it, fresh] = uploaded.try_emplace(item.texture.get(), 0u);
      if (fresh) {
        s.textures.push_back(gl::upload_srgb_texture(*item.texture));
        it->second = s.textures.back().get();
      }
      tex = it->second;
    }
    s.base_color.push_back(tex);
    s.stats.scene_triangles += item.mesh.triangle_count();
  }
  // A depth receiver's mesh is drawn instead of the plane; either way it never casts shadows.
  const Mesh& receiver = prepared.receiver;
  s.receiver = gl::upload_mesh(receiver);
  ++s.stats.mesh_uploads;

  s.build_shadowing();
  GLuint vao;
  glCreateVertexArrays(1, &vao);
  s.empty_vao = gl::VertexArray(vao);
  s.set_photo(prepared.background.pixels.data(), prepared.background.width,
              prepared.background.height);

  s.receiver_triangles = s.scene.receiver.enabled ? receiver.triangle_count() : 0;
  s.update_map_stats();
  s.stats.technique = s.technique->name();
  s.stats.gl_renderer = gl_renderer_string();
}

Renderer::~Renderer() = default;

Frame Renderer::render() {
  Impl& s = *impl_;
  StateGuard guard;
  const int W = s.scene.render.width, H = s.scene.render.height;
  s.ensure_target(W, H);
  const int msaa = s.scene.render.msaa;
  if (msaa > 1 && !s.ms_fbo) s.ensure_ms_target(W, H, msaa);
  s.passes(msaa > 1 ? s.ms_fbo.get() : s.fbo.get(), W, H, true, true);
  if (msaa > 1) s.resolve_ms(W, H);

  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(W) * H * 4);
  std::vector<float> aov(static_cast<std::size_t>(W) * H * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(s.color.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(rgba.size()), rgba.data());
  glGetTextureImage(s.aov.get(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(aov.size() * sizeof(float)), aov.data());
  Frame f;
  f.width = W;
  f.height = H;
  const std::size_t N = static_cast<std::size_t>(W) * H;
  f.composite.resize(N * 3);
  f.shadow.resize(N);
  f.visibility.resize(N);
  f.distance.resize(N);
  f.mask.resize(N);
  f.transmittance.resize(N);
  for (int y = 0; y < H; ++y) {
    const std::size_t src_row = static_cast<std::size_t>(H - 1 - y) * W;
    for (int x = 0; x < W; ++x) {
      const std::size_t si = src_row + x, di = static_cast<std::size_t>(y) * W + x;
      for (int c = 0; c < 3; ++c) f.composite[3 * di + c] = rgba[4 * si + c];
      f.transmittance[di] = rgba[4 * si + 3];
      // With multisampling, alpha is the covered fraction of the pixel's samples: dividing by
      // it keeps the AOVs those of the surface, not diluted by the background at edges.
      const float cover = aov[4 * si + 3];
      const float k = cover > 0.0f && cover < 1.0f ? 1.0f / cover : 1.0f;
      f.shadow[di] = std::min(aov[4 * si] * k, 1.0f);
      f.visibility[di] = std::min(aov[4 * si + 1] * k, 1.0f);
      f.distance[di] = std::min(aov[4 * si + 2] * k, 1.0f);
      f.mask[di] = cover > 0.5f ? 1 : 0;
    }
  }
  if (s.history_counted) s.history.read_counts(s.stats.history_reused, s.stats.history_computed);
  s.stats.gpu.shadow_ms = s.shadow_timer.last_ms(true);
  s.stats.gpu.main_ms = s.main_timer.last_ms(true);
  s.stats.gpu.shadow_cache_ms = s.cache_timer.last_ms(true);
  s.stats.gpu.readback_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

void Renderer::draw(unsigned fbo, int width, int height, bool draw_background) {
  Impl& s = *impl_;
  StateGuard guard;
  s.passes(fbo, width, height, draw_background, false);
  s.stats.gpu.shadow_ms = s.shadow_timer.last_ms(false);
  s.stats.gpu.main_ms = s.main_timer.last_ms(false);
  s.stats.gpu.shadow_cache_ms = s.cache_timer.last_ms(false);
  s.stats.gpu.readback_ms = 0.0;
}

void Renderer::set_camera(const Camera& camera) { impl_->scene.camera = camera; }

void Renderer::invalidate_shadows() { impl_->shadows_dirty = true; }

void Renderer::set_lights(const std::vector<Light>& lights) {
  Impl& s = *impl_;
  std::vector<Light> old = std::exchange(s.scene.lights, lights);
  std::vector<LightPart> parts;
  std::unique_ptr<Technique> made;
  try {
    parts = s.technique->parts(s.scene);
    if (parts.empty()) throw InputError("set_lights: the lights give no light parts");
    // A new part count: the technique (a fuzzy system is chosen by it) and its programs too.
    if (static_cast<int>(parts.size()) != s.maps->count())
      made = make_technique(s.scene.render.technique, s.scene.render.technique_options);
  } catch (...) {
    s.scene.lights = std::move(old);
    throw;
  }
  if (made) {
    s.rebuild("set_lights", std::move(made), s.scene.render, std::move(old));
    return;
  }
  try {
    s.maps->refit(parts, s.caster_bounds);
    s.build_casters();  // the texels changed size: maybe another LOD step
  } catch (...) {
    s.scene.lights = std::move(old);
    s.maps->refit(s.technique->parts(s.scene), s.caster_bounds);
    s.build_casters();
    throw;
  }
  s.update_map_stats();
  s.shadows_dirty = true;
}

void Renderer::set_technique(const std::string& technique, const Parameters& options) {
  Impl& s = *impl_;
  std::unique_ptr<Technique> made = make_technique(technique, options);  // bad input: nothing changed
  RenderOptions old = s.scene.render;
  s.scene.render.technique = technique;
  s.scene.render.technique_options = options;
  s.rebuild("set_technique", std::move(made), std::move(old), s.scene.lights);
}

void Renderer::set_object_transform(std::size_t object, const glm::mat4& motion) {
  Impl& s = *impl_;
  if (object >= s.scene.objects.size())
    throw InputError(fmt::format("set_object_transform: object {} out of range (the scene has {})",
                                 object, s.scene.objects.size()));
  const float det = glm::determinant(glm::mat3(motion));
  bool finite = std::isfinite(det) && std::abs(det) > 1e-12f;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(motion[c][r]);
  if (!finite || motion[0][3] != 0.0f || motion[1][3] != 0.0f || motion[2][3] != 0.0f ||
      motion[3][3] != 1.0f)
    throw InputError(fmt::format("set_object_transform: object {}: expected a finite, invertible "
                                 "affine transform", object));
  bool casts = false;
  s.vertex_cache_valid = false;  // the moved vertices' shadow, and maybe every other one's
  s.history.invalidate();
  s.surface_cache.invalidate();
  for (std::size_t i = 0; i < s.geometry.items.size(); ++i) {
    if (s.geometry.items[i].object != object) continue;
    s.motion[i] = motion;
    s.normal_matrix[i] = glm::transpose(glm::inverse(glm::mat3(motion)));
    casts = casts || s.geometry.items[i].cast_shadows;
  }
  if (!casts) return;  // no caster moved: the maps stand
  s.update_caster_bounds();
  s.maps->refit(s.technique->parts(s.scene), s.caster_bounds);
  s.build_casters();
  s.update_map_stats();
  s.shadows_dirty = true;
}

void Renderer::set_background(const std::uint8_t* rgb, int width, int height) {
  impl_->set_photo(rgb, width, height);
}

const RenderStats& Renderer::stats() const { return impl_->stats; }
const Scene& Renderer::scene() const { return impl_->scene; }

}  // namespace fss
