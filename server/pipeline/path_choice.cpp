// Times each path pair on a strip of pixels, the two taken in turn, and keeps the faster of each.
#include "pipeline/path_choice.h"

#include <fmt/format.h>
#include <turbojpeg.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <map>
#include <mutex>
#include <vector>

#include "exposure/exposure_controller.h"
#include "pipeline/path_cache.h"
#include "rgbe/decoder.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

constexpr int kWidth = 1920, kRows = 256, kRuns = 7;
// The other path of a pair is taken only when it is this much faster than the first: within
// the noise of a shared machine the choice would flip from run to run, and the first paths'
// output is the reference (the fused planes are padded as every plane is; RGBE frames keep
// values below 2^-126 as 0, float frames as they are).
constexpr double kMargin = 0.97;

// The fastest ms of each step over kRuns rounds (one more first, untimed, warms the buffers),
// the steps of a round taken in turn so drift of the machine's speed falls on all alike. The
// steps do the same work every time, so other load on the machine can only add to a round:
// the fastest is the one least disturbed. (Medians let a busy moment decide, and the choice
// is cached for every later process.)
template <size_t N, class Step>
std::array<double, N> time_steps(Step step) {
  using clock = std::chrono::steady_clock;
  std::array<std::vector<double>, N> t;
  for (int round = 0; round <= kRuns; ++round)
    for (size_t i = 0; i < N; ++i) {
      const auto t0 = clock::now();
      step(i);
      const double ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
      if (round > 0) t[i].push_back(ms);
    }
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i)
    out[i] = *std::min_element(t[i].begin(), t[i].end()) * (1080.0 / kRows);  // per 1080p frame
  return out;
}

// A strip of RGBE pixels over some 16 stops around 1, from a fixed pseudo-random sequence:
// made in a millisecond (the kernels' time hardly depends on the values).
RgbeImage test_strip() {
  RgbeImage strip;
  strip.resize(kWidth, kRows);
  uint32_t x = 12345;
  for (size_t i = 0; i < strip.pixel_count(); ++i) {
    x = x * 1664525u + 1013904223u;
    uint8_t* p = &strip.bytes[4 * i];
    p[0] = uint8_t(128 + ((x >> 8) & 127));
    p[1] = uint8_t(64 + ((x >> 15) & 191));
    p[2] = uint8_t((x >> 22) & 255);
    p[3] = uint8_t(121 + ((x >> 27) & 15));
  }
  return strip;
}

