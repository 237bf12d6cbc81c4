// Calibration files, default intrinsics, and the AR camera and scene made from a pose.
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "fss/ar/ar.h"
#include "fss/error.h"
#include "fss/io.h"
#include "fss/image.h"

namespace fss {

namespace {
// The calibration's values, read by cv::FileStorage from a file already checked as text.
Intrinsics read_calibration(const std::string& name) {
  cv::FileStorage fs;
  try {
    fs.open(name, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: not an OpenCV calibration file (YAML/XML/JSON): {}", name,
                                 e.err));
  }
  if (!fs.isOpened())
    throw InputError(fmt::format("{}: not an OpenCV calibration file (YAML/XML/JSON)", name));
  // A matrix node's rows and cols are checked before OpenCV allocates what they claim (a
  // fuzzed file asked for 48 GB).
  for (const char* key : {"camera_matrix", "distortion_coefficients"}) {
    const cv::FileNode n = fs[key];
    if (!n.isMap()) continue;
    const cv::FileNode rows = n["rows"], cols = n["cols"];
    const double r = rows.isInt() || rows.isReal() ? rows.real() : -1, c = cols.isInt() || cols.isReal() ? cols.real() : -1;
    if (!(r >= 1 && c >= 1 && r * c <= 16))
      throw InputError(fmt::format("{}: {}: {} x {} values; expected 3 x 3 (camera_matrix) or at most "
                                   "14 coefficients (distortion_coefficients)", name, key, r, c));
  }
  cv::Mat K, D;
  try {
    fs["camera_matrix"] >> K;
    if (!fs["distortion_coefficients"].empty()) fs["distortion_coefficients"] >> D;
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: camera_matrix: cannot read: {}", name, e.err));
  }
  if (K.empty() || K.rows != 3 || K.cols != 3)
    throw InputError(fmt::format("{}: camera_matrix: expected a 3x3 matrix{}", name,
                                 K.empty() ? ", got none" : fmt::format(", got {}x{}", K.rows, K.cols)));
  K.convertTo(K, CV_64F);
  Intrinsics k;
  k.fx = K.at<double>(0, 0);
  k.fy = K.at<double>(1, 1);
  k.cx = K.at<double>(0, 2);
  k.cy = K.at<double>(1, 2);
  // Finite as well as positive: an infinite focal length passed "> 0" and rendered nothing.
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) || !std::isfinite(k.fy))
    throw InputError(fmt::format("{}: camera_matrix: expected finite positive focal lengths, got fx {} fy {}",
                                 name, k.fx, k.fy));
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw InputError(fmt::format("{}: camera_matrix: expected a finite principal point, got cx {} cy {}",
                                 name, k.cx, k.cy));
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    D = D.reshape(1, 1);
    const int n = D.cols;
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      throw InputError(fmt::format(
          "{}: distortion_coefficients: expected 4, 5, 8, 12 or 14 numbers, got {}", name, n));
    for (int i = 0; i < n; ++i) {
      double v = D.at<double>(0, i);
      if (!std::isfinite(v))
        throw InputError(fmt::format("{}: distortion_coefficients: not finite", name));
      k.distortion.push_back(v);
    }
  }
  for (auto [key, out] : {std::pair<const char*, int*>{"image_width", &k.width}, {"image_height", &k.height}}) {
    if (fs[key].empty()) continue;
    const double v = static_cast<double>(fs[key]);
    if (!(v >= 1.0 && v <= kMaxImageSide) || v != std::floor(v))
      throw InputError(fmt::format("{}: {}: expected a whole number of pixels in [1, {}], got {}", name,
                                   key, kMaxImageSide, v));
    *out = static_cast<int>(v);
  }
  k.source = name;
  return k;
}

// cv::FileStorage's XML parser dereferences null on some malformed files (found by
// fuzz/fuzz_calibration.cpp; no check of the text keeps it safe), so the file is parsed in a
// child process: a crash or a hang there is bad input here, never a crash of fss. The child
// sends back the values, or the InputError's message, as one line of text.
Intrinsics read_calibration_isolated(const std::string& name) {
  int fds[2];
  if (::pipe(fds) != 0) throw RuntimeError(fmt::format("{}: cannot read: pipe failed", name));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw RuntimeError(fmt::format("{}: cannot read: fork failed", name));
  }
  if (pid == 0) {
    // The parent's interrupt handler removes the parent's temporaries; the child has none.
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
    ::close(fds[0]);
    // Whatever OpenCV throws is the file's fault too: it asserts on some shapes of a
    // valid-looking file (a root that is not a map) and its string handling throws
    // std::length_error on others (both found by fuzz/fuzz_calibration.cpp).
    const std::string usable = name + ": not a usable OpenCV calibration file (YAML/XML/JSON): ";
    std::string out;
    try {
      const Intrinsics k = read_calibration(name);
      out = fmt::format("ok {:.17g} {:.17g} {:.17g} {:.17g} {} {} {}", k.fx, k.fy, k.cx, k.cy, k.width,
                        k.height, k.distortion.size());
      for (double d : k.distortion) out += fmt::format(" {:.17g}", d);
    } catch (const InputError& e) {
      out = std::string("error ") + e.what();
    } catch (const cv::Exception& e) {
      out = "error " + usable + e.err;
    } catch (const std::exception& e) {
      out = "error " + usable + e.what();
    }
    for (std::size_t done = 0; done < out.size();) {
      const ssize_t n = ::write(fds[1], out.data() + done, out.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  // A calibration parses in milliseconds; 10 s means OpenCV is stuck.
  std::string reply;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fds[0], POLLIN, 0};
    const int r = left.count() > 0 ? ::poll(&p, 1, static_cast<int>(left.count())) : 0;
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out)
    throw InputError(fmt::format("{}: OpenCV's calibration reader did not finish within 10 s; expected "
                                 "an OpenCV calibration file (YAML/XML/JSON)", name));
  if (WIFSIGNALED(status) || reply.empty())
    throw InputError(fmt::format("{}: OpenCV's calibration reader failed on this file{}; expected an "
                                 "OpenCV calibration file (YAML/XML/JSON)", name,
                                 WIFSIGNALED(status) ? fmt::format(" (signal {})", WTERMSIG(status)) : ""));
  if (reply.rfind("error ", 0) == 0) throw InputError(reply.substr(6));
  std::istringstream in(reply);
  std::string word;
  Intrinsics k;
  std::size_t n = 0;
  in >> word >> k.fx >> k.fy >> k.cx >> k.cy >> k.width >> k.height >> n;
  for (std::size_t i = 0; i < n && i < 16; ++i) {
    double d = 0;
    in >> d;
    k.distortion.push_back(d);
  }
  if (word != "ok" || !in) throw RuntimeError(fmt::format("{}: cannot read: garbled reply from the reader", name));
  k.source = name;
  return k;
}

}  // namespace

