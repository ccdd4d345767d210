// AreaResizer: a vertical pass (a weighted sum of the covered source rows into one float row)
// then a horizontal one per output pixel, rounded to the nearest byte.
#include "resize/area_resize.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hdrcast {

AreaAxis::AreaAxis(int n, int m) : source(n), output(m) {
  const double scale = double(n) / double(m);
  for (int i = 0; i < m; ++i) {
    const double a = double(i) * scale, b = std::min(double(i + 1) * scale, double(n));
    const int lo = int(std::floor(a));
    const int hi = std::min(n, int(std::ceil(b)));
    first.push_back(lo);
    offset.push_back(int(weights.size()));
    double sum = 0;
    const size_t start = weights.size();
    for (int j = lo; j < hi; ++j) {
      const double share = std::min(b, double(j + 1)) - std::max(a, double(j));
      if (share <= 0) continue;
      weights.push_back(float(share));
      sum += share;
    }
    for (size_t k = start; k < weights.size(); ++k) weights[k] = float(double(weights[k]) / sum);
    count.push_back(int(weights.size() - start));
  }
}

LetterBox letter_box(int w, int h, int box_w, int box_h) {
  LetterBox b;
  if (int64_t(w) * box_h <= int64_t(h) * box_w) {  // as tall as the box: bars left and right
    b.height = box_h;
    b.width = std::clamp(int(std::lround(double(w) * box_h / h)), 1, box_w);
  } else {  // as wide: bars above and below
    b.width = box_w;
    b.height = std::clamp(int(std::lround(double(h) * box_w / w)), 1, box_h);
  }
  b.x = ((box_w - b.width) / 2) & ~1;
  b.y = ((box_h - b.height) / 2) & ~1;
  return b;
}

const AreaAxis& AreaResizer::axis(std::vector<AreaAxis>& cache, int source, int output) {
  for (const AreaAxis& a : cache)
    if (a.source == source && a.output == output) return a;
  if (cache.size() >= 4) cache.erase(cache.begin());  // sizes change rarely
  cache.emplace_back(source, output);
  return cache.back();
}

void AreaResizer::resize(const uint8_t* src, int w, int h, size_t src_stride, int channels,
                         uint8_t* dst, int dw, int dh, size_t dst_stride) {
  const AreaAxis& ry = axis(rows_, h, dh);
  const AreaAxis& rx = axis(columns_, w, dw);
  const size_t row_len = size_t(w) * size_t(channels);
  accumulated_.resize(row_len);
  float* acc = accumulated_.data();
  for (int y = 0; y < dh; ++y) {
    const float* wy = ry.weights.data() + ry.offset[size_t(y)];
    const int y0 = ry.first[size_t(y)];
    std::fill(acc, acc + row_len, 0.0f);
    for (int k = 0; k < ry.count[size_t(y)]; ++k) {
      const uint8_t* row = src + size_t(y0 + k) * src_stride;
      const float weight = wy[k];
      for (size_t i = 0; i < row_len; ++i) acc[i] += weight * float(row[i]);
    }
    uint8_t* out = dst + size_t(y) * dst_stride;
    for (int x = 0; x < dw; ++x) {
      const float* wx = rx.weights.data() + rx.offset[size_t(x)];
      const float* from = acc + size_t(rx.first[size_t(x)]) * size_t(channels);
      for (int c = 0; c < channels; ++c) {
        float sum = 0;
        for (int k = 0; k < rx.count[size_t(x)]; ++k) sum += wx[k] * from[size_t(k * channels + c)];
        out[size_t(x * channels + c)] = uint8_t(std::clamp(sum + 0.5f, 0.0f, 255.0f));
      }
    }
  }
}

void AreaResizer::resize(const Yuv420Image& in, Yuv420Image& out) {
  resize(in.y.data(), in.width, in.height, size_t(in.width), 1, out.y.data(), out.width, out.height,
         size_t(out.width));
  const int cw = in.chroma_width(), ch = in.chroma_height();
  const int ow = out.chroma_width(), oh = out.chroma_height();
  resize(in.u.data(), cw, ch, size_t(cw), 1, out.u.data(), ow, oh, size_t(ow));
  resize(in.v.data(), cw, ch, size_t(cw), 1, out.v.data(), ow, oh, size_t(ow));
}

}  // namespace hdrcast
