// Scoring detected gait events against a generator's truth (docs/gait.md, "Acceptance"): the
// issue's acceptance figures, the matching of detections to true events, and the stride time
// error. Shared by the five-speed walks and the long mixed recording (tests/host/test_gait.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <optional>
#include <vector>

#include "kinelog/gait_events.hpp"
#include "kinelog/host/gait.hpp"

namespace kinelog::testing {

// The acceptance figures (issue 14): found and false events, and the timing errors.
inline constexpr double kMinFound = 0.99, kMaxFalse = 0.01;
inline constexpr double kIcMedianS = 0.010, kIcP95S = 0.030, kFcMedianS = 0.020, kFcP95S = 0.050;
inline constexpr double kStrideMaeS = 0.010;
// A detection belongs to the true event of its kind nearest to it, if within this.
inline constexpr double kMatchS = 0.2;

inline double percentile(std::vector<double> v, double p) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const double x = p * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

struct KindScore {
    std::size_t truth = 0, found = 0, detected = 0, false_events = 0;
    std::vector<double> abs_error_s;
    double found_fraction() const {
        return truth ? static_cast<double>(found) / static_cast<double>(truth) : 1.0;
    }
    double false_fraction() const {
        return detected ? static_cast<double>(false_events) / static_cast<double>(detected) : 0.0;
    }
};

struct Score {
    KindScore ic, fc;
    std::size_t during_standing = 0;  // detections while not walking (standing, sitting)
    std::size_t strides_compared = 0;
    double stride_mae_s = std::nan("");
};

// What the truth asks of a recording.
struct ScoringRules {
    // A true event at this time must be found (steady walking), and its error counts.
    std::function<bool(double)> must_find;
    // A detection at this time is one while standing or sitting.
    std::function<bool(double)> not_walking;
    // Two consecutive true ICs at these times make a stride whose time is compared.
    std::function<bool(double, double)> stride_counts;
};

// Detections against the truth: every detection must match a true event of its kind (else
// it is false); the true events `must_find` selects must be matched; the stride times of
// consecutive detected ICs both matched, against their true stride, where `stride_counts`.
inline Score score(const std::vector<host::GaitEventTime>& truth,
                   const std::vector<host::GaitEventTime>& detected, const ScoringRules& rules) {
    using gait::EventKind;
    Score s;
    std::vector<double> matched_truth_ic;  // per detected IC: its true time, or NaN
    std::vector<double> detected_ic;
    for (EventKind kind : {EventKind::initial_contact, EventKind::final_contact}) {
        KindScore& k = kind == EventKind::initial_contact ? s.ic : s.fc;
        std::vector<double> t, d;
        for (const auto& e : truth)
            if (e.kind == kind) t.push_back(e.time_s);
        for (const auto& e : detected)
            if (e.kind == kind) d.push_back(e.time_s);
        std::sort(t.begin(), t.end());
        std::sort(d.begin(), d.end());
        std::vector<bool> used(t.size(), false);
        for (double x : t) k.truth += rules.must_find(x) ? 1 : 0;
        k.detected = d.size();
        for (double x : d) {
            if (rules.not_walking(x)) ++s.during_standing;
            // The nearest unused true event within kMatchS (the truth is sorted: look only
            // about x).
            std::optional<std::size_t> best;
            const auto lo = static_cast<std::size_t>(
                std::lower_bound(t.begin(), t.end(), x - kMatchS) - t.begin());
            for (std::size_t i = lo; i < t.size() && t[i] <= x + kMatchS; ++i)
                if (!used[i] && (!best || std::fabs(t[i] - x) < std::fabs(t[*best] - x))) best = i;
            if (kind == EventKind::initial_contact) {
                detected_ic.push_back(x);
                matched_truth_ic.push_back(best ? t[*best] : std::nan(""));
            }
            if (!best) {
                ++k.false_events;
                continue;
            }
            used[*best] = true;
            if (rules.must_find(t[*best])) {
                ++k.found;
                k.abs_error_s.push_back(std::fabs(x - t[*best]));
            }
        }
    }
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < detected_ic.size(); ++i) {
        if (std::isnan(matched_truth_ic[i]) || std::isnan(matched_truth_ic[i + 1]) ||
            !rules.stride_counts(matched_truth_ic[i], matched_truth_ic[i + 1]))
            continue;
        sum += std::fabs((detected_ic[i + 1] - detected_ic[i]) -
                         (matched_truth_ic[i + 1] - matched_truth_ic[i]));
        ++s.strides_compared;
    }
    if (s.strides_compared) s.stride_mae_s = sum / static_cast<double>(s.strides_compared);
    return s;
}

// One walk: standing until `walk_s`, a ramp until `steady_s`; true events count as to be
// found from `steady_s` to `end_s` (a second before the recording ends: an FC shows by the
// swing peak after it, which may lie beyond the end); a detection before `walk_s` is one
// during standing.
inline Score score(const std::vector<host::GaitEventTime>& truth,
                   const std::vector<host::GaitEventTime>& detected, double walk_s, double steady_s,
                   double end_s) {
    return score(
        truth, detected,
        {[=](double t) { return t >= steady_s && t <= end_s; },
         [=](double t) { return t < walk_s; }, [=](double t0, double) { return t0 >= steady_s; }});
}

// True when the score meets every acceptance figure.
inline bool meets_acceptance(const Score& s) {
    return s.ic.found_fraction() >= kMinFound && s.fc.found_fraction() >= kMinFound &&
           s.ic.false_fraction() <= kMaxFalse && s.fc.false_fraction() <= kMaxFalse &&
           percentile(s.ic.abs_error_s, 0.5) <= kIcMedianS &&
           percentile(s.ic.abs_error_s, 0.95) <= kIcP95S &&
           percentile(s.fc.abs_error_s, 0.5) <= kFcMedianS &&
           percentile(s.fc.abs_error_s, 0.95) <= kFcP95S && s.during_standing == 0 &&
           s.strides_compared > 0 && s.stride_mae_s <= kStrideMaeS;
}

// One line of figures, `label` first.
inline void print_score(const char* label, const Score& s) {
    std::printf(
        "%s  IC %3zu/%3zu found, %zu false, error median %5.1f p95 %5.1f ms | FC %3zu/%3zu "
        "found, %zu false, "
        "error median %5.1f p95 %5.1f ms | stride MAE %5.2f ms (%zu) | %zu during standing\n",
        label, s.ic.found, s.ic.truth, s.ic.false_events, 1e3 * percentile(s.ic.abs_error_s, 0.5),
        1e3 * percentile(s.ic.abs_error_s, 0.95), s.fc.found, s.fc.truth, s.fc.false_events,
        1e3 * percentile(s.fc.abs_error_s, 0.5), 1e3 * percentile(s.fc.abs_error_s, 0.95),
        1e3 * s.stride_mae_s, s.strides_compared, s.during_standing);
}

}  // namespace kinelog::testing
