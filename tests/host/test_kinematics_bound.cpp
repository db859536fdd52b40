// The whole offline pipeline (calibration, static period, zero-phase 6th-order 3 Hz
// Butterworth, integration, Eq. 2-7, 50 Hz) in float and in Q15.16 against double on a
// 60 s walk with sensor noise: the documented bounds of docs/kinematics.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/synthetic_walk.hpp"
#include "kinelog/fixed.hpp"
#include "kinelog/host/kinematics_pipeline.hpp"
#include "kinelog/host/zero_phase_stages.hpp"

using namespace kinelog;
using namespace kinelog::host;
using kinelog::testing::SyntheticWalk;
using kinelog::testing::SyntheticWalkConfig;
using kinelog::testing::SyntheticWalkSource;

namespace {

template <class T>
Kinematics run_filtered(const SyntheticWalk& walk, bool block_wise) {
    SyntheticWalkSource src(walk);
    const dsp::Sos<T> sos = design_low_pass<T>(LowPass{}, walk.rate_hz());
    MemoryKinematicsSink sink;
    if (block_wise) {
        BlockZeroPhaseStage<T> stage(sos, 1000);
        run_kinematics_pipeline<T>(src, walk.setup(), PipelineOptions{}, stage, sink);
    } else {
        auto stage = make_whole_signal_stage<T>(sos);
        run_kinematics_pipeline<T>(src, walk.setup(), PipelineOptions{}, *stage, sink);
    }
    return std::move(sink.kinematics);
}

std::array<double, kKinematicsQuantities> max_difference(const Kinematics& a, const Kinematics& b) {
    std::array<double, kKinematicsQuantities> d{};
    for (std::size_t q = 0; q < kKinematicsQuantities; ++q)
        for (std::size_t i = 0; i < a.size(); ++i)
            d[q] = std::max(d[q], std::fabs(a.columns[q][i] - b.columns[q][i]));
    return d;
}

// Per quantity: the bound of fix_t against double (docs/kinematics.md), in the column order.
constexpr std::array<double, kKinematicsQuantities> kFixedBound{
    0.005, 0.005, 0.005,   // angles, rad (the acceptance: shank angle within 0.005 rad)
    0.005, 0.005,          // omega, rad/s
    0.05, 0.05,            // alpha, rad/s^2
    0.02, 0.02, 0.02, 0.02 // knee acceleration, m/s^2
};
constexpr std::array<double, kKinematicsQuantities> kFloatBound{
    1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};

SyntheticWalk noisy_walk_60s() {
    SyntheticWalkConfig cfg;
    cfg.duration_s = 60.0;
    cfg.noise_v = 0.003;
    cfg.seed = 7;
    return SyntheticWalk(cfg);
}

}  // namespace

TEST(KinematicsBound, FixedAndFloatAgainstDoubleOn60sWalk) {
    const SyntheticWalk walk = noisy_walk_60s();
    const Kinematics d = run_filtered<double>(walk, false);
    const Kinematics f = run_filtered<float>(walk, false);
    const Kinematics x = run_filtered<fix_t>(walk, false);
    ASSERT_EQ(d.size(), 3000u);
    ASSERT_EQ(x.size(), d.size());
    const auto dx = max_difference(x, d);
    const auto df = max_difference(f, d);
    for (std::size_t q = 0; q < kKinematicsQuantities; ++q) {
        std::printf("%-12s max |fix_t - double| %.3g   max |float - double| %.3g\n",
                    std::string(name_of(static_cast<KinematicsQuantity>(q))).c_str(), dx[q], df[q]);
        EXPECT_LE(dx[q], kFixedBound[q]) << name_of(static_cast<KinematicsQuantity>(q));
        EXPECT_LE(df[q], kFloatBound[q]) << name_of(static_cast<KinematicsQuantity>(q));
    }
    EXPECT_GT(dx[0], 0.0);
}

TEST(KinematicsBound, BlockWiseEqualsWholeSignal) {
    const SyntheticWalk walk = noisy_walk_60s();
    const Kinematics whole = run_filtered<double>(walk, false);
    const Kinematics blocks = run_filtered<double>(walk, true);
    ASSERT_EQ(whole.size(), blocks.size());
    const auto d = max_difference(whole, blocks);
    for (std::size_t q = 0; q < kKinematicsQuantities; ++q) EXPECT_LE(d[q], 1e-9) << q;
}

// Exact signals: the low-pass (3 Hz against the walk's 0.9 and 1.8 Hz) costs well under 1 %.
TEST(KinematicsBound, FilteredDoubleTracksTruth) {
    SyntheticWalkConfig cfg;
    cfg.duration_s = 60.0;
    const SyntheticWalk walk(cfg);
    const Kinematics d = run_filtered<double>(walk, true);
    for (std::size_t q = 0; q < kKinematicsQuantities; ++q) {
        double sq = 0.0, lo = INFINITY, hi = -INFINITY;
        std::size_t n = 0;
        for (std::size_t i = 0; i < d.size(); ++i) {
            const double t = d.time_s[i];
            if (t < 1.0 || t > 59.0) continue;
            const double truth = walk.truth(t).values[q];
            sq += (d.columns[q][i] - truth) * (d.columns[q][i] - truth);
            lo = std::min(lo, truth);
            hi = std::max(hi, truth);
            ++n;
        }
        const double rms = std::sqrt(sq / static_cast<double>(n));
        // The knee accelerations hold products of the swing (harmonics above 3 Hz) that the
        // paper's low-pass removes by design; the segment quantities have none.
        const bool knee_acc = q >= static_cast<std::size_t>(KinematicsQuantity::knee_acc_t);
        EXPECT_LT(rms, (knee_acc ? 0.03 : 0.01) * (hi - lo)) << name_of(static_cast<KinematicsQuantity>(q)) << " rms " << rms;
    }
}
