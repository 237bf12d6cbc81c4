// The ray-traced reference (fss/reference.h). For every pixel: a camera ray through the
// rasteriser's pixel centre, the nearest of the receiver rectangle and the objects, then per
// light N stratified shadow rays; shadow = the blocked fraction of the light's area.
#include "fss/tools/reference.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "fss/ar/environment.h"
#include "fss/color.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/lights.h"
#include "fss/outputs/progress.h"

namespace fss {
namespace {

// SplitMix64 (Steele et al. 2014): a small counter-based generator, seeded per pixel so that
// the image does not depend on how TBB schedules rows.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }
};

// A ray from `o` along unit `d` up to `tfar`, against every geometry, nothing hit yet.
RTCRayHit make_ray(const glm::vec3& o, const glm::vec3& d, float tfar) {
  RTCRayHit r{};
  r.ray.org_x = o.x;
  r.ray.org_y = o.y;
  r.ray.org_z = o.z;
  r.ray.dir_x = d.x;
  r.ray.dir_y = d.y;
  r.ray.dir_z = d.z;
  r.ray.tnear = 0.0f;
  r.ray.tfar = tfar;
  r.ray.mask = 0xFFFFFFFFu;
  r.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return r;
}

struct Geometry {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<std::uint32_t> indices;
  glm::vec3 albedo{0.0f};
  const Image* texture = nullptr;  // base colour, sRGB; multiplies albedo
  bool receiver = false;
};

// The base colour texture at `uv` as the rasteriser samples it (gl::upload_srgb_texture):
// GL_LINEAR on an SRGB8 texture, i.e. texels decoded to linear before the bilinear blend,
// repeating, v = 0 at the image's bottom row; the full-resolution level only (no mipmaps).
glm::vec3 sample_base_color(const Image& img, const glm::vec2& uv) {
  const int W = img.width, H = img.height;
  const float x = uv.x * W - 0.5f, y = uv.y * H - 0.5f;
  const float x0 = std::floor(x), y0 = std::floor(y);
  const float ax = x - x0, ay = y - y0;
  auto texel = [&](float fi, float fj) {
    const int i = ((static_cast<int>(fi) % W) + W) % W, j = ((static_cast<int>(fj) % H) + H) % H;
    const std::uint8_t* p = &img.pixels[(static_cast<std::size_t>(H - 1 - j) * W + i) * img.channels];
    return glm::vec3(srgb_to_linear(p[0] / 255.0f), srgb_to_linear(p[1] / 255.0f),
                     srgb_to_linear(p[2] / 255.0f));
  };
  return glm::mix(glm::mix(texel(x0, y0), texel(x0 + 1.0f, y0), ax),
                  glm::mix(texel(x0, y0 + 1.0f), texel(x0 + 1.0f, y0 + 1.0f), ax), ay);
}

void check_device(RTCDevice device, const char* what) {
  RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw RuntimeError(fmt::format("embree: {} failed (error {})", what, int(e)));
}

unsigned attach(RTCDevice device, RTCScene scene, const Geometry& g) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        g.positions.size()));
  for (std::size_t i = 0; i < g.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + c] = g.positions[i][c];
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), g.indices.size() / 3));
  std::copy(g.indices.begin(), g.indices.end(), idx);
  rtcCommitGeometry(geom);
  unsigned id = rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  check_device(device, "building geometry");
  return id;
}

// One light sample: where the shadow ray starts (on the light, or far along a sun direction)
// and the direction towards the light for shading.
struct LightSample {
  glm::vec3 origin;
  bool directional;
  glm::vec3 direction;  // travel direction (directional lights)
};

// Sample k of n of `light`, stratified over a cols x rows grid of its surface (or the sun's
// disk of directions), jittered within the cell by `rng`.
struct Sampler {
  const Light* light;
  int n = 1, cols = 1, rows = 1;
  glm::vec3 u, v, normal;
  float tan_radius = 0.0f;

  Sampler(const Light& l, int samples) : light(&l) {
    normal = glm::normalize(l.normal);
    light_axes(normal, u, v);
    switch (l.type) {
      case Light::Type::Point: n = 1; break;
      case Light::Type::Points: n = static_cast<int>(l.positions.size()); break;
      case Light::Type::Rect: grid_shape(samples, l.size.x / l.size.y, cols, rows); n = cols * rows; break;
      case Light::Type::Disk:
      case Light::Type::Directional: grid_shape(samples, 1.0f, cols, rows); n = cols * rows; break;
    }
    tan_radius = std::tan(glm::radians(0.5f * l.angular_diameter_deg));
  }

