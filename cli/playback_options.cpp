// Scene loading and the shared command-line overrides.
#include "playback_options.h"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <string_view>

#include "finite_range.h"
#include "pipeline/path_choice.h"
#include "scene/live_param_table.h"

namespace hdrcast {

void add_playback_options(CLI::App* cmd, PlaybackOptions& o) {
  cmd->add_option("--fps", o.fps, "Frames per second")->check(finite_range(0.1, 1000.0));
  cmd->add_flag("--loop", o.loop, "Loop the sequence");
  cmd->add_flag("--no-loop", o.no_loop, "Play the sequence once");
  cmd->add_flag("--follow", o.follow,
                "Follow a sequence folder that grows while it plays (a renderer writing frames)");
  // The live parameters: one flag each, from the table, checked by its range.
  const auto specs = live_param_specs();
  o.live.assign(specs.size(), std::nullopt);
  for (size_t i = 0; i < specs.size(); ++i) {
    const LiveParamSpec& p = specs[i];
    const std::string unit = *p.unit ? fmt::format(" ({})", p.unit) : "";
    cmd->add_option(live_param_flag(p), o.live[i], fmt::format("{}{}", p.doc, unit))
        ->type_name(p.kind == LiveParamKind::mode      ? "MODE"
                    : p.kind == LiveParamKind::integer ? "INT"
                                                       : "NUMBER")
        ->check(CLI::Validator(
            [&p](std::string& text) {
              auto v = parse_live_value(p, text);
              return v ? std::string() : v.error().message;
            },
            live_param_range(p)));
  }
  cmd->add_option("--size", o.size, "Output size WxH (envmap scenes)");
  cmd->add_option("--max-frame-pixels", o.max_frame_pixels,
                  "Largest frame taken, in pixels (default 33554432, 8192x4096: about 2 GiB for "
                  "the decoded frames in flight); a larger one is skipped")
      ->check(CLI::Range(uint64_t(1), uint64_t(1) << 28));
  cmd->add_option("--frame-cache-mb", o.frame_cache_mb,
                  "Keep this many MiB of the JPEGs made and send them again when a frame comes "
                  "round unchanged (0: off; serve's default 128 a channel, render's and soak's 0)")
      ->check(finite_range(0.0, 65536.0));
  cmd->add_option(
         "--kernel", o.kernel,
         "auto (HDRCAST_KERNEL, else as measured on this machine), scalar, sse2, avx2 or avx512")
      ->check(CLI::IsMember({"auto", "scalar", "sse2", "avx2", "avx512"}));
}

std::string sample_library_path() {
  const std::filesystem::path source = HDRCAST_SOURCE_DIR;
  for (const auto& p : {source / "sample_sequences", std::filesystem::path("sample_sequences")}) {
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) return p.string();
  }
  return "sample_sequences";
}

Result<void> apply_overrides(const PlaybackOptions& o, Scene& s) {
  if (o.fps) s.fps = *o.fps;
  if (o.loop && o.no_loop) return Error{ErrorCode::usage, "--loop and --no-loop: choose one"};
  if (o.loop) s.loop = true;
  if (o.no_loop) s.loop = false;
  if (o.follow) s.follow = true;
  const auto specs = live_param_specs();
  for (size_t i = 0; i < o.live.size() && i < specs.size(); ++i) {
    if (!o.live[i]) continue;
    auto v = parse_live_value(specs[i], *o.live[i]);
    if (!v) return Error{ErrorCode::usage, live_param_flag(specs[i]) + ": " + v.error().message};
    set_live_value(specs[i], s, *v);
  }
  if (o.size) {
    int w = 0, h = 0;
    char x = 0;
    if (std::sscanf(o.size->c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 8 || h < 8 ||
        w > 8192 || h > 8192)
      return Error{
          ErrorCode::usage,
          fmt::format("--size: expected WxH between 8x8 and 8192x8192, got '{}'", *o.size)};
    if (s.view != ViewKind::envmap)
      return Error{
          ErrorCode::usage,
          fmt::format("--size: {} is a direct-view scene, played at its frames' own size", s.name)};
    s.envmap.width = w;
    s.envmap.height = h;
  }
  return {};
}

namespace {

// HDRCAST_KERNEL when it names a kernel (set, not empty, not "auto"), else null.
const char* kernel_named_by_environment() {
  const char* env = std::getenv("HDRCAST_KERNEL");
  return env && *env && std::string_view(env) != "auto" ? env : nullptr;
}

}  // namespace

Result<KernelIsa> resolve_kernel(const PlaybackOptions& o) {
  if (o.kernel != "auto") return resolve_kernel_isa(o.kernel);
  if (kernel_named_by_environment()) return default_kernel_isa();
  return measured_kernel_isa().isa;
}

std::string kernel_why(const PlaybackOptions& o) {
  if (o.kernel != "auto") return "--kernel " + o.kernel;
  if (const char* env = kernel_named_by_environment()) return std::string("HDRCAST_KERNEL=") + env;
  return measured_kernel_isa().why;
}

Result<Playback> resolve_playback(const PlaybackOptions& o) {
  auto scene = load_scene(o.scene);
  if (!scene) return scene.error();
  if (auto r = apply_overrides(o, *scene); !r) return r.error();
  auto isa = resolve_kernel(o);
  if (!isa) return isa.error();
  auto frames = resolve_frames(*scene);
  if (!frames) return frames.error();
  return Playback{std::move(*scene), std::move(*frames), *isa};
}

}  // namespace hdrcast
