// Image containers shared by every stage: RGBE bytes and float RGB, both row-major, top row first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/frame_memory.h"

namespace hdrcast {

enum class PixelFormat { rgbe, xyze };

// Four bytes a pixel: three mantissas and the shared exponent, as stored in the file.
struct RgbeImage {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::rgbe;
  FrameBytes bytes;  // width * height * 4

  size_t pixel_count() const { return size_t(width) * size_t(height); }
  uint8_t* row(int y) { return bytes.data() + size_t(y) * size_t(width) * 4; }
  const uint8_t* row(int y) const { return bytes.data() + size_t(y) * size_t(width) * 4; }
  // Resizes without shrinking the allocation, so a reused image allocates once.
  void resize(int w, int h) {
    width = w;
    height = h;
    bytes.resize(pixel_count() * 4);
  }
};

// Three floats a pixel, linear RGB.
struct FloatImage {
  int width = 0;
  int height = 0;
  FrameFloats rgb;  // width * height * 3

  size_t pixel_count() const { return size_t(width) * size_t(height); }
  float* row(int y) { return rgb.data() + size_t(y) * size_t(width) * 3; }
  const float* row(int y) const { return rgb.data() + size_t(y) * size_t(width) * 3; }
  void resize(int w, int h) {
    width = w;
    height = h;
    rgb.resize(pixel_count() * 3);
  }
};

}  // namespace hdrcast
