// Whole-frame tone mapping over the row kernels, and the double-precision reference.
#include "tonemap/tone_mapper.h"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "tonemap/effects.h"

namespace hdrcast {

void Yuv420Image::resize(int w, int h) {
  width = w;
  height = h;
  y.resize(size_t(w) * size_t(h));
  u.resize(size_t(chroma_width()) * size_t(chroma_height()));
  v.resize(u.size());
}

double exposure_for(const ToneSettings& t, double adapted) {
  const double bias = std::exp2(t.exposure_bias);
  return t.mirror ? t.middle_grey / (adapted + 0.001) * bias : t.middle_grey / adapted * bias;
}

ToneKernelParams tone_kernel_params(const ToneSettings& t, double adapted, SrgbQuality quality) {
  ToneKernelParams p;
  double e = std::min(exposure_for(t, adapted), 1e30);
  // Below 2^-64 (adapted to more than about 3e18) the exposure moves into the input's scale,
  // so the float exposure keeps every bit down to 0.18 / FLT_MAX (2^-131, a subnormal).
  if (e < kInputShiftBelow) {
    p.input_scale_log2 = kInputShiftLog2;
    e = std::ldexp(e, -kInputShiftLog2);
  }
  p.exposure = float(e);
  p.white = float(t.white);
  p.mirror = t.mirror;
  p.srgb = quality;
  return p;
}

namespace {

// The RGBE decode with the input shift folded into its per-channel scale (exact: a power of two).
RgbeToFloatParams shifted_decode(const RgbeToFloatParams& d, int shift) {
  if (shift == 0) return d;
  RgbeToFloatParams s = d;
  for (int c = 0; c < 3; ++c) s.scale[c] = std::ldexp(d.scaled ? d.scale[c] : 1.0f, shift);
  s.scaled = true;
  return s;
}

// A float row times 2^shift into `to` (exact unless the product falls below 2^-126, where the
// exposure makes it black anyway).
const float* shifted_row(const float* row, int width, int shift, float* to) {
  const float f = std::ldexp(1.0f, shift);
  for (size_t i = 0; i < 3 * size_t(width); ++i) to[i] = row[i] * f;
  return to;
}

}  // namespace

void ToneMapper::to_rgbx(const FloatImage& in, const ToneKernelParams& params,
                         std::vector<uint8_t>& out, const Bloom* bloom, RowRunner* rows) {
  out.resize(in.pixel_count() * 4);
  const size_t stride = size_t(in.width) * 4;
  ToneKernelParams p = params;
  p.input_scale_log2 = 0;
  const int shift = params.input_scale_log2;
  SerialRows serial;
  const int workers = bloom || !rows ? 1 : rows->workers();
  for (int k = 0; k < workers; ++k) {  // sized before the bands run: no allocation inside
    Worker& w = worker(k);
    if (shift) w.shifted_rows.resize(3 * size_t(in.width));
    if (bloom) w.bloom_rows.resize(3 * size_t(in.width));
  }
  if (!bloom) {
    RowRunner& runner = rows ? *rows : serial;
    runner.run(in.height, 16, [&](int begin, int end, int k) {
      Worker& w = workers_[size_t(k)];
      for (int y = begin; y < end; ++y) {
        const float* row =
            shift ? shifted_row(in.row(y), in.width, shift, w.shifted_rows.data()) : in.row(y);
        kernels_.float_to_rgbx(row, out.data() + size_t(y) * stride, in.width, p);
      }
    });
    return;
  }
  Worker& w = worker(0);
  for (int y = 0; y < in.height; ++y) {
    bloom->row(y, in.height, w.bloom_rows.data(), w.blend);
    p.add = w.bloom_rows.data();
    const float* row =
        shift ? shifted_row(in.row(y), in.width, shift, w.shifted_rows.data()) : in.row(y);
    kernels_.float_to_rgbx(row, out.data() + size_t(y) * stride, in.width, p);
  }
}

void ToneMapper::to_rgbx(const RgbeImage& in, const RgbeToFloatParams& decode,
                         const ToneKernelParams& params, std::vector<uint8_t>& out,
                         RowRunner* rows) {
  out.resize(in.pixel_count() * 4);
  const size_t stride = size_t(in.width) * 4;
  ToneKernelParams p = params;
  p.input_scale_log2 = 0;
  const RgbeToFloatParams d = shifted_decode(decode, params.input_scale_log2);
  rgbx_rows(in.height, rows, [&](int y) {
    kernels_.rgbe_to_rgbx(in.row(y), out.data() + size_t(y) * stride, in.width, p, d);
  });
}

template <class Row>
void ToneMapper::rgbx_rows(int height, RowRunner* rows, Row row) {
  SerialRows serial;
  RowRunner& runner = rows ? *rows : serial;
  runner.run(height, 16, [&](int begin, int end, int) {  // bands of 16 rows, as the YUV pairs
    for (int y = begin; y < end; ++y) row(y);
  });
}

template <class Image, class RowPair>
void ToneMapper::yuv420_rows(const Image& in, Yuv420Image& out, const Bloom* bloom, RowRunner* rows,
                             bool shift_rows, RowPair pair_kernel) {
  out.resize(in.width, in.height);
  SerialRows serial;
  RowRunner& runner = rows ? *rows : serial;
  for (int k = 0; k < runner.workers(); ++k) {  // sized before the bands run: no allocation inside
    Worker& w = worker(k);
    w.scratch.resize(size_t(in.width) + 1);
    if (bloom) w.bloom_rows.resize(6 * size_t(in.width));
    if (shift_rows) w.shifted_rows.resize(6 * size_t(in.width));
  }
  const int cw = out.chroma_width();
  // Bands of 8 row pairs: small enough to share a frame evenly, large enough that claiming
  // one costs nothing beside it.
  runner.run((in.height + 1) / 2, 8, [&](int begin, int end, int k) {
    Worker& w = workers_[size_t(k)];
    const float* add[2] = {nullptr, nullptr};
    for (int pair = begin; pair < end; ++pair) {
      const int y = 2 * pair;
      const int y1 = std::min(y + 1, in.height - 1);  // an odd last row pairs with itself
      if (bloom) {
        bloom->row(y, in.height, w.bloom_rows.data(), w.blend);
        bloom->row(y1, in.height, w.bloom_rows.data() + 3 * size_t(in.width), w.blend);
        add[0] = w.bloom_rows.data();
        add[1] = w.bloom_rows.data() + 3 * size_t(in.width);
      }
      pair_kernel(in.row(y), in.row(y1), out.y.data() + size_t(y) * size_t(in.width),
                  out.y.data() + size_t(y1) * size_t(in.width),
                  out.u.data() + size_t(pair) * size_t(cw),
                  out.v.data() + size_t(pair) * size_t(cw), add, w.scratch.data(), w);
    }
  });
}

void ToneMapper::to_yuv420(const FloatImage& in, const ToneKernelParams& params, Yuv420Image& out,
                           const Bloom* bloom, RowRunner* rows) {
  const int shift = params.input_scale_log2;
  yuv420_rows(in, out, bloom, rows, shift != 0,
              [&](const float* r0, const float* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                  uint8_t* v, const float* const add[2], int32_t* scratch, Worker& w) {
                ToneKernelParams p = params;
                p.input_scale_log2 = 0;
                p.add = add[0];
                p.add_second_row = add[1];
                if (shift) {
                  float* to = w.shifted_rows.data();
                  r0 = shifted_row(r0, in.width, shift, to);
                  r1 = shifted_row(r1, in.width, shift, to + 3 * size_t(in.width));
                }
                kernels_.float_to_yuv420(r0, r1, y0, y1, u, v, in.width, p, scratch);
              });
}

void ToneMapper::to_yuv420(const RgbeImage& in, const RgbeToFloatParams& decode,
                           const ToneKernelParams& params, Yuv420Image& out, RowRunner* rows) {
  ToneKernelParams p = params;
  p.input_scale_log2 = 0;
  const RgbeToFloatParams d = shifted_decode(decode, params.input_scale_log2);
  yuv420_rows(in, out, nullptr, rows, false,
              [&](const uint8_t* r0, const uint8_t* r1, uint8_t* y0, uint8_t* y1, uint8_t* u,
                  uint8_t* v, const float* const[2], int32_t* scratch, Worker&) {
                kernels_.rgbe_to_yuv420(r0, r1, y0, y1, u, v, in.width, p, d, scratch);
              });
}

ToneMapper::Worker& ToneMapper::worker(int k) {
  if (workers_.size() <= size_t(k)) workers_.resize(size_t(k) + 1);
  return workers_[size_t(k)];
}

double mean_luma(const Yuv420Image& f) {
  // psadbw sums 16 bytes into two 64-bit lanes at a time (a plain loop widens each byte to
  // 64 bits: 1.4 % of a 1080p frame's CPU); the rest one byte at a time.
  const uint8_t* y = f.y.data();
  const size_t n = f.y.size();
  size_t i = 0;
  uint64_t sum = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16)
    acc = _mm_add_epi64(acc, _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(y + i)),
                                          _mm_setzero_si128()));
  sum =
      uint64_t(_mm_cvtsi128_si64(acc)) + uint64_t(_mm_cvtsi128_si64(_mm_unpackhi_epi64(acc, acc)));
