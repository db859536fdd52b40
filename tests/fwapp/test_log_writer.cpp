// The log writer and recovery against the strict NOR model (hil-sim), decoded by the
// host decoder: round trip, ring overwrite and stop, buffering under worst-case chip
// times, and seeded power cuts at random instants followed by reboots.
#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <random>

#include "kinelog/fw/log_writer.hpp"
#include "kinelog/host/log_decoder.hpp"
#include "kinelog/sim/nor_flash.hpp"
#include "kinelog/sim/sim_flash.hpp"

namespace {

namespace lf = kinelog::logfmt;
namespace sampling = kinelog::sampling;
using kinelog::Leg;
using kinelog::log_code;
using kinelog::RingPolicy;
using kinelog::fw::FlashInfo;
using kinelog::fw::FlashStatus;
using kinelog::fw::LogWriter;
using kinelog::fw::RecoveryReport;
using kinelog::fw::WriterState;
using kinelog::sim::NorFlashChip;
using kinelog::sim::NorTiming;
using kinelog::sim::SimFlash;
using kinelog::sim::VirtualClock;

constexpr std::uint64_t kFramePeriodUs = 10'000;

// A deterministic, non-trivial frame for (session, index): every channel differs, and
// values cover the full 16-bit oversampled range.
lf::Frame frame_for(std::uint32_t session, std::uint32_t index) {
    lf::Frame f{};
    std::uint32_t x = session * 2654435761u ^ (index * 40503u + 0x9E37u);
    for (std::size_t c = 0; c < lf::kChannelCount; ++c) {
        x = x * 1664525u + 1013904223u;
        f.counts[c] = static_cast<std::uint16_t>((x >> 8) % 65521u);
    }
    return f;
}

lf::SessionStart start_record(RingPolicy policy) {
    lf::SessionStart s{};
    s.rtc_start_unix_s = 1'796'000'000u;
    s.leg = log_code(Leg::right);
    s.ring_policy = log_code(policy);
    s.frame_rate_mhz = 100'000;
    s.oversampling = 16;
    for (std::uint8_t c = 0; c < lf::kChannelCount; ++c) s.channel_map[c] = c;
    s.adc_reference_uv = sampling::kAdcReferenceMicrovolts;
    s.count_scale = 65536;
    s.shank_r1_m = 0.10f;
    s.shank_r2_m = 0.30f;
    s.thigh_r1_m = 0.12f;
    s.thigh_r2_m = 0.32f;
    std::snprintf(s.subject, sizeof s.subject, "S01");
    std::snprintf(s.firmware_version, sizeof s.firmware_version, "0.1.0");
    return s;
}

// One simulated logger: the NOR chip persists across reboots, the Flash driver and the
// writer are recreated at each boot.
struct Rig {
    VirtualClock clock;
    NorFlashChip chip;
    std::unique_ptr<SimFlash> flash;
    std::unique_ptr<LogWriter> writer;
    std::deque<lf::Frame> pending;  // the sampler's queue: frames the writer refused
    std::size_t max_pending = 0;

    Rig(std::uint32_t size_bytes, NorTiming timing, std::uint64_t seed)
        : chip(kinelog::sim::small_w25q(size_bytes), clock, timing, seed) {
        boot();
    }

    RecoveryReport boot() {
        flash = std::make_unique<SimFlash>(chip, clock);
        FlashInfo info{};
        EXPECT_EQ(flash->init(info), FlashStatus::ok);
        writer = std::make_unique<LogWriter>(*flash, 0, info.size_bytes / lf::kSectorSize);
        RecoveryReport report{};
        EXPECT_EQ(writer->recover(report), FlashStatus::ok);
        run_until_flushed();
        pending.clear();
        return report;
    }

    // Runs the main loop up to virtual time `t_us`, sleeping until the chip is done.
    void run_to(std::uint64_t t_us) {
        for (;;) {
            writer->poll();
            while (!pending.empty() && writer->push_frame(pending.front())) pending.pop_front();
            const std::uint64_t busy = flash->busy_until_us();
            if (busy == 0 || busy > t_us) break;
            clock.advance_to(busy);
        }
        clock.advance_to(t_us);
    }

    void run_until_flushed() {
        for (int i = 0; i < 1000 && !writer->flushed(); ++i) {
            writer->poll();
            const std::uint64_t busy = flash->busy_until_us();
            if (busy != 0) clock.advance_to(busy);
        }
        ASSERT_TRUE(writer->flushed());
    }

