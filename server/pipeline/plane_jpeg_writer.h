// YUV 4:2:0 planes to JPEG through libjpeg's raw-data interface, pointing it at the planes' rows
// (TurboJPEG's tjCompressFromYUVPlanes copies every row when the height is not a whole number of
// 16-row MCUs, as 1080 is not). The same bytes as TurboJPEG's, which the tests check.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "base/error.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {

class PlaneJpegWriter {
 public:
  PlaneJpegWriter();
  ~PlaneJpegWriter();
  PlaneJpegWriter(const PlaneJpegWriter&) = delete;
  PlaneJpegWriter& operator=(const PlaneJpegWriter&) = delete;

  // Whether the planes of a frame this wide can be read in place: libjpeg reads each row to a
  // whole number of 8-pixel blocks (16 luma pixels an MCU), so other widths would need their
  // rows padded, which TurboJPEG does.
  static bool reads_in_place(int width) { return width > 0 && width % 16 == 0; }

  // Encodes `frame` (reads_in_place(frame.width)) into `out`, resized to the JPEG's length.
  Result<void> encode(const Yuv420Image& frame, int quality, std::vector<uint8_t>& out);

  struct Codec;  // libjpeg's state, its error handler and the output buffer (the .cpp's alone)

 private:
  std::unique_ptr<Codec> codec_;
};

}  // namespace hdrcast
