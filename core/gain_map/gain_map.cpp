// make_gain_map: the boost of every pixel in double, multiplied over its block and averaged in
// stops by one logarithm, then the frame's range and the 8-bit encode; apply_gain_map: the
// decoder's side, for the tests and the error table.
#include "gain_map/gain_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "rgbe/xyz_to_rec709.h"

namespace hdrcast {

double sdr_luminance(double ls, const ToneKernelParams& tone) {
  if (!(ls > 0)) return 0;
  if (tone.white > 0) {
    const double w = tone.white;
    return ls < w ? ls * (1 + ls / (w * w)) / (1 + ls) : 1.0;
  }
  return ls / (1 + ls);
}

Result<void> check_gain_map_settings(const GainMapSettings& s) {
  auto bad = [](std::string_view field, double v, std::string_view range) -> Result<void> {
    return Error{ErrorCode::usage, fmt::format("gain map {} {} is outside {}", field, v, range)};
  };
  if (s.scale < 1 || s.scale > kMaxGainMapScale) return bad("scale", s.scale, "1 to 16");
  if (!(s.max_stops >= 1.0 / 64 && s.max_stops <= kMaxGainMapStops))
    return bad("max_stops", s.max_stops, "1/64 to 16");
  if (!(s.gamma >= 0.1 && s.gamma <= 10)) return bad("gamma", s.gamma, "0.1 to 10");
  if (!(s.offset >= 1e-6 && s.offset <= 1)) return bad("offset", s.offset, "1e-6 to 1");
  return {};
}

namespace {

// A boost (Ls + k) / (Ld + k) lies in [k / (1 + k), (1e30 + k) / k], within 2^-21 and 2^120
// for k >= 1e-6, so eight boosts multiply into a mantissa in [0.5, 1) without overflow or
// underflow: each column of a block row is multiplied row by row and folded back into
// mantissa and exponent after every eight rows and at the block row's end; then the block
// multiplies its columns' mantissas (at most 16 in [0.5, 1)) and adds their exponents.
constexpr int kBoostsPerFold = 8;
static_assert(kBoostsPerFold * 120 < 1000 && kBoostsPerFold * 21 < 1000);

// Each of count values as m * 2^e with m in [0.5, 1), e added to exponent[i] (what std::frexp
// gives, for the positive normal values here, as bit operations the compiler vectorises).
void fold(double* values, int64_t* exponent, int count) {
  constexpr uint64_t kExponentBits = uint64_t(0x7ff) << 52;
  for (int i = 0; i < count; ++i) {
    uint64_t bits;
    std::memcpy(&bits, &values[i], sizeof bits);
    exponent[i] += int64_t((bits & kExponentBits) >> 52) - 1022;
    bits = (bits & ~kExponentBits) | (uint64_t(1022) << 52);
    std::memcpy(&values[i], &bits, sizeof bits);
  }
}

// Each pixel's boost from its luminance, in place: (Ls + k) / (Ld + k) with Ld the tone
// curve's (sdr_luminance) written over one division, (Ls + k)(1 + Ls) / (Ld (1 + Ls) + k (1 +
// Ls)), so the loop has no branch and the compiler vectorises it. peak[x] keeps the largest Ls
// of each column (one maximum a lane, not a reduction, so it vectorises too).
void boosts_of_row(double* row, double* peak, int count, double exposure,
                   const ToneKernelParams& tone, double k) {
  const double w = double(tone.white);
  const bool has_white = w > 0;
  const double inv_w2 = has_white ? 1 / (w * w) : 0;
  const double white = has_white ? w : HUGE_VAL;  // no white: every Ls is below it
  const double over_white = 1 / (1 + k);          // Ld = 1 at and past the white
  for (int x = 0; x < count; ++x) {
    const double l = row[x] > 0 ? row[x] : 0;  // NaN and negatives are black, as in the kernels
    const double ls = std::min(l * exposure, 1e30);
    peak[x] = peak[x] > ls ? peak[x] : ls;
    const double one_ls = 1 + ls;
    const double curve = ls * (1 + ls * inv_w2);  // Ld (1 + Ls) below the white
    const double below = (ls + k) * one_ls / (curve + k * one_ls);
    const double past = (ls + k) * over_white;
    row[x] = ls >= white ? past : below;
  }
}

// The map from a frame given as luminance rows: luminance_row(y, out, scratch) writes the
// row's weighted luminance (before the exposure) into out[0, width). Block rows are bands of
// `rows` (each block row whole on one worker, with that worker's scratch), so the result is
// the same on any number of workers.
template <class LuminanceRow>
void make_from_rows(int width, int height, LuminanceRow&& luminance_row,
                    const ToneKernelParams& tone, const GainMapSettings& settings, RowRunner* rows,
                    GainMap& out) {
  const int s = std::clamp(settings.scale, 1, kMaxGainMapScale);
  out.width = (width + s - 1) / s;
  out.height = (height + s - 1) / s;
  const size_t blocks = size_t(out.width) * size_t(out.height);
  std::vector<double>& mantissa = out.block_mantissa;
  std::vector<int64_t>& exponent = out.block_exponent;
  mantissa.resize(blocks);
  exponent.resize(blocks);
  SerialRows serial;
  RowRunner& runner = rows ? *rows : serial;
  out.scratch.resize(size_t(runner.workers()));
  for (GainMapScratch& w : out.scratch) {
    w.row_luminance.resize(size_t(width));
    w.column_mantissa.assign(size_t(width), 1.0);
    w.column_exponent.assign(size_t(width), 0);
    w.column_peak.assign(size_t(width), 0.0);
  }
  const double exposure = double(tone.exposure) * std::ldexp(1.0, tone.input_scale_log2);
  const double k = settings.offset;
  // About 32 pixel rows a band: enough work to share, few enough bands to balance.
  runner.run(out.height, std::max(1, 32 / s), [&](int begin, int end, int worker) {
    GainMapScratch& w = out.scratch[size_t(worker)];
    double* boost = w.row_luminance.data();
    double* col_m = w.column_mantissa.data();
    int64_t* col_e = w.column_exponent.data();
    for (int by = begin; by < end; ++by) {
      const int y1 = std::min(height, by * s + s);
      for (int y = by * s; y < y1; ++y) {
        luminance_row(y, boost, w);
        boosts_of_row(boost, w.column_peak.data(), width, exposure, tone, k);
        for (int x = 0; x < width; ++x) col_m[x] *= boost[x];
        if (y == y1 - 1 || (y - by * s) % kBoostsPerFold == kBoostsPerFold - 1)
          fold(col_m, col_e, width);
      }
      const size_t first = size_t(by) * size_t(out.width);
      for (int bx = 0; bx < out.width; ++bx) {
        double m = 1;
        int64_t e = 0;
        for (int x = bx * s; x < std::min(width, bx * s + s); ++x) {
          m *= col_m[x];
          e += col_e[x];
        }
        fold(&m, &e, 1);
        mantissa[first + size_t(bx)] = m;
        exponent[first + size_t(bx)] = e;
      }
      std::fill(col_m, col_m + width, 1.0);
      std::fill(col_e, col_e + width, 0);
    }
  });
  double peak = 0;
  for (const GainMapScratch& w : out.scratch)
    for (double v : w.column_peak) peak = std::max(peak, v);
  // Each block's mean boost in stops, and the range.
  std::vector<double>& stops = mantissa;
  double lo = 1e300, hi = -1e300;
  for (int by = 0; by < out.height; ++by) {
    const int block_rows = std::min(height - by * s, s);
    for (int bx = 0; bx < out.width; ++bx) {
      const size_t b = size_t(by) * size_t(out.width) + size_t(bx);
      const int count = block_rows * std::min(width - bx * s, s);
      stops[b] = (std::log2(mantissa[b]) + double(exponent[b])) / count;
      lo = std::min(lo, stops[b]);
      hi = std::max(hi, stops[b]);
    }
  }
  if (blocks == 0) lo = hi = 0;
  GainMapMetadata& md = out.metadata;
  md.min_log2 = std::clamp(lo, -settings.max_stops, settings.max_stops);
  md.max_log2 = std::clamp(hi, md.min_log2 + 1.0 / 64, settings.max_stops + 1.0 / 64);
  md.gamma = settings.gamma;
  md.offset_sdr = md.offset_hdr = k;
  out.peak_log2 = peak > 0 ? std::log2(peak) : -1e300;
  md.capacity_min_log2 = 0;
  md.capacity_max_log2 = std::clamp(out.peak_log2, 1.0 / 64, settings.max_stops);
  out.values.resize(blocks);
  const double range = md.max_log2 - md.min_log2;
  const bool linear = md.gamma == 1;
  for (size_t b = 0; b < blocks; ++b) {
    const double g = std::clamp((stops[b] - md.min_log2) / range, 0.0, 1.0);
    out.values[b] = uint8_t(std::lround((linear ? g : std::pow(g, md.gamma)) * 255));
  }
}

void luminance_of(const float* rgb, int count, const ToneKernelParams& tone, double* out) {
  const double wr = tone.weights[0], wg = tone.weights[1], wb = tone.weights[2];
  for (int x = 0; x < count; ++x, rgb += 3)
    out[x] = wr * double(rgb[0]) + wg * double(rgb[1]) + wb * double(rgb[2]);
}

}  // namespace

void make_gain_map(const FloatImage& frame, const ToneKernelParams& tone,
                   const GainMapSettings& settings, GainMap& out, RowRunner* rows) {
  make_from_rows(
      frame.width, frame.height,
      [&](int y, double* lum, GainMapScratch&) {
        luminance_of(frame.row(y), frame.width, tone, lum);
      },
      tone, settings, rows, out);
}

void make_gain_map(const RgbeImage& frame, const RgbeToFloatParams& decode,
                   const RgbeKernels& kernels, const ToneKernelParams& tone,
                   const GainMapSettings& settings, GainMap& out, RowRunner* rows) {
  make_from_rows(
      frame.width, frame.height,
      [&](int y, double* lum, GainMapScratch& w) {
        w.row_rgb.resize(size_t(frame.width) * 3);
        float* rgb = w.row_rgb.data();
        kernels.rgbe_to_float(frame.row(y), rgb, frame.width, decode);
        if (frame.format == PixelFormat::xyze) xyz_to_rec709_in_place(rgb, size_t(frame.width));
        luminance_of(rgb, frame.width, tone, lum);
      },
      tone, settings, rows, out);
}

void apply_gain_map(const FloatImage& sdr_linear, const std::vector<uint8_t>& values, int mw,
                    int mh, const GainMapMetadata& m, double headroom_log2, FloatImage& out) {
  out.resize(sdr_linear.width, sdr_linear.height);
  const double weight = std::clamp(
      (headroom_log2 - m.capacity_min_log2) / (m.capacity_max_log2 - m.capacity_min_log2), 0.0,
      1.0);
  // The gain of each stored value, in stops, once.
  double gain[256];
  for (int v = 0; v < 256; ++v)
    gain[v] = (std::pow(v / 255.0, 1 / m.gamma) * (m.max_log2 - m.min_log2) + m.min_log2) * weight;
  const double sx = double(mw) / sdr_linear.width, sy = double(mh) / sdr_linear.height;
  for (int y = 0; y < sdr_linear.height; ++y) {
    // Bilinear, sample centres aligned: the gain map's value j sits at ((j + 0.5) / sx) pixels.
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, double(mh - 1));
    const int y0 = int(fy), y1 = std::min(y0 + 1, mh - 1);
    const double ty = fy - y0;
    const float* in = sdr_linear.row(y);
    float* o = out.row(y);
    for (int x = 0; x < sdr_linear.width; ++x) {
      const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, double(mw - 1));
      const int x0 = int(fx), x1 = std::min(x0 + 1, mw - 1);
      const double tx = fx - x0;
      auto at = [&](int yy, int xx) { return gain[values[size_t(yy) * size_t(mw) + size_t(xx)]]; };
      const double g = (at(y0, x0) * (1 - tx) + at(y0, x1) * tx) * (1 - ty) +
                       (at(y1, x0) * (1 - tx) + at(y1, x1) * tx) * ty;
      const double boost = std::exp2(g);
      for (int c = 0; c < 3; ++c)
        o[x * 3 + c] = float((double(in[x * 3 + c]) + m.offset_sdr) * boost - m.offset_hdr);
    }
  }
}

}  // namespace hdrcast
