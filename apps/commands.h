// apps/commands.h — the subcommands of the beamrad tool, one file each
// (apps/<name>_command.cpp). Each keeps its own option struct, adds its
// options to the CLI11 app and runs once parsed; the work itself is in the
// libraries (pipeline/ for solve and bench, generators/ for gen, display/ for
// view).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace beamrad::apps {

class Command {
 public:
  virtual ~Command() = default;
  /// The CLI11 subcommand (added by Add).
  CLI::App* app() const { return app_; }
  /// Adds the subcommand and its options to `parent`.
  virtual void Add(CLI::App& parent) = 0;
  /// Runs it once parsed; returns the exit code. Throws beamrad's errors
  /// (main maps them to exit codes).
  virtual int Run() = 0;

 protected:
  CLI::App* app_ = nullptr;
};

std::unique_ptr<Command> MakeSolveCommand();
std::unique_ptr<Command> MakeGenCommand();
std::unique_ptr<Command> MakeBenchCommand();
std::unique_ptr<Command> MakeViewCommand();

}  // namespace beamrad::apps
