#include "kinelog/sim/sim_flash.hpp"

namespace kinelog::sim {

using fw::FlashStatus;

FlashStatus SimFlash::init(fw::FlashInfo& info) {
    chip_.release_power_down();
    powered_down_ = false;
    // A chip still busy from before a reset (a warm reset mid-erase) must finish first.
    if ((chip_.read_status() & NorFlashChip::kStatusBusy) != 0) {
        return FlashStatus::busy;
    }
    const std::uint32_t id = chip_.read_jedec_id();
    const auto manufacturer = static_cast<std::uint8_t>(id >> 16);
    const auto device = static_cast<std::uint16_t>(id & 0xFFFFu);
    if (manufacturer != 0xEF || (device >> 8) != 0x40) {
        return FlashStatus::not_present;
    }
    const unsigned capacity = device & 0xFFu;
    unsigned log2 = 0;
    if (capacity >= 0x10 && capacity <= 0x19) {
        log2 = capacity;
    } else if (capacity >= 0x20 && capacity <= 0x21) {
        log2 = 26 + (capacity - 0x20);
    } else {
        return FlashStatus::not_present;
    }
    size_bytes_ = 1u << log2;
    info.jedec_manufacturer = manufacturer;
    info.jedec_device = device;
    info.size_bytes = size_bytes_;
    info.four_byte_addresses = size_bytes_ > (16u << 20);
    if (info.four_byte_addresses) {
        chip_.enter_4byte_mode();
    }
    four_byte_ = info.four_byte_addresses;
    return FlashStatus::ok;
}

FlashStatus SimFlash::read(std::uint32_t address, std::uint8_t* out, std::size_t length) {
    if (powered_down_) {
        return FlashStatus::io_error;
    }
    if (size_bytes_ == 0 || address >= size_bytes_ || length > size_bytes_ - address) {
        return FlashStatus::bad_address;
    }
    if ((chip_.read_status() & NorFlashChip::kStatusBusy) != 0) {
        return FlashStatus::busy;
    }
    const bool ok = chip_.read(address, {out, length});
    if (read_clock_hz_ != 0) {
        // 03h (13h on the 4-byte part) + address + data, 8 clocks a byte; the clock moves
        // on by whole microseconds, the fraction carried to the next read.
        const std::uint64_t bits = (1u + (four_byte_ ? 4u : 3u) + length) * 8u;
        read_time_ns_total_ += bits * 1'000'000'000u / read_clock_hz_;
        ++reads_;
        read_owed_ += bits * 1'000'000u;
        const std::uint64_t us = read_owed_ / read_clock_hz_;
        read_owed_ -= us * read_clock_hz_;
        clock_.advance_by(us);
    }
    return ok ? FlashStatus::ok : FlashStatus::io_error;
}

FlashStatus SimFlash::start_program(std::uint32_t address, const std::uint8_t* data,
                                    std::size_t length) {
    if (powered_down_) {
        return FlashStatus::io_error;
    }
    if (size_bytes_ == 0 || length == 0 || length > fw::kFlashPageSize || address >= size_bytes_ ||
        (address % fw::kFlashPageSize) + length > fw::kFlashPageSize) {
        return FlashStatus::bad_address;
    }
    if ((chip_.read_status() & NorFlashChip::kStatusBusy) != 0) {
        return FlashStatus::busy;
    }
    chip_.write_enable();
    if ((chip_.read_status() & NorFlashChip::kStatusWel) == 0) {
        return FlashStatus::io_error;
    }
    chip_.page_program(address, {data, length});
    deadline_us_ = clock_.now_us() + times_.program_max_us;
    return FlashStatus::ok;
}

FlashStatus SimFlash::start_erase_sector(std::uint32_t address) {
    if (powered_down_) {
        return FlashStatus::io_error;
    }
    if (size_bytes_ == 0 || address >= size_bytes_ || address % fw::kFlashSectorSize != 0) {
        return FlashStatus::bad_address;
    }
    if ((chip_.read_status() & NorFlashChip::kStatusBusy) != 0) {
        return FlashStatus::busy;
    }
    chip_.write_enable();
    if ((chip_.read_status() & NorFlashChip::kStatusWel) == 0) {
        return FlashStatus::io_error;
    }
    chip_.sector_erase(address);
    deadline_us_ = clock_.now_us() + times_.erase_max_us;
    return FlashStatus::ok;
}

FlashStatus SimFlash::poll() {
    if (powered_down_) {
        return FlashStatus::ok;
    }
    if ((chip_.read_status() & NorFlashChip::kStatusBusy) == 0) {
        return FlashStatus::ok;
    }
    return clock_.now_us() > deadline_us_ ? FlashStatus::timeout : FlashStatus::busy;
}

void SimFlash::power_down() {
    if (!powered_down_ && (chip_.read_status() & NorFlashChip::kStatusBusy) == 0) {
        chip_.power_down();
        powered_down_ = true;
    }
}

void SimFlash::wake_up() {
    if (powered_down_) {
        chip_.release_power_down();
        powered_down_ = false;
    }
}

std::uint64_t SimFlash::busy_until_us() const {
    return chip_.busy() ? chip_.current_op().end_us : 0;
}

}  // namespace kinelog::sim
