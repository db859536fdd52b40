#include "kinelog/host/session_sync.hpp"

#include <algorithm>
#include <cmath>

#include "kinelog/host/input_error.hpp"

namespace kinelog::host {

namespace lf = kinelog::logfmt;

namespace {
bool is_sync(const LogEvent& e) {
    return e.kind == lf::EventKind::sync_rising || e.kind == lf::EventKind::sync_falling;
}
}  // namespace

std::size_t sync_event_count(const DecodedSession& session) {
    return static_cast<std::size_t>(
        std::count_if(session.events.begin(), session.events.end(), is_sync));
}

double sync_event_time_s(const DecodedSession& session, const LogEvent& event) {
    return double(event.frame_index) / session.frame_rate_hz() +
#ifndef KINELOG_MUTANT_FRAME_CENTRE_SIGN
           (double(event.value) - kFrameCentreUs) * 1e-6;
#else  // mutation check only (docs/testing.md): the frame-centre offset added
           (double(event.value) + kFrameCentreUs) * 1e-6;
#endif
}

double estimate_sync_period(const std::vector<sync::Edge>& edges, const std::string& name) {
    std::vector<double> starts;
    for (const sync::Edge& e : edges) {
        if (e.active) starts.push_back(e.time_s);
    }
    if (starts.size() < 3) {
        throw InputError(name, 0, 0,
                         "too few sync pulses (" + std::to_string(starts.size()) +
                             ") to tell their period; give it");
    }
    std::vector<double> spacing;
    for (std::size_t i = 1; i < starts.size(); ++i) spacing.push_back(starts[i] - starts[i - 1]);
    std::vector<double> sorted = spacing;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    if (!(median > 0.0)) throw InputError(name, 0, 0, "sync edges do not advance in time");
    // Refined by a least-squares line through every pulse start against its place in
    // whole periods: a sender's late edge (a loaded host) moves it by a fraction of its
    // lateness over the number of pulses, where the span from first to last start would
    // take it whole if it fell on an end.
    std::vector<double> place{0.0};
    for (double d : spacing) place.push_back(place.back() + std::max(1.0, std::round(d / median)));
    const LineFit line = fit_line(place, starts);
    const double fitted = line.sxx > 0.0 ? line.slope : median;
    // A spacing far from whole periods (a garbled train) is the decoder's to report.
    return std::fabs(fitted - median) < 0.05 * median ? fitted : median;
}

SyncEdges session_sync_edges(const DecodedSession& session, const SessionSyncOptions& options,
                             const std::string& image_name) {
    SyncEdges out;
    for (const LogEvent& e : session.events) {
        if (!is_sync(e)) continue;
        const bool rising = e.kind == lf::EventKind::sync_rising;
        out.edges.push_back({sync_event_time_s(session, e), rising != options.active_low});
    }
    const std::string where = image_name + " session " + std::to_string(session.id);
    if (out.edges.empty()) throw InputError(where, 0, 0, "the session recorded no SYNC edges");
    std::stable_sort(out.edges.begin(), out.edges.end(),
                     [](const sync::Edge& a, const sync::Edge& b) { return a.time_s < b.time_s; });
    out.period_s = options.period_s ? *options.period_s : estimate_sync_period(out.edges, where);
    out.metadata.set("source", "kinelog export --sync");
    out.metadata.set("clock",
                     "logger session time (frame k at k / rate, edges on the frames' centres)");
    out.metadata.set("session", std::to_string(session.id));
    out.metadata.set("sync.active_level", options.active_low ? "low" : "high");
    return out;
}

}  // namespace kinelog::host
