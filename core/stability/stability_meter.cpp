// The per-frame stability measures: display histogram, sample grid, and the meters they feed.
#include "stability/stability_meter.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

namespace hdrcast {

namespace {

constexpr double kDisplayGamma = 2.2;

// libjpeg's Y of 8-bit RGB, as the YUV planes hold it.
inline int luma_of(const uint8_t* p) {
  return (19595 * p[0] + 38470 * p[1] + 7471 * p[2] + 32768) >> 16;
}

// Code 0 counts as half a code: log(0) has no value, and a fixed floor keeps a nearly black
// frame's mean steady (the reference's "smallest code present" jumps from frame to frame
// as single pixels light up, and that jitter would read as flicker).
constexpr double kBlackCode = 0.5;

double display_code(int code) {
  return code > 0 ? double(code) : kBlackCode;
}

double log2_display(int code) {
  return kDisplayGamma * std::log2(display_code(code) / 255.0);
}

double input_luminance(const SourceFrame& in, int x, int y, const float w[3]) {
  if (in.rgb) {
    const float* p = in.rgb->row(y) + 3 * size_t(x);
    return std::max(0.0, double(w[0]) * double(p[0]) + double(w[1]) * double(p[1]) +
                             double(w[2]) * double(p[2]));
  }
  const uint8_t* p = in.rgbe->row(y) + 4 * size_t(x);
  if (p[3] == 0) return 0;
  // 2^(E - 136) as a double's bits (E >= 1: a normal double).
  const double f = std::bit_cast<double>(uint64_t(int64_t(p[3]) - kRgbeExponentBias + 1023) << 52);
  double l = 0;
  for (int c = 0; c < 3; ++c)
    l += double(w[c]) * (double(p[c]) + double(in.decode.mantissa_offset)) *
         (in.decode.scaled ? double(in.decode.scale[c]) : 1.0);
  return l * f;
}

}  // namespace

double mean_log2_display(const DisplayFrame& f) {
  return display_means(f).mean_log2;
}

DisplayMeans display_means(const DisplayFrame& f) {
  const size_t n = size_t(f.width) * size_t(f.height);
  if (n == 0) return {};
  // Eight histograms of 32-bit counts (a frame has fewer than 2^32 pixels), eight codes a load,
  // so runs of one code (smooth pictures have long ones) do not wait on one counter.
  std::array<std::array<uint32_t, 256>, 8> h{};
  size_t i = 0;
  if (f.y) {
    for (; i + 8 <= n; i += 8) {
      uint64_t v;
      std::memcpy(&v, f.y + i, 8);
      for (int k = 0; k < 8; ++k) ++h[size_t(k)][(v >> (8 * k)) & 0xff];
    }
    for (; i < n; ++i) ++h[0][f.y[i]];
  } else {
    for (; i < n; ++i) ++h[i & 7][size_t(luma_of(f.rgbx + 4 * i))];
  }
  std::array<int64_t, 256> total{};
  for (int k = 0; k < 8; ++k)
    for (int c = 0; c < 256; ++c) total[size_t(c)] += h[size_t(k)][size_t(c)];
  double sum = double(total[0]) * log2_display(0);
  uint64_t codes = 0;
  for (int c = 1; c < 256; ++c) {
    sum += double(total[size_t(c)]) * log2_display(c);
    codes += uint64_t(total[size_t(c)]) * uint64_t(c);
  }
  return {double(codes) / double(n), sum / double(n)};
}

StabilityMeter::StabilityMeter(double delta, const float weights[3], int grid_columns)
    : delta_(delta),
      weights_{weights[0], weights[1], weights[2]},
      grid_columns_(std::max(1, grid_columns)) {}

void StabilityMeter::sample(const SourceFrame& in, const DisplayFrame& out) {
  step_ = std::max(1, (out.width + grid_columns_ - 1) / grid_columns_);
  const int cols = (out.width + step_ - 1) / step_, rows = (out.height + step_ - 1) / step_;
  const size_t n = size_t(cols) * size_t(rows);
  in_log10_.resize(n);
  out_log10_.resize(n);
  out_root_.resize(n);
  codes_.resize(n);
  in_signal_.resize(n);
  size_t i = 0;
  for (int gy = 0; gy < rows; ++gy)
    for (int gx = 0; gx < cols; ++gx, ++i) {
      // The centre of the grid cell, inside the frame.
      const int x = std::min(out.width - 1, gx * step_ + step_ / 2);
      const int y = std::min(out.height - 1, gy * step_ + step_ / 2);
      const double l = input_luminance(in, x, y, weights_);
      in_log10_[i] = std::log10(float(l + delta_));
      in_signal_[i] = l >= delta_;
      const size_t at = size_t(y) * size_t(out.width) + size_t(x);
      codes_[i] = out.y ? out.y[at] : uint8_t(luma_of(out.rgbx + 4 * at));
    }
  // log10 T and sqrt T by code.
  std::array<float, 256> log10_t, root_t;
  for (int c = 0; c < 256; ++c) {
    const double t = std::pow(display_code(c) / 255.0, kDisplayGamma);
    log10_t[size_t(c)] = float(std::log10(t));
    root_t[size_t(c)] = float(std::sqrt(t));
  }
  for (i = 0; i < n; ++i) {
    out_log10_[i] = log10_t[codes_[i]];
    out_root_[i] = root_t[codes_[i]];
  }
}

StabilityRow StabilityMeter::add(double in_log2_mean, double key, const SourceFrame& in,
                                 const DisplayFrame& out) {
  StabilityRow row;
  const DisplayMeans means = display_means(out);
  row.out_mean = means.mean_code;
  row.out_log2_mean = means.mean_log2;
  const double key_log2 = key > 0 ? std::log2(key) : std::log2(delta_);
  const double out_log10 = row.out_log2_mean * std::log10(2.0);
  brightness_.add(in_log2_mean, row.out_log2_mean);
  row.incoherence = global_.add(in_log2_mean * std::log10(2.0), out_log10);
  row.key_incoherence = key_global_.add(key_log2 * std::log10(2.0), out_log10);
  sample(in, out);
  row.local_incoherence = local_.add(in_log10_.data(), in_signal_.data(), out_log10_.data(),
                                     out_root_.data(), out_root_.size());
  return row;
}

}  // namespace hdrcast
