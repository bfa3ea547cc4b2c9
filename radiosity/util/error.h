// radiosity/util/error.h — the two kinds of failure a user can cause.
//
// InputError: the scene, sensor file or another input is malformed. The message
// names the file and, where known, the line, e.g. "room.obj:12: face index 9 out
// of range (8 vertices)". Tools exit with code 1.
// UsageError: the command line is wrong. Tools exit with code 2.
// ResourceError: the job cannot fit the machine (memory_budget.h: more than
// --max-memory). Tools exit with code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace beamrad {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  /// "file:line: message" (line omitted when 0).
  InputError(const std::string& file, int line, const std::string& message)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           message) {}
};

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

class ResourceError : public std::runtime_error {
 public:
  explicit ResourceError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace beamrad
