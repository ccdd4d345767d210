// Plays RLE sequences written to tmpfs (the procedural sky and the real pictures, at 1080p and
// 4K) through the whole pipeline in each of its configurations, as `soak` runs it: the rate,
// the CPU time per frame and each thread's share of it, against the same frames' stages run
// alone on one thread in the same run.
#include "bench_stages/pipeline.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>

#include "base/file_bytes.h"
#include "bench_stages/thread_cpu.h"
#include "exposure/exposure_controller.h"
#include "image_io/float_image_io.h"
#include "pipeline/frame_hub.h"
#include "pipeline/jpeg_encoder.h"
#include "pipeline/path_choice.h"
#include "pipeline/pipeline.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"

namespace hdrcast {
namespace {

// Frame i of a sequence over `base`: its exposure moves (2^(2 sin 0.3 i)), so adaptation has
// work to do and no two frames hold the same bytes.
void sequence_frame(const FloatImage& base, int i, FloatImage& frame) {
  const float scale = float(std::exp2(std::sin(i * 0.3) * 2));
  frame = base;
  for (float& v : frame.rgb) v *= scale;
}

// The sequence in tmpfs as RGBE, or as OpenEXR when `exr` is given.
std::string write_sequence(const FloatImage& base, const std::string& name, int frames,
                           const FloatWriteOptions* exr = nullptr) {
  const std::filesystem::path tmp = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  const std::filesystem::path dir = tmp / fmt::format("hdrcast-bench-{}-{}", getpid(), name);
  std::filesystem::create_directories(dir);
  FloatImage frame;
  for (int i = 0; i < frames; ++i) {
    sequence_frame(base, i, frame);
    const std::string path = (dir / fmt::format("{:04d}.{}", i, exr ? "exr" : "hdr")).string();
    (void)(exr ? write_float_image(path, frame, *exr) : write_rgbe_file(path, frame));
  }
  return dir.string();
}

// The OpenEXR forms a 1080p sequence is also played in: half in the three compressions
// renderers write most (ZIP is Blender's and Arnold's default), and float ZIP.
const FloatWriteOptions kExrForms[] = {
    {true, "zip"}, {true, "piz"}, {true, "dwaa"}, {false, "zip"}};

// The median over `runs` calls of f(i) (i = 0, 1, ...) of the calling thread's CPU time, ms,
// after one untimed call for each of the `warm` buffers f cycles through: a buffer's first
// use faults its pages in, which costs more than the stage itself on some virtual machines,
// and the pipeline reuses its buffers.
template <class F>
double median_cpu_ms(int warm, int runs, F&& f) {
  for (int i = 0; i < warm; ++i) f(i);
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const double t0 = thread_cpu_ns();
    f(i);
    t.push_back((thread_cpu_ns() - t0) / 1e6);
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

// Each stage of the pipeline alone on this thread over the sequence's files, CPU ms per frame.
struct StagesAlone {
  double read = 0, decode_rgbe = 0, decode_float = 0, key_rgbe = 0, key_float = 0, tonemap_rgbe = 0,
         tonemap_float = 0, tonemap_rgbe_fast = 0, encode = 0;
  double jpeg_bytes = 0;
  // Our own stages on the path: the read and decode (one row), the key and the tone map.
  double ours(bool rgbe, bool fast) const {
    return rgbe ? decode_rgbe + key_rgbe + (fast ? tonemap_rgbe_fast : tonemap_rgbe)
                : decode_float + key_float + tonemap_float;
  }
  double sum(bool rgbe, bool fast) const { return ours(rgbe, fast) + encode; }
};

StagesAlone measure_stages_alone(const Scene& scene, const std::vector<FrameRef>& frames,
                                 KernelIsa isa) {
  StagesAlone a;
  const int n = int(frames.size()), runs = std::max(n, 15);
  const auto path = [&](int i) { return frames[size_t(i % n)].path; };
  RgbeDecoder decoder(rgbe_kernels(isa));
  auto rgbe = std::vector<RgbeImage>(size_t(n));
  auto rgb = std::vector<FloatImage>(size_t(n));
  auto params = std::vector<RgbeToFloatParams>(size_t(n));
  // The read alone, then read and decode together as the decode thread does them (the file
  // into one buffer, decoded while it is in the cache): the decode row includes the read.
  FrameBytes bytes;
  a.read = median_cpu_ms(
      n, runs, [&](int i) { (void)read_file_bytes(path(i), bytes, decoder.max_file_bytes()); });
  a.decode_rgbe = median_cpu_ms(n, runs, [&](int i) {
    if (auto h = decoder.decode_file(path(i), rgbe[size_t(i % n)]))
      params[size_t(i % n)] = rgbe_float_params(*h, {});
  });
  a.decode_float = median_cpu_ms(
      n, runs, [&](int i) { (void)decoder.decode_file(path(i), rgb[size_t(i % n)]); });
  ExposureController controller(key_kernels(isa));
  const double dt = 1.0 / scene.fps;
  a.key_rgbe = median_cpu_ms(n, runs, [&](int i) {
    (void)controller.advance(rgbe[size_t(i % n)], params[size_t(i % n)], dt, scene);
  });
  a.key_float = median_cpu_ms(
      n, runs, [&](int i) { (void)controller.advance(rgb[size_t(i % n)], dt, scene); });
  ToneMapper mapper(tone_kernels(isa));
  Yuv420Image yuv;
  const ToneKernelParams exact = tone_kernel_params(scene.tonemap, 0.18, SrgbQuality::exact);
  const ToneKernelParams fast = tone_kernel_params(scene.tonemap, 0.18, SrgbQuality::fast);
  a.tonemap_rgbe = median_cpu_ms(n, runs, [&](int i) {
    mapper.to_yuv420(rgbe[size_t(i % n)], params[size_t(i % n)], exact, yuv);
  });
  a.tonemap_rgbe_fast = median_cpu_ms(n, runs, [&](int i) {
    mapper.to_yuv420(rgbe[size_t(i % n)], params[size_t(i % n)], fast, yuv);
  });
  a.tonemap_float =
      median_cpu_ms(n, runs, [&](int i) { mapper.to_yuv420(rgb[size_t(i % n)], exact, yuv); });
  // JPEG from each frame's planes, mapped as the pipeline maps them (exposure from the key).
  auto planes = std::vector<Yuv420Image>(size_t(n));
  for (int i = 0; i < n; ++i) {
    const double key = controller.advance(rgbe[size_t(i)], params[size_t(i)], dt, scene).key;
    mapper.to_yuv420(rgbe[size_t(i)], params[size_t(i)],
                     tone_kernel_params(scene.tonemap, key, SrgbQuality::exact), planes[size_t(i)]);
  }
  JpegEncoder encoder;
  std::vector<uint8_t> jpeg;
  double bytes_total = 0;
  a.encode = median_cpu_ms(n, runs, [&](int i) {
    (void)encoder.encode(planes[size_t(i % n)], scene.quality, jpeg);
    bytes_total += double(jpeg.size());
  });
  a.jpeg_bytes = bytes_total / (runs + 1);
  return a;
}

struct Variant {
  int helpers, encoders;
  bool rgbe;
  SrgbQuality srgb;
  const char* name;
  TonePath tone_path = TonePath::fused_yuv;
  bool measured = false;  // frame form and tone path as measured_paths chooses (the default)
};

// The configurations, the first the baseline (float frames, the map thread alone, one
// encoder); each as a ratio against it. The one PipelineOptions defaults to is marked.
const Variant kVariants[] = {
    {0, 1, false, SrgbQuality::exact, "float-frames-map-alone"},
    {0, 1, true, SrgbQuality::exact, "rgbe-frames-map-alone"},
    {1, 1, true, SrgbQuality::exact, "rgbe-frames-shared-rows"},
    {0, 2, true, SrgbQuality::exact, "rgbe-frames-two-encoders"},
    {1, 2, true, SrgbQuality::exact, "rgbe-frames-two-encoders-shared-rows"},
    {1, 2, true, SrgbQuality::fast, "rgbe-frames-two-encoders-shared-rows-fast-srgb"},
    {1, 2, true, SrgbQuality::exact, "rgbe-frames-two-encoders-shared-rows-turbojpeg-yuv",
     TonePath::rgbx_turbojpeg},
    {1, 2, true, SrgbQuality::exact, "two-encoders-shared-rows-measured-paths", TonePath::measured,
     true},
};

bool is_default(const Variant& v) {
  const PipelineOptions d;
  return v.helpers == d.row_helpers && v.encoders == d.encoders && v.measured &&
         v.srgb == Scene{}.tonemap.srgb && v.tone_path == d.tone_path;
}

// Each thread's share of the process's CPU, by role (the pipeline's thread names).
void add_thread_shares(const CpuSample& d, nlohmann::json& extra) {
  double decode = 0, map = 0, rows = 0, encode = 0;
  for (const auto& [name, ns] : d.by_thread) {
    if (name == "hdrcast-decode" || name == "hdrcast-exr") decode += ns;  // with EXR's chunks
    if (name == "hdrcast-map") map += ns;
    if (name == "hdrcast-rows") rows += ns;
    if (name.rfind("hdrcast-encode", 0) == 0) encode += ns;
  }
  const double total = d.process > 0 ? d.process : 1;
  extra["share_decode_thread"] = decode / total;
  extra["share_map_thread"] = map / total;
  extra["share_row_helper"] = rows / total;
  extra["share_encoders"] = encode / total;
  extra["share_other"] = std::max(0.0, 1 - (decode + map + rows + encode) / total);
}

BenchRow run_variant(const Scene& base_scene, const std::vector<FrameRef>& frames, const Variant& v,
                     KernelIsa isa, int w, int h, double min_seconds) {
  Scene scene = base_scene;
  scene.tonemap.srgb = v.srgb;
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(scene));
  PipelineOptions o;
  o.realtime = false;
  o.encode_always = true;
  o.isa = isa;
  o.row_helpers = v.helpers;
  o.encoders = v.encoders;
  if (!v.measured) o.rgbe_frames = v.rgbe;
  o.tone_path = v.tone_path;
  // Enough frames for a steady state and at least min_seconds at a plausible rate.
  const int files = int(frames.size());
  o.max_frames = std::max<int64_t>(4 * files, int64_t(min_seconds * (w > 2000 ? 40 : 150)));
  // Frames per second and CPU in the steady state: from the output of the warm-up's last
  // frame (a quarter of the run, at most 20 frames: the pools fault in, the stages fill) on.
  // The CPU window ends 8 frames before the last, while every thread still runs.
  const size_t warm = std::min<size_t>(20, size_t(o.max_frames) / 4);
  const size_t cpu_end = size_t(o.max_frames) - 8;
  std::vector<std::chrono::steady_clock::time_point> out_times;
  out_times.reserve(size_t(o.max_frames) + 1);
  CpuSample cpu_warm, cpu_last;
  double bytes = 0;
  o.on_frame = [&](const EncodedFrame& f, const TraceRow&) {
    out_times.push_back(std::chrono::steady_clock::now());
    if (out_times.size() == warm + 1) cpu_warm = sample_cpu();
    if (out_times.size() == cpu_end + 1) cpu_last = sample_cpu();
    bytes += double(f.jpeg.size());
  };
  Pipeline pipeline(scene, frames, o, hub, params);
  const auto t0 = std::chrono::steady_clock::now();
  pipeline.start();
  pipeline.wait();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  pipeline.stop();
  const PipelineSnapshot s = pipeline.snapshot();
  const double whole_fps = double(s.frames_out) / secs;
  double fps = whole_fps;
  if (out_times.size() > warm + 1) {
    const double steady = std::chrono::duration<double>(out_times.back() - out_times[warm]).count();
    if (steady > 0) fps = double(out_times.size() - 1 - warm) / steady;
  }
  BenchRow r = BenchRow::make("pipeline", fmt::format("hdrcast-{}-{}", to_string(isa), v.name),
                              "jpeg", scene.name, w, h, 1000.0 / fps);
  r.error_kind = v.srgb == SrgbQuality::fast ? "max_8bit" : "none";
  r.error = v.srgb == SrgbQuality::fast ? 1 : 0;  // the series' bound (bench tonemap measures it)
  r.extra["fps"] = fps;
  r.extra["fps_whole_run"] = whole_fps;
  if (!out_times.empty())
    r.extra["first_frame_ms"] =
        std::chrono::duration<double, std::milli>(out_times.front() - t0).count();
  if (out_times.size() > cpu_end && cpu_end > warm) {
    const CpuSample d = cpu_between(cpu_warm, cpu_last);
    const double per_frame = d.process / 1e6 / double(cpu_end - warm);
    r.extra["cpu_ms_per_frame"] = per_frame;
    r.extra["cores_busy"] = per_frame * fps / 1000.0;
    add_thread_shares(d, r.extra);
  }
  r.extra["frames"] = s.frames_out;
  r.extra["jpeg_bytes"] = s.frames_out > 0 ? bytes / double(s.frames_out) : 0;
  r.extra["quality"] = scene.quality;
  r.extra["encoders"] = v.encoders;
  r.extra["row_helpers"] = v.helpers;
  r.extra["rgbe_frames"] = s.rgbe_frames;
  r.extra["default"] = is_default(v);
  r.extra["tone_path"] = s.tone_path;
  if (v.measured) r.extra["paths_why"] = measured_paths(isa).why;
  for (const auto& [name, st] : s.stages)
    if (st.count > 0 && name != "latency") r.extra[name + "_p50_ms"] = st.p50;
  return r;
}

// The default configuration on the same frames in each OpenEXR form; `rgbe` is its row on the
// RGBE sequence, the ratio's base.
void add_exr_rows(const BenchInput& input, const std::string& name, const BenchRow& rgbe,
                  const PipelineBenchSettings& settings, std::vector<BenchRow>& rows) {
  const Variant& v = kVariants[std::size(kVariants) - 1];
  for (const FloatWriteOptions& form : kExrForms) {
    const std::string exr_name =
        fmt::format("{}-exr-{}-{}-{}x{}", input.name, form.half ? "half" : "float",
                    form.compression, input.base.width, input.base.height);
    Scene scene;
    scene.name = exr_name;
    scene.frames = write_sequence(input.base, exr_name, 30, &form) + "/%04d.exr";
    scene.fps = 30;
    if (auto frames = resolve_frames(scene)) {
      BenchRow r = run_variant(scene, *frames, v, settings.isa, input.base.width, input.base.height,
                               settings.min_seconds);
      r.extra["x_rgbe_sequence"] = r.extra["fps"].get<double>() / rgbe.extra["fps"].get<double>();
      r.extra["rgbe_sequence"] = name;
      rows.push_back(r);
    }
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(scene.frames).parent_path(), ec);
  }
}

}  // namespace

