// Writes the small seed inputs that the repository has no file for (docs/reliability.md):
// tiny images and panoramas in every format the readers take, tiny meshes in every mesh
// format, and calibrations in YAML, XML and JSON. Each seed starts with the format byte its
// target reads first. Usage: fuzz_make_seeds OUT (makes OUT/<target>/).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;

namespace {

void put(const fs::path& file, char format, const std::string& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out.put(format);
  out << bytes;
}

std::string encode(const cv::Mat& m, const std::string& ext) {
  std::vector<unsigned char> buf;
  cv::imencode(ext, m, buf);
  return std::string(buf.begin(), buf.end());
}

const char* kCubeOff =
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n";
const char* kTetraPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
const char* kTetraObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
// One triangle, its buffer inline as base64 (three float vertices, then three uint16 indices).
const char* kTriangleGltf = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,
"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"byteLength":42,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}]})";

std::string binary_ply() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  s.push_back(3);
  const int f[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(f), sizeof f);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);  // Debian's OpenCV writes EXR only with it
  // Images: 8x6 colour and grey, in the formats read_rgb_image, read_grey_image and OpenCV take.
  cv::Mat rgb(6, 8, CV_8UC3), grey(6, 8, CV_8UC1), grey16(6, 8, CV_16UC1), hdr(6, 8, CV_32FC3);
  cv::randu(rgb, 0, 255);
  cv::randu(grey, 0, 255);
  cv::randu(grey16, 0, 65535);
  cv::randu(hdr, 0.0f, 4.0f);
  put(out / "image" / "rgb.png", 0, encode(rgb, ".png"));
  put(out / "image" / "grey.png", 0, encode(grey, ".png"));
  put(out / "image" / "grey16.png", 0, encode(grey16, ".png"));
  put(out / "image" / "rgb.jpg", 1, encode(rgb, ".jpg"));
  put(out / "image" / "rgb.bmp", 2, encode(rgb, ".bmp"));
  put(out / "image" / "rgb.hdr", 3, encode(hdr, ".hdr"));
  // Panoramas: 16x8 equirectangular, OpenEXR and Radiance.
  cv::Mat pano(8, 16, CV_32FC3);
  cv::randu(pano, 0.0f, 8.0f);
  put(out / "panorama" / "pano.exr", 0, encode(pano, ".exr"));
  put(out / "panorama" / "pano.hdr", 1, encode(pano, ".hdr"));
  // Meshes, in the order fuzz_mesh picks formats.
  put(out / "mesh" / "cube.off", 0, kCubeOff);
  put(out / "mesh" / "tetra.ply", 1, kTetraPly);
  put(out / "mesh" / "triangle-binary.ply", 1, binary_ply());
  put(out / "mesh" / "tetra.obj", 2, kTetraObj);
  put(out / "mesh" / "triangle.gltf", 3, kTriangleGltf);
  // Calibrations as cv::FileStorage writes them.
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 536.07, 0, 342.37, 0, 536.02, 235.54, 0, 0, 1);
  const cv::Mat d = (cv::Mat_<double>(1, 5) << -0.265, -0.046, 0.0018, -0.0003, 0.252);
  const char* formats[] = {".yml", ".xml", ".json"};
  for (int f = 0; f < 3; ++f) {
    cv::FileStorage fsw(std::string("calibration") + formats[f], cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fsw << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << k
        << "distortion_coefficients" << d;
    put(out / "calibration" / (std::string("calibration") + formats[f]), static_cast<char>(f), fsw.releaseAndGetString());
  }
  return 0;
}
