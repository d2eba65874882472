#include "posecast/core/byte_io.h"

#include <cstring>
#include <utility>

namespace posecast {

void ByteWriter::UInt(uint64_t v, int size) {
  for (int i = 0; i < size; ++i)
    out_.push_back(static_cast<char>(static_cast<uint8_t>(v >> (8 * i))));
}

void ByteWriter::F32(float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  U32(u);
}

void ByteWriter::F64(double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  U64(u);
}

void ByteWriter::F32Array(const float* values, size_t n) {
  out_.reserve(out_.size() + 4 * n);
  for (size_t i = 0; i < n; ++i) F32(values[i]);
}

void ByteWriter::Str(std::string_view s) {
  U32(static_cast<uint32_t>(s.size()));
  Raw(s);
}

ByteReader::ByteReader(std::string_view bytes, size_t begin, std::string name)
    : bytes_(bytes), pos_(begin <= bytes.size() ? begin : bytes.size()), name_(std::move(name)) {}

bool ByteReader::Need(uint64_t n, const char* what) {
  if (!error_.empty()) return false;
  if (n > remaining()) {
    error_ = name_ + ": payload ends inside " + what + " at byte " + std::to_string(pos_) +
             " (needs " + std::to_string(n) + " more bytes, " + std::to_string(remaining()) +
             " left)";
    return false;
  }
  return true;
}

void ByteReader::Fail(const std::string& message) {
  if (error_.empty()) error_ = name_ + ": " + message;
}

uint64_t ByteReader::UInt(int size, const char* what) {
  if (!Need(size, what)) return 0;
  uint64_t v = 0;
  for (int i = 0; i < size; ++i)
    v |= static_cast<uint64_t>(static_cast<uint8_t>(bytes_[pos_ + i])) << (8 * i);
  pos_ += size;
  return v;
}

float ByteReader::F32(const char* what) {
  const uint32_t u = U32(what);
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

double ByteReader::F64(const char* what) {
  const uint64_t u = U64(what);
  double v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

bool ByteReader::F32Array(float* out, uint64_t n, const char* what) {
  // n * 4 may overflow: ask for one byte more than is left instead
  if (!Need(n <= remaining() / 4 ? n * 4 : remaining() + 1, what)) return false;
  for (uint64_t i = 0; i < n; ++i) out[i] = F32(what);
  return ok();
}

std::string ByteReader::Str(const char* what) {
  const uint32_t n = U32(what);
  return Raw(n, what);
}

std::string ByteReader::Raw(uint64_t n, const char* what) {
  if (!Need(n, what)) return {};
  std::string s(bytes_.substr(pos_, n));
  pos_ += n;
  return s;
}

}  // namespace posecast
