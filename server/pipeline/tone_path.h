// Which way a frame goes from tone map to JPEG on this machine: the fused YUV 4:2:0 kernels, or
// RGBX codes that TurboJPEG converts itself. Both give the same JPEG; the faster one is measured.
#pragma once

#include <string>
#include <string_view>

#include "base/kernel_isa.h"

namespace hdrcast {

enum class TonePath {
  measured,        // whichever measured_tone_path says
  fused_yuv,       // the tone map writes Y, Cb and Cr (the map thread converts)
  rgbx_turbojpeg,  // the tone map writes RGBX codes; TurboJPEG converts (the encoder does)
};
std::string_view to_string(TonePath p);

struct TonePathChoice {
  TonePath path = TonePath::fused_yuv;
  // Per 1920x1080 frame, from RGBE bytes, medians: the fused kernel; the RGBX kernel; and
  // TurboJPEG's RGBX to YUV 4:2:0 conversion.
  double fused_ms = 0, rgbx_ms = 0, turbojpeg_ms = 0;
  std::string why;  // one sentence with the figures
};

// Measured once per process for each instruction set (a few milliseconds, on 32 rows of the
// procedural sky, the two ways taken in turn nine times); thread-safe.
const TonePathChoice& measured_tone_path(KernelIsa isa);

}  // namespace hdrcast
