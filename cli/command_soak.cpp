// `hdrcast soak SCENE [--frames N | --seconds S] [--realtime] [--report F.json] [--trace F.csv]
// [--compare VARIANTS --compare-out PREFIX] [--no-measures] [--fail-if "NAME OP BOUND"]...
// [--junit F.xml] [--summary F.md]`: the whole pipeline without HTTP, and a report on its
// stability and resources, or the same frames once per adaptation variant; the bounds decide
// the exit code.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "finite_range.h"
#include "http/state_json.h"
#include "pipeline/frame_hub.h"
#include "pipeline/path_choice.h"
#include "pipeline/pipeline.h"
#include "playback_options.h"
#include "process_stats.h"
#include "soak_compare.h"
#include "soak_reports.h"
#include "soak_stats.h"

namespace hdrcast {

namespace {

struct SoakOptions {
  PlaybackOptions play;
  int64_t frames = -1;
  double seconds = -1;
  bool realtime = false;
  std::string report, trace;
  bool no_measures = false;
  std::string compare, compare_out = "soak-compare";
  std::vector<std::string> fail_if;
  std::string junit, summary;
  double log_every = 60;
};

Result<void> write_text(const std::string& path, const std::string& body,
                        std::ios::openmode mode = std::ios::trunc) {
  std::ofstream f(path, std::ios::out | mode);
  f << body;
  if (!f) return Error{ErrorCode::io, fmt::format("cannot write {}", path)};
  return {};
}

std::string run_note(const SoakStats& stats) {
  return fmt::format("{} frames, {} nonfinite values", stats.frames(), stats.nonfinite_values());
}

// The bounds checked against each report, the failures named on stderr, the JUnit and
// Markdown files written; the exit code.
int conclude(const std::string& scene, const std::vector<FigureBound>& bounds,
             const std::vector<std::pair<SoakVerdict, nlohmann::json>>& runs,
             const SoakOptions& o) {
  std::vector<SoakVerdict> verdicts;
  for (const auto& [verdict, report] : runs) {
    auto checks = check_bounds(bounds, report);
    if (!checks) {
      fmt::print(stderr, "hdrcast soak: {}\n", checks.error().message);
      return kExitUsage;
    }
    SoakVerdict v = verdict;
    v.checks = std::move(*checks);
    verdicts.push_back(std::move(v));
  }
  for (const SoakVerdict& v : verdicts) {
    const std::string who = v.variant.empty() ? "" : v.variant + ": ";
    if (!v.run_ok) fmt::print(stderr, "soak: FAIL {}the run: {}\n", who, v.run_note);
    for (const BoundCheck& c : v.checks)
      if (c.failed) fmt::print(stderr, "soak: FAIL {}{}\n", who, describe_check(c));
  }
  if (!o.junit.empty())
    if (auto r = write_text(o.junit, junit_xml(scene, verdicts)); !r) {
      fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
      return kExitFailure;
    }
  // Appended, as a CI job summary ($GITHUB_STEP_SUMMARY) is written step by step.
  if (!o.summary.empty())
    if (auto r = write_text(o.summary, bounds_markdown(scene, verdicts), std::ios::app); !r) {
      fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
      return kExitFailure;
    }
  bool failed = false;
  for (const SoakVerdict& v : verdicts) failed = failed || v.failed();
  if (!bounds.empty())
    fmt::print(stderr, "soak: {} bound{} checked: {}\n", bounds.size() * verdicts.size(),
               bounds.size() * verdicts.size() == 1 ? "" : "s", failed ? "FAILED" : "passed");
  return failed ? kExitFailure : kExitOk;
}

// --compare: every variant on the same frames; the table on stdout and in PREFIX.md, with
// PREFIX.json (or --report) and PREFIX.svg beside it.
int compare(const Playback& playback, const std::vector<FigureBound>& bounds,
            const SoakOptions& o) {
  auto variants = parse_compare_variants(o.compare, playback.scene);
  if (!variants) {
    fmt::print(stderr, "hdrcast soak: {}\n", variants.error().message);
    return kExitUsage;
  }
  CompareSettings settings;
  settings.isa = playback.isa;
  settings.frames = o.frames;
  settings.progress = isatty(2);
  const std::vector<CompareRun> runs = run_compare(*variants, playback.frames, settings);
  for (const CompareRun& run : runs)
    if (!run.unreadable.empty()) {
      fmt::print(stderr, "hdrcast soak: {}: {}\n", run.name, run.unreadable);
      return kExitFailure;
    }
  const std::string& prefix = o.compare_out;
  const std::string md = compare_markdown(playback.scene.name, runs);
  const nlohmann::json json = compare_json(playback.scene.name, runs);
  const std::string json_path = o.report.empty() ? prefix + ".json" : o.report;
  const std::pair<std::string, std::string> files[] = {
      {prefix + ".md", md},
      {json_path, json.dump(2) + "\n"},
      {prefix + ".svg", compare_svg(playback.scene.name, runs)}};
  for (const auto& [path, body] : files)
    if (auto r = write_text(path, body); !r) {
      fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
      return kExitFailure;
    }
  fmt::print("{}", md);
  fmt::print(stderr, "soak: wrote {}.md, {} and {}.svg\n", prefix, json_path, prefix);
  std::vector<std::pair<SoakVerdict, nlohmann::json>> verdicts;
  for (size_t i = 0; i < runs.size(); ++i) {
    SoakVerdict v;
    v.variant = runs[i].name;
    v.run_ok = runs[i].stats.passed();
    v.run_note = run_note(runs[i].stats);
    v.seconds = runs[i].seconds;
    verdicts.emplace_back(std::move(v), json["variants"][i]);
  }
  return conclude(playback.scene.name, bounds, verdicts, o);
}

// One soak: the pipeline to its end, the report printed (and written to --report).
int soak(const Playback& playback, const std::vector<FigureBound>& bounds, const SoakOptions& o) {
  FrameHub hub;
  LiveParamsStore params(LiveParams::from_scene(playback.scene));
  PipelineOptions options;
  options.stability = !o.no_measures;
  options.realtime = o.realtime;
  options.encode_always = true;
  options.end_when_unreadable = true;
  if (o.play.max_frame_pixels) options.max_frame_pixels = *o.play.max_frame_pixels;
  options.frame_cache_bytes = o.play.frame_cache_bytes(0);  // soak measures the pipeline
  options.isa = playback.isa;
  options.max_frames =
      o.frames > 0 ? o.frames : (o.seconds > 0 ? -1 : int64_t(playback.frames.size()));
  // Per frame, on the encode thread.
  std::mutex m;
  SoakStats stats;
  stats.set_key_estimated(playback.scene.key.estimated());
  int64_t rss_half = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // On a terminal a line redrawn twice a second; else (a log) a line every --log-every s.
  const bool terminal = isatty(2);
  const auto every =
      terminal ? std::chrono::duration<double>(0.5) : std::chrono::duration<double>(o.log_every);
  auto last_progress = t0;
  const int64_t total = options.max_frames;
  options.on_frame = [&](const EncodedFrame&, const TraceRow& r) {
    std::lock_guard lock(m);
    stats.add(r);
    const int64_t count = stats.frames();
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const bool past_half = total > 0 ? count == total / 2 : elapsed >= o.seconds / 2;
    if (past_half && rss_half == 0) rss_half = resident_bytes();
    if (now - last_progress < every) return;
    last_progress = now;
    const std::string of = total > 0 ? fmt::format(" of {}", total)
                           : o.seconds > 0
                               ? fmt::format(" ({:.0f} of {:.0f} s)", elapsed, o.seconds)
                               : "";
    const std::string words = stats.progress_words();
    fmt::print(stderr, "{}soak: frame {}{}, {:.1f} s, {:.1f} fps, {} MB resident{}{}{}",
               terminal ? "\r" : "", count, of, elapsed, double(count) / elapsed,
               resident_bytes() >> 20, words.empty() ? "" : "; ", words, terminal ? "  " : "\n");
  };
  Pipeline pipeline(playback.scene, playback.frames, options, hub, params);
  if (!o.trace.empty())
    if (auto r = pipeline.trace().open_csv(o.trace); !r) {
      fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
      return kExitFailure;
    }
  // One thread made and joined first: a runtime that starts a helper of its own with the
  // first thread (ThreadSanitizer's background thread) has it before the count, so the
  // count compares only what the run itself leaves behind.
  std::thread([] {}).join();
  const int threads_before = thread_count(), fds_before = open_descriptors();
  pipeline.start();
  if (o.seconds > 0) {  // ends early only when no frame can be read
    pipeline.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::duration<double>(o.seconds)));
  } else {
    pipeline.wait();
  }
  pipeline.stop();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (terminal) fmt::print(stderr, "\n");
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
  const int threads_after = thread_count();
  std::lock_guard lock(m);
  nlohmann::json report = {{"scene", s.scene},
                           {"stages_in_pipeline", s.plan.describe()},
                           {"kernel", std::string(to_string(playback.isa))},
                           {"kernel_why", kernel_why(o.play)},
                           {"tone_path", s.tone_path},
                           {"rgbe_frames", s.rgbe_frames},
                           {"paths_why", measured_paths(playback.isa).why},
                           {"realtime", o.realtime},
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
                           {"threads_after", threads_after},
                           {"threads_left", threads_after - threads_before},
                           {"fds_before", fds_before},
                           {"fds_after", open_descriptors()}};
  report.update(stats.to_json());
  if (s.cache_capacity > 0) report["frame_cache"] = frame_cache_json(s);
  const std::string text = report.dump(2);
  if (!o.report.empty())
    if (auto r = write_text(o.report, text + "\n"); !r) {
      fmt::print(stderr, "hdrcast soak: {}\n", r.error().message);
      return kExitFailure;
    }
  fmt::print("{}\n", text);
  if (const std::string line = stats.summary_line(); !line.empty())
    fmt::print(stderr, "soak: {}\n", line);
  SoakVerdict v;
  v.run_ok = stats.passed();
  v.run_note = run_note(stats);
  v.seconds = secs;
  return conclude(s.scene, bounds, {{v, report}}, o);
}

}  // namespace

