// A model of a full-speed USB device controller, implementing the firmware's controller
// interface (fw::usb::Controller) the way the OTG FS core behaves: transfers armed by
// the stack are moved one packet per token, NAK while nothing is armed, STALL while
// halted, events queued as the interrupt handler would queue them. The host side (the
// simulated bus, usb_bus.hpp) drives it token by token.
//
// Given the device's clock, a transfer is armed at the virtual instant the firmware
// armed it: a bus whose time (set_bus_time_us) is earlier still gets NAK. The main loop
// can run ahead of the bus (a pass that waited for flash reads, sim_flash.hpp), and what
// it armed after such a wait is not on the wire before the wait is over.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kinelog/fw/usb_controller.hpp"
#include "kinelog/sim/virtual_clock.hpp"

namespace kinelog::sim {

enum class Handshake : std::uint8_t { ack, nak, stall };

class UsbControllerModel final : public fw::usb::Controller {
  public:
    // --- fw::usb::Controller (the firmware side) ---------------------------------------
    fw::usb::EventQueue& events() override { return events_; }
    void connect() override { connected_ = true; }
    void disconnect() override { connected_ = false; }
    void set_address(std::uint8_t address) override { pending_address_ = address; }
    void open_endpoint(std::uint8_t address, std::uint16_t max_packet) override;
    void close_endpoints() override;
    bool start_transfer(std::uint8_t address, std::uint8_t* buffer, std::uint16_t length) override;
    void stall(std::uint8_t address) override;
    void clear_stall(std::uint8_t address) override;

    // --- the bus side ---------------------------------------------------------------------
    /// The device's clock, read when a transfer is armed (null: armed at once).
    void set_device_clock(const VirtualClock* clock) { device_clock_ = clock; }
    /// The bus's time, in the device's virtual time, for the tokens that follow.
    void set_bus_time_us(std::uint64_t t) { bus_time_us_ = t; }
    bool connected() const { return connected_; }
    std::uint8_t address() const { return address_; }

    /// Bus reset: address 0, every endpoint but EP0 closed, event to the stack.
    void bus_reset();
    /// Cable pulled: VBUS gone.
    void detach();
    /// SETUP token + 8 data bytes (always ACKed, clears an EP0 stall).
    void setup(const std::array<std::uint8_t, 8>& packet);
    /// IN token: on ack, `out` holds the packet (0..max packet bytes) in `length`.
    Handshake in_token(std::uint8_t endpoint, std::span<std::uint8_t> out, std::size_t& length);
    /// OUT token with its data packet.
    Handshake out_token(std::uint8_t endpoint, std::span<const std::uint8_t> packet);
    /// Whether an endpoint has a transfer armed (the bus skips endpoints that would NAK).
    bool armed(std::uint8_t endpoint) const;
    /// Packets moved, for the bus statistics.
    std::uint64_t packets() const { return packets_; }
    /// Events dropped because the queue was full (a stack that does not keep up).
    std::uint32_t event_overruns() const { return event_overruns_; }

  private:
    struct Endpoint {
        bool open = false;
        bool stalled = false;
        bool armed = false;
        std::uint16_t max_packet = 64;
        std::uint8_t* buffer = nullptr;
        std::uint16_t length = 0;
        std::uint16_t done = 0;
        std::uint64_t armed_at_us = 0;
    };
    static std::size_t slot(std::uint8_t address) {
        return static_cast<std::size_t>(((address & 0x0F) * 2) + ((address & 0x80) ? 1 : 0));
    }
    void push(const fw::usb::Event& e);
    void complete(std::uint8_t address, Endpoint& ep);
    bool ready(const Endpoint& ep) const {
        return ep.armed && (device_clock_ == nullptr || ep.armed_at_us <= bus_time_us_);
    }

    // EP0..EP3, OUT and IN of each.
    std::array<Endpoint, 8> endpoints_{};
    fw::usb::EventQueue events_;
    bool connected_ = false;
    std::uint8_t address_ = 0;
    int pending_address_ = -1;
    std::uint64_t packets_ = 0;
    std::uint32_t event_overruns_ = 0;
    const VirtualClock* device_clock_ = nullptr;
    std::uint64_t bus_time_us_ = 0;
};

}  // namespace kinelog::sim
