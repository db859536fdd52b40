// An analytic two-segment motion for tests and benchmarks of the kinematics pipeline:
// standing still, a smooth ramp, then periodic swinging of thigh and shank about a fixed
// hip, rendered into capture volts through the exact rigid-body relations of
// sagittal-model.md. Everything (angles, their derivatives, the knee's acceleration) is
// closed-form, so expected values are the truth itself. Frames are made on demand, so a
// 24 h recording costs no memory. The realistic walks come from kinelog-sim; this one
// exists so that the pipeline's own tests do not depend on the simulator.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "kinelog/host/capture_csv.hpp"
#include "kinelog/host/kinematics_csv.hpp"
#include "kinelog/host/kinematics_pipeline.hpp"

namespace kinelog::testing {

struct SyntheticWalkConfig {
    double rate_hz = 100.0;
    double duration_s = 60.0;
    double stand_s = 3.0;
    double ramp_s = 2.0;
    double stride_hz = 0.9;
    double thigh_length_m = 0.42;
    double gravity = 9.81;
    bool left_leg = false;
    double noise_v = 0.0;  // uniform white noise amplitude on every channel, V
    std::uint64_t seed = 1;
};

class SyntheticWalk {
public:
    explicit SyntheticWalk(const SyntheticWalkConfig& c) : c_(c) {
        setup_.shank_r1_m = 0.10;
        setup_.shank_r2_m = 0.36;
        setup_.thigh_r1_m = 0.08;
        setup_.thigh_r2_m = 0.34;
        setup_.gravity_m_s2 = c.gravity;
        setup_.leg = c.left_leg ? kin::Leg::left : kin::Leg::right;
        for (std::size_t ch = 0; ch < host::kCaptureChannels; ++ch) {
            const bool gyro = ch % host::kChannelsPerSegment == 4;
            // Unit-to-unit spread of offsets and gains, as a calibration would find them.
            const double k = static_cast<double>(ch);
            setup_.channels[ch].offset_v = 1.65 + 0.013 * std::sin(1.7 * k + 0.3);
            setup_.channels[ch].gain = (gyro ? 1.0 / 0.188 : 1.0 / 0.0275) * (1.0 + 0.04 * std::cos(2.3 * k));
        }
    }

    const host::SessionSetup& setup() const { return setup_; }
    std::size_t frames() const { return static_cast<std::size_t>(std::llround(c_.duration_s * c_.rate_hz)); }
    double rate_hz() const { return c_.rate_hz; }

    struct Jet {
        double v, d1, d2;
    };
    struct State {
        Jet shank, thigh;
        double knee_ax, knee_ay;
    };

    State state(double t) const {
        // Ramp r(t) from 0 to 1 between stand_s and stand_s + ramp_s (raised cosine).
        Jet r{0.0, 0.0, 0.0};
        if (t >= c_.stand_s + c_.ramp_s) {
            r = {1.0, 0.0, 0.0};
        } else if (t > c_.stand_s) {
            const double a = kPi / c_.ramp_s;
            const double x = a * (t - c_.stand_s);
            r = {0.5 * (1.0 - std::cos(x)), 0.5 * a * std::sin(x), 0.5 * a * a * std::cos(x)};
        }
        const double w = 2.0 * kPi * c_.stride_hz;
        auto swing = [&](double base, double a1, double p1, double a2, double p2) {
            const double s = a1 * std::sin(w * t + p1) + a2 * std::sin(2.0 * w * t + p2);
            const double s1 = a1 * w * std::cos(w * t + p1) + a2 * 2.0 * w * std::cos(2.0 * w * t + p2);
            const double s2 = -a1 * w * w * std::sin(w * t + p1) - a2 * 4.0 * w * w * std::sin(2.0 * w * t + p2);
            return Jet{base + r.v * s, r.d1 * s + r.v * s1, r.d2 * s + 2.0 * r.d1 * s1 + r.v * s2};
        };
        State st;
        st.thigh = swing(0.05, 0.40, 0.0, 0.06, 1.1);
        st.shank = swing(-0.02, 0.55, -1.2, 0.18, 0.4);
        // Hip fixed; knee = hip + L (sin phi, -cos phi).
        const double L = c_.thigh_length_m;
        const Jet& p = st.thigh;
        st.knee_ax = L * (std::cos(p.v) * p.d2 - std::sin(p.v) * p.d1 * p.d1);
        st.knee_ay = L * (std::sin(p.v) * p.d2 + std::cos(p.v) * p.d1 * p.d1);
        return st;
    }

