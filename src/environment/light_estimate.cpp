// Light estimation from a panorama: median-cut regions (median_cut.cpp) that are much brighter
// than the panorama's mean are merged, where they touch, into lights; everything else is the
// ambient term. See docs/lighting.md.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "environment/pixel_solid_angle.h"
#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/io.h"

namespace fss {

namespace {
constexpr double kPi = 3.14159265358979323846;

bool intervals_touch(int a0, int a1, int b0, int b1) { return a0 <= b1 && b0 <= a1; }

bool regions_touch(const MedianCutRegion& a, const MedianCutRegion& b, int width) {
  if (!intervals_touch(a.y0, a.y1, b.y0, b.y1)) return false;
  if (intervals_touch(a.x0, a.x1, b.x0, b.x1)) return true;
  // The left and right edges of the panorama are the same meridian.
  return (a.x0 == 0 && b.x1 == width) || (b.x0 == 0 && a.x1 == width);
}

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

glm::vec3 normalised_colour(const glm::dvec3& rgb) {
  const double m = std::max({rgb.r, rgb.g, rgb.b});
  return m > 0.0 ? glm::vec3(rgb / m) : glm::vec3(1.0f);
}

glm::vec3 rotate_y(const glm::vec3& d, float deg) {
  return glm::mat3(glm::rotate(glm::mat4(1.0f), glm::radians(deg), glm::vec3(0, 1, 0))) * d;
}
}  // namespace

LightEstimate estimate_lights(const EnvironmentMap& env, const LightEstimateOptions& o) {
  const int W = env.width, H = env.height;
  LightEstimate est;
  est.width = W;
  est.height = H;
  est.regions = median_cut(env, std::max(0, o.levels));
  const auto& R = est.regions;
  double total = 0.0;
  for (const auto& r : R) total += r.energy;
  const double mean_density = total / (4.0 * kPi);

  // Candidate regions: bright, and (for a receiver lit from above) centred above the horizon.
  std::vector<int> bright;
  for (int i = 0; i < static_cast<int>(R.size()); ++i) {
    const bool above = R[i].centroid.y < 0.5f * H;
    if (above && R[i].solid_angle > 0.0 &&
        R[i].energy / R[i].solid_angle >= o.bright_factor * mean_density)
      bright.push_back(i);
  }
  if (bright.empty()) {  // no distinct light: the densest region above the horizon
    int best = -1;
    double best_density = -1.0;
    for (int i = 0; i < static_cast<int>(R.size()); ++i) {
      if (R[i].centroid.y >= 0.5f * H || R[i].solid_angle <= 0.0) continue;
      const double d = R[i].energy / R[i].solid_angle;
      if (d > best_density) { best_density = d; best = i; }
    }
    if (best >= 0 && best_density > 0.0) bright.push_back(best);
  }
  std::vector<int> parent(R.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t a = 0; a < bright.size(); ++a)
    for (std::size_t b = a + 1; b < bright.size(); ++b)
      if (regions_touch(R[bright[a]], R[bright[b]], W))
        parent[find(parent, bright[a])] = find(parent, bright[b]);

  std::vector<std::vector<int>> clusters;
  {
    std::vector<int> root_to_cluster(R.size(), -1);
    for (int i : bright) {
      const int root = find(parent, i);
      if (root_to_cluster[root] < 0) {
        root_to_cluster[root] = static_cast<int>(clusters.size());
        clusters.emplace_back();
      }
      clusters[root_to_cluster[root]].push_back(i);
    }
  }
  std::vector<double> omega(H);
  for (int y = 0; y < H; ++y) omega[y] = detail::pixel_solid_angle(y, W, H);

  // The background level a light's blob is measured above: mean radiance outside all lights.
  double bright_energy = 0.0, bright_omega = 0.0;
  for (int i : bright) { bright_energy += R[i].energy; bright_omega += R[i].solid_angle; }
  const double background =
      4.0 * kPi - bright_omega > 0.0 ? (total - bright_energy) / (4.0 * kPi - bright_omega) : 0.0;

  struct Candidate { EstimatedLight light; double energy, up_irradiance; std::size_t cluster; };
  std::vector<Candidate> cands;
  for (std::size_t ci = 0; ci < clusters.size(); ++ci) {
    const auto& cl = clusters[ci];
    Candidate c{};
    c.cluster = ci;
    glm::dvec3 dir(0.0), rgb(0.0);
    double peak = 0.0;
    for (int i : cl) {
      const auto& r = R[i];
      c.energy += r.energy;
      rgb += r.rgb;
      c.light.solid_angle += r.solid_angle;
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
          const double l = luminance(env.at(x, y));
          peak = std::max(peak, l);
          dir += l * omega[y] * glm::dvec3(equirect_direction({x + 0.5f, y + 0.5f}, W, H));
        }
    }
    // The blob: pixels above size_threshold of the way from the background to the peak.
    const double t = background + o.size_threshold * (peak - background);
    double blob_omega = 0.0;
    glm::dvec3 blob_rgb(0.0);
    for (int i : cl) {
      const auto& r = R[i];
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
          if (luminance(env.at(x, y)) >= t) {
            blob_omega += omega[y];
            blob_rgb += glm::dvec3(env.at(x, y)) * omega[y];
          }
    }
    EstimatedLight& L = c.light;
    const glm::vec3 d = glm::length(dir) > 0.0 ? glm::vec3(glm::normalize(dir)) : glm::vec3(0, 1, 0);
    L.pixel = equirect_pixel(d, W, H);
    L.direction = rotate_y(d, o.rotation_deg);
    // A disk of solid angle omega = 2 pi (1 - cos(half angle)).
    L.angular_diameter_deg = static_cast<float>(
        2.0 * std::acos(std::clamp(1.0 - blob_omega / (2.0 * kPi), -1.0, 1.0)) * 180.0 / kPi);
    L.color = normalised_colour(rgb);
    L.share = total > 0.0 ? static_cast<float>(c.energy / total) : 0.0f;
    L.radiance = blob_omega > 0.0 ? glm::vec3(blob_rgb / blob_omega * std::exp2(static_cast<double>(o.exposure)))
                                  : glm::vec3(0.0f);
    L.regions = static_cast<int>(cl.size());
    c.up_irradiance = c.energy * std::max(0.0f, d.y);
    cands.push_back(c);
  }
  std::sort(cands.begin(), cands.end(),
            [](const Candidate& a, const Candidate& b) { return a.energy > b.energy; });
  if (static_cast<int>(cands.size()) > std::max(o.count, 0)) cands.resize(std::max(o.count, 0));

