// Depth or disparity image -> receiver mesh (fss/depth_receiver.h, docs/depth.md).
#include "fss/depth_receiver.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fss/error.h"
#include "fss/image.h"
#include "fss/renderer.h"

namespace fss {

DepthImage load_depth_image(const Receiver& r, float fx) {
  const std::string name = r.depth.string();
  GreyImage img = read_grey_image(r.depth);
  if (!(r.depth_scale > 0.0f))
    throw InputError(fmt::format("{}: depth_scale must be positive, got {}", name, r.depth_scale));
  const int cols = img.width, rows = img.height;
  DepthImage out;
  out.width = cols;
  out.height = rows;
  out.z.assign(static_cast<std::size_t>(cols) * rows, 0.0f);
  if (r.depth_kind == Receiver::DepthKind::Depth16) {
    for (std::size_t i = 0; i < out.z.size(); ++i) out.z[i] = img.values[i] * r.depth_scale;
    return out;
  }
  const float f = r.focal_length > 0.0f ? r.focal_length : fx;
  if (!(f > 0.0f))
    throw InputError(fmt::format("{}: the focal length must be positive (focal_length or the "
                                 "camera's fx), got {}", name, f));
  if (!(r.baseline > 0.0f))
    throw InputError(fmt::format("{}: baseline must be positive, got {}", name, r.baseline));
  for (int y = 0; y < rows; ++y) {
    float* row = img.values.data() + static_cast<std::size_t>(y) * cols;
    if (r.fill_holes) {
      // A run of unknowns takes the smaller (farther) of the disparities on its two sides.
      for (int x = 0; x < cols;) {
        if (row[x] > 0.0f) { ++x; continue; }
        int e = x;
        while (e < cols && !(row[e] > 0.0f)) ++e;
        const float left = x > 0 ? row[x - 1] : 0.0f, right = e < cols ? row[e] : 0.0f;
        float fill = left > 0.0f && right > 0.0f ? std::min(left, right) : std::max(left, right);
        for (int k = x; k < e; ++k) row[k] = fill;
        x = e;
      }
    }
    for (int x = 0; x < cols; ++x) {
      const float d = row[x] * r.depth_scale + r.disparity_offset;
      if (row[x] > 0.0f && d > 0.0f)
        out.z[static_cast<std::size_t>(y) * cols + x] = f * r.baseline / d;
    }
  }
  return out;
}

Mesh depth_mesh(const DepthImage& depth, const glm::vec4& k, int stride, float max_jump,
                const std::string& name) {
  if (!(k.x > 0.0f) || !(k.y > 0.0f))
    throw InputError(fmt::format("{}: the focal lengths fx, fy must be positive, got {}, {}", name,
                                 k.x, k.y));
  if (stride < 1) throw InputError(fmt::format("{}: stride must be positive, got {}", name, stride));
  const int gw = (depth.width - 1) / stride + 1, gh = (depth.height - 1) / stride + 1;
  Mesh m;
  m.positions.resize(static_cast<std::size_t>(gw) * gh);
  std::vector<char> valid(m.positions.size(), 0);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) {
      const int u = i * stride, v = j * stride;
      const float z = depth.at(u, v);
      const std::size_t idx = static_cast<std::size_t>(j) * gw + i;
      if (z > 0.0f && std::isfinite(z)) {
        m.positions[idx] = {(u - k.z) * z / k.x, (v - k.w) * z / k.y, z};
        valid[idx] = 1;
      }
    }
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (!valid[a] || !valid[b] || !valid[c]) return;
    const glm::vec3 &pa = m.positions[a], &pb = m.positions[b], &pc = m.positions[c];
    const float zmin = std::min({pa.z, pb.z, pc.z}), zmax = std::max({pa.z, pb.z, pc.z});
    if (max_jump > 0.0f && zmax - zmin > max_jump * zmin) return;
    // Face the camera at the origin.
    if (glm::dot(glm::cross(pb - pa, pc - pa), pa) > 0.0f) std::swap(b, c);
    m.indices.insert(m.indices.end(), {a, b, c});
  };
  for (int j = 0; j + 1 < gh; ++j)
    for (int i = 0; i + 1 < gw; ++i) {
      const std::uint32_t a = j * gw + i, b = a + 1, c = a + gw, d = c + 1;
      add(a, b, c);
      add(b, d, c);
    }
  // Pixels without a triangle (unknown depth) face the camera at the origin.
  m.normals = area_weighted_normals(m, glm::vec3(0.0f, 0.0f, -1.0f));
  return m;
}

Mesh depth_receiver_mesh(const Receiver& r, const Camera& camera, int width, int height) {
  // The intrinsics of the render, then scaled to the depth image once its size is known.
  glm::vec4 k;
  if (camera.intrinsics) {
    k = *camera.intrinsics;
  } else {
    const float fy = 0.5f * height / std::tan(glm::radians(camera.fov_y) * 0.5f);
    k = {fy, fy, 0.5f * width - 0.5f, 0.5f * height - 0.5f};
  }
  // fx for the disparity -> depth conversion, in depth-image pixels: read the size first.
  int depth_w = 0, depth_h = 0;
  image_size(r.depth, depth_w, depth_h);
  glm::vec4 kd;
  if (r.depth_intrinsics) {
    kd = *r.depth_intrinsics;
  } else {
    const float sx = static_cast<float>(depth_w) / width, sy = static_cast<float>(depth_h) / height;
    kd = {k.x * sx, k.y * sy, (k.z + 0.5f) * sx - 0.5f, (k.w + 0.5f) * sy - 0.5f};
  }
  const DepthImage depth = load_depth_image(r, kd.x);
  Mesh m = depth_mesh(depth, kd, r.stride, r.max_depth_jump, r.depth.string());
  // OpenCV camera frame -> GL eye frame (flip y and z) -> world.
  glm::mat4 view, proj;
  camera_matrices(camera, width, height, view, proj);
  const glm::mat4 to_world = glm::inverse(view) *
                             glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, -1, 0, 0),
                                       glm::vec4(0, 0, -1, 0), glm::vec4(0, 0, 0, 1));
  m.transform(to_world);
  return m;
}

}  // namespace fss