  LightSample sample(int k, Rng& rng) const {
    const Light& l = *light;
    if (l.type == Light::Type::Point) return {l.center, false, {}};
    if (l.type == Light::Type::Points) return {l.positions[static_cast<std::size_t>(k)], false, {}};
    const int i = k % cols, j = k / cols;
    glm::vec2 s{(i + rng.uniform()) / cols * 2.0f - 1.0f, (j + rng.uniform()) / rows * 2.0f - 1.0f};
    switch (l.type) {
      case Light::Type::Rect:
        return {l.center + u * (0.5f * l.size.x * s.x) + v * (0.5f * l.size.y * s.y), false, {}};
      case Light::Type::Disk: {
        glm::vec2 d = concentric_disk(s) * l.radius;
        return {l.center + u * d.x + v * d.y, false, {}};
      }
      default: {
        glm::vec2 d = concentric_disk(s) * tan_radius;
        return {{}, true, glm::normalize(normal + u * d.x + v * d.y)};
      }
    }
  }
};

}  // namespace

Frame render_reference(const PreparedScene& prepared, const ReferenceOptions& options) {
  // The same prepared scene the rasteriser draws (fss/prepare.h): lights from an
  // [environment], the receiver's mesh, the background pixels.
  const Scene& scene = prepared.scene;
  const int W = scene.render.width, H = scene.render.height;
  const int samples = options.samples.value_or(scene.render.reference_samples);
  if (samples <= 0 || samples > kMaxReferenceSamples)
    throw InputError(fmt::format("reference samples: expected a positive number <= {}, got {}",
                                 kMaxReferenceSamples, samples));
  if (scene.lights.empty()) throw InputError(fmt::format("{}: the scene has no lights", scene.file.string()));

  const SceneGeometry& geo = prepared.geometry;
  std::vector<Geometry> items;
  for (auto& it : geo.items) {
    Geometry g;
    g.positions = it.mesh.positions;
    g.normals = it.mesh.normals;
    g.indices = it.mesh.indices;
    g.albedo = it.color;
    if (it.texture && it.mesh.uvs.size() == it.mesh.positions.size()) {
      g.uvs = it.mesh.uvs;
      g.texture = it.texture.get();
    }
    items.push_back(std::move(g));
  }
  float scene_scale = std::max(geo.caster_radius, 1e-3f);
  if (scene.receiver.enabled) {
    const Receiver& r = scene.receiver;
    const Mesh& m = prepared.receiver;
    Geometry g;
    g.positions = m.positions;
    g.normals = m.normals;
    g.indices = m.indices;
    g.receiver = true;
    items.push_back(std::move(g));
    scene_scale = std::max(scene_scale, 0.5f * std::max(r.size.x, r.size.y));
  }
  // Shadow rays leave the surface this far along its normal (world units): well above
  // Embree's float precision at the scene's scale, far below any feature of the shadows.
  const float eps = 1e-4f * scene_scale;

  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw RuntimeError("embree: cannot create a device");
  RTCScene primary = rtcNewScene(device), casters = rtcNewScene(device);
  std::vector<unsigned> geom_item;  // primary geometry id -> item
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].indices.empty()) continue;
    unsigned id = attach(device, primary, items[i]);
    if (geom_item.size() <= id) geom_item.resize(id + 1);
    geom_item[id] = static_cast<unsigned>(i);
    if (!items[i].receiver && geo.items[i].cast_shadows) attach(device, casters, items[i]);
  }
  rtcCommitScene(primary);
  rtcCommitScene(casters);
  check_device(device, "building the scene");

  float total_intensity = 0.0f;
  for (auto& l : scene.lights) total_intensity += l.intensity;
  std::vector<Sampler> samplers;
  std::vector<float> light_weight;
  for (auto& l : scene.lights) {
    samplers.emplace_back(l, samples);
    light_weight.push_back(total_intensity > 0.0f ? l.intensity / total_intensity
                                                  : 1.0f / scene.lights.size());
  }
  // Directional lights: as the GPU, distances are normalised by the casters' bounding diameter
  // (fit_part's margin included) since the light is at infinity.
  const float ortho_norm = 2.0f * std::max(geo.caster_radius * 1.02f, 1e-4f);

  glm::mat4 view, proj;
  camera_matrices(scene.camera, W, H, view, proj);
  const glm::mat4 inv = glm::inverse(proj * view);

  Frame f;
  f.width = W;
  f.height = H;
  const std::size_t N = static_cast<std::size_t>(W) * H;
  f.composite.resize(N * 3);
  f.shadow.assign(N, 0.0f);
  f.visibility.assign(N, 0.0f);
  f.distance.assign(N, 0.0f);
  f.mask.assign(N, 0);
  f.receiver.assign(N, 0);
  // The photograph at the output size, as the rasteriser draws it.
  std::copy(prepared.background.pixels.begin(), prepared.background.pixels.end(),
            f.composite.begin());

  ProgressBar progress(fmt::format("reference {} ({} rays/light)", scene.file.filename().string(), samples),
                       static_cast<std::size_t>(H), options.progress);
  tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
    RTCIntersectContext ctx;
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < W; ++x) {
        const std::size_t pix = static_cast<std::size_t>(y) * W + x;
        // The rasteriser's pixel centre: GL window (x + 0.5, H - 1 - y + 0.5).
        const float nx = (x + 0.5f) / W * 2.0f - 1.0f, ny = 1.0f - (y + 0.5f) / H * 2.0f;
        glm::vec4 a = inv * glm::vec4(nx, ny, -1.0f, 1.0f), b = inv * glm::vec4(nx, ny, 1.0f, 1.0f);
        glm::vec3 o = glm::vec3(a) / a.w, e = glm::vec3(b) / b.w, d = e - o;
        const float len = glm::length(d);
        d /= len;
        RTCRayHit rh = make_ray(o, d, len);
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(primary, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        const Geometry& g = items[geom_item[rh.hit.geomID]];
        const glm::vec3 P = o + d * rh.ray.tfar;
        const std::uint32_t* tri = &g.indices[3 * rh.hit.primID];
        const float bu = rh.hit.u, bv = rh.hit.v;
        glm::vec3 N = glm::normalize((1.0f - bu - bv) * g.normals[tri[0]] + bu * g.normals[tri[1]] +
                                     bv * g.normals[tri[2]]);
        glm::vec3 Ng = glm::cross(g.positions[tri[1]] - g.positions[tri[0]],
                                  g.positions[tri[2]] - g.positions[tri[0]]);
        // Objects seen from behind are shaded from their inside (object.frag, gl_FrontFacing).
        if (!g.receiver && glm::dot(Ng, d) > 0.0f) N = -N;
        const glm::vec3 Po = P + N * eps;

        Rng rng((static_cast<std::uint64_t>(options.seed) << 32) ^ pix);
        float shadow = 0.0f, dist_sum = 0.0f, blocked_sum = 0.0f;
        glm::vec3 direct(0.0f);
        for (std::size_t li = 0; li < samplers.size(); ++li) {
          const Sampler& s = samplers[li];
          const float w = light_weight[li] / s.n;
          for (int k = 0; k < s.n; ++k) {
            LightSample ls = s.sample(k, rng);
            // Cast from the light towards the point, so that the first hit is the blocker
            // nearest the light: the depth a shadow map stores.
            glm::vec3 from, to_p;
            float dr;
            if (ls.directional) {
              const float reach = glm::length(Po - geo.caster_center) + 2.0f * ortho_norm;
              from = Po - ls.direction * reach;
              to_p = ls.direction;
              dr = reach;
            } else {
              to_p = Po - ls.origin;
              dr = glm::length(to_p);
              to_p /= std::max(dr, 1e-12f);
              from = ls.origin;
            }
            if (!g.receiver) {
              direct += w * scene.lights[li].color * std::max(glm::dot(N, -to_p), 0.0f);
            }
            RTCRayHit sr = make_ray(from, to_p, dr);
            rtcInitIntersectContext(&ctx);
            rtcIntersect1(casters, &ctx, &sr);
            if (sr.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
            shadow += w;
            // docs/fuzzy-system.md: (d_receiver - d_blocker) / d_receiver for a point light,
            // the casters' diameter instead of d_receiver for a directional one.
            const float gap = std::max(dr - sr.ray.tfar, 0.0f);
            const float norm = ls.directional ? ortho_norm : dr;
            dist_sum += w * std::clamp(gap / std::max(norm, 1e-6f), 0.0f, 1.0f);
            blocked_sum += w;
          }
        }
        shadow = std::clamp(shadow, 0.0f, 1.0f);
        if (blocked_sum >= 1.0f - 1e-6f) shadow = 1.0f;
        if (blocked_sum == 0.0f) shadow = 0.0f;
        f.mask[pix] = 1;
        f.receiver[pix] = g.receiver ? 1 : 0;
        f.shadow[pix] = shadow;
        f.visibility[pix] = 1.0f - shadow;
        f.distance[pix] = blocked_sum > 0.0f ? dist_sum / blocked_sum : 1.0f;
        const float amb = scene.render.ambient;
        std::uint8_t* px = &f.composite[3 * pix];
        if (g.receiver) {
          const float k = 1.0f - (1.0f - amb) * shadow;
          for (int c = 0; c < 3; ++c) px[c] = linear_to_srgb8(srgb_to_linear(px[c] / 255.0f) * k);
        } else {
          glm::vec3 albedo = g.albedo;
          if (g.texture)
            albedo *= sample_base_color(*g.texture, (1.0f - bu - bv) * g.uvs[tri[0]] +
                                                        bu * g.uvs[tri[1]] + bv * g.uvs[tri[2]]);
          glm::vec3 col = albedo * (amb + (1.0f - amb) * direct * (1.0f - shadow));
          for (int c = 0; c < 3; ++c) px[c] = linear_to_srgb8(col[c]);
        }
      }
      progress.advance();
    }
  });
  progress.finish();
  rtcReleaseScene(primary);
  rtcReleaseScene(casters);
  rtcReleaseDevice(device);
  return f;
}

Frame render_reference(const Scene& scene, const ReferenceOptions& options) {
  return render_reference(prepare_scene_with_environment(scene), options);
}

}  // namespace fss
