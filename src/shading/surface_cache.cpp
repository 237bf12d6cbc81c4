#include "shading/surface_cache.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fss {

namespace {

// Samples of a lattice of R segments an edge: (R + 1)(R + 2) / 2 (surface_cache.frag).
std::uint32_t lattice_samples(int r) { return static_cast<std::uint32_t>((r + 1) * (r + 2) / 2); }

// The slots a lattice of R takes: its header and its samples.
std::uint32_t lattice_slots(int r) { return SurfaceCache::kHeaderSlots + lattice_samples(r); }

// A triangle's lattice entry (object.frag): 0 = its vertices answer, else R in the top six
// bits and the slot of the lattice's header below.
constexpr int kBaseBits = 26;
// Every lattice holds at least 3 samples, so headers at most double the slots.
static_assert(2 * SurfaceCache::kMaxSamples < (std::size_t{1} << kBaseBits));
static_assert(SurfaceCache::kMaxLattice < 64);

}  // namespace

void SurfaceCache::layout(const std::vector<Object>& objects, const View& view) {
  valid_ = false;
  objects_.resize(objects.size());
  view_ = view;
  // Per triangle its longest edge over its distance from the eye (less its own size, so
  // that no point of it lies nearer): the samples it needs are that over the spacing.
  std::vector<std::vector<float>> ratio(objects.size());
  std::vector<std::vector<std::uint8_t>> sides(objects.size());
  nearest_ = std::numeric_limits<float>::max();
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const Object& ob = objects[o];
    PerObject& po = objects_[o];
    if (po.indices.size() != ob.mesh->indices.size()) {
      po.indices.resize(ob.mesh->indices.size());
      if (!po.indices.empty())
        glGetNamedBufferSubData(ob.gpu->indices.get(), 0,
                                static_cast<GLsizeiptr>(po.indices.size() * sizeof(std::uint32_t)),
                                po.indices.data());
    }
    po.vertices = ob.gpu->vertices.get();
    po.index_buffer = ob.gpu->indices.get();
    // The vertices' shadow (vertex_cache.vert: shadow, visibility, distance, 1; direct light).
    std::vector<glm::vec4> vertex(2 * ob.mesh->positions.size());
    if (!vertex.empty())
      glGetNamedBufferSubData(ob.vertex_shadow, 0,
                              static_cast<GLsizeiptr>(vertex.size() * sizeof(glm::vec4)), vertex.data());
    // A motion that mirrors turns the world winding round: cross(M a, M b) = det(M) M^-T
    // cross(a, b), so the front's normal is the world edges' cross product times det's sign.
    const float handed = glm::determinant(glm::mat3(ob.motion)) < 0.0f ? -1.0f : 1.0f;
    const std::size_t n = po.indices.size() / 3;
    ratio[o].resize(n);
    sides[o].resize(n);
    for (std::size_t t = 0; t < n; ++t) {
      glm::vec3 p[3];
      bool lit = true, umbra = true;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = po.indices[3 * t + k];
        p[k] = glm::vec3(ob.motion * glm::vec4(ob.mesh->positions[v], 1.0f));
        lit = lit && vertex[2 * v].x == 0.0f;
        umbra = umbra && vertex[2 * v].x == 1.0f;
      }
      const glm::vec3 c = (p[0] + p[1] + p[2]) / 3.0f;
      float edge = 0.0f, radius = 0.0f;
      for (int k = 0; k < 3; ++k) {
        edge = std::max(edge, glm::length(p[(k + 1) % 3] - p[k]));
        radius = std::max(radius, glm::length(p[k] - c));
      }
      // A triangle the eye lies on or inside of gets the finest lattice; with an orthographic
      // camera a pixel's size does not depend on the distance.
      const float d =
          view.orthographic ? 1.0f : std::max(glm::length(c - view.eye) - radius, 1e-4f);
      nearest_ = std::min(nearest_, d);
      ratio[o][t] = edge / (d * view.pixel);  // its longest edge in pixels, at its nearest
      // Which sides may be seen before the next layout: until then the eye moves by at most a
      // quarter of the nearest distance, which turns the direction to any point by at most
      // asin(1/4) = 14.5 degrees; a side facing away by more than 17.5 degrees stays hidden.
      const glm::vec3 g = handed * glm::cross(p[1] - p[0], p[2] - p[0]);
      const glm::vec3 to_eye = view.orthographic ? view.backward : view.eye - c;
      const float gl = glm::length(g), el = glm::length(to_eye);
      const float facing = gl > 0.0f && el > 0.0f ? glm::dot(g, to_eye) / (gl * el) : 0.0f;
      constexpr float kMargin = 0.3f;  // sin(17.5 degrees)
      // Bit 0: the front side needs a lattice, bit 1: the back side (open meshes). The front
      // needs none where the vertices' shortcut answers (all lit or all in umbra); the
      // vertices hold the front's values, so an open mesh's back side always has its own.
      std::uint8_t need = 0;
      if (!lit && !umbra && facing > -kMargin) need |= 1;
      if (ob.two_sided && facing < kMargin) need |= 2;
      sides[o][t] = need;
    }
  }
  // The spacing: kSpacing pixels, or wider until the samples fit.
  spacing_ = kSpacing;
  auto lattice = [&](float r) {
    return std::clamp(static_cast<int>(std::ceil(r / spacing_ - 1e-4f)), 1, kMaxLattice);
  };
  for (;;) {
    std::uint64_t total = 0;
    for (std::size_t o = 0; o < objects.size(); ++o)
      for (std::size_t t = 0; t < ratio[o].size(); ++t) {
        const int R = lattice(ratio[o][t]);
        if (R > 1 && (sides[o][t] & 1)) total += lattice_samples(R);
        if (sides[o][t] & 2) total += lattice_samples(R);
      }
    if (total <= kMaxSamples) break;
    spacing_ *= 1.05f * std::sqrt(static_cast<float>(total) / kMaxSamples);
  }
  samples_ = slots_ = lattices_ = 0;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    PerObject& po = objects_[o];
    const std::size_t n = ratio[o].size();
    // The triangles by lattice size and side, each group one fill draw.
    std::vector<std::vector<std::uint32_t>> by_size(2 * (kMaxLattice + 1));
    for (std::size_t t = 0; t < n; ++t) {
      const int R = lattice(ratio[o][t]);
      if (R > 1 && (sides[o][t] & 1)) by_size[2 * R].push_back(static_cast<std::uint32_t>(t));
      if (sides[o][t] & 2) by_size[2 * R + 1].push_back(static_cast<std::uint32_t>(t));
    }
    std::vector<std::uint32_t> meta(2 * std::max<std::size_t>(n, 1), 0u), jobs;
    po.groups.clear();
    std::uint32_t base = 0;
    for (int R = 1; R <= kMaxLattice; ++R)
      for (int side = 0; side < 2; ++side) {
        const auto& tris = by_size[2 * R + side];
        if (tris.empty()) continue;
        Group g;
        g.r = R;
        g.back = side == 1;
        g.job_offset = static_cast<std::uint32_t>(jobs.size());
        g.count = static_cast<std::uint32_t>(tris.size());
        g.sample_base = base;
        const std::uint32_t S = lattice_slots(R);
        for (std::size_t k = 0; k < tris.size(); ++k)
          meta[2 * tris[k] + side] =
              (static_cast<std::uint32_t>(R) << kBaseBits) | (base + static_cast<std::uint32_t>(k) * S);
        jobs.insert(jobs.end(), tris.begin(), tris.end());
        base += g.count * S;
        samples_ += std::uint64_t{g.count} * lattice_samples(R);
        po.groups.push_back(g);
      }
    slots_ += base;
    // The triangles in the order the object pass draws them: those its vertices answer on
    // every side first, then those with a lattice, each part in draw order. The two parts are
    // two draws with two shaders (draw()), so that the lattice's reads are in no shader
    // drawing the first: llvmpipe runs both sides of a branch over a block of pixels, so with
    // one shader every block of the model's sub-pixel triangles paid for them.
    std::vector<std::uint32_t> order;
    order.reserve(po.indices.size());
    std::vector<std::uint32_t> lattice_meta;
    for (int part = 0; part < 2; ++part)
      for (std::size_t t = 0; t < n; ++t) {
        const bool has = meta[2 * t] != 0u || meta[2 * t + 1] != 0u;
        if (has != (part == 1)) continue;
        order.insert(order.end(), po.indices.begin() + 3 * t, po.indices.begin() + 3 * t + 3);
        if (has) lattice_meta.insert(lattice_meta.end(), {meta[2 * t], meta[2 * t + 1]});
      }
    // Each cluster's plain triangles lie together in the plain part, in the clusters' order.
    po.plain_clusters.clear();
    if (objects[o].clusters) {
      std::uint32_t next = 0;
      for (const shading::Cluster& c : *objects[o].clusters) {
        shading::Cluster p = c;
        p.first = 3 * next;
        p.count = 0;
        for (std::uint32_t t = c.first / 3; t < (c.first + c.count) / 3; ++t)
          if (meta[2 * t] == 0u && meta[2 * t + 1] == 0u) p.count += 3;
        next += p.count / 3;
        if (p.count > 0) po.plain_clusters.push_back(p);
      }
    }
    po.lattice_triangles = static_cast<std::uint32_t>(lattice_meta.size() / 2);
    po.plain_triangles = static_cast<std::uint32_t>(n) - po.lattice_triangles;
    lattices_ += po.lattice_triangles;
    auto make = [](gl::Buffer& buffer, const void* data, std::size_t bytes) {
      GLuint id;
      glCreateBuffers(1, &id);
      buffer = gl::Buffer(id);
      glNamedBufferStorage(id, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 16)), data,
                           0);
    };
    make(po.draw_indices, order.data(), order.size() * sizeof(std::uint32_t));
    make(po.meta, lattice_meta.data(), lattice_meta.size() * sizeof(std::uint32_t));
    if (jobs.empty()) jobs.push_back(0);
    make(po.jobs, jobs.data(), jobs.size() * sizeof(std::uint32_t));
    make(po.samples, nullptr, static_cast<std::size_t>(base) * kSampleBytes);
  }
}

