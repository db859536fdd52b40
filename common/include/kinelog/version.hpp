// Versions of the product and of every format and protocol defined in common/.
#pragma once

#include <cstdint>

namespace kinelog {

inline constexpr const char* kProductName = "kinelog";
inline constexpr std::uint8_t kVersionMajor = 0;
inline constexpr std::uint8_t kVersionMinor = 1;
inline constexpr std::uint8_t kVersionPatch = 0;
inline constexpr const char* kVersionString = "0.1.0";

}  // namespace kinelog
