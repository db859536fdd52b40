#include "kinelog/sim/adc_model.hpp"

#include <cmath>
#include <stdexcept>

#include "kinelog/host/input_error.hpp"
#include "kinelog/sampling.hpp"

namespace kinelog::sim {

std::uint16_t quantise_volts(double volts) {
    constexpr double kCodesPerVolt = 1.0 / sampling::kAdcLsbVolts;
    const double clipped =
        volts < 0.0 ? 0.0
                    : (volts > sampling::kAdcReferenceVolts ? sampling::kAdcReferenceVolts : volts);
    // Non-negative, so truncation after +0.5 is round-half-up.
    const auto code = static_cast<std::uint32_t>(clipped * kCodesPerVolt + 0.5);
    return code >= sampling::kAdcCodeMax ? sampling::kAdcCodeMax : static_cast<std::uint16_t>(code);
}

AdcModel::AdcModel(const host::Capture& capture, double capture_start_s, bool loop)
    : capture_(capture),
      start_s_(capture_start_s),
      loop_(loop),
      battery_([](double) { return 3.9; }) {
    if (capture.size() < 2) {
        throw host::InputError("capture needs at least two samples to be replayed");
    }
    t0_s_ = capture.time_s.front();
    dt_s_ = (capture.time_s.back() - t0_s_) / double(capture.size() - 1);
    duration_s_ = dt_s_ * double(capture.size());  // a looped capture repeats every N samples
    const std::size_t n = capture.size();
    table_.resize(n * sampling::kSensorChannelCount * 2);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = i + 1 == n ? (loop ? 0 : i) : i + 1;
        for (std::size_t c = 0; c < sampling::kSensorChannelCount; ++c) {
            const std::vector<double>& v = capture.volts[c];
            table_[(i * sampling::kSensorChannelCount + c) * 2] = v[i];
            table_[(i * sampling::kSensorChannelCount + c) * 2 + 1] = v[j] - v[i];
        }
    }
    for (std::uint32_t c = 0; c < sampling::kSensorChannelCount; ++c) {
        hold_samples_[c] = sampling::adc_hold_offset_s(c) / dt_s_;
    }
    battery_code_ = quantise_volts(battery_(0.0) / sampling::kBatteryDivider);
}

void AdcModel::set_clock_rate(double virtual_per_reference) {
    if (!(virtual_per_reference > 0.0)) {
        throw std::invalid_argument("AdcModel: the clock rate must be positive");
    }
    rate_ = virtual_per_reference;
    for (std::uint32_t c = 0; c < sampling::kSensorChannelCount; ++c) {
        hold_samples_[c] = sampling::adc_hold_offset_s(c) / rate_ / dt_s_;
    }
}

double AdcModel::pin_volts(std::uint32_t channel, double virtual_s) const {
    const double t_s = virtual_s / rate_;  // on the reference clock
    if (channel == sampling::kBatteryChannel) {
        return battery_(t_s) / sampling::kBatteryDivider;
    }
    double x = (t_s - start_s_) / dt_s_;  // position in samples
    if (loop_) {
        const double n = double(capture_.size());
        x = std::fmod(x, n);
        if (x < 0.0) {
            x += n;
        }
    }
    return at_position(channel, x);
}

std::uint16_t AdcModel::convert(std::uint32_t channel, double t_s) const {
    return quantise_volts(pin_volts(channel, t_s));
}

void AdcModel::fill_block(std::uint64_t first_trigger_us, fw::AdcBlock& block) const {
    // The hot loop of a long simulation (16 x 11 conversions per frame): the capture
    // position is found once per scan; the ten sensor channels' hold instants lie within
    // 82 us of it, so each is that position plus a constant, stepping at most one sample
    // on; values and slopes come from one interleaved table.
    const std::size_t n = capture_.size();
    const double nd = double(n);
    // Scan instants on the logger's clock, the capture on the reference clock.
    const double step = double(sampling::kScanPeriodUs) * 1e-6 / rate_ / dt_s_;
    const double first_s = double(first_trigger_us) * 1e-6;
    double x0 = (first_s / rate_ - start_s_) / dt_s_;
    if (loop_) {
        x0 = std::fmod(x0, nd);
        if (x0 < 0.0) {
            x0 += nd;
        }
    }
    std::size_t k = 0;
    for (std::uint32_t scan = 0; scan < sampling::kOversampling; ++scan) {
        double xs = x0 + double(scan) * step;
        std::size_t i = 0;
        double f = 0.0;
        bool hold_end = false;
        if (loop_) {
            while (xs >= nd) {
                xs -= nd;
            }
            i = static_cast<std::size_t>(xs);
            f = xs - double(i);
        } else if (xs <= 0.0) {
            i = 0;
            f = 0.0;
            hold_end = true;
        } else if (xs >= nd - 1.0) {
            i = n - 1;
            hold_end = true;
        } else {
            i = static_cast<std::size_t>(xs);
            f = xs - double(i);
        }
        for (std::uint32_t c = 0; c < sampling::kSensorChannelCount; ++c) {
            std::size_t ii = i;
            double fc = hold_end ? 0.0 : f + hold_samples_[c];
            if (fc >= 1.0) {
                fc -= 1.0;
                ii = ii + 1 == n ? (loop_ ? 0 : ii) : ii + 1;
                if (!loop_ && ii == n - 1) {
                    fc = 0.0;
                }
            }
            const double* entry = &table_[(ii * sampling::kSensorChannelCount + c) * 2];
            block.raw[k++] = quantise_volts(entry[0] + entry[1] * fc);
        }
        if (battery_constant_) {
            block.raw[k++] = battery_code_;
        } else {
            const double trigger_s =
                first_s + double(scan) * double(sampling::kScanPeriodUs) * 1e-6;
            block.raw[k++] =
                convert(sampling::kBatteryChannel,
                        trigger_s + sampling::adc_hold_offset_s(sampling::kBatteryChannel));
        }
    }
    block.first_trigger_us = first_trigger_us;
}

double AdcModel::at_position(std::uint32_t channel, double x) const {
    const std::vector<double>& v = capture_.volts[channel];
    const std::size_t n = v.size();
    if (loop_) {
        while (x >= double(n)) {
            x -= double(n);
        }
        const auto i = static_cast<std::size_t>(x);
        const double f = x - double(i);
        const std::size_t j = i + 1 == n ? 0 : i + 1;  // the last sample runs into the first
        return v[i] + (v[j] - v[i]) * f;
    }
    if (x <= 0.0) {
        return v.front();
    }
    if (x >= double(n - 1)) {
        return v.back();
    }
    const auto i = static_cast<std::size_t>(x);
    const double f = x - double(i);
    return v[i] + (v[i + 1] - v[i]) * f;
}

}  // namespace kinelog::sim
