// CRC-32C (Castagnoli), the checksum of the project's log records and protocol frames.
//
// Parameters (the "CRC-32C" / "CRC-32/ISCSI" entry of the Williams/Reveng catalogue):
// reflected polynomial 0x82F63B78 (normal form 0x1EDC6F41), initial value 0xFFFFFFFF,
// input and output reflected, final XOR 0xFFFFFFFF, check value crc("123456789") =
// 0xE3069283. Castagnoli's polynomial was chosen over the zlib CRC-32 because it keeps
// a Hamming distance of 4 up to far longer messages than our 4 KiB flash pages, and it is
// the one hardware CRC units (SSE4.2, ARMv8) compute, so host tools can verify fast.
//
// Table-driven, one byte per step, with the 1 KiB table computed at compile time and
// placed in flash (constexpr) on the target.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace kinelog::crc {

inline constexpr std::uint32_t kCrc32cPolyReflected = 0x82F63B78u;
#ifndef KINELOG_MUTANT_CRC_INIT
inline constexpr std::uint32_t kCrc32cInit = 0xFFFFFFFFu;
#else  // mutation check only (docs/testing.md): a wrong initial value
inline constexpr std::uint32_t kCrc32cInit = 0x00000000u;
#endif
inline constexpr std::uint32_t kCrc32cXorOut = 0xFFFFFFFFu;
inline constexpr std::uint32_t kCrc32cCheck = 0xE3069283u;  // of "123456789"

constexpr std::array<std::uint32_t, 256> make_crc32c_table() {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ kCrc32cPolyReflected : c >> 1;
        t[i] = c;
    }
    return t;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32cTable = make_crc32c_table();

/// Advances a raw (un-inverted) CRC register over bytes.
constexpr std::uint32_t crc32c_raw_update(std::uint32_t reg, std::span<const std::uint8_t> data) {
    for (const std::uint8_t b : data) reg = (reg >> 8) ^ kCrc32cTable[(reg ^ b) & 0xFFu];
    return reg;
}

/// CRC-32C of a whole buffer.
constexpr std::uint32_t crc32c(std::span<const std::uint8_t> data) {
    return crc32c_raw_update(kCrc32cInit, data) ^ kCrc32cXorOut;
}
inline std::uint32_t crc32c(const void* data, std::size_t size) {
    return crc32c(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data), size));
}

/// Incremental CRC-32C: feed pieces in order, read value() at any point (it does not
/// end the computation). Equal to crc32c() of the concatenation.
class Crc32c {
  public:
    constexpr Crc32c() = default;
    constexpr Crc32c& update(std::span<const std::uint8_t> data) {
        reg_ = crc32c_raw_update(reg_, data);
        return *this;
    }
    Crc32c& update(const void* data, std::size_t size) {
        return update(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data), size));
    }
    constexpr Crc32c& update(std::uint8_t byte) {
        reg_ = (reg_ >> 8) ^ kCrc32cTable[(reg_ ^ byte) & 0xFFu];
        return *this;
    }
    constexpr std::uint32_t value() const { return reg_ ^ kCrc32cXorOut; }
    constexpr void reset() { reg_ = kCrc32cInit; }

  private:
    std::uint32_t reg_ = kCrc32cInit;
};

}  // namespace kinelog::crc
