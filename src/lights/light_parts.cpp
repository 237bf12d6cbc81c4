#include <cmath>
#include <numbers>
#include <random>

#include "fss/lights.h"

#include <fmt/format.h>

#include "fss/error.h"

namespace fss {

void light_axes(const glm::vec3& normal, glm::vec3& u, glm::vec3& v) {
  glm::vec3 n = glm::normalize(normal);
  glm::vec3 ref = std::abs(n.x) > 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  u = glm::normalize(ref - n * glm::dot(ref, n));
  v = glm::cross(n, u);
}

void grid_shape(int n, float aspect, int& cols, int& rows) {
  cols = n;
  rows = 1;
  float best = 1e30f;
  for (int r = 1; r <= n; ++r) {
    if (n % r) continue;
    int c = n / r;
    float err = std::abs(std::log(static_cast<float>(c) / r / aspect));
    if (err < best) {
      best = err;
      cols = c;
      rows = r;
    }
  }
}

// Shirley & Chiu 1997, "A low distortion map between disk and square": maps [-1,1]^2 to the
// unit disk preserving area fractions, so equal grid cells become equal-area disk cells.
glm::vec2 concentric_disk(glm::vec2 p) {
  if (p.x == 0.0f && p.y == 0.0f) return {0.0f, 0.0f};
  float r, phi;
  constexpr float quarter_pi = std::numbers::pi_v<float> / 4.0f;
  if (std::abs(p.x) > std::abs(p.y)) {
    r = p.x;
    phi = quarter_pi * (p.y / p.x);
  } else {
    r = p.y;
    phi = 2.0f * quarter_pi - quarter_pi * (p.x / p.y);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

namespace {

// Cell sample positions in [-1,1]^2 for a cols x rows stratification (centre or jittered).
std::vector<glm::vec2> stratified(int cols, int rows, bool jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  std::vector<glm::vec2> out;
  out.reserve(static_cast<std::size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      float du = jitter ? uni(rng) : 0.5f;
      float dv = jitter ? uni(rng) : 0.5f;
      out.push_back({(i + du) / cols * 2.0f - 1.0f, (j + dv) / rows * 2.0f - 1.0f});
    }
  return out;
}

// The corner of cell k of stratified()'s grid (row-major, in [-1, 1]^2) nearest (-1, -1).
glm::vec2 cell_corner(std::size_t k, int cols, int rows) {
  const int i = static_cast<int>(k) % cols, j = static_cast<int>(k) / cols;
  return {static_cast<float>(i) / cols * 2.0f - 1.0f, static_cast<float>(j) / rows * 2.0f - 1.0f};
}

}  // namespace

LightPart light_centre_part(const Light& light) {
  LightPart p;
  p.color = light.color;
  if (light.type == Light::Type::Directional) {
    p.directional = true;
    p.direction = glm::normalize(light.normal);
  } else if (light.type == Light::Type::Points) {
    glm::vec3 c(0.0f);
    for (auto& q : light.positions) c += q;
    p.position = light.positions.empty() ? light.center : c / float(light.positions.size());
    p.direction = glm::normalize(light.normal);
  } else {
    p.position = light.center;
    p.direction = glm::normalize(light.normal);
  }
  return p;
}

float light_width(const Light& l) {
  switch (l.type) {
    case Light::Type::Rect: return std::sqrt(l.size.x * l.size.y);
    case Light::Type::Disk: return 2.0f * l.radius;
    case Light::Type::Point: return 0.0f;
    case Light::Type::Points: {
      if (l.positions.empty()) return 0.0f;
      glm::vec3 lo = l.positions[0], hi = lo;
      for (auto& p : l.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      return glm::length(hi - lo);
    }
    case Light::Type::Directional: return 2.0f * std::tan(glm::radians(0.5f * l.angular_diameter_deg));
  }
  return 0.0f;
}

float light_bounding_radius(const Light& l) {
  switch (l.type) {
    case Light::Type::Rect: return 0.5f * glm::length(l.size);
    case Light::Type::Disk: return l.radius;
    case Light::Type::Point: return 0.0f;
    case Light::Type::Points: {
      const glm::vec3 c = light_centre_part(l).position;
      float r = 0.0f;
      for (const auto& q : l.positions) r = std::max(r, glm::length(q - c));
      return r;
    }
    case Light::Type::Directional: return -1.0f;
  }
  return -1.0f;
}

std::vector<LightPart> split_light(const Light& light, int n) {
  std::vector<LightPart> parts;
  const glm::vec3 normal = glm::normalize(light.normal);
  glm::vec3 u, v;
  light_axes(normal, u, v);
  const bool jitter = light.pattern == Light::Pattern::Jittered;
  LightPart base = light_centre_part(light);
  switch (light.type) {
    case Light::Type::Point:
      parts.push_back(base);
      break;
    case Light::Type::Points:
      for (auto& q : light.positions) {
        LightPart p = base;
        p.position = q;
        parts.push_back(p);
      }
      break;
    case Light::Type::Rect: {
      int cols, rows;
      grid_shape(n, light.size.x / light.size.y, cols, rows);
      const auto cells = stratified(cols, rows, jitter, light.seed);
      const auto centres = stratified(cols, rows, false, light.seed);  // where grid parts sit
      for (std::size_t k = 0; k < cells.size(); ++k) {
        const glm::vec2 s = cells[k];
        LightPart p = base;
        p.position = light.center + u * (0.5f * light.size.x * s.x) + v * (0.5f * light.size.y * s.y);
        p.sub_light_u = u * (0.5f * light.size.x / static_cast<float>(cols));
        p.sub_light_v = v * (0.5f * light.size.y / static_cast<float>(rows));
        // The farthest corner of its cell (a jittered part lies anywhere inside it).
        const glm::vec2 lo = cell_corner(k, cols, rows), hi = lo + glm::vec2(2.0f / cols, 2.0f / rows);
        for (glm::vec2 c : {lo, hi, glm::vec2(lo.x, hi.y), glm::vec2(hi.x, lo.y)})
          p.sub_light_reach = std::max(
              p.sub_light_reach, glm::length(glm::vec2(0.5f * light.size.x * (c.x - s.x),
                                                       0.5f * light.size.y * (c.y - s.y))));
        const glm::vec2 mid = centres[k] - s;
        p.sub_light_offset = u * (0.5f * light.size.x * mid.x) + v * (0.5f * light.size.y * mid.y);
        parts.push_back(p);
      }
      break;
    }
    case Light::Type::Disk: {
      int cols, rows;
      grid_shape(n, 1.0f, cols, rows);
      const auto cells = stratified(cols, rows, jitter, light.seed);
      const auto centres = stratified(cols, rows, false, light.seed);
      for (std::size_t k = 0; k < cells.size(); ++k) {
        glm::vec2 d = concentric_disk(cells[k]) * light.radius;
        LightPart p = base;
        p.position = light.center + u * d.x + v * d.y;
        // The cell's image under the concentric map is bounded by the image of its edges (the
        // map is continuous and one-to-one), so its farthest point from the part lies on them:
        // 32 points per edge, and a margin of the distance between neighbouring points.
        const glm::vec2 lo = cell_corner(k, cols, rows), ext(2.0f / cols, 2.0f / rows);
        // The cell's centre: the image of its square's centre (where a grid part sits).
        const glm::vec2 mid = concentric_disk(centres[k]) * light.radius - d;
        p.sub_light_offset = u * mid.x + v * mid.y;
        constexpr int kSteps = 32;
        for (int e = 0; e < 4; ++e)
          for (int t = 0; t <= kSteps; ++t) {
            const float a = static_cast<float>(t) / kSteps;
            const glm::vec2 c = lo + ext * (e == 0 ? glm::vec2(a, 0.0f) : e == 1 ? glm::vec2(a, 1.0f)
                                            : e == 2 ? glm::vec2(0.0f, a) : glm::vec2(1.0f, a));
            p.sub_light_reach = std::max(p.sub_light_reach, glm::length(concentric_disk(c) * light.radius - d));
          }
        // Between two of those points the farthest distance can exceed theirs by at most half
        // the image of one step, and concentric_disk's derivatives stay below 1.6 (radius 1).
        p.sub_light_reach += 1.5708f * light.radius * std::max(ext.x, ext.y) / kSteps;
        parts.push_back(p);
      }
      break;
    }
    case Light::Type::Directional: {
      // Directions over the sun's disk: the disk of radius tan(angular radius) one unit along
      // the travel direction, stratified like a Disk light.
      int cols, rows;
      grid_shape(n, 1.0f, cols, rows);
      float t = std::tan(glm::radians(0.5f * light.angular_diameter_deg));
      const auto cells = stratified(cols, rows, jitter, light.seed);
      const auto centres = stratified(cols, rows, false, light.seed);
      for (std::size_t k = 0; k < cells.size(); ++k) {
        glm::vec2 d = concentric_disk(cells[k]) * t;
        LightPart p = base;
        p.direction = glm::normalize(normal + u * d.x + v * d.y);
        // The cell's centre direction, as an offset of where the light comes from per unit
        // distance (the source lies against the travel direction).
        const glm::vec2 mid = concentric_disk(centres[k]) * t - d;
        p.sub_light_offset = -(u * mid.x + v * mid.y);
        parts.push_back(p);
      }
      break;
    }
  }
  const float w = 1.0f / static_cast<float>(parts.size());
  // Equal-area cells: each part's sub-light has 1/n of the light's area, so its width is the
  // light's over sqrt(n) (Points: each position is a point, no width).
  const float sub = light.type == Light::Type::Points
                        ? 0.0f
                        : light_width(light) / std::sqrt(static_cast<float>(parts.size()));
  for (auto& p : parts) {
    p.weight = w;
    p.sub_light_size = sub;
    if (light.type == Light::Type::Point || light.type == Light::Type::Points) p.sub_light_reach = 0.0f;
  }
  return parts;
}

std::vector<LightPart> split_lights(const std::vector<Light>& lights, int parts_override) {
  std::vector<LightPart> all;
  float total = 0.0f;
  for (auto& l : lights) total += l.intensity;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    int n = parts_override > 0 ? parts_override : lights[i].parts;
    // The scene key is bounded when read; a count from a flag or the API is checked here, as
    // the grid shape's cols * rows would overflow for counts near 2^31.
    if (n > kMaxLightParts)
      throw InputError(fmt::format("light parts {}: expected at most {} per light", n, kMaxLightParts));
    auto parts = split_light(lights[i], n);
    for (auto& p : parts) {
      p.weight *= total > 0.0f ? lights[i].intensity / total : 1.0f / lights.size();
      p.light_index = static_cast<int>(i);
      all.push_back(p);
    }
  }
  return all;
}

}  // namespace fss
