#pragma once
// An input stream over a gzip-compressed file (zlib's gzread), for gzip-compressed dumps
// (LAMMPS's `dump custom/gz`, or `gzip dump.lammpstrj`). Needs zlib: compiled only where
// RHEODEM_HAVE_ZLIB is defined, and the program links zlib (CMake: ZLIB::ZLIB).
#if defined(RHEODEM_HAVE_ZLIB)
#include <zlib.h>

#include <array>
#include <filesystem>
#include <istream>
#include <stdexcept>
#include <streambuf>
#include <string>

namespace rheodem::io {

class GzipInput : public std::istream {
 public:
  // (badbit raises: a corrupt or truncated file is an error, never an early end of the dump)
  explicit GzipInput(const std::filesystem::path& path) : std::istream(nullptr), buf_(path) {
    rdbuf(&buf_);
    exceptions(std::ios::badbit);
  }
  // Compressed bytes consumed so far (for progress over the file's size).
  long long compressed_offset() const { return buf_.offset(); }

 private:
  class Buf : public std::streambuf {
   public:
    explicit Buf(const std::filesystem::path& path) : name_(path.string()) {
      file_ = gzopen(path.c_str(), "rb");
      if (!file_) throw std::runtime_error(name_ + ": cannot open as gzip");
      gzbuffer(file_, 1 << 17);
    }
    Buf(const Buf&) = delete;
    Buf& operator=(const Buf&) = delete;
    ~Buf() override {
      if (file_) gzclose(file_);
    }
    long long offset() const { return file_ ? static_cast<long long>(gzoffset(file_)) : 0; }

   protected:
    int_type underflow() override {
      if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
      const int n = gzread(file_, data_.data(), static_cast<unsigned>(data_.size()));
      if (n < 0) {
        int code = 0;
        const char* why = gzerror(file_, &code);
        throw std::runtime_error(name_ + ": corrupt gzip data (" + std::string(why ? why : "?") + ")");
      }
      if (n == 0) {
        int code = Z_OK;
        gzerror(file_, &code);
        if (code != Z_OK) throw std::runtime_error(name_ + ": the gzip data end early (a truncated file)");
        return traits_type::eof();
      }
      setg(data_.data(), data_.data(), data_.data() + n);
      return traits_type::to_int_type(*gptr());
    }

   private:
    std::string name_;
    gzFile file_ = nullptr;
    std::array<char, 1 << 16> data_{};
  };
  Buf buf_;
};

}  // namespace rheodem::io
#endif
