// radiosity/util/atomic_file.cpp — see atomic_file.h for the protocol.
#include "util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace beamrad {
namespace {

std::runtime_error CannotWrite(const std::string& path, int error_number) {
  return std::runtime_error("cannot write '" + path + "': " + std::strerror(error_number));
}

std::string TempPathFor(const std::string& path) {
  // A process-wide counter keeps concurrent writers in one process apart; the
  // pid keeps processes apart.
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path p(path);
  std::string name = p.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter.fetch_add(1)) + p.extension().string();
  return (p.parent_path() / name).string();
}

// Flushes the file's data (and, for a directory, its entries) to stable storage.
int FsyncPath(const std::string& path, bool directory) {
  int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return errno;
  int result = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return result;
}

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write) {
  if (path.empty()) throw std::runtime_error("cannot write '': empty file name");
  const std::string temp = TempPathFor(path);

  // Create the temporary first: this is where a missing or read-only directory
  // shows up, with the real errno, before any work is done.
  int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw CannotWrite(path, errno);
  struct stat existing;
  if (::stat(path.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)) {
    (void)::fchmod(fd, existing.st_mode & 07777);
  }
  ::close(fd);

  try {
    write(temp);
  } catch (...) {
    std::remove(temp.c_str());
    throw;
  }

  struct stat written;
  const bool exists = ::stat(temp.c_str(), &written) == 0;
  if (!exists || !S_ISREG(written.st_mode)) {
    const int error_number = exists ? EINVAL : errno;
    std::remove(temp.c_str());
    throw std::runtime_error("cannot write '" + path + "': the writer left no regular file (" +
                             std::strerror(error_number) + ")");
  }
  if (int error_number = FsyncPath(temp, false)) {
    std::remove(temp.c_str());
    throw CannotWrite(path, error_number);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    int error_number = errno;
    std::remove(temp.c_str());
    throw CannotWrite(path, error_number);
  }
  // Make the rename itself durable. Failure here is not reported: the new file
  // is complete and in place; only its survival of a power cut is in doubt.
  std::string dir = std::filesystem::path(path).parent_path().string();
  (void)FsyncPath(dir.empty() ? "." : dir, true);
}

void WriteStringAtomically(const std::string& path, const std::string& contents) {
  WriteFileAtomically(path, [&](const std::string& temp) {
    std::FILE* file = std::fopen(temp.c_str(), "wb");
    if (!file) throw CannotWrite(path, errno);
    size_t written = contents.empty() ? 0 : std::fwrite(contents.data(), 1, contents.size(), file);
    int write_error = (written != contents.size() || std::ferror(file)) ? (errno ? errno : EIO) : 0;
    if (std::fclose(file) != 0 && !write_error) write_error = errno ? errno : EIO;
    if (write_error) throw CannotWrite(path, write_error);
  });
}

void CreateParentDirectories(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw std::runtime_error("cannot create the folder of '" + path + "': " + error.message());
}

}  // namespace beamrad
