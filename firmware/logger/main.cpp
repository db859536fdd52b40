// The logger image (kinelog-fw.elf): boots the KL-1, brings the board layer up and runs
// the main loop. Never uses semihosting: a BKPT without a debugger attached faults on a
// real board.
#include <cstddef>
#include <cstdint>
#include <new>

#include "kinelog/kl1/kl1_board.hpp"
#include "kinelog/startup/startup.hpp"

namespace {

namespace startup = kinelog::startup;

// LED while the recorder is not wired in: 1 Hz blink when board and flash are fine on
// the HSE clock, 4 Hz after a clock fallback, 10 Hz when the log flash does not answer.
constexpr std::uint32_t kBlinkHalfPeriodMsHse = 500;
constexpr std::uint32_t kBlinkHalfPeriodMsHsi = 125;
constexpr std::uint32_t kBlinkHalfPeriodMsNoFlash = 50;

// The board lives for the whole run and is never destroyed: constructed in place in static
// storage, so no destructor is registered (which would pull newlib's atexit and its
// 1 KiB reentrancy structure into the image).
alignas(kinelog::kl1::Kl1Board) std::byte g_board_storage[sizeof(kinelog::kl1::Kl1Board)];

}  // namespace

int main() {
    const startup::BootReport boot = startup::boot(startup::BootOptions{.start_watchdog = true});
    kinelog::kl1::Kl1Board& board = *new (g_board_storage) kinelog::kl1::Kl1Board(boot);
    board.bring_up();
    kinelog::fw::FlashInfo flash_info{};
    const bool flash_ok = board.flash().init(flash_info) == kinelog::fw::FlashStatus::ok;
    if (flash_ok) board.flash().power_down();  // idle until a session starts

    const std::uint32_t half_period =
        !flash_ok ? kBlinkHalfPeriodMsNoFlash
                  : boot.clock.source == startup::ClockSource::pll_from_hse ? kBlinkHalfPeriodMsHse
                                                                            : kBlinkHalfPeriodMsHsi;
    std::uint32_t next_toggle = startup::millis();
    bool led_on = false;
    for (;;) {
        board.kick_watchdog();
        const std::uint32_t now = startup::millis();
        if (static_cast<std::int32_t>(now - next_toggle) >= 0) {
            led_on = !led_on;
            board.set_led(led_on);
            next_toggle = now + half_period;
        }
        board.wait_for_event();  // SysTick wakes the core every millisecond
    }
}
