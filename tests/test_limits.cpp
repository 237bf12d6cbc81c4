// Resource limits on what input may ask for (issue: hostile input): each is refused with
// InputError naming the input and the limit, before the work or the allocation it would size.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "ar/photo.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/lights.h"

namespace {

// A PNG whose header claims w x h RGB pixels, with (far too little) data after it: only the
// header is read before the limit applies.
std::string png_claiming(std::uint32_t w, std::uint32_t h) {
  auto be = [](std::uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  // libpng checks each chunk's CRC-32 (of its type and data), so the header is a valid one.
  auto crc = [](const std::string& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : bytes) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be(static_cast<std::uint32_t>(data.size())) + type + data + be(crc(type + data));
  };
  const std::string ihdr = be(w) + be(h) + std::string{8, 2, 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", std::string(16, '\0')) +
         chunk("IEND", "");
}

TEST(Limits, ImageHeaderPastTheLimitIsRefusedBeforeDecoding) {
  for (auto [w, h] : {std::pair<std::uint32_t, std::uint32_t>{20000, 100}, {16384, 16384}}) {
    const std::string bytes = png_claiming(w, h);
    try {
      fss::decode_rgb_image(bytes.data(), bytes.size(), "claims.png");
      ADD_FAILURE() << w << " x " << h << " accepted";
    } catch (const fss::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("claims.png: image of " + std::to_string(w) + " x " + std::to_string(h)),
                std::string::npos) << msg;
      EXPECT_NE(msg.find("exceeds the limit of 16384 pixels a side and 134217728 in all"),
                std::string::npos) << msg;
    }
  }
  EXPECT_NO_THROW(fss::check_image_dimensions("ok.png", 16384, 8192));  // a 16K x 8K panorama
  EXPECT_THROW(fss::check_image_dimensions("zero.png", 0, 10), fss::InputError);
}

TEST(Limits, LightPartsPastTheLimitAreRefused) {
  fss::Light l;
  l.type = fss::Light::Type::Rect;
  EXPECT_EQ(fss::split_lights({l}, fss::kMaxLightParts).size(), std::size_t(fss::kMaxLightParts));
  try {
    fss::split_lights({l}, 2000000000);
    ADD_FAILURE() << "2e9 parts accepted";
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("light parts 2000000000: expected at most 4096 per light"),
              std::string::npos) << e.what();
  }
}

}  // namespace

// What fuzz/fuzz_image.cpp found (docs/reliability.md), kept as regressions. stb_image's JPEG
// decoder indexed past its 257-entry Huffman size table when a DHT segment's 16 counts add up
// to more than 256: JPEG now goes through libjpeg-turbo, which refuses the table. OpenCV
// asserted (cv::Exception, exit 1) on a BMP header claiming 2^31 rows, and cv::imread spun in
// GDCM's DICOM reader on another file: fss ar's photos are now JPEG or PNG, read by the core.
TEST(FuzzFinds, BogusJpegHuffmanTableBadPngAndHugeBmpAreInputErrors) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("fss_fuzz_finds_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  cv::Mat img(6, 8, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<unsigned char> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", img, jpeg));
  std::size_t dht = 0;
  for (std::size_t i = 0; i + 1 < jpeg.size(); ++i)
    if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xC4) {
      dht = i;
      break;
    }
  ASSERT_GT(dht, 0u) << "no DHT segment in OpenCV's JPEG";
  for (int k = 0; k < 16; ++k) jpeg[dht + 5 + static_cast<std::size_t>(k)] = 0xFF;  // 16 x 255 codes
  auto write_bytes = [](const std::filesystem::path& f, const std::vector<unsigned char>& bytes) {
    std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                             static_cast<std::streamsize>(bytes.size()));
  };
  // `read` refuses `file` with one InputError that starts with the file and then `expect`.
  auto refused = [](const auto& read, const std::filesystem::path& file, const std::string& expect) {
    try {
      read(file);
      ADD_FAILURE() << file << " accepted";
    } catch (const fss::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(file.string() + expect, 0), 0u) << e.what();
    }
  };
  auto rgb_reader = [](const std::filesystem::path& f) { fss::read_rgb_image(f); };
  const auto bad_jpeg = dir / "huffman.jpg";
  write_bytes(bad_jpeg, jpeg);
  refused(rgb_reader, bad_jpeg, ": cannot read image (");
  // stb_image's PNG decoder passed a null pointer to memcpy on this file; libpng refuses it.
  const auto data = std::filesystem::path(FSS_SOURCE_DIR) / "tests" / "data" / "images";
  refused(rgb_reader, data / "fuzz-png-idat.png", ": cannot read image (");
  refused([](const std::filesystem::path& f) { fss::read_photo_bgr(f); }, data / "fuzz-bmp-height.bmp",
          ": cannot read image (not a PNG or JPEG image");
  // Good files still read: the same JPEG undamaged, through both readers.
  ASSERT_TRUE(cv::imencode(".jpg", img, jpeg));
  const auto good = dir / "good.jpg";
  write_bytes(good, jpeg);
  const fss::Image rgb = fss::read_rgb_image(good);
  EXPECT_EQ(rgb.width, 8);
  EXPECT_EQ(rgb.height, 6);
  EXPECT_NEAR(rgb.pixels[0], 200, 6);  // R of BGR (40, 120, 200), within JPEG's error
  EXPECT_NEAR(rgb.pixels[2], 40, 6);
  EXPECT_EQ(fss::read_photo_bgr(good).cols, 8);
  std::filesystem::remove_all(dir);
}
