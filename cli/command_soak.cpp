// `hdrcast soak SCENE [--frames N | --seconds S] [--realtime] [--report F.json] [--trace F.csv]
// [--compare VARIANTS --compare-out PREFIX] [--no-measures]`: the whole pipeline without HTTP, and
// a report on its stability and resources, or the same frames once per adaptation variant.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "pipeline/frame_hub.h"
#include "pipeline/path_choice.h"
#include "pipeline/pipeline.h"
#include "playback_options.h"
#include "process_stats.h"
#include "soak_compare.h"
#include "soak_stats.h"

namespace hdrcast {

namespace {

// --compare: every variant on the same frames; the table on stdout and in PREFIX.md, with
// PREFIX.json and PREFIX.svg beside it.
int compare(const Playback& playback, int64_t frames, const std::string& list,
            const std::string& prefix) {
  auto variants = parse_compare_variants(list, playback.scene);
  if (!variants) {
    fmt::print(stderr, "hdrcast soak: {}\n", variants.error().message);
    return kExitUsage;
  }
  CompareSettings settings;
  settings.isa = playback.isa;
  settings.frames = frames;
  settings.progress = isatty(2);
  const std::vector<CompareRun> runs = run_compare(*variants, playback.frames, settings);
  for (const CompareRun& run : runs)
    if (!run.unreadable.empty()) {
      fmt::print(stderr, "hdrcast soak: {}: {}\n", run.name, run.unreadable);
      return kExitFailure;
    }
  const std::string md = compare_markdown(playback.scene.name, runs);
  const std::pair<std::string, std::string> files[] = {
      {prefix + ".md", md},
      {prefix + ".json", compare_json(playback.scene.name, runs).dump(2) + "\n"},
      {prefix + ".svg", compare_svg(playback.scene.name, runs)}};
  for (const auto& [path, body] : files) {
    std::ofstream f(path);
    f << body;
    if (!f) {
      fmt::print(stderr, "hdrcast soak: cannot write {}\n", path);
      return kExitFailure;
    }
  }
  fmt::print("{}", md);
  fmt::print(stderr, "soak: wrote {}.md, {}.json and {}.svg\n", prefix, prefix, prefix);
  bool passed = true;
  for (const CompareRun& r : runs) passed = passed && r.stats.passed();
  return passed ? kExitOk : kExitFailure;
}

}  // namespace

Command add_soak_command(CLI::App& app) {
  struct Options {
    PlaybackOptions play;
    int64_t frames = -1;
    double seconds = -1;
    bool realtime = false;
    std::string report, trace;
    bool no_measures = false;
    std::string compare, compare_out = "soak-compare";
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("soak", "Run the pipeline without HTTP and report on its stability");
  cmd->add_option("SCENE", o->play.scene, "Scene file, folder, .hdr file or printf pattern")
      ->required();
  add_playback_options(cmd, o->play);
  auto* frames = cmd->add_option("--frames", o->frames, "Output frames to run")
                     ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  cmd->add_option("--seconds", o->seconds, "Or run this long")
      ->check(CLI::Range(0.01, 1e7))
      ->excludes(frames);
  cmd->add_flag("--realtime", o->realtime, "Pace at the scene's fps (late frames are dropped)");
  cmd->add_option("--report", o->report, "Write the report JSON here");
  cmd->add_option("--trace", o->trace, "Write the trace CSV here");
  cmd->add_flag("--no-measures", o->no_measures,
                "Leave out the stability measures (temporal incoherence, brightness change)");
  cmd->add_option("--compare", o->compare,
                  "Play the frames once per variant, e.g. none,clamp,exp,asym,exp:speed_up=3")
      ->excludes("--realtime")
      ->excludes("--seconds");
  cmd->add_option("--compare-out", o->compare_out,
                  "Prefix of the comparison's .md, .json and .svg (default soak-compare)");
  return {
      cmd, [o]() {
        auto playback = resolve_playback(o->play);
        if (!playback) {
          fmt::print(stderr, "hdrcast soak: {}\n", playback.error().message);
          return playback.error().code == ErrorCode::usage ? kExitUsage : kExitFailure;
        }
        if (!o->compare.empty()) return compare(*playback, o->frames, o->compare, o->compare_out);
        FrameHub hub;
        LiveParamsStore params(LiveParams::from_scene(playback->scene));
        PipelineOptions options;
        options.stability = !o->no_measures;
        options.realtime = o->realtime;
        options.encode_always = true;
        options.end_when_unreadable = true;
        if (o->play.max_frame_pixels) options.max_frame_pixels = *o->play.max_frame_pixels;
        options.isa = playback->isa;
        options.max_frames =
            o->frames > 0 ? o->frames : (o->seconds > 0 ? -1 : int64_t(playback->frames.size()));
        // Per frame, on the encode thread.
        std::mutex m;
        SoakStats stats;
        int64_t rss_half = 0;
        const auto t0 = std::chrono::steady_clock::now();
        const bool progress = isatty(2);
        auto last_progress = t0;
        const int64_t total = options.max_frames;
        options.on_frame = [&](const EncodedFrame&, const TraceRow& r) {
          std::lock_guard lock(m);
          stats.add(r);
          const int64_t count = stats.frames();
          const auto now = std::chrono::steady_clock::now();
          const double elapsed = std::chrono::duration<double>(now - t0).count();
          const bool past_half = total > 0 ? count == total / 2 : elapsed >= o->seconds / 2;
          if (past_half && rss_half == 0) rss_half = resident_bytes();
          if (progress && now - last_progress > std::chrono::milliseconds(500)) {
            last_progress = now;
            fmt::print(stderr, "\rsoak: {} frames, {:.1f} s, {:.1f} fps", count, elapsed,
                       double(count) / elapsed);
          }
        };
        Pipeline pipeline(playback->scene, playback->frames, options, hub, params);
        if (!o->trace.empty())
          if (auto r = pipeline.trace().open_csv(o->trace); !r) {
            fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
            return kExitFailure;
          }
        // One thread made and joined first: a runtime that starts a helper of its own with the
        // first thread (ThreadSanitizer's background thread) has it before the count, so the
        // count compares only what the run itself leaves behind.
        std::thread([] {}).join();
        const int threads_before = thread_count(), fds_before = open_descriptors();
        pipeline.start();
        if (o->seconds > 0) {  // ends early only when no frame can be read
          pipeline.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(
              std::chrono::duration<double>(o->seconds)));
        } else {
          pipeline.wait();
        }
        pipeline.stop();
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (progress) fmt::print(stderr, "\n");
        const int64_t rss_end = resident_bytes();
        const PipelineSnapshot s = pipeline.snapshot();
        if (s.unreadable) {
          fmt::print(stderr, "hdrcast soak: {}\n", no_frame_read_message(s));
          return kExitFailure;
        }
        int64_t failed = 0;
        for (const auto& [k, v] : s.failed) failed += v;
        nlohmann::json stages = nlohmann::json::object();
        for (const auto& [name, st] : s.stages)
          if (st.count > 0)
            stages[name] = {
                {"p50_ms", st.p50}, {"p99_ms", st.p99}, {"mean_ms", st.mean}, {"count", st.count}};
        std::lock_guard lock(m);
        nlohmann::json report = {
            {"scene", s.scene},
            {"stages_in_pipeline", s.plan.describe()},
            {"kernel", std::string(to_string(playback->isa))},
            {"kernel_why", kernel_why(o->play)},
            {"tone_path", s.tone_path},
            {"rgbe_frames", s.rgbe_frames},
            {"paths_why", measured_paths(playback->isa).why},
            {"realtime", o->realtime},
            {"frames", stats.frames()},
            {"seconds", secs},
            {"fps", double(stats.frames()) / secs},
            {"dropped", s.dropped},
            {"decode_errors", failed},
            {"decode_errors_by_reason", s.failed},
            {"stage_ms", stages},
            {"peak_rss_bytes", peak_resident_bytes()},
            {"rss_half_bytes", rss_half},
            {"rss_end_bytes", rss_end},
            {"rss_growth_second_half_bytes", rss_half > 0 ? rss_end - rss_half : 0},
            {"threads_before", threads_before},
            {"threads_after", thread_count()},
            {"fds_before", fds_before},
            {"fds_after", open_descriptors()}};
        report.update(stats.to_json());
        const std::string text = report.dump(2);
        if (!o->report.empty()) {
          std::ofstream f(o->report);
          f << text << "\n";
          if (!f) {
            fmt::print(stderr, "hdrcast soak: cannot write {}\n", o->report);
            return kExitFailure;
          }
        }
        fmt::print("{}\n", text);
        if (const std::string line = stats.summary_line(); !line.empty())
          fmt::print(stderr, "soak: {}\n", line);
        return stats.passed() ? kExitOk : kExitFailure;
      }};
}

}  // namespace hdrcast
