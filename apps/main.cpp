// apps/main.cpp — the beamrad command-line tool.
//
// Thin: it parses options with CLI11 (one file per subcommand,
// apps/<name>_command.cpp) and calls the libraries. Exit codes:
// 0 success, 1 bad input (file named with its line) or more than --max-memory,
// 2 bad usage, 130 / 143 `solve` stopped by SIGINT / SIGTERM (after writing its
// --checkpoint).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "pipeline/solve_job.h"  // Interrupted
#include "util/error.h"
#include "util/version.h"

int main(int argc, char** argv) {
  CLI::App app{"beamrad — radiosity for architectural scenes, with occluder-beam culling"};
  app.set_version_flag("--version", std::string("beamrad ") + beamrad::Version());
  app.require_subcommand(1);
  std::vector<std::unique_ptr<beamrad::apps::Command>> commands;
  commands.push_back(beamrad::apps::MakeSolveCommand());
  commands.push_back(beamrad::apps::MakeGenCommand());
  commands.push_back(beamrad::apps::MakeBenchCommand());
  commands.push_back(beamrad::apps::MakeViewCommand());
  for (auto& command : commands) command->Add(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, like every other error (CLI11 adds a "Run with --help" line).
    std::fprintf(stderr, "beamrad: usage error: %s (see --help)\n", e.what());
    return 2;
  }

  try {
    for (auto& command : commands)
      if (command->app()->parsed()) return command->Run();
  } catch (const beamrad::Interrupted& e) {
    std::fprintf(stderr, "beamrad: %s\n", e.what());
    return e.ExitCode();
  } catch (const beamrad::UsageError& e) {
    std::fprintf(stderr, "beamrad: usage error: %s\n", e.what());
    return 2;
  } catch (const beamrad::InputError& e) {
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  } catch (const beamrad::ResourceError& e) {  // more than --max-memory
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "beamrad: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
