// The hdrcast executable: parses the command line and runs one subcommand.
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <vector>

#include "commands.h"

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("hdrcast"));  // stdout is for results
  CLI::App app{"hdrcast: plays Radiance HDR frame sequences to browsers as tone-mapped MJPEG"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hdrcast 0.1.0");
  const std::vector<hdrcast::Command> commands = {
      hdrcast::add_info_command(app),  hdrcast::add_decode_command(app),
      hdrcast::add_bench_command(app), hdrcast::add_generate_command(app),
      hdrcast::add_serve_command(app), hdrcast::add_render_command(app),
      hdrcast::add_soak_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help and --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "hdrcast: {}\n", e.what());
    return hdrcast::kExitUsage;
  }
  for (const auto& command : commands)
    if (command.app->parsed()) return command.run();
  return hdrcast::kExitUsage;
}