Intrinsics load_intrinsics(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(fmt::format("{}: calibration file not found", name));
  // cv::FileStorage's parsers dereference null on some malformed text (an XML file with NUL
  // bytes crashed it, found by fuzz/fuzz_calibration.cpp): a calibration is a small text
  // file, so anything else is refused before OpenCV reads it.
  {
    constexpr std::uintmax_t kMaxCalibrationBytes = 1 << 20;
    const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
    if (ec || bytes > kMaxCalibrationBytes)
      throw InputError(fmt::format("{}: {} bytes; a calibration file is text of at most {} bytes", name,
                                   ec ? 0 : bytes, kMaxCalibrationBytes));
    const std::string text = read_text_file(file);
    for (std::size_t i = 0; i < text.size(); ++i) {
      const auto c = static_cast<unsigned char>(text[i]);
      if ((c < 0x20 && c != '\n' && c != '\r' && c != '\t') || c == 0x7F)
        throw InputError(fmt::format("{}: byte {} is control character 0x{:02x}; expected a text "
                                     "calibration file (YAML/XML/JSON)", name, i, c));
    }
  }
  return read_calibration_isolated(name);
}

Intrinsics default_intrinsics(int width, int height) {
  Intrinsics k;
  k.fx = k.fy = std::max(width, height);
  k.cx = (width - 1) * 0.5;
  k.cy = (height - 1) * 0.5;
  k.width = width;
  k.height = height;
  k.source = "default";
  return k;
}

Intrinsics fit_intrinsics(const Intrinsics& k, int width, int height) {
  if (k.width <= 0 || k.height <= 0 || (k.width == width && k.height == height)) return k;
  const double sx = static_cast<double>(width) / k.width;
  const double sy = static_cast<double>(height) / k.height;
  if (std::abs(sx - sy) > 1e-3 * std::max(sx, sy))
    throw InputError(fmt::format(
        "{}: calibrated for {}x{}, the image is {}x{}: a different aspect ratio cannot be scaled",
        k.source, k.width, k.height, width, height));
  Intrinsics s = k;
  // Pixel centres: u' + 0.5 = s (u + 0.5).
  s.fx *= sx;
  s.fy *= sy;
  s.cx = (k.cx + 0.5) * sx - 0.5;
  s.cy = (k.cy + 0.5) * sy - 0.5;
  s.width = width;
  s.height = height;
  return s;
}

Camera ar_camera(const Camera& base, const Intrinsics& k, const glm::dvec3& rvec,
                 const glm::dvec3& tvec) {
  // camera = R_board * board = R_board * scene_from_board^T * scene.
  cv::Mat Rb;
  cv::Rodrigues(cv::Vec3d(rvec.x, rvec.y, rvec.z), Rb);
  glm::dmat3 rb;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rb[c][r] = Rb.at<double>(r, c);
  const glm::dmat3 rs = rb * glm::transpose(scene_from_board());
  cv::Mat Rs(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rs.at<double>(r, c) = rs[c][r];
  cv::Vec3d rv;
  cv::Rodrigues(Rs, rv);
  Camera cam = base;
  cam.intrinsics = glm::vec4(k.fx, k.fy, k.cx, k.cy);
  cam.rvec = glm::vec3(rv[0], rv[1], rv[2]);
  cam.tvec = glm::vec3(tvec);
  return cam;
}

Scene ar_scene(const Scene& scene, const Intrinsics& k, int width, int height) {
  Scene s = scene;
  s.render.width = width;
  s.render.height = height;
  if (!s.render.msaa_set) s.render.msaa = kArMsaa;
  s.background.image.clear();  // the photo comes per frame (Renderer::set_background)
  s.camera = ar_camera(scene.camera, k, glm::dvec3(0.0), glm::dvec3(0.0, 0.0, 1.0));
  const TargetGeometry g = target_geometry(scene.ar.target);
  const double m = scene.ar.margin;
  const glm::dvec2 lo = g.min - m, hi = g.max + m;
  const glm::dvec2 mid = 0.5 * (lo + hi);
  s.receiver.point = glm::vec3(scene_from_board() * glm::dvec3(mid, 0.0));
  s.receiver.normal = glm::vec3(0.0f, 1.0f, 0.0f);
  // The receiver's rectangle spans size.x along scene x and size.y along scene z.
  s.receiver.size = glm::vec2(hi - lo);
  s.receiver.fade = std::min(scene.ar.fade, 0.5f * std::min(s.receiver.size.x, s.receiver.size.y));
  return s;
}

}  // namespace fss
