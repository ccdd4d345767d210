// Stability measures per 1080p frame: the output's mean log2 display luminance alone, the whole
// meter (with full 11-frame windows), the exact input series an estimated key adds, mean_luma
// (what the frame pays for out_mean without them), and the frame's key, tone map and JPEG for
// comparison.
#include "bench_stages/stability.h"

#include <fmt/format.h>

#include <cmath>

#include "key/key_meter.h"
#include "pipeline/jpeg_encoder.h"
#include "rgbe/encode.h"
#include "stability/stability_meter.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {

std::vector<BenchRow> bench_stability(double min_seconds, const std::vector<BenchPicture>& pictures,
                                      KernelIsa isa) {
  const int w = 1920, h = 1080;
  std::vector<BenchRow> rows;
  for (const BenchInput& in : bench_inputs_at(w, h, pictures)) {
    const std::string input = fmt::format("{}-{}x{}", in.name, w, h);
    RgbeImage rgbe;
    encode_rgbe_image(in.base, rgbe);
    KeyMeter meter(key_kernels(isa));
    ToneMapper mapper(tone_kernels(isa));
    JpegEncoder jpeg;
    Yuv420Image yuv;
    std::vector<uint8_t> bytes;
    double key = 0;
    const double key_ms = median_ms(
        [&] { key = meter.measure(rgbe, RgbeToFloatParams{}, KeyOptions{}); }, 5, min_seconds);
    const ToneKernelParams tone = tone_kernel_params(ToneSettings{}, key);
    const double tone_ms =
        median_ms([&] { mapper.to_yuv420(rgbe, RgbeToFloatParams{}, tone, yuv); }, 5, min_seconds);
    const double jpeg_ms = median_ms([&] { (void)jpeg.encode(yuv, 85, bytes); }, 5, min_seconds);
    const double frame_ms = key_ms + tone_ms + jpeg_ms;
    SourceFrame source;
    source.rgbe = &rgbe;
    const DisplayFrame shown{yuv.y.data(), nullptr, w, h};
    const double mean_ms = median_ms([&] { (void)mean_log2_display(shown); }, 7, min_seconds);
    const KeyLumParams weights;
    StabilityMeter stability(1e-4, weights.weights);
    for (int i = 0; i < 11; ++i)
      stability.add(std::log2(key), key, source, shown);  // the windows full
    const double all_ms =
        median_ms([&] { stability.add(std::log2(key), key, source, shown); }, 7, min_seconds);
    // What a frame pays for out_mean without the measures (they give it from their histogram).
    const double luma_ms = median_ms([&] { (void)mean_luma(yuv); }, 7, min_seconds);
    auto add = [&](const char* method, double ms) {
      BenchRow r = BenchRow::make("stability", fmt::format("{}-{}", method, to_string(isa)), "-",
                                  input, w, h, ms);
      r.error_kind = "none";
      r.extra["share_of_frame"] = ms / (frame_ms + all_ms);
      r.extra["added_ms"] = ms - luma_ms;  // the measures replace mean_luma's pass
      r.extra["frame_key_tonemap_jpeg_ms"] = frame_ms;
      r.extra["grid_step"] = stability.grid_step();
      rows.push_back(r);
    };
    add("display-mean", mean_ms);
    add("all-measures", all_ms);
    // What a scene with an estimated key (subsampled, robust) adds: the frame's exact mean, its
    // input series, measured once a frame (an exact key is the series itself).
    add("exact-input-series", key_ms);
    BenchRow base = BenchRow::make("stability", fmt::format("mean-luma-{}", to_string(isa)), "-",
                                   input, w, h, luma_ms);
    base.error_kind = "none";
    rows.push_back(base);
  }
  return rows;
}

}  // namespace hdrcast
