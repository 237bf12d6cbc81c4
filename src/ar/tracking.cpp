// Target detection and camera pose: chessboard (findChessboardCorners + cornerSubPix, the SB
// detector as fallback), ArUco grid boards and ChArUco boards (OpenCV contrib 4.6), then
// solvePnP (IPPE for planar targets, refined with Levenberg-Marquardt).
#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "fss/ar/ar.h"
#include "fss/error.h"

namespace fss {
namespace {

struct DictName {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};
#define FSS_DICT(x) {#x, cv::aruco::x}
constexpr DictName kDictionaries[] = {
    FSS_DICT(DICT_4X4_50),   FSS_DICT(DICT_4X4_100),  FSS_DICT(DICT_4X4_250),
    FSS_DICT(DICT_4X4_1000), FSS_DICT(DICT_5X5_50),   FSS_DICT(DICT_5X5_100),
    FSS_DICT(DICT_5X5_250),  FSS_DICT(DICT_5X5_1000), FSS_DICT(DICT_6X6_50),
    FSS_DICT(DICT_6X6_100),  FSS_DICT(DICT_6X6_250),  FSS_DICT(DICT_6X6_1000),
    FSS_DICT(DICT_7X7_50),   FSS_DICT(DICT_7X7_100),  FSS_DICT(DICT_7X7_250),
    FSS_DICT(DICT_7X7_1000), FSS_DICT(DICT_ARUCO_ORIGINAL),
};
#undef FSS_DICT

cv::Ptr<cv::aruco::Dictionary> dictionary(const std::string& name) {
  std::string names;
  for (const auto& d : kDictionaries) {
    if (name == d.name) return cv::aruco::getPredefinedDictionary(d.id);
    names += fmt::format("{}{}", names.empty() ? "" : ", ", d.name);
  }
  throw InputError(
      fmt::format("ar.target.dictionary: unknown dictionary \"{}\", expected one of {}", name, names));
}

float marker_side(const ArTarget& t) { return t.marker > 0.0f ? t.marker : 0.7f * t.square; }
float marker_gap(const ArTarget& t) {
  return t.separation > 0.0f ? t.separation : 0.2f * marker_side(t);
}

}  // namespace

glm::dmat3 scene_from_board() {
  // Columns are the images of the board axes: board x -> scene x, board y -> scene z,
  // board z -> scene -y.
  return glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, -1, 0));
}

TargetGeometry target_geometry(const ArTarget& t) {
  TargetGeometry g;
  switch (t.type) {
    case ArTarget::Type::Chessboard:
      // The printed board has one more square than inner corners on each side.
      g.min = glm::dvec2(-t.square);
      g.max = glm::dvec2(t.cols * t.square, t.rows * t.square);
      break;
    case ArTarget::Type::Charuco:
      // Origin at the first inner corner, one square inside the board's outer edge.
      g.min = glm::dvec2(-t.square);
      g.max = glm::dvec2((t.cols - 1) * t.square, (t.rows - 1) * t.square);
      break;
    case ArTarget::Type::Aruco: {
      const double pitch = marker_side(t) + marker_gap(t);
      g.min = glm::dvec2(0.0);
      g.max = glm::dvec2((t.cols - 1) * pitch + marker_side(t), (t.rows - 1) * pitch + marker_side(t));
      break;
    }
  }
  return g;
}


void canonical_corner_order(std::vector<glm::dvec2>& c, int cols, int rows) {
  if (c.size() != static_cast<std::size_t>(cols) * rows || c.empty()) return;
  // The first corner is the one with the smaller u + v (nearer the image's top-left).
  if (c.back().x + c.back().y < c.front().x + c.front().y) std::reverse(c.begin(), c.end());
}

struct Tracker::Impl {
  ArTarget target;
  cv::Mat K, D;
  cv::Ptr<cv::aruco::Dictionary> dict;
  cv::Ptr<cv::aruco::DetectorParameters> params;
  cv::Ptr<cv::aruco::CharucoBoard> charuco;
  std::vector<cv::Point3f> charuco_points;  // by corner id, in the board frame

  // Chessboard inner corners in the board frame, row by row.
  std::vector<cv::Point3f> chessboard_points() const {
    std::vector<cv::Point3f> p;
    for (int r = 0; r < target.rows; ++r)
      for (int c = 0; c < target.cols; ++c)
        p.emplace_back(c * target.square, r * target.square, 0.0f);
    return p;
  }

  // Marker i (row-major from the top-left, id i) has its top-left corner at
  // (col * pitch, row * pitch); corners in the detector's order TL, TR, BR, BL.
  std::vector<cv::Point3f> aruco_marker_points(int id) const {
    const float L = marker_side(target), pitch = L + marker_gap(target);
    const float x = (id % target.cols) * pitch, y = (id / target.cols) * pitch;
    return {{x, y, 0}, {x + L, y, 0}, {x + L, y + L, 0}, {x, y + L, 0}};
  }