bool SurfaceCache::moved_too_far(const View& now, const View& then, float nearest) {
  // Every point lay at least `nearest` away: a move of a quarter of that brings none more
  // than 4/3 closer, and a pixel at most 4/3 smaller keeps the spacing under one pixel. Both
  // turn the direction towards the eye by at most 14.5 degrees (the sides kept, layout()).
  if (now.orthographic != then.orthographic || now.pixel < 0.75f * then.pixel) return true;
  if (now.orthographic) return glm::dot(now.backward, then.backward) < 0.968f;  // cos 14.5
  return glm::length(now.eye - then.eye) > 0.25f * nearest;
}

void SurfaceCache::fill_begin(GLuint program, GLuint empty_vao) {
  // The tallest draw's rows: a framebuffer without attachments takes its size from its
  // defaults.
  int rows = 1;
  for (const PerObject& po : objects_)
    for (const Group& g : po.groups)
      rows = std::max(rows, static_cast<int>((static_cast<std::uint64_t>(g.count) * lattice_samples(g.r) +
                                              kFillWidth - 1) / kFillWidth));
  if (!fbo_ || rows > fbo_height_) {
    GLuint id;
    glCreateFramebuffers(1, &id);
    fbo_ = gl::Framebuffer(id);
    glNamedFramebufferParameteri(id, GL_FRAMEBUFFER_DEFAULT_WIDTH, kFillWidth);
    glNamedFramebufferParameteri(id, GL_FRAMEBUFFER_DEFAULT_HEIGHT, rows);
    fbo_height_ = rows;
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_.get());
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glUseProgram(program);
  glProgramUniform1i(program, glGetUniformLocation(program, "u_fill_width"), kFillWidth);
  glBindVertexArray(empty_vao);
}

