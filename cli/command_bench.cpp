// `hdrcast bench [STAGE...] [--json]`: error against run time for each stage and method.
#include <fmt/format.h>

#include <algorithm>
#include <fstream>

#include "base/file_bytes.h"
#include "bench/decode.h"
#include "bench/key.h"
#include "bench/pipeline.h"
#include "bench/shade.h"
#include "bench/tonemap.h"
#include "commands.h"
#include "rgbe/decoder.h"

namespace hdrcast {
namespace {

const std::vector<std::string> kStages = {"decode", "key", "tonemap", "shade", "pipeline"};

bool is_stage(const std::string& s) {
  return std::find(kStages.begin(), kStages.end(), s) != kStages.end();
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> args;
    bool json = false, no_peers = false;
    std::string markdown, plot;
    double seconds = 0.25;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("bench",
                                 "Error against run time for each stage and method (decode "
                                 "[FILE...], key, tonemap, shade, pipeline)");
  cmd->add_option("ARGS", o->args,
                  "Stages to run (default: all); after 'decode', RGBE files to measure");
  cmd->add_flag("--json", o->json, "Print one JSON array of rows instead of the Markdown table");
  cmd->add_option("--markdown", o->markdown, "Also write the table as Markdown to this file");
  cmd->add_option("--plot", o->plot, "Also write a plot of error against time (SVG) to this file");
  cmd->add_option("--seconds", o->seconds, "Minimum time per measurement")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_flag("--no-peers", o->no_peers, "Leave out stb_image and OpenImageIO");
  return {cmd, [o]() {
            std::vector<std::string> stages;
            std::vector<std::string> files;
            for (const std::string& a : o->args) {
              if (is_stage(a)) {
                stages.push_back(a);
              } else if (!stages.empty() && stages.back() == "decode") {
                files.push_back(a);
              } else {
                fmt::print(stderr,
                           "hdrcast bench: '{}' is not a stage (stages: decode, key, tonemap, "
                           "shade, pipeline)\n",
                           a);
                return kExitUsage;
              }
            }
            if (stages.empty()) stages.assign(kStages.begin(), kStages.end());
            std::vector<BenchRow> rows;
            for (const std::string& stage : stages) {
              if (stage == "pipeline") {
                auto r = bench_pipeline(o->seconds);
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
              std::vector<DecodeBenchInput> inputs;
              if (files.empty()) {
                inputs = default_decode_inputs();
              } else {
                RgbeDecoder probe(rgbe_kernels(KernelIsa::scalar));
                for (const std::string& f : files) {
                  DecodeBenchInput in;
                  in.name = f;
                  if (auto r = read_file_bytes(f, in.bytes, probe.max_file_bytes()); !r) {
                    fmt::print(stderr, "hdrcast bench: {}\n", r.error().message);
                    return kExitFailure;
                  }
                  inputs.push_back(std::move(in));
                }
              }
              DecodeBenchSettings settings;
              settings.min_seconds = o->seconds;
              settings.peers = !o->no_peers;
              auto stage_rows = bench_decode(inputs, settings);
              rows.insert(rows.end(), stage_rows.begin(), stage_rows.end());
            }
            if (o->json) {
              nlohmann::json j = nlohmann::json::array();
              for (const BenchRow& r : rows) j.push_back(r.to_json());
              fmt::print("{}\n", j.dump(2));
            } else {
              fmt::print("{}", bench_markdown(rows));
            }
            if (!o->markdown.empty()) std::ofstream(o->markdown) << bench_markdown(rows);
            if (!o->plot.empty()) std::ofstream(o->plot) << bench_svg(rows);
            return kExitOk;
          }};
}

}  // namespace hdrcast
