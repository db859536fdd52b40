// The simulated logger's crystals (hil-sim crystal.hpp, docs/simulated-logger.md "Clock"):
// the temperature terms at figures worked by hand from the datasheet coefficients, the
// SYNC stamps and the ADC's capture instants at the HSE's rate against the reference
// clock, and the RTC on the LSE. End to end through kinelog align: the test
// sync.clock_drift_recovered_end_to_end (tests/e2e/drift.cmake).
#include <gtest/gtest.h>

#include <cstdint>

#include "kinelog/fw/board.hpp"
#include "kinelog/sim/adc_model.hpp"
#include "kinelog/sim/crystal.hpp"
#include "kinelog/sim/simulation.hpp"
#include "kinelog/sim/synthetic_capture.hpp"

namespace {

using namespace kinelog;

TEST(LoggerCrystal, TemperatureTermsOfTheDatasheetCoefficients) {
    // HSE: +1.09e-4 ppm/C^3 about 25 C. 5 C: -20^3 x 1.09e-4 = -0.872 ppm.
    EXPECT_NEAR(sim::hse_error_ppm(37.5, 5.0), 36.628, 1e-9);
    EXPECT_NEAR(sim::hse_error_ppm(0.0, 85.0), 23.544, 1e-9);    // 60^3 x 1.09e-4
    EXPECT_NEAR(sim::hse_error_ppm(0.0, -40.0), -29.934, 1e-3);  // -65^3 x 1.09e-4
    EXPECT_NEAR(sim::hse_error_ppm(-12.0, 25.0), -12.0, 1e-12);
    // LSE: -0.034 ppm/C^2 about 25 C, the same either side. -15 C: -0.034 x 1600.
    EXPECT_NEAR(sim::lse_error_ppm(-15.0), -54.4, 1e-9);
    EXPECT_NEAR(sim::lse_error_ppm(65.0), -54.4, 1e-9);
    EXPECT_NEAR(sim::lse_error_ppm(25.0), 0.0, 1e-12);
}

sim::SimulationConfig drifting(double ppm, double temperature_c) {
    sim::SimulationConfig config;
    config.chip = sim::small_w25q(1u << 20);
    config.duration_us = 1'000'000;
    config.crystals.hse_static_ppm = ppm;
    config.crystals.temperature_c = temperature_c;
    return config;
}

TEST(LoggerCrystal, SyncStampsCountTheHseAgainstTheReferenceClock) {
    const host::Capture capture = sim::synthetic_capture(2.0, 3);
    sim::Simulation simulation(capture, drifting(100.0, 25.0));  // not booted: the board alone
    // An edge at reference 10 s: the logger's clock reads 10 s x (1 + 100 ppm) then,
    // 10.001000000 s; captured 60 ns later, in the microsecond tick 10'001'000.
    simulation.board().schedule_sync_reference(10'000'000'000ull, true);
    simulation.clock().advance_to(10'001'000);
    simulation.board().deliver_due_events();
    fw::SyncEdge edge{};
    ASSERT_TRUE(simulation.board().pop_sync_edge(edge));
    EXPECT_TRUE(edge.rising);
    EXPECT_EQ(edge.at_us, 10'001'000u);
    // A fast crystal (+250 ppm) stamps an edge at reference 4.0000007 s at 4'001'000.7 us +
    // 60 ns: tick 4'001'000; -250 ppm at 3'999'000.7 + 0.06: tick 3'999'000.
    sim::Simulation fast(capture, drifting(250.0, 25.0));
    fast.board().schedule_sync_reference(4'000'000'700ull, true);
    fast.clock().advance_to(4'002'000);
    fast.board().deliver_due_events();
    ASSERT_TRUE(fast.board().pop_sync_edge(edge));
    EXPECT_EQ(edge.at_us, 4'001'000u);
    sim::Simulation slow(capture, drifting(-250.0, 25.0));
    slow.board().schedule_sync_reference(4'000'000'700ull, true);
    slow.clock().advance_to(4'000'000);
    slow.board().deliver_due_events();
    ASSERT_TRUE(slow.board().pop_sync_edge(edge));
    EXPECT_EQ(edge.at_us, 3'999'000u);
}

TEST(LoggerCrystal, AdcSamplesTheCaptureAtReferenceTimeVirtualOverRate) {
    const host::Capture capture = sim::synthetic_capture(20.0, 3);
    sim::AdcModel exact(capture, 0.0, false);
    sim::AdcModel fast(capture, 0.0, false);
    fast.set_clock_rate(1.0001);  // +100 ppm
    for (std::uint32_t c = 0; c < 10; ++c) {
        // The logger's 10.001 s is the reference's 10 s, where the capture's sample 1000 is.
        EXPECT_NEAR(fast.pin_volts(c, 10.001), capture.volts[c][1000], 1e-9) << c;
        EXPECT_NEAR(exact.pin_volts(c, 10.0), capture.volts[c][1000], 1e-9) << c;
    }
    // A block's scans, too: triggered at the logger's 10.001 s, its first scan holds the
    // capture near the reference's 10 s, not 10.001 s.
    fw::AdcBlock at_fast{};
    fw::AdcBlock at_exact{};
    fast.fill_block(10'001'000, at_fast);
    exact.fill_block(10'000'000, at_exact);
    for (std::size_t k = 0; k < at_fast.raw.size(); ++k) {
        EXPECT_NEAR(int(at_fast.raw[k]), int(at_exact.raw[k]), 1) << k;
    }
}

TEST(LoggerCrystal, RtcRunsOnTheLseNotOnTheHse) {
    const host::Capture capture = sim::synthetic_capture(2.0, 3);
    // At -15 C: HSE +100 - 6.976 = +93.024 ppm, LSE -54.4 ppm. One reference day is
    // 86400 s x 1.000093024 of the logger's clock; the RTC has counted 86400 s x
    // (1 - 54.4e-6) = 86395.29984 s of it.
    sim::Simulation simulation(capture, drifting(100.0, -15.0));
    const fw::RtcTime start = simulation.board().rtc_now();
    simulation.clock().advance_to(86'408'037'274ull);
    const fw::RtcTime day = simulation.board().rtc_now();
    EXPECT_EQ(day.unix_seconds - start.unix_seconds, 86'395);
    EXPECT_EQ(day.milliseconds, 299u);
}

}  // namespace
