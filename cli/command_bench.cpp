// `hdrcast bench [STAGE...] [--json]`: error against run time for each stage and method.
#include <fmt/format.h>

#include <algorithm>
#include <fstream>

#include "base/file_bytes.h"
#include "bench_stages/decode.h"
#include "bench_stages/float_decode.h"
#include "bench_stages/gain_map.h"
#include "bench_stages/key.h"
#include "bench_stages/machine.h"
#include "bench_stages/pipeline.h"
#include "bench_stages/shade.h"
#include "bench_stages/stability.h"
#include "bench_stages/tonemap.h"
#include "commands.h"
#include "finite_range.h"
#include "playback_options.h"
#include "rgbe/decoder.h"
#include "scene/frame_format.h"

namespace hdrcast {
namespace {

const std::vector<std::string> kStages = {"decode",    "key",      "tonemap", "shade",
                                          "stability", "pipeline", "gain_map"};

bool is_stage(const std::string& s) {
  return std::find(kStages.begin(), kStages.end(), s) != kStages.end();
}

// The stage's name, also for the name it had before (gainmap).
std::string stage_name(const std::string& s) {
  return s == "gainmap" ? "gain_map" : s;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> args;
    bool json = false, no_peers = false;
    std::string markdown, plot, kernel = "auto", pictures;
    double seconds = 0.25;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("bench",
                                 "Error against run time for each stage and method (decode "
                                 "[FILE...], key, tonemap, shade, stability, pipeline, gain_map "
                                 "[FILE...])");
  cmd->add_option("ARGS", o->args,
                  "Stages to run (default: all); after 'decode', frame files (.hdr, .exr, .pfm, "
                  ".tif) to measure; after 'gain_map', RGBE files");
  cmd->add_flag("--json", o->json, "Print one JSON array of rows instead of the Markdown table");
  cmd->add_option("--markdown", o->markdown, "Also write the table as Markdown to this file");
  cmd->add_option("--plot", o->plot, "Also write a plot of error against time (SVG) to this file");
  cmd->add_option("--seconds", o->seconds, "Minimum time per measurement")
      ->check(finite_range(0.0, 60.0));
  cmd->add_flag("--no-peers", o->no_peers, "Leave out stb_image and OpenImageIO");
  cmd->add_option("--kernel", o->kernel,
                  "Instruction set of the pipeline stage: auto (HDRCAST_KERNEL, else the best), "
                  "scalar, sse2, avx2, avx512");
  cmd->add_option("--pictures", o->pictures,
                  "Folder with the real pictures (city.exr, forest.exr, night.exr) the pipeline "
                  "stage plays besides the sky (default: third_party_data/blender-studiolights)");
  return {cmd, [o]() {
            std::vector<std::string> stages;
            std::vector<std::string> files, gain_map_files;
            for (const std::string& arg : o->args) {
              const std::string a = stage_name(arg);
              if (is_stage(a)) {
                stages.push_back(a);
              } else if (!stages.empty() && stages.back() == "decode") {
                files.push_back(arg);
              } else if (!stages.empty() && stages.back() == "gain_map") {
                gain_map_files.push_back(arg);
              } else {
                fmt::print(stderr,
                           "hdrcast bench: '{}' is not a stage (stages: decode, key, tonemap, "
                           "shade, stability, pipeline, gain_map)\n",
                           arg);
                return kExitUsage;
              }
            }
            if (stages.empty()) stages.assign(kStages.begin(), kStages.end());
            std::vector<BenchRow> rows;
            const MachineInfo machine = measure_machine();
            PlaybackOptions kernel_only;  // --kernel as the playing commands read it
            kernel_only.kernel = o->kernel;
            const auto isa = resolve_kernel(kernel_only);
            if (!isa) {
              fmt::print(stderr, "hdrcast bench: {}\n", isa.error().message);
              return kExitUsage;
            }
            for (const std::string& stage : stages) {
              if (stage == "pipeline") {
                PipelineBenchSettings settings;
                settings.min_seconds = o->seconds;
                settings.isa = *isa;
                settings.kernel_why = kernel_why(kernel_only);
                const std::string dir = find_pictures_dir(o->pictures);
                settings.pictures = read_bench_pictures(dir);
                if (settings.pictures.empty())
                  fmt::print(stderr,
                             "hdrcast bench: no real pictures{}: the pipeline plays the sky only "
                             "(scripts/bench-ffmpeg fetches them; or --pictures DIR)\n",
                             dir.empty() ? "" : " in " + dir);
                auto r = bench_pipeline(settings);
                rows.insert(rows.end(), r.begin(), r.end());
                continue;
              }
              if (stage == "gain_map") {
                auto r =
                    bench_gain_map(o->seconds, read_bench_pictures(find_pictures_dir(o->pictures)),
                                   gain_map_files);
                rows.insert(rows.end(), r.begin(), r.end());
                continue;
              }
              if (stage == "stability") {
                auto r = bench_stability(o->seconds,
                                         read_bench_pictures(find_pictures_dir(o->pictures)), *isa);
                rows.insert(rows.end(), r.begin(), r.end());
                continue;
              }
              if (stage == "key" || stage == "tonemap" || stage == "shade") {
                auto r = stage == "key"       ? bench_key(o->seconds)
                         : stage == "tonemap" ? bench_tonemap(o->seconds)
                                              : bench_shade(o->seconds);
                rows.insert(rows.end(), r.begin(), r.end());
                continue;
              }
              std::vector<std::string> float_files, rgbe_files;
              for (const std::string& f : files)
                (frame_format_of(f).value_or(FrameFormat::rgbe) == FrameFormat::rgbe ? rgbe_files
                                                                                     : float_files)
                    .push_back(f);
              if (!float_files.empty()) {
                auto r = bench_float_decode(float_files, o->seconds);
                rows.insert(rows.end(), r.begin(), r.end());
                if (rgbe_files.empty()) continue;
              }
              files = rgbe_files;
              std::vector<DecodeBenchInput> inputs;
              if (files.empty()) {
                inputs = default_decode_inputs();
              } else {
                RgbeDecoder probe(rgbe_kernels(KernelIsa::scalar));
                for (const std::string& f : files) {
                  DecodeBenchInput in;
                  in.name = f;
                  FrameBytes bytes;
                  if (auto r = read_file_bytes(f, bytes, probe.max_file_bytes()); !r) {
                    fmt::print(stderr, "hdrcast bench: {}\n", r.error().message);
                    return kExitFailure;
                  }
                  in.bytes.assign(bytes.begin(), bytes.end());
                  inputs.push_back(std::move(in));
                }
              }
              DecodeBenchSettings settings;
              settings.min_seconds = o->seconds;
              settings.peers = !o->no_peers;
              auto stage_rows = bench_decode(inputs, settings);
              rows.insert(rows.end(), stage_rows.begin(), stage_rows.end());
            }
            std::vector<BenchRow> stage_rows, pipeline_rows;
            for (const BenchRow& r : rows)
              (r.stage.rfind("pipeline", 0) == 0 ? pipeline_rows : stage_rows).push_back(r);
            const auto markdown = [&] {
              std::string md = "Machine: " + machine.describe() + "\n\n";
              if (!stage_rows.empty()) md += bench_markdown(stage_rows);
              if (!pipeline_rows.empty())
                md += (stage_rows.empty() ? "" : "\n") + pipeline_markdown(pipeline_rows);
              return md;
            };
            if (o->json) {
              nlohmann::json j = nlohmann::json::array();
              nlohmann::json m = machine.to_json();
              m["stage"] = "machine";
              j.push_back(m);
              for (const BenchRow& r : rows) j.push_back(r.to_json());
              fmt::print("{}\n", j.dump(2));
            } else {
              fmt::print("{}", markdown());
            }
            if (!o->markdown.empty()) std::ofstream(o->markdown) << markdown();
            if (!o->plot.empty()) std::ofstream(o->plot) << bench_svg(rows);
            return kExitOk;
          }};
}

}  // namespace hdrcast
