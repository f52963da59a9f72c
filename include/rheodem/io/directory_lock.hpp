#pragma once
// One writer per output directory: an exclusive flock on DIR/.rheodem.lock, held for the life
// of the object. The kernel releases it when the process ends in any way (kill -9 included), so
// a stale lock file never blocks a later run.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "rheodem/io/atomic_file.hpp"

namespace rheodem::io {

class DirectoryLock {
 public:
  // Throws OutputError when the lock file cannot be made, and std::runtime_error naming the
  // directory when another process holds it.
  explicit DirectoryLock(const std::filesystem::path& dir) {
    const std::filesystem::path file = dir / ".rheodem.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError("cannot create the lock file " + file.string() + ": " + detail::errno_text());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error("another run is writing into " + dir.string() +
                               " (it holds .rheodem.lock); wait for it to end or choose another directory");
    }
  }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_ = -1;
};

}  // namespace rheodem::io