    // Records `frames` frames of a running session at 100 Hz.
    void record(std::uint32_t frames, std::uint32_t& next_index) {
        for (std::uint32_t i = 0; i < frames; ++i) {
            run_to(clock.now_us() + kFramePeriodUs);
            const lf::Frame f = frame_for(writer->session_id(), next_index++);
            if (!pending.empty() || !writer->push_frame(f)) pending.push_back(f);
            max_pending = std::max(max_pending, pending.size());
            if (writer->state() != WriterState::recording) return;
        }
    }

    kinelog::host::DecodedLog decode() const { return kinelog::host::decode_log(chip.contents()); }
};

void expect_frames_exact(const kinelog::host::DecodedSession& s, std::uint32_t first,
                         std::uint32_t count) {
    ASSERT_EQ(s.frames.size(), count);
    for (std::uint32_t i = 0; i < count; ++i) {
        ASSERT_EQ(s.frame_index[i], first + i);
        ASSERT_EQ(s.frames[i], frame_for(s.id, first + i)) << "frame " << first + i;
    }
}

TEST(LogWriter, RoundTripTwoSessionsWithEventsUnderWorstCaseTimes) {
    Rig rig(2u << 20, NorTiming::maximum, 1);
    std::uint32_t n1 = 0, n2 = 0;
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
    const std::uint32_t s1 = rig.writer->session_id();
    rig.record(3000, n1);
    ASSERT_TRUE(rig.writer->push_event(lf::EventKind::button, 1));
    rig.record(3001, n1);
    ASSERT_TRUE(rig.writer->end_session(lf::EndReason::button, 1'796'000'060u, 500));
    rig.run_until_flushed();
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::stop_when_full)));
    const std::uint32_t s2 = rig.writer->session_id();
    rig.record(1234, n2);
    ASSERT_TRUE(rig.writer->end_session(lf::EndReason::usb, 0, 0));
    rig.run_until_flushed();

    // Worst-case 400 ms erases and 3 ms programs never pushed back on the sampler.
    EXPECT_EQ(rig.max_pending, 0u);
    EXPECT_LE(rig.writer->peak_slots_used(), kinelog::fw::kLogPageSlots);
    EXPECT_EQ(rig.chip.counters().violations, 0u);

