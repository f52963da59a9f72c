#pragma once
// Checkpoint files: the whole state of a run, written atomically (io/atomic_file.hpp: temporary
// file, fsync, rename) so a crash or kill during the write never destroys the previous checkpoint.
// A checkpoint is data, never code: every length and value read from it is checked.
//
// Layout (little-endian, as the machine writes it):
//   magic "RHEODEMCKPT\0" (12 bytes) | format version u32 | kind string (what wrote it, e.g. the
//   simulator composition) | payload length u64 | payload | FNV-1a 64 checksum of the payload u64
// The reader checks every field and throws CheckpointError naming the problem (not a checkpoint,
// wrong version, other composition, truncated, checksum mismatch, trailing bytes); it never reads
// past the buffer, and every length read is bounded by the bytes that remain.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "rheodem/core/vec.hpp"
#include "rheodem/io/atomic_file.hpp"

namespace rheodem::io {

// Types stored as raw bytes: trivially copyable ones and Eigen's fixed-size arithmetic matrices
// (plain arrays of scalars, though Eigen declares its own copy constructor).
template <class T>
struct RawBytes : std::bool_constant<std::is_trivially_copyable_v<T>> {};
template <class S, int R, int C, int O, int MR, int MC>
struct RawBytes<Eigen::Matrix<S, R, C, O, MR, MC>> : std::bool_constant<std::is_arithmetic_v<S> && (R > 0) && (C > 0)> {};
template <class T>
concept Raw = RawBytes<T>::value;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr char checkpoint_magic[12] = {'R', 'H', 'E', 'O', 'D', 'E', 'M', 'C', 'K', 'P', 'T', '\0'};
inline constexpr std::uint32_t checkpoint_version = 1;

inline std::uint64_t fnv1a64(const std::uint8_t* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t k = 0; k < n; ++k) {
    h ^= p[k];
    h *= 0x100000001b3ULL;
  }
  return h;
}

// Appends trivially copyable values and vectors of them to a byte buffer.
class ByteWriter {
 public:
  template <Raw T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <Raw T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads what ByteWriter wrote; every read is bounds-checked.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, std::string what = "checkpoint")
      : p_(data), n_(size), what_(std::move(what)) {}
  template <Raw T>
  T get() {
    need(sizeof(T));
    T v{};
    std::memcpy(static_cast<void*>(&v), p_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <Raw T>
  std::vector<T> get_vector(std::size_t max_elements = SIZE_MAX) {
    const auto n = get<std::uint64_t>();
    if (n > max_elements || n > remaining() / sizeof(T))
      throw CheckpointError(what_ + ": corrupted (a field claims " + std::to_string(n) + " elements, more than the file holds)");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), p_ + at_, n * sizeof(T));  // data() may be null when empty
    at_ += n * sizeof(T);
    return v;
  }
  // Reads a vector that must have the size `v` already has (an accumulator of a known shape).
  template <Raw T>
  void get_vector_into(std::vector<T>& v, const char* what) {
    std::vector<T> got = get_vector<T>();
    if (got.size() != v.size())
      throw CheckpointError(what_ + ": " + what + " has " + std::to_string(got.size()) + " values, expected " +
                            std::to_string(v.size()));
    v = std::move(got);
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    if (n > remaining()) throw CheckpointError(what_ + ": corrupted (string longer than the file)");
    std::string s(reinterpret_cast<const char*>(p_ + at_), n);
    at_ += n;
    return s;
  }
  std::size_t remaining() const { return n_ - at_; }
  void expect_end() const {
    if (at_ != n_) throw CheckpointError(what_ + ": corrupted (" + std::to_string(n_ - at_) + " unexpected trailing bytes)");
  }

 private:
  void need(std::size_t k) const {
    if (k > n_ - at_) throw CheckpointError(what_ + ": truncated (needs " + std::to_string(k) + " more bytes)");
  }
  const std::uint8_t* p_;
  std::size_t n_, at_ = 0;
  std::string what_;
};

// Wraps a payload in the header and checksum.
inline std::vector<std::uint8_t> frame_checkpoint(const std::string& kind, const std::vector<std::uint8_t>& payload) {
  ByteWriter w;
  for (char c : checkpoint_magic) w.put(c);
  w.put(checkpoint_version);
  w.put_string(kind);
  w.put_vector(payload);
  w.put(fnv1a64(payload.data(), payload.size()));
  return w.bytes();
}

// Checks the header and checksum of a framed checkpoint; returns the payload.
// The payload of a checkpoint written by any of `kinds`; *matched (if given) becomes the index
// of the one it was written by. Anything else is refused, naming what it was written by.
inline std::vector<std::uint8_t> unframe_checkpoint(const std::vector<std::uint8_t>& file,
                                                    const std::vector<std::string>& kinds, const std::string& name,
                                                    std::size_t* matched) {
  if (file.size() < sizeof(checkpoint_magic) || std::memcmp(file.data(), checkpoint_magic, sizeof(checkpoint_magic)) != 0)
    throw CheckpointError(name + ": not a rheodem checkpoint (bad magic)");
  ByteReader r(file.data() + sizeof(checkpoint_magic), file.size() - sizeof(checkpoint_magic), name);
  const auto version = r.get<std::uint32_t>();
  if (version != checkpoint_version)
    throw CheckpointError(name + ": format version " + std::to_string(version) + ", this build reads version " +
                          std::to_string(checkpoint_version));
  const std::string got_kind = r.get_string();
  std::size_t k = 0;
  while (k < kinds.size() && kinds[k] != got_kind) ++k;
  if (k == kinds.size()) {
    std::string expected;
    for (const auto& e : kinds) expected += (expected.empty() ? "'" : ", '") + e + "'";
    throw CheckpointError(name + ": written by '" + got_kind + "', expected " + (kinds.size() > 1 ? "one of " : "") +
                          expected + " (another composition or program)");
  }
  if (matched) *matched = k;
  std::vector<std::uint8_t> payload = r.get_vector<std::uint8_t>();
  const auto sum = r.get<std::uint64_t>();
  r.expect_end();
  if (sum != fnv1a64(payload.data(), payload.size())) throw CheckpointError(name + ": checksum mismatch (corrupted)");
  return payload;
}
inline std::vector<std::uint8_t> unframe_checkpoint(const std::vector<std::uint8_t>& file, const std::string& kind,
                                                    const std::string& name = "checkpoint") {
  return unframe_checkpoint(file, std::vector<std::string>{kind}, name, nullptr);
}

// A checkpoint file's bytes; a directory, FIFO or device is refused at once with its name.
inline std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path,
                                                 std::uint64_t max_bytes = std::uint64_t{1} << 40) {
  return read_regular_file<CheckpointError>(path, max_bytes, "checkpoint");
}

}  // namespace rheodem::io
