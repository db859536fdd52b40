#include "kinelog/fw/usb_link.hpp"

#include <cstring>

namespace kinelog::fw {

using protocol::Command;
using protocol::Status;

namespace {
constexpr std::uint8_t response_code(Command c) {
    return static_cast<std::uint8_t>(static_cast<std::uint8_t>(c) | protocol::kResponseBit);
}
}  // namespace

UsbLink::UsbLink(usb::UsbDevice& device, DeviceServices& services)
    : device_(device), services_(services) {
    device_.set_function(this);
}

void UsbLink::on_configured() { on_deconfigured(); }

void UsbLink::on_deconfigured() {
    // A reset or unplug ends every conversation; the recorder itself carries on.
    assembler_ = protocol::RequestAssembler{};
    has_pending_ = false;
    read_ = ReadStream{};
    if (live_) services_.set_live(false);
    live_ = false;
    tx_fill_ = tx_send_ = tx_count_ = 0;
    tx_in_flight_ = false;
    // An erase in progress continues (the flash must not be left half-erased); its
    // progress frames are simply not sent any more.
    erase_.active = false;
}

bool UsbLink::on_bulk_out(std::span<const std::uint8_t> packet) {
    if (assembler_.on_packet(packet, now_ms_) != protocol::RequestAssembler::Result::complete)
        return true;
    take_request(assembler_.decoded());
    return false;  // hold the pipe until this request is answered
}

void UsbLink::take_request(const protocol::Decoded& d) {
    pending_.header = d.header;
    pending_.status = d.status;
    pending_.header_readable = d.header_readable;
    pending_.length = d.payload.size();
    if (!d.payload.empty())
        std::memcpy(pending_.payload.data(), d.payload.data(), d.payload.size());
    has_pending_ = true;
}

void UsbLink::on_bulk_in_done() {
    if (!tx_in_flight_) return;
    tx_in_flight_ = false;
    tx_send_ = (tx_send_ + 1) % kLinkTxBuffers;
    --tx_count_;
}

void UsbLink::tx_commit(std::size_t length) {
    tx_length_[tx_fill_] = length;
    tx_fill_ = (tx_fill_ + 1) % kLinkTxBuffers;
    ++tx_count_;
}

void UsbLink::respond(std::uint8_t code, std::uint16_t sequence, Status status,
                      std::span<const std::uint8_t> payload) {
    const std::size_t n = protocol::encode_frame(tx_[tx_fill_], code, sequence, status, payload);
    tx_commit(n);
}

void UsbLink::task(std::uint32_t now_ms) {
    now_ms_ = now_ms;
    if (!device_.configured()) return;
    if (!has_pending_ &&
        assembler_.on_tick(now_ms) == protocol::RequestAssembler::Result::timed_out) {
        take_request(assembler_.decoded());
        device_.resume_out();  // nothing was held: the transfer never ended
    }
    pump_send();
    if (has_pending_ && tx_free()) {
        deferred_ = false;
        handle(pending_);
        if (!deferred_) {
            has_pending_ = false;
            device_.resume_out();
        }
    }
    pump_erase();
    pump_read();
    pump_live();
    pump_send();
}

void UsbLink::pump_send() {
    if (tx_in_flight_ || tx_count_ == 0 || device_.send_busy()) return;
    if (device_.send(std::span<const std::uint8_t>(tx_[tx_send_].data(), tx_length_[tx_send_])))
        tx_in_flight_ = true;
}

void UsbLink::handle(const Request& r) {
    const std::uint8_t code = static_cast<std::uint8_t>(r.header.code | protocol::kResponseBit);
    const std::uint16_t seq = r.header.sequence;
    if (r.status != Status::ok) {
        // A frame we could not read at all is answered with code 0x80, sequence 0.
        respond(r.header_readable ? code : protocol::kResponseBit, r.header_readable ? seq : 0,
                r.status);
        return;
    }
    if ((r.header.code & protocol::kResponseBit) != 0 || r.header.code == 0 ||
        r.header.code > protocol::kLastCommand) {
        respond(code, seq, Status::unknown_command);
        return;
    }
    const auto cmd = static_cast<Command>(r.header.code);
    const std::span<const std::uint8_t> payload(r.payload.data(), r.length);
    const bool recording = services_.recording();
    const bool erasing = erase_.active || services_.erasing();

    if (cmd == Command::cancel) {
        if (!payload.empty()) return respond(code, seq, Status::bad_argument);
        if (read_.active) {
            read_.end = read_.next;  // stop after the chunk in flight; answer then
            read_.cancel_reply = true;
            read_.cancel_sequence = seq;
            return;
        }
        return respond(code, seq, Status::ok);
    }
    // One stream at a time: anything but identify while a read runs is "busy".
    if (read_.active && cmd != Command::identify) return respond(code, seq, Status::busy);
    if ((cmd == Command::list_sessions || cmd == Command::read_log || cmd == Command::erase) &&
        !erasing && services_.flash_settling()) {
        deferred_ = true;  // answered once the log's own flash work is done
        return;
    }

    switch (cmd) {
        case Command::identify: {
            if (!payload.empty()) return respond(code, seq, Status::bad_argument);
            protocol::Identity id = services_.identity();
            if (read_.active) id.state = protocol::DeviceState::streaming;
            if (erasing) id.state = protocol::DeviceState::erasing;
            std::array<std::uint8_t, protocol::kIdentitySize> b{};
            protocol::encode_identity(b, id);
            return respond(code, seq, Status::ok, b);
        }
        case Command::get_time: {
            if (!payload.empty()) return respond(code, seq, Status::bad_argument);
            std::int64_t t = 0;
            if (!services_.time_ms(t)) return respond(code, seq, Status::io_error);
            std::array<std::uint8_t, 8> b{};
            protocol::put_u64(b.data(), static_cast<std::uint64_t>(t));
            return respond(code, seq, Status::ok, b);
        }
        case Command::set_time: {
            if (payload.size() != 8) return respond(code, seq, Status::bad_argument);
            if (recording || erasing) return respond(code, seq, Status::busy);
            const auto t = static_cast<std::int64_t>(protocol::get_u64(payload.data()));
            if (t < 0) return respond(code, seq, Status::out_of_range);
            return respond(code, seq, services_.set_time_ms(t));
        }
        case Command::get_config: {
            if (!payload.empty()) return respond(code, seq, Status::bad_argument);
            std::array<std::uint8_t, protocol::kConfigSize> b{};
            protocol::encode_config(b, services_.config());
            return respond(code, seq, Status::ok, b);
        }
        case Command::set_config: {
            if (recording || erasing) return respond(code, seq, Status::busy);
            protocol::Config c;
            if (!protocol::decode_config(payload, c))
                return respond(code, seq, Status::bad_argument);
            return respond(code, seq, services_.set_config(c));
        }
        case Command::start_recording:
            if (!payload.empty()) return respond(code, seq, Status::bad_argument);
            if (recording || erasing) return respond(code, seq, Status::busy);
            return respond(code, seq, services_.start_recording());
        case Command::stop_recording:
            if (!payload.empty()) return respond(code, seq, Status::bad_argument);
            return respond(code, seq, recording ? services_.stop_recording() : Status::ok);
        case Command::list_sessions: {
            if (payload.size() != 2) return respond(code, seq, Status::bad_argument);
            if (erasing) return respond(code, seq, Status::busy);
            const std::uint16_t first = protocol::get_u16(payload.data());
            protocol::SessionPage page;
            page.total = services_.session_count();
            page.first = first;
            if (first > page.total) return respond(code, seq, Status::out_of_range);
            const std::size_t left = page.total - first;
            page.count = static_cast<std::uint16_t>(
                left < protocol::kSessionsPerPage ? left : protocol::kSessionsPerPage);
            for (std::uint16_t i = 0; i < page.count; ++i)
                if (!services_.session(static_cast<std::uint16_t>(first + i), page.sessions[i]))
                    return respond(code, seq, Status::io_error);
            std::array<std::uint8_t, 6 + protocol::kSessionsPerPage * protocol::kSessionInfoSize>
                b{};
            const std::size_t n = protocol::encode_session_page(b, page);
            return respond(code, seq, Status::ok, std::span<const std::uint8_t>(b.data(), n));
        }
        case Command::read_log: {
            protocol::ReadRequest rq;
            if (!protocol::decode_read_request(payload, rq))
                return respond(code, seq, Status::bad_argument);
            if (recording || erasing) return respond(code, seq, Status::busy);
            const std::uint64_t end = static_cast<std::uint64_t>(rq.offset) + rq.length;
            if (end > services_.log_size()) return respond(code, seq, Status::out_of_range);
            if (rq.length == 0) return respond(code, seq, Status::ok);
            read_ = ReadStream{};
            read_.active = true;
            read_.sequence = seq;
            read_.next = rq.offset;
            read_.end = static_cast<std::uint32_t>(end);
            return;
        }
        case Command::erase: {
            protocol::EraseRequest rq;
            if (!protocol::decode_erase_request(payload, rq))
                return respond(code, seq, Status::bad_argument);
            if (recording || erasing) return respond(code, seq, Status::busy);
            std::uint32_t total = 0;
            const Status s = services_.start_erase(rq, total);
            if (s != Status::ok) return respond(code, seq, s);
            erase_ = EraseStream{true, seq, total, 0};
            protocol::EraseProgress p{0, total, false};
            std::array<std::uint8_t, protocol::kEraseProgressSize> b{};
            protocol::encode_erase_progress(b, p);
            return respond(code, seq, Status::ok, b);
        }
        case Command::live: {
            if (payload.size() != 1 || payload[0] > 1)
                return respond(code, seq, Status::bad_argument);
            live_ = payload[0] == 1;
            live_sequence_ = seq;
            services_.set_live(live_);
            return respond(code, seq, Status::ok);
        }
        case Command::cancel:
            break;  // handled above
    }
}

void UsbLink::pump_read() {
    // Fill every free buffer: this is the read-ahead that keeps the pipe busy while the
    // previous chunk drains (docs/protocol.md, "feeding it from the SPI flash").
#ifndef KINELOG_MUTANT_READ_AHEAD_ONE
    while (read_.active && tx_free() && !has_pending_) {
#else  // mutation check only (docs/testing.md): no read-ahead, a chunk read once the last left
    while (read_.active && tx_count_ == 0 && !has_pending_) {
#endif
        const std::uint8_t code = response_code(Command::read_log);
        if (read_.next >= read_.end) {
            read_.active = false;
            if (read_.cancel_reply)
                respond(response_code(Command::cancel), read_.cancel_sequence, Status::ok);
            return;
        }
        const std::uint32_t left = read_.end - read_.next;
        const std::size_t n = left < protocol::kReadChunkSize ? left : protocol::kReadChunkSize;
        std::uint8_t* frame = tx_fill_buffer();
        std::uint8_t* payload = frame + protocol::kHeaderSize;
        protocol::put_u32(payload, read_.next);
        const Status s = services_.read_log(read_.next, payload + 4, n);
        if (s == Status::busy) return;  // the flash is working: next pass
        if (s != Status::ok) {
            read_.active = false;
            respond(code, read_.sequence, s);
            return;
        }
        const std::size_t size = protocol::encode_frame(
            std::span<std::uint8_t>(frame, protocol::kMaxResponseFrame), code, read_.sequence,
            Status::ok, std::span<const std::uint8_t>(payload, 4 + n));
        tx_commit(size);
        read_.next += static_cast<std::uint32_t>(n);
    }
}

void UsbLink::pump_erase() {
    if (!services_.erasing() && !erase_.active) return;
    std::uint32_t done = 0;
    bool finished = false;
    const Status s = services_.poll_erase(done, finished);
    if (!erase_.active) return;  // nobody listening (the host went away)
    if (!tx_free()) return;      // report at the next pass; the erase went on anyway
    const std::uint8_t code = response_code(Command::erase);
    if (s != Status::ok && s != Status::busy) {
        erase_.active = false;
        respond(code, erase_.sequence, s);
        return;
    }
    if (finished || done >= erase_.reported + kEraseProgressEverySectors) {
        erase_.reported = done;
        protocol::EraseProgress p{done, erase_.total, finished};
        std::array<std::uint8_t, protocol::kEraseProgressSize> b{};
        protocol::encode_erase_progress(b, p);
        respond(code, erase_.sequence, Status::ok, b);
        if (finished) erase_.active = false;
    }
}

void UsbLink::pump_live() {
    if (!live_ || read_.active || !tx_free()) return;
    protocol::LiveBatch batch;
    services_.take_live(batch);
    if (batch.count == 0) return;
    std::uint8_t* frame = tx_fill_buffer();
    std::uint8_t* payload = frame + protocol::kHeaderSize;
    const std::size_t n = protocol::encode_live_batch(
        std::span<std::uint8_t>(payload, protocol::kMaxResponsePayload), batch);
    tx_commit(protocol::encode_frame(std::span<std::uint8_t>(frame, protocol::kMaxResponseFrame),
                                     response_code(Command::live), live_sequence_, Status::ok,
                                     std::span<const std::uint8_t>(payload, n)));
}

}  // namespace kinelog::fw
