// Shade measurements: cube map build from a 2048x1024 sky, then each kernel rendering and
// tone mapping a 1080p frame, 8-bit output compared with the double reference of its mode and
// with the exact mode's reference.
#include "bench_stages/shade.h"

#include <fmt/format.h>

#include <cmath>

#include "envmap/renderer.h"
#include "generate/procedural_sky.h"
#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

using Diff = ByteDiff;

ToneKernelParams tone_for(EnvmapMode mode) {
  ToneSettings t;
  t.mirror = mode == EnvmapMode::mirror;
  return tone_kernel_params(t, 0.6);
}

EnvmapSettings view_1080p(EnvmapMode mode) {
  EnvmapSettings s;
  s.width = 1920;
  s.height = 1080;
  s.mode = mode;
  s.face_size = 256;
  s.object.reflectivity = 0.6;
  return s;
}

// The reference frame of a mode: the double shader, then the double tone map.
std::vector<uint8_t> reference_frame(const EnvmapSettings& s, const CubeMap& cube, double t) {
  std::vector<double> ref;
  render_envmap_reference(s, cube, t, ref);
  FloatImage img;
  img.resize(s.width, s.height);
  for (size_t i = 0; i < ref.size(); ++i) img.rgb[i] = float(ref[i]);
  std::vector<uint8_t> out;
  reference_tonemap_rgbx(img, tone_for(s.mode), out);
  return out;
}

}  // namespace

std::vector<BenchRow> bench_shade(double min_seconds) {
  FloatImage sky_rgb;
  SkyParams sky;
  sky.sun_elevation_deg = 30;
  sky.sun_radius_deg = 1.0;
  render_sky(sky, 2048, 1024, sky_rgb);
  RgbeImage env;
  encode_rgbe_image(sky_rgb, env);
  const std::string env_name = "sky-2048x1024";
  std::vector<BenchRow> rows;
  const RgbeToFloatParams decode{};
  const double t = 2.0;

  // Cube map build (texel table cached, as in the pipeline).
  CubeMap cube;
  for (KernelIsa isa : {best_kernel_isa()}) {
    CubeMapBuilder builder(rgbe_kernels(isa));
    builder.build(env, 256, decode, true, cube);
    for (bool linear : {false, true}) {
      const double ms =
          median_ms([&] { builder.build(env, 256, decode, linear, cube); }, 5, min_seconds);
      BenchRow r =
          BenchRow::make("cubemap", std::string(to_string(isa)), linear ? "rgbe+float" : "rgbe",
                         env_name, env.width, env.height, ms);
      r.error = 0;
      r.error_kind = "none";
      r.extra["face_size"] = 256;
      r.extra["note"] =
          "texels are source pixels copied bit for bit; 'rgbe+float' also decodes them";
      rows.push_back(r);
    }
  }

  const std::string frame_name = "sphere-1920x1080";
  for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact}) {
    const EnvmapSettings s = view_1080p(mode);
    std::vector<uint8_t> ref;
    const double ref_ms = median_ms([&] { ref = reference_frame(s, cube, t); }, 1, 0);
    const std::vector<uint8_t> exact_ref =
        mode == EnvmapMode::exact ? ref : reference_frame(view_1080p(EnvmapMode::exact), cube, t);
    BenchRow rr = BenchRow::make("shade", fmt::format("reference-{}", to_string(mode)), "srgb8",
                                 frame_name, s.width, s.height, ref_ms);
    rr.error = 0;
    rr.error_kind = "max_8bit";
    rr.extra["mode"] = std::string(to_string(mode));
    rows.push_back(rr);
    for (KernelIsa isa : supported_kernel_isas()) {
      EnvmapRenderer renderer(s, envmap_kernels(isa));
      ToneMapper mapper(tone_kernels(isa));
      FloatImage img;
      std::vector<uint8_t> out;
      const ToneKernelParams tone = tone_for(mode);
      const double shade_ms = median_ms([&] { renderer.render(cube, t, img); }, 5, min_seconds);
      const double ms = median_ms(
          [&] {
            renderer.render(cube, t, img);
            mapper.to_rgbx(img, tone, out);
          },
          5, min_seconds);
      const Diff d = diff_rgbx8(out, ref), e = diff_rgbx8(out, exact_ref);
      BenchRow r = BenchRow::make("shade", fmt::format("{}-{}", to_string(isa), to_string(mode)),
                                  "srgb8", frame_name, s.width, s.height, ms);
      r.error = d.max;
      r.error_kind = "max_8bit";
      r.extra["mode"] = std::string(to_string(mode));
      r.extra["mean_8bit_error"] = d.mean;
      r.extra["shade_only_ms"] = shade_ms;
      r.extra["fps"] = 1000.0 / ms;
      r.extra["max_8bit_vs_exact_reference"] = e.max;
      r.extra["mean_8bit_vs_exact_reference"] = e.mean;
      rows.push_back(r);
    }
  }
  // The second shape, on the best kernel.
  {
    EnvmapSettings s = view_1080p(EnvmapMode::mirror);
    s.object.shape = ShapeKind::torus;
    EnvmapRenderer renderer(s, envmap_kernels(best_kernel_isa()));
    FloatImage img;
    const double ms = median_ms([&] { renderer.render(cube, t, img); }, 5, min_seconds);
    BenchRow r =
        BenchRow::make("shade", fmt::format("{}-mirror-torus", to_string(best_kernel_isa())),
                       "float", frame_name, s.width, s.height, ms);
    r.error_kind = "none";
    r.extra["note"] = "shading only (no tone map); the torus is sphere-traced";
    rows.push_back(r);
  }
  add_speedups(rows, {"scalar-mirror", "scalar-exact"});
  return rows;
}

}  // namespace hdrcast
