#pragma once
// Splitting wide lights into parts (paper, "Fuzzy Soft Shadow", case b): each part is a point
// light (or, for a directional light, a parallel light) with its own shadow map. A set of
// point lights (case a) is taken part for part.
#include <vector>

#include <glm/glm.hpp>

#include "fss/scene.h"

namespace fss {

struct LightPart {
  glm::vec3 position{0.0f};   // world position (perspective part)
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // travel direction of a parallel part; the facing
                                           // of the light for a positional part
  bool directional = false;   // true: an orthographic shadow map along `direction`
  float weight = 1.0f;        // share of the total light, all weights add up to 1
  glm::vec3 color{1.0f};      // linear RGB radiance scale of the light it belongs to
  int light_index = 0;        // which [[light]] it came from
  // Width of the part's own share of the light (its sub-light): the light's PCSS width
  // (light_width: square of the same area, disk diameter) over sqrt(parts), world units;
  // per unit distance for a directional part; 0 for a point. The smooth_visibility feature
  // filters each part's map over the penumbra this sub-light casts.
  float sub_light_size = 0.0f;
  // A Rect light's part: the half axes of its cell (world units), whose rectangle is the
  // sub-light's true shape; zero where the cell is no rectangle (Disk's curved cells, Points,
  // Directional). The smooth_visibility feature filters over this rectangle where it is set.
  glm::vec3 sub_light_u{0.0f}, sub_light_v{0.0f};
  // Radius of a ball about `position` that holds the part's whole cell of the light (world
  // units): 0 for a point, negative where it is not known (Directional). A point whose tangent
  // plane has the whole ball behind it cannot see any of the cell (smooth_visibility).
  float sub_light_reach = -1.0f;
  // The centre of the part's cell minus `position` (world units; for a directional part the
  // offset of the cell's centre direction's source per unit distance, across the travel
  // direction): zero on a grid, where each part sits at its cell's centre; a jittered part
  // lies anywhere in its cell, and smooth_visibility centres its filters on the cell.
  glm::vec3 sub_light_offset{0.0f};
};

// Radius of the smallest ball about the light's centre part (light_centre_part) that holds the
// whole light: half a Rect's diagonal, a Disk's radius, the farthest of Points' positions from
// their centroid, 0 for a Point; negative for a Directional light (no position).
float light_bounding_radius(const Light& light);

// The parts of one light with `n` parts (n is ignored for Point; Points gives one part per
// position). Rect and Disk place one part per cell of an area-preserving stratification of the
// light's surface (grid cells mapped to the disk by Shirley-Chiu's concentric map); Jittered
// moves each part to a random point of its cell, from the light's fixed seed. Directional
// spreads the parts' directions over the sun's disk the same way. Weights are area shares.
std::vector<LightPart> split_light(const Light& light, int n);

// All parts of all lights, weights normalised so they add up to 1 (each light weighted by
// its intensity). `parts_override` replaces every light's `parts` when positive.
// The most parts one light may be split into (each is a shadow-map layer).
inline constexpr int kMaxLightParts = 4096;
std::vector<LightPart> split_lights(const std::vector<Light>& lights, int parts_override = 0);

// The light's width w_light of Fernando's similar triangles (PCSS): the side of the square of
// the same area for a rect, the diameter for a disk, the extent of a point set, 0 for a point;
// for a directional light the width per unit distance, 2 tan(angular radius).
float light_width(const Light& light);

// The part at the light's centre (the "hard" technique's single shadow map).
LightPart light_centre_part(const Light& light);

// Orthonormal axes (u, v) spanning the plane of a light facing `normal`: u is the world x axis
// projected on the plane (world z when the normal is along x). Rect size = [extent along u,
// extent along v].
void light_axes(const glm::vec3& normal, glm::vec3& u, glm::vec3& v);

// Shirley and Chiu's concentric map of [-1, 1]^2 onto the unit disk (area-preserving).
glm::vec2 concentric_disk(glm::vec2 p);

// Grid shape rows x cols with rows*cols == n and cols/rows as close as possible to `aspect`.
void grid_shape(int n, float aspect, int& cols, int& rows);

}  // namespace fss
