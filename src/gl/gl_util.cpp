#include "gl/gl_util.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>
#include <initializer_list>

#include <fmt/format.h>

#include "detail/embedded.h"
#include "fss/error.h"

namespace fss::gl {

void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }
void delete_sampler(GLuint id) { glDeleteSamplers(1, &id); }
void delete_query(GLuint id) { glDeleteQueries(1, &id); }

namespace {

std::string stage_name(GLenum t) {
  switch (t) {
    case GL_VERTEX_SHADER: return "vertex";
    case GL_GEOMETRY_SHADER: return "geometry";
    case GL_FRAGMENT_SHADER: return "fragment";
    case GL_COMPUTE_SHADER: return "compute";
    default: return "shader";
  }
}

}  // namespace

Program make_program(const std::vector<ShaderStage>& stages, const std::string& preamble) {
  Program program(glCreateProgram());
  std::vector<GLuint> shaders;
  std::string files;
  for (const auto& st : stages) {
    std::string text = "#version 450 core\n" + preamble;
    std::string names;
    for (const auto& s : st.sources) {
      // #line keeps the driver's line numbers meaningful per file (file index = position).
      text += fmt::format("#line 1 {}\n", &s - st.sources.data());
      text += s.text.empty() ? detail::embedded(s.name) : s.text;
      text += "\n";
      names += (names.empty() ? "" : " + ") + s.name;
    }
    files += (files.empty() ? "" : "; ") + names;
    GLuint sh = glCreateShader(st.type);
    const char* src = text.c_str();
    glShaderSource(sh, 1, &src, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[8192];
      glGetShaderInfoLog(sh, sizeof log, nullptr, log);
      glDeleteShader(sh);
      for (GLuint s : shaders) glDeleteShader(s);
      throw RuntimeError(fmt::format("{} shader ({}) does not compile: {}", stage_name(st.type),
                                     names, log));
    }
    glAttachShader(program.get(), sh);
    shaders.push_back(sh);
  }
  glLinkProgram(program.get());
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[8192];
    glGetProgramInfoLog(program.get(), sizeof log, nullptr, log);
    throw RuntimeError(fmt::format("shader program ({}) does not link: {}", files, log));
  }
  return program;
}

namespace {

// A vertex buffer of `floats` floats for each of the mesh's vertices, with the attributes `sizes` (floats each,
// locations 0, 1, ... in order), and the mesh's triangles reordered for the post-transform
// vertex cache (meshoptimizer's Forsyth-style optimiser): each vertex is shaded about once
// instead of up to six times. Same triangles, same winding; only the draw order changes.
// `given`, when not null, is that order already (the camera's clusters).
GpuMesh upload(const float* vertices, int floats, std::initializer_list<GLint> sizes,
               const Mesh& mesh, const std::vector<std::uint32_t>* given = nullptr) {
  GpuMesh g;
  GLuint ids[2];
  glCreateBuffers(2, ids);
  g.vertices = Buffer(ids[0]);
  g.indices = Buffer(ids[1]);
  glNamedBufferStorage(ids[0], mesh.positions.size() * floats * sizeof(float), vertices, 0);
  std::vector<std::uint32_t> optimised;
  if (!given) {
    optimised.resize(mesh.indices.size());
    meshopt_optimizeVertexCache(optimised.data(), mesh.indices.data(), mesh.indices.size(),
                                mesh.positions.size());
  }
  const std::vector<std::uint32_t>& order = given ? *given : optimised;
  glNamedBufferStorage(ids[1], order.size() * sizeof(std::uint32_t), order.data(), 0);
  GLuint vao;
  glCreateVertexArrays(1, &vao);
  g.vao = VertexArray(vao);
  glVertexArrayVertexBuffer(vao, 0, ids[0], 0, floats * sizeof(float));
  glVertexArrayElementBuffer(vao, ids[1]);
  GLuint location = 0, offset = 0;
  for (const GLint size : sizes) {
    glEnableVertexArrayAttrib(vao, location);
    glVertexArrayAttribFormat(vao, location, size, GL_FLOAT, GL_FALSE, offset * sizeof(float));
    glVertexArrayAttribBinding(vao, location, 0);
    ++location;
    offset += static_cast<GLuint>(size);
  }
  g.index_count = static_cast<GLsizei>(mesh.indices.size());
  g.vertex_count = static_cast<GLsizei>(mesh.positions.size());
  return g;
}

}  // namespace

GpuMesh upload_mesh(const Mesh& mesh, const std::vector<std::uint32_t>* order) {
  constexpr int kFloats = 8;
  const bool uvs = mesh.uvs.size() == mesh.positions.size();
  std::vector<float> interleaved;
  interleaved.reserve(mesh.positions.size() * kFloats);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    const auto& n = mesh.normals[i];
    const glm::vec2 t = uvs ? mesh.uvs[i] : glm::vec2(0.0f);
    interleaved.insert(interleaved.end(), {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y});
  }
  return upload(interleaved.data(), kFloats, {3, 3, 2}, mesh, order);
}

