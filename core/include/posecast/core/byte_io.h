// Little-endian binary encoding for posecast's own file formats (model files, feature caches):
// integers least significant byte first, floats as the little-endian bytes of their IEEE-754
// bit pattern, strings as a u32 byte count followed by the bytes. The encoding is the same on
// every host, whatever its byte order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace posecast {

/// Appends values to a byte string.
class ByteWriter {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) { UInt(v, 4); }
  void I32(int32_t v) { UInt(static_cast<uint32_t>(v), 4); }
  void U64(uint64_t v) { UInt(v, 8); }
  void F32(float v);
  void F64(double v);
  /// `n` floats, each as F32.
  void F32Array(const float* values, size_t n);
  /// u32 length, then the bytes.
  void Str(std::string_view s);
  /// The bytes as they are, no length.
  void Raw(std::string_view bytes) { out_.append(bytes.data(), bytes.size()); }

  const std::string& bytes() const { return out_; }
  std::string& bytes() { return out_; }

 private:
  void UInt(uint64_t v, int size);
  std::string out_;
};

/// Reads values from a byte string, checking bounds. The first read past the end fails the
/// reader: it returns zeros from then on and error() names the field that did not fit
/// ("<name>: payload ends inside <what> at byte N (needs K more bytes, M left)").
class ByteReader {
 public:
  /// Reads `bytes` from offset `begin`; `name` (e.g. the file's path) starts every error.
  ByteReader(std::string_view bytes, size_t begin, std::string name);

  uint8_t U8(const char* what) { return static_cast<uint8_t>(UInt(1, what)); }
  uint32_t U32(const char* what) { return static_cast<uint32_t>(UInt(4, what)); }
  int32_t I32(const char* what) {
    return static_cast<int32_t>(static_cast<uint32_t>(UInt(4, what)));
  }
  uint64_t U64(const char* what) { return UInt(8, what); }
  float F32(const char* what);
  double F64(const char* what);
  /// `n` floats into `out`; false (and nothing read) when they do not fit.
  bool F32Array(float* out, uint64_t n, const char* what);
  /// A u32 length, then that many bytes.
  std::string Str(const char* what);
  /// `n` bytes as they are.
  std::string Raw(uint64_t n, const char* what);

  /// True when `n` more bytes are left; else fails the reader naming `what`.
  bool Need(uint64_t n, const char* what);
  /// Fails the reader with "<name>: <message>" unless it failed already.
  void Fail(const std::string& message);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  size_t pos() const { return pos_; }
  size_t remaining() const { return bytes_.size() - pos_; }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  uint64_t UInt(int size, const char* what);

  std::string_view bytes_;
  size_t pos_;
  std::string name_;
  std::string error_;
};

}  // namespace posecast
