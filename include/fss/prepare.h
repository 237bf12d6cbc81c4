#pragma once
// Scene preparation: the one step between what a scene file says (fss::Scene) and what a
// renderer draws. It loads the meshes, the photograph and a depth receiver, and (through the
// AR layer's hook) an [environment]'s lights, once. The GPU renderer (fss::Renderer) and the
// ray-traced reference (fss/tools/reference.h) both consume a PreparedScene, so they cannot
// prepare the same file differently.
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "fss/image.h"
#include "fss/mesh.h"
#include "fss/scene.h"

namespace fss {

struct PreparedScene {
  // The configuration as the file says it, plus what preparation adds to it: the lights and
  // the ambient estimated from an [environment] panorama.
  Scene scene;
  SceneGeometry geometry;  // the objects in world space (fit_height resolved)
  Mesh receiver;           // the receiver's surface in world space: the rectangle or the depth mesh
  // RGB8 sRGB, render width x height, top row first: the photograph (resized), a view out of
  // the [environment] panorama, or the background colour.
  Image background;
};

struct PrepareOptions {
  // Resolves [environment]: adds its lights to scene.lights, sets the ambient and, when asked,
  // the background. The AR layer provides it (fss::add_environment in fss/ar/environment.h);
  // when it is unset, a scene with an [environment] is bad input that says so.
  std::function<void(PreparedScene&)> environment;
};

// Throws InputError for unreadable meshes, photographs or depth images, naming the file.
PreparedScene prepare_scene(const Scene& scene, const PrepareOptions& options = {});

// Every file that preparing and rendering the scene reads, with its role ("scene file",
// "mesh", "fuzzy system", ...; `[ar]`'s photo, video and intrinsics too), for commands to
// check their outputs against (fss::check_outputs_apart). Unset ones are empty paths.
std::vector<std::pair<std::string, std::filesystem::path>> scene_input_files(const Scene& scene);

}  // namespace fss
