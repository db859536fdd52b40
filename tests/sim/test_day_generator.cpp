// The long mixed recording (`kinelog-sim day`, docs/simulated-subject.md "A day"): the plan
// from a seed, a capture and truth without jumps between activities, events only in walking
// bouts and in order, and the cost of an hour at 100 Hz. `kinelog gait` against its events:
// tests/host/test_gait.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "kinelog/sim/capture_generator.hpp"
#include "kinelog/sim/day_scenario.hpp"

namespace {

using namespace kinelog::sim;
using kinelog::gait::EventKind;

const std::string kWinter = std::string(KINELOG_SHARED_DATA) + "/winter/winter-normal-cadence.csv";

const WinterCurves& curves() {
    static const WinterCurves c = load_winter_csv(kWinter);
    return c;
}

DayPlan plan_of(double minutes, std::uint64_t seed) {
    DayPlan p;
    p.duration_s = 60.0 * minutes;
    p.seed = seed;
    return p;
}

// What a sample of the day is: steady walking, a ramp into or out of it, or neither.
enum class Part : std::size_t { steady, ramp, other };

// Largest sample-to-sample change of each series per part: a step between two samples of
// one part belongs to it; a step across parts to the other (standing, sitting) if either
// sample is, else to the ramps.
template <std::size_t N>
std::array<std::array<double, N>, 3> largest_steps(const std::array<std::vector<double>, N>& series,
                                                   const std::vector<Part>& part) {
    std::array<std::array<double, N>, 3> out{};
    for (std::size_t c = 0; c < N; ++c)
        for (std::size_t i = 1; i < series[c].size(); ++i) {
            const Part p = std::max(part[i], part[i - 1]);
            double& m = out[static_cast<std::size_t>(p)][c];
            m = std::max(m, std::fabs(series[c][i] - series[c][i - 1]));
        }
    return out;
}

}  // namespace

TEST(DayPlan, IsContiguousDeterministicAndMixed) {
    const auto a = plan_day(plan_of(60, 5));
    const auto b = plan_day(plan_of(60, 5));
    const auto c = plan_day(plan_of(60, 6));
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].activity, b[i].activity);
        EXPECT_DOUBLE_EQ(a[i].end_s, b[i].end_s);
    }
    EXPECT_NE(day_segments_csv(a), day_segments_csv(c));
    EXPECT_EQ(a.front().activity, Activity::stand);
    EXPECT_DOUBLE_EQ(a.front().end_s, 10.0);
    EXPECT_DOUBLE_EQ(a.back().end_s, 3600.0);
    std::set<Activity> seen;
    std::set<double> speeds;
    double walking = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        seen.insert(a[i].activity);
        if (i > 0) {
            EXPECT_DOUBLE_EQ(a[i].start_s, a[i - 1].end_s);
        }
        EXPECT_GT(a[i].end_s, a[i].start_s);
        if (i > 0 && a[i].activity == Activity::stand) {
            EXPECT_NE(a[i - 1].activity, Activity::stand) << "two standings in a row";
        }
        if (a[i].walking()) {
            walking += a[i].end_s - a[i].start_s;
            EXPECT_NEAR(a[i].end_s - a[i].start_s, a[i].strides * stride_time_s(a[i].speed_kmh),
                        1e-9);
            // A bout starts and ends standing: walking never meets sitting or walking.
            EXPECT_EQ(a[i - 1].activity, Activity::stand);
            ASSERT_LT(i + 1, a.size());
            EXPECT_EQ(a[i + 1].activity, Activity::stand);
        }
        if (a[i].activity == Activity::walk) speeds.insert(a[i].speed_kmh);
        if (a[i].activity == Activity::sit) {
            EXPECT_EQ(a[i - 1].activity, Activity::sit_down);
            EXPECT_EQ(a[i + 1].activity, Activity::stand_up);
        }
    }
    EXPECT_EQ(seen.size(), 6u) << "stand, sit-down, sit, stand-up, walk, turn";
    EXPECT_GE(speeds.size(), 4u);
    std::printf("1-hour plan, seed 5: %zu segments, %.0f s walking at %zu speeds\n", a.size(),
                walking, speeds.size());
}

