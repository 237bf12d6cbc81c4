#pragma once
// The sRGB transfer functions (IEC 61966-2-1), per channel, as the GL sRGB framebuffer and
// textures apply them. The one CPU copy for the core and every layer above it.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fss {

// Encoded sRGB value in [0, 1] -> linear light.
inline float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
inline double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Linear light (clamped to [0, 1]) -> encoded sRGB value in [0, 1].
inline float linear_to_srgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

// Linear light -> 8-bit sRGB, as the GL sRGB framebuffer stores it.
inline std::uint8_t linear_to_srgb8(float c) {
  return static_cast<std::uint8_t>(std::lround(linear_to_srgb(c) * 255.0f));
}

}  // namespace fss
