#pragma once
// CRC-32C (Castagnoli), the checksum that ends a state blob: it finds every single-bit
// error, every burst of up to 32 bits, and all but 2^-32 of other damage. Table-driven,
// one byte at a time: a blob of a default world (~10 kB) takes a few microseconds.

#include <array>
#include <cstddef>
#include <cstdint>

namespace millipede {

inline std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

}  // namespace millipede
