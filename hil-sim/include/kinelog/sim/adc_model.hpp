// The ADC model: replays a capture (volts at the ADC pins) through a 12-bit converter
// at the board's own conversion instants. Channel k of the scan triggered at t is held
// at t + sampling::adc_hold_offset_s(k); the capture is interpolated linearly there,
// clipped to 0..VREF and quantised (code = round(V / LSB), 0..4095). The battery
// channel sees half the simulated cell voltage. The model adds no noise of its own: a
// capture's noise is the sensors'. Conversion instants are on the logger's clock (virtual
// time); the capture and the battery curve are on the reference clock, reached through the
// logger crystal's rate (crystal.hpp): reference time = virtual time / rate.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "kinelog/fw/board.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/sampling.hpp"

namespace kinelog::sim {

class AdcModel {
  public:
    /// `capture_start_s`: virtual time at which the capture's first sample happens.
    /// `loop`: replay the capture again and again (for recordings longer than it);
    /// otherwise it holds its first value before and its last value after.
    AdcModel(const host::Capture& capture, double capture_start_s, bool loop);

    /// Cell voltage of the battery as a function of virtual time.
    void set_battery(std::function<double(double t_s)> cell_volts) {
        battery_ = std::move(cell_volts);
        battery_constant_ = false;
    }

    /// Virtual (logger) seconds per reference second (1 + the HSE's error; default 1).
    void set_clock_rate(double virtual_per_reference);

    /// The 12-bit code of `channel` held at virtual time `t_s`.
    std::uint16_t convert(std::uint32_t channel, double t_s) const;
    /// The capture (or battery pin) voltage at virtual time `t_s`, before clipping and
    /// quantising.
    double pin_volts(std::uint32_t channel, double t_s) const;

    /// Fills the kOversampling scans triggered at first_trigger_us + k * kScanPeriodUs.
    void fill_block(std::uint64_t first_trigger_us, fw::AdcBlock& block) const;

    double capture_duration_s() const { return duration_s_; }

  private:
    /// Linear interpolation at `x` samples after the capture's first (wrapped when
    /// looping, held at the ends otherwise).
    double at_position(std::uint32_t channel, double x) const;

    const host::Capture& capture_;
    double start_s_;
    bool loop_;
    double t0_s_ = 0.0;
    double dt_s_ = 0.01;
    double duration_s_ = 0.0;
    double rate_ = 1.0;  // virtual seconds per reference second
    std::function<double(double)> battery_;
    bool battery_constant_ = true;  // the default steady cell: one code for every scan
    std::uint16_t battery_code_ = 0;
    /// Per sample and sensor channel: value and slope to the next sample (interleaved).
    std::vector<double> table_;
    double hold_samples_[sampling::kSensorChannelCount] = {};
};

/// 12-bit quantiser of the ADC: clip to 0..VREF, round to the nearest code.
std::uint16_t quantise_volts(double volts);

}  // namespace kinelog::sim
