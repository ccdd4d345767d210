// `hdrcast serve [SCENE] [--host H] [--port P] [--kiosk] [opts]`: the pipeline behind the HTTP
// service until SIGINT or SIGTERM.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <csignal>

#include "commands.h"
#include "http/http_service.h"
#include "playback_options.h"

namespace hdrcast {

Command add_serve_command(CLI::App& app) {
  struct Options {
    PlaybackOptions play;
    HttpOptions http;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("serve", "Play a scene to browsers as MJPEG over HTTP");
  add_playback_options(cmd, o->play, false);
  cmd->add_option("--host", o->http.host,
                  "Address to listen on (default 127.0.0.1: this machine only)");
  cmd->add_option("--port", o->http.port, "Port (0: any free port)")->check(CLI::Range(0, 65535));
  cmd->add_flag("--kiosk", o->http.kiosk, "The page shows the stream alone, full window");
  cmd->add_option("--max-clients", o->http.max_clients, "Streams at once; more get 503")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--auth", o->http.auth,
                  "Require HTTP basic authentication, as user:password (for use off loopback)")
      ->check([](const std::string& v) {
        return v.find(':') == std::string::npos ? "expected user:password" : "";
      });
  cmd->add_option("--web-root", o->http.web_root, "Serve the page from this folder (development)")
      ->check(CLI::ExistingDirectory);
  return {cmd, [o]() {
            auto playback = resolve_playback(o->play);
            if (!playback) {
              fmt::print(stderr, "hdrcast serve: {}\n", playback.error().message);
              return playback.error().code == ErrorCode::usage ? kExitUsage : kExitFailure;
            }
            // SIGINT and SIGTERM go to this thread only (sigwait below): block them before any
            // thread starts.
            sigset_t signals;
            sigemptyset(&signals);
            sigaddset(&signals, SIGINT);
            sigaddset(&signals, SIGTERM);
            pthread_sigmask(SIG_BLOCK, &signals, nullptr);

            FrameHub hub;
            LiveParamsStore params(LiveParams::from_scene(playback->scene));
            PipelineOptions options;
            options.isa = playback->isa;
            Pipeline pipeline(playback->scene, playback->frames, options, hub, params);
            HttpService http(pipeline, hub, params, o->http);
            auto port = http.bind();
            if (!port) {
              fmt::print(stderr, "hdrcast serve: {}\n", port.error().message);
              return kExitFailure;
            }
            spdlog::info("scene {} ({} frames, {} fps), kernel {}", playback->scene.name,
                         playback->frames.size(), playback->scene.fps, to_string(playback->isa));
            spdlog::info("stages: {}", pipeline.plan().describe());
            pipeline.start();
            http.start();
            fmt::print("listening on http://{}:{}/\n", o->http.host, *port);
            std::fflush(stdout);
            int sig = 0;
            sigwait(&signals, &sig);
            spdlog::info("signal {}: stopping", sig);
            http.stop();
            pipeline.stop();
            return kExitOk;
          }};
}

}  // namespace hdrcast
