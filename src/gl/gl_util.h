#pragma once
// Small RAII helpers over GL 4.5 direct state access. Internal to the library.
#include <epoxy/gl.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "fss/image.h"
#include "fss/mesh.h"

namespace fss::gl {

// Owns one GL object name; `deleter` is glDeleteBuffers-style.
template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = 0;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }
  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  GLuint id_ = 0;
};

void delete_buffer(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);
void delete_sampler(GLuint id);
void delete_query(GLuint id);
using Buffer = Handle<delete_buffer>;
using Texture = Handle<delete_texture>;
using Framebuffer = Handle<delete_framebuffer>;
using VertexArray = Handle<delete_vertex_array>;
using Program = Handle<delete_program>;
using Sampler = Handle<delete_sampler>;
using Query = Handle<delete_query>;

// One piece of a shader: an embedded file by name, or generated text (then `name` is only
// used in messages).
struct ShaderSource {
  std::string name;
  std::string text;  // empty: detail::embedded(name)
  ShaderSource(const char* file) : name(file) {}  // NOLINT: a file name converts implicitly
  ShaderSource(std::string file) : name(std::move(file)) {}  // NOLINT
  ShaderSource(std::string what, std::string generated)
      : name(std::move(what)), text(std::move(generated)) {}
};
struct ShaderStage {
  GLenum type;
  std::vector<ShaderSource> sources;  // concatenated in order
};
// Compiles and links; throws RuntimeError with the driver's log and the file names.
Program make_program(const std::vector<ShaderStage>& stages, const std::string& preamble = "");

// Interleaved position+normal+uv vertex buffer (attributes 0, 1, 2; uv zero where the mesh has
// none) and index buffer of a mesh.
struct GpuMesh {
  VertexArray vao;
  Buffer vertices;
  Buffer indices;
  GLsizei index_count = 0;
  GLsizei vertex_count = 0;
};
// `order`, when given, is the index buffer to upload instead: a permutation of the mesh's
// triangles (shading/clusters.h), not checked.
GpuMesh upload_mesh(const Mesh& mesh, const std::vector<std::uint32_t>* order = nullptr);
// Positions only (attribute 0, 12 bytes a vertex) and the index buffer: what the shadow pass
// reads, a third of upload_mesh's vertex traffic.
GpuMesh upload_positions(const Mesh& mesh);

// An sRGB colour texture (SRGB8, so that sampling returns linear values) from RGB8 pixels
// stored top row first, flipped so that t = 0 is the bottom row (Mesh::uvs' convention);
// mipmapped, trilinear, repeating (glTF's default sampler).
Texture upload_srgb_texture(const Image& image);

// A texture's filters, and clamp-to-edge on every axis (S, T and R): lookups never wrap.
void set_filter_clamped(GLuint texture, GLenum min_filter, GLenum mag_filter);

// A w x h 2D texture of one level in `format`, bilinear and clamped (set_filter_clamped).
Texture make_linear_texture(GLenum format, int w, int h);

// A w x h 2D texture of one level in `format`, default sampling.
Texture make_texture(GLenum format, int w, int h);
// A framebuffer drawing into `colors` (attachments 0, 1, ... in order) and `depth` (0: none);
// RuntimeError naming `what` if the GL finds it incomplete.
Framebuffer make_framebuffer(std::initializer_list<GLuint> colors, GLuint depth, const char* what,
                             int w, int h);
// A framebuffer whose one colour attachment is `texture` (w x h); RuntimeError naming `what`
// if the GL finds it incomplete.
Framebuffer make_color_framebuffer(GLuint texture, const char* what, int w, int h);

// GPU timestamp query pairs kept in a ring so that reading a result never stalls the frame
// that is being issued (results arrive a few frames late).
class GpuTimer {
 public:
  GpuTimer();
  void begin();
  void end();
  // Milliseconds of the most recent finished measurement, or -1 if none is ready. With
  // `wait`, blocks until the latest issued one is done (for one-off renders).
  double last_ms(bool wait);

 private:
  static constexpr int kRing = 4;
  Query queries_[2 * kRing];
  int issued_ = 0;
  int read_ = 0;
  double last_ = -1.0;
};

bool has_gl_extension(const char* name);

}  // namespace fss::gl