  // Ambient: irradiance on an up-facing surface from every pixel not in a kept light.
  std::vector<char> in_light(R.size(), 0);
  // A dropped cluster's light goes to the ambient term.
  for (const auto& c : cands)
    for (int i : clusters[c.cluster]) in_light[i] = 1;
  double amb_irr = 0.0, amb_omega = 0.0;
  glm::dvec3 amb_rgb(0.0);
  for (std::size_t i = 0; i < R.size(); ++i) {
    if (in_light[i]) continue;
    const auto& r = R[i];
    amb_rgb += r.rgb;
    amb_omega += r.solid_angle;
    for (int y = r.y0; y < std::min(r.y1, (H + 1) / 2); ++y) {
      const double cos_th = std::sin(kPi * (0.5 - (y + 0.5) / H));
      double row = 0.0;
      for (int x = r.x0; x < r.x1; ++x) row += luminance(env.at(x, y));
      amb_irr += row * omega[y] * std::max(0.0, cos_th);
    }
  }
  double light_irr = 0.0;
  for (const auto& c : cands) light_irr += c.up_irradiance;
  const double all = light_irr + amb_irr;
  est.ambient = all > 0.0 ? static_cast<float>(amb_irr / all) : 1.0f;
  est.ambient_color = amb_omega > 0.0 ? normalised_colour(amb_rgb / amb_omega) : glm::vec3(1.0f);
  for (auto& c : cands) {
    c.light.irradiance_share = all > 0.0 ? static_cast<float>(c.up_irradiance / all) : 0.0f;
    est.lights.push_back(c.light);
  }
  return est;
}

