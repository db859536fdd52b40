// A full-speed USB bus between a host's URBs and the simulated logger: a host-controller
// model that turns each URB into SETUP/IN/OUT tokens on the device-controller model,
// paced like full speed (at most kBulkPacketsPerFrame bulk packets of 64 bytes per 1 ms
// frame, in real time), with NAK retries, STALL as -EPIPE, short packets ending
// transfers, and a pulled cable. The umockdev bridge (umockdev_bridge.hpp) feeds it the
// URBs libusb submits through usbfs; tests can drive it directly.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "kinelog/sim/usb_logger.hpp"

namespace kinelog::sim {

/// Full-speed bulk: 19 x 64-byte packets fit a 1 ms frame (USB 2.0 table 5-10).
inline constexpr int kBulkPacketsPerFrame = 19;
/// Control packets per frame (USB 2.0 reserves 10 % of a frame for control).
inline constexpr int kControlPacketsPerFrame = 6;
/// The device address the bus assigns at enumeration.
inline constexpr std::uint8_t kBusDeviceAddress = 2;

enum class UrbType : std::uint8_t { control, bulk };

/// One request from the host; `buffer` stays owned by the submitter until reaped.
struct Urb {
    UrbType type = UrbType::bulk;
    std::uint8_t endpoint = 0;  // with 0x80 for IN
    std::uint8_t* buffer = nullptr;
    int length = 0;            // control: 8 setup bytes + data stage
    bool zero_packet = false;  // OUT: end an exact multiple of 64 with a ZLP
    std::uint64_t cookie = 0;  // the submitter's handle (the client's URB address)
    // result
    int actual_length = 0;  // data bytes moved (control: the data stage only)
    int status = 0;         // 0, -EPIPE (stall), -ENOENT (discarded), -ENODEV/-ESHUTDOWN
    // progress (bus internal)
    int stage = 0;
    int done = 0;
};

struct BusOptions {
    /// Pull the cable once this many bulk IN bytes went to the host (0: never).
    std::uint64_t unplug_after_in_bytes = 0;
    /// Frames are run by run_frames() and the bus's time counts them (1 ms each), not
    /// real time: no thread, the same result on any machine (tests).
    bool frame_clock = false;
};

struct BusStats {
    std::uint64_t frames = 0;
    std::uint64_t bulk_packets = 0;
    std::uint64_t bulk_in_bytes = 0;
    std::uint64_t naks = 0;
    std::uint64_t busiest_frame_packets = 0;
};

class UsbBus {
  public:
    UsbBus(SimUsbLogger& logger, BusOptions options = {});
    ~UsbBus();
    UsbBus(const UsbBus&) = delete;
    UsbBus& operator=(const UsbBus&) = delete;

    /// Resets the device, enumerates it as a host does (descriptors, SET_ADDRESS,
    /// SET_CONFIGURATION) and starts the frame clock. The bus's time starts at the
    /// logger's virtual time. Throws if enumeration fails.
    void start();
    /// With BusOptions::frame_clock: runs `count` frames of 1 ms of bus time.
    void run_frames(std::uint64_t count);
    void stop();

    /// Device and configuration descriptors as read from the device at enumeration.
    const std::vector<std::uint8_t>& descriptors() const { return descriptors_; }

    // Thread-safe host side.
    /// 0, or -ENODEV once unplugged, -EINVAL for a bad URB.
    int submit(std::shared_ptr<Urb> urb);
    /// A completed URB, waiting up to `wait_us` for one; null if none.
    std::shared_ptr<Urb> reap(std::uint32_t wait_us);
    /// Cancels an URB in flight (it is then reaped with -ENOENT); false if unknown.
    bool discard(std::uint64_t cookie);
    /// A blocking control transfer (kernel-issued requests: CLEAR_HALT, SET_INTERFACE);
    /// returns the URB status.
    int control(const std::array<std::uint8_t, 8>& setup, std::uint8_t* data, int length);
    /// A USB reset and re-enumeration (USBDEVFS_RESET).
    int reset();
    void unplug();
    bool unplugged() const { return unplugged_.load(); }
    bool has_completed_after_unplug();
    BusStats stats();
    /// The logger's virtual time (ns) at a CLOCK_MONOTONIC instant (ns): the bus runs
    /// virtual time at real time from start(), so this is the instant minus start()
    /// plus the logger's virtual time then.
    std::uint64_t virtual_ns_at(std::uint64_t monotonic_ns) const {
        return monotonic_ns > start_ns_ ? monotonic_ns - start_ns_ : 0;
    }

  private:
    void run();
    void frame(int& bulk_budget, int& control_budget);
    void one_frame();
    /// Lets bus time pass until the logger's main loop is back from its flash reads
    /// (control transfers outside the frame clock): a sleep, or with the frame clock a
    /// jump of the bus's time.
    void wait_for_device();
    bool advance_control(Urb& urb, int& budget);
    bool advance_bulk(Urb& urb, int& budget);
    void complete(std::shared_ptr<Urb> urb, std::deque<std::shared_ptr<Urb>>& from);
    void step_device();
    int control_locked(const std::array<std::uint8_t, 8>& setup, std::uint8_t* data, int length);
    void enumerate_locked();
    void unplug_locked();
    std::uint64_t now_us() const;

    SimUsbLogger& logger_;
    BusOptions options_;
    std::vector<std::uint8_t> descriptors_;
    std::mutex mutex_;
    std::condition_variable completed_cv_;
    std::condition_variable work_cv_;
    // URBs in flight per endpoint slot (EP0, EP1 OUT, EP1 IN), in submission order.
    std::array<std::deque<std::shared_ptr<Urb>>, 3> pending_;
    std::deque<std::shared_ptr<Urb>> completed_;
    std::thread thread_;
    std::atomic<bool> running_{false};
    std::atomic<bool> unplugged_{false};
    BusStats stats_;
    std::uint64_t start_ns_ = 0;  // CLOCK_MONOTONIC at bus time 0
    std::uint64_t frame_us_ = 0;  // the bus's time with the frame clock
};

}  // namespace kinelog::sim