Command add_soak_command(CLI::App& app) {
  auto o = std::make_shared<SoakOptions>();
  auto* cmd =
      app.add_subcommand("soak", "Run the pipeline without HTTP and report on its stability");
  cmd->add_option("SCENE", o->play.scene, "Scene file, folder, .hdr file or printf pattern")
      ->required();
  add_playback_options(cmd, o->play);
  auto* frames = cmd->add_option("--frames", o->frames, "Output frames to run")
                     ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  cmd->add_option("--seconds", o->seconds, "Or run this long")
      ->check(finite_range(0.01, 1e7))
      ->excludes(frames);
  cmd->add_flag("--realtime", o->realtime, "Pace at the scene's fps (late frames are dropped)");
  cmd->add_option("--report", o->report, "Write the report JSON here (with --compare, its JSON)");
  auto* trace = cmd->add_option("--trace", o->trace, "Write the trace CSV here");
  cmd->add_flag("--no-measures", o->no_measures,
                "Leave out the stability measures (temporal incoherence, brightness change)");
  cmd->add_option("--compare", o->compare,
                  "Play the frames once per variant, e.g. none,clamp,exp,asym,exp:speed_up=3")
      ->excludes("--realtime")
      ->excludes("--seconds")
      ->excludes("--no-measures")
      ->excludes(trace);
  cmd->add_option("--compare-out", o->compare_out,
                  "Prefix of the comparison's .md, .json and .svg (default soak-compare)");
  cmd->add_option("--fail-if", o->fail_if,
                  "Exit 1 if a figure is past a bound: \"NAME OP BOUND\", e.g. \"incoherence > "
                  "0.01\" (repeatable; names in SPEC section 5)");
  cmd->add_option("--junit", o->junit, "Write the bounds as JUnit XML here");
  cmd->add_option("--summary", o->summary,
                  "Append the bounds as a Markdown table here (e.g. $GITHUB_STEP_SUMMARY)");
  cmd->add_option("--log-every", o->log_every,
                  "Off a terminal, a progress line this often, seconds (default 60)")
      ->check(finite_range(0.001, 1e7));
  return {cmd, [o]() {
            auto playback = resolve_playback(o->play);
            if (!playback) {
              fmt::print(stderr, "hdrcast soak: {}\n", playback.error().message);
              return playback.error().code == ErrorCode::usage ? kExitUsage : kExitFailure;
            }
            // Every bound parsed before a frame is played: a typo costs nothing.
            auto bounds =
                soak_bounds_of(playback->scene.soak_fail_if, o->fail_if, !o->compare.empty());
            if (!bounds) {
              fmt::print(stderr, "hdrcast soak: {}\n", bounds.error().message);
              return kExitUsage;
            }
            if (!o->compare.empty()) return compare(*playback, *bounds, *o);
            if (o->no_measures)
              for (const FigureBound& b : *bounds)
                if (b.path.rfind("stability.", 0) == 0) {
                  fmt::print(stderr,
                             "hdrcast soak: \"{}\": the stability measures are left out with "
                             "--no-measures\n",
                             b.text);
                  return kExitUsage;
                }
            return soak(*playback, *bounds, *o);
          }};
}

}  // namespace hdrcast
