#pragma once
// The GPU renderer: scene -> light parts -> shadow maps -> visibility and distance -> shadow
// technique (e.g. the fuzzy system) -> shading and compositing over the photograph.
//
// It needs a current OpenGL 4.5 core context on the calling thread: the caller's own (an AR
// app) or an fss::HeadlessContext. It never creates or changes contexts.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fss/prepare.h"
#include "fss/scene.h"

namespace fss {

// Per-pixel outputs of one render, top row first.
struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> composite;  // RGB8, sRGB: the photo with objects and shadows
  // How much of the photo shows through each pixel, linear, 255 = all of it (nothing drawn, no
  // shadow), 0 = none (an object covers it): the receiver's attenuation, times the uncovered
  // fraction at multisampled edges. Over a black photo the composite is the virtual layer,
  // premultiplied: composite = layer + transmittance * photo in linear light (the AR overlay
  // that is warped into a distorted photo, docs/ar.md).
  std::vector<std::uint8_t> transmittance;
  // Arbitrary output variables, defined on every receiving pixel (receiver and objects);
  // 0 where nothing is seen (mask 0).
  std::vector<float> shadow;      // 0 = lit .. 1 = umbra
  std::vector<float> visibility;  // m / n, the weighted fraction of visible light parts
  std::vector<float> distance;    // normalised occluder distance (docs/fuzzy-system.md)
  std::vector<std::uint8_t> mask; // 1 where the receiver or an object is seen
  // 1 where the receiver (the ground catching the shadow) is seen, 0 elsewhere; filled by the
  // reference (fss/tools/reference.h) so that evaluation can tell errors on the receiver from
  // errors on the objects themselves. Empty when not known (the GPU renderer).
  std::vector<std::uint8_t> receiver;

  // Region of a pixel from its shadow: 0 lit (shadow 0), 1 penumbra, 2 umbra (shadow 1).
  int region(std::size_t i) const;
};

struct PassTimes {
  double shadow_ms = -1.0;  // layered shadow-map pass (all parts in one draw per mesh)
  double main_ms = -1.0;    // background, receiver and objects with the technique
  double readback_ms = -1.0;  // AOV read back to the CPU (0 when drawing into a caller's FBO)
  // The last fill of the shadow cache (render.shadow_cache: the receiver's texture and the
  // objects' per-vertex shadow), once per set of maps that a later frame reuses; -1 before the
  // first.
  double shadow_cache_ms = -1.0;
};

struct RenderStats {
  PassTimes gpu;                      // GL_TIME_ELAPSED timer queries, milliseconds
  std::size_t triangles_drawn = 0;    // in all passes (shadow pass counts each layer)
  // The objects' triangles that the last frame's object pass handed the GL, after the clusters
  // outside the view or turned away were left out (render.cluster_culling). While the surface
  // cache answers, the triangles with a lattice are all drawn (one draw, shading/surface_cache.h).
  std::size_t camera_triangles = 0;
  // The last frame shaded its objects deferred (render.deferred_objects): maps fresh, a
  // single-sample target.
  bool deferred_objects = false;
  std::size_t scene_triangles = 0;
  // The casters' triangles as the shadow pass draws them into each part's map (after the
  // shadow level of detail, render.shadow_lod) and as the models have them.
  std::size_t caster_triangles = 0;
  std::size_t caster_source_triangles = 0;
  float lod_tolerance = 0.0f;         // world units the casters may deviate by; 0 = LOD off
  double lod_ms = 0.0;                // CPU time building the LODs (0 when cached)
  // Times the shadow maps were rendered since construction: once, then again only after a
  // light or caster changed or invalidate_shadows(); camera-only frames reuse them.
  std::uint64_t shadow_passes = 0;
  // What was made since construction: the scene's meshes uploaded to the GPU (objects and
  // receiver: only at construction) and techniques built (once, then again after
  // set_technique or a part count that set_lights changed).
  std::uint64_t mesh_uploads = 0;
  std::uint64_t technique_builds = 0;
  std::size_t shadow_map_bytes = 0;   // the depth texture array
  // The shadow cache (render.shadow_cache): the receiver texture's texels (0 x 0 when there is
  // none: off, no plane receiver, no bounded shadow region) and how often the cache was filled
  // (once after each shadow pass whose maps a later frame reused).
  int receiver_cache_w = 0, receiver_cache_h = 0;
  std::uint64_t shadow_cache_fills = 0;
  // The samples of the objects' surface lattices (shading/surface_cache.h) at their last fill:
  // while the maps are reused, for techniques dearer than a few lookups a point.
  std::uint64_t surface_cache_samples = 0;
  std::uint64_t surface_cache_bytes = 0;  // their buffers' size
  // The triangles with a lattice on some side: the object pass draws them apart, with the
  // shader that reads the lattices; the rest take their vertices' values.
  std::uint64_t surface_cache_triangles = 0;
  // A depth receiver's pixels of the last render() (not draw(), which does not count) that
  // took their shadow from an earlier frame's record and those that ran the technique, while
  // the maps are reused (0 and 0 otherwise).
  std::uint64_t history_reused = 0, history_computed = 0;
  // The last frame's plane receiver ran its technique at half resolution first
  // (render.coarse_receiver): a technique dearer than a few lookups a point, maps just drawn.
  bool coarse_receiver = false;
  // The objects ran the technique at half resolution first (render.coarse_objects): a
  // technique dearer than 1024 lookups a point (the default fuzzy with 16 parts), the objects
  // shaded deferred (maps just drawn).
  bool coarse_objects = false;
  int parts = 0;                      // number of shadow maps (n)
  int shadow_map_size = 0;            // side of each map, texels (after the memory cap)
  // Texels used: the mean over the parts of the fraction of a map that the casters' projected
  // bounding rectangle covers (each frustum is a square fitted around that projection; a part
  // among the casters counts 0).
  float map_coverage = 0.0f;
  // The plane receiver's region where a shadow can fall (width x height in the plane, world
  // units); outside it the receiver's pixels skip the technique. 0 x 0 when not bounded (a
  // depth receiver, a light below the casters' top, a technique of unknown filter reach).
  float shadow_region_w = 0.0f, shadow_region_h = 0.0f;
  std::string layered_path;           // "ARB_shader_viewport_layer_array" or "geometry shader"
  std::string technique;
  std::string gl_renderer;
};

