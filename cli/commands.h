// The hdrcast subcommands: each registers its options on the CLI11 app and runs when chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace hdrcast {

// Exit codes (docs/SPEC.md §3).
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// A subcommand added to the app, and what runs it after parsing (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};
Command add_info_command(CLI::App& app);
Command add_decode_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_generate_command(CLI::App& app);
Command add_serve_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_soak_command(CLI::App& app);

}  // namespace hdrcast
