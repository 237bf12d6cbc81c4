// Scene -> PreparedScene (fss/prepare.h): everything loaded from disk and resolved, once.
#include "fss/prepare.h"

#include <algorithm>

#include <fmt/format.h>

#include "fss/depth_receiver.h"
#include "fss/error.h"
#include "fss/fuzzy.h"

namespace fss {

PreparedScene prepare_scene(const Scene& scene, const PrepareOptions& options) {
  PreparedScene p;
  p.scene = scene;
  const int W = scene.render.width, H = scene.render.height;
  if (!scene.environment.image.empty()) {
    if (!options.environment)
      throw InputError(fmt::format(
          "{}: environment.image: an [environment] panorama needs the AR layer (fss::ar): "
          "prepare the scene with fss::prepare_scene_with_environment (fss/ar/environment.h)",
          scene.file.string()));
    options.environment(p);
  }
  p.geometry = build_geometry(p.scene);
  p.receiver = p.scene.receiver.depth.empty()
                   ? receiver_mesh(p.scene.receiver)
                   : depth_receiver_mesh(p.scene.receiver, p.scene.camera, W, H);
  if (p.background.pixels.empty()) {
    if (!scene.background.image.empty()) {
      p.background = read_rgb_image(scene.background.image);
    } else {
      const glm::vec3 c = glm::clamp(scene.background.color, 0.0f, 1.0f) * 255.0f + 0.5f;
      p.background.width = W;
      p.background.height = H;
      p.background.channels = 3;
      p.background.pixels.resize(static_cast<std::size_t>(W) * H * 3);
      for (std::size_t i = 0; i < p.background.pixels.size(); i += 3) {
        p.background.pixels[i] = static_cast<std::uint8_t>(c.x);
        p.background.pixels[i + 1] = static_cast<std::uint8_t>(c.y);
        p.background.pixels[i + 2] = static_cast<std::uint8_t>(c.z);
      }
    }
  }
  if (p.background.width != W || p.background.height != H)
    p.background = resize_rgb(p.background, W, H);
  return p;
}

std::vector<std::pair<std::string, std::filesystem::path>> scene_input_files(const Scene& scene) {
  std::vector<std::pair<std::string, std::filesystem::path>> files{
      {"scene file", scene.file},
      {"background image", scene.background.image},
      {"environment image", scene.environment.image},
      {"depth image", scene.receiver.depth},
      {"photo", scene.ar.image},
      {"video", scene.ar.video},
      {"intrinsics file", scene.ar.intrinsics}};
  for (const auto& o : scene.objects) files.emplace_back("mesh", o.mesh);
  // The file as the technique resolves it (relative to the scene), empty for a shipped name.
  files.emplace_back("fuzzy system", FuzzyTechniqueOptions::read(scene.render.technique_options).fis);
  return files;
}

}  // namespace fss