GpuMesh upload_positions(const Mesh& mesh) {
  // glm::vec3 is three tightly packed floats.
  static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
  return upload(reinterpret_cast<const float*>(mesh.positions.data()), 3, {3}, mesh);
}

Texture upload_srgb_texture(const Image& image) {
  const int w = image.width, h = image.height, c = image.channels;
  std::vector<std::uint8_t> rows(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k)
        rows[(static_cast<std::size_t>(y) * w + x) * 3 + k] =
            image.pixels[(static_cast<std::size_t>(h - 1 - y) * w + x) * c + std::min(k, c - 1)];
  int levels = 1;
  while ((std::max(w, h) >> levels) > 0) ++levels;
  GLuint id;
  glCreateTextures(GL_TEXTURE_2D, 1, &id);
  Texture t(id);
  glTextureStorage2D(id, levels, GL_SRGB8, w, h);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(id, 0, 0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  glGenerateTextureMipmap(id);
  glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_REPEAT);
  return t;
}

GpuTimer::GpuTimer() {
  GLuint ids[2 * kRing];
  // Timestamp pairs (glQueryCounter) rather than TIME_ELAPSED: llvmpipe (Mesa 22.3) returns
  // an absolute clock for TIME_ELAPSED around layered depth-only passes.
  glGenQueries(2 * kRing, ids);
  for (int i = 0; i < 2 * kRing; ++i) queries_[i] = Query(ids[i]);
}

void GpuTimer::begin() {
  // Ring full: the oldest result must be collected before its query objects are reused.
  if (issued_ - read_ >= kRing) last_ms(true);
  glQueryCounter(queries_[2 * (issued_ % kRing)].get(), GL_TIMESTAMP);
}

void GpuTimer::end() {
  glQueryCounter(queries_[2 * (issued_ % kRing) + 1].get(), GL_TIMESTAMP);
  ++issued_;
}

double GpuTimer::last_ms(bool wait) {
  while (read_ < issued_) {
    GLuint q0 = queries_[2 * (read_ % kRing)].get(), q1 = queries_[2 * (read_ % kRing) + 1].get();
    GLint available = 0;
    if (!wait) {
      glGetQueryObjectiv(q1, GL_QUERY_RESULT_AVAILABLE, &available);
      if (!available) break;
    }
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(q0, GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(q1, GL_QUERY_RESULT, &t1);
    last_ = t1 >= t0 ? static_cast<double>(t1 - t0) * 1e-6 : 0.0;
    ++read_;
  }
  return last_;
}

bool has_gl_extension(const char* name) {
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i)
    if (std::strcmp(reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, i)), name) == 0)
      return true;
  return false;
}

void set_filter_clamped(GLuint texture, GLenum min_filter, GLenum mag_filter) {
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(min_filter));
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(mag_filter));
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

Texture make_texture(GLenum format, int w, int h) {
  GLuint id;
  glCreateTextures(GL_TEXTURE_2D, 1, &id);
  Texture t(id);
  glTextureStorage2D(id, 1, format, w, h);
  return t;
}

Texture make_linear_texture(GLenum format, int w, int h) {
  Texture t = make_texture(format, w, h);
  set_filter_clamped(t.get(), GL_LINEAR, GL_LINEAR);
  return t;
}

Framebuffer make_framebuffer(std::initializer_list<GLuint> colors, GLuint depth, const char* what,
                             int w, int h) {
  GLuint id;
  glCreateFramebuffers(1, &id);
  Framebuffer f(id);
  std::vector<GLenum> buffers;
  for (const GLuint c : colors) {
    const GLenum attachment = GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(buffers.size());
    glNamedFramebufferTexture(id, attachment, c, 0);
    buffers.push_back(attachment);
  }
  if (depth) {
    // A depth texture with a stencil is both attachments.
    GLint format = 0;
    glGetTextureLevelParameteriv(depth, 0, GL_TEXTURE_INTERNAL_FORMAT, &format);
    const bool stencil = format == GL_DEPTH32F_STENCIL8 || format == GL_DEPTH24_STENCIL8;
    glNamedFramebufferTexture(id, stencil ? GL_DEPTH_STENCIL_ATTACHMENT : GL_DEPTH_ATTACHMENT, depth, 0);
  }
  glNamedFramebufferDrawBuffers(id, static_cast<GLsizei>(buffers.size()), buffers.data());
  if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError(fmt::format("{} framebuffer ({} x {}) is incomplete", what, w, h));
  return f;
}

Framebuffer make_color_framebuffer(GLuint texture, const char* what, int w, int h) {
  return make_framebuffer({texture}, 0, what, w, h);
}

}  // namespace fss::gl