    host::CaptureFrame frame(std::size_t n) const {
        const double t = static_cast<double>(n) / c_.rate_hz;
        const State st = state(t);
        host::CaptureFrame f;
        f.time_s = t;
        const double g = c_.gravity;
        auto strip = [&](std::size_t base, const Jet& phi, double ax, double ay, double r1, double r2) {
            const double ut_x = std::cos(phi.v), ut_y = std::sin(phi.v);
            const double ur_x = -std::sin(phi.v), ur_y = std::cos(phi.v);
            const double a_t = ax * ut_x + ay * ut_y, a_r = ax * ur_x + ay * ur_y;
            const double mirror = c_.left_leg ? -1.0 : 1.0;
            const std::array<double, 5> q{
                mirror * (a_t + g * std::sin(phi.v) + r1 * phi.d2), a_r + g * std::cos(phi.v) + r1 * phi.d1 * phi.d1,
                mirror * (a_t + g * std::sin(phi.v) + r2 * phi.d2), a_r + g * std::cos(phi.v) + r2 * phi.d1 * phi.d1,
                mirror * phi.d1};
            for (std::size_t k = 0; k < 5; ++k) {
                const auto& ch = setup_.channels[base + k];
                f.volts[base + k] = ch.offset_v + q[k] / ch.gain + noise(n, base + k);
            }
        };
        strip(0, st.shank, st.knee_ax, st.knee_ay, setup_.shank_r1_m, setup_.shank_r2_m);
        strip(5, st.thigh, 0.0, 0.0, setup_.thigh_r1_m, setup_.thigh_r2_m);
        return f;
    }

    host::KinematicsFrame truth(double t) const {
        const State st = state(t);
        host::KinematicsFrame k;
        using Q = host::KinematicsQuantity;
        k.time_s = t;
        k[Q::shank_angle] = st.shank.v;
        k[Q::thigh_angle] = st.thigh.v;
        k[Q::knee_angle] = st.thigh.v - st.shank.v;
        k[Q::shank_omega] = st.shank.d1;
        k[Q::thigh_omega] = st.thigh.d1;
        k[Q::shank_alpha] = st.shank.d2;
        k[Q::thigh_alpha] = st.thigh.d2;
        const double c = std::cos(st.shank.v), s = std::sin(st.shank.v);
        k[Q::knee_acc_t] = st.knee_ax * c + st.knee_ay * s;
        k[Q::knee_acc_r] = -st.knee_ax * s + st.knee_ay * c;
        k[Q::knee_acc_x] = st.knee_ax;
        k[Q::knee_acc_y] = st.knee_ay;
        return k;
    }

    host::Capture capture() const {
        host::Capture cap;
        if (c_.left_leg) cap.metadata.set("leg", "left");
        for (std::size_t n = 0; n < frames(); ++n) cap.push_back(frame(n));
        return cap;
    }

private:
    static constexpr double kPi = 3.14159265358979323846;
    double noise(std::size_t n, std::size_t ch) const {
        if (!(c_.noise_v > 0.0)) return 0.0;
        // splitmix64 of (seed, n, ch): reproducible without state, so frames can be
        // made in any order and on every pass alike.
        std::uint64_t z = c_.seed * 0x9E3779B97F4A7C15ull + n * 16 + ch + 1;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return c_.noise_v * (static_cast<double>(z >> 11) / 9007199254740992.0 * 2.0 - 1.0);
    }

    SyntheticWalkConfig c_;
    host::SessionSetup setup_;
};

/// The synthetic walk as a FrameSource (frames made on the fly).
class SyntheticWalkSource final : public host::FrameSource {
public:
    explicit SyntheticWalkSource(const SyntheticWalk& walk) : walk_(walk) {}
    void rewind() override { n_ = 0; }
    bool next(host::CaptureFrame& f) override {
        if (n_ >= walk_.frames()) return false;
        f = walk_.frame(n_++);
        return true;
    }
    double rate_hz() const override { return walk_.rate_hz(); }
    std::string name() const override { return "synthetic walk"; }

private:
    const SyntheticWalk& walk_;
    std::size_t n_ = 0;
};

}  // namespace kinelog::testing
