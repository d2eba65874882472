// Content hashes: FNV-1a 64 for keys and names (scenario text hashes, cache file names), CRC-32
// for checksums of posecast's binary files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace posecast {

/// FNV-1a, 64 bits (offset basis 0xcbf29ce484222325, prime 0x100000001b3) of the bytes.
uint64_t Fnv1a64(std::string_view bytes);
/// Fnv1a64 as 16 lowercase hex digits, e.g. "af63dc4c8601ec8c" for "a".
std::string Fnv1a64Hex(std::string_view bytes);
/// CRC-32 (IEEE 802.3 polynomial, reflected, as zlib's crc32) of `size` bytes.
uint32_t Crc32(const void* data, size_t size);
/// The CRC-32 of a stream continued by `size` more bytes, as zlib's crc32(crc, data, size):
/// Crc32Update(Crc32(a), b) == Crc32(a + b), and Crc32Update(0, b) == Crc32(b).
uint32_t Crc32Update(uint32_t crc, const void* data, size_t size);

}  // namespace posecast
