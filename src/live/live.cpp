// `fss live` (live/live.h): frames in -> tracked pose -> fss::Renderer::render() -> the photo
// compositor -> a texture blitted into the window, the panel (live/panel.h) drawn over it.
//
// The window is the image at 1:1 on the left and the panel beside it, so that the panel never
// covers the picture and a screenshot's left part is exactly the composite.
#include "live/live.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "ar/photo.h"
#include "ar/photo_compositor.h"
#include "fss/ar/ar.h"
#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/outputs/outputs.h"
#include "fss/renderer.h"
#include "live/panel.h"

namespace fss::live {
namespace {

int key_from_name(const std::string& n) {
  if (n.size() == 1 && std::isdigit(static_cast<unsigned char>(n[0]))) return GLFW_KEY_0 + (n[0] - '0');
  if (n.size() == 1 && std::isalpha(static_cast<unsigned char>(n[0])))
    return GLFW_KEY_A + (std::toupper(static_cast<unsigned char>(n[0])) - 'A');
  if (n == "minus") return GLFW_KEY_MINUS;
  if (n == "plus" || n == "equal") return GLFW_KEY_EQUAL;
  if (n == "escape") return GLFW_KEY_ESCAPE;
  if (n == "space") return GLFW_KEY_SPACE;
  if (n == "left") return GLFW_KEY_LEFT;
  if (n == "right") return GLFW_KEY_RIGHT;
  if (n == "up") return GLFW_KEY_UP;
  if (n == "down") return GLFW_KEY_DOWN;
  return GLFW_KEY_UNKNOWN;
}

// Frames from a camera device or a file. A file without --frames is paced to its own rate and
// skips frames when drawing falls behind, as a camera would; with --frames every frame is
// drawn in turn (deterministic, for tests and screenshots). A file loops at its end.
class FrameSource {
 public:
  explicit FrameSource(const LiveOptions& o) : every_frame_(o.frames > 0) {
    if (!o.image.empty()) {
      // A photo: the same frame again and again, as a camera on a tripod would give.
      name_ = o.image.string();
      first_ = read_photo_bgr(o.image);
      still_ = first_.clone();
      live_ = true;
      fps_ = 30.0;
      return;
    }
    if (!o.camera.empty()) {
      name_ = o.camera;
      const bool index = o.camera.find_first_not_of("0123456789") == std::string::npos;
      // A missing device is our one message below, not OpenCV's warning too.
      const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
      if (index) cap_.open(std::stoi(o.camera), cv::CAP_V4L2);
      else cap_.open(o.camera, cv::CAP_V4L2);
      cv::utils::logging::setLogLevel(level);
      live_ = true;
    } else {
      name_ = o.video.string();
      std::error_code ec;
      if (!std::filesystem::is_regular_file(o.video, ec))
        throw InputError(fmt::format("{}: video not found", name_));
      cap_.open(name_, cv::CAP_FFMPEG);
    }
    if (!cap_.isOpened() || !cap_.read(first_) || first_.empty())
      throw InputError(live_ ? fmt::format("--camera {}: no camera there that OpenCV (V4L2) can read", name_)
                             : fmt::format("{}: cannot decode video (not a video FFmpeg can read)", name_));
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30.0;
  }
  const std::string& name() const { return name_; }
  int width() const { return first_.cols; }
  int height() const { return first_.rows; }
  bool live() const { return live_; }
  // The next frame to draw and its time in seconds (the file's clock, or the wall clock for
  // a camera). False when a file ends and the run asked for more frames than it has.
  bool next(cv::Mat& bgr, double& t) {
    if (!first_.empty()) {
      bgr = first_;
      first_ = cv::Mat();
      start_ = std::chrono::steady_clock::now();
      t = 0.0;
      index_ = 0;
      return true;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (!still_.empty()) {
      if (!every_frame_ && wall < (index_ + 1) / fps_)  // paced like a 30 fps camera
        std::this_thread::sleep_for(std::chrono::duration<double>((index_ + 1) / fps_ - wall));
      ++index_;
      bgr = still_;
      t = every_frame_ ? index_ / fps_ : wall;
      return true;
    }
    if (live_) {
      if (!cap_.read(bgr) || bgr.empty()) throw RuntimeError(fmt::format("--camera {}: the camera stopped", name_));
      t = wall;
      return true;
    }
    long want = index_ + 1;
    if (!every_frame_) {
      // As if live: the frame the file's clock is at, waiting when ahead of it.
      const long at = static_cast<long>(wall * fps_);
      if (at < want)
        std::this_thread::sleep_for(std::chrono::duration<double>(want / fps_ - wall));
      want = std::max(want, at);
    }
    while (index_ < want) {
      if (!cap_.read(bgr) || bgr.empty()) {
        if (every_frame_) return false;
        cap_.set(cv::CAP_PROP_POS_FRAMES, 0);  // loop
        if (!cap_.read(bgr) || bgr.empty()) return false;
        start_ = std::chrono::steady_clock::now();
        loop_base_ += index_ + 1;
        index_ = 0;
        t = loop_base_ / fps_;
        return true;
      }
      ++index_;
    }
    t = (loop_base_ + index_) / fps_;
    return true;
  }

 private:
  bool every_frame_, live_ = false;
  std::string name_;
  cv::VideoCapture cap_;
  cv::Mat first_, still_;
  double fps_ = 30.0;
  long index_ = 0, loop_base_ = 0;
  std::chrono::steady_clock::time_point start_;
};

// Everything the callbacks and the loop share (the window's user pointer).
struct App {
  GLFWwindow* window = nullptr;
  LivePanel* panel = nullptr;
  int image_w = 0, image_h = 0;
  double cursor_x = 0, cursor_y = 0;
  bool click_pending = false;
  double click_x = 0, click_y = 0;
  bool quit = false;
};

App& app_of(GLFWwindow* w) { return *static_cast<App*>(glfwGetWindowUserPointer(w)); }

void on_cursor(GLFWwindow* w, double x, double y) {
  App& a = app_of(w);
  a.cursor_x = x;
  a.cursor_y = y;
}

void on_mouse_button(GLFWwindow* w, int button, int action, int) {
  App& a = app_of(w);
  if (button != GLFW_MOUSE_BUTTON_LEFT || action != GLFW_PRESS) return;
  // The panel lies beside the picture, so a press on the picture is never the panel's (asking
  // ImGui would use where it last polled the pointer, not where this press is).
  if (a.cursor_x < 0 || a.cursor_y < 0 || a.cursor_x >= a.image_w || a.cursor_y >= a.image_h) return;
  a.click_pending = true;
  a.click_x = a.cursor_x;
  a.click_y = a.cursor_y;
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  App& a = app_of(w);
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard) return;  // typing in the panel
  if (key == GLFW_KEY_ESCAPE) {
    a.quit = true;
    return;
  }
  if (a.panel) a.panel->on_key(key);
}

// Where the photo pixel (u, v) looks at on the receiver plane, in the scene frame: the pixel
// undistorted with the lens (when the window shows the photo as it is) to a ray of `camera`
// (the tracked camera the frame is drawn with), intersected with the plane. None when the ray
// runs away from the plane.
std::optional<glm::dvec3> receiver_point(const Intrinsics& k, bool photo_distorted, const Camera& camera,
                                         const Receiver& receiver, double u, double v) {
  double xn = (u - k.cx) / k.fx, yn = (v - k.cy) / k.fy;
  if (photo_distorted) {
    cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    std::vector<cv::Point2d> in{{u, v}}, out;
    cv::undistortPoints(in, out, K, cv::Mat(k.distortion, true), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    xn = out[0].x;
    yn = out[0].y;
  }
  // The renderer's own view matrix, inverted: the ray (xn, yn, 1) of OpenCV's camera frame is
  // (xn, -yn, -1) in GL's eye frame.
  glm::mat4 view, proj;
  camera_matrices(camera, 1, 1, view, proj);  // the view does not depend on the image size
  const glm::dmat4 eye_to_world = glm::inverse(glm::dmat4(view));
  const glm::dvec3 c(eye_to_world[3]);
  const glm::dvec3 d = glm::dmat3(eye_to_world) * glm::dvec3(xn, -yn, -1.0);
  const glm::dvec3 n = glm::normalize(glm::dvec3(receiver.normal));
  const double dn = glm::dot(d, n);
  if (std::abs(dn) < 1e-12) return std::nullopt;
  const double s = glm::dot(glm::dvec3(receiver.point) - c, n) / dn;
  if (!(s > 0)) return std::nullopt;
  return c + s * d;
}

// The window's back buffer as an RGB frame, top row first.
Frame read_window(int w, int h) {
  std::vector<std::uint8_t> rows(static_cast<std::size_t>(w) * h * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  Frame f;
  f.width = w;
  f.height = h;
  f.composite.resize(rows.size());
  for (int y = 0; y < h; ++y)
    std::copy_n(rows.data() + static_cast<std::size_t>(h - 1 - y) * w * 3, static_cast<std::size_t>(w) * 3,
                f.composite.data() + static_cast<std::size_t>(y) * w * 3);
  return f;
}

}  // namespace

std::vector<ScriptedEvent> read_events(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot read the events file", file.string()));
  std::vector<ScriptedEvent> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    ScriptedEvent e;
    e.line = n;
    std::string kind;
    if (!(ss >> e.frame)) {
      std::string rest;
      if (std::istringstream(line) >> rest)
        throw InputError(fmt::format("{}:{}: expected \"FRAME click X Y\" or \"FRAME key NAME\"", file.string(), n));
      continue;  // blank
    }
    if (e.frame < 0)
      throw InputError(fmt::format("{}:{}: frame {}: expected 0 or more", file.string(), n, e.frame));
    ss >> kind;
    std::string extra;
    if (kind == "click") {
      e.kind = ScriptedEvent::Kind::Click;
      if (!(ss >> e.x >> e.y) || !std::isfinite(e.x) || !std::isfinite(e.y) || (ss >> extra))
        throw InputError(fmt::format("{}:{}: expected \"{} click X Y\" with X, Y window pixels",
                                     file.string(), n, e.frame));
    } else if (kind == "key") {
      e.kind = ScriptedEvent::Kind::Key;
      std::string name;
      if (!(ss >> name) || (ss >> extra) || (e.key = key_from_name(name)) == GLFW_KEY_UNKNOWN)
        throw InputError(fmt::format("{}:{}: expected \"{} key NAME\" (a digit, a letter, minus, "
                                     "plus, escape, space, left, right, up, down)",
                                     file.string(), n, e.frame));
    } else {
      throw InputError(fmt::format("{}:{}: \"{}\": expected click or key", file.string(), n, kind));
    }
    out.push_back(e);
  }
  return out;
}

LiveResult run_live(const LiveOptions& o) {
  FrameSource source(o);
  const int W = source.width(), H = source.height();
  const ArOptions& ar = o.scene.ar;
  const Intrinsics k = ar_intrinsics(ar, W, H);
  VideoPoseTracker poses(ar, k);
  const PhotoCompositor photo(k, W, H, ar.undistort, source.name());

  glfwSetErrorCallback([](int code, const char* text) { spdlog::debug("GLFW {}: {}", code, text); });
  if (!glfwInit())
    throw RuntimeError("no display: GLFW could not initialise (run under xvfb-run on a machine without one)");
  struct GlfwEnd {
    ~GlfwEnd() { glfwTerminate(); }
  } glfw_end;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  const int panel_w = o.panel ? LivePanel::kWidth : 0;
  const int win_w = W + panel_w, win_h = std::max(H, o.panel ? LivePanel::kMinHeight : 0);
  GLFWwindow* win = glfwCreateWindow(win_w, win_h, "fss live", nullptr, nullptr);
  if (!win) throw RuntimeError("no OpenGL 4.5 core window on this display");
  struct WindowEnd {
    GLFWwindow* w;
    ~WindowEnd() { glfwDestroyWindow(w); }
  } window_end{win};
  glfwMakeContextCurrent(win);
  glfwSwapInterval(o.frames > 0 ? 0 : 1);
  spdlog::info("GL: {}", reinterpret_cast<const char*>(glGetString(GL_RENDERER)));

  Scene scene = ar_scene(o.scene, photo.camera(), photo.width(), photo.height());
  // The panel sets each light's part count; a [render] parts override would hide it.
  if (scene.render.parts) {
    for (Light& l : scene.lights) l.parts = *scene.render.parts;
    scene.render.parts.reset();
  }
  LiveResult result;
  {
    Renderer renderer(prepare_scene_with_environment(scene));
    photo.attach(renderer);

    App app;
    app.window = win;
    app.image_w = W;
    app.image_h = H;
    glfwSetWindowUserPointer(win, &app);
    // Our callbacks first: ImGui's backend installs its own over them and chains to ours.
    glfwSetCursorPosCallback(win, on_cursor);
    glfwSetMouseButtonCallback(win, on_mouse_button);
    glfwSetKeyCallback(win, on_key);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    struct ImGuiEnd {
      ~ImGuiEnd() {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
      }
    };
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(win, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    ImGuiEnd imgui_end;

    LivePanel panel(renderer, scene, poses, W, panel_w, win_h);
    app.panel = &panel;

    // The composite's texture and a framebuffer to blit it from.
    GLuint tex = 0, read_fbo = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &tex);
    glTextureStorage2D(tex, 1, GL_RGB8, W, H);
    glCreateFramebuffers(1, &read_fbo);
    glNamedFramebufferTexture(read_fbo, GL_COLOR_ATTACHMENT0, tex, 0);
    struct GlEnd {
      GLuint t, f;
      ~GlEnd() {
        glDeleteFramebuffers(1, &f);
        glDeleteTextures(1, &t);
      }
    } gl_end{tex, read_fbo};

    std::size_t next_event = 0;
    std::vector<ScriptedEvent> events = o.events;
    std::stable_sort(events.begin(), events.end(),
                     [](const ScriptedEvent& a, const ScriptedEvent& b) { return a.frame < b.frame; });
    auto t_prev = std::chrono::steady_clock::now();
    double fps = 0.0;  // smoothed over the last frames
    cv::Mat bgr;
    Frame shot;  // what the window showed last (--screenshot)
    for (long frame = 0; !glfwWindowShouldClose(win) && !app.quit; ++frame) {
      if (o.frames > 0 && frame >= o.frames) break;
      glfwPollEvents();
      // Scripted input goes through the callbacks GLFW calls (ImGui's, which chain to ours).
      for (; next_event < events.size() && events[next_event].frame <= frame; ++next_event) {
        const ScriptedEvent& e = events[next_event];
        if (e.kind == ScriptedEvent::Kind::Click) {
          GLFWcursorposfun pos = glfwSetCursorPosCallback(win, nullptr);
          glfwSetCursorPosCallback(win, pos);
          GLFWmousebuttonfun button = glfwSetMouseButtonCallback(win, nullptr);
          glfwSetMouseButtonCallback(win, button);
          if (pos) pos(win, e.x, e.y);
          if (button) {
            button(win, GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
            button(win, GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 0);
          }
        } else {
          GLFWkeyfun key = glfwSetKeyCallback(win, nullptr);
          glfwSetKeyCallback(win, key);
          if (key) {
            key(win, e.key, glfwGetKeyScancode(e.key), GLFW_PRESS, 0);
            key(win, e.key, glfwGetKeyScancode(e.key), GLFW_RELEASE, 0);
          }
        }
      }
      if (app.quit) break;
      double t = 0;
      if (!source.next(bgr, t)) break;
      if (bgr.cols != W || bgr.rows != H)
        throw InputError(fmt::format("{}: a frame is {}x{}, the first was {}x{}", source.name(),
                                     bgr.cols, bgr.rows, W, H));
      const FramePose pose = poses.next(bgr.ptr<std::uint8_t>(), W, H, 3, t, frame);
      if (pose.state == FramePose::State::Tracked) ++result.tracked;
      if (pose.state == FramePose::State::Held) ++result.held;

      if (app.click_pending) {
        app.click_pending = false;
        if (pose.state != FramePose::State::Lost && !scene.objects.empty()) {
          const bool distorted = has_distortion(k) && !ar.undistort;
          const Camera camera = ar_camera(scene.camera, photo.camera(), pose.rvec, pose.tvec);
          if (auto hit = receiver_point(k, distorted, camera, scene.receiver, app.click_x, app.click_y)) {
            panel.place_object(*hit);
            ++result.placements;
          }
        } else {
          spdlog::warn("frame {}: a click with no tracked target places nothing", frame);
        }
      }
      panel.apply();  // what the panel and keys changed since the last frame

      cv::Mat out;
      if (pose.state == FramePose::State::Lost) {
        out = photo.photo_alone(bgr);
      } else {
        renderer.set_camera(ar_camera(scene.camera, photo.camera(), pose.rvec, pose.tvec));
        photo.set_photo(renderer, bgr);
        out = photo.compose(renderer.render(), bgr);
      }
      if (!out.isContinuous()) out = out.clone();
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTextureSubImage2D(tex, 0, 0, 0, W, H, GL_BGR, GL_UNSIGNED_BYTE, out.data);  // tightly packed BGR8

      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDisable(GL_FRAMEBUFFER_SRGB);
      glViewport(0, 0, win_w, win_h);
      glClearColor(0.08f, 0.08f, 0.08f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      // Rows top first in the texture, bottom first in the window: the blit flips them.
      glBlitNamedFramebuffer(read_fbo, 0, 0, 0, W, H, 0, win_h, W, win_h - H, GL_COLOR_BUFFER_BIT,
                             GL_NEAREST);

      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - t_prev).count();
      t_prev = now;
      if (dt > 0) fps = fps == 0.0 ? 1.0 / dt : 0.9 * fps + 0.1 / dt;
      if (o.panel) {
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        panel.draw(fps, pose, frame);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      }
      glfwSetWindowTitle(win, fmt::format("fss live: {}, {} parts, {:.1f} fps", renderer.stats().technique,
                                          renderer.stats().parts, fps).c_str());
      ++result.frames;
      if (!o.screenshot.empty()) shot = read_window(win_w, win_h);
      glfwSwapBuffers(win);
    }
    if (o.frames > 0 && result.frames < o.frames && !app.quit)
      spdlog::warn("{}: ended after {} of the {} frames asked for", source.name(), result.frames, o.frames);
    if (!o.screenshot.empty() && result.frames > 0) write_composite(shot, o.screenshot);
    const RenderStats& st = renderer.stats();
    result.shadow_passes = st.shadow_passes;
    result.technique_builds = st.technique_builds;
    result.mesh_uploads = st.mesh_uploads;
    result.technique = st.technique;
    app.panel = nullptr;
    glfwSetWindowUserPointer(win, nullptr);
  }
  return result;
}

}  // namespace fss::live
