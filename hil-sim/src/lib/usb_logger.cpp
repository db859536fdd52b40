#include "kinelog/sim/usb_logger.hpp"

#include <stdexcept>

#include "kinelog/sim/synthetic_capture.hpp"

namespace kinelog::sim {

namespace {
/// The synthetic capture's length when none is given (looped).
constexpr double kDefaultCaptureSeconds = 60.0;
}  // namespace

SimUsbLogger::SimUsbLogger(const NorChipType& chip_type)
    : SimUsbLogger([&] {
          SimUsbLoggerOptions o;
          o.chip = chip_type;
          return o;
      }()) {}

SimUsbLogger::SimUsbLogger(SimUsbLoggerOptions options) : options_(std::move(options)) {
    if (options_.capture.size() == 0)
        options_.capture = synthetic_capture(kDefaultCaptureSeconds, options_.seed);
    SimulationConfig config;
    config.chip = options_.chip;
    config.seed = options_.seed;
    config.session = options_.session;
    config.loop_capture = options_.loop_capture;
    config.button_presses_us = options_.button_presses_us;
    config.usb_controller = &controller_;
    config.read_clock_hz = options_.read_clock_hz;
    // The application's own flash log: the logger as built.
    simulation_ = std::make_unique<Simulation>(options_.capture, std::move(config));
    simulation_->board().set_unique_id(kSimUniqueId);
    controller_.set_device_clock(&simulation_->clock());
    simulation_->board().schedule_vbus(0, ~std::uint64_t{0});
}

SimUsbLogger::~SimUsbLogger() = default;

fw::LoggerUsb& SimUsbLogger::usb() {
    simulation_->start();
    return *simulation_->usb();
}

void SimUsbLogger::load_image(const std::filesystem::path& path) {
    if (simulation_->usb() != nullptr)
        throw std::logic_error("SimUsbLogger::load_image after the logger booted");
    simulation_->load_image(path.string());
}

void SimUsbLogger::step(std::uint64_t now_us) { simulation_->run_until(now_us); }

}  // namespace kinelog::sim
