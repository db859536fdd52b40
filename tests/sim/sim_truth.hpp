// Test helpers shared by the simulator acceptance tests: a synthetic walking-like
// capture, and the truth the ADC model produced (every queued block, decimated here
// independently of the firmware's sampler) to compare a decoded flash image with.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kinelog/fw/board.hpp"
#include "kinelog/fw/sampler.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/sampling.hpp"

namespace kinelog::simtest {

/// A capture with gait-like content: per channel a 1 Hz stride fundamental and two
/// harmonics around 1.65 V, plus 1-1.5 mV of seeded white noise (the board's sensor noise).
inline host::Capture synthetic_walk(double seconds, std::uint64_t seed, double rate_hz = 100.0) {
    host::Capture c;
    c.metadata.set("source", "synthetic walk for simulator tests");
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    const auto n = static_cast<std::size_t>(seconds * rate_hz);
    for (std::size_t i = 0; i < n; ++i) {
        host::CaptureFrame f;
        f.time_s = double(i) / rate_hz;
        for (std::size_t k = 0; k < host::kCaptureChannels; ++k) {
            const bool gyro = k % 5 == 4;
            const double a = gyro ? 0.9 : 0.35;
            const double phase = 0.4 * double(k);
            const double w = 2.0 * M_PI * 0.95;
            f.volts[k] = 1.65 + a * std::sin(w * f.time_s + phase) +
                         0.3 * a * std::sin(2.0 * w * f.time_s + 2.0 * phase) +
                         0.1 * a * std::sin(3.0 * w * f.time_s) + (gyro ? 0.0015 : 0.001) * noise(rng);
        }
        c.push_back(f);
    }
    return c;
}

/// One sampling run (a start_sampling() after power-on): its frames as the ADC model
/// produced them.
struct TruthRun {
    bool seen = false;           // at least one block converted
    std::uint64_t start_us = 0;  // first block's first trigger
    std::vector<sampling::Frame> frames;      // by index (index i at position i)
    std::vector<std::uint64_t> frame_ready_us;  // when the block reached the queue
    std::vector<std::uint64_t> first_trigger_us;
    std::uint32_t dropped = 0;  // blocks the queue refused
};

class Truth {
public:
    void observe(const fw::AdcBlock& block, std::uint32_t run, bool queued, std::uint64_t now_us) {
        if (run > runs_.size()) {
            runs_.resize(run);  // runs cut before their first block stay empty
        }
        TruthRun& r = runs_[run - 1];
        if (!r.seen) {
            r.seen = true;
            r.start_us = block.first_trigger_us;
        }
        if (!queued) {
            ++r.dropped;
        }
        if (block.sequence < fw::Sampler::kSettlingBlocks) {
            return;
        }
        sampling::Frame f{};
        f.index = block.sequence - fw::Sampler::kSettlingBlocks;
        std::array<std::uint32_t, sampling::kChannelCount> sum{};
        for (std::size_t i = 0; i < block.raw.size(); ++i) {
            sum[i % sampling::kChannelCount] += block.raw[i];
        }
        for (std::size_t c = 0; c < sampling::kChannelCount; ++c) {
            f.counts[c] = static_cast<std::uint16_t>(sum[c]);
        }
        r.frames.push_back(f);
        r.frame_ready_us.push_back(now_us);
        r.first_trigger_us.push_back(block.first_trigger_us);
    }
    const std::vector<TruthRun>& runs() const { return runs_; }

private:
    std::vector<TruthRun> runs_;
};

}  // namespace kinelog::simtest
