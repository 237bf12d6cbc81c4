// A synthetic board video with known poses, for the tests and the docs: no video of a
// chessboard ships with Debian. Each frame is a printed 9x6 chessboard texture warped by the
// homography H = K [r1 r2 t] A^-1 of a known camera pose (A maps board metres to texture
// pixels) over a grey table, rendered at twice the size and averaged down (anti-aliasing).
#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ar/video_io.h"
#include "fss/ar/ar.h"
#include "fss/ar/synthetic.h"
#include "fss/error.h"
#include "fss/io.h"

namespace fss {
namespace {

constexpr int kCols = 9, kRows = 6;
constexpr double kSquare = 0.025;   // metres
constexpr int kSquarePx = 40;       // texture pixels per square
constexpr double kPxPerM = kSquarePx / kSquare;
constexpr int kW = 640, kH = 480;
constexpr double kF = 536.0, kCx = 319.5, kCy = 239.5;

// The printed board: (cols+1) x (rows+1) squares, top-left black, one white square of margin.
cv::Mat board_texture() {
  const int margin = kSquarePx;
  cv::Mat t(2 * margin + (kRows + 1) * kSquarePx, 2 * margin + (kCols + 1) * kSquarePx, CV_8UC3,
            cv::Scalar(235, 235, 235));
  for (int j = 0; j <= kRows; ++j)
    for (int i = 0; i <= kCols; ++i)
      if ((i + j) % 2 == 0)
        cv::rectangle(t, cv::Rect(margin + i * kSquarePx, margin + j * kSquarePx, kSquarePx, kSquarePx),
                      cv::Scalar(25, 25, 25), cv::FILLED);
  return t;
}

// Board metres -> texture pixel coordinates (pixel centres on integers): the first inner
// corner lies on the edge between texture pixels 2 * kSquarePx - 1 and 2 * kSquarePx.
cv::Matx33d board_to_texture() {
  const double o = 2.0 * kSquarePx - 0.5;
  return {kPxPerM, 0, o, 0, kPxPerM, o, 0, 0, 1};
}

// The camera looks at the board's centre from distance d, on the -z side (the printed face),
// image right roughly along board x, image down along board y.
void pose_at(double t, double still_until, glm::dvec3& rvec, glm::dvec3& tvec) {
  const double s = std::max(0.0, t - still_until);
  const glm::dvec3 centre((kCols - 1) * kSquare / 2, (kRows - 1) * kSquare / 2, 0.0);
  const double az = 0.35 * std::sin(2 * M_PI * s / 3.0);
  const double el = 0.45 + 0.15 * std::sin(2 * M_PI * s / 4.3);
  const double d = 0.42 + 0.06 * std::sin(2 * M_PI * s / 2.7);
  const glm::dvec3 c = centre + d * glm::dvec3(std::sin(az) * std::cos(el), -std::sin(el),
                                               -std::cos(az) * std::cos(el));
  const glm::dvec3 f = glm::normalize(centre - c);
  glm::dvec3 r = glm::dvec3(1, 0, 0);
  r = glm::normalize(r - f * glm::dot(f, r));
  const glm::dvec3 dn = glm::cross(f, r);
  cv::Matx33d R(r.x, r.y, r.z, dn.x, dn.y, dn.z, f.x, f.y, f.z);
  cv::Vec3d rv;
  cv::Rodrigues(R, rv);
  const cv::Vec3d tv = -(R * cv::Vec3d(c.x, c.y, c.z));
  rvec = {rv[0], rv[1], rv[2]};
  tvec = {tv[0], tv[1], tv[2]};
}

}  // namespace

std::string write_synthetic_board_video(const std::filesystem::path& video,
                                        const std::filesystem::path& intrinsics_out,
                                        const std::filesystem::path& truth_out,
                                        const SyntheticVideo& o) {
  if (o.frames <= 0 || !(o.fps > 0))
    throw InputError(fmt::format("synthetic video: expected frames > 0 and fps > 0, got {} and {}",
                                 o.frames, o.fps));
  const cv::Mat tex = board_texture();
  const cv::Matx33d K(kF, 0, kCx, 0, kF, kCy, 0, 0, 1);
  // At twice the size: pixel centres u2 = 2 u + 0.5.
  const cv::Matx33d S(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
  const cv::Matx33d Ainv = board_to_texture().inv();
  cv::Mat table(2 * kH, 2 * kW, CV_8UC3);
  for (int y = 0; y < table.rows; ++y)
    for (int x = 0; x < table.cols; ++x) {
      const int v = 110 + static_cast<int>(40.0 * y / table.rows) + ((x / 37 + y / 53) % 2) * 6;
      table.at<cv::Vec3b>(y, x) = cv::Vec3b(v - 10, v, v + 12);
    }

  VideoEncoder enc(video, o.fps, kW, kH);
  std::string truth = "{\n  \"frames\": [\n";
  for (int i = 0; i < o.frames; ++i) {
    glm::dvec3 rv, tv;
    pose_at(i / o.fps, o.still_frames / o.fps, rv, tv);
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(rv.x, rv.y, rv.z), R);
    const cv::Matx33d P(R(0, 0), R(0, 1), tv.x, R(1, 0), R(1, 1), tv.y, R(2, 0), R(2, 1), tv.z);
    const cv::Matx33d Hm = S * K * P * Ainv;
    cv::Mat big = table.clone();
    cv::warpPerspective(tex, big, cv::Mat(Hm), big.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
    const bool hidden = i >= o.hide_from && i < o.hide_to;
    if (hidden)  // something covers the middle of the board
      cv::circle(big, cv::Point(kW, kH), kH / 2, cv::Scalar(60, 90, 140), cv::FILLED);
    cv::Mat frame;
    cv::resize(big, frame, cv::Size(kW, kH), 0, 0, cv::INTER_AREA);
    if (o.noise > 0.0) {
      cv::Mat n(frame.size(), CV_32FC3);
      cv::RNG rng(0x5eed0000u + static_cast<unsigned>(i));
      rng.fill(n, cv::RNG::NORMAL, 0.0, o.noise);
      cv::Mat f;
      frame.convertTo(f, CV_32FC3);
      f += n;
      f.convertTo(frame, CV_8UC3);  // rounded and saturated
    }
    enc.write(frame);
    truth += fmt::format("    {{\"frame\": {}, \"visible\": {}, \"rvec\": [{:.9g}, {:.9g}, {:.9g}], "
                         "\"tvec\": [{:.9g}, {:.9g}, {:.9g}]}}{}\n",
                         i, hidden ? "false" : "true", rv.x, rv.y, rv.z, tv.x, tv.y, tv.z,
                         i + 1 < o.frames ? "," : "");
  }
  truth += "  ]\n}\n";
  enc.finish();
  if (!truth_out.empty()) write_file_atomic(truth_out, truth);
  if (!intrinsics_out.empty()) {
    std::string y = fmt::format(
        "%YAML:1.0\n---\nimage_width: {}\nimage_height: {}\nboard_width: {}\nboard_height: {}\n"
        "square_size: {}\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        "   data: [ {}, 0., {}, 0., {}, {}, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
        "   data: [ 0., 0., 0., 0., 0. ]\n",
        kW, kH, kCols, kRows, kSquare, kF, kCx, kF, kCy);
    write_file_atomic(intrinsics_out, y);
  }
  return enc.codec();
}

}  // namespace fss
