#pragma once
// The objects' shadow kept on their surfaces while the maps are reused (render.shadow_cache).
// With the lights and casters still, the shadow at a surface point does not depend on the
// camera. The receiver keeps it in a texture on the plane (receiver_cache.h); the meshes have
// no atlas to lay one on, so each triangle gets its own lattice of samples instead, R + 1
// along each edge at the barycentric points (i/R, j/R), as in Yuksel, Keyser and House 2010,
// "Mesh colors" (ACM TOG 29(2)): the fill runs the technique once per sample, and a pixel of
// the object pass interpolates the three samples of the lattice cell its point falls in.
// R is chosen per triangle from its size on screen when the lattice is laid out, so that
// samples lie at most kSpacing pixels apart; a camera that comes much closer lays it out
// again (needs_layout). The vertex cache answers a triangle instead (no lattice) where its
// longest edge is at most that (R = 1: its corners), where all three vertices are exactly lit
// or all three in umbra (the vertex cache's shortcut), and where it faces away from the eye by
// more than a camera move short of the next layout can turn it. An open mesh shows its back
// faces too: those get a lattice of their own, with the normal turned round, by the same rules
// (docs/rendering.md, "The objects' shadow kept on their surfaces").
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "fss/mesh.h"
#include "gl/gl_util.h"
#include "shading/clusters.h"

namespace fss {

class SurfaceCache {
 public:
  // The samples' largest spacing in pixels at layout; kept up to a quarter closer (below).
  static constexpr float kSpacing = 0.75f;
  // A sample's shadow, visibility, distance and direct light as three half-float pairs
  // (surface_cache.frag): half floats hold 0 and 1 exactly and the rest to 2^-11. The
  // samples' buffer is counted in slots of this size.
  static constexpr std::size_t kSampleBytes = 12;
  // Each lattice starts with a header of this many slots: the affine map from a world point
  // on its triangle to its barycentric coordinates, two rows of four floats (surface_cache.frag
  // writes it with the samples). A pixel of the object pass reads those 8 floats instead of
  // the triangle's 3 indices and 9 vertex coordinates, and transforms none of them.
  static constexpr std::uint32_t kHeaderSlots = 3;
  // At most this many samples over all objects (kSampleBytes each); past it the
  // spacing grows until they fit.
  static constexpr std::size_t kMaxSamples = std::size_t{1} << 22;
  static constexpr int kMaxLattice = 32;  // samples along an edge, less one
  // Shader storage bindings (surface_cache.frag, object.frag).
  static constexpr int kVerticesBinding = 2, kIndicesBinding = 3, kMetaBinding = 4,
                       kSamplesBinding = 5, kJobsBinding = 6;

  // The camera the layout is made for: its position and a pixel's world size at unit
  // distance; an orthographic one by the direction towards it and a pixel's world size.
  struct View {
    glm::vec3 eye{0.0f};
    float pixel = 0.0f;
    bool orthographic = false;
    glm::vec3 backward{0.0f, 0.0f, 1.0f};  // orthographic: the unit direction towards the eye
  };
  struct Object {
    const Mesh* mesh = nullptr;      // the CPU mesh (its vertex order is the GPU buffer's)
    const gl::GpuMesh* gpu = nullptr;  // its index buffer holds the triangles in draw order
    glm::mat4 motion{1.0f};
    bool two_sided = false;  // drawn without culling: its back faces are seen too
    GLuint vertex_shadow = 0;  // the filled vertex cache (vertex_cache.vert: two vec4 a vertex)
    // The camera's clusters of the index buffer (clusters.h), or null: the plain draw keeps
    // them, so that a frame culls it as it does the whole mesh.
    const std::vector<shading::Cluster>* clusters = nullptr;
  };

  // Lays the lattices out for `view` (reading each object's index buffer back once, and its
  // vertex cache).
  void layout(const std::vector<Object>& objects, const View& view);
  // Runs `program` (fullscreen.vert + surface_cache.frag with the technique bound) over every
  // sample. `model` sets an object's u_model and u_normal_matrix on it. Leaves its own
  // framebuffer bound.
  template <class SetModel>
  void fill(GLuint program, GLuint empty_vao, SetModel&& model) {
    fill_begin(program, empty_vao);
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      model(program, i);
      fill_object(program, i);
    }
    fill_end();
  }
  // A camera this much closer (or zoomed in) would see the samples more than kSpacing / 0.75
  // pixels apart.
  bool needs_layout(const View& view) const { return !laid_out() || moved_too_far(view, view_, nearest_); }
  // The rule: `now` against the view a cache was made for, whose nearest point lay `nearest`
  // away (also the receiver's texture's, renderer.cpp).
  static bool moved_too_far(const View& now, const View& then, float nearest);
  // How the object pass draws an object while its cache answers: its triangles from
  // `indices`, first `plain` indices that its vertices answer (object.frag without
  // FSS_OBJECT_LATTICE), then `lattice` indices of triangles with a lattice on some side (with
  // it; gl_PrimitiveID counts them from 0). `plain_clusters`: the object's clusters with the
  // plain triangles of each, as ranges of `indices` (those with none left out; empty without
  // clusters); never null. The lattice draw stays one draw: gl_PrimitiveID would restart in each range.
  struct Draw {
    GLuint indices = 0;
    GLsizei plain = 0, lattice = 0;
    const std::vector<shading::Cluster>* plain_clusters = nullptr;
  };
  // Binds object i's buffers for the object pass (object.frag's FSS_OBJECT_LATTICE).
  Draw bind(std::size_t object) const;
  void invalidate() { valid_ = false; }
  bool valid() const { return valid_; }
  bool laid_out() const { return !objects_.empty(); }
  std::uint64_t samples() const { return samples_; }
  // Triangles with a lattice on some side.
  std::uint64_t lattice_triangles() const { return lattices_; }
  // The samples' buffers, headers included.
  std::uint64_t bytes() const { return slots_ * kSampleBytes; }

 private:
  struct Group {  // the triangles of one lattice size and side, filled by one draw
    int r = 1;
    bool back = false;
    std::uint32_t job_offset = 0, count = 0, sample_base = 0;  // sample_base: its first slot
  };
  struct PerObject {
    std::vector<std::uint32_t> indices;  // read back: the triangles in draw order
    // meta: two entries (front, back) a triangle of the lattice draw, in its order.
    gl::Buffer meta, jobs, samples, draw_indices;
    std::uint32_t plain_triangles = 0, lattice_triangles = 0;
    std::vector<shading::Cluster> plain_clusters;
    std::vector<Group> groups;
    GLuint vertices = 0, index_buffer = 0;
  };
  void fill_begin(GLuint program, GLuint empty_vao);
  void fill_object(GLuint program, std::size_t i);
  void fill_end();

  static constexpr int kFillWidth = 2048;  // fragments a row of a fill draw
  gl::Framebuffer fbo_;  // without attachments, kFillWidth wide
  int fbo_height_ = 0;
  std::vector<PerObject> objects_;
  View view_;
  float nearest_ = 0.0f;  // the nearest triangle's distance at layout
  float spacing_ = kSpacing;
  std::uint64_t samples_ = 0, slots_ = 0, lattices_ = 0;
  bool valid_ = false;
};

}  // namespace fss
