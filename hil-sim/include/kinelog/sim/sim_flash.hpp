// The firmware's Flash interface over the NOR model, sending the command sequences the
// W25Q driver sends on SPI2 (9Fh to identify, B7h for parts over 16 MiB, 06h before
// each 02h/20h, 05h to poll, B9h/ABh power-down), with the same timeouts: an operation
// still busy past its datasheet maximum is reported as a timeout.
//
// With an SPI clock set, every read (03h/13h) takes its time on the bus: the command
// byte, 3 or 4 address bytes and the data bytes, 8 clocks each, no dummy cycles (the
// W25Q's Read Data instruction). The MCU waits for the transfer (the driver polls SPI2
// byte by byte), so the read moves virtual time on by it: whatever the main loop does
// after a read happens that much later (Simulation::run_until).
#pragma once

#include <cstdint>

#include "kinelog/fw/flash.hpp"
#include "kinelog/sim/nor_flash.hpp"
#include "kinelog/sim/virtual_clock.hpp"

namespace kinelog::sim {

class SimFlash final : public fw::Flash {
  public:
    SimFlash(NorFlashChip& chip, VirtualClock& clock, NorTimes times = {})
        : chip_(chip), clock_(clock), times_(times) {}

    fw::FlashStatus init(fw::FlashInfo& info) override;
    fw::FlashStatus read(std::uint32_t address, std::uint8_t* out, std::size_t length) override;
    fw::FlashStatus start_program(std::uint32_t address, const std::uint8_t* data,
                                  std::size_t length) override;
    fw::FlashStatus start_erase_sector(std::uint32_t address) override;
    fw::FlashStatus poll() override;
    void power_down() override;
    void wake_up() override;

    /// Virtual time at which the operation in flight will be done (for the simulation
    /// loop to sleep until), or 0 when idle.
    std::uint64_t busy_until_us() const;

    /// The SPI clock reads are timed at (Hz); 0: reads take no time (the default).
    void set_read_clock_hz(std::uint32_t hz) { read_clock_hz_ = hz; }
    std::uint32_t read_clock_hz() const { return read_clock_hz_; }
    /// Every read's bus time so far, in nanoseconds, and the number of timed reads.
    std::uint64_t read_time_ns() const { return read_time_ns_total_; }
    std::uint64_t reads() const { return reads_; }

  private:
    NorFlashChip& chip_;
    VirtualClock& clock_;
    NorTimes times_;
    std::uint32_t size_bytes_ = 0;
    std::uint64_t deadline_us_ = 0;
    bool powered_down_ = false;
    bool four_byte_ = false;
    std::uint32_t read_clock_hz_ = 0;
    std::uint64_t read_owed_ = 0;  // bus clocks x 1e6 not yet a whole microsecond
    std::uint64_t read_time_ns_total_ = 0;
    std::uint64_t reads_ = 0;
};

}  // namespace kinelog::sim
