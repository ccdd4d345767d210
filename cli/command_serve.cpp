// `hdrcast serve [SOURCE...] [--host H] [--port P] [--kiosk] [opts]`: the channels of the
// sources behind the HTTP service until SIGINT or SIGTERM.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <memory>
#include <optional>

#include "channels/channel_manager.h"
#include "channels/playlist.h"
#include "commands.h"
#include "finite_range.h"
#include "http/http_service.h"
#include "playback_options.h"
#include "scene/scene_library.h"

namespace hdrcast {

Command add_serve_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> sources;
    PlaybackOptions play;
    HttpOptions http;
    ChannelManagerOptions channels;
    double idle_stop_s = 30;
    double frame_cache_total_mb = double(ChannelManagerOptions{}.frame_cache_total_bytes >> 20);
    std::vector<std::string> playlist;
    std::optional<double> dwell_s;
    double head_time_s = 10, idle_s = 5;
    bool links_out = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("serve", "Play scenes to browsers as MJPEG over HTTP");
  cmd->add_option("SOURCE", o->sources,
                  "Scene file, sequence folder, .hdr file, printf pattern, or a library folder "
                  "whose scenes and sequence folders are each a channel (default: the sample "
                  "library)");
  add_playback_options(cmd, o->play);
  cmd->add_option("--host", o->http.host,
                  "Address to listen on (default 127.0.0.1: this machine only)");
  cmd->add_option("--port", o->http.port, "Port (0: any free port)")->check(CLI::Range(0, 65535));
  cmd->add_option("--unix", o->http.unix_path,
                  "Listen on this Unix socket instead of a port (for a proxy on the same host)");
  cmd->add_flag("--kiosk", o->http.kiosk, "The page shows the stream alone, full window");
  cmd->add_option("--max-clients", o->http.max_clients, "Streams at once; more get 503")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--default", o->channels.default_channel,
                  "The channel the routes at / play (default: the first)");
  cmd->add_option("--idle-stop", o->idle_stop_s,
                  "Stop a channel no one has watched for this many seconds (0: never)")
      ->check(finite_range(0.0, 86400.0));
  cmd->add_option("--max-active", o->channels.max_active, "Channels running at once")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--frame-cache-total-mb", o->frame_cache_total_mb,
                  "What all running channels' frame caches may hold together, in MiB (default "
                  "512); a frame that would pass it is not kept")
      ->check(finite_range(0.0, 1048576.0));
  cmd->add_option("--playlist", o->playlist,
                  "Channels the routes at / play in turn, as NAME,NAME,...: the kiosk page and "
                  "/stream.mjpg go from one to the next without reconnecting")
      ->delimiter(',');
  cmd->add_option("--dwell", o->dwell_s,
                  "Seconds each playlist item stays on (default: one pass of its sequence, at "
                  "least 10 s)")
      ->check(finite_range(0.1, 86400.0));
  cmd->add_option("--auth", o->http.auth,
                  "Require HTTP basic authentication, as user:password (for use off loopback)")
      ->check([](const std::string& v) {
        return v.find(':') == std::string::npos ? "expected user:password" : "";
      });
  cmd->add_option("--control-auth", o->http.control_auth,
                  "Require these credentials (user:password) to change parameters, pause, play "
                  "or seek; watching stays open (or under --auth)")
      ->check([](const std::string& v) {
        return v.find(':') == std::string::npos ? "expected user:password" : "";
      });
  cmd->add_option("--allow-origin", o->http.allow_origin,
                  "CORS: send Access-Control-Allow-Origin with this value (an origin, or *)")
      ->check([](const std::string& v) {
        return v.empty() || v.find_first_of("\r\n") != std::string::npos ? "expected an origin"
                                                                         : "";
      });
  cmd->add_option("--allow-host", o->http.allow_hosts,
                  "Host names a loopback server answers besides loopback ones (as NAME,NAME; * "
                  "for any): a proxy's public name; other names get 403 (DNS rebinding)")
      ->delimiter(',');
  cmd->add_option("--max-head", o->http.limits.head_bytes,
                  "Largest request head (request line and headers) in bytes; larger gets 431")
      ->check(CLI::Range(size_t(1024), size_t(1) << 20));
  cmd->add_option("--max-headers", o->http.limits.headers,
                  "Most header lines of a request; more gets 431")
      ->check(CLI::Range(8, 10000));
  cmd->add_option("--head-timeout", o->head_time_s,
                  "Seconds a client has to send a request head (and body) once it began; then 408")
      ->check(finite_range(0.5, 3600.0));
  cmd->add_option("--keep-alive", o->idle_s,
                  "Seconds an idle connection is kept open for its next request")
      ->check(finite_range(0.5, 3600.0));
  cmd->add_flag("--links-out-of-library", o->links_out,
                "Follow symbolic links in a library folder that lead out of it (by default they "
                "are skipped, and said so)");
  cmd->add_option("--web-root", o->http.web_root, "Serve the page from this folder (development)")
      ->check(CLI::ExistingDirectory);
  return {cmd, [o]() {
            auto fail = [](const Error& e) {
              fmt::print(stderr, "hdrcast serve: {}\n", e.message);
              return e.code == ErrorCode::usage ? kExitUsage : kExitFailure;
            };
            const bool samples = o->sources.empty();
            auto library = load_scene_library(
                samples ? std::vector{sample_library_path()} : o->sources, {}, o->links_out);
            if (!library) return fail(library.error());
            for (const std::string& why : library->skipped) spdlog::warn("skipped: {}", why);
            for (LibraryScene& c : library->scenes)
              if (auto r = apply_overrides(o->play, c.scene); !r) return fail(r.error());
            auto isa = resolve_kernel(o->play);
            if (!isa) return fail(isa.error());
            ChannelManagerOptions copt = o->channels;
            copt.isa = *isa;
            if (o->play.max_frame_pixels) copt.max_frame_pixels = *o->play.max_frame_pixels;
            copt.frame_cache_bytes = o->play.frame_cache_bytes(128);
            copt.frame_cache_total_bytes = size_t(o->frame_cache_total_mb * 1048576.0);
            copt.idle_stop = std::chrono::milliseconds(int64_t(o->idle_stop_s * 1000));
            if (samples && copt.default_channel.empty()) copt.default_channel = "sky-day";
            // SIGINT and SIGTERM go to this thread only (sigwait below): block them before any
            // thread starts.
            sigset_t signals;
            sigemptyset(&signals);
            sigaddset(&signals, SIGINT);
            sigaddset(&signals, SIGTERM);
            sigaddset(&signals, SIGHUP);
            pthread_sigmask(SIG_BLOCK, &signals, nullptr);

            ChannelManager channels(std::move(library->scenes), copt);
            if (auto r = channels.validate(); !r) return fail(r.error());
            std::vector<Channel*> items;
            for (const std::string& name : o->playlist) {
              Channel* c = channels.find(name);
              if (!c)
                return fail(Error{ErrorCode::usage,
                                  fmt::format("--playlist: no channel named '{}'", name)});
              items.push_back(c);
            }
            if (o->dwell_s && items.empty())
              return fail(Error{ErrorCode::usage, "--dwell: only with --playlist"});
            std::optional<std::chrono::milliseconds> dwell;
            if (o->dwell_s) dwell = std::chrono::milliseconds(int64_t(*o->dwell_s * 1000));
            std::unique_ptr<Playlist> playlist;
            if (!items.empty()) playlist = std::make_unique<Playlist>(channels, items, dwell);
            HttpOptions http_options = o->http;
            http_options.limits.head_time =
                std::chrono::milliseconds(int64_t(o->head_time_s * 1000));
            http_options.limits.idle = std::chrono::milliseconds(int64_t(o->idle_s * 1000));
            HttpService http(channels, http_options, playlist.get());
            auto port = http.bind();
            if (!port) return fail(port.error());
            for (const auto& c : channels.channels())
              spdlog::info("channel {}: {} ({} frames, {}x{}, {} fps)", c->name(),
                           c->entry().scene.source, c->entry().frame_count, c->entry().width,
                           c->entry().height, c->entry().scene.fps);
            spdlog::info("kernel {} ({}); default channel {}; at most {} running", to_string(*isa),
                         kernel_why(o->play), channels.default_channel().name(), copt.max_active);
            // The default channel (or the playlist's first) starts now: the first viewer of `/`
            // need not wait for it.
            if (playlist)
              playlist->start();
            else if (auto r = channels.use(channels.default_channel()); !r)
              spdlog::warn("channel {}: {}", channels.default_channel().name(), r.error().message);
            channels.start_idle_stopper();
            http.start();
            if (o->http.unix_path.empty())
              fmt::print("listening on http://{}:{}/\n", o->http.host, *port);
            else
              fmt::print("listening on unix:{} (HTTP)\n", o->http.unix_path);
            std::fflush(stdout);
            int sig = 0;
            sigwait(&signals, &sig);
            // SIGHUP too: a terminal that closes, or `systemctl reload`, stops the service
            // cleanly (its socket file removed); nothing is reloaded.
            spdlog::info("{}: stopping", sig == SIGHUP   ? "SIGHUP"
                                         : sig == SIGINT ? "SIGINT"
                                                         : "SIGTERM");
            http.stop();
            if (playlist) playlist->stop();
            channels.stop_all();
            return kExitOk;
          }};
}

}  // namespace hdrcast
