// Half to float, scalar and F16C (half_to_float.h).
#include "image_io/half_to_float.h"

#include <cpuid.h>
#include <immintrin.h>

#include <cstring>

namespace hdrcast {

float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu;
  uint32_t mantissa = h & 0x3ffu;
  uint32_t bits;
  if (exponent == 0 && mantissa == 0) {
    bits = sign;  // signed zero
  } else if (exponent == 0) {
    // A subnormal, mantissa * 2^-24: shift its leading one into the implicit bit.
    uint32_t e = 113;  // the float exponent of 2^-14, where the implicit bit would be
    while (!(mantissa & 0x400u)) {
      mantissa <<= 1;
      --e;
    }
    bits = sign | (e << 23) | ((mantissa & 0x3ffu) << 13);
  } else if (exponent == 31) {
    bits = sign | 0x7f800000u | (mantissa << 13);
    if (mantissa) bits |= 0x400000u;  // NaN: quiet
  } else {
    bits = sign | ((exponent + 112) << 23) | (mantissa << 13);
  }
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

void half_row_to_float_scalar(const uint16_t* in, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = half_to_float(in[i]);
}

__attribute__((target("avx,f16c"))) void half_row_to_float_f16c(const uint16_t* in, float* out,
                                                                size_t n) {
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i + 8));
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(a));
    _mm256_storeu_ps(out + i + 8, _mm256_cvtph_ps(b));
  }
  for (; i < n; ++i) out[i] = _cvtsh_ss(in[i]);
}

bool cpu_has_f16c() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  return __get_cpuid(1, &a, &b, &c, &d) && (c & bit_F16C);
}

HalfRowKernel half_row_kernel(KernelIsa isa) {
  // cpu_supports(avx2) has checked that the system saves the ymm registers.
  const bool f16c = (isa == KernelIsa::avx2 || isa == KernelIsa::avx512) &&
                    cpu_supports(KernelIsa::avx2) && cpu_has_f16c();
  return f16c ? half_row_to_float_f16c : half_row_to_float_scalar;
}

}  // namespace hdrcast
