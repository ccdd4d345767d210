// The image key: reference, kernel-driven exact and fast means, the SDK reduction, robust metering.
#include "key/key_meter.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace hdrcast {
namespace {

constexpr double kHistogramLowStops = -150, kHistogramBinsPerStop = 8;
constexpr int kHistogramBins = int((130 - kHistogramLowStops) * kHistogramBinsPerStop);

KeyLumParams lum_params(const KeyOptions& o) {
  KeyLumParams p;
  p.delta = float(o.delta);
  p.fast = o.method == KeyMethod::fast;
  return p;
}

}  // namespace

std::string_view to_string(KeyMethod m) {
  switch (m) {
    case KeyMethod::exact:
      return "exact";
    case KeyMethod::fast:
      return "fast";
    case KeyMethod::sdk64:
      return "sdk64";
  }
  return "?";
}

double reference_key(const FloatImage& image, double delta) {
  const size_t n = image.pixel_count();
  if (n == 0) return delta;
  double sum = 0;  // double: 2^28 terms of |log| < 100 keep about 1e-8 of the mean
  for (size_t i = 0; i < n; ++i) {
    const float* p = &image.rgb[3 * i];
    double l = kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]);
    if (!(l > 0)) l = 0;
    if (l > double(FLT_MAX)) l = double(FLT_MAX);
    sum += std::log(delta + l);
  }
  return std::exp(sum / double(n));
}

double max_luminance(const FloatImage& image) {
  double best = 0;
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    const float* p = &image.rgb[3 * i];
    const double l = kLumR * double(p[0]) + kLumG * double(p[1]) + kLumB * double(p[2]);
    if (std::isfinite(l) && l > best) best = l;
  }
  return best;
}

// Each sampled row's sum on whichever worker takes it, then added in row order: the same double,
// bit for bit, however the rows were shared.
template <class RowSum>
double KeyMeter::shared_rows_key(int height, int width, int k, RowRunner* rows, RowSum row_sum) {
  SerialRows serial;
  const int samples_x = (width + k - 1) / k, sampled = (height + k - 1) / k;
  row_sums_.resize(size_t(sampled));
  (rows ? *rows : serial).run(sampled, 16, [&](int begin, int end, int) {
    for (int r = begin; r < end; ++r) row_sums_[size_t(r)] = row_sum(r * k, samples_x);
  });
  double sum = 0;
  for (double v : row_sums_) sum += v;
  return std::exp2(sum / (double(samples_x) * double(sampled)));
}

double KeyMeter::measure(const FloatImage& image, const KeyOptions& o, RowRunner* rows) {
  if (image.pixel_count() == 0) return o.delta;
  const KeyLumParams p = lum_params(o);
  const int k = std::max(1, o.subsample);
  if (o.method == KeyMethod::sdk64) {
    // 64 x 64 cells, each the mean of a 3 x 3 grid of samples; the SDK's 16-tap chain
    // 64 -> 16 -> 4 -> 1 is the plain mean of these.
    double sum = 0;
    for (int cy = 0; cy < 64; ++cy)
      for (int cx = 0; cx < 64; ++cx)
        for (int sy = 0; sy < 3; ++sy)
          for (int sx = 0; sx < 3; ++sx) {
            const int x =
                std::min(image.width - 1, int((cx + (2 * sx + 1) / 6.0) * image.width / 64));
            const int y =
                std::min(image.height - 1, int((cy + (2 * sy + 1) / 6.0) * image.height / 64));
            float v;
            kernels_.log2_float(image.row(y) + 3 * size_t(x), 1, p,
                                &v);  // one pixel: the scalar lanes
            sum += double(v);
          }
    return std::exp2(sum / (64.0 * 64.0 * 9.0));
  }
  const bool robust = o.ignore_dark > 0 || o.ignore_bright > 0;
  if (!robust)
    return shared_rows_key(image.height, image.width, k, rows, [&](int y, int samples) {
      return kernels_.sum_log2_float(image.row(y), samples, k, p);
    });
  const int samples_x = (image.width + k - 1) / k;
  counts_.assign(kHistogramBins, 0);
  sums_.assign(kHistogramBins, 0.0);
  logs_.resize(size_t(samples_x));
  row_.resize(size_t(samples_x) * 3);
  for (int y = 0; y < image.height; y += k) {
    const float* src = image.row(y);
    if (k > 1) {  // gather every k-th pixel so the kernel reads a plain row
      for (int i = 0; i < samples_x; ++i)
        for (int c = 0; c < 3; ++c) row_[3 * size_t(i) + c] = src[3 * size_t(i) * size_t(k) + c];
      src = row_.data();
    }
    kernels_.log2_float(src, samples_x, p, logs_.data());
    for (float v : logs_) {
      const int bin = std::clamp(int((double(v) - kHistogramLowStops) * kHistogramBinsPerStop), 0,
                                 kHistogramBins - 1);
      ++counts_[size_t(bin)];
      sums_[size_t(bin)] += double(v);
    }
  }
  return std::exp2(robust_mean_log2(o.ignore_dark, o.ignore_bright));
}

double KeyMeter::robust_mean_log2(double ignore_dark, double ignore_bright) const {
  double total = 0;
  for (uint32_t c : counts_) total += c;
  // Drop `ignore_dark` of the samples from the bottom and `ignore_bright` from the top; a bin
  // cut in part gives up that part of its count and of its sum.
  std::vector<double> keep(counts_.begin(), counts_.end());
  auto trim = [&](double amount, int from, int step) {
    for (int b = from; amount > 0 && b >= 0 && b < kHistogramBins; b += step) {
      const double take = std::min(amount, keep[size_t(b)]);
      keep[size_t(b)] -= take;
      amount -= take;
    }
  };
  trim(ignore_dark * total, 0, 1);
  trim(ignore_bright * total, kHistogramBins - 1, -1);
  double n = 0, sum = 0;
  for (int b = 0; b < kHistogramBins; ++b) {
    if (counts_[size_t(b)] == 0 || keep[size_t(b)] <= 0) continue;
    n += keep[size_t(b)];
    sum += sums_[size_t(b)] * (keep[size_t(b)] / counts_[size_t(b)]);
  }
  return n > 0 ? sum / n : 0.0;
}

double KeyMeter::measure(const RgbeImage& image, const RgbeToFloatParams& decode,
                         const KeyOptions& o, RowRunner* rows) {
  if (image.pixel_count() == 0) return o.delta;
  KeyRgbeParams p;
  p.mantissa_offset = decode.mantissa_offset;
  p.delta = float(o.delta);
  // In an XYZE picture Y is the luminance itself.
  const bool xyz = image.format == PixelFormat::xyze;
  const double w[3] = {xyz ? 0.0 : kLumR, xyz ? 1.0 : kLumG, xyz ? 0.0 : kLumB};
  for (int c = 0; c < 3; ++c)
    p.weights[c] = float(w[c] * double(decode.scaled ? decode.scale[c] : 1.0f));
  const int k = std::max(1, o.subsample);
  return shared_rows_key(image.height, image.width, k, rows, [&](int y, int samples) {
    return kernels_.sum_log2_rgbe(image.row(y), samples, k, p);
  });
}

}  // namespace hdrcast
