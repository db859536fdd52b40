#include "kinelog/sim/day_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "kinelog/host/input_error.hpp"

namespace kinelog::sim {

namespace {

// How far the shank leans forward (the knee ahead of the ankle) halfway through sitting down
// or standing up, rad.
constexpr double kShankLeanRad = 0.25;

// 64 u^3 (1 - u)^3 over [t0, t0 + duration]: 0 at both ends with zero first and second
// derivatives, 1 halfway.
Jet bump(double t, double t0, double duration) {
    const double u = (t - t0) / duration;
    if (u <= 0.0 || u >= 1.0) return {};
    const double v = 1.0 - u;
    return {64.0 * u * u * u * v * v * v, 192.0 * u * u * v * v * (1.0 - 2.0 * u) / duration,
            384.0 * u * v * (1.0 - 5.0 * u + 5.0 * u * u) / (duration * duration)};
}

WalkTiming timing_of(const DaySegment& s, double ramp_s) {
    WalkTiming w;
    w.speed_kmh = s.speed_kmh;
    w.stand_s = s.start_s;
    w.ramp_s = ramp_s;
    w.walk_s = s.end_s - s.start_s;
    return w;
}

}  // namespace

std::string_view activity_name(Activity a) {
    switch (a) {
        case Activity::stand:
            return "stand";
        case Activity::sit_down:
            return "sit-down";
        case Activity::sit:
            return "sit";
        case Activity::stand_up:
            return "stand-up";
        case Activity::walk:
            return "walk";
        case Activity::turn:
            return "turn";
    }
    return "?";
}

std::vector<DaySegment> plan_day(const DayPlan& p, const SpeedScaling& scaling) {
    auto bad = [](const std::string& what) { throw host::InputError("day plan: " + what); };
    if (p.speeds_kmh.empty()) bad("no walking speeds");
    for (double v : p.speeds_kmh)
        if (!(v >= 0.5 && v <= 8.0)) bad("walking speed outside 0.5..8 km/h");
    if (!(p.bout_min_s > 0.0 && p.bout_min_s <= p.bout_max_s)) bad("bout durations");
    if (!(p.pause_min_s >= 0.0 && p.pause_min_s <= p.pause_max_s)) bad("pause durations");
    if (!(p.rest_min_s > 0.0 && p.rest_min_s <= p.rest_max_s)) bad("standing durations");
    if (!(p.sit_min_s > 0.0 && p.sit_min_s <= p.sit_max_s)) bad("sitting durations");
    if (!(p.first_stand_s > 0.0) || !(p.duration_s > p.first_stand_s))
        bad("the day must be longer than its first standing");
    if (!(p.ramp_s >= 0.0) || !(p.sit_transition_s > 0.0) || p.turn_strides < 1)
        bad("ramp, sitting transition or turn strides");

    std::mt19937_64 rng(p.seed ^ 0x6461792d706c616eull);  // "day-plan"
    auto uniform = [&](double lo, double hi) {
        return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    };
    std::vector<DaySegment> out;
    double t = 0.0;
    auto add = [&](Activity a, double d, double speed = 0.0, int strides = 0) {
        if (a == Activity::stand && !out.empty() && out.back().activity == Activity::stand)
            out.back().end_s = t + d;  // a pause and a rest are one standing
        else
            out.push_back({a, t, t + d, speed, strides});
        t += d;
    };
    auto left = [&] { return p.duration_s - t; };
    // A walking bout of about `seconds` at `speed`: whole strides, at least `min_strides` and
    // enough for the ramps in and out not to overlap; false when it does not fit before the
    // end with a pause after it.
    auto walk = [&](Activity a, double speed, double seconds, int min_strides) {
        const double T = stride_time_s(speed, scaling);
        const int need = std::max(min_strides, static_cast<int>(std::ceil(2.0 * p.ramp_s / T)));
        int n = std::max(need, static_cast<int>(std::lround(seconds / T)));
        n = std::min(n, static_cast<int>(std::floor((left() - p.pause_max_s) / T)));
        if (n < need) return false;
        add(a, n * T, speed, n);
        return true;
    };
    add(Activity::stand, p.first_stand_s);
    std::uniform_int_distribution<std::size_t> pick(0, p.speeds_kmh.size() - 1);
    while (left() > 0.0) {
        const double speed = p.speeds_kmh[pick(rng)];
        if (!walk(Activity::walk, speed, uniform(p.bout_min_s, p.bout_max_s), 3)) break;
        add(Activity::stand, uniform(p.pause_min_s, p.pause_max_s));
        const double r = uniform(0.0, 1.0);
        if (r < 0.35) {  // a turn, then walking on
            if (!walk(Activity::turn, std::max(0.5, p.turn_speed_factor * speed), 0.0,
                      p.turn_strides))
                break;
            add(Activity::stand, uniform(p.pause_min_s, p.pause_max_s));
        } else if (r < 0.5) {  // a pause only, then walking on at another speed
        } else if (r < 0.75) {
            const double d = uniform(p.rest_min_s, p.rest_max_s);
            if (d >= left()) break;
            add(Activity::stand, d);
        } else {
            const double d = uniform(p.sit_min_s, p.sit_max_s);
            if (2.0 * p.sit_transition_s + d + p.pause_max_s >= left()) break;
            add(Activity::sit_down, p.sit_transition_s);
            add(Activity::sit, d);
            add(Activity::stand_up, p.sit_transition_s);
            add(Activity::stand, uniform(p.pause_min_s, p.pause_max_s));
        }
    }
    // The rest of the day standing.
    if (out.back().activity == Activity::stand)
        out.back().end_s = p.duration_s;
    else if (left() > 0.0)
        out.push_back({Activity::stand, t, p.duration_s, 0.0, 0});
    else
        out.back().end_s = p.duration_s;
    return out;
}

std::string day_segments_csv(const std::vector<DaySegment>& segments) {
    std::string text = "start_s,end_s,activity,speed_km_h,strides\n";
    char line[128];
    for (const DaySegment& s : segments) {
        std::snprintf(line, sizeof line, "%.6f,%.6f,%s,%.3f,%d\n", s.start_s, s.end_s,
                      std::string(activity_name(s.activity)).c_str(), s.speed_kmh, s.strides);
        text += line;
    }
    return text;
}

DayModel::DayModel(const WinterCurves& curves, std::vector<DaySegment> segments, double ramp_s,
                   const BodyGeometry& body, const SpeedScaling& scaling)
    : segments_(std::move(segments)), ramp_s_(ramp_s), body_(body) {
    if (segments_.empty()) throw host::InputError("a day needs at least one segment");
    for (std::size_t i = 0; i < segments_.size(); ++i) {
        const DaySegment& s = segments_[i];
        starts_.push_back(s.start_s);
        if (!(s.end_s > s.start_s) ||
            (i > 0 && std::fabs(s.start_s - segments_[i - 1].end_s) > 1e-9))
            throw host::InputError("day segments must be contiguous and not empty");
        walk_index_.push_back(s.walking() ? static_cast<int>(walks_.size()) : -1);
        if (s.walking()) walks_.emplace_back(curves, timing_of(s, ramp_s), body, scaling);
    }
}

std::size_t DayModel::index_at(double t) const {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), t);
    return it == starts_.begin() ? 0 : static_cast<std::size_t>(it - starts_.begin()) - 1;
}

