// `hdrcast render SCENE --out DIR [--frames N] [--trace F.csv] [--hdr] [opts]`: every output
// frame to DIR/%06d.jpg (Ultra HDR with --hdr), as fast as it goes, no HTTP.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"
#include "playback_options.h"
#include "soak_stats.h"

namespace hdrcast {

Command add_render_command(CLI::App& app) {
  struct Options {
    PlaybackOptions play;
    std::string out, trace;
    int64_t frames = -1;
    bool hdr = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("render", "Write a scene's frames as JPEG files, headless");
  cmd->add_option("SCENE", o->play.scene, "Scene file, folder, .hdr file or printf pattern")
      ->required();
  add_playback_options(cmd, o->play);
  cmd->add_option("--out", o->out, "Folder for %06d.jpg")->required();
  cmd->add_option("--frames", o->frames, "Frames to write (default: the sequence once)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  cmd->add_flag("--hdr", o->hdr,
                "Ultra HDR JPEGs: the SDR frame with a gain map that shows HDR screens the frame "
                "(Chrome, Edge, Safari, Android)");
  cmd->add_option("--trace", o->trace,
                  "Write the trace CSV here, with the stability measures (printed at the end)");
  return {cmd, [o]() {
            auto playback = resolve_playback(o->play);
            if (!playback) {
              fmt::print(stderr, "hdrcast render: {}\n", playback.error().message);
              return playback.error().code == ErrorCode::usage ? kExitUsage : kExitFailure;
            }
            std::error_code ec;
            std::filesystem::create_directories(o->out, ec);
            if (ec) {
              fmt::print(stderr, "hdrcast render: {}: {}\n", o->out, ec.message());
              return kExitFailure;
            }
            FrameHub hub;
            LiveParamsStore params(LiveParams::from_scene(playback->scene));
            PipelineOptions options;
            options.realtime = false;
            options.encode_always = true;
            options.end_when_unreadable = true;
            if (o->play.max_frame_pixels) options.max_frame_pixels = *o->play.max_frame_pixels;
            options.frame_cache_bytes = o->play.frame_cache_bytes(0);
            options.isa = playback->isa;
            options.max_frames = o->frames > 0 ? o->frames : int64_t(playback->frames.size());
            options.stability = !o->trace.empty();
            if (o->hdr) options.hdr = GainMapSettings{};
            SoakStats stats;  // on the encode thread, one frame at a time
            stats.set_key_estimated(playback->scene.key.estimated());
            std::atomic<bool> write_failed{false};
            const bool progress = isatty(2);
            const int64_t total = options.max_frames;
            options.on_frame = [&, dir = o->out](const EncodedFrame& f, const TraceRow& row) {
              const std::string path = fmt::format("{}/{:06d}.jpg", dir, row.frame);
              std::FILE* file = std::fopen(path.c_str(), "wb");
              if (!file || std::fwrite(f.jpeg.data(), 1, f.jpeg.size(), file) != f.jpeg.size())
                write_failed = true;
              if (file) std::fclose(file);
              stats.add(row);
              if (progress && row.frame % 10 == 0)
                fmt::print(stderr, "\rrender: frame {} of {}", row.frame + 1, total);
            };
            Pipeline pipeline(playback->scene, playback->frames, options, hub, params);
            if (!o->trace.empty())
              if (auto r = pipeline.trace().open_csv(o->trace); !r) {
                fmt::print(stderr, "hdrcast render: {}\n", r.error().message);
                return kExitFailure;
              }
            const auto t0 = std::chrono::steady_clock::now();
            pipeline.start();
            pipeline.wait();
            pipeline.stop();
            const auto s = pipeline.snapshot();
            if (progress) fmt::print(stderr, "\n");
            const double secs =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            fmt::print(stderr,
                       "render: {} frames in {:.2f} s ({:.1f} fps) to {}; stages: {}; frames: {}{} "
                       "as {}\n",
                       s.frames_out, secs, double(s.frames_out) / secs, o->out, s.plan.describe(),
                       s.frame_format, s.frame_samples.empty() ? "" : " " + s.frame_samples,
                       s.frame_form);
            if (stats.measured()) {
              fmt::print("{}\n", stats.to_json().dump(2));
              fmt::print(stderr, "render: {}\n", stats.summary_line());
            }
            if (s.unreadable) {
              fmt::print(stderr, "hdrcast render: {}\n", no_frame_read_message(s));
              return kExitFailure;
            }
            if (write_failed) {
              fmt::print(stderr, "hdrcast render: could not write every frame to {}\n", o->out);
              return kExitFailure;
            }
            return s.frames_out > 0 ? kExitOk : kExitFailure;
          }};
}

}  // namespace hdrcast