    const auto log = rig.decode();
    EXPECT_TRUE(log.problems.empty()) << log.problems.front().what;
    ASSERT_EQ(log.sessions.size(), 2u);
    const auto& a = log.sessions[0];
    EXPECT_EQ(a.id, s1);
    EXPECT_TRUE(a.have_start && a.start_is_original && a.have_end && !a.truncated() && a.intact());
    EXPECT_EQ(a.end.reason, static_cast<std::uint8_t>(lf::EndReason::button));
    EXPECT_EQ(a.end.frame_count, 6001u);
    EXPECT_EQ(a.end.rtc_end_unix_s, 1'796'000'060u);
    EXPECT_FLOAT_EQ(a.start.thigh_r2_m, 0.32f);
    EXPECT_STREQ(a.start.subject, "S01");
    expect_frames_exact(a, 0, 6001);
    ASSERT_EQ(a.events.size(), 1u);
    EXPECT_EQ(a.events[0].frame_index, 2999u);
    EXPECT_EQ(a.events[0].kind, lf::EventKind::button);
    const auto& b = log.sessions[1];
    EXPECT_EQ(b.id, s2);
    EXPECT_EQ(b.end.reason, static_cast<std::uint8_t>(lf::EndReason::usb));
    expect_frames_exact(b, 0, 1234);
    std::printf("[ measured ] %u sectors for %u frames; peak page buffers %zu of %zu\n",
                log.valid_sectors, 6001u + 1234u, rig.writer->peak_slots_used(),
                kinelog::fw::kLogPageSlots);
}

TEST(LogWriter, OverwriteKeepsNewestDataContiguousAndExact) {
    Rig rig(64u << 10, NorTiming::random, 7);  // 16 sectors, about 22 s of frames
    std::uint32_t n = 0;
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
    rig.record(12'000, n);  // 120 s: the ring wraps about five times
    ASSERT_EQ(rig.writer->state(), WriterState::recording);
    ASSERT_TRUE(rig.writer->end_session(lf::EndReason::button, 0, 0));
    rig.run_until_flushed();
    const auto log = rig.decode();
    ASSERT_EQ(log.sessions.size(), 1u);
    const auto& s = log.sessions[0];
    ASSERT_FALSE(s.frames.empty());
    EXPECT_EQ(s.frame_index.back(), 11'999u);
    EXPECT_TRUE(s.gaps.empty());
    EXPECT_EQ(log.damaged_pages, 0u);
    EXPECT_TRUE(s.have_start);  // from the copy at the top of every sector
    EXPECT_FALSE(s.start_is_original);
    const std::uint32_t first = s.frame_index.front();
    expect_frames_exact(s, first, 12'000 - first);
    // All sectors but the one erased ahead hold the newest data.
    EXPECT_GE(s.frames.size(), 13u * 150u);
    EXPECT_GT(rig.chip.max_erase_count(), 4u);
}

TEST(LogWriter, StopWhenFullEndsCleanlyAndRefusesANewSession) {
    Rig rig(64u << 10, NorTiming::typical, 3);
    std::uint32_t n = 0;
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::stop_when_full)));
    rig.record(12'000, n);
    EXPECT_EQ(rig.writer->state(), WriterState::full);
    rig.run_until_flushed();
    EXPECT_FALSE(rig.writer->begin_session(start_record(RingPolicy::stop_when_full)));
    const auto log = rig.decode();
    ASSERT_EQ(log.sessions.size(), 1u);
    const auto& s = log.sessions[0];
    EXPECT_TRUE(s.have_end);
    EXPECT_EQ(s.end.reason, static_cast<std::uint8_t>(lf::EndReason::log_full));
    EXPECT_TRUE(s.intact());
    expect_frames_exact(s, 0, s.end.frame_count);
    EXPECT_EQ(log.valid_sectors, 16u);
    // A reboot finds the session complete and the log still full.
    const RecoveryReport r = rig.boot();
    EXPECT_FALSE(r.sealed_truncated);
    EXPECT_FALSE(rig.writer->begin_session(start_record(RingPolicy::stop_when_full)));
    EXPECT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
}

TEST(LogWriter, RecoveryOnABlankChipAndAfterACleanStop) {
    Rig rig(256u << 10, NorTiming::typical, 5);
    const RecoveryReport blank = rig.boot();
    EXPECT_EQ(blank.valid_sectors, 0u);
    EXPECT_EQ(blank.erased_sectors, 64u);
    EXPECT_EQ(blank.next_session_id, 1u);
    std::uint32_t n = 0;
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
    rig.record(500, n);
    ASSERT_EQ(int(rig.writer->last_error()), 0);
    ASSERT_TRUE(rig.writer->end_session(lf::EndReason::button, 0, 0));
    rig.run_until_flushed();
    const RecoveryReport r = rig.boot();
    EXPECT_FALSE(r.sealed_truncated);
    EXPECT_EQ(r.next_session_id, 2u);
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
    EXPECT_EQ(rig.writer->session_id(), 2u);
}

// Power cuts at seeded random instants while sessions start, record and stop; after
// each, a reboot. Every frame the writer reported durable before the cut must be present
// and exact, nothing duplicated or reordered, every cut session sealed as truncated.
TEST(LogWriter, SeededPowerCutsLoseOnlyBufferedFrames) {
    Rig rig(128u << 10, NorTiming::random, 2026);  // 32 sectors: the ring wraps too
    std::mt19937_64 rng(99);
    struct Expect {
        std::uint32_t durable;  // frames confirmed on flash
        std::uint32_t accepted;
        bool cut;
    };
    std::map<std::uint32_t, Expect> expect;
    std::uint32_t worst_loss = 0, cuts = 0, cut_sessions = 0, cut_during_op = 0;
    const int kCuts = 200;
    for (int round = 0; round < kCuts; ++round) {
        const auto policy =
            (rng() % 4 == 0) ? RingPolicy::stop_when_full : RingPolicy::overwrite_oldest;
        if (!rig.writer->begin_session(start_record(policy))) {
            ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
        }
        const std::uint32_t id = rig.writer->session_id();
        std::uint32_t n = 0;
        // Cut after a random span: sometimes right at the start, sometimes after a stop.
        const auto frames = static_cast<std::uint32_t>(rng() % 700);
        rig.record(frames, n);
        const bool stop_first = rng() % 5 == 0;
        if (stop_first && rig.writer->recording()) {
            rig.writer->end_session(lf::EndReason::button, 0, 0);
            const auto extra = static_cast<std::uint64_t>(rng() % 300'000);
            rig.run_to(rig.clock.now_us() + extra);
        } else {
            const auto extra = static_cast<std::uint64_t>(rng() % kFramePeriodUs);
            rig.run_to(rig.clock.now_us() + extra);
        }
        const bool was_recording = rig.writer->recording();
        expect[id] = {rig.writer->frames_durable(), rig.writer->frames_accepted(), was_recording};
        worst_loss =
            std::max(worst_loss, rig.writer->frames_accepted() - rig.writer->frames_durable());
        if (rig.chip.busy()) ++cut_during_op;
        rig.chip.cut_power();
        rig.chip.power_on();
        ++cuts;
        // A session whose first page never reached flash left nothing to seal.
        const bool on_flash = rig.decode().find(id) != nullptr;
        if (!on_flash) {
            EXPECT_EQ(rig.writer->frames_durable(), 0u);
        }
        const RecoveryReport r = rig.boot();
        if (was_recording && on_flash) {
            ++cut_sessions;
            EXPECT_TRUE(r.sealed_truncated) << "session " << id;
            EXPECT_EQ(r.truncated_session_id, id);
        }
    }
    const auto log = rig.decode();
    std::uint32_t checked_sessions = 0;
    std::uint64_t checked_frames = 0;
    for (const auto& s : log.sessions) {
        const auto it = expect.find(s.id);
        ASSERT_NE(it, expect.end());
        const Expect& e = it->second;
        EXPECT_TRUE(s.have_end) << "session " << s.id;
        if (e.cut) {
            EXPECT_TRUE(s.truncated()) << "session " << s.id;
        }
        EXPECT_EQ(s.duplicate_frames, 0u);
        // Sessions the ring overwrote in part keep a contiguous newest part.
        if (s.frames.empty()) continue;
        const std::uint32_t first = s.frame_index.front();
        const std::uint32_t end = s.frame_index.back() + 1;
        EXPECT_GE(end, e.durable) << "session " << s.id << " lost durable frames";
        EXPECT_LE(end, e.accepted);
        for (std::size_t i = 0; i < s.frames.size(); ++i) {
            ASSERT_EQ(s.frame_index[i], first + i) << "session " << s.id;
            ASSERT_EQ(s.frames[i], frame_for(s.id, first + static_cast<std::uint32_t>(i)));
        }
        ++checked_sessions;
        checked_frames += s.frames.size();
    }
    // The newest session was cut last and is on flash up to its durable frames.
    EXPECT_GT(checked_sessions, 5u);
    // The writer's share of the documented loss bound (docs/flash-log-format.md, "What a power
    // cut can lose": kLogPageSlots pages of 10 frames, 0.80 s of the 0.96 s): a guarantee, kept
    // as the bound whatever this run measures; the measured worst case is printed beside it.
    constexpr std::uint32_t kWriterLossBound = kinelog::fw::kLogPageSlots * 10u;
    EXPECT_LE(worst_loss, kWriterLossBound);
    std::printf(
        "[ measured ] %u cuts (%u during a flash operation, %u while recording); "
        "%u sessions and %llu frames verified; worst loss %u frames = %.2f s (bound %u frames = "
        "%.2f s)\n",
        cuts, cut_during_op, cut_sessions, checked_sessions,
        static_cast<unsigned long long>(checked_frames), worst_loss, worst_loss / 100.0,
        kWriterLossBound, kWriterLossBound / 100.0);
}

}  // namespace

namespace {

// The capacity in docs/flash-log-format.md, from what the writer really puts in a sector: the
// frame indices of consecutive sector headers differ by the frames each sector holds.
TEST(LogWriter, CapacityFromMeasuredFormatOverhead) {
    Rig rig(1u << 20, NorTiming::typical, 11);
    std::uint32_t n = 0;
    ASSERT_TRUE(rig.writer->begin_session(start_record(RingPolicy::overwrite_oldest)));
    rig.record(30 * 150 + 77, n);
    ASSERT_TRUE(rig.writer->end_session(lf::EndReason::button, 0, 0));
    rig.run_until_flushed();
    const auto image = rig.chip.contents();
    std::vector<std::uint32_t> first;
    for (std::uint32_t s = 0; s < image.size() / lf::kSectorSize; ++s) {
        lf::SectorHeader h{};
        if (lf::decode_sector_header(image.data() + s * lf::kSectorSize, h) ==
            lf::HeaderStatus::valid)
            first.push_back(h.first_frame_index);
    }
    ASSERT_GE(first.size(), 31u);
    std::uint32_t per_sector = first[1] - first[0];
    for (std::size_t i = 1; i + 1 < first.size(); ++i)
        EXPECT_EQ(first[i + 1] - first[i], per_sector);
    EXPECT_EQ(per_sector, 150u);  // the figure docs/flash-log-format.md states
    for (const auto& chip : {kinelog::sim::w25q128jv(), kinelog::sim::w25q01jv()}) {
        const double sectors = chip.size_bytes / double(lf::kSectorSize) - 1.0;  // one erased ahead
        const double hours = sectors * per_sector / 100.0 / 3600.0;
        std::printf(
            "[ measured ] %u frames per 4 KiB sector; %s: %.0f usable sectors = %.2f h at 100 Hz\n",
            per_sector, chip.name.c_str(), sectors, hours);
    }
}

}  // namespace