PathChoice measure(KernelIsa isa) {
  const RgbeImage strip = test_strip();
  const RgbeToFloatParams decode = rgbe_float_params(RgbeHeader{}, {});
  ToneMapper mapper(tone_kernels(isa));
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.18);
  Yuv420Image yuv;
  yuv.resize(kWidth, kRows);
  std::vector<uint8_t> rgbx;
  FloatImage floats;
  tjhandle tj = tjInitCompress();
  unsigned char* planes[3] = {yuv.y.data(), yuv.u.data(), yuv.v.data()};
  int strides[3] = {kWidth, yuv.chroma_width(), yuv.chroma_width()};
  PathChoice c;
  // From tone map to JPEG.
  const auto tone = time_steps<3>([&](size_t i) {
    if (i == 0) mapper.to_yuv420(strip, decode, p, yuv);
    if (i == 1) mapper.to_rgbx(strip, decode, p, rgbx);
    if (i == 2 && tj)
      (void)tjEncodeYUVPlanes(tj, rgbx.data(), kWidth, kWidth * 4, kRows, TJPF_RGBX, planes,
                              strides, TJSAMP_420, 0);
  });
  if (tj) tjDestroy(tj);
  c.fused_ms = tone[0];
  c.rgbx_ms = tone[1];
  c.turbojpeg_ms = tone[2];
  const double split = c.rgbx_ms + c.turbojpeg_ms;
  c.tone = tj && split < kMargin * c.fused_ms ? TonePath::rgbx_turbojpeg : TonePath::fused_yuv;
  // The frame forms, each with the key and the tone map by the path just chosen.
  ExposureController controller(key_kernels(isa));
  const Scene scene;
  const bool fused = c.tone == TonePath::fused_yuv;
  const auto forms = time_steps<2>([&](size_t i) {
    if (i == 0) {
      (void)controller.advance(strip, decode, 1.0 / 30, scene);
      if (fused)
        mapper.to_yuv420(strip, decode, p, yuv);
      else
        mapper.to_rgbx(strip, decode, p, rgbx);
    } else {
      rgbe_image_to_float(strip, decode, rgbe_kernels(isa), floats);
      (void)controller.advance(floats, 1.0 / 30, scene);
      if (fused)
        mapper.to_yuv420(floats, p, yuv);
      else
        mapper.to_rgbx(floats, p, rgbx);
    }
  });
  c.rgbe_frame_ms = forms[0];
  c.float_frame_ms = forms[1];
  c.rgbe_frames = !(c.float_frame_ms < kMargin * c.rgbe_frame_ms);
  c.why = fmt::format(
      "{} kernels, per 1080p frame: tone map to fused YUV {:.2f} ms against RGBX {:.2f} ms + "
      "TurboJPEG's conversion {:.2f} ms = {:.2f} ms, so {}; key and tone map from RGBE bytes "
      "{:.2f} ms against float frames (conversion included) {:.2f} ms, so {} frames (the "
      "second of each pair only when 3 % faster)",
      to_string(isa), c.fused_ms, c.rgbx_ms, c.turbojpeg_ms, split, to_string(c.tone),
      c.rgbe_frame_ms, c.float_frame_ms, c.rgbe_frames ? "RGBE" : "float");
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

namespace {

// The cached choice for this machine class and build, else a new measurement, stored.
PathChoice cached_or_measured(KernelIsa isa) {
  const auto dir = path_cache_dir();
  const std::string key = machine_class_key(isa);
  if (dir)
    if (auto c = load_cached_paths(*dir, key)) return *c;
  PathChoice c = measure(isa);
  if (dir) (void)store_cached_paths(*dir, key, c);
  return c;
}

}  // namespace

const PathChoice& measured_paths(KernelIsa isa) {
  static std::mutex mutex;
  static std::map<KernelIsa, PathChoice> choices;
  std::lock_guard lock(mutex);
  auto it = choices.find(isa);
  if (it == choices.end()) it = choices.emplace(isa, cached_or_measured(isa)).first;
  return it->second;
}

KernelChoice choose_kernel(KernelIsa best, const PathChoice* wide, const PathChoice* avx2) {
  if (best != KernelIsa::avx512 || !wide || !avx2)
    return {best, fmt::format("{}: the widest kernels this CPU runs", to_string(best))};
  const auto frame_ms = [](const PathChoice& c) {
    return c.rgbe_frames ? c.rgbe_frame_ms : c.float_frame_ms;
  };
  const double a = frame_ms(*wide), b = frame_ms(*avx2);
  const bool narrow = b < kMargin * a;
  return {narrow ? KernelIsa::avx2 : KernelIsa::avx512,
          fmt::format("{}: key and tone map of a 1080p frame {:.2f} ms with the avx512 kernels "
                      "against {:.2f} ms with avx2 (avx2 only when 3 % faster)",
                      narrow ? "avx2" : "avx512", a, b)};
}

const KernelChoice& measured_kernel_isa() {
  static const KernelChoice choice = [] {
    const KernelIsa best = best_kernel_isa();
    if (best != KernelIsa::avx512) return choose_kernel(best, nullptr, nullptr);
    return choose_kernel(best, &measured_paths(KernelIsa::avx512),
                         &measured_paths(KernelIsa::avx2));
  }();
  return choice;
}

}  // namespace hdrcast
