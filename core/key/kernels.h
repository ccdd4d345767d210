// The inner loops of the image key as a table of kernels per instruction set; the scalar table
// is the specification. Plain pointers and counts only.
#pragma once

#include <cstdint>

#include "base/kernel_isa.h"

namespace hdrcast {

// log2(delta + L), L = w . rgb, with L's NaN and negatives taken as 0 and +Inf as FLT_MAX.
// `fast` keeps two terms of the log2 series instead of five (error about 9e-5 against 2e-7 on
// one log2; the sums take one log2 for eight samples, key/body.h, so it saves little there).
struct KeyLumParams {
  float weights[3] = {0.2126f, 0.7152f, 0.0722f};
  float delta = 1e-4f;
  bool fast = false;
};

// The same straight from RGBE bytes: L = (w' . (m + offset)) * 2^(E - 136), where w' folds
// 1 / (EXPOSURE * COLORCORR) into the weights, and E = 0 is black.
struct KeyRgbeParams {
  float weights[3] = {0.2126f, 0.7152f, 0.0722f};
  float mantissa_offset = 0.5f;
  float delta = 1e-4f;
};

struct KeyKernels {
  KernelIsa isa;
  // Sum of log2(delta + L) over `count` float RGB pixels, taking every `step`-th from rgb.
  double (*sum_log2_float)(const float* rgb, int count, int step, const KeyLumParams& p);
  // The same over RGBE pixels.
  double (*sum_log2_rgbe)(const uint8_t* rgbe, int count, int step, const KeyRgbeParams& p);
  // log2(delta + L) of each of `count` consecutive float RGB pixels into out.
  void (*log2_float)(const float* rgb, int count, const KeyLumParams& p, float* out);
};

const KeyKernels& key_kernels(KernelIsa isa);

}  // namespace hdrcast
