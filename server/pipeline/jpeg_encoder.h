// JPEG encoding with TurboJPEG: one handle and one output buffer reused frame after frame,
// from the tone mapper's YUV 4:2:0 planes (no RGB to YUV pass) or from RGBX.
#pragma once

#include <cstdint>
#include <vector>

#include "base/error.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {

class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  // Encodes into `out` (resized to the JPEG's length).
  Result<void> encode(const Yuv420Image& frame, int quality, std::vector<uint8_t>& out);
  // From RGBX8 rows: TurboJPEG converts to YCbCr 4:2:0 itself (the same planes as the tone
  // mapper's, so the same JPEG).
  Result<void> encode_rgbx(const uint8_t* rgbx, int width, int height, int quality,
                           std::vector<uint8_t>& out);
  // One 8-bit plane as a greyscale JPEG (a gain map).
  Result<void> encode_grey(const uint8_t* plane, int width, int height, int quality,
                           std::vector<uint8_t>& out);

 private:
  // The checks, the buffer and the copy out around one TurboJPEG call, call(size) -> 0 or -1.
  template <class Compress>
  Result<void> compress(int width, int height, std::vector<uint8_t>& out, Compress call);
  void* handle_;
  unsigned char* buffer_ = nullptr;  // TurboJPEG's, sized by tjBufSize for the frame size
  unsigned long capacity_ = 0;
  FrameBytes padded_luma_;  // odd sizes: the luma plane with its last column and row repeated
};

}  // namespace hdrcast
