// Writes a 1080p and a 4K RLE sequence (the procedural sky, exposure varying frame to frame)
// to tmpfs and runs the whole pipeline over each, reporting steady-state frames per second
// (and the whole run, start-up included), time to the first frame and stage times.
#include "bench/pipeline.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>

#include "generate/procedural_sky.h"
#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"
#include "rgbe/writer.h"

namespace hdrcast {
namespace {

std::string write_sequence(int w, int h, int frames) {
  const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  const std::filesystem::path dir = base / fmt::format("hdrcast-bench-{}-{}x{}", getpid(), w, h);
  std::filesystem::create_directories(dir);
  FloatImage sky;
  SkyParams p;
  p.sun_elevation_deg = 30;
  p.sun_radius_deg = 1.0;
  render_sky(p, w, h, sky);
  FloatImage frame;
  for (int i = 0; i < frames; ++i) {
    const float scale =
        float(std::exp2(std::sin(i * 0.3) * 2));  // the key moves: adaptation has work to do
    frame = sky;
    for (float& v : frame.rgb) v *= scale;
    (void)write_rgbe_file((dir / fmt::format("{:04d}.hdr", i)).string(), frame);
  }
  return dir.string();
}

}  // namespace

std::vector<BenchRow> bench_pipeline(double min_seconds) {
  std::vector<BenchRow> rows;
  struct Case {
    int w, h, files;
  };
  for (const Case c : {Case{1920, 1080, 30}, Case{3840, 2160, 12}}) {
    const std::string dir = write_sequence(c.w, c.h, c.files);
    Scene scene;
    scene.name = fmt::format("sky-rle-{}x{}", c.w, c.h);
    scene.frames = dir + "/%04d.hdr";
    scene.fps = 30;
    auto frames = resolve_frames(scene);
    if (!frames) continue;
    const KernelIsa isa = best_kernel_isa();
    // Float frames, the map thread alone and one encoder (the baseline, measured in the same
    // run), then RGBE frames, then a helper on the decode core taking a share of the map
    // stage's rows, then a second encoder on the map core, then both, then that with the
    // series sRGB curve; each as a ratio against the baseline.
    struct Variant {
      int helpers, encoders;
      bool rgbe;
      SrgbQuality srgb;
      const char* name;
    };
    double alone_fps = 0;
    const SrgbQuality exact = SrgbQuality::exact;
    for (const Variant v : {Variant{0, 1, false, exact, "float-frames-map-alone"},
                            Variant{0, 1, true, exact, "rgbe-frames-map-alone"},
                            Variant{1, 1, true, exact, "rgbe-frames-shared-rows"},
                            Variant{0, 2, true, exact, "rgbe-frames-two-encoders"},
                            Variant{1, 2, true, exact, "rgbe-frames-two-encoders-shared-rows"},
                            Variant{1, 2, true, SrgbQuality::fast,
                                    "rgbe-frames-two-encoders-shared-rows-fast-srgb"}}) {
      const int helpers = v.helpers;
      scene.tonemap.srgb = v.srgb;
      FrameHub hub;
      LiveParamsStore params(LiveParams::from_scene(scene));
      PipelineOptions o;
      o.realtime = false;
      o.encode_always = true;
      o.isa = isa;
      o.row_helpers = helpers;
      o.encoders = v.encoders;
      o.rgbe_frames = v.rgbe;
      // Enough frames for a steady state and at least min_seconds at a plausible rate.
      o.max_frames = std::max<int64_t>(4 * c.files, int64_t(min_seconds * (c.w > 2000 ? 40 : 150)));
      // When each frame came out (on_frame runs one frame at a time, in order).
      std::vector<std::chrono::steady_clock::time_point> out_times;
      out_times.reserve(size_t(o.max_frames) + 1);
      o.on_frame = [&out_times](const EncodedFrame&, const TraceRow&) {
        out_times.push_back(std::chrono::steady_clock::now());
      };
      Pipeline pipeline(scene, *frames, o, hub, params);
      const auto t0 = std::chrono::steady_clock::now();
      pipeline.start();
      pipeline.wait();
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      pipeline.stop();
      const PipelineSnapshot s = pipeline.snapshot();
      // Frames per second in the steady state: from the output of the warm-up's last frame
      // (a quarter of the run, at most 20 frames: the pools fault in, the stages fill) to the
      // last. The whole run, start-up and drain included, is in fps_whole_run.
      const double whole_fps = double(s.frames_out) / secs;
      const size_t warm = std::min<size_t>(20, out_times.size() / 4);
      double fps = whole_fps;
      if (out_times.size() > warm + 1) {
        const double steady =
            std::chrono::duration<double>(out_times.back() - out_times[warm]).count();
        if (steady > 0) fps = double(out_times.size() - 1 - warm) / steady;
      }
      if (alone_fps == 0) alone_fps = fps;
      BenchRow r = BenchRow::make("pipeline", fmt::format("hdrcast-{}-{}", to_string(isa), v.name),
                                  "jpeg", scene.name, c.w, c.h, 1000.0 / fps);
      r.error_kind = v.srgb == SrgbQuality::fast ? "max_8bit" : "none";
      r.error =
          v.srgb == SrgbQuality::fast ? 1 : 0;  // the series' bound (bench tonemap measures it)
      r.extra["fps"] = fps;
      r.extra["fps_whole_run"] = whole_fps;
      if (!out_times.empty()) {
        r.extra["first_frame_ms"] =
            std::chrono::duration<double, std::milli>(out_times.front() - t0).count();
        if (out_times.size() > warm)
          r.extra["warm_up_ms"] =
              std::chrono::duration<double, std::milli>(out_times[warm] - t0).count();
      }
      r.extra["frames"] = s.frames_out;
      r.extra["quality"] = scene.quality;
      r.extra["x_float_map_alone"] = fps / alone_fps;
      r.extra["encoders"] = v.encoders;
      r.extra["row_helpers"] = v.helpers;
      for (const auto& [name, st] : s.stages)
        if (st.count > 0 && name != "latency") r.extra[name + "_p50_ms"] = st.p50;
      rows.push_back(r);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  return rows;
}

}  // namespace hdrcast
