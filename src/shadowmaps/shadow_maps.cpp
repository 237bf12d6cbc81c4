#include "shadowmaps/shadow_maps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <spdlog/spdlog.h>

#include "fss/error.h"

namespace fss {

namespace {

glm::vec3 any_perpendicular(const glm::vec3& d) {
  return std::abs(d.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

// The casters' projected bounds in the part's view: for a perspective view, x/z and y/z of
// every vertex (the tangents of its angles off the axis), for an orthographic one x and y.
// False when a vertex is not in front of the part (then only the sphere can be used).
struct Bounds2 {
  glm::vec2 lo{std::numeric_limits<float>::max()}, hi{std::numeric_limits<float>::lowest()};
  float near = std::numeric_limits<float>::max();  // the nearest vertex's depth along the axis
};
bool project_bounds(const glm::mat4& view, bool perspective, const std::vector<glm::vec3>& points,
                    float min_depth, Bounds2& b) {
  if (points.empty()) return false;
  for (const glm::vec3& p : points) {
    const glm::vec3 v = glm::vec3(view * glm::vec4(p, 1.0f));
    const float z = -v.z;  // GL view space looks down -z
    if (perspective && !(z > min_depth)) return false;
    const glm::vec2 q = perspective ? glm::vec2(v.x, v.y) / z : glm::vec2(v.x, v.y);
    b.lo = glm::min(b.lo, q);
    b.hi = glm::max(b.hi, q);
    b.near = std::min(b.near, z);
  }
  return true;
}

// The square around `b` with a margin: 1% of its side plus 4 texels, so that filter taps at
// the casters' rim stay inside the map.
void square_around(const Bounds2& b, int size, glm::vec2& centre, float& half) {
  centre = 0.5f * (b.lo + b.hi);
  const float side = std::max(b.hi.x - b.lo.x, b.hi.y - b.lo.y);
  half = 0.5f * side * 1.01f / (1.0f - 8.0f / static_cast<float>(std::max(size, 16)));
}

// Replaces the square (centre c, half-width `half`) by the one around the casters' projection
// where that is smaller, and gives the share of the final square the projection's bounding
// rectangle covers (0 when the casters cannot be projected).
// `near`, when given, is raised to just before the nearest caster vertex.
void tighten(const glm::mat4& view, bool perspective, const std::vector<glm::vec3>& points,
             float min_depth, int size, glm::vec2& c, float& half, float& coverage,
             float* near = nullptr) {
  coverage = 0.0f;
  Bounds2 b;
  if (!project_bounds(view, perspective, points, min_depth, b)) return;
  // 1% short of the vertex, so that clipping never takes a caster's nearest point.
  if (near) *near = std::max(*near, 0.99f * b.near);
  glm::vec2 tc;
  float th;
  square_around(b, size, tc, th);
  if (th < half) {
    c = tc;
    half = th;
  }
  const glm::vec2 lo = glm::clamp((b.lo - c) / (2.0f * half) + 0.5f, 0.0f, 1.0f);
  const glm::vec2 hi = glm::clamp((b.hi - c) / (2.0f * half) + 0.5f, 0.0f, 1.0f);
  coverage = (hi.x - lo.x) * (hi.y - lo.y);
}

}  // namespace

PartGpu fit_part(const LightPart& part, const glm::vec3& center, float radius, int size) {
  return fit_part(part, CasterBounds{center, radius, {}}, size);
}

PartGpu fit_part(const LightPart& part, const CasterBounds& casters, int size, float* coverage) {
  PartGpu g{};
  g.color = glm::vec4(part.color, part.sub_light_size);
  const glm::vec3 center = casters.center;
  // A little margin so that casters on the sphere's rim are not clipped by rounding.
  float radius = std::max(casters.radius * 1.02f, 1e-4f);
  glm::vec2 c(0.0f);
  float cover = 0.0f;
  if (part.directional) {
    glm::vec3 dir = glm::normalize(part.direction);
    glm::vec3 eye = center - dir * (2.0f * radius);
    glm::mat4 view = glm::lookAt(eye, center, any_perpendicular(dir));
    float n = radius, f = 3.0f * radius;
    // The sphere's square, or the casters' own projection where that is smaller.
    float half = radius;
    tighten(view, false, casters.points, 0.0f, size, c, half, cover);
    glm::mat4 proj = glm::ortho(c.x - half, c.x + half, c.y - half, c.y + half, n, f);
    g.view_proj = proj * view;
    g.origin = glm::vec4(eye, 0.0f);
    g.forward = glm::vec4(dir, part.weight);
    g.params = glm::vec4(n, f, 2.0f * half / size, 2.0f * radius);
    const glm::vec3 co = glm::mat3(view) * part.sub_light_offset;
    g.cell_offset = glm::vec4(co.x, co.y, 0.0f, 0.0f);
    if (coverage) *coverage = cover;
    return g;
  }
  glm::vec3 to_c = center - part.position;
  float d = glm::length(to_c);
  glm::vec3 fwd;
  float half_angle, n, f;
  // The cone from the part that just holds the casters' sphere: every ray from the part to a
  // shadowed point crosses a caster, so it lies inside; outside it nothing is shadowed. The
  // casters' own projection is usually smaller (a sphere's square holds a tall model's outline
  // with much room to spare): the frustum is then the square around that.
  const bool outside = d > radius * 1.05f;
  if (outside) {
    fwd = to_c / d;
    half_angle = std::asin(std::min(radius / d, 0.999f));
    n = std::max(d - radius, d * 1e-3f);
    f = d + radius;
  } else {
    // The part sits among the casters: look the way the light faces with a wide frustum.
    fwd = glm::normalize(part.direction);
    half_angle = glm::radians(75.0f);
    n = radius * 1e-3f;
    f = d + radius;
  }
  float half = std::tan(half_angle);  // tangent of the frustum's half-width
  glm::mat4 view = glm::lookAt(part.position, part.position + fwd, any_perpendicular(fwd));
  // The near plane at the casters' nearest vertex rather than their sphere's: it sets the
  // blocker search's reach (smooth_visibility searches the sub-light's cone through the near
  // plane, (s / 2) (d_r - d_near) / d_near), which the sphere of casters far apart (a sphere
  // and a box, analytic_overlap) or of a box (its corners) made needlessly wide.
  if (outside) tighten(view, true, casters.points, 0.5f * n, size, c, half, cover, &n);
  glm::mat4 proj = glm::frustum((c.x - half) * n, (c.x + half) * n, (c.y - half) * n,
                                (c.y + half) * n, n, f);
  g.view_proj = proj * view;
  g.origin = glm::vec4(part.position, 1.0f);
  g.forward = glm::vec4(fwd, part.weight);
  g.params = glm::vec4(n, f, 2.0f * half / size, part.sub_light_reach);
  // The sub-light's rectangle seen from the part: its axes' components across the view (the
  // component along the view axis moves no lookup, to first order).
  const glm::mat3 r(view);
  const glm::vec3 cu = r * part.sub_light_u, cv = r * part.sub_light_v;
  g.cell = glm::vec4(cu.x, cu.y, cv.x, cv.y);
  const glm::vec3 co = r * part.sub_light_offset;
  g.cell_offset = glm::vec4(co.x, co.y, 0.0f, 0.0f);
  if (coverage) *coverage = cover;
  return g;
}

ShadowMaps::ShadowMaps(const std::vector<LightPart>& parts, const CasterBounds& casters,
                       const ShadowMapOptions& options) {
  if (parts.empty()) throw InputError("the scene's lights give no light parts");
  GLint max_layers = 0, max_size = 0;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (static_cast<GLint>(parts.size()) > max_layers)
    throw InputError(fmt::format("{} light parts, but this GL allows at most {} shadow-map layers",
                                 parts.size(), max_layers));
  size_ = std::min(options.size, max_size);
  while (size_ > 16 &&
         static_cast<std::size_t>(size_) * size_ * 4 * parts.size() > options.max_bytes)
    size_ /= 2;
  if (size_ != options.size)
    spdlog::warn("shadow maps: {} parts of {}^2 exceed {} MiB; using {}^2", parts.size(),
                 options.size, options.max_bytes >> 20, size_);
  fit(parts, casters);

  GLuint id;
  glCreateBuffers(1, &id);
  ssbo_ = gl::Buffer(id);
  glNamedBufferStorage(id, parts_.size() * sizeof(PartGpu), parts_.data(), GL_DYNAMIC_STORAGE_BIT);

  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
  texture_ = gl::Texture(id);
  glTextureStorage3D(id, 1, GL_DEPTH_COMPONENT32F, size_, size_, static_cast<GLsizei>(parts_.size()));
  gl::set_filter_clamped(id, GL_NEAREST, GL_NEAREST);
  glTextureParameteri(id, GL_TEXTURE_COMPARE_MODE, GL_NONE);

  glCreateFramebuffers(1, &id);
  fbo_ = gl::Framebuffer(id);
  glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, texture_.get(), 0);
  glNamedFramebufferDrawBuffer(id, GL_NONE);
  glNamedFramebufferReadBuffer(id, GL_NONE);
  if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError("shadow-map framebuffer is incomplete");

  layered_extension_ = !options.force_geometry_shader &&
                       gl::has_gl_extension("GL_ARB_shader_viewport_layer_array");
  if (layered_extension_)
    program_ = gl::make_program({{GL_VERTEX_SHADER, {"src/shadowmaps/parts.glsl", "src/shadowmaps/shadow_layered.vert"}},
                                 {GL_FRAGMENT_SHADER, {"src/shadowmaps/shadow_depth.frag"}}},
                                "#extension GL_ARB_shader_viewport_layer_array : require\n");
  else
    program_ = gl::make_program({{GL_VERTEX_SHADER, {"src/shadowmaps/shadow_gs.vert"}},
                                 {GL_GEOMETRY_SHADER, {"src/shadowmaps/parts.glsl", "src/shadowmaps/shadow_layered.geom"}},
                                 {GL_FRAGMENT_SHADER, {"src/shadowmaps/shadow_depth.frag"}}});
}

void ShadowMaps::refit(const std::vector<LightPart>& parts, const CasterBounds& casters) {
  if (parts.size() != parts_.size())
    throw RuntimeError(fmt::format("shadow maps: refit with {} parts, made for {}", parts.size(),
                                   parts_.size()));
  fit(parts, casters);
  glNamedBufferSubData(ssbo_.get(), 0, parts_.size() * sizeof(PartGpu), parts_.data());
}

void ShadowMaps::fit(const std::vector<LightPart>& parts, const CasterBounds& casters) {
  parts_.clear();
  double sum = 0.0;
  for (const auto& p : parts) {
    float c = 0.0f;
    parts_.push_back(fit_part(p, casters, size_, &c));
    sum += c;
  }
  coverage_ = parts_.empty() ? 0.0f : static_cast<float>(sum / parts_.size());
}

const char* ShadowMaps::path() const {
  return layered_extension_ ? "ARB_shader_viewport_layer_array" : "geometry shader";
}

void ShadowMaps::render(const std::vector<ShadowCaster>& casters, float bias_slope,
                        float bias_constant) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  glViewport(0, 0, size_, size_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);  // scanned meshes are open: both sides must cast
  glDisable(GL_BLEND);
  const float one = 1.0f;
  glClearBufferfv(GL_DEPTH, 0, &one);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(bias_slope, bias_constant);
  glUseProgram(program_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, ssbo_.get());
  const GLint model_loc = glGetUniformLocation(program_.get(), "fss_model");
  for (const ShadowCaster& c : casters) {
    glProgramUniformMatrix4fv(program_.get(), model_loc, 1, GL_FALSE, glm::value_ptr(c.model));
    const gl::GpuMesh* m = c.mesh;
    glBindVertexArray(m->vao.get());
    glDrawElementsInstanced(GL_TRIANGLES, m->index_count, GL_UNSIGNED_INT, nullptr,
                            static_cast<GLsizei>(parts_.size()));
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  if (bounds_) build_depth_bounds();
}

std::size_t ShadowMaps::bytes() const {
  std::size_t b = static_cast<std::size_t>(size_) * size_ * 4 * parts_.size();
  b += static_cast<std::size_t>(bounds_w_) * bounds_h_ * 8 * parts_.size();
  return b;
}

namespace {
// Levels of the pyramid for a map side: ceil(side / 8), then halved (rounding up) to 1.
constexpr int depth_bounds_level_count(int side) {
  int n = 1;
  for (int s = (side + 7) / 8; s > 1; s = (s + 1) / 2) ++n;
  return n;
}
}  // namespace
static_assert(depth_bounds_level_count(kMaxShadowMapSize) <= ShadowMaps::kMaxDepthBoundsLevels,
              "visibility.glsl's fss_depth_bounds_level[] must hold every level");

void ShadowMaps::enable_depth_bounds() {
  if (bounds_ || size_ < 8) return;
  // Every level in one texture level (a mip atlas): level 0 at the origin, the levels above it
  // stacked in a column to its right. A lookup then always fetches from texture level 0 at a
  // per-pixel offset: llvmpipe fetched some invocations' texels from another invocation's mip
  // level when texelFetch's level differed within one SIMD batch, and the early out found
  // umbra at lit pixels and vertices (docs/rendering.md). Sizes round up, so that every map
  // texel is inside level 0 and every texel of a level inside one of the level above.
  bounds_levels_.clear();
  int s = (size_ + 7) / 8;
  const int x = s;  // the column of the levels above level 0
  int y = 0;
  bounds_levels_.push_back({0, 0, s, 0});
  while (s > 1) {
    s = (s + 1) / 2;
    bounds_levels_.push_back({x, y, s, 0});
    y += s;
  }
  bounds_w_ = bounds_levels_.size() > 1 ? x + bounds_levels_[1].z : x;
  bounds_h_ = std::max(bounds_levels_[0].z, y);
  GLuint id;
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
  bounds_ = gl::Texture(id);
  glTextureStorage3D(id, 1, GL_RG32F, bounds_w_, bounds_h_, static_cast<GLsizei>(parts_.size()));
  gl::set_filter_clamped(id, GL_NEAREST, GL_NEAREST);
  bounds_program_ = gl::make_program({{GL_COMPUTE_SHADER, {"src/shadowmaps/depth_bounds.comp"}}});
}

void ShadowMaps::build_depth_bounds() {
  const GLuint prog = bounds_program_.get();
  glUseProgram(prog);
  glBindTextureUnit(0, texture_.get());
  glProgramUniform1i(prog, glGetUniformLocation(prog, "u_depth"), 0);
  const GLint level_loc = glGetUniformLocation(prog, "u_level");
  const GLint from_loc = glGetUniformLocation(prog, "u_from");
  // The depth pass's writes must land before the first level reads them as a texture.
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
  glBindImageTexture(0, bounds_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_RG32F);
  for (std::size_t k = 0; k < bounds_levels_.size(); ++k) {
    const glm::ivec4& l = bounds_levels_[k];
    const glm::ivec4 from = k > 0 ? bounds_levels_[k - 1] : glm::ivec4(0, 0, size_, 0);
    glProgramUniform3i(prog, level_loc, l.x, l.y, l.z);
    glProgramUniform4i(prog, from_loc, from.x, from.y, from.z, k > 0 ? 1 : 0);
    glDispatchCompute(static_cast<GLuint>((l.z + 7) / 8), static_cast<GLuint>((l.z + 7) / 8),
                      static_cast<GLuint>(parts_.size()));
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  }
}

}  // namespace fss
