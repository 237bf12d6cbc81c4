// fss demo: the Stanford bunny (CGAL's bunny00.off) standing on a real table photograph
// (OpenCV's stuff.jpg), lit by a wide rectangular light, with fuzzy soft shadows.
#include <cmath>
#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/outputs/outputs.h"
#include "fss/scene.h"

namespace fss::cli {

namespace {
Scene demo_scene(const std::filesystem::path& data) {
  Scene s;
  s.file = "demo";
  s.render.width = 640;
  s.render.height = 480;
  s.render.technique = "fuzzy";
  s.render.ambient = 0.35f;
  s.render.shadow_map_size = 1024;
  s.render.msaa = 4;  // anti-aliased bunny edges
  // stuff.jpg looks straight down on a wooden table; its real shadows fall to the lower
  // right, so the light sits up and to the left (image top = -z, image right = +x).
  s.camera.position = {0.0f, 0.62f, 0.02f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.fov_y = 40.0f;
  const auto photo = data / "photos" / "stuff.jpg";
  if (std::filesystem::exists(photo)) {
    s.background.image = photo;
  } else {
    spdlog::warn("demo: {} is missing (package opencv-doc; run scripts/setup.sh): grey background", photo.string());
    s.background.color = {0.55f, 0.5f, 0.45f};
  }
  s.receiver.size = {2.0f, 2.0f};
  // The light agrees with the photo's own shadows (docs/ar.md, "The demo's light"): they fall
  // to the lower right, along about (0.6, 0.78) in x, z, and are short: the jar lid's (about
  // 12 mm tall) reaches about 9 mm past it (a sun about 53 degrees up), the ball's about 14 mm
  // past its 54 mm radius (about 77 degrees, R cot(e / 2) = R + 14 mm). The light sits 0.6 m
  // from the bunny, 65 degrees up, against that direction, and is as wide as the soft edges of
  // those shadows suggest (0.15 m: about 14 degrees).
  const glm::vec3 foot(0.08f, 0.0f, 0.06f);
  const float elevation = glm::radians(65.0f), reach = 0.6f;
  const glm::vec3 away = glm::normalize(glm::vec3(-0.6f, 0.0f, -0.78f));
  Light light;
  light.type = Light::Type::Rect;
  light.center = foot + reach * (std::cos(elevation) * away + glm::vec3(0.0f, std::sin(elevation), 0.0f));
  light.normal = glm::normalize(foot - light.center);
  light.size = {0.15f, 0.15f};
  light.parts = 32;
  s.lights.push_back(light);
  const auto bunny = data / "meshes" / "bunny00.off";
  if (std::filesystem::exists(bunny)) {
    Object o;
    o.mesh = bunny;
    o.position = foot;
    o.rotation_deg = {0.0f, 120.0f, 0.0f};
    o.fit_height = 0.11f;
    o.color = {0.85f, 0.78f, 0.7f};
    s.objects.push_back(o);
  } else {
    spdlog::warn("demo: {} is missing (package libcgal-demo; run scripts/setup.sh): a sphere and a box instead",
                 bunny.string());
    Object sphere;
    sphere.shape = Object::Shape::Sphere;
    sphere.radius = 0.04f;
    sphere.position = {0.0f, 0.08f, 0.0f};
    sphere.color = {0.8f, 0.3f, 0.25f};
    Object box;
    box.shape = Object::Shape::Box;
    box.size = {0.05f, 0.05f, 0.05f};
    box.position = {0.09f, 0.025f, 0.06f};
    box.color = {0.3f, 0.5f, 0.8f};
    s.objects = {sphere, box};
  }
  return s;
}
}  // namespace

void add_demo_command(CLI::App& app) {
  auto job = std::make_shared<RenderJob>();
  job->output = "out/demo.png";
  CLI::App* cmd = app.add_subcommand("demo", "render the default demo (bunny on a photo)");
  cmd->add_option("-o,--output", job->output, "composite to write: .png (8-bit sRGB) or .exr (linear float)")->capture_default_str();
  cmd->add_flag("--stats", job->print_stats, "print GPU pass times and memory");
  cmd->callback([job] {
    std::filesystem::path out(job->output);
    check_output_name("-o", out, OutputKind::Composite);  // before its folder is made
    if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
    job->scene = demo_scene(data_dir());
    run_render_job(*job);
  });
}

}  // namespace fss::cli