class Renderer {
 public:
  // Splits the prepared scene's lights, uploads everything and builds the technique.
  // Throws InputError for bad scene content, RuntimeError for GL failures.
  explicit Renderer(PreparedScene prepared);
  // prepare_scene(scene), then the above. A scene with an [environment] needs the AR layer's
  // preparation (fss::prepare_scene_with_environment) and is refused here as bad input.
  explicit Renderer(const Scene& scene);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders offscreen at the scene's size and reads back the composite and all AOVs.
  Frame render();

  // Draws the composite into the caller's framebuffer `fbo` (0 = default) over a
  // width x height viewport: the photograph (if the scene has one and `draw_background`),
  // the receiver's shadow multiplied into what is there, then the objects. Alpha and the AOV
  // attachment are left as they are. GL state that it changes is restored.
  void draw(unsigned fbo, int width, int height, bool draw_background = true);

  // For AR: a new camera (e.g. from tracking) or photograph each frame.
  void set_camera(const Camera& camera);
  // The shadow maps are rendered once and reused while nothing in light space changes:
  // set_camera and set_background keep them, set_lights redoes them. Call this when the
  // caller changed something the renderer cannot see (benchmarks call it every frame to time
  // the paper's frame, maps included).
  void invalidate_shadows();
  // New lights (moved, resized, a light estimated per frame, one dragged in a viewer): the
  // parts are refitted, the casters' level of detail follows the maps' new texel size, and the
  // maps are re-rendered on the next frame. A different part count rebuilds the technique.
  // Throws InputError for lights that give no parts; the old lights stay then.
  void set_lights(const std::vector<Light>& lights);
  // Another technique with its [render] options (fis, pcf_radius, ...; scene.render's keys),
  // as a viewer's switch: the uploaded meshes, textures and casters' levels of detail stay,
  // the technique's parts, maps and programs are remade and the maps re-rendered on the next
  // frame. Throws InputError for an unknown technique or bad options; the old one stays then.
  void set_technique(const std::string& technique, const Parameters& options);
  // Moves scene.objects[object] (every mesh its file gives) by `motion`, a world-space
  // transform applied after the placement the scene file gives it (identity: back where the
  // file puts it). The camera and the shadow pass draw the same uploaded meshes moved on the
  // GPU; the parts are refitted to the moved casters and the maps re-rendered on the next
  // frame. Throws InputError for an index out of range or a motion that is not finite and
  // invertible; nothing changes then.
  void set_object_transform(std::size_t object, const glm::mat4& motion);
  // RGB8 sRGB pixels, top row first, `width` x `height`.
  void set_background(const std::uint8_t* rgb, int width, int height);

  const RenderStats& stats() const;
  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// View and projection matrices (GL conventions) of a camera for a width x height image. For
// an AR camera the projection reproduces OpenCV's pinhole model, pixel centres included.
void camera_matrices(const Camera& camera, int width, int height, glm::mat4& view,
                     glm::mat4& projection);

}  // namespace fss
