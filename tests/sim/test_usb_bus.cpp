// The simulated logger on the simulated bus, driven with URBs directly (no libusb): the
// firmware's USB stack enumerates, answers control requests and protocol frames, streams
// the log at no more than 19 packets per frame, and gives every URB back when unplugged;
// the download's read-ahead keeps the bus full while each chunk's read takes its SPI time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "kinelog/fw/usb_descriptors.hpp"
#include "kinelog/protocol.hpp"
#include "kinelog/sim/usb_bus.hpp"

using namespace kinelog;
using sim::Urb;
using sim::UrbType;

namespace {

std::shared_ptr<Urb> wait_for(sim::UsbBus& bus, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end)
        if (auto u = bus.reap(10'000)) return u;
    return nullptr;
}

struct UsbBusTest : ::testing::Test {
    sim::SimUsbLogger logger{sim::small_w25q(256 * 1024)};
    sim::UsbBus bus{logger};

    std::vector<std::uint8_t> request(protocol::Command c, std::span<const std::uint8_t> payload,
                                      std::uint16_t seq) {
        std::vector<std::uint8_t> out(protocol::kFrameOverhead + payload.size());
        protocol::encode_frame(out, static_cast<std::uint8_t>(c), seq, protocol::Status::ok,
                               payload);
        auto u = std::make_shared<Urb>();
        u->type = UrbType::bulk;
        u->endpoint = 0x01;
        u->buffer = out.data();
        u->length = static_cast<int>(out.size());
        u->cookie = 1;
        EXPECT_EQ(bus.submit(u), 0);
        auto done = wait_for(bus, std::chrono::milliseconds(2000));
        EXPECT_TRUE(done);
        return out;
    }
    std::shared_ptr<Urb> submit_in(std::vector<std::uint8_t>& buf, std::uint64_t cookie) {
        auto u = std::make_shared<Urb>();
        u->endpoint = 0x81;
        u->buffer = buf.data();
        u->length = static_cast<int>(buf.size());
        u->cookie = cookie;
        EXPECT_EQ(bus.submit(u), 0);
        return u;
    }
};

}  // namespace

TEST_F(UsbBusTest, EnumerationReadsTheFirmwareDescriptors) {
    bus.start();
    std::vector<std::uint8_t> want(fw::usb::device_descriptor().begin(),
                                   fw::usb::device_descriptor().end());
    want.insert(want.end(), fw::usb::configuration_descriptor().begin(),
                fw::usb::configuration_descriptor().end());
    EXPECT_EQ(bus.descriptors(), want);
    EXPECT_TRUE(logger.device().configured());
    EXPECT_EQ(logger.device().address(), sim::kBusDeviceAddress);
}

TEST_F(UsbBusTest, ControlRequestsAnswerOrStall) {
    bus.start();
    std::array<std::uint8_t, 64> buf{};
    EXPECT_EQ(bus.control({0x80, 0x06, 0x03, 0x03, 0x09, 0x04, 64, 0}, buf.data(), 64), 0);
    EXPECT_EQ(buf[0], 2 + 2 * 24);  // the serial number string
    EXPECT_EQ(bus.control({0x80, 0x06, 0x00, 0x06, 0, 0, 10, 0}, buf.data(), 10), -EPIPE);
    EXPECT_EQ(bus.control({0xC0, 0x20, 0, 0, 0x07, 0, 64, 0}, buf.data(), 64),
              0);  // first 64 of MS OS 2.0
    EXPECT_EQ(buf[0], 10);
    EXPECT_EQ(bus.control({0xC0, 0x20, 0, 0, 0x04, 0, 64, 0}, buf.data(), 64), -EPIPE);
    // After a stall the pipe works again (the next SETUP clears it).
    EXPECT_EQ(bus.control({0x80, 0x00, 0, 0, 0, 0, 2, 0}, buf.data(), 2), 0);
}

TEST_F(UsbBusTest, IdentifyOverTheBulkPipes) {
    bus.start();
    std::vector<std::uint8_t> in(4160);
    submit_in(in, 2);
    request(protocol::Command::identify, {}, 77);
    auto u = wait_for(bus, std::chrono::milliseconds(2000));
    ASSERT_TRUE(u);
    ASSERT_EQ(u->status, 0);
    const auto d = protocol::decode_frame(
        std::span<const std::uint8_t>(in.data(), static_cast<std::size_t>(u->actual_length)),
        protocol::kMaxResponsePayload);
    ASSERT_EQ(d.status, protocol::Status::ok);
    EXPECT_EQ(d.header.sequence, 77);
    protocol::Identity id;
    ASSERT_TRUE(protocol::decode_identity(d.payload, id));
    EXPECT_EQ(id.flash_size, 256u * 1024u);
    EXPECT_STREQ(id.serial.data(), fw::usb::serial_number(sim::kSimUniqueId).data());
}

TEST_F(UsbBusTest, LogStreamIsExactAndPaced) {
    // Fill the chip with a pattern through its own commands.
    auto& chip = logger.chip();
    std::vector<std::uint8_t> page(256);
    for (std::uint32_t a = 0; a < 64 * 1024; a += 256) {
        for (std::size_t i = 0; i < page.size(); ++i)
            page[i] = static_cast<std::uint8_t>((a >> 8) * 7 + i);
        chip.write_enable();
        chip.page_program(a, page);
        logger.clock().advance_by(5000);
        chip.update();
    }
    bus.start();  // only now: the bus thread runs the logger from here on
    std::vector<std::vector<std::uint8_t>> bufs(16, std::vector<std::uint8_t>(4160));
    for (std::size_t i = 0; i < bufs.size(); ++i) submit_in(bufs[i], 100 + i);
    std::array<std::uint8_t, protocol::kReadRequestSize> rq{};
    protocol::encode_read_request(rq, {0, 64 * 1024});
    const auto t0 = std::chrono::steady_clock::now();
    request(protocol::Command::read_log, rq, 5);
    std::vector<std::uint8_t> got;
    for (int k = 0; k < 16; ++k) {
        auto u = wait_for(bus, std::chrono::milliseconds(3000));
        ASSERT_TRUE(u);
        ASSERT_EQ(u->status, 0);
        const auto d = protocol::decode_frame(
            std::span<const std::uint8_t>(u->buffer, static_cast<std::size_t>(u->actual_length)),
            protocol::kMaxResponsePayload);
        ASSERT_EQ(d.status, protocol::Status::ok);
        ASSERT_EQ(protocol::get_u32(d.payload.data()), got.size());
        got.insert(got.end(), d.payload.begin() + 4, d.payload.end());
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(got.size(), 64u * 1024u);
    EXPECT_TRUE(std::equal(got.begin(), got.end(), chip.contents().begin()));
    // 16 frames of 65 packets at <= 19 per 1 ms frame need at least 54 ms.
    EXPECT_GE(ms, 16.0 * 65.0 / 19.0 - 1.0);
    EXPECT_LE(bus.stats().busiest_frame_packets, 19u);
}

TEST_F(UsbBusTest, UnplugGivesEveryUrbBack) {
    bus.start();
    std::vector<std::uint8_t> a(4160), b(4160);
    submit_in(a, 1);
    submit_in(b, 2);
    bus.unplug();
    auto u1 = wait_for(bus, std::chrono::milliseconds(500));
    auto u2 = wait_for(bus, std::chrono::milliseconds(500));
    ASSERT_TRUE(u1 && u2);
    EXPECT_EQ(u1->status, -ESHUTDOWN);
    EXPECT_EQ(u2->status, -ESHUTDOWN);
    auto u = std::make_shared<Urb>();
    u->endpoint = 0x81;
    u->buffer = a.data();
    u->length = 64;
    EXPECT_EQ(bus.submit(u), -ENODEV);
    EXPECT_FALSE(logger.device().configured());
}

// The download's read-ahead against the flash's SPI time (docs/protocol.md, "feeding it
// from the SPI flash"). The bus runs on its frame clock (1 ms of bus time per frame,
// whatever the machine), 19 packets a frame; each chunk read takes (4 + 4096) x 8 clocks
// of SPI2 in the simulated main loop, and the USB controller drains the other buffer
// meanwhile. The figure is the number of frames from the first that carries chunk data to
// the one that ends the last chunk (the request waits first for the log writer's erase of
// the sector ahead, which has nothing to do with the read-ahead).
namespace {

constexpr std::uint32_t kStreamChunks = 32;  // 128 KiB

struct StreamRun {
    std::uint64_t frames = 0;  // from the first frame with chunk data to the last chunk's
    bool exact = false;
    std::uint64_t reads = 0;
    double chunk_read_ms = 0.0;  // the bus time of one 4096-byte read
};

StreamRun stream_frames(std::uint32_t read_clock_hz) {
    sim::SimUsbLoggerOptions options;
    options.chip = sim::small_w25q(256 * 1024);
    options.read_clock_hz = read_clock_hz;
    sim::SimUsbLogger logger(options);
    auto& chip = logger.chip();
    std::vector<std::uint8_t> page(256);
    const std::uint32_t bytes = kStreamChunks * protocol::kReadChunkSize;
    for (std::uint32_t a = 0; a < bytes; a += 256) {
        for (std::size_t i = 0; i < page.size(); ++i)
            page[i] = static_cast<std::uint8_t>((a >> 8) * 13 + i * 3);
        chip.write_enable();
        chip.page_program(a, page);
        logger.clock().advance_by(5000);
        chip.update();
    }
    sim::BusOptions bus_options;
    bus_options.frame_clock = true;
    sim::UsbBus bus(logger, bus_options);
    bus.start();
    // The host keeps a transfer queued for every chunk (kinelog keeps 32 in flight).
    std::vector<std::vector<std::uint8_t>> bufs(kStreamChunks, std::vector<std::uint8_t>(4160));
    for (std::size_t i = 0; i < bufs.size(); ++i) {
        auto u = std::make_shared<Urb>();
        u->endpoint = 0x81;
        u->buffer = bufs[i].data();
        u->length = static_cast<int>(bufs[i].size());
        u->cookie = 100 + i;
        EXPECT_EQ(bus.submit(u), 0);
    }
    std::array<std::uint8_t, protocol::kReadRequestSize> rq{};
    protocol::encode_read_request(rq, {0, bytes});
    std::vector<std::uint8_t> out(protocol::kFrameOverhead + rq.size());
    protocol::encode_frame(out, static_cast<std::uint8_t>(protocol::Command::read_log), 9,
                           protocol::Status::ok, rq);
    auto request = std::make_shared<Urb>();
    request->endpoint = 0x01;
    request->buffer = out.data();
    request->length = static_cast<int>(out.size());
    request->cookie = 1;
    EXPECT_EQ(bus.submit(request), 0);
    const std::uint64_t reads_before = logger.simulation().flash().reads();
    std::uint64_t first_data = 0;
    std::vector<std::uint8_t> got;
    std::uint32_t chunks = 0;
    StreamRun run;
    for (int f = 0; f < 20'000 && chunks < kStreamChunks; ++f) {
        const std::uint64_t packets = bus.stats().bulk_packets;
        bus.run_frames(1);
        if (first_data == 0 && bus.stats().bulk_packets > packets + 1)
            first_data = bus.stats().frames;  // the first frame with chunk data
        while (auto u = bus.reap(0)) {
            if (u->cookie == 1) continue;  // the request went out
            EXPECT_EQ(u->status, 0);
            const auto d =
                protocol::decode_frame(std::span<const std::uint8_t>(
                                           u->buffer, static_cast<std::size_t>(u->actual_length)),
                                       protocol::kMaxResponsePayload);
            EXPECT_EQ(d.status, protocol::Status::ok);
            if (d.status != protocol::Status::ok || d.payload.size() < 4) return run;
            EXPECT_EQ(protocol::get_u32(d.payload.data()), got.size());
            got.insert(got.end(), d.payload.begin() + 4, d.payload.end());
            ++chunks;
        }
    }
    run.frames = first_data == 0 ? 0 : bus.stats().frames - first_data + 1;
    run.exact = got.size() == bytes && std::equal(got.begin(), got.end(), chip.contents().begin());
    const sim::SimFlash& flash = logger.simulation().flash();
    run.reads = flash.reads() - reads_before;
    run.chunk_read_ms = (4.0 + 4096.0) * 8.0 / read_clock_hz * 1e3;
    EXPECT_LE(bus.stats().busiest_frame_packets, 19u);
    return run;
}

// The time the bus needs for the chunks at 19 packets a frame (65 packets each), in frames.
constexpr double kDrainFrames = kStreamChunks * 65.0 / 19.0;

}  // namespace

TEST(UsbReadAhead, KeepsTheBusFullAtTheBoardsSpiClockAndAtHalfOfIt) {
    // 21 MHz: a chunk read takes 1.56 ms against 3.42 ms to drain one (docs/protocol.md);
    // at 11 MHz (the 1.9x margin used up) 2.98 ms, still inside. Once the first chunk is on
    // the wire the bus never waits for the flash: every frame carries 19 packets, and the
    // stream takes the drain time, rounded up to whole frames.
    for (const std::uint32_t hz : {sim::kSpi2ClockHz, 11'000'000u}) {
        const StreamRun run = stream_frames(hz);
        const double bound = std::ceil(kDrainFrames);
        std::printf(
            "SPI %.0f MHz: %.2f ms a chunk read, %u chunks in %llu frames "
            "(the bus's drain time alone %.1f)\n",
            hz / 1e6, run.chunk_read_ms, kStreamChunks, static_cast<unsigned long long>(run.frames),
            kDrainFrames);
        EXPECT_TRUE(run.exact) << hz;
        EXPECT_GE(run.reads, kStreamChunks) << hz;
        EXPECT_LE(static_cast<double>(run.frames), bound) << "at " << hz << " Hz";
        EXPECT_GE(static_cast<double>(run.frames), kDrainFrames) << "at " << hz << " Hz";
    }
}

TEST(UsbReadAhead, AFlashSlowerThanTheBusSetsThePace) {
    // At 5 MHz a chunk read takes 6.56 ms, longer than the 3.42 ms the bus needs to drain
    // one: the reads, one after another on the one SPI bus, set the pace. The first chunk
    // goes out once both buffers are filled, and the last can only be read 30 reads later,
    // then drained: the stream takes at least 30 reads + one drain. The read-ahead keeps
    // the bus busy while each read runs, so it takes little more (at most a frame per
    // chunk, for the frame boundary at which the bus sees the next chunk armed).
    const StreamRun run = stream_frames(5'000'000);
    const double floor_ms = (kStreamChunks - 2) * run.chunk_read_ms + 65.0 / 19.0;
    std::printf(
        "SPI 5 MHz: %.2f ms a chunk read, %u chunks in %llu frames (30 reads and a "
        "drain %.1f ms, the bus's drain time alone %.1f)\n",
        run.chunk_read_ms, kStreamChunks, static_cast<unsigned long long>(run.frames), floor_ms,
        kDrainFrames);
    EXPECT_TRUE(run.exact);
    EXPECT_GE(static_cast<double>(run.frames), floor_ms);
    EXPECT_LE(static_cast<double>(run.frames), floor_ms + kStreamChunks);
}
