// The floor of the main pass: the least a camera pass can do that reads the same n shadow maps
// per pixel, against what fss's main pass costs in the same scene (docs/benchmarks.md, "What
// each part of the frame costs").
//
// fss_minimal_pass [MODEL.ply] [--parts N] [--width W --height H] [--frames F]
//
// Both sides draw `fss bench`'s scene (src/bench/bench.cpp, bench_scene) with the maps already
// rendered and kept, so that only the camera pass is timed: wall time of the pass plus
// glFinish, median over F frames. The minimal pass is one program for the receiver and the
// object: project the point into each part's map (with fss's normal offset) and take one
// hardware-filtered comparison (sampler2DArrayShadow: the same 2x2 bilinear test fss's
// sampled technique makes with textureGather), average, shade Lambert; no photo, no AOV
// target, no depth pre-pass, no blending. fss's side is Renderer::draw into an equal
// framebuffer for `hard`, `sampled` and `fuzzy`, without and with the shadow caches.
#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "bench/bench_models.h"
#include "fss/context.h"
#include "fss/lights.h"
#include "fss/prepare.h"
#include "fss/renderer.h"
#include "gl/gl_util.h"
#include "shadowmaps/shadow_maps.h"

namespace {

const char* kVertex = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
void main() {
  v_world = a_position;
  v_normal = a_normal;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
)";

const char* kFragment = R"(
in vec3 v_world;
in vec3 v_normal;
uniform sampler2DArrayShadow u_maps;
uniform int u_parts;
uniform float u_normal_offset;
uniform vec3 u_albedo;
out vec4 o_color;
void main() {
  vec3 N = normalize(v_normal);
  float lit = 0.0, lambert = 0.0;
  for (int i = 0; i < u_parts; ++i) {
    FssPart p = fss_parts[i];
    float z = dot(v_world - p.origin.xyz, p.forward.xyz);
    vec3 Q = v_world + N * (u_normal_offset * p.params.z * max(z, 0.0));
    vec4 clip = p.view_proj * vec4(Q, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    float v = texture(u_maps, vec4(uv, float(i), min(ndc.z * 0.5 + 0.5, 1.0)));
    lit += p.forward.w * v;
    lambert += p.forward.w * max(dot(N, normalize(p.origin.xyz - v_world)), 0.0);
  }
  o_color = vec4(u_albedo * (0.3 + 0.7 * lambert * lit), 1.0);
}
)";

template <class F>
double median_ms(int frames, F&& draw) {
  std::vector<double> ms;
  for (int i = 0; i < frames + 2; ++i) {
    glFinish();
    const auto t0 = std::chrono::steady_clock::now();
    draw();
    glFinish();
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 2) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  fss::keep_heap_between_frames();
  std::filesystem::path model = "out/bench/models/Elephant-39290.ply";
  fss::BenchOptions o;
  o.frames = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
    if (a == "--parts") o.parts = next();
    else if (a == "--width") o.width = next();
    else if (a == "--height") o.height = next();
    else if (a == "--frames") o.frames = std::max(1, next());
    else model = a;
  }
  if (!std::filesystem::exists(model)) {
    std::fprintf(stderr, "fss_minimal_pass: %s is missing (run fss bench first)\n", model.c_str());
    return 2;
  }
  try {
    fss::HeadlessContext context;
    fss::OffscreenTarget target(o.width, o.height);

    // The minimal pass, on fss's own shadow maps of the same scene.
    fss::Scene scene = fss::bench_scene(o, model, "sampled");
    const fss::PreparedScene prepared = fss::prepare_scene(scene);
    const auto parts = fss::split_lights(scene.lights, o.parts);
    fss::ShadowMapOptions mo;
    mo.size = o.shadow_map_size;
    fss::CasterBounds bounds{prepared.geometry.caster_center, prepared.geometry.caster_radius, {}};
    for (const auto& item : prepared.geometry.items)
      bounds.points.insert(bounds.points.end(), item.mesh.positions.begin(), item.mesh.positions.end());
    fss::ShadowMaps maps(parts, bounds, mo);
    std::vector<fss::gl::GpuMesh> meshes;
    std::vector<fss::ShadowCaster> casters;
    for (const auto& item : prepared.geometry.items) meshes.push_back(fss::gl::upload_mesh(item.mesh));
    for (const auto& m : meshes) casters.push_back({&m});
    maps.render(casters, scene.render.bias_slope, scene.render.bias_constant);
    const fss::gl::GpuMesh receiver = fss::gl::upload_mesh(prepared.receiver);
    fss::gl::Program program = fss::gl::make_program(
        {{GL_VERTEX_SHADER, {fss::gl::ShaderSource("minimal vertex", kVertex)}},
         {GL_FRAGMENT_SHADER,
          {"src/shadowmaps/parts.glsl", fss::gl::ShaderSource("minimal fragment", kFragment)}}});
    GLuint sampler = 0;
    glCreateSamplers(1, &sampler);
    glSamplerParameteri(sampler, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glSamplerParameteri(sampler, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(sampler, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glSamplerParameteri(sampler, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glSamplerParameteri(sampler, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glSamplerParameteri(sampler, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glm::mat4 view, proj;
    fss::camera_matrices(scene.camera, o.width, o.height, view, proj);
    const glm::mat4 vp = proj * view;
    const GLuint p = program.get();
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    glProgramUniform1i(p, glGetUniformLocation(p, "u_parts"), maps.count());
    glProgramUniform1f(p, glGetUniformLocation(p, "u_normal_offset"), scene.render.normal_offset);
    glProgramUniform1i(p, glGetUniformLocation(p, "u_maps"), 0);
    const GLint albedo = glGetUniformLocation(p, "u_albedo");
    const double minimal = median_ms(o.frames, [&] {
      glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
      glViewport(0, 0, o.width, o.height);
      glEnable(GL_FRAMEBUFFER_SRGB);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
      glClearColor(0.62f, 0.58f, 0.52f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      glUseProgram(p);
      glBindTextureUnit(0, maps.texture());
      glBindSampler(0, sampler);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, maps.parts_buffer());
      glProgramUniform3f(p, albedo, 0.6f, 0.58f, 0.52f);
      glBindVertexArray(receiver.vao.get());
      glDrawElements(GL_TRIANGLES, receiver.index_count, GL_UNSIGNED_INT, nullptr);
      glProgramUniform3f(p, albedo, 0.8f, 0.78f, 0.74f);
      for (const auto& m : meshes) {
        glBindVertexArray(m.vao.get());
        glDrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
      }
      glBindSampler(0, 0);
    });
    glDeleteSamplers(1, &sampler);

    std::printf("%s: %zu triangles, %dx%d, %d parts, %d^2 maps, median of %d frames\n",
                model.filename().c_str(), prepared.geometry.items.empty() ? 0 : prepared.geometry.items[0].mesh.triangle_count(),
                o.width, o.height, maps.count(), maps.size(), o.frames);
    std::printf("%-28s %10.2f ms\n", "minimal pass (n lookups)", minimal);
    // Twice a technique: with render.shadow_cache off, so that every pixel runs the technique
    // as the minimal pass does (the paper's frame, whose maps are new), and with it on, as a
    // frame whose maps are reused draws (the receiver's texture, the vertex cache and the
    // objects' records answer for most pixels).
    for (const bool cache : {false, true}) {
      for (const char* tech : {"hard", "sampled", "fuzzy"}) {
        fss::Scene scene = fss::bench_scene(o, model, tech);
        scene.render.shadow_cache = cache;
        fss::Renderer renderer(scene);
        renderer.draw(target.fbo, o.width, o.height);  // renders the maps; kept from here on
        const double ms = median_ms(o.frames, [&] { renderer.draw(target.fbo, o.width, o.height); });
        std::printf("fss main pass, %-8s %-8s %10.2f ms  (%.2fx the minimal pass)\n", tech,
                    cache ? "reused" : "no cache", ms, ms / minimal);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fss_minimal_pass: %s\n", e.what());
    return 1;
  }
  return 0;
}
