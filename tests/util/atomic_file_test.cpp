// tests/util/atomic_file_test.cpp — all-or-nothing writes (radiosity/atomic_file.h).
#include "util/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "tests/io/output_test_util.h"

namespace beamrad {
namespace {

using testing::ReadBytes;
using testing::ScratchDir;

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  ScratchDir dir;
  const std::string path = dir.File("report.txt");
  std::string seen_temp;
  WriteFileAtomically(path, [&](const std::string& temp) {
    seen_temp = temp;
    EXPECT_NE(temp, path);
    EXPECT_EQ(std::filesystem::path(temp).parent_path(), dir.path());
    EXPECT_EQ(std::filesystem::path(temp).extension(), ".txt");  // format-by-name writers
    EXPECT_TRUE(std::filesystem::exists(temp));                  // created before the callback
    EXPECT_FALSE(std::filesystem::exists(path));
    std::ofstream(temp) << "hello\n";
  });
  EXPECT_EQ(ReadBytes(path), "hello\n");
  EXPECT_FALSE(std::filesystem::exists(seen_temp));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"report.txt"});
}

TEST(AtomicFile, ThrowingWriterLeavesNoFileAndRethrows) {
  ScratchDir dir;
  const std::string path = dir.File("mesh.vtp");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& temp) {
                                     std::ofstream(temp) << "half a file";
                                     throw std::length_error("writer gave up");
                                   }),
               std::length_error);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(AtomicFile, ThrowingWriterKeepsThePreviousFile) {
  ScratchDir dir;
  const std::string path = dir.File("out.txt");
  WriteStringAtomically(path, "version 1");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& temp) {
                                     std::ofstream(temp) << "version 2, trunc";
                                     throw std::runtime_error("disk full");
                                   }),
               std::runtime_error);
  EXPECT_EQ(ReadBytes(path), "version 1");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, ReplacesAndKeepsPermissions) {
  ScratchDir dir;
  const std::string path = dir.File("out.txt");
  WriteStringAtomically(path, "old");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  WriteStringAtomically(path, std::string("new\0bytes", 9));
  EXPECT_EQ(ReadBytes(path), std::string("new\0bytes", 9));
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST(AtomicFile, MissingDirectoryNamesThePathAndTheReason) {
  ScratchDir dir;
  const std::string path = dir.File("no/such/dir/out.vtp");
  bool called = false;
  try {
    WriteFileAtomically(path, [&](const std::string&) { called = true; });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  }
  EXPECT_FALSE(called);
}

TEST(AtomicFile, ParentIsAFileNamesThePathAndTheReason) {
  ScratchDir dir;
  WriteStringAtomically(dir.File("plain"), "x");
  const std::string path = dir.File("plain/out.png");
  try {
    WriteStringAtomically(path, "data");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOTDIR)), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, WriterThatRemovesItsFileIsAnError) {
  ScratchDir dir;
  const std::string path = dir.File("out.txt");
  EXPECT_THROW(
      WriteFileAtomically(path, [](const std::string& temp) { std::remove(temp.c_str()); }),
      std::runtime_error);
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(AtomicFile, CreateParentDirectoriesMakesTheMissingFoldersOnly) {
  ScratchDir dir;
  const std::string path = dir.File("a/b/out.vtp");
  CreateParentDirectories(path);
  EXPECT_TRUE(std::filesystem::is_directory(dir.File("a/b")));
  EXPECT_FALSE(std::filesystem::exists(path));
  WriteStringAtomically(path, "x");
  CreateParentDirectories(path);              // already there: nothing to do
  CreateParentDirectories("plain-name.vtp");  // no folder
  WriteStringAtomically(dir.File("file"), "x");
  try {
    CreateParentDirectories(dir.File("file/sub/out.png"));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file/sub/out.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace beamrad
