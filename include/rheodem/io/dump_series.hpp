#pragma once
// A series of LAMMPS/LIGGGHTS dumps read as one trajectory: several files (one file per frame,
// or a run split over restarts), glob patterns expanded here with std::filesystem (never by a
// shell), files in natural order ("dump.2000" before "dump.10000"), gzip-compressed files
// (name ending in .gz) where the build has zlib (RHEODEM_HAVE_ZLIB, io/gzip_istream.hpp).
// A frame that repeats the previous frame's timestep (a run's last frame written twice, or a
// restart that dumps its first step again) is skipped and counted; a timestep that goes back is
// an error: the files are not one trajectory in order. A frame cut off by the end of its file (a
// run killed while writing it) ends that file: it is skipped and reported by cut_off(), and the
// frames before it stand; a complete frame that is malformed stays an error.
#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rheodem/io/gzip_istream.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"

namespace rheodem::io {

// Natural order of names: runs of digits compare as numbers.
inline bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && std::isdigit(static_cast<unsigned char>(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(static_cast<unsigned char>(b[j1]))) ++j1;
      std::string x = a.substr(i, i1 - i), y = b.substr(j, j1 - j);
      x.erase(0, std::min(x.find_first_not_of('0'), x.size()));
      y.erase(0, std::min(y.find_first_not_of('0'), y.size()));
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = i1, j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

inline bool is_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// Each argument is a file, or a pattern (*, ?, [...]) in its last component that names the
// matching regular files of its directory in natural order. A pattern that matches nothing, a
// pattern in a directory component, or a missing file is a DumpError.
inline std::vector<std::filesystem::path> expand_dump_paths(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  for (const auto& a : args) {
    const fs::path p(a);
    if (!is_glob(a)) {
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) throw DumpError(a + ": no such file (a dump is a regular file)");
      out.push_back(p);
      continue;
    }
    const std::string pattern = p.filename().string();
    if (is_glob(p.parent_path().string()))
      throw DumpError(a + ": a pattern only in the file name is expanded, not in a directory");
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      std::error_code ec2;
      if (fnmatch(pattern.c_str(), name.c_str(), FNM_PERIOD) == 0 && fs::is_regular_file(it->path(), ec2))
        names.push_back(name);
    }
    if (ec) throw DumpError(a + ": cannot list " + dir.string() + ": " + ec.message());
    if (names.empty()) throw DumpError(a + ": the pattern matches no file");
    std::sort(names.begin(), names.end(), natural_less);
    for (const auto& n : names) out.push_back(p.parent_path() / n);
  }
  return out;
}

inline bool is_gzip_name(const std::filesystem::path& p) { return p.extension() == ".gz"; }

class DumpSeries {
 public:
  // Checks every file before the first frame is read: a missing file, or a .gz file in a build
  // without zlib, is refused here.
  explicit DumpSeries(std::vector<std::filesystem::path> files) : files_(std::move(files)) {
    if (files_.empty()) throw DumpError("no dump file given");
    for (const auto& f : files_) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(f, ec)) throw DumpError(f.string() + ": not a regular file (a dump is a text file)");
      total_bytes_ += std::filesystem::file_size(f, ec);
#if !defined(RHEODEM_HAVE_ZLIB)
      if (is_gzip_name(f))
        throw DumpError(f.string() + ": a gzip-compressed dump, and this build has no zlib (install zlib1g-dev and "
                                     "configure again, or gunzip the file)");
#endif
    }
  }

  // The next frame of the series, false after the last file's last frame.
  bool next(DumpFrame& f) {
    for (;;) {
      if (!reader_ && !open_next()) return false;
      bool got = false;
      try {
        got = reader_->next(f);
      } catch (const DumpError& e) {
        if (!e.cut_off()) throw;
        cut_off_.push_back(e.what());
        done_bytes_ += file_bytes();
        close();
        continue;
      } catch (const std::exception& e) {  // a corrupt gzip stream
        throw DumpError(std::string(e.what()) + " (after frame " + std::to_string(reader_->frames_read()) + ")");
      }
      if (!got) {
        done_bytes_ += file_bytes();
        close();
        continue;
      }
      if (last_timestep_ && f.timestep == *last_timestep_) {
        ++repeats_;
        continue;
      }
      if (last_timestep_ && f.timestep < *last_timestep_)
        throw DumpError(reader_->path() + ": frame " + std::to_string(reader_->frames_read()) + " has timestep " +
                        std::to_string(f.timestep) + ", before the previous frame's " + std::to_string(*last_timestep_) +
                        ": the files are not one trajectory in time order");
      last_timestep_ = f.timestep;
      ++frames_;
      return true;
    }
  }

  const std::vector<std::filesystem::path>& files() const { return files_; }
  std::size_t frames() const { return frames_; }    // frames returned
  std::size_t repeats() const { return repeats_; }  // frames skipped as repeats of a timestep
  // The frames skipped as cut off by the end of their file: each one's error (file, frame, line).
  const std::vector<std::string>& cut_off() const { return cut_off_; }
  std::uintmax_t total_bytes() const { return total_bytes_; }
  // Bytes of the files read so far (compressed bytes for gzip files).
  std::uintmax_t bytes_read() const { return done_bytes_ + (reader_ ? position() : 0); }
  // The file and the frame within it that next() returned last, for messages.
  std::string where() const {
    return reader_ ? reader_->path() + ", frame " + std::to_string(reader_->frames_read()) : "after the last file";
  }

 private:
  bool open_next() {
    if (index_ >= files_.size()) return false;
    const auto& p = files_[index_++];
#if defined(RHEODEM_HAVE_ZLIB)
    if (is_gzip_name(p)) {
      try {
        gz_ = std::make_unique<GzipInput>(p);
      } catch (const std::exception& e) {
        throw DumpError(e.what());
      }
      reader_.emplace(*gz_, p.string());
      return true;
    }
#endif
    plain_ = std::make_unique<std::ifstream>(p, std::ios::binary);
    if (!*plain_) throw DumpError(p.string() + ": cannot open");
    reader_.emplace(*plain_, p.string());
    return true;
  }
  std::uintmax_t position() const {
#if defined(RHEODEM_HAVE_ZLIB)
    if (gz_) return static_cast<std::uintmax_t>(std::max(0LL, gz_->compressed_offset()));
#endif
    if (plain_) {
      const auto pos = plain_->tellg();
      return pos < 0 ? file_bytes() : static_cast<std::uintmax_t>(pos);
    }
    return 0;
  }
  std::uintmax_t file_bytes() const {
    std::error_code ec;
    const auto n = std::filesystem::file_size(files_[index_ - 1], ec);
    return ec ? 0 : n;
  }
  void close() {
    reader_.reset();
    plain_.reset();
#if defined(RHEODEM_HAVE_ZLIB)
    gz_.reset();
#endif
  }

  std::vector<std::filesystem::path> files_;
  std::size_t index_ = 0, frames_ = 0, repeats_ = 0;
  std::uintmax_t total_bytes_ = 0, done_bytes_ = 0;
  std::optional<std::uint64_t> last_timestep_;
  std::vector<std::string> cut_off_;
  std::unique_ptr<std::ifstream> plain_;
#if defined(RHEODEM_HAVE_ZLIB)
  std::unique_ptr<GzipInput> gz_;
#endif
  std::optional<DumpReader> reader_;
};

}  // namespace rheodem::io