std::vector<BenchRow> bench_pipeline(const PipelineBenchSettings& settings) {
  std::vector<BenchRow> rows;
  struct Size {
    int w, h, files;
  };
  const KernelIsa isa = settings.isa;
  for (const Size size : {Size{1920, 1080, 30}, Size{3840, 2160, 12}}) {
    for (const BenchInput& input : bench_inputs_at(size.w, size.h, settings.pictures)) {
      const std::string name = fmt::format("{}-rle-{}x{}", input.name, size.w, size.h);
      const std::string dir = write_sequence(input.base, name, size.files);
      Scene scene;
      scene.name = name;
      scene.frames = dir + "/%04d.hdr";
      scene.fps = 30;
      auto frames = resolve_frames(scene);
      if (frames) {
        const StagesAlone alone = measure_stages_alone(scene, *frames, isa);
        // Each stage alone, and its share of the default's path (RGBE frames, exact sRGB; the
        // read is inside the decode); then our own stages together (the decode with its read,
        // the key, the tone map) against the encoder's.
        const double rgbe_path = alone.sum(true, false);
        const struct {
          const char* name;
          double ms;
          bool in_rgbe_path;
        } stage_rows[] = {{"read", alone.read, false},  // inside the decode row
                          {"decode-to-rgbe", alone.decode_rgbe, true},
                          {"decode-to-float", alone.decode_float, false},
                          {"key-from-rgbe", alone.key_rgbe, true},
                          {"key-from-float", alone.key_float, false},
                          {"tonemap-from-rgbe", alone.tonemap_rgbe, true},
                          {"tonemap-from-rgbe-fast-srgb", alone.tonemap_rgbe_fast, false},
                          {"tonemap-from-float", alone.tonemap_float, false},
                          {"jpeg", alone.encode, true},
                          {"ours", alone.ours(true, false), false}};
        for (const auto& s : stage_rows) {
          const bool jpeg = std::string_view(s.name) == "jpeg";
          BenchRow r =
              BenchRow::make("pipeline-alone", fmt::format("{}-{}", s.name, to_string(isa)),
                             jpeg ? "jpeg" : "-", name, size.w, size.h, s.ms);
          r.error_kind = "none";
          if (jpeg) r.extra["jpeg_bytes"] = alone.jpeg_bytes;
          if (std::string_view(s.name) == "ours") r.extra["x_jpeg"] = s.ms / alone.encode;
          if (s.in_rgbe_path) r.extra["share_of_rgbe_path"] = s.ms / rgbe_path;
          rows.push_back(r);
        }
        double baseline_fps = 0;
        for (const Variant& v : kVariants) {
          BenchRow r = run_variant(scene, *frames, v, isa, size.w, size.h, settings.min_seconds);
          const double fps = r.extra["fps"].get<double>();
          if (baseline_fps == 0) baseline_fps = fps;
          r.extra["x_float_map_alone"] = fps / baseline_fps;
          if (v.measured && !settings.kernel_why.empty())
            r.extra["kernel_why"] = settings.kernel_why;
          // The frame form the run took (the measured variant's may be either).
          const double sum =
              alone.sum(r.extra["rgbe_frames"].get<bool>(), v.srgb == SrgbQuality::fast);
          r.extra["stages_alone_ms"] = sum;
          if (r.extra.contains("cpu_ms_per_frame"))
            r.extra["cpu_over_stages_alone"] = r.extra["cpu_ms_per_frame"].get<double>() / sum;
          rows.push_back(r);
          if (v.measured && size.w == 1920) add_exr_rows(input, name, r, settings, rows);
        }
      }
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  }
  return rows;
}

std::string pipeline_markdown(const std::vector<BenchRow>& rows) {
  std::string out =
      "| input | variant | fps | x baseline | CPU ms/frame | cores | stages alone ms | CPU / "
      "alone | decode thr | map thr | row helper | encoders | other | JPEG KB |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const auto num = [](const nlohmann::json& j, const char* k) {
    return j.contains(k) ? j[k].get<double>() : std::nan("");
  };
  for (const BenchRow& r : rows) {
    if (r.stage != "pipeline") continue;
    const auto& e = r.extra;
    const auto pct = [&](const char* k) { return fmt::format("{:.0f} %", 100 * num(e, k)); };
    out += fmt::format(
        "| {} | {}{} | {:.1f} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {} | {} | {} | {} | "
        "{} "
        "| {:.0f} |\n",
        r.input, r.method,
        e.value("default", false)
            ? fmt::format(" (default: {}, {} frames)", e.value("tone_path", ""),
                          e.value("rgbe_frames", true) ? "RGBE" : "float")
            : "",
        num(e, "fps"),
        e.contains("x_rgbe_sequence") ? fmt::format("{:.2f} of RGBE", num(e, "x_rgbe_sequence"))
                                      : fmt::format("{:.2f}", num(e, "x_float_map_alone")),
        num(e, "cpu_ms_per_frame"), num(e, "cores_busy"), num(e, "stages_alone_ms"),
        num(e, "cpu_over_stages_alone"), pct("share_decode_thread"), pct("share_map_thread"),
        pct("share_row_helper"), pct("share_encoders"), pct("share_other"),
        num(e, "jpeg_bytes") / 1000);
  }
  for (const BenchRow& r : rows)
    if (r.extra.contains("paths_why")) {
      out +=
          "\nThe paths the default takes, as measured: " + r.extra["paths_why"].get<std::string>() +
          ".\n";
      if (r.extra.contains("kernel_why"))
        out += "The kernels: " + r.extra["kernel_why"].get<std::string>() + ".\n";
      break;
    }
  out +=
      "\n| input | stage alone (one thread) | CPU ms/frame | share of the RGBE path |\n"
      "|---|---|---:|---:|\n";
  for (const BenchRow& r : rows) {
    if (r.stage != "pipeline-alone") continue;
    const auto& e = r.extra;
    out += fmt::format("| {} | {} | {:.3f} | {} |\n", r.input, r.method, r.ms,
                       e.contains("share_of_rgbe_path")
                           ? fmt::format("{:.0f} %", 100 * num(e, "share_of_rgbe_path"))
                           : std::string("-"));
  }
  return out;
}

}  // namespace hdrcast
