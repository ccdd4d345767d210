// Per frame: the SDR JPEG alone (tone map to YUV 4:2:0 and encode, q85), the gain map from
// float and from RGBE bytes, and the whole Ultra HDR file (SDR JPEG, gain map, its greyscale
// JPEG, the container); the error is a decoder's: both JPEGs decoded by TurboJPEG, the primary
// taken to linear, the gain map applied at the full capacity, against the frame at the tone
// map's exposure, in stops, over the pixels inside the capacity.
#include "bench_stages/gain_map.h"

#include <fmt/format.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>

#include "gain_map/gain_map.h"
#include "gain_map/ultrahdr_file.h"
#include "key/key_meter.h"
#include "pipeline/jpeg_encoder.h"
#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

constexpr int kQuality = 85;

struct StopsError {
  double p50 = 0, p99 = 0, max = 0;
  double counted = 0;  // share of the pixels between 2^-8 and the capacity
};

double luminance(const float* p, const ToneKernelParams& t) {
  return double(t.weights[0]) * double(p[0]) + double(t.weights[1]) * double(p[1]) +
         double(t.weights[2]) * double(p[2]);
}

// TurboJPEG's decode of one JPEG into `out` (3 or 1 bytes a pixel); false if it is none.
bool decode_jpeg(std::span<const uint8_t> jpeg, int pixel_format, int& w, int& h,
                 std::vector<uint8_t>& out) {
  tjhandle tj = tjInitDecompress();
  int sub = 0, space = 0;
  bool ok =
      tjDecompressHeader3(tj, jpeg.data(), (unsigned long)jpeg.size(), &w, &h, &sub, &space) == 0;
  if (ok) {
    out.resize(size_t(w) * size_t(h) * size_t(tjPixelSize[pixel_format]));
    ok = tjDecompress2(tj, jpeg.data(), (unsigned long)jpeg.size(), out.data(), w, 0, h,
                       pixel_format, TJFLAG_ACCURATEDCT) == 0;
  }
  tjDestroy(tj);
  return ok;
}

// `want` is the frame at the tone map's exposure relative to SDR white (linear RGB).
StopsError reconstruction_error(std::span<const uint8_t> file, const FloatImage& frame,
                                const ToneKernelParams& tone) {
  auto parts = split_ultrahdr(file);
  if (!parts) return {-1, -1, -1, 0};
  int w = 0, h = 0, mw = 0, mh = 0;
  std::vector<uint8_t> rgb, grey;
  if (!decode_jpeg(parts->primary, TJPF_RGB, w, h, rgb) ||
      !decode_jpeg(parts->gain_map, TJPF_GRAY, mw, mh, grey))
    return {-1, -1, -1, 0};
  float to_linear[256];
  for (int c = 0; c < 256; ++c) {
    const double v = c / 255.0;
    to_linear[c] = float(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
  }
  FloatImage sdr, hdr;
  sdr.resize(w, h);
  for (size_t i = 0; i < rgb.size(); ++i) sdr.rgb[i] = to_linear[rgb[i]];
  const GainMapMetadata& m = parts->metadata;
  apply_gain_map(sdr, grey, mw, mh, m, m.capacity_max_log2, hdr);
  const double exposure = double(tone.exposure) * std::ldexp(1.0, tone.input_scale_log2);
  const double top = std::exp2(m.capacity_max_log2);
  std::vector<double> e;
  e.reserve(frame.pixel_count());
  for (size_t i = 0; i < frame.pixel_count(); ++i) {
    const double want = luminance(&frame.rgb[i * 3], tone) * exposure;
    if (!(want >= 1.0 / 256 && want <= top)) continue;
    e.push_back(std::fabs(std::log2(std::max(luminance(&hdr.rgb[i * 3], tone), 1e-9) / want)));
  }
  if (e.empty()) return {};
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[e.size() * 99 / 100], e.back(),
          double(e.size()) / double(frame.pixel_count())};
}

struct GainmapInput {
  std::string name;
  RgbeImage rgbe;
  RgbeToFloatParams decode;
};

