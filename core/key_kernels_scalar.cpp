// Scalar image-key kernels: the specification of every SIMD key kernel.
#include "key_kernels_internal.h"

namespace hdrcast {
namespace {

double sum_log2_float(const float* rgb, int count, int step, const KeyLumParams& p) {
  double sum = 0;
  for (int i = 0; i < count; ++i) sum += double(log2_luminance_spec(rgb + 3 * size_t(i) * size_t(step), p));
  return sum;
}

double sum_log2_rgbe(const uint8_t* rgbe, int count, int step, const KeyRgbeParams& p) {
  double sum = 0;
  for (int i = 0; i < count; ++i) sum += double(log2_rgbe_spec(rgbe + 4 * size_t(i) * size_t(step), p));
  return sum;
}

void log2_float(const float* rgb, int count, const KeyLumParams& p, float* out) {
  for (int i = 0; i < count; ++i) out[i] = log2_luminance_spec(rgb + 3 * size_t(i), p);
}

}  // namespace

const KeyKernels& key_kernels(KernelIsa isa) {
  static const KeyKernels kScalar{KernelIsa::scalar, sum_log2_float, sum_log2_rgbe, log2_float};
  switch (isa) {
    case KernelIsa::scalar: return kScalar;
    case KernelIsa::sse2: return key_sse2::kernels();
    case KernelIsa::avx2: return key_avx2::kernels();
  }
  return kScalar;
}

}  // namespace hdrcast
