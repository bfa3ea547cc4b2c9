// tests/io/io_test_util.h — helpers shared by the reader tests: scratch files
// under the test temp dir and the InputError message of a load.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "io/scene_io.h"
#include "util/error.h"

namespace beamrad::io_test {

/// A file `prefix + name` under the test temp dir holding `text`; returns its path.
inline std::string WriteTemp(const std::string& prefix, const std::string& name,
                             const std::string& text) {
  const std::string path = ::testing::TempDir() + prefix + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// The InputError message of loading `path`; fails the test if there is none.
inline std::string LoadError(const std::string& path, const LoadOptions& options = LoadOptions()) {
  try {
    std::vector<std::string> lines;
    LoadScene(path, options, &lines);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

}  // namespace beamrad::io_test

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)
