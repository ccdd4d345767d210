// `hdrcast generate [NAME...] --out DIR`: writes sample sequences as RLE frames plus scene.json.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "commands.h"
#include "finite_range.h"
#include "generate/fit_picture.h"
#include "generate/sequence_generator.h"
#include "image_io/float_image_io.h"
#include "rgbe/writer.h"

namespace hdrcast {

Command add_generate_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> names;
    std::string out, size, from, as;
    int frames = 0;
    double fps = 0, stops = 0;
    uint64_t seed = 1;
    bool list = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("generate",
                                 "Write sample sequences (RGBE frames %04d.hdr and scene.json)");
  cmd->add_option("NAME", o->names, "Sequences to write (default: all; see --list)");
  cmd->add_option("--out", o->out, "Folder; each sequence goes to OUT/NAME");
  cmd->add_option(
      "--size", o->size,
      "Frame size WxH (default: the sequence's own, or --from's; a --from picture is cut to the "
      "aspect ratio and resampled)");
  cmd->add_option("--frames", o->frames, "Number of frames")->check(CLI::Range(1, 1000000));
  cmd->add_option("--fps", o->fps, "Frames per second")->check(finite_range(0.1, 1000.0));
  cmd->add_option("--stops", o->stops, "How far the exposure sweeps either way (sweep; default 8)")
      ->check(finite_range(0.01, 60.0));
  cmd->add_option("--seed", o->seed, "Seed; the same seed writes the same bytes");
  cmd->add_option("--from", o->from, "Build on this picture (.exr, .hdr, ...): orbit, sweep");
  cmd->add_option("--as", o->as, "Name of the output folder (one sequence only)");
  cmd->add_flag("--list", o->list, "List the sequences, one line each");
  return {cmd, [o]() {
            if (o->list) {
              for (const auto& g : sequence_generators())
                fmt::print("{:12} {}x{}, {} frames at {} fps{}: {}\n", g.name, g.width, g.height,
                           g.frames, g.fps, g.uses_source ? ", takes --from" : "", g.summary);
              return kExitOk;
            }
            if (o->out.empty()) {
              fmt::print(stderr, "hdrcast generate: --out is required\n");
              return kExitUsage;
            }
            std::vector<const SequenceGenerator*> chosen;
            for (const auto& n : o->names) {
              const SequenceGenerator* g = find_sequence_generator(n);
              if (!g) {
                fmt::print(stderr, "hdrcast generate: no sequence '{}' (see --list)\n", n);
                return kExitUsage;
              }
              chosen.push_back(g);
            }
            if (chosen.empty())
              for (const auto& g : sequence_generators()) chosen.push_back(&g);
            if (!o->as.empty() && chosen.size() != 1) {
              fmt::print(stderr,
                         "hdrcast generate: --as names one sequence's folder; give one NAME\n");
              return kExitUsage;
            }
            GeneratorRequest base;
            if (!o->size.empty()) {
              char x = 0;
              if (std::sscanf(o->size.c_str(), "%d%c%d", &base.width, &x, &base.height) != 3 ||
                  x != 'x' || base.width < 1 || base.height < 1 || base.width > 16384 ||
                  base.height > 16384) {
                fmt::print(stderr, "hdrcast generate: --size '{}': expected WxH, 1..16384 each\n",
                           o->size);
                return kExitUsage;
              }
            }
            base.frames = o->frames;
            base.fps = o->fps;
            base.seed = o->seed;
            base.stops = o->stops;
            FloatImage source;
            if (!o->from.empty()) {
              for (const auto* g : chosen)
                if (!g->uses_source) {
                  fmt::print(stderr, "hdrcast generate: '{}' does not take --from\n", g->name);
                  return kExitUsage;
                }
              if (auto r = read_float_image(o->from, source); !r) {
                fmt::print(stderr, "hdrcast generate: --from: {}\n", r.error().message);
                return kExitFailure;
              }
              if (o->size.empty()) {
                base.width = source.width;
                base.height = source.height;
              } else if (base.width != source.width || base.height != source.height) {
                FloatImage fitted;  // the centre cut to the size's aspect ratio, resampled
                fit_picture(source, base.width, base.height, fitted);
                source = std::move(fitted);
              }
              base.source = &source;
            }
            const bool tty = ::isatty(2);
            for (const SequenceGenerator* g : chosen) {
              const GeneratorRequest r = resolve_request(*g, base);
              const std::string name = o->as.empty() ? std::string(g->name) : o->as;
              const std::filesystem::path dir = std::filesystem::path(o->out) / name;
              std::error_code ec;
              std::filesystem::create_directories(dir, ec);
              if (ec) {
                fmt::print(stderr, "hdrcast generate: {}: {}\n", dir.string(), ec.message());
                return kExitFailure;
              }
              RgbeImage frame;
              for (int i = 0; i < r.frames; ++i) {
                g->render(r, i, frame);
                const std::string path = (dir / fmt::format("{:04d}.hdr", i)).string();
                if (auto w = write_rgbe_file(path, frame); !w) {
                  fmt::print(stderr, "hdrcast generate: {}\n", w.error().message);
                  return kExitFailure;
                }
                if (tty) fmt::print(stderr, "\r{}: frame {}/{}", name, i + 1, r.frames);
              }
              Scene scene;
              scene.name = name;
              scene.frames = "%04d.hdr";
              scene.fps = r.fps;
              g->configure(r, scene);
              std::ofstream(dir / "scene.json") << scene_to_json(scene) << "\n";
              fmt::print(stderr, "{}{}: {} frames of {}x{} in {}\n", tty ? "\r" : "", name,
                         r.frames, r.width, r.height, dir.string());
            }
            return kExitOk;
          }};
}

}  // namespace hdrcast
