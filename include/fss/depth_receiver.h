#pragma once
// Real geometry from depth (the paper's future work with a depth camera): a receiver meshed
// from a depth image or a disparity map seen by the scene's camera, so that virtual shadows
// bend over real objects. See docs/depth.md.
//
// Back-projection, OpenCV's pinhole model (pixel centres at integer coordinates):
//   X = (u - cx) Z / fx,  Y = (v - cy) Z / fy  in the camera frame (x right, y down, z forward);
//   a disparity d gives Z = f B / (d + doffs) (f focal length in pixels, B baseline);
// then into the world by the inverse of the scene camera's view (its rvec/tvec).
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "fss/mesh.h"
#include "fss/scene.h"

namespace fss {

// Camera-frame depth Z per pixel (world units, top row first); 0 where unknown.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> z;
  float at(int x, int y) const { return z[static_cast<std::size_t>(y) * width + x]; }
};

// Reads receiver.depth (8- or 16-bit single channel PNG) and converts it to depth by the
// receiver's depth_kind, depth_scale, focal_length (0: `fx`), baseline and disparity_offset.
// Unknown disparities (0) are filled along their row from the farther neighbour when
// receiver.fill_holes. Throws InputError naming the file when it is missing or unreadable,
// not single-channel, or the focal length / baseline / scale is not positive.
DepthImage load_depth_image(const Receiver& receiver, float fx);

// The triangle mesh of a depth image in its camera frame (OpenCV axes): one vertex per
// stride-th pixel, two triangles per grid cell, facing the camera. A triangle is dropped when
// a corner is unknown or when its depths differ by more than max_depth_jump times its nearest
// depth (a silhouette: see docs/depth.md); max_depth_jump <= 0 keeps every triangle.
// `intrinsics` = [fx, fy, cx, cy] in the depth image's pixels. Throws InputError (naming
// `name`) for a non-positive focal length or stride.
Mesh depth_mesh(const DepthImage& depth, const glm::vec4& intrinsics, int stride,
                float max_depth_jump, const std::string& name = "depth image");

// The receiver's world-space mesh for a width x height render through `camera` (whose
// intrinsics, scaled to the depth image, are used unless receiver.depth_intrinsics is set; a
// camera without intrinsics uses those of its fov_y).
Mesh depth_receiver_mesh(const Receiver& receiver, const Camera& camera, int width, int height);

}  // namespace fss
