// fss_viewer SCENE.toml: the renderer inside an ordinary GLFW/OpenGL app, as an AR or graphics
// developer would embed it. Drag with the left mouse button to orbit, scroll to zoom, the
// arrow keys move the first light (Page Up/Down: up and down), keys 1-5 switch the technique
// (Renderer::set_technique: the meshes stay uploaded), Esc quits. For tracked AR on a camera
// or video, with a panel, see `fss live` (docs/live.md). The window's own context does all the drawing; fss only needs
// it to be current. Orbiting keeps the shadow maps (Renderer::set_camera); moving the light
// re-renders them (Renderer::set_lights): the title shows how many shadow passes ran.
#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fss/context.h"
#include "fss/error.h"
#include "fss/renderer.h"
#include "fss/technique.h"

namespace {
struct Orbit {
  float yaw = 0.0f, pitch = 0.4f, radius = 3.0f;
  glm::vec3 target{0.0f};
  double last_x = 0, last_y = 0;
  bool dragging = false;
  // An AR or depth scene's camera (pinhole intrinsics and pose) is kept exactly, the photo
  // lined up with it, until the user first drags or scrolls.
  bool moved = false;
  fss::Camera apply(fss::Camera c) const {
    if (!moved) return c;
    c.intrinsics.reset();
    c.target = target;
    c.position = target + radius * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch),
                                             std::cos(pitch) * std::cos(yaw));
    return c;
  }
};
Orbit g_orbit;
// Light moves asked for by key presses since the last frame (world units), from the key
// callback so that short presses are not missed between polls.
glm::vec3 g_light_move{0.0f};
// A technique asked for by a key press (index into fss::technique_names()), or -1.
int g_technique = -1;
bool g_quit = false;
}  // namespace

int main(int argc, char** argv) {
  fss::keep_heap_between_frames();
  if (argc != 2) {
    std::fprintf(stderr, "usage: fss_viewer SCENE.toml\n");
    return 2;
  }
  fss::Scene scene;
  try {
    scene = fss::load_scene(argv[1]);
  } catch (const fss::InputError& e) {
    std::fprintf(stderr, "fss_viewer: %s\n", e.what());
    return 2;
  }
  if (!glfwInit()) {
    std::fprintf(stderr, "fss_viewer: no display (GLFW could not initialise)\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_TRUE);
  GLFWwindow* win = glfwCreateWindow(scene.render.width, scene.render.height, "fss viewer", nullptr, nullptr);
  if (!win) {
    std::fprintf(stderr, "fss_viewer: no OpenGL 4.5 core window\n");
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(1);

  if (const auto& k = scene.camera.intrinsics) {
    // The orbit starts where the AR camera is: the renderer's view matrix inverted gives its
    // centre, view axis and up, and the intrinsics its vertical field of view.
    glm::mat4 view, proj;
    fss::camera_matrices(scene.camera, scene.render.width, scene.render.height, view, proj);
    const glm::mat4 eye_to_world = glm::inverse(view);
    const glm::vec3 centre(eye_to_world[3]), forward = -glm::vec3(eye_to_world[2]);
    // Aim at where the view axis meets the receiver plane, or 1 unit ahead.
    const glm::vec3 n = glm::normalize(scene.receiver.normal);
    const float along = glm::dot(forward, n);
    const float t = std::abs(along) > 1e-4f ? glm::dot(scene.receiver.point - centre, n) / along : 1.0f;
    scene.camera.position = centre;
    scene.camera.target = centre + forward * (t > 0.0f ? t : 1.0f);
    scene.camera.up = glm::vec3(eye_to_world[1]);
    scene.camera.fov_y = glm::degrees(2.0f * std::atan(0.5f * scene.render.height / (*k)[1]));
  }
  const glm::vec3 offset = scene.camera.position - scene.camera.target;
  g_orbit.target = scene.camera.target;
  g_orbit.radius = glm::length(offset);
  g_orbit.yaw = std::atan2(offset.x, offset.z);
  g_orbit.pitch = std::asin(offset.y / g_orbit.radius);

  glfwSetMouseButtonCallback(win, [](GLFWwindow* w, int button, int action, int) {
    if (button == GLFW_MOUSE_BUTTON_LEFT) {
      g_orbit.dragging = action == GLFW_PRESS;
      glfwGetCursorPos(w, &g_orbit.last_x, &g_orbit.last_y);
    }
  });
  glfwSetCursorPosCallback(win, [](GLFWwindow*, double x, double y) {
    if (!g_orbit.dragging) return;
    g_orbit.moved = true;
    g_orbit.yaw -= static_cast<float>(x - g_orbit.last_x) * 0.01f;
    g_orbit.pitch = glm::clamp(g_orbit.pitch + static_cast<float>(y - g_orbit.last_y) * 0.01f, 0.05f, 1.5f);
    g_orbit.last_x = x;
    g_orbit.last_y = y;
  });
  glfwSetScrollCallback(win, [](GLFWwindow*, double, double dy) {
    g_orbit.radius = glm::max(0.2f, g_orbit.radius * static_cast<float>(std::pow(0.9, dy)));
    g_orbit.moved = true;
  });

  glfwSetKeyCallback(win, [](GLFWwindow*, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9) g_technique = key - GLFW_KEY_1;
    constexpr float kStep = 0.05f;
    switch (key) {
      case GLFW_KEY_LEFT: g_light_move.x -= kStep; break;
      case GLFW_KEY_RIGHT: g_light_move.x += kStep; break;
      case GLFW_KEY_UP: g_light_move.z -= kStep; break;
      case GLFW_KEY_DOWN: g_light_move.z += kStep; break;
      case GLFW_KEY_PAGE_UP: g_light_move.y += kStep; break;
      case GLFW_KEY_PAGE_DOWN: g_light_move.y -= kStep; break;
      case GLFW_KEY_ESCAPE: g_quit = true; break;
      default: break;
    }
  });

  int code = 0;
  try {
    auto renderer = std::make_unique<fss::Renderer>(scene);
    const std::vector<std::string> names = fss::technique_names();
    while (!glfwWindowShouldClose(win) && !g_quit) {
      glfwPollEvents();
      if (g_technique >= 0 && g_technique < static_cast<int>(names.size())) {
        renderer->set_technique(names[g_technique], scene.render.technique_options);
        g_technique = -1;
      }
      if (g_light_move != glm::vec3(0.0f) && !scene.lights.empty()) {
        scene.lights[0].center += g_light_move;
        g_light_move = glm::vec3(0.0f);
        renderer->set_lights(scene.lights);
      }
      int w, h;
      glfwGetFramebufferSize(win, &w, &h);
      renderer->set_camera(g_orbit.apply(scene.camera));
      renderer->draw(0, w, h, true);
      const auto& st = renderer->stats();
      char title[200];
      std::snprintf(title, sizeof title,
                    "fss viewer: %s, %d parts, shadow %.2f ms, main %.2f ms, %llu shadow passes",
                    st.technique.c_str(), st.parts, st.gpu.shadow_ms, st.gpu.main_ms,
                    static_cast<unsigned long long>(st.shadow_passes));
      glfwSetWindowTitle(win, title);
      glfwSwapBuffers(win);
    }
  } catch (const fss::InputError& e) {
    std::fprintf(stderr, "fss_viewer: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fss_viewer: %s\n", e.what());
    code = 1;
  }
  glfwDestroyWindow(win);
  glfwTerminate();
  return code;
}
