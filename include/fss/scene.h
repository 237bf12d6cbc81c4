#pragma once
// The scene: everything a render needs, as plain structs with documented defaults and units.
// A TOML scene file (docs/scene-format.md) maps onto these one to one.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fss/image.h"
#include "fss/mesh.h"
#include "fss/parameters.h"

namespace fss {

// [render]
// Bounds on [render] values that size work (docs/scene-format.md): the widest texture GL 4.5
// implementations offer, and 256 x 256 strata of reference rays (28x the suite's 2304).
inline constexpr int kMaxShadowMapSize = 16384;
inline constexpr int kMaxReferenceSamples = 65536;

struct RenderOptions {
  int width = 640;                 // output width in pixels
  int height = 480;                // output height in pixels
  std::string technique = "fuzzy"; // "hard" | "sampled" | "fuzzy" (see technique.h)
  float ambient = 0.3f;            // fraction of the light left in the umbra, in [0, 1]
  int shadow_map_size = 1024;      // side of each part's square shadow map, in texels
  // Slope-scaled depth bias applied while rendering the shadow maps (glPolygonOffset factor).
  float bias_slope = 2.0f;
  // Constant depth bias (glPolygonOffset units, in units of the depth format's resolution).
  float bias_constant = 2.0f;
  // Normal offset: the receiving point is moved along its normal by this many shadow-map
  // texels (measured at the point's depth) before the lookup; removes acne without the
  // peter-panning a large depth bias causes.
  float normal_offset = 1.5f;
  // Shadow level of detail: the shadow pass draws each caster simplified until its surface
  // would move by more than this many texels of the finest shadow map over it (the camera
  // still draws the full mesh; docs/rendering.md). 0 draws the full casters.
  float shadow_lod = 0.5f;
  // Keep the technique's output between frames that reuse the shadow maps: on the first such
  // frame the plane receiver's shadow is stored in a texture laid over the region where
  // shadows fall and the objects' per vertex, and from then on the receiver reads its texture
  // and an object's triangle whose three vertices are all lit (or all in umbra) skips the technique;
  // the objects' other pixels take an earlier frame's answer at a point within 0.75 px
  // (docs/rendering.md, "The shadow kept while the maps are reused"). A still, or a frame
  // whose maps were just rendered, runs the technique (at half resolution first on the plane
  // receiver: coarse_receiver).
  bool shadow_cache = true;
  // While the maps are fresh (a still, the paper's frame): the plane receiver runs a technique
  // dearer than a few lookups a point at half resolution first, and each pixel interpolates
  // those samples where the four around it agree to within 1/16, running the technique itself
  // elsewhere (narrow penumbrae, contacts, edges; docs/rendering.md, "The receiver at half
  // resolution"). false: every receiver pixel runs the technique.
  bool coarse_receiver = true;
  // The same for the objects while they are shaded deferred (a still, no MSAA), for a
  // technique dearer than 1024 lookups a point (the default fuzzy with 16 parts): samples at
  // half resolution from their G-buffer, each pixel interpolating the four around it where
  // they lie on its own surface and agree to within 1/4 (docs/rendering.md, "The objects at
  // half resolution"). false: every object pixel runs the technique.
  bool coarse_objects = true;
  // The camera pass hands the GL only the objects' clusters of triangles (at most 124 each)
  // that meet the view frustum and, on a closed mesh, are not all turned away from the eye
  // (docs/rendering.md, "Clusters"). The picture is the same; false draws every triangle.
  bool cluster_culling = true;
  // While the maps are fresh and the technique takes more than 8 lookups a point, the objects
  // are shaded deferred: their triangles write only their surface (position, normal, albedo)
  // once, and a pass over the picture runs the technique once per object pixel, where drawing
  // the triangles runs it over a block of pixels for each one that covers any
  // (docs/rendering.md, "The deferred object pass"). The picture is the same; false keeps the
  // forward pass.
  bool deferred_objects = true;
  // "bilinear": 2x2 hardware comparison filtering, m becomes fractional at texel edges;
  // "nearest": one comparison per part, m is an integer count.
  std::string shadow_filter = "bilinear";
  std::optional<int> parts;        // overrides every area light's `parts` when set (alias `samples`)
  // Multisampling of the offscreen render (1, 2, 4 or 8 samples per pixel): anti-aliased object
  // and shadow-catcher edges, resolved in linear space. The AOVs are resolved too (averaged
  // over a pixel's samples at edges), so exact per-pixel tests and `fss eval` use 1.
  int msaa = 1;
  // The file set msaa: an AR scene (fss::ar_scene) otherwise takes 4, since its output is a
  // picture to look at, where aliased silhouettes over a photo show at once.
  bool msaa_set = false;
  // Shadow rays per area light and pixel of the ray-traced reference (fss/tools/reference.h).
  int reference_samples = 1024;
  // Every other [render] key, as written: each technique reads its own (fis and
  // fis_table_size: fss::FuzzyTechniqueOptions in fss/fuzzy.h; pcf_radius: "pcf";
  // pcss_blocker_samples, pcss_filter_samples: "pcss"; see docs/scene-format.md). Set one in
  // code with technique_options.set("pcf_radius", 3.0).
  Parameters technique_options{"render", {}};
};

// [camera]
struct Camera {
  enum class Projection { Perspective, Orthographic };
  Projection projection = Projection::Perspective;
  glm::vec3 position{0.0f, 1.2f, 2.5f};  // world units
  glm::vec3 target{0.0f, 0.2f, 0.0f};    // world units
  glm::vec3 up{0.0f, 1.0f, 0.0f};        // image right = forward x up, image top = up
  float fov_y = 45.0f;                   // vertical field of view, degrees (perspective)
  float half_height = 1.0f;              // half the view height, world units (orthographic)
  float near_plane = 0.01f;              // world units
  float far_plane = 100.0f;              // world units
  // An AR camera: pinhole intrinsics [fx, fy, cx, cy] in pixels and the OpenCV extrinsics
  // (rvec Rodrigues vector, tvec in world units) that take world points to the camera frame
  // (x right, y down, z forward). When set, position/target/up/fov_y are ignored.
  std::optional<glm::vec4> intrinsics;
  glm::vec3 rvec{0.0f};
  glm::vec3 tvec{0.0f};
};

// [background]
struct Background {
  std::filesystem::path image;           // photograph (sRGB); empty = use color
  glm::vec3 color{0.5f, 0.5f, 0.5f};     // sRGB colour in [0, 1] when there is no image
};

// [environment]: an equirectangular HDR panorama that lights the scene (fss/environment.h,
// docs/lighting.md). Its lights are added to the [[light]] list by scene preparation
// (fss/prepare.h) with the AR layer's fss::add_environment (fss/ar/environment.h).
struct Environment {
  std::filesystem::path image;           // .exr or .hdr; empty = no environment
  int count = 1;                         // at most this many estimated lights, strongest first
  int parts = 16;                        // parts n of each estimated light (alias `samples`)
  float exposure = 0.0f;                 // stops, for the background view
  float rotation_deg = 0.0f;             // turns the panorama about +y, degrees
  bool background = false;               // a perspective view of the panorama as background
  bool ambient = true;                   // [render] ambient from the estimate
};

// [receiver]: the real surface that catches the shadows. It is never drawn itself: it only
// darkens the photograph where shadow falls (a shadow catcher).
struct Receiver {
  glm::vec3 point{0.0f};                 // a point on the plane, world units
  glm::vec3 normal{0.0f, 1.0f, 0.0f};    // unit normal, the side that faces the lights
  glm::vec2 size{4.0f, 4.0f};            // extent of the rectangle around `point`, world units
  // World units inside the rectangle's edge over which its shadow fades out (smoothstep to 0
  // at the edge), so that a shadow reaching past the receiver ends softly instead of in a
  // straight line; 0 = no fade. Plane receivers only.
  float fade = 0.0f;
  bool enabled = true;
  // A receiver meshed from a depth or disparity image instead of the plane (docs/depth.md,
  // fss/depth_receiver.h). The image is seen by the scene's AR camera.
  std::filesystem::path depth;           // 8/16-bit PNG; empty = the plane above
  enum class DepthKind { Disparity, Depth16 };
  DepthKind depth_kind = DepthKind::Disparity;
  // Disparity: pixels of disparity per stored unit (OpenCV's aloeGT.png: 1). Depth16: world
  // units per stored unit (e.g. 0.001 for millimetres). 0 is "unknown" in both.
  float depth_scale = 1.0f;
  float focal_length = 0.0f;             // disparity: f in pixels; 0 = the intrinsics' fx
  float baseline = 0.1f;                 // disparity: stereo baseline, world units
  float disparity_offset = 0.0f;         // disparity: doffs, Z = f B / (d + doffs), pixels
  // [fx, fy, cx, cy] of the depth image in its own pixels; unset = the camera's intrinsics
  // scaled to the depth image's size.
  std::optional<glm::vec4> depth_intrinsics;
  int stride = 2;                        // mesh every stride-th pixel, in each direction
  // A triangle whose depths differ by more than this fraction of its nearest depth spans a
  // depth discontinuity (an object's silhouette) and is dropped.
  float max_depth_jump = 0.05f;
  // Disparity: fill unknown pixels (0, stereo occlusions) along the row from the farther of the
  // two known neighbours, so that the background continues behind an object's edge.
  bool fill_holes = true;
};

// [[object]]
struct Object {
  enum class Shape { Mesh, Sphere, Box, Plane };
  Shape shape = Shape::Mesh;
  std::filesystem::path mesh;            // for Shape::Mesh: OBJ, PLY, OFF, STL, glTF/GLB
  glm::vec3 center{0.0f};                // sphere/box centre in object space, world units
  float radius = 0.5f;                   // sphere radius, world units
  glm::vec3 size{1.0f};                  // box edge lengths / plane [w, -, d], world units
  glm::vec3 position{0.0f};              // translation, world units
  glm::vec3 rotation_deg{0.0f};          // Euler angles in degrees, applied as X, then Y, then Z
  float scale = 1.0f;                    // uniform scale
  // When set: scale the mesh so that its extent along the receiver normal is this height and
  // stand it on the receiver, its footprint centred under `position`.
  std::optional<float> fit_height;
  // Albedo, sRGB in [0, 1]. A mesh file's own materials (base colour factor and texture,
  // fss::Material) apply where the file has them and `color` is not set; a set `color`
  // replaces every material's factor and still multiplies its texture.
  glm::vec3 color{0.8f, 0.8f, 0.8f};
  bool color_set = false;                // `color` was given (scene file: the key is present)
  bool cast_shadows = true;
};

// [[light]]
struct Light {
  enum class Type { Rect, Disk, Point, Directional, Points };
  Type type = Type::Rect;
  glm::vec3 center{0.0f, 2.0f, 0.0f};    // world units (not used by Directional)
  glm::vec3 normal{0.0f, -1.0f, 0.0f};   // the way the light faces; for Directional, the
                                         // direction the light travels
  glm::vec2 size{0.8f, 0.8f};            // Rect: [w, h], world units
  float radius = 0.4f;                   // Disk: radius, world units
  float angular_diameter_deg = 0.53f;    // Directional: apparent diameter (the sun: 0.53)
  std::vector<glm::vec3> positions;      // Points: an explicit set of point lights
  int parts = 16;                        // n, the number of parts (area and directional);
                                         // the file may say `samples`, its older name
  enum class Pattern { Grid, Jittered };
  Pattern pattern = Pattern::Grid;
  unsigned seed = 1;                     // jitter seed (fixed: the same scene gives the same image)
  glm::vec3 color{1.0f, 1.0f, 1.0f};     // linear RGB
  float intensity = 1.0f;                // relative weight of this light's parts
  // Where an estimated light came from: [column, row] in its panorama (fss light estimate).
  // Informational; the renderer ignores it.
  std::optional<glm::vec2> pixel;
};

// [ar]: a real photo or video with a tracked target (docs/ar.md). Used by `fss ar`.
struct ArTarget {
  enum class Type { Chessboard, Aruco, Charuco };
  Type type = Type::Chessboard;
  // chessboard: inner corners per row (cols) and per column (rows); aruco: markers per row and
  // per column; charuco: squares per row and per column.
  int cols = 9;
  int rows = 6;
  float square = 0.025f;           // chessboard/charuco square side, metres
  float marker = 0.0f;             // aruco/charuco marker side, metres (0 = 0.7 * square)
  float separation = 0.0f;         // aruco: gap between markers, metres (0 = 0.2 * marker)
  std::string dictionary = "DICT_4X4_50";  // aruco/charuco: an OpenCV predefined dictionary
};

// One-Euro filter (Casiez, Roussel, Vogel, CHI 2012) on the pose of a video.
struct PoseSmoothing {
  bool enabled = true;
  float min_cutoff = 1.0f;         // Hz: cutoff at rest (lower = stiller, more lag)
  float beta = 0.5f;               // cutoff increase per unit of speed (higher = less lag)
  float d_cutoff = 1.0f;           // Hz: cutoff of the speed estimate
};

struct ArOptions {
  std::filesystem::path image;     // photo (JPEG/PNG); set by [ar] image or --image
  std::filesystem::path video;     // video (anything FFmpeg decodes); set by video or --video
  std::filesystem::path intrinsics;  // OpenCV calibration YAML/XML; empty = default from size
  ArTarget target;
  PoseSmoothing smoothing;
  int lost_frames = 15;            // video: frames the last pose is kept once the target is lost
  float margin = 0.025f;           // receiver extent beyond the target's outer points, metres
  // Metres inside the receiver's edge over which the shadow fades out (Receiver::fade): a
  // shadow running off the receiver ends softly on the table, not in a straight line.
  float fade = 0.03f;
  // true: undistort the photo with the calibration's coefficients and render over it; false
  // (default): keep the photo and distort the virtual layer onto it (docs/ar.md).
  bool undistort = false;
  bool present = false;            // the file has an [ar] table (fss render refuses such a scene)
};

struct Scene {
  std::filesystem::path file;            // where the scene was read from (for messages)
  RenderOptions render;
  Camera camera;
  Background background;
  Receiver receiver;
  Environment environment;
  std::vector<Object> objects;
  std::vector<Light> lights;
  ArOptions ar;                          // [ar]: only `fss ar` reads it
};

// Reads a TOML scene. Relative paths inside it are resolved against the file's folder.
// Throws InputError naming the file, the line and key, and what was expected.
Scene load_scene(const std::filesystem::path& file);
// Same, from text; `name` is used in messages and `base_dir` resolves relative paths.
Scene parse_scene(const std::string& text, const std::string& name,
                  const std::filesystem::path& base_dir);

// The scene's geometry in world space, ready to draw: one entry per object and material part
// of its mesh file (fss::Model), model matrix applied (fit_height resolved). Throws
// InputError for unreadable meshes and textures.
struct SceneGeometry {
  struct Item {
    Mesh mesh;               // world-space positions and normals (and the file's uvs)
    glm::vec3 color;         // linear albedo, or the factor the texture is multiplied by
    // Base colour texture, sRGB RGB8 top row first, looked up at mesh.uvs; null = none.
    std::shared_ptr<const Image> texture;
    bool cast_shadows = true;
    std::size_t object = 0;  // the scene.objects entry it belongs to (a file may give several)
  };
  std::vector<Item> items;
  // Bounding sphere of the shadow casters, world units (radius 0 when there are none).
  glm::vec3 caster_center{0.0f};
  float caster_radius = 0.0f;
};
SceneGeometry build_geometry(const Scene& scene);

// The receiver plane's surface in world space: the size.x by size.y rectangle around `point`
// whose axes are those of fss::light_axes(normal), counter-clockwise seen from the normal's
// side. (A depth receiver's mesh comes from fss::depth_receiver_mesh; prepare_scene picks.)
Mesh receiver_mesh(const Receiver& receiver);

}  // namespace fss