const DaySegment& DayModel::segment_at(double t) const { return segments_[index_at(t)]; }

BodyState DayModel::at(double t) const {
    const std::size_t i = index_at(t);
    const DaySegment& s = segments_[i];
    const double d = s.end_s - s.start_s;
    const Jet up{kPi / 2.0};  // the thigh horizontal, seated
    switch (s.activity) {
        case Activity::walk:
        case Activity::turn:
            return walks_[static_cast<std::size_t>(walk_index_[i])].at(t);
        case Activity::stand: {
            // The sway fades in and out over a second (less in a short pause), so it meets
            // the still, upright ends of walking and of standing up without a jump.
            const double r = std::min(1.0, d / 2.0);
            const Jet in = smoothstep(t, s.start_s, r);
            const Jet out = smoothstep(t, s.end_s - r, r);
            return quiet_standing_state(t, body_,
                                        product(in, Jet{1.0 - out.value, -out.d1, -out.d2}));
        }
        case Activity::sit_down:
        case Activity::stand_up: {
            Jet u = smoothstep(t, s.start_s, d);
            if (s.activity == Activity::stand_up) u = {1.0 - u.value, -u.d1, -u.d2};
            const Jet lean = bump(t, s.start_s, d);
            return foot_on_ground(
                {-kShankLeanRad * lean.value, -kShankLeanRad * lean.d1, -kShankLeanRad * lean.d2},
                {up.value * u.value, up.value * u.d1, up.value * u.d2}, body_);
        }
        case Activity::sit:
            return foot_on_ground({}, up, body_);
    }
    return {};
}

std::vector<host::GaitEventTime> DayModel::events() const {
    std::vector<host::GaitEventTime> out;
    for (const WalkingModel& w : walks_) {
        const auto e = w.events(w.timing().stand_s + w.timing().walk_s);
        out.insert(out.end(), e.begin(), e.end());
    }
    return out;
}

bool DayModel::last_strike(double t, Strike& out) const {
    const std::size_t i = index_at(t);
    const DaySegment& s = segments_[i];
    if (!s.walking()) return false;
    const WalkingModel& w = walks_[static_cast<std::size_t>(walk_index_[i])];
    const double T = w.stride_s();
    const double hs = s.start_s + std::floor((t - s.start_s) / T) * T;
    const double ramp = std::max(ramp_s_, 1e-9);
    out.time_s = hs;
    out.weight = std::clamp(std::min((hs - s.start_s) / ramp, (s.end_s - hs) / ramp), 0.0, 1.0);
    out.speed_kmh = s.speed_kmh;
    return true;
}

}  // namespace kinelog::sim
