#pragma once
// Light from real HDR environment maps (equirectangular panoramas): median-cut light probe
// sampling (Debevec 2005, "A median cut algorithm for light probe sampling"), the brightest
// parts turned into directional lights with an angular size (which sets the penumbra), the
// rest into the ambient term; and perspective views out of the panorama for a background.
//
// Pixel <-> direction (docs/lighting.md), in the scene's frame, y up:
//   a pixel's continuous coordinates (u, v): u = column + 0.5, v = row + 0.5 at its centre,
//   row 0 at the top;
//   azimuth   phi = 2 pi (u / W - 0.5)         (the centre column looks along +x, phi grows
//                                              towards +z, the left and right edges meet at -x)
//   elevation th  = pi (0.5 - v / H)           (the top row is straight up, +y)
//   direction d   = (cos th cos phi, sin th, cos th sin phi)
// This is Blender's equirectangular convention with Blender's z-up world turned y-up the
// usual way (x, y, z)_blender -> (x, z, -y), so Blender's HDRIs come out as Blender shows them.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fss/prepare.h"

#include "fss/scene.h"

namespace fss {

// A linear-RGB equirectangular panorama, top row first.
struct EnvironmentMap {
  int width = 0, height = 0;
  std::vector<glm::vec3> pixels;  // width * height linear RGB radiance
  const glm::vec3& at(int column, int row) const {
    return pixels[static_cast<std::size_t>(row) * width + column];
  }
};

// Reads an .exr (OpenEXR) or .hdr (Radiance) panorama, or any image OpenCV reads (8-bit
// images are taken as sRGB and linearised). Throws InputError naming the file when it is
// missing, unreadable, or not about twice as wide as high (an equirectangular map is 2:1).
EnvironmentMap load_environment(const std::filesystem::path& file);

// The mapping above, for a width x height panorama.
glm::vec3 equirect_direction(const glm::vec2& pixel, int width, int height);
glm::vec2 equirect_pixel(const glm::vec3& direction, int width, int height);

// Rec. 709 luminance of linear RGB.
float luminance(const glm::vec3& rgb);

// One region of the median cut: pixel rectangle [x0, x1) x [y0, y1).
struct MedianCutRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double energy = 0.0;        // sum of luminance * solid angle (W sr-weighted units)
  glm::dvec3 rgb{0.0};        // sum of radiance * solid angle
  double solid_angle = 0.0;   // steradians
  glm::vec2 centroid{0.0f};   // energy-weighted pixel centroid (continuous coordinates)
};

// Debevec's median cut: a summed-area table of luminance times the pixel's solid angle
// (cos(latitude) weighting), then `levels` rounds of splitting every region across its longest
// side (the width measured at the region's central latitude, times cos of it) at the energy
// median, giving up to 2^levels regions of (near) equal energy. Regions one pixel wide and high
// are not split further.
std::vector<MedianCutRegion> median_cut(const EnvironmentMap& env, int levels);

// Options of the light estimate, with their defaults.
struct LightEstimateOptions {
  int count = 1;             // at most this many lights, strongest first
  int levels = 8;            // median-cut rounds: 2^levels regions
  // A region belongs to a light when its mean radiance (energy / solid angle) is at least this
  // many times the panorama's mean; touching such regions are merged into one light.
  float bright_factor = 8.0f;
  // The light's angular size is the solid angle of its pixels above this fraction of its peak
  // (above the background), taken as a disk: 0.5 measures a blurred sun at half maximum.
  float size_threshold = 0.5f;
  int parts = 16;            // parts n of each light written out ([[light]] parts)
  float exposure = 0.0f;     // stops; scales radiance (only `radiance` below depends on it)
  float rotation_deg = 0.0f; // turns the panorama about +y (positive: counter-clockwise seen
                             // from above, i.e. from +x towards -z)
};

struct EstimatedLight {
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  // unit vector towards the light
  glm::vec2 pixel{0.0f};                  // its energy centroid in the panorama, continuous
  float angular_diameter_deg = 0.0f;      // of the disk with the bright blob's solid angle
  glm::vec3 color{1.0f};                  // normalised linear RGB (max component 1)
  float share = 0.0f;                     // its energy / the panorama's total energy
  float irradiance_share = 0.0f;          // share of the up-facing irradiance it gives
  glm::vec3 radiance{0.0f};               // mean radiance over its blob, linear RGB
  double solid_angle = 0.0;               // of its regions, steradians
  int regions = 0;                        // median-cut regions merged into it
};

struct LightEstimate {
  int width = 0, height = 0;              // of the panorama
  std::vector<EstimatedLight> lights;     // strongest first
  // The fraction of the light on an up-facing surface that does not come from `lights`: the
  // renderer's [render] ambient (the light left in their umbra).
  float ambient = 0.3f;
  glm::vec3 ambient_color{1.0f};          // mean radiance of the rest, normalised (max 1)
  std::vector<MedianCutRegion> regions;   // all median-cut regions
};

LightEstimate estimate_lights(const EnvironmentMap& env, const LightEstimateOptions& options = {});

// The estimate as scene lights: directional lights travelling along -direction with the
// estimated angular diameter, colour, and intensity = their irradiance shares.
std::vector<Light> lights_from_estimate(const LightEstimate& estimate, int parts = 16);

// For `fss ar --env` and [environment]: loads the panorama and estimates its lights.
// Throws InputError naming the file.
std::vector<Light> lights_from_environment(const std::filesystem::path& file,
                                           const LightEstimateOptions& options, float* ambient);

// Writes `estimate` as [[light]] tables (strongest first, each with pixel = [column, row])
// and the ambient estimate as a comment, atomically. `source` is named in the header.
std::string estimate_to_toml(const LightEstimate& estimate, const std::string& source,
                             int parts);

// A perspective view out of the panorama through `camera` (its lookAt or AR intrinsics) at
// width x height: RGB8 sRGB, top row first. Radiance times 2^exposure, clamped to [0, 1].
// `rotation_deg` as in LightEstimateOptions.
std::vector<std::uint8_t> environment_view(const EnvironmentMap& env, const Camera& camera,
                                           int width, int height, float exposure = 0.0f,
                                           float rotation_deg = 0.0f);

// The [environment] step of scene preparation (PrepareOptions::environment, fss/prepare.h):
// appends the panorama's lights to prepared.scene.lights, sets [render] ambient (unless the
// table says ambient = false) and, when background = true, makes the background a view out of
// the panorama. Does nothing without an [environment]. Throws InputError.
void add_environment(PreparedScene& prepared);

// prepare_scene with add_environment: what every fss tool uses to prepare a scene file.
PreparedScene prepare_scene_with_environment(const Scene& scene);

}  // namespace fss
