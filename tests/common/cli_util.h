// tests/common/cli_util.h — shared helpers of the tests that run the beamrad
// executable: a scratch folder, reading a file whole, running a command with
// its stderr captured and its exit code decoded (128 + signal on a signal).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace beamrad::testing {

struct CommandResult {
  int exit_code = -1;
  std::string err;  ///< everything the command wrote to stderr
};

inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `command` (a shell command line without redirections) with stdout
/// discarded, stdin empty and stderr captured through `stderr_file`.
inline CommandResult RunCapturingStderr(const std::string& command,
                                        const std::filesystem::path& stderr_file) {
  const std::string cmd = command + " >/dev/null 2>\"" + stderr_file.string() + "\" </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = Slurp(stderr_file);
  std::filesystem::remove(stderr_file);
  return r;
}

/// The numeric rows of a CSV file whose first line must be `header` (checked
/// with EXPECT_EQ); every row must have `columns` fields (rows that do not are
/// reported and skipped).
inline std::vector<std::vector<double>> ReadNumericCsv(const std::string& path,
                                                       const std::string& header, size_t columns) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string field;
    std::vector<double> v;
    while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
    EXPECT_EQ(v.size(), columns) << line;
    if (v.size() == columns) rows.push_back(std::move(v));
  }
  return rows;
}

/// A fresh folder under the test temp dir, removed with everything in it.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag = "beamrad") {
    std::string pattern = ::testing::TempDir() + tag + "-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (!::mkdtemp(buffer.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = buffer.data();
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace beamrad::testing
