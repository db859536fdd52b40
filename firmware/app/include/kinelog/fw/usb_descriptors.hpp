// The logger's USB descriptors (USB 2.0 chapter 9, USB 3.2 9.6.2 for BOS, Microsoft OS
// 2.0 Descriptors Specification): a full-speed vendor-class device with one interface
// and two 64-byte bulk endpoints, and the MS OS 2.0 set that makes Windows bind WinUSB
// without a driver. The bytes are built at compile time, except the serial-number
// string, which comes from the MCU's unique id.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kinelog/fw/board.hpp"

namespace kinelog::fw::usb {

/// pid.codes: VID 0x1209 is pid.codes' own; PID 0x0001 is its *test* PID, free for
/// development and testing, not unique. A product for others needs its own PID.
inline constexpr std::uint16_t kUsbVendorId = 0x1209;
inline constexpr std::uint16_t kUsbProductId = 0x0001;

inline constexpr std::uint8_t kEp0MaxPacket = 64;
inline constexpr std::uint8_t kBulkOutEndpoint = 0x01;
inline constexpr std::uint8_t kBulkInEndpoint = 0x81;
inline constexpr std::uint16_t kBulkMaxPacket = 64;
inline constexpr std::uint8_t kConfigurationValue = 1;
inline constexpr std::uint8_t kInterfaceNumber = 0;

/// bRequest of the vendor request that returns the MS OS 2.0 descriptor set.
inline constexpr std::uint8_t kMsOsVendorCode = 0x20;
/// wIndex of that request (MS OS 2.0 spec, table 8: MS_OS_20_DESCRIPTOR_INDEX).
inline constexpr std::uint16_t kMsOs20DescriptorIndex = 0x07;

enum StringIndex : std::uint8_t {
    kStringLanguages = 0,
    kStringManufacturer = 1,
    kStringProduct = 2,
    kStringSerial = 3,
    kStringInterface = 4,
    kStringCount = 5,
};

inline constexpr std::size_t kDeviceDescriptorSize = 18;
inline constexpr std::size_t kConfigurationTotalSize = 9 + 9 + 7 + 7;
inline constexpr std::size_t kBosTotalSize = 5 + 28;
inline constexpr std::size_t kMsOs20SetSize = 10 + 20 + 132;
/// The longest string descriptor: 2 + 2 x 24 characters (the serial number).
inline constexpr std::size_t kMaxStringDescriptorSize = 2 + 2 * 32;

std::span<const std::uint8_t> device_descriptor();
std::span<const std::uint8_t> configuration_descriptor();
std::span<const std::uint8_t> bos_descriptor();
std::span<const std::uint8_t> ms_os20_descriptor_set();

/// The 24 upper-case hex digits of the unique id (bytes in address order).
std::array<char, 25> serial_number(const UniqueId& id);

/// Builds string descriptor `index` (UTF-16LE; index 0: the LANGID list, US English)
/// into `out`; returns its length, or 0 if there is no such string.
std::size_t string_descriptor(std::uint8_t index, const UniqueId& id,
                              std::span<std::uint8_t, kMaxStringDescriptorSize> out);

}  // namespace kinelog::fw::usb