std::vector<Light> lights_from_estimate(const LightEstimate& est, int parts) {
  std::vector<Light> out;
  for (const auto& e : est.lights) {
    Light l;
    l.type = Light::Type::Directional;
    l.normal = -e.direction;  // the way the light travels
    l.angular_diameter_deg = std::clamp(e.angular_diameter_deg, 0.0f, 179.0f);
    l.parts = parts;
    l.color = e.color;
    l.intensity = std::max(e.irradiance_share, 1e-6f);
    l.pixel = e.pixel;
    out.push_back(l);
  }
  return out;
}

std::vector<Light> lights_from_environment(const std::filesystem::path& file,
                                           const LightEstimateOptions& options, float* ambient) {
  const LightEstimate est = estimate_lights(load_environment(file), options);
  if (ambient) *ambient = est.ambient;
  return lights_from_estimate(est, options.parts);
}

std::string estimate_to_toml(const LightEstimate& est, const std::string& source, int parts) {
  std::string s = fmt::format(
      "# Lights estimated by `fss light estimate` from {} ({}x{}), median cut into {} regions.\n"
      "# Strongest first. pixel = [column, row] of the light's energy centroid in the panorama\n"
      "# (continuous coordinates, pixel centres at +0.5); its direction follows docs/lighting.md.\n"
      "# normal is the way the light travels (minus the direction towards it).\n"
      "#\n"
      "# Ambient estimate (the share of light on an up-facing surface not from these lights):\n"
      "# [render]\n"
      "# ambient = {:.4f}\n"
      "# ambient colour (normalised linear RGB) = [{:.4f}, {:.4f}, {:.4f}]\n",
      source, est.width, est.height, est.regions.size(), est.ambient, est.ambient_color.r,
      est.ambient_color.g, est.ambient_color.b);
  for (std::size_t i = 0; i < est.lights.size(); ++i) {
    const auto& e = est.lights[i];
    const float az = std::atan2(e.direction.z, e.direction.x) * 180.0f / static_cast<float>(kPi);
    const float el = std::asin(std::clamp(e.direction.y, -1.0f, 1.0f)) * 180.0f / static_cast<float>(kPi);
    s += fmt::format(
        "\n# light {}: towards [{:.5f}, {:.5f}, {:.5f}] (azimuth {:.2f} deg, elevation {:.2f} deg),\n"
        "# {:.1f}% of the panorama's energy, {:.1f}% of the up-facing irradiance, {} regions\n"
        "[[light]]\n"
        "type = \"directional\"\n"
        "normal = [{:.6f}, {:.6f}, {:.6f}]\n"
        "angular_diameter_deg = {:.4f}\n"
        "color = [{:.4f}, {:.4f}, {:.4f}]\n"
        "intensity = {:.6f}\n"
        "parts = {}\n"
        "pixel = [{:.2f}, {:.2f}]\n",
        i, e.direction.x, e.direction.y, e.direction.z, az, el, 100.0f * e.share,
        100.0f * e.irradiance_share, e.regions, -e.direction.x, -e.direction.y, -e.direction.z,
        e.angular_diameter_deg, e.color.r, e.color.g, e.color.b,
        std::max(e.irradiance_share, 1e-6f), parts, e.pixel.x, e.pixel.y);
  }
  return s;
}

void add_environment(PreparedScene& p) {
  Scene& scene = p.scene;
  const Environment& env = scene.environment;
  if (env.image.empty()) return;
  const EnvironmentMap map = load_environment(env.image);
  LightEstimateOptions o;
  o.count = env.count;
  o.parts = env.parts;
  o.exposure = env.exposure;
  o.rotation_deg = env.rotation_deg;
  const LightEstimate est = estimate_lights(map, o);
  for (auto& l : lights_from_estimate(est, env.parts)) scene.lights.push_back(l);
  if (env.ambient) scene.render.ambient = est.ambient;
  if (env.background) {
    p.background.width = scene.render.width;
    p.background.height = scene.render.height;
    p.background.channels = 3;
    p.background.pixels = environment_view(map, scene.camera, scene.render.width,
                                           scene.render.height, env.exposure, env.rotation_deg);
  }
}

PreparedScene prepare_scene_with_environment(const Scene& scene) {
  PrepareOptions o;
  o.environment = add_environment;
  return prepare_scene(scene, o);
}

}  // namespace fss
