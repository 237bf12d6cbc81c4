// The `fss live` panel (live/panel.h).
#include "live/panel.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <spdlog/spdlog.h>

#include "fss/error.h"
#include "fss/io.h"
#include "fss/technique.h"

namespace fss::live {
namespace {

// Part counts the minus / plus keys step through (square grids for rectangle lights).
constexpr int kPartSteps[] = {1, 4, 9, 16, 25, 36, 49, 64};

bool is_area(const Light& l) {
  return l.type != Light::Type::Point && l.type != Light::Type::Points;
}

// "Triangle 0 0.25 0.5" has 3 parameters: the numbers after the term's class.
int numbers_in(const std::string& description) {
  std::istringstream ss(description);
  std::string word;
  int n = 0;
  ss >> word;
  while (ss >> word) {
    try {
      std::size_t used = 0;
      std::stod(word, &used);
      if (used == word.size()) ++n;
    } catch (const std::exception&) {
    }
  }
  return n;
}

}  // namespace

LivePanel::LivePanel(Renderer& renderer, const Scene& scene, VideoPoseTracker& poses, int x,
                     int width, int height)
    : renderer_(renderer), poses_(poses), x_(x), width_(width), height_(height),
      techniques_(technique_names()), options_(scene.render.technique_options),
      lights_(scene.lights), shipped_(FuzzySystem::shipped_names()),
      edit_file_(std::filesystem::temp_directory_path() / fmt::format("fss-live-{}.fll", ::getpid())) {
  technique_ = static_cast<int>(
      std::find(techniques_.begin(), techniques_.end(), scene.render.technique) - techniques_.begin());
  if (technique_ >= static_cast<int>(techniques_.size())) technique_ = 0;
  if (options_.has("fis")) fis_ = options_.string("fis");
  for (const Light& l : lights_)
    if (is_area(l)) {
      parts_ = l.parts;
      break;
    }
  receiver_point_ = scene.receiver.point;
  receiver_normal_ = glm::normalize(scene.receiver.normal);
  for (const Object& o : scene.objects)
    footing_.push_back(o.position - receiver_normal_ * glm::dot(o.position - receiver_point_, receiver_normal_));
  glCreateTextures(GL_TEXTURE_2D, 1, &surface_tex_);
  glTextureStorage2D(surface_tex_, 1, GL_RGBA8, kSurface, kSurface);
  glTextureParameteri(surface_tex_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(surface_tex_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  load_system();
}

LivePanel::~LivePanel() {
  glDeleteTextures(1, &surface_tex_);
  std::error_code ec;
  std::filesystem::remove(edit_file_, ec);  // absent unless a drag edited the system
}

void LivePanel::load_system() {
  const std::string name = fis_.empty() ? FuzzyTechniqueOptions::default_system(parts_) : fis_;
  edited_.reset();
  edits_ = false;
  surface_dirty_ = true;
  try {
    edited_.emplace(is_shipped_system_name(name) ? FuzzySystem::shipped(name) : FuzzySystem::load(name));
  } catch (const InputError& e) {
    message_ = e.what();
    return;
  }
  params_ = edited_->parameters();
  param_labels_.clear();
  std::vector<FuzzySystem::Variable> vars = edited_->inputs();
  vars.push_back(edited_->output());
  for (const auto& v : vars)
    for (const auto& t : v.terms)
      for (int i = 0, n = numbers_in(t.description); i < n; ++i)
        param_labels_.push_back(fmt::format("{}.{} [{}]", v.name, t.name, i));
  if (param_labels_.size() != params_.size()) {  // a term whose text is not all parameters
    param_labels_.clear();
    for (std::size_t i = 0; i < params_.size(); ++i) param_labels_.push_back(fmt::format("p[{}]", i));
  }
}

void LivePanel::choose_system(const std::string& fis) {
  fis_ = fis;
  load_system();
  technique_dirty_ = techniques_[technique_] == "fuzzy";
}

void LivePanel::select_technique(int index) {
  if (index < 0 || index >= static_cast<int>(techniques_.size())) return;
  technique_ = index;
  technique_dirty_ = true;
}

void LivePanel::set_parts(int parts) {
  parts_ = std::clamp(parts, 1, 256);
  for (Light& l : lights_)
    if (is_area(l)) l.parts = parts_;
  lights_dirty_ = true;
  if (fis_.empty() && !edits_) load_system();  // the default system follows the part count
}

void LivePanel::on_key(int key) {
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9) {
    select_technique(key - GLFW_KEY_1);
  } else if (key == GLFW_KEY_MINUS || key == GLFW_KEY_KP_SUBTRACT) {
    int next = kPartSteps[0];
    for (int s : kPartSteps)
      if (s < parts_) next = s;
    set_parts(next);
  } else if (key == GLFW_KEY_EQUAL || key == GLFW_KEY_KP_ADD) {
    int next = parts_;
    for (int s : kPartSteps)
      if (s > parts_) {
        next = s;
        break;
      }
    set_parts(next);
  } else if (key == GLFW_KEY_S) {
    poses_.set_smoothing(!poses_.smoothing());
  } else if (key == GLFW_KEY_F) {
    // "" (the default) then each shipped system in turn.
    const auto at = std::find(shipped_.begin(), shipped_.end(), fis_);
    choose_system(fis_.empty() ? shipped_.front() : at == shipped_.end() || at + 1 == shipped_.end() ? "" : *(at + 1));
  }
}

void LivePanel::place_object(const glm::dvec3& point) {
  if (footing_.empty()) return;
  const glm::vec3 to = glm::vec3(point) - footing_[object_];
  renderer_.set_object_transform(static_cast<std::size_t>(object_), glm::translate(glm::mat4(1.0f), to));
  message_ = fmt::format("object {} placed at ({:.3f}, {:.3f}, {:.3f})", object_, point.x, point.y, point.z);
}

void LivePanel::apply() {
  if (lights_dirty_) {
    lights_dirty_ = false;
    try {
      renderer_.set_lights(lights_);
    } catch (const InputError& e) {
      message_ = e.what();
      lights_ = renderer_.scene().lights;
    }
  }
  if (technique_dirty_) {
    technique_dirty_ = false;
    Parameters opts = options_;
    if (techniques_[technique_] == "fuzzy") {
      if (edits_) opts.set("fis", edit_file_.string());
      else if (fis_.empty()) opts.erase("fis");
      else opts.set("fis", fis_);
    }
    try {
      renderer_.set_technique(techniques_[technique_], opts);
      message_.clear();
    } catch (const InputError& e) {
      message_ = e.what();
      const auto& now = renderer_.scene().render.technique;
      technique_ = static_cast<int>(std::find(techniques_.begin(), techniques_.end(), now) - techniques_.begin());
    }
  }
  if (surface_dirty_) update_surface();
}

void LivePanel::update_surface() {
  surface_dirty_ = false;
  if (!edited_) return;
  // Visibility left to right, the second input bottom to top; white = lit, black = umbra.
  std::vector<std::uint8_t> px(kSurface * kSurface * 4);
  std::vector<double> x(edited_->dimensions(), slice_);
  for (int j = 0; j < kSurface; ++j)
    for (int i = 0; i < kSurface; ++i) {
      x[0] = i / double(kSurface - 1);
      x[1] = 1.0 - j / double(kSurface - 1);
      const double s = std::clamp(edited_->evaluate(x), 0.0, 1.0);
      const auto g = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - s)));
      std::uint8_t* p = &px[(static_cast<std::size_t>(j) * kSurface + i) * 4];
      p[0] = p[1] = p[2] = g;
      p[3] = 255;
    }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(surface_tex_, 0, 0, 0, kSurface, kSurface, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
}

