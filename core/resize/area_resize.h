// Area-average scaling of 8-bit images, for the stream's smaller renditions and a playlist's
// letterboxed items: each output pixel is the mean of the source area it covers (partly covered
// pixels by their share), the antialiasing filter for any ratio; enlarged, each output pixel
// takes the one or two source pixels under it by their share (a box filter). Same bytes on every
// machine (no SIMD kernel to differ).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tonemap/tone_mapper.h"

namespace hdrcast {

// One axis of n source pixels onto m <= n output pixels: output i covers [i n/m, (i+1) n/m).
struct AreaAxis {
  AreaAxis() = default;
  AreaAxis(int source, int output);
  int source = 0, output = 0;
  std::vector<int> first;      // first source pixel of output i
  std::vector<int> count;      // how many source pixels it covers (partly or whole)
  std::vector<int> offset;     // where its weights start in `weights`
  std::vector<float> weights;  // shares of each covered pixel; they sum to 1 per output
};

// Where a w x h picture goes in a box_w x box_h frame: as large as fits with its aspect kept,
// centred, at even offsets (so 4:2:0 chroma lines up with its luma).
struct LetterBox {
  int x = 0, y = 0, width = 0, height = 0;
};
LetterBox letter_box(int w, int h, int box_w, int box_h);

// Keeps its weight tables and scratch row between calls (a rendition resizes every frame).
class AreaResizer {
 public:
  // `src`: w x h pixels of `channels` interleaved bytes, rows `src_stride` bytes apart; `dst`:
  // dw x dh (at least 1 x 1, smaller or larger), rows `dst_stride` bytes apart.
  void resize(const uint8_t* src, int w, int h, size_t src_stride, int channels, uint8_t* dst,
              int dw, int dh, size_t dst_stride);
  // Every plane of `in` into `out`, whose width and height the caller sets (out.resize) no
  // larger than in's.
  void resize(const Yuv420Image& in, Yuv420Image& out);

 private:
  const AreaAxis& axis(std::vector<AreaAxis>& cache, int source, int output);
  std::vector<AreaAxis> rows_, columns_;  // a few sizes: the luma's and the chroma's
  std::vector<float> accumulated_;        // one source-width row of the vertical pass
};

}  // namespace hdrcast