#endif
  for (; i < n; ++i) sum += y[i];
  return n ? double(sum) / double(n) : 0.0;
}

double mean_luma_rgbx(const uint8_t* rgbx, int width, int height) {
  const size_t n = size_t(width) * size_t(height);
  uint64_t sum = 0;
  for (size_t i = 0; i < n; ++i) {  // libjpeg's Y, as the YUV planes hold it
    const uint8_t* p = rgbx + 4 * i;
    sum += (19595u * p[0] + 38470u * p[1] + 7471u * p[2] + 32768u) >> 16;
  }
  return n ? double(sum) / double(n) : 0.0;
}

void reference_tonemap_rgbx(const FloatImage& in, const ToneKernelParams& p,
                            std::vector<uint8_t>& out) {
  out.resize(in.pixel_count() * 4);
  auto code = [&](double c) {
    c = std::clamp(std::isnan(c) ? 0.0 : c, 0.0, 1.0);
    if (p.mirror) return int(std::floor(c * 255 + 0.5));
    const double v = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
    return int(std::floor(v * 255 + 0.5));
  };
  for (size_t i = 0; i < in.pixel_count(); ++i) {
    const float* px = &in.rgb[3 * i];
    double c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::isnan(px[k]) ? 0.0 : double(px[k]);
    const double exposure = std::ldexp(double(p.exposure), p.input_scale_log2);
    if (p.mirror) {
      for (double& v : c) {
        const double x = std::clamp(v * exposure, 0.0, 1e30);
        v = x / (1 + x);
      }
    } else {
      double l =
          double(p.weights[0]) * c[0] + double(p.weights[1]) * c[1] + double(p.weights[2]) * c[2];
      l = std::clamp(std::isnan(l) ? 0.0 : l, 0.0, 3.4028234663852886e38);
      const double ls = std::min(l * exposure, 1e30);
      const double w = double(p.white);
      const double ld = w > 0 ? (ls < w ? ls * (1 + ls / (w * w)) / (1 + ls) : 1.0) : ls / (1 + ls);
      const double s = l > 0 ? ld / l : 0.0;
      for (double& v : c) v = v * s;
    }
    uint8_t* o = &out[4 * i];
    for (int k = 0; k < 3; ++k) o[k] = uint8_t(code(c[k]));
    o[3] = 255;
  }
}

}  // namespace hdrcast