// Exact signals (no noise, vibration or quantisation): every sample-to-sample change of the
// capture's volts and of the truth while standing or sitting, in the transitions between
// them and in the pauses is at most the largest change within the day's steady walking, so
// nothing jumps where one activity meets the next; in the ramps into and out of each bout
// (the amplitude's smoothstep times the gait cycle, as `walk --ramp` has it) at most 5 %
// more.
TEST(DayCapture, HasNoJumpLargerThanWalkingsOwn) {
    GeneratorConfig g;
    g.seed = 3;
    g.realism = Realism::ideal();
    const SessionGenerator gen(g);
    constexpr double kRamp = 2.0;
    const DayModel model(curves(), plan_day(plan_of(60, 3)), kRamp);
    const auto day = gen.day(model);
    std::vector<Part> part(day.capture.size());
    for (std::size_t i = 0; i < part.size(); ++i) {
        const double t = day.capture.time_s[i];
        const DaySegment& s = model.segment_at(t);
        part[i] = !s.walking()                                     ? Part::other
                  : t >= s.start_s + kRamp && t <= s.end_s - kRamp ? Part::steady
                                                                   : Part::ramp;
    }
    const auto volts = largest_steps(day.capture.volts, part);
    const auto truth = largest_steps(day.truth.columns, part);
    auto check = [](const std::string& what, std::size_t c, const auto& steps) {
        const double walk = steps[0][c], ramp = steps[1][c], other = steps[2][c];
        std::printf(
            "%-16s largest step: steady walking %.4f, ramps %.4f (%+.1f %%), standing "
            "and sitting %.4f (%+.1f %%)\n",
            what.c_str(), walk, ramp, 100.0 * (ramp / walk - 1.0), other,
            100.0 * (other / walk - 1.0));
        EXPECT_LE(other, walk) << what;
        EXPECT_LE(ramp, 1.05 * walk) << what;
    };
    for (std::size_t c = 0; c < volts[0].size(); ++c)
        check("capture ch " + std::to_string(c), c, volts);
    for (std::size_t q = 0; q < truth[0].size(); ++q)
        check(std::string(kinelog::host::kKinematicsHeader[q + 1]), q, truth);
    // Sitting is thigh horizontal, shank vertical, still.
    using Q = kinelog::host::KinematicsQuantity;
    for (const auto& s : model.segments()) {
        if (s.activity != Activity::sit) continue;
        const auto i = static_cast<std::size_t>(std::ceil(s.start_s * g.rate_hz));
        EXPECT_NEAR(day.truth.column(Q::thigh_angle)[i], kPi / 2.0, 1e-12);
        EXPECT_NEAR(day.truth.column(Q::shank_angle)[i], 0.0, 1e-12);
        EXPECT_NEAR(day.truth.column(Q::knee_angle)[i], kPi / 2.0, 1e-12);
        EXPECT_EQ(day.truth.column(Q::shank_omega)[i], 0.0);
    }
}

// Every event lies in a walking bout (turns included), none while standing or sitting; each
// bout has one FC and one IC per stride, alternating, from an FC (the first heel strike is
// the standing's) to the IC that ends the bout, at the model's stride.
TEST(DayCapture, EventsLieInWalkingBoutsInOrder) {
    const DayModel model(curves(), plan_day(plan_of(60, 4)), 2.0);
    const auto events = model.events();
    ASSERT_FALSE(events.empty());
    for (std::size_t i = 1; i < events.size(); ++i)
        EXPECT_GT(events[i].time_s, events[i - 1].time_s);
    std::size_t k = 0;
    for (const DaySegment& s : model.segments()) {
        std::size_t ic = 0, fc = 0;
        while (k < events.size() && events[k].time_s <= s.end_s + 1e-9) {
            const auto& e = events[k];
            ASSERT_TRUE(s.walking())
                << "event at " << e.time_s << " s during " << activity_name(s.activity);
            EXPECT_GT(e.time_s, s.start_s);
            const EventKind expect =
                (ic + fc) % 2 == 0 ? EventKind::final_contact : EventKind::initial_contact;
            EXPECT_EQ(e.kind, expect) << "at " << e.time_s << " s";
            (e.kind == EventKind::initial_contact ? ic : fc)++;
            if (e.kind == EventKind::initial_contact) {
                EXPECT_NEAR(e.time_s,
                            s.start_s + static_cast<double>(ic) * stride_time_s(s.speed_kmh), 1e-6);
            }
            ++k;
        }
        if (s.walking()) {
            EXPECT_EQ(ic, static_cast<std::size_t>(s.strides)) << "bout at " << s.start_s;
            EXPECT_EQ(fc, static_cast<std::size_t>(s.strides)) << "bout at " << s.start_s;
        }
    }
    EXPECT_EQ(k, events.size());
}

// An hour at 100 Hz, realistic, capture and truth in memory: a few seconds (the optimised
// build; the sanitizers' is many times slower and only printed).
TEST(DayCapture, AnHourAt100HzTakesAFewSeconds) {
    const auto start = std::chrono::steady_clock::now();
    GeneratorConfig g;
    g.seed = 1;
    const SessionGenerator gen(g);
    const DayModel model(curves(), plan_day(plan_of(60, 1)), 2.0);
    const auto day = gen.day(model);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double mb =
        static_cast<double>(day.capture.size()) * 8.0 *
        static_cast<double>(1 + day.capture.volts.size() + 1 + day.truth.columns.size()) / 1e6;
    std::printf("1 hour at 100 Hz: %zu samples, %zu events, %.2f s, capture and truth %.0f MB\n",
                day.capture.size(), day.events.size(), seconds, mb);
    EXPECT_EQ(day.capture.size(), 360001u);
    EXPECT_LT(mb, 100.0);
#if !defined(__SANITIZE_ADDRESS__)
    EXPECT_LT(seconds, 10.0);
#endif
}