void LivePanel::draw_fuzzy() {
  std::string current = fis_.empty() ? "default (" + FuzzyTechniqueOptions::default_system(parts_) + ")" : fis_;
  if (edits_) current += " (edited)";
  if (ImGui::BeginCombo("system", current.c_str())) {
    if (ImGui::Selectable("default for the part count", fis_.empty())) choose_system("");
    for (const std::string& s : shipped_)
      if (ImGui::Selectable(s.c_str(), s == fis_)) choose_system(s);
    ImGui::EndCombo();
  }
  if (!edited_) return;
  const std::vector<FuzzySystem::Variable> in = edited_->inputs();
  ImGui::Text("control surface: %s ->, %s ^", in[0].name.c_str(), in.size() > 1 ? in[1].name.c_str() : "");
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(surface_tex_)), ImVec2(160, 160));
  if (edited_->dimensions() > 2 && ImGui::SliderFloat(in[2].name.c_str(), &slice_, 0.0f, 1.0f))
    surface_dirty_ = true;
  if (ImGui::TreeNode("membership functions")) {
    for (std::size_t i = 0; i < params_.size(); ++i) {
      ImGui::PushID(static_cast<int>(i));
      const double lo = -1.0, hi = 2.0;
      if (ImGui::DragScalar(param_labels_[i].c_str(), ImGuiDataType_Double, &params_[i], 0.002f, &lo, &hi, "%.3f")) {
        try {
          edited_->set_parameters(params_);
          surface_dirty_ = true;
        } catch (const InputError& e) {
          message_ = e.what();
          params_ = edited_->parameters();
        }
      }
      // The technique bakes the system into its table: once a drag ends, not at every step.
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        write_file_atomic(edit_file_, edited_->to_fll());
        edits_ = true;
        technique_dirty_ = techniques_[technique_] == "fuzzy";
      }
      ImGui::PopID();
    }
    ImGui::TreePop();
  }
}

