// Times the two tone-map-to-JPEG paths on a strip of sky and keeps the faster, once per ISA.
#include "pipeline/tone_path.h"

#include <fmt/format.h>
#include <turbojpeg.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <vector>

#include "generate/procedural_sky.h"
#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TonePathChoice measure(KernelIsa isa) {
  constexpr int kWidth = 1920, kRows = 32, kRuns = 9;
  FloatImage sky;
  SkyParams sp;
  sp.sun_elevation_deg = 30;
  render_sky(sp, kWidth, kRows, sky);
  RgbeImage strip;
  encode_rgbe_image(sky, strip);
  const RgbeToFloatParams decode = rgbe_float_params(RgbeHeader{}, {});
  ToneMapper mapper(tone_kernels(isa));
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.18);
  Yuv420Image yuv;
  yuv.resize(kWidth, kRows);
  std::vector<uint8_t> rgbx;
  tjhandle tj = tjInitCompress();
  unsigned char* planes[3] = {yuv.y.data(), yuv.u.data(), yuv.v.data()};
  int strides[3] = {kWidth, yuv.chroma_width(), yuv.chroma_width()};
  using clock = std::chrono::steady_clock;
  const auto ms = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  std::vector<double> fused, to_rgbx, convert;
  for (int i = 0; i <= kRuns; ++i) {  // the first round warms the buffers and is not kept
    const auto t0 = clock::now();
    mapper.to_yuv420(strip, decode, p, yuv);
    const auto t1 = clock::now();
    mapper.to_rgbx(strip, decode, p, rgbx);
    const auto t2 = clock::now();
    if (tj)
      (void)tjEncodeYUVPlanes(tj, rgbx.data(), kWidth, kWidth * 4, kRows, TJPF_RGBX, planes,
                              strides, TJSAMP_420, 0);
    const auto t3 = clock::now();
    if (i == 0) continue;
    fused.push_back(ms(t0, t1));
    to_rgbx.push_back(ms(t1, t2));
    convert.push_back(ms(t2, t3));
  }
  if (tj) tjDestroy(tj);
  const double scale = 1080.0 / kRows;  // per 1080p frame
  TonePathChoice c;
  c.fused_ms = median(fused) * scale;
  c.rgbx_ms = median(to_rgbx) * scale;
  c.turbojpeg_ms = median(convert) * scale;
  const double split = c.rgbx_ms + c.turbojpeg_ms;
  c.path = tj && split < c.fused_ms ? TonePath::rgbx_turbojpeg : TonePath::fused_yuv;
  c.why = fmt::format(
      "{} kernels, per 1080p frame: fused YUV {:.2f} ms against RGBX {:.2f} ms + TurboJPEG's "
      "conversion {:.2f} ms = {:.2f} ms, so {}",
      to_string(isa), c.fused_ms, c.rgbx_ms, c.turbojpeg_ms, split, to_string(c.path));
  return c;
}

}  // namespace

std::string_view to_string(TonePath p) {
  switch (p) {
    case TonePath::measured:
      return "measured";
    case TonePath::fused_yuv:
      return "fused-yuv";
    case TonePath::rgbx_turbojpeg:
      return "rgbx-turbojpeg";
  }
  return "?";
}

const TonePathChoice& measured_tone_path(KernelIsa isa) {
  static std::mutex mutex;
  static std::map<KernelIsa, TonePathChoice> choices;
  std::lock_guard lock(mutex);
  auto it = choices.find(isa);
  if (it == choices.end()) it = choices.emplace(isa, measure(isa)).first;
  return it->second;
}

}  // namespace hdrcast
