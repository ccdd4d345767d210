// Tone-mapping measurements: the double reference, each kernel to RGBX (exact and fast sRGB),
// from RGBE bytes, to YUV 4:2:0, and the SDK mirror, on the shared 1080p frame.
#include "bench_stages/tonemap.h"

#include <fmt/format.h>
#include <turbojpeg.h>

#include <cmath>

#include "bench_stages/frames.h"
#include "tonemap/effects.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

using Diff = ByteDiff;

Diff diff_planes(const Yuv420Image& a, const std::vector<uint8_t>& y, const std::vector<uint8_t>& u,
                 const std::vector<uint8_t>& v) {
  Diff d;
  uint64_t sum = 0, n = 0;
  auto over = [&](const FrameBytes& ours, const std::vector<uint8_t>& ref) {
    for (size_t i = 0; i < ours.size(); ++i) {
      const int k = std::abs(int(ours[i]) - int(ref[i]));
      d.max = std::max(d.max, k);
      sum += uint64_t(k);
      ++n;
    }
  };
  over(a.y, y);
  over(a.u, u);
  over(a.v, v);
  d.mean = double(sum) / double(n);
  return d;
}

}  // namespace

std::vector<BenchRow> bench_tonemap(double min_seconds) {
  const BenchFrame& f = bench_frame_1080p();
  const double adapted = 0.5;
  std::vector<BenchRow> rows;
  auto add = [&](std::string method, std::string output, double ms, Diff d) {
    BenchRow r = BenchRow::make("tonemap", std::move(method), std::move(output), f.name,
                                f.rgb.width, f.rgb.height, ms);
    r.error = d.max;
    r.error_kind = "max_8bit";
    r.extra["mean_8bit_error"] = d.mean;
    rows.push_back(r);
  };
  ToneSettings settings;
  const ToneKernelParams exact = tone_kernel_params(settings, adapted, SrgbQuality::exact);
  std::vector<uint8_t> ref;
  add("reference", "srgb8",
      median_ms([&] { reference_tonemap_rgbx(f.rgb, exact, ref); }, 3, min_seconds), {});
  // The reference's YUV planes: TurboJPEG's own conversion of the reference RGB.
  const int w = f.rgb.width, h = f.rgb.height;
  std::vector<uint8_t> ry(size_t(w) * size_t(h)), ru(size_t((w + 1) / 2) * size_t((h + 1) / 2)),
      rv(ru.size());
  tjhandle tj = tjInitCompress();
  unsigned char* planes[3] = {ry.data(), ru.data(), rv.data()};
  int strides[3] = {w, (w + 1) / 2, (w + 1) / 2};
  tjEncodeYUVPlanes(tj, ref.data(), w, 4 * w, h, TJPF_RGBX, planes, strides, TJSAMP_420, 0);
  for (KernelIsa isa : supported_kernel_isas()) {
    ToneMapper mapper(tone_kernels(isa));
    const std::string n(to_string(isa));
    std::vector<uint8_t> out;
    for (SrgbQuality q : {SrgbQuality::exact, SrgbQuality::fast}) {
      ToneKernelParams p = exact;
      p.srgb = q;
      const double ms = median_ms([&] { mapper.to_rgbx(f.rgb, p, out); }, 7, min_seconds);
      add(fmt::format("{}-{}", q == SrgbQuality::exact ? "exact" : "fast", n), "srgb8", ms,
          diff_rgbx8(out, ref));
    }
    const double ms_rgbe =
        median_ms([&] { mapper.to_rgbx(f.rgbe, f.decode, exact, out); }, 7, min_seconds);
    add(fmt::format("from-rgbe-{}", n), "srgb8", ms_rgbe, diff_rgbx8(out, ref));
    rows.back().extra["note"] = "includes the RGBE decode: no float frame";
    Yuv420Image yuv;
    for (SrgbQuality q : {SrgbQuality::exact, SrgbQuality::fast}) {
      ToneKernelParams p = exact;
      p.srgb = q;
      const char* qn = q == SrgbQuality::exact ? "exact" : "fast";
      const double ms_yuv = median_ms([&] { mapper.to_yuv420(f.rgb, p, yuv); }, 7, min_seconds);
      add(fmt::format("{}-{}", qn, n), "yuv420", ms_yuv, diff_planes(yuv, ry, ru, rv));
      // What the pipeline runs on direct-view frames: RGBE bytes in, no float frame.
      const double ms_rgbe_yuv =
          median_ms([&] { mapper.to_yuv420(f.rgbe, f.decode, p, yuv); }, 7, min_seconds);
      add(fmt::format("{}-from-rgbe-{}", qn, n), "yuv420", ms_rgbe_yuv,
          diff_planes(yuv, ry, ru, rv));
      rows.back().extra["note"] = "includes the RGBE decode: no float frame";
    }
    // The SDK's mirror operator on the same lanes, both outputs: the floor the exact map is
    // held against (its error is against its own reference, below).
    ToneSettings mirror_settings = settings;
    mirror_settings.mirror = true;
    const ToneKernelParams mirror = tone_kernel_params(mirror_settings, adapted);
    std::vector<uint8_t> mirror_ref;
    reference_tonemap_rgbx(f.rgb, mirror, mirror_ref);
    const double mirror_rgbx =
        median_ms([&] { mapper.to_rgbx(f.rgbe, f.decode, mirror, out); }, 7, min_seconds);
    add(fmt::format("mirror-from-rgbe-{}", n), "rgb8", mirror_rgbx, {});
    rows.back().error_kind = "none";
    const double mirror_yuv =
        median_ms([&] { mapper.to_yuv420(f.rgbe, f.decode, mirror, yuv); }, 7, min_seconds);
    add(fmt::format("mirror-from-rgbe-{}", n), "yuv420", mirror_yuv, {});
    rows.back().error_kind = "none";
    for (BenchRow& r : rows)
      if (r.method == fmt::format("exact-from-rgbe-{}", n) && r.output == "yuv420") {
        r.extra["x_mirror_yuv420"] = r.ms / mirror_yuv;  // times the mirror's time, same output
        r.extra["x_mirror_rgb8"] = r.ms / mirror_rgbx;
        r.extra["rgbx_then_turbojpeg_ms"] = ms_rgbe;  // + the conversion, added below
      }
  }
  // TurboJPEG's own RGB to YUV pass, which the fused path saves.
  std::vector<uint8_t> y2(ry.size()), u2(ru.size()), v2(rv.size());
  unsigned char* planes2[3] = {y2.data(), u2.data(), v2.data()};
  add("turbojpeg-rgb-to-yuv", "yuv420",
      median_ms(
          [&] {
            tjEncodeYUVPlanes(tj, ref.data(), w, 4 * w, h, TJPF_RGBX, planes2, strides, TJSAMP_420,
                              0);
          },
          7, min_seconds),
      {});
  rows.back().extra["note"] = "the conversion alone, after an RGB tone map";
  rows.back().error_kind = "none";
  const double convert_ms = rows.back().ms;
  for (BenchRow& r : rows)
    if (r.extra.contains("rgbx_then_turbojpeg_ms")) {
      const double split = r.extra["rgbx_then_turbojpeg_ms"].get<double>() + convert_ms;
      r.extra["rgbx_then_turbojpeg_ms"] = split;
      r.extra["fused_over_split"] = r.ms / split;  // below 1: the fused kernel is faster
    }
  tjDestroy(tj);
  ToneSettings mirror = settings;
  mirror.mirror = true;
  const ToneKernelParams mp = tone_kernel_params(mirror, adapted);
  std::vector<uint8_t> mref, mout;
  reference_tonemap_rgbx(f.rgb, mp, mref);
  ToneMapper best(tone_kernels(best_kernel_isa()));
  add(fmt::format("mirror-{}", to_string(best_kernel_isa())), "rgb8",
      median_ms([&] { best.to_rgbx(f.rgb, mp, mout); }, 7, min_seconds), diff_rgbx8(mout, mref));
  rows.back().error_kind = "max_8bit_vs_mirror_reference";  // another operator: its own reference
  // The optional effects: their own cost, and the tone map with bloom added.
  Bloom bloom;
  const double bright_e = settings.middle_grey / (adapted + 0.001);
  add("bloom-compute", "float",
      median_ms([&] { bloom.compute(f.rgb, bright_e, BloomSettings{}); }, 7, min_seconds), {});
  rows.back().extra["note"] = "quarter-size bright pass and 15-tap blur";
  rows.back().error_kind = "none";
  std::vector<uint8_t> with_bloom;
  add(fmt::format("exact+bloom-{}", to_string(best_kernel_isa())), "srgb8",
      median_ms([&] { best.to_rgbx(f.rgb, exact, with_bloom, &bloom); }, 7, min_seconds), {});
  rows.back().extra["note"] =
      "bloom changes the picture on purpose: no error against the plain reference";
  rows.back().error_kind = "none";
  FloatImage shifted = f.rgb;
  add("blue-shift", "float", median_ms([&] { apply_blue_shift(shifted, 0.05); }, 7, min_seconds),
      {});
  rows.back().extra["note"] = "the 3x3 matrix at adapted 0.05 (k = 0.62)";
  rows.back().error_kind = "none";
  add_speedups(rows, {"reference"});
  return rows;
}

}  // namespace hdrcast