void SurfaceCache::fill_object(GLuint program, std::size_t i) {
  const PerObject& po = objects_[i];
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kVerticesBinding, po.vertices);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kIndicesBinding, po.index_buffer);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kJobsBinding, po.jobs.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSamplesBinding, po.samples.get());
  const GLint r_loc = glGetUniformLocation(program, "u_lattice");
  const GLint back_loc = glGetUniformLocation(program, "u_back");
  const GLint job_loc = glGetUniformLocation(program, "u_job_base");
  const GLint sample_loc = glGetUniformLocation(program, "u_sample_base");
  const GLint count_loc = glGetUniformLocation(program, "u_fill_count");
  for (const Group& g : po.groups) {
    const auto count = static_cast<GLsizei>(g.count * lattice_samples(g.r));
    glProgramUniform1i(program, r_loc, g.r);
    glProgramUniform1i(program, back_loc, g.back);
    glProgramUniform1ui(program, job_loc, g.job_offset);
    glProgramUniform1ui(program, sample_loc, g.sample_base);
    glProgramUniform1i(program, count_loc, count);
    // Only the rows the draw's samples take.
    glViewport(0, 0, kFillWidth, (count + kFillWidth - 1) / kFillWidth);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
}

void SurfaceCache::fill_end() {
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  valid_ = true;
}

SurfaceCache::Draw SurfaceCache::bind(std::size_t object) const {
  const PerObject& po = objects_[object];
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kMetaBinding, po.meta.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSamplesBinding, po.samples.get());
  return {po.draw_indices.get(), static_cast<GLsizei>(3 * po.plain_triangles),
          static_cast<GLsizei>(3 * po.lattice_triangles), &po.plain_clusters};
}

}  // namespace fss