void LivePanel::draw(double fps, const FramePose& pose, long frame) {
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(x_), 0.0f));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(width_), static_cast<float>(height_)));
  ImGui::Begin("fss live", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const RenderStats& st = renderer_.stats();
  ImGui::Text("%.1f fps   frame %ld", fps, frame);
  ImGui::Text("GPU: shadow %.2f ms  main %.2f ms  cache %.2f ms", st.gpu.shadow_ms, st.gpu.main_ms,
              st.gpu.shadow_cache_ms);
  ImGui::Text("shadow passes %llu   techniques built %llu",
              static_cast<unsigned long long>(st.shadow_passes),
              static_cast<unsigned long long>(st.technique_builds));
  ImGui::Text("meshes uploaded %llu   %d parts, %d^2 maps",
              static_cast<unsigned long long>(st.mesh_uploads), st.parts, st.shadow_map_size);
  if (pose.measured.found)
    ImGui::Text("target: %s, %d corners, %.2f px RMS", pose.state_name(), pose.measured.points, pose.measured.rms_px);
  else
    ImGui::Text("target: %s", pose.state_name());
  bool smooth = poses_.smoothing();
  if (ImGui::Checkbox("pose smoothing (s)", &smooth)) poses_.set_smoothing(smooth);

  ImGui::Separator();
  if (ImGui::BeginCombo("technique (1-5)", techniques_[technique_].c_str())) {
    for (int i = 0; i < static_cast<int>(techniques_.size()); ++i)
      if (ImGui::Selectable(techniques_[i].c_str(), i == technique_)) select_technique(i);
    ImGui::EndCombo();
  }
  int parts = parts_;
  ImGui::SliderInt("parts (-/+)", &parts, 1, 64);
  if (ImGui::IsItemDeactivatedAfterEdit() && parts != parts_) set_parts(parts);

  if (!lights_.empty()) {
    ImGui::Separator();
    Light& l = lights_[0];
    if (ImGui::DragFloat3("light centre", &l.center.x, 0.005f)) lights_dirty_ = true;
    if (l.type == Light::Type::Rect && ImGui::DragFloat2("light size", &l.size.x, 0.002f, 0.001f, 10.0f))
      lights_dirty_ = true;
    if (l.type == Light::Type::Disk && ImGui::DragFloat("light radius", &l.radius, 0.002f, 0.001f, 10.0f))
      lights_dirty_ = true;
  }
  if (!footing_.empty()) {
    ImGui::Separator();
    if (footing_.size() > 1) ImGui::SliderInt("object", &object_, 0, static_cast<int>(footing_.size()) - 1);
    ImGui::TextWrapped("Click the receiver in the picture to place object %d there.", object_);
    if (ImGui::Button("back where the scene puts it")) {
      renderer_.set_object_transform(static_cast<std::size_t>(object_), glm::mat4(1.0f));
      message_.clear();
    }
  }
  if (techniques_[technique_] == "fuzzy") {
    ImGui::Separator();
    draw_fuzzy();
  }
  if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
  ImGui::End();
}

}  // namespace fss::live
