// The simulated KL-1's crystals against the simulated world's time (the reference time in
// which a capture and an external SYNC train are defined). Virtual time (VirtualClock) is
// the logger's own time base: the HSE crystal's microseconds, which TIM2 (the sample
// trigger), TIM5 (the time base) and TIM8 (the SYNC capture) all count. A crystal running
// `ppm` fast makes the logger count (1 + ppm 1e-6) virtual seconds per reference second,
// so its sampling instants and SYNC stamps fall at reference time virtual / (1 + ppm 1e-6).
//
// Frequency error = the static error at 25 C (the part's tolerance; docs/board.md gives
// +-20 ppm for the HSE) + a temperature term, of the typical shape for each cut of quartz
// (typical datasheet values, not from the datasheet of a named part: docs/board.md names
// neither crystal's part number):
// - HSE, 8 MHz AT-cut: the cubic about its inflection near 25 C, +1.09e-4 ppm/C^3 (the
//   third-order coefficient of AT-cut quartz; with a zero first-order term, as for a
//   crystal cut at the nominal angle: -29.9 ppm at -40 C, +23.5 ppm at +85 C, the size of
//   the +-30 ppm over temperature a typical 8 MHz crystal's datasheet states);
// - LSE, 32.768 kHz tuning fork: the parabola -0.034 ppm/C^2 about its 25 C turnover
//   (the typical parabolic coefficient of tuning-fork crystal datasheets).
#pragma once

#include <cmath>

namespace kinelog::sim {

inline constexpr double kHseCubicPpmPerC3 = 1.09e-4;
inline constexpr double kLseParabolicPpmPerC2 = -0.034;
inline constexpr double kCrystalReferenceC = 25.0;

/// The HSE's frequency error (ppm) at `temperature_c` for a static error `static_ppm` at 25 C.
constexpr double hse_error_ppm(double static_ppm, double temperature_c) {
    const double d = temperature_c - kCrystalReferenceC;
    return static_ppm + kHseCubicPpmPerC3 * d * d * d;
}

/// The LSE's frequency error (ppm) at `temperature_c` (its tolerance at 25 C is taken as 0).
constexpr double lse_error_ppm(double temperature_c) {
    const double d = temperature_c - kCrystalReferenceC;
    return kLseParabolicPpmPerC2 * d * d;
}

/// The logger's crystals at one (constant) temperature.
struct LoggerCrystals {
    double hse_static_ppm = 0.0;  // the HSE's error at 25 C
    double temperature_c = kCrystalReferenceC;

    double hse_ppm() const { return hse_error_ppm(hse_static_ppm, temperature_c); }
    double lse_ppm() const { return lse_error_ppm(temperature_c); }
    /// Virtual (logger) seconds per reference second.
    double hse_rate() const { return 1.0 + hse_ppm() * 1e-6; }
    /// RTC (LSE) seconds per reference second.
    double lse_rate() const { return 1.0 + lse_ppm() * 1e-6; }
    bool exact() const {
        return std::fpclassify(hse_ppm()) == FP_ZERO && std::fpclassify(lse_ppm()) == FP_ZERO;
    }
};

}  // namespace kinelog::sim
