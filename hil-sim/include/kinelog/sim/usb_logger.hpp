// The simulated logger as the USB host sees it: the firmware's own USB device stack
// (fw::usb::UsbDevice) and protocol link (fw::UsbLink) on the device-controller model,
// serving a flash image held in the strict NOR model. Time is the simulator's virtual
// clock, advanced by whoever drives step() (the bus runs it at real time).
//
// LoggerServices answers the link from the image: the session index comes from the log
// sectors' headers (common/logfmt.hpp), reads and erases go through fw::Flash with the
// chip's real busy times.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "kinelog/fw/usb_device.hpp"
#include "kinelog/fw/usb_link.hpp"
#include "kinelog/sim/nor_flash.hpp"
#include "kinelog/sim/sim_flash.hpp"
#include "kinelog/sim/usb_controller_model.hpp"
#include "kinelog/sim/virtual_clock.hpp"

namespace kinelog::sim {

/// The unique id the simulated board reports (and hence its USB serial number).
inline constexpr fw::UniqueId kSimUniqueId{0x4B, 0x4C, 0x53, 0x49, 0x4D, 0x00,
                                           0x00, 0x00, 0x00, 0x00, 0x00, 0x01};

class LoggerServices final : public fw::DeviceServices {
public:
    LoggerServices(fw::Flash& flash, const VirtualClock& clock, const fw::FlashInfo& info);

    /// Rebuilds the session index from the sector headers (after load and erase).
    void rescan();

    protocol::Identity identity() override;
    bool time_ms(std::int64_t& out) override;
    protocol::Status set_time_ms(std::int64_t unix_ms) override;
    protocol::Config config() override { return config_; }
    protocol::Status set_config(const protocol::Config& config) override;
    bool recording() const override { return recording_; }
    protocol::Status start_recording() override;
    protocol::Status stop_recording() override;
    std::uint16_t session_count() override;
    bool session(std::uint16_t index, protocol::SessionInfo& out) override;
    std::uint32_t log_size() override { return info_.size_bytes; }
    protocol::Status read_log(std::uint32_t offset, std::uint8_t* out, std::size_t length) override;
    protocol::Status start_erase(const protocol::EraseRequest& request,
                                 std::uint32_t& total_sectors) override;
    protocol::Status poll_erase(std::uint32_t& done_sectors, bool& finished) override;
    bool erasing() const override { return erase_.active; }
    void set_live(bool on) override;
    void take_live(protocol::LiveBatch& batch) override;

    const std::vector<protocol::SessionInfo>& sessions() const { return sessions_; }

private:
    struct Erase {
        bool active = false;
        bool started = false;  // the current sector's erase is running
        std::vector<std::uint32_t> sectors;
        std::size_t next = 0;
        protocol::Status error = protocol::Status::ok;
    };

    fw::Flash& flash_;
    const VirtualClock& clock_;
    fw::FlashInfo info_;
    protocol::Config config_;
    bool recording_ = false;
    bool clock_set_ = false;
    std::int64_t clock_offset_ms_ = 0;  // wall = virtual + offset
    std::vector<protocol::SessionInfo> sessions_;
    // The sector addresses of each indexed session, oldest first.
    std::vector<std::vector<std::uint32_t>> session_sectors_;
    Erase erase_;
    bool live_ = false;
    std::uint64_t live_next_us_ = 0;
    std::uint32_t live_index_ = 0;
};

class SimUsbLogger {
public:
    /// A logger with `chip` (whose image the caller loaded or formatted).
    explicit SimUsbLogger(const NorChipType& chip_type);

    NorFlashChip& chip() { return *chip_; }
    VirtualClock& clock() { return clock_; }
    UsbControllerModel& controller() { return controller_; }
    LoggerServices& services() { return *services_; }
    fw::usb::UsbDevice& device() { return device_; }

    /// Loads an image file and indexes its sessions.
    void load_image(const std::filesystem::path& path);

    /// One pass of the firmware main loop's USB part at virtual time `now_us`.
    void step(std::uint64_t now_us);

private:
    VirtualClock clock_;
    std::unique_ptr<NorFlashChip> chip_;
    std::unique_ptr<SimFlash> flash_;
    fw::FlashInfo info_{};
    std::unique_ptr<LoggerServices> services_;
    UsbControllerModel controller_;
    fw::usb::UsbDevice device_;
    fw::UsbLink link_;
};

}  // namespace kinelog::sim
