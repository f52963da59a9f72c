#pragma once
// Files that are either written whole or not at all, and reads that refuse what is not a file.
//
// write_file_atomic writes PATH.tmp, checks every write, fsyncs it, renames it over PATH and
// fsyncs the directory: a full disk, a read-only directory or a crash leaves the previous PATH
// as it was, and any failure is an OutputError naming the file. AtomicTextFile is a text stream
// with the same guarantee, committed when complete.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rheodem::io {

// A write that did not reach the disk; the message names the file and the system's reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string errno_text() { return std::strerror(errno); }

inline void write_all(int fd, const char* data, std::size_t size, const std::string& name) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t k = ::write(fd, data + done, size - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) throw OutputError("cannot write " + name + ": " + (k < 0 ? errno_text() : "no progress"));
    done += static_cast<std::size_t>(k);
  }
}
}  // namespace detail

inline void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  // a new file, never one that is there: a symlink planted at PATH.tmp would otherwise be
  // written through (and then renamed into place)
  if (::unlink(tmp.c_str()) != 0 && errno != ENOENT)
    throw OutputError("cannot write " + path.string() + ": cannot remove the stale " + tmp.string() + ": " + detail::errno_text());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError("cannot write " + path.string() + ": cannot create " + tmp.string() + ": " + detail::errno_text());
  try {
    detail::write_all(fd, bytes.data(), bytes.size(), tmp.string());
    if (::fsync(fd) != 0) throw OutputError("cannot write " + tmp.string() + ": fsync: " + detail::errno_text());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const std::string err = detail::errno_text();
    ::unlink(tmp.c_str());
    throw OutputError("cannot write " + tmp.string() + ": close: " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = detail::errno_text();
    ::unlink(tmp.c_str());
    throw OutputError("cannot write " + path.string() + ": rename from " + tmp.string() + ": " + err);
  }
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {  // makes the rename itself durable; a directory that cannot be opened still has the file
    ::fsync(dfd);
    ::close(dfd);
  }
}
inline void write_file_atomic(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// Makes what was written to an appended file (a dump) durable, before a checkpoint that counts
// on its length.
inline void fsync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw OutputError("cannot open " + path.string() + " to sync it: " + detail::errno_text());
  const bool ok = ::fsync(fd) == 0;
  const std::string err = ok ? "" : detail::errno_text();
  ::close(fd);
  if (!ok) throw OutputError("cannot sync " + path.string() + ": " + err);
}

// A text output built in memory and written atomically by commit(); without commit() nothing
// is written (an exception while the text is built leaves the previous file).
class AtomicTextFile : public std::ostringstream {
 public:
  explicit AtomicTextFile(std::filesystem::path path) : path_(std::move(path)) {}
  void commit() {
    if (fail()) throw OutputError("cannot write " + path_.string() + ": formatting failed");
    write_file_atomic(path_, view());
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The bytes of a regular file of at most max_bytes. A directory, FIFO, device (/dev/zero) or
// socket is refused at once with its name and kind, before anything is read.
template <class Error = std::runtime_error>
std::vector<std::uint8_t> read_regular_file(const std::filesystem::path& path, std::uint64_t max_bytes,
                                            const std::string& what = "file") {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // O_NONBLOCK: a FIFO does not block the open
  if (fd < 0) throw Error("cannot open " + what + " " + path.string() + ": " + detail::errno_text());
  struct ::stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* kind = S_ISDIR(st.st_mode)   ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw Error(what + " " + path.string() + " is " + kind + ", not a regular file");
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    ::close(fd);
    throw Error(what + " " + path.string() + " is " + std::to_string(size) + " bytes, more than the " +
                std::to_string(max_bytes) + " allowed");
  }
  std::vector<std::uint8_t> bytes(size);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t k = ::read(fd, bytes.data() + done, size - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      const std::string err = k < 0 ? detail::errno_text() : "the file shrank while it was read";
      ::close(fd);
      throw Error("cannot read " + what + " " + path.string() + ": " + err);
    }
    done += static_cast<std::size_t>(k);
  }
  ::close(fd);
  return bytes;
}

}  // namespace rheodem::io