void bench_one(const GainmapInput& in, double min_seconds, std::vector<BenchRow>& rows) {
  const KernelIsa isa = best_kernel_isa();
  const int w = in.rgbe.width, h = in.rgbe.height;
  FloatImage frame;
  rgbe_image_to_float(in.rgbe, in.decode, rgbe_kernels(isa), frame);
  const ToneKernelParams tone = tone_kernel_params(ToneSettings{}, reference_key(frame));
  ToneMapper mapper(tone_kernels(isa));
  JpegEncoder jpeg;
  Yuv420Image yuv;
  std::vector<uint8_t> sdr, grey, file;
  GainMap map;
  const GainMapSettings settings;
  auto sdr_jpeg = [&] {
    mapper.to_yuv420(frame, tone, yuv);
    (void)jpeg.encode(yuv, kQuality, sdr);
  };
  // The whole file with a gain map made as `st` says.
  auto ultrahdr = [&](const GainMapSettings& st) {
    sdr_jpeg();
    make_gain_map(frame, tone, st, map);
    (void)jpeg.encode_grey(map.values.data(), map.width, map.height, kQuality, grey);
    (void)assemble_ultrahdr(sdr, grey, map.metadata, file);
  };
  const double sdr_ms = median_ms(sdr_jpeg, 5, min_seconds);
  const double map_ms =
      median_ms([&] { make_gain_map(frame, tone, settings, map); }, 5, min_seconds);
  const double rgbe_ms =
      median_ms([&] { make_gain_map(in.rgbe, in.decode, rgbe_kernels(isa), tone, settings, map); },
                5, min_seconds);
  const double file_ms = median_ms([&] { ultrahdr(settings); }, 5, min_seconds);
  const size_t sdr_bytes = sdr.size();
  const StopsError err = reconstruction_error(file, frame, tone);
  // The SDR picture alone, as a decoder without gain maps shows it: the highlights' loss.
  GainMapMetadata none = map.metadata;
  none.min_log2 = 0;
  none.max_log2 = 1.0 / 64;
  std::vector<uint8_t> flat_jpeg, sdr_file;
  (void)jpeg.encode_grey(std::vector<uint8_t>(size_t(map.width) * size_t(map.height), 0).data(),
                         map.width, map.height, kQuality, flat_jpeg);
  (void)assemble_ultrahdr(sdr, flat_jpeg, none, sdr_file);
  const StopsError sdr_err = reconstruction_error(sdr_file, frame, tone);
  auto add = [&](std::string method, std::string output, double ms, const StopsError& e) {
    BenchRow r =
        BenchRow::make("gain_map", std::move(method), std::move(output), in.name, w, h, ms);
    r.error = e.p99;
    r.error_kind = "p99_stops";
    r.extra["p50_stops"] = e.p50;
    r.extra["max_stops"] = e.max;
    r.extra["pixels_counted"] = e.counted;
    r.extra["capacity_stops"] = map.metadata.capacity_max_log2;
    rows.push_back(r);
  };
  add("sdr-jpeg", "jpeg", sdr_ms, sdr_err);
  rows.back().extra["bytes"] = sdr_bytes;
  rows.back().extra["note"] = "tone map + q85 encode; the error is the SDR picture's own";
  add("gain-map", "gain_map", map_ms, err);
  rows.back().extra["note"] =
      fmt::format("{}x{} values from the float frame", map.width, map.height);
  add("gain-map-from-rgbe", "gain_map", rgbe_ms, err);
  rows.back().extra["note"] = "the same map from RGBE bytes, decoded a row at a time";
  add("ultrahdr", "jpeg", file_ms, err);
  auto add_file = [&](size_t bytes) {
    rows.back().extra["bytes"] = bytes;
    rows.back().extra["gain_map_bytes"] = grey.size();
    rows.back().extra["ms_over_sdr"] = rows.back().ms - sdr_ms;
    rows.back().extra["bytes_over_sdr"] = double(bytes) / double(std::max<size_t>(1, sdr_bytes));
  };
  add_file(file.size());
  rows.back().extra["note"] = "the default: a gain map value per 4 x 4 block";
  // Finer gain maps: what each costs in time and bytes against what it gives back.
  for (int scale : {2, 1}) {
    GainMapSettings finer = settings;
    finer.scale = scale;
    const double ms = median_ms([&] { ultrahdr(finer); }, 5, min_seconds);
    add(fmt::format("ultrahdr-scale{}", scale), "jpeg", ms,
        reconstruction_error(file, frame, tone));
    add_file(file.size());
    rows.back().extra["note"] = fmt::format("a gain map value per {0} x {0} block", scale);
  }
}

}  // namespace

std::vector<BenchRow> bench_gain_map(double min_seconds, const std::vector<BenchPicture>& pictures,
                                     const std::vector<std::string>& files) {
  std::vector<BenchRow> rows;
  for (const BenchInput& b : bench_inputs_at(1920, 1080, pictures)) {
    GainmapInput in;
    in.name = fmt::format("{}-1920x1080", b.name);
    encode_rgbe_image(b.base, in.rgbe);
    bench_one(in, min_seconds, rows);
  }
  RgbeDecoder decoder(rgbe_kernels(best_kernel_isa()));
  for (const std::string& f : files) {
    GainmapInput in;
    in.name = f;
    auto header = decoder.decode_file(f, in.rgbe);
    if (!header) {
      fmt::print(stderr, "hdrcast bench: {}\n", header.error().message);
      continue;
    }
    in.decode = rgbe_float_params(*header, FloatDecodeOptions{});
    bench_one(in, min_seconds, rows);
  }
  add_speedups(rows, {"sdr-jpeg"});
  return rows;
}

}  // namespace hdrcast
