// The paths a frame takes that this machine decides by measuring them: RGBE bytes or float
// frames from decode to tone map, and fused YUV or RGBX codes that TurboJPEG converts from tone
// map to JPEG. Each pair gives the same picture; the faster is kept.
#pragma once

#include <string>
#include <string_view>

#include "base/kernel_isa.h"

namespace hdrcast {

enum class TonePath {
  measured,        // whichever measured_paths says
  fused_yuv,       // the tone map writes Y, Cb and Cr (the map thread converts)
  rgbx_turbojpeg,  // the tone map writes RGBX codes; TurboJPEG converts (the encoder does)
};
std::string_view to_string(TonePath p);

struct PathChoice {
  TonePath tone = TonePath::fused_yuv;
  bool rgbe_frames = true;
  // ms per 1920x1080 frame, the fastest of the rounds. Tone map from RGBE bytes: the fused kernel;
  // the RGBX kernel; TurboJPEG's RGBX to YUV 4:2:0 conversion.
  double fused_ms = 0, rgbx_ms = 0, turbojpeg_ms = 0;
  // The frame forms: key and tone map from RGBE bytes; RGBE to float, key and tone map from
  // float (the tone map by `tone` either way).
  double rgbe_frame_ms = 0, float_frame_ms = 0;
  std::string why;  // the figures and the choices, in a sentence
};

// Measured once per process for each instruction set (256 rows of 1920 pixels, a quarter of a
// 1080p frame, so the frames' memory traffic counts; some 30 ms with the vector kernels), or
// read from the cache of this machine class and build (pipeline/path_cache.h), where a
// measurement is stored; thread-safe.
const PathChoice& measured_paths(KernelIsa isa);

// The kernels a pipeline runs when nobody names them: on a CPU with AVX-512, whichever of
// avx512 and avx2 gives the faster key and tone map by measured_paths (avx2 only when 3 %
// faster); elsewhere the widest. Decided once per process; thread-safe.
struct KernelChoice {
  KernelIsa isa = KernelIsa::scalar;
  std::string why;  // the figures and the choice, in a sentence
};
const KernelChoice& measured_kernel_isa();
// The rule itself, for the tests: `wide` and `avx2` are the two instruction sets' measurements
// (either null: the widest, `best`).
KernelChoice choose_kernel(KernelIsa best, const PathChoice* wide, const PathChoice* avx2);

}  // namespace hdrcast
