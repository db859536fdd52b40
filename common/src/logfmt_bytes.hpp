// Byte-level helpers of the log format: little-endian field access and CRC-32C
// (Castagnoli, reflected polynomial 0x82F63B78, init and final xor 0xFFFFFFFF; check
// value 0xE3069283 for "123456789").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace kinelog::logfmt::detail {

inline void put16(std::uint8_t* p, std::uint16_t v) {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t get16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get32(const std::uint8_t* p) {
    return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
           (std::uint32_t{p[3]} << 24);
}

inline constexpr std::uint32_t kCrc32cInit = 0xFFFFFFFFu;

inline constexpr std::array<std::uint32_t, 256> kCrc32cTable = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
        t[i] = c;
    }
    return t;
}();

/// Running CRC (no final xor).
inline std::uint32_t crc32c_update(std::uint32_t crc, const std::uint8_t* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) crc = kCrc32cTable[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
    return crc;
}
inline std::uint32_t crc32c(const std::uint8_t* data, std::size_t n) {
    return crc32c_update(kCrc32cInit, data, n) ^ kCrc32cInit;
}

}  // namespace kinelog::logfmt::detail
