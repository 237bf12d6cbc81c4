#pragma once
// The `fss live` panel (Dear ImGui) and the keys that do the same: what it changes goes to the
// renderer through its own calls (set_technique, set_lights, set_object_transform), never by
// making a new renderer, so that a switch redoes only what depends on it (docs/live.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fss/ar/ar.h"
#include "fss/fuzzy.h"
#include "fss/renderer.h"

namespace fss::live {

class LivePanel {
 public:
  static constexpr int kWidth = 380;      // pixels beside the image
  static constexpr int kMinHeight = 640;  // the window is at least this tall with the panel

  // `scene` is the renderer's (AR-prepared) scene; the panel keeps its own copy of the lights
  // and the technique's options and sends changes to `renderer`.
  LivePanel(Renderer& renderer, const Scene& scene, VideoPoseTracker& poses, int x, int width,
            int height);
  ~LivePanel();
  LivePanel(const LivePanel&) = delete;
  LivePanel& operator=(const LivePanel&) = delete;

  // 1-5 the techniques in technique_names() order, minus / plus (=) fewer / more parts, s
  // smoothing on/off, f the next shipped fuzzy system.
  void on_key(int key);
  // Moves the selected object so that its footing (its position on the receiver plane) is at
  // `point` (scene frame).
  void place_object(const glm::dvec3& point);
  // Sends what changed since the last call to the renderer (once per frame, before it draws).
  void apply();
  // The panel's widgets for this frame (between ImGui::NewFrame and ImGui::Render).
  void draw(double fps, const FramePose& pose, long frame);

 private:
  Renderer& renderer_;
  VideoPoseTracker& poses_;
  int x_, width_, height_;
  std::vector<std::string> techniques_;
  int technique_ = 0;
  Parameters options_;
  std::vector<Light> lights_;
  std::vector<glm::vec3> footing_;  // per object: its position on the receiver plane
  glm::vec3 receiver_point_{0.0f}, receiver_normal_{0.0f, 1.0f, 0.0f};
  int object_ = 0;
  int parts_ = 16;
  // The fuzzy system: "" = the default for the part count, else a shipped name; `edited` is
  // the system being edited (loaded from that choice) and its parameters. Once a drag changed
  // it (`edits_`) it is written as FLL to `edit_file_` (removed at exit) and handed to the
  // technique as fis.
  std::vector<std::string> shipped_;
  std::string fis_;
  std::optional<FuzzySystem> edited_;
  std::vector<double> params_;
  std::vector<std::string> param_labels_;
  std::filesystem::path edit_file_;
  bool edits_ = false;
  bool technique_dirty_ = false, lights_dirty_ = false, surface_dirty_ = true;
  float slice_ = 0.5f;       // a third input's value for the surface of a 3-input system
  unsigned surface_tex_ = 0;
  static constexpr int kSurface = 64;
  std::string message_;

  void select_technique(int index);
  void set_parts(int parts);
  // Loads the chosen system for editing (an error goes to the panel's message).
  void load_system();
  void choose_system(const std::string& fis);
  void update_surface();
  void draw_fuzzy();
};

}  // namespace fss::live
