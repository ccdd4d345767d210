// The image key (log-average luminance, Reinhard 2002 eq. 1): the double reference and the
// fast paths a scene may choose, each with its error measured by `hdrcast bench key`.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "base/image.h"
#include "base/row_runner.h"
#include "key/kernels.h"
#include "rgbe/kernels.h"

namespace hdrcast {

// Rec.709 luminance weights, as the DirectX HDR samples use.
constexpr double kLumR = 0.2126, kLumG = 0.7152, kLumB = 0.0722;

// exp(mean(log(delta + L))) over every pixel, in double. Negative and NaN luminance count as
// 0 and +Inf as FLT_MAX, so the key is always finite and positive.
double reference_key(const FloatImage& image, double delta = 1e-4);

// The largest finite luminance in the image.
double max_luminance(const FloatImage& image);

enum class KeyMethod {
  exact,  // float luminance, five-term log2 (about 2e-7), fixed-point sums (2^-24)
  fast,   // two-term log2 (about 9e-5)
  sdk64,  // the DirectX sample's 64 x 64 reduction: 3 x 3 samples a cell
};
std::string_view to_string(KeyMethod m);

struct KeyOptions {
  KeyMethod method = KeyMethod::exact;
  double delta = 1e-4;
  int subsample = 1;         // every k-th pixel in x and y
  double ignore_dark = 0;    // robust metering: fractions of samples left out at each end of
  double ignore_bright = 0;  // a log2 histogram (1/8-stop bins), so a hot pixel cannot darken
};

// Measures keys frame after frame with reused scratch buffers. Not thread-safe.
class KeyMeter {
 public:
  explicit KeyMeter(const KeyKernels& kernels) : kernels_(kernels) {}
  // `rows`, when given, shares the rows among its workers (the same key, bit for bit).
  double measure(const FloatImage& image, const KeyOptions& options, RowRunner* rows = nullptr);
  // Straight from RGBE bytes (no float frame); `decode` gives the convention and the
  // EXPOSURE / COLORCORR scaling, as the float decode would apply them. Robust metering and
  // sdk64 are float-only; here they fall back to the plain exact mean.
  double measure(const RgbeImage& image, const RgbeToFloatParams& decode, const KeyOptions& options,
                 RowRunner* rows = nullptr);

 private:
  double robust_mean_log2(double ignore_dark, double ignore_bright) const;
  template <class RowSum>
  double shared_rows_key(int height, int width, int k, RowRunner* rows, RowSum row_sum);
  const KeyKernels& kernels_;
  std::vector<float> logs_, row_;
  std::vector<uint32_t> counts_;
  std::vector<double> sums_, row_sums_;
};

}  // namespace hdrcast
