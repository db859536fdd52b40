// The simulated logger as the USB host sees it: the whole firmware application of a
// Simulation (recorder, log writer over the strict NOR model, the capture replayed
// through the ADC model, button presses) with its USB side (fw::LoggerUsb: the device
// stack, the protocol link and the device services, the same code as on the board) on
// the device-controller model. VBUS is present throughout: the cable is in.
//
// Whoever drives step() owns the time: the bus (usb_bus.hpp) steps it at real time,
// from its own thread; between steps nothing else may touch the logger.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "kinelog/fw/logger_services.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/sim/nor_flash.hpp"
#include "kinelog/sim/simulation.hpp"
#include "kinelog/sim/usb_controller_model.hpp"
#include "kinelog/sim/virtual_clock.hpp"

namespace kinelog::sim {

/// The unique id the simulated board reports (and hence its USB serial number).
inline constexpr fw::UniqueId kSimUniqueId{0x4B, 0x4C, 0x53, 0x49, 0x4D, 0x00,
                                           0x00, 0x00, 0x00, 0x00, 0x00, 0x01};

/// SPI2's clock on the KL-1 (APB1 42 MHz / 2, docs/board.md): the flash's reads take
/// their time on it.
inline constexpr std::uint32_t kSpi2ClockHz = 21'000'000;

struct SimUsbLoggerOptions {
    NorChipType chip = w25q128jv();
    /// What the sensors see, replayed from virtual time 0 (and looped); empty: a
    /// synthetic gait-like capture of 60 s.
    host::Capture capture;
    bool loop_capture = true;
    /// Button presses at these virtual times.
    std::vector<std::uint64_t> button_presses_us;
    fw::SessionConfig session{};
    std::uint64_t seed = 1;
    /// The SPI clock the flash's reads are timed at (sim_flash.hpp): the board's by
    /// default, so a download's chunk reads take 1.56 ms each (docs/protocol.md).
    std::uint32_t read_clock_hz = kSpi2ClockHz;
};

class SimUsbLogger {
  public:
    explicit SimUsbLogger(const NorChipType& chip_type);
    explicit SimUsbLogger(SimUsbLoggerOptions options);
    ~SimUsbLogger();

    NorFlashChip& chip() { return simulation_->chip(); }
    VirtualClock& clock() { return simulation_->clock(); }
    UsbControllerModel& controller() { return controller_; }
    Simulation& simulation() { return *simulation_; }
    /// The firmware's USB side (boots with the first step()).
    fw::LoggerUsb& usb();
    fw::usb::UsbDevice& device() { return usb().device(); }
    fw::LoggerServices& services() { return usb().services(); }

    /// Loads a flash image; only before the first step() (the boot recovers from it).
    void load_image(const std::filesystem::path& path);

    /// Runs the firmware main loop up to virtual time `now_us` (at least one pass).
    void step(std::uint64_t now_us);
    /// Until when (in step()'s time) the main loop is still inside its flash reads.
    std::uint64_t busy_until_us() const { return simulation_->busy_until_us(); }

  private:
    SimUsbLoggerOptions options_;
    UsbControllerModel controller_;
    std::unique_ptr<Simulation> simulation_;
};

}  // namespace kinelog::sim
