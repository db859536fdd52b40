// The two-segment sagittal walking model that drives the simulated sensors.
//
// Winter's normative hip and knee angles (one gait cycle, 2 % steps) are fitted by a
// truncated Fourier series, so the model is periodic and smooth and its first and second
// derivatives are exact (no numerical differentiation anywhere in the truth). The curves
// are scaled to a treadmill speed (cadence and amplitude, see docs/simulated-subject.md), the
// hip follows a small periodic path (treadmill: nearly fixed in x, vertical excursion
// twice per stride), and the rigid-body relations of docs/sagittal-model.md give the
// specific force anywhere on either segment. Signs and frames are those of that document.
#pragma once

#include <array>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "kinelog/host/gait.hpp"
#include "kinelog/session_setup.hpp"  // kStandardGravity, the model's default g

namespace kinelog::sim {

inline constexpr double kPi = 3.14159265358979323846;

/// Winter's normative gait curves: one cycle from heel strike, uniformly sampled.
struct WinterCurves {
    std::vector<double> hip_deg;       // hip flexion (thigh inclination, pelvis upright)
    std::vector<double> knee_deg;      // knee flexion
    double cycle_s = 0.0;              // stride (gait cycle) duration of the data
    double speed_m_s = 0.0;            // walking speed of the data
    std::vector<double> vertical_grf;  // N/kg, when the file has the column (else empty)
};

/// Foot-off when the data carry no ground reaction force: Winter's stance of about 62 %
/// of the cycle at normal cadence.
inline constexpr double kDefaultFootOffPhase = 0.62;
/// The vertical force below which the foot is off the ground: the usual 20 N threshold of
/// force-plate event detection, for an 80 kg subject (N/kg).
inline constexpr double kFootOffForceN_kg = 0.25;

/// Phase of foot-off (0-1): where the stance's vertical ground reaction force, linearly
/// interpolated between the samples, first falls below kFootOffForceN_kg after its
/// peaks; kDefaultFootOffPhase when the curves have no force.
double foot_off_phase(const WinterCurves& curves);

/// Reads winter-normal-cadence.csv (the mechmotum/gait-closed-loop-id layout: a title,
/// "Gait cycle duration:" and "Walking speed:" lines, a header with "hip angle" and
/// "knee angle" columns, a units line, then rows 0-100 % of the cycle). The 100 % row
/// starts the next cycle and is dropped. Throws host::InputError with line and column.
WinterCurves load_winter_csv(const std::string& path);

/// Value and first two derivatives of a scalar function of time.
struct Jet {
    double value = 0.0;
    double d1 = 0.0;
    double d2 = 0.0;
};

/// a0 + sum_k a_k cos(2 pi k p) + b_k sin(2 pi k p) over the phase p (period 1).
class FourierSeries {
  public:
    /// Least-squares fit of `harmonics` harmonics to `samples` taken at p = i / n.
    static FourierSeries fit(std::span<const double> samples, int harmonics);
    /// Value and derivatives with respect to the phase p.
    Jet at_phase(double p) const;
    double mean() const { return a0_; }
    int harmonics() const { return static_cast<int>(a_.size()); }