  bool detect(const cv::Mat& grey, std::vector<cv::Point3f>& obj, std::vector<cv::Point2f>& img,
              std::string& detector) const {
    switch (target.type) {
      case ArTarget::Type::Chessboard: {
        const cv::Size size(target.cols, target.rows);
        std::vector<cv::Point2f> corners;
        bool ok = cv::findChessboardCorners(
            grey, size, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (ok) {
          // The window of OpenCV's calibration sample, which made left_intrinsics.yml.
          cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
          detector = "findChessboardCorners";
        } else {
          ok = cv::findChessboardCornersSB(grey, size, corners, cv::CALIB_CB_NORMALIZE_IMAGE);
          detector = "findChessboardCornersSB";
        }
        if (!ok) return false;
        std::vector<glm::dvec2> c(corners.size());
        for (std::size_t i = 0; i < c.size(); ++i) c[i] = {corners[i].x, corners[i].y};
        // findChessboardCorners' own order is the one calibrateCamera's sample extrinsics use
        // (all 13 sample photos); only the SB fallback's order is normalised.
        if (detector == "findChessboardCornersSB")
          canonical_corner_order(c, target.cols, target.rows);
        img.resize(c.size());
        for (std::size_t i = 0; i < c.size(); ++i)
          img[i] = cv::Point2f(static_cast<float>(c[i].x), static_cast<float>(c[i].y));
        obj = chessboard_points();
        return true;
      }
      case ArTarget::Type::Aruco: {
        std::vector<std::vector<cv::Point2f>> corners, rejected;
        std::vector<int> ids;
        cv::aruco::detectMarkers(grey, dict, corners, ids, params, rejected);
        for (std::size_t i = 0; i < ids.size(); ++i) {
          if (ids[i] < 0 || ids[i] >= target.cols * target.rows) continue;
          auto p = aruco_marker_points(ids[i]);
          for (int k = 0; k < 4; ++k) {
            obj.push_back(p[k]);
            img.push_back(corners[i][k]);
          }
        }
        detector = "aruco::detectMarkers";
        return obj.size() >= 4;
      }
      case ArTarget::Type::Charuco: {
        std::vector<std::vector<cv::Point2f>> corners, rejected;
        std::vector<int> ids;
        cv::aruco::detectMarkers(grey, dict, corners, ids, params, rejected);
        if (ids.empty()) return false;
        std::vector<cv::Point2f> cc;
        std::vector<int> cid;
        cv::aruco::interpolateCornersCharuco(corners, ids, grey, charuco, cc, cid, K, D);
        for (std::size_t i = 0; i < cid.size(); ++i) {
          obj.push_back(charuco_points[static_cast<std::size_t>(cid[i])]);
          img.push_back(cc[i]);
        }
        detector = "aruco::interpolateCornersCharuco";
        return obj.size() >= 6;
      }
    }
    return false;
  }
};

Tracker::Tracker(const ArTarget& target, const Intrinsics& k) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.target = target;
  s.K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  s.D = k.distortion.empty() ? cv::Mat::zeros(1, 5, CV_64F)
                             : cv::Mat(k.distortion, true).reshape(1, 1);
  if (target.type != ArTarget::Type::Chessboard) {
    s.dict = dictionary(target.dictionary);
    s.params = cv::aruco::DetectorParameters::create();
    s.params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    const int markers = target.type == ArTarget::Type::Aruco
                            ? target.cols * target.rows
                            : (target.cols * target.rows + 1) / 2;
    if (markers > s.dict->bytesList.rows)
      throw InputError(fmt::format("ar.target: a {} x {} board needs {} markers, dictionary {} has {}",
                                   target.cols, target.rows, markers, target.dictionary,
                                   s.dict->bytesList.rows));
  }
  if (target.type == ArTarget::Type::Charuco) {
    s.charuco = cv::aruco::CharucoBoard::create(target.cols, target.rows, target.square,
                                                marker_side(target), s.dict);
    // OpenCV's own corner coordinates, re-expressed in the board frame of fss: origin at
    // corner 0, x towards corner 1, y towards corner cols-1 (the next row).
    const auto& pc = s.charuco->chessboardCorners;
    const cv::Point3f o = pc[0];
    cv::Point3f ex = pc[1] - o, ey = pc[static_cast<std::size_t>(target.cols - 1)] - o;
    ex *= 1.0f / static_cast<float>(cv::norm(ex));
    ey *= 1.0f / static_cast<float>(cv::norm(ey));
    for (const auto& p : pc) {
      cv::Point3f d = p - o;
      s.charuco_points.emplace_back(d.dot(ex), d.dot(ey), 0.0f);
    }
  }
}

Tracker::~Tracker() = default;

PoseMeasurement Tracker::track(const std::uint8_t* pixels, int width, int height, int channels) {
  Impl& s = *impl_;
  cv::Mat in(height, width, channels == 1 ? CV_8UC1 : CV_8UC3, const_cast<std::uint8_t*>(pixels));
  cv::Mat grey;
  if (channels == 1)
    grey = in;
  else
    cv::cvtColor(in, grey, cv::COLOR_BGR2GRAY);
  PoseMeasurement m;
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  if (!s.detect(grey, obj, img, m.detector)) return m;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, s.K, s.D, rvec, tvec, false, cv::SOLVEPNP_IPPE)) return m;
  cv::solvePnPRefineLM(obj, img, s.K, s.D, rvec, tvec);
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, s.K, s.D, proj);
  double sum = 0.0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f d = proj[i] - img[i];
    sum += d.dot(d);
  }
  m.found = true;
  m.rms_px = std::sqrt(sum / static_cast<double>(img.size()));
  m.points = static_cast<int>(img.size());
  for (int i = 0; i < 3; ++i) {
    m.rvec[i] = rvec.at<double>(i);
    m.tvec[i] = tvec.at<double>(i);
  }
  for (const auto& p : img) m.image_points.emplace_back(p.x, p.y);
  return m;
}

}  // namespace fss
