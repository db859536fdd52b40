// The time a session's SYNC edge gets on the export timeline, against a hand computation
// from docs/sync.md and docs/sampling.md: frame k is at k / 100 Hz; a frame's value is the
// mean of 16 scans 625 us apart, the first one scan period after the frame's instant, so
// the frame stands for the instant 625 + 7.5 x 625 = 5312.5 us after it; an edge logged
// `value` us after frame k's instant is at k / 100 + (value - 5312.5) us. The offset is
// subtracted: an edge 7 ms after the instant is 1.6875 ms after the frame's time, one
// 1 ms after the instant is 4.3125 ms before it.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "kinelog/host/session_sync.hpp"
#include "kinelog/host/sync_edges.hpp"

namespace {

using namespace kinelog::host;
namespace lf = kinelog::logfmt;

DecodedSession session_with_edges() {
    DecodedSession s;
    s.id = 3;
    s.have_start = true;
    s.start.frame_rate_mhz = 100'000;
    // Rising 7000 us after frame 250, falling 1000 us after frame 260, then pulses every
    // 0.5 s (rising at value 7000), so the period is estimable.
    s.events.push_back({250, lf::EventKind::sync_rising, 7000});
    s.events.push_back({260, lf::EventKind::sync_falling, 1000});
    for (std::uint32_t k = 1; k <= 3; ++k) {
        s.events.push_back({250 + 50 * k, lf::EventKind::sync_rising, 7000});
        s.events.push_back({260 + 50 * k, lf::EventKind::sync_falling, 1000});
    }
    return s;
}

TEST(SyncEdgeTime, FrameCentreOffsetIsSubtractedByHand) {
    EXPECT_DOUBLE_EQ(kFrameCentreUs, 5312.5);
    const DecodedSession s = session_with_edges();
    // 250 / 100 + (7000 - 5312.5) us = 2.5016875 s; 260 / 100 + (1000 - 5312.5) us = 2.5956875 s.
    EXPECT_NEAR(sync_event_time_s(s, s.events[0]), 2.5016875, 1e-12);
    EXPECT_NEAR(sync_event_time_s(s, s.events[1]), 2.5956875, 1e-12);
    EXPECT_GT(sync_event_time_s(s, s.events[0]), 2.5);  // after its frame's time
    EXPECT_LT(sync_event_time_s(s, s.events[1]), 2.6);  // before its frame's time
}

TEST(SyncEdgeTime, ExportedEdgesCarryTheHandComputedTimes) {
    const SyncEdges e = session_sync_edges(session_with_edges(), SessionSyncOptions{}, "img");
    ASSERT_EQ(e.edges.size(), 8u);
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR(e.edges[2 * k].time_s, 2.5016875 + 0.5 * double(k), 1e-12) << k;
        EXPECT_TRUE(e.edges[2 * k].active);
        EXPECT_NEAR(e.edges[2 * k + 1].time_s, 2.5956875 + 0.5 * double(k), 1e-12) << k;
        EXPECT_FALSE(e.edges[2 * k + 1].active);
    }
    EXPECT_NEAR(e.period_s, 0.5, 1e-12);
    std::ostringstream csv;
    write_sync_edges_csv(csv, e);
    EXPECT_NE(csv.str().find("\n2.5016875,1\n"), std::string::npos) << csv.str();
    EXPECT_NE(csv.str().find("\n2.5956875,0\n"), std::string::npos) << csv.str();
}

}  // namespace