  private:
    double a0_ = 0.0;
    std::vector<double> a_, b_;
};

/// The scaling of Winter's normal-cadence curves to a treadmill speed v:
///   stride time   T(v) = reference_stride_s * (v / reference_speed)^-cadence_exponent
///   amplitude     k(v) = reference_amplitude * (v / reference_speed)^amplitude_exponent
/// (angle deviations from their cycle mean and the hip excursions multiplied by k).
/// The constants are fitted so the walks span the paper's Table 1 ranges from the
/// slowest to the fastest speed; docs/simulated-subject.md derives them.
struct SpeedScaling {
    double reference_speed_kmh = 4.6;
    double reference_stride_s = 1.325;
    double reference_amplitude = 0.99;
    double cadence_exponent = 0.283;
    double amplitude_exponent = 0.255;
};

/// The paper's five treadmill speeds, km/h.
inline constexpr std::array<double, 5> kPaperSpeedsKmh{1.4, 2.1, 2.7, 3.6, 4.6};

/// Geometry of the subject (true lengths, metres).
struct BodyGeometry {
    double thigh_length_m = 0.42;   // hip to knee centre
    double shank_length_m = 0.43;   // knee to ankle centre
    double hip_vertical_m = 0.030;  // half the vertical hip excursion at the reference speed
    double hip_forward_m = 0.035;   // half the fore-aft hip excursion about the mean speed
};

/// Stride time of the scaled curves at a speed: T(v) of SpeedScaling.
double stride_time_s(double speed_kmh, const SpeedScaling& scaling = {});

struct WalkTiming {
    double speed_kmh = 4.6;
    double stand_s = 3.0;  // standing still at the start (the static period)
    double ramp_s = 2.0;   // smooth transition from standing into steady walking
    /// Walking time from the end of standing; the last ramp_s of it blends back into
    /// standing still (the same smoothstep, reversed). Infinite: walks to the end.
    double walk_s = std::numeric_limits<double>::infinity();
};

/// One segment's angle and its derivatives.
struct SegmentMotion {
    double phi = 0.0;    // rad from vertical, distal end anterior positive
    double omega = 0.0;  // rad/s
    double alpha = 0.0;  // rad/s^2
};

struct Vec2 {
    double x = 0.0;
    double y = 0.0;
};

/// The whole body state at one instant.
struct BodyState {
    SegmentMotion shank;
    SegmentMotion thigh;
    Vec2 hip_pos;             // m, global, relative to the hip's mean position on the treadmill
    Vec2 knee_pos;            // m
    Vec2 hip_acc;             // m/s^2, global
    Vec2 knee_acc;            // m/s^2, global
    double gait_phase = 0.0;  // 0 at heel strike of the instrumented leg
    bool walking = false;     // past the standing period
};

/// Quintic smoothstep from 0 at t0 to 1 at t0 + duration, with zero first and second
/// derivatives at both ends (a step at t0 when duration is not positive).
Jet smoothstep(double t, double t0, double duration);
/// The product of two functions of time, by the product rule.
Jet product(const Jet& a, const Jet& b);

/// Specific force (a - g_vec) along u_t and u_r at distance r from the segment's
/// proximal joint, whose centre accelerates with a0: the exact rigid-body relations.
struct AxisForce {
    double t = 0.0;
    double r = 0.0;
};
AxisForce specific_force(const SegmentMotion& m, Vec2 a0, double r_m, double g);

/// Acceleration of the proximal end of a segment whose distal end is fixed (standing,
/// sitting with the foot on the ground): proximal = distal + length u_r.
Vec2 proximal_acc(const SegmentMotion& m, double length);

/// The body with the foot on the ground (the ankle fixed): the segments' angles as given
/// (value and derivatives), the knee and the hip moving with them about the ankle.
BodyState foot_on_ground(const Jet& shank, const Jet& thigh, const BodyGeometry& body);

/// Quiet standing: the ankle fixed, shank and thigh swaying by sums of sines about upright
/// (docs/simulated-subject.md), the sway multiplied by `envelope` (its value and
/// derivatives: 1 is the full sway, a smoothstep fades it in or out).
BodyState quiet_standing_state(double t, const BodyGeometry& body, const Jet& envelope = {1.0});

/// Acceleration of the knee in the shank frame (tangential, radial).
AxisForce knee_acc_shank_frame(const BodyState& s);

class WalkingModel {
  public:
    WalkingModel(const WinterCurves& curves, const WalkTiming& timing,
                 const BodyGeometry& body = {}, const SpeedScaling& scaling = {},
                 int harmonics = 12);

    BodyState at(double t) const;
    double stride_s() const { return stride_s_; }
    double amplitude_factor() const { return amplitude_; }
    double foot_off_phase() const { return foot_off_phase_; }
    /// The instrumented leg's initial contacts (phase 0) and foot-offs (foot_off_phase())
    /// from the end of standing to `duration_s` (and to the end of walking, WalkTiming::
    /// walk_s, whose last heel strike is the foot coming to rest), in time order; none
    /// while standing.
    std::vector<host::GaitEventTime> events(double duration_s) const;
    const WalkTiming& timing() const { return timing_; }

  private:
    FourierSeries hip_;
    FourierSeries knee_;
    WalkTiming timing_;
    BodyGeometry body_;
    double stride_s_ = 1.0;
    double amplitude_ = 1.0;
    double foot_off_phase_ = kDefaultFootOffPhase;
};

}  // namespace kinelog::sim
