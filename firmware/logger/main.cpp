// The logger image (kinelog-fw.elf): boots the KL-1 and runs the main loop. Never uses
// semihosting: a BKPT without a debugger attached faults on a real board.
#include <cstdint>

#include "kinelog/kl1/gpio.hpp"
#include "kinelog/kl1/regs_core.hpp"
#include "kinelog/startup/startup.hpp"

namespace {

using Io = kinelog::kl1::DirectIo;
using Led = kinelog::kl1::GpioB<Io>;

// LED pattern while the application loop is not wired in: 1 Hz blink on the HSE clock,
// 4 Hz when the clock fell back to the HSI (the board still runs, but USB cannot).
constexpr std::uint32_t kBlinkHalfPeriodMsHse = 500;
constexpr std::uint32_t kBlinkHalfPeriodMsHsi = 125;

}  // namespace

int main() {
    namespace kl1 = kinelog::kl1;
    namespace startup = kinelog::startup;
    const startup::BootReport boot = startup::boot(startup::BootOptions{.start_watchdog = true});

    kl1::Rcc<Io>::AHB1ENR::set(kl1::rcc::ahb1_gpiob);  // RM0090 §7.3.10
    (void)kl1::Rcc<Io>::AHB1ENR::read();
    kl1::configure_pin<Led>(kl1::kLedPin, kl1::gpio::mode_output);

    const std::uint32_t half_period = boot.clock.source == startup::ClockSource::pll_from_hse
                                          ? kBlinkHalfPeriodMsHse
                                          : kBlinkHalfPeriodMsHsi;
    std::uint32_t next_toggle = startup::millis();
    bool led_on = false;
    for (;;) {
        startup::feed_watchdog();
        const std::uint32_t now = startup::millis();
        if (static_cast<std::int32_t>(now - next_toggle) >= 0) {
            led_on = !led_on;
            kl1::write_pin<Led>(kl1::kLedPin, led_on);
            next_toggle = now + half_period;
        }
        __asm volatile("wfi");  // SysTick wakes the core every millisecond
    }
}
