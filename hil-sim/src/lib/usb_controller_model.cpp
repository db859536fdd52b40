#include "kinelog/sim/usb_controller_model.hpp"

#include <cstring>

namespace kinelog::sim {

using fw::usb::Event;
using fw::usb::EventType;

void UsbControllerModel::push(const Event& e) {
    if (!events_.push_from_isr(e)) ++event_overruns_;
}

void UsbControllerModel::open_endpoint(std::uint8_t address, std::uint16_t max_packet) {
    Endpoint& ep = endpoints_[slot(address)];
    ep = Endpoint{};
    ep.open = true;
    ep.max_packet = max_packet;
}

void UsbControllerModel::close_endpoints() {
    for (std::size_t i = 2; i < endpoints_.size(); ++i) endpoints_[i] = Endpoint{};
}

bool UsbControllerModel::start_transfer(std::uint8_t address, std::uint8_t* buffer,
                                        std::uint16_t length) {
    const std::size_t s = slot(address);
    if (s >= endpoints_.size()) return false;
    Endpoint& ep = endpoints_[s];
    if (s >= 2 && !ep.open) return false;
    if (ep.armed) return false;
    ep.armed = true;
    ep.buffer = buffer;
    ep.length = length;
    ep.done = 0;
    ep.armed_at_us = device_clock_ != nullptr ? device_clock_->now_us() : 0;
    if (s < 2) ep.max_packet = 64;
    return true;
}

void UsbControllerModel::stall(std::uint8_t address) {
    Endpoint& ep = endpoints_[slot(address)];
    ep.stalled = true;
    ep.armed = false;
}

void UsbControllerModel::clear_stall(std::uint8_t address) {
    Endpoint& ep = endpoints_[slot(address)];
    ep.stalled = false;
    ep.armed = false;  // the transfer in flight is lost with the halt
}

void UsbControllerModel::bus_reset() {
    address_ = 0;
    pending_address_ = -1;
    close_endpoints();
    endpoints_[0] = Endpoint{};
    endpoints_[1] = Endpoint{};
    endpoints_[0].open = endpoints_[1].open = true;
    push(Event{EventType::bus_reset, 0, 0, {}});
}

void UsbControllerModel::detach() {
    close_endpoints();
    push(Event{EventType::detached, 0, 0, {}});
}

void UsbControllerModel::setup(const std::array<std::uint8_t, 8>& packet) {
    // A SETUP cancels whatever EP0 was doing (the OTG core flushes EP0 too).
    endpoints_[0].armed = endpoints_[1].armed = false;
    endpoints_[0].stalled = endpoints_[1].stalled = false;
    ++packets_;
    Event e{EventType::setup, 0, 8, packet};
    push(e);
}

void UsbControllerModel::complete(std::uint8_t address, Endpoint& ep) {
    ep.armed = false;
    push(Event{EventType::transfer_complete, address, ep.done, {}});
    // SET_ADDRESS takes effect once its status stage (an EP0 IN) is done.
    if (address == 0x80 && pending_address_ >= 0) {
        address_ = static_cast<std::uint8_t>(pending_address_);
        pending_address_ = -1;
    }
}

Handshake UsbControllerModel::in_token(std::uint8_t endpoint, std::span<std::uint8_t> out,
                                       std::size_t& length) {
    length = 0;
    const std::uint8_t address = static_cast<std::uint8_t>(endpoint | 0x80);
    Endpoint& ep = endpoints_[slot(address)];
    if (!ep.open && slot(address) >= 2) return Handshake::stall;
    if (ep.stalled) return Handshake::stall;
    if (!ready(ep)) return Handshake::nak;
    const std::uint16_t left = static_cast<std::uint16_t>(ep.length - ep.done);
    const std::uint16_t n = left < ep.max_packet ? left : ep.max_packet;
    const std::size_t copy = n < out.size() ? n : out.size();
    if (copy > 0) std::memcpy(out.data(), ep.buffer + ep.done, copy);
    length = copy;
    ep.done = static_cast<std::uint16_t>(ep.done + n);
    ++packets_;
    // Done once every byte left, ending with a short (or zero-length) packet, or with
    // a full one when the armed length is an exact multiple (no ZLP is added here).
    if (ep.done >= ep.length) complete(address, ep);
    return Handshake::ack;
}

Handshake UsbControllerModel::out_token(std::uint8_t endpoint,
                                        std::span<const std::uint8_t> packet) {
    const std::uint8_t address = static_cast<std::uint8_t>(endpoint & 0x0F);
    Endpoint& ep = endpoints_[slot(address)];
    if (!ep.open && slot(address) >= 2) return Handshake::stall;
    if (ep.stalled) return Handshake::stall;
    if (!ready(ep)) return Handshake::nak;
    const std::uint16_t room = static_cast<std::uint16_t>(ep.length - ep.done);
    const std::size_t copy = packet.size() < room ? packet.size() : room;
    if (copy > 0) std::memcpy(ep.buffer + ep.done, packet.data(), copy);
    ep.done = static_cast<std::uint16_t>(ep.done + copy);
    ++packets_;
    if (packet.size() < ep.max_packet || ep.done >= ep.length) complete(address, ep);
    return Handshake::ack;
}

bool UsbControllerModel::armed(std::uint8_t endpoint) const {
    return ready(endpoints_[slot(endpoint)]);
}

}  // namespace kinelog::sim
