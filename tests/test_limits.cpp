// Resource limits on what input may ask for (issue: hostile input): each is refused with
// InputError naming the input and the limit, before the work or the allocation it would size.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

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
  // stb_image does not check chunk CRCs: zeros will do.
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be(static_cast<std::uint32_t>(data.size())) + type + data + be(0);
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
