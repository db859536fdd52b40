// The reference side of `kinelog align` (host/reference_sync.hpp): sync edges from a CSV
// sync column, from a C3D analog channel and from C3D event times (the real Qualisys file, its
// first analog channel carrying a train), thresholded with hysteresis; offset and drift recovered
// to within 2 us and 0.01 ppm through them with a late start and missing pulses; the session's
// capture resampled onto the reference clock; and the refusals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "kinelog/host/c3d.hpp"
#include "kinelog/host/input_error.hpp"
#include "kinelog/host/reference_sync.hpp"
#include "kinelog/host/session_sync.hpp"
#include "kinelog/sync.hpp"

using namespace kinelog::host;
namespace sy = kinelog::sync;

namespace {

constexpr double kPeriod = 0.5;
constexpr double kOffset = 7.25;  // reference time at session time 0
constexpr double kDrift = 50e-6;

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("kinelog_refsync_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

// The train's level (0..1) at reference time t: pulses from 2 s, with 1 ms linear ramps
// (a TTL edge through the recorder's analog input filter).
double train_level(double t, std::uint32_t pulses) {
    const double x = t - 2.0;
    if (x < -0.001) return 0.0;
    const auto k = static_cast<std::uint32_t>(std::floor((x + 0.001) / kPeriod));
    if (k >= pulses) return 0.0;
    const double start = k * kPeriod, end = start + sy::pulse_width_s(k, kPeriod);
    auto ramp = [](double d) { return std::clamp(d / 0.001 + 0.5, 0.0, 1.0); };
    return std::min(ramp(x - start), ramp(end - x));
}

// The session's edges of the same train on the logger's clock: starts late (the first
// pulses are before its time 0), misses 15 % of the pulses and a run of 20, 1 us
// resolution.
SyncEdges session_edges(std::uint32_t pulses) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    SyncEdges s;
    s.period_s = kPeriod;
    for (std::uint32_t k = 0; k < pulses; ++k) {
        const double start = 2.0 + k * kPeriod, end = start + sy::pulse_width_s(k, kPeriod);
        const double s0 = (start - kOffset) / (1.0 + kDrift), s1 = (end - kOffset) / (1.0 + kDrift);
        if (s0 < 0.0 || u(rng) < 0.15 || (k >= 60 && k < 80)) continue;
        s.edges.push_back({std::round(s0 * 1e6) / 1e6, true});
        s.edges.push_back({std::round(s1 * 1e6) / 1e6, false});
    }
    return s;
}

// Bounds near what the fit achieves through these sources: the CSV column, the C3D analog
// channel, the C3D event times and `kinelog align` on them all recover the offset 0.50 us off
// (the session's 1 us resolution) and the drift 0.0025 ppm off; the bounds are 4x that.
// (They were 1 ms and 2 ppm: an offset 0.5 ms off or a drift 1 ppm off passed.)
constexpr double kOffsetBoundS = 2e-6;
constexpr double kDriftBoundPpm = 0.01;

void expect_recovered(const SyncAlignment& a) {
    EXPECT_NEAR(a.offset_s, kOffset, kOffsetBoundS);
    EXPECT_NEAR(a.drift_ppm, kDrift * 1e6, kDriftBoundPpm);
    std::printf(
        "recovered offset %.7f s (true %.6f, error %.2f us, bound %.0f us), drift %.4f ppm "
        "(true %.3f, error %.4f ppm, bound %.2f ppm), %zu shared pulses\n",
        a.offset_s, kOffset, std::fabs(a.offset_s - kOffset) * 1e6, kOffsetBoundS * 1e6,
        a.drift_ppm, kDrift * 1e6, std::fabs(a.drift_ppm - kDrift * 1e6), kDriftBoundPpm,
        a.shared_pulses);
}

}  // namespace

TEST(ReferenceSync, ThresholdEdgesInterpolateTheCrossing) {
    std::vector<double> t, v;
    for (int i = 0; i <= 100; ++i) {
        t.push_back(i * 0.01);
        // Rises through 0.5 at 0.253 s, falls through it at 0.701 s (1 V / 30 ms ramps, so
        // the samples either side of each crossing lie on the ramp).
        const double x = t.back();
        v.push_back(
            std::clamp(std::min((x - 0.253) / 0.03 + 0.5, (0.701 - x) / 0.03 + 0.5), 0.0, 1.0));
    }
    const auto e = threshold_edges(t, v, 0.5, 0.1, false);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_TRUE(e[0].active);
    EXPECT_NEAR(e[0].time_s, 0.253, 1e-9);
    EXPECT_FALSE(e[1].active);
    EXPECT_NEAR(e[1].time_s, 0.701, 1e-9);
    // Active low: the same crossings, the levels swapped.
    const auto low = threshold_edges(t, v, 0.5, 0.1, true);
    ASSERT_EQ(low.size(), 2u);
    EXPECT_FALSE(low[0].active);
    // Noise inside the hysteresis band makes no edges.
    std::vector<double> noisy(v);
    for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i] = 0.5 + ((i % 2) ? 0.04 : -0.04);
    EXPECT_TRUE(threshold_edges(t, noisy, 0.5, 0.1, false).empty());
}

TEST(ReferenceSync, CsvSyncColumnAlignsWithinTwoMicrosecondsAndAHundredthPpm) {
    const std::uint32_t pulses = 240;  // 2 minutes at 2 Hz
    const std::string path = temp_path("markers_sync.csv");
    {
        std::ofstream out(path);
        out << "# units: mm\n# sync: trigger box on analog input 1, "
               "volts\ntime_s,RLEK.x,RLEK.y,sync\n";
        for (int i = 0; i < 125 * 1000; ++i) {
            const double t = i * 0.001;
            out << t << "," << 700 + 10 * std::sin(t) << "," << 500 << ","
                << 5.0 * train_level(t, pulses) << "\n";
        }
    }
    ReferenceSyncSource src;
    src.channel = "sync";
    const SyncEdges ref = read_reference_sync(path, src);
    EXPECT_EQ(ref.edges.size(), 2u * pulses);
    EXPECT_NEAR(ref.period_s, kPeriod, 1e-6);  // estimated from the edges
    AlignOptions o;
    const SyncAlignment a = align_sync(session_edges(pulses), ref, o, "session", path);
    expect_recovered(a);
    EXPECT_LT(a.residual_max_s, 50e-6);

    // Refusals name the problem.
    src.channel = "nosuch";
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no column named 'nosuch'"), std::string::npos)
            << e.what();
    }
    src.channel = "RLEK.y";  // constant
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("constant: no pulses"), std::string::npos) << e.what();
    }
    src.channel.clear();
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("name the sync column with --ref-channel"),
                  std::string::npos)
            << e.what();
    }
    // Inverted: read active low, the "pulses" are the gaps, which the code rejects.
    src.channel = "sync";
    src.active_low = true;
    try {
        (void)align_sync(session_edges(pulses), read_reference_sync(path, src), o, "session", path);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("pulse wider than 0.5 periods"), std::string::npos)
            << e.what();
    }
    std::filesystem::remove(path);
}

TEST(ReferenceSync, C3dAnalogChannelOfARealFileAligns) {
    c3d::File f = c3d::read(std::string(KINELOG_SHARED_DATA) + "/c3d/qualisys-gait.c3d");
    const c3d::Parameter* used = f.find("ANALOG", "USED");
    const c3d::Parameter* rate = f.find("ANALOG", "RATE");
    ASSERT_TRUE(used && rate && used->number() && rate->number());
    const auto channels = static_cast<std::size_t>(*used->number());
    const std::size_t per_frame = f.analog_per_frame / channels;
    const double analog_rate = *rate->number();
    const std::string label = f.find("ANALOG", "LABELS")->strings().at(0);
    // The recording made 70 s long (points invalid beyond the original 340 frames), its
    // first analog channel carrying the train as the lab's A/D saw it (raw counts).
    const std::uint32_t pulses = 130;
    const std::size_t frames = static_cast<std::size_t>(70.0 * f.point_rate);
    f.points.resize(frames * f.point_count);
    f.analog.resize(frames * f.analog_per_frame, 0.0f);
    f.frame_count = frames;
    const double first_s = double(f.first_frame - 1) / f.point_rate;
    double scale = 1.0;
    if (const c3d::Parameter* s = f.find("ANALOG", "SCALE"); s && !s->floats.empty())
        scale = s->floats[0];
    for (std::size_t fr = 0; fr < frames; ++fr)
        for (std::size_t s = 0; s < per_frame; ++s) {
            const double t = first_s + double(fr * per_frame + s) / analog_rate;
            f.analog[fr * f.analog_per_frame + s * channels] =
                static_cast<float>((scale < 0 ? -1.0 : 1.0) * 2000.0 * train_level(t, pulses));
        }
    const std::string path = temp_path("sync.c3d");
    c3d::write(path, f, c3d::Processor::intel, true);
    ReferenceSyncSource src;
    src.channel = label;
    const SyncEdges ref = read_reference_sync(path, src);
    // The file begins at frame 705 of 200 Hz, 3.52 s, inside pulse 3 (3.5 s + 0.2 s): the
    // pulses before and that pulse's start are not in it (a late start on this side).
    EXPECT_DOUBLE_EQ(first_s, 3.52);
    EXPECT_EQ(ref.edges.size(), 2u * pulses - 7u);
    EXPECT_FALSE(ref.edges.front().active);
    const SyncAlignment a = align_sync(session_edges(pulses), ref, AlignOptions{}, "session", path);
    expect_recovered(a);
    src.channel = "NO_SUCH_CHANNEL";
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no analog channel labelled 'NO_SUCH_CHANNEL'"),
                  std::string::npos)
            << e.what();
    }
    src.channel.clear();
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("needs its sync analog channel"), std::string::npos)
            << e.what();
    }
    std::filesystem::remove(path);
}

TEST(ReferenceSync, CaptureResampledOntoTheReferenceClock) {
    Capture c;
    for (int i = 0; i < 1000; ++i) {
        CaptureFrame f;
        f.time_s = i * 0.01;
        for (std::size_t k = 0; k < kCaptureChannels; ++k)
            f.volts[k] = 1.0 + 0.1 * f.time_s + 0.01 * double(k);
        c.push_back(f);
    }
    SyncAlignment a;
    a.offset_s = 3.005;
    a.drift_ppm = 50.0;
    const Capture r = resample_capture_to_reference(c, a);
    ASSERT_GT(r.size(), 990u);
    EXPECT_NEAR(r.time_s.front(), 3.01, 1e-9);  // the first reference sample inside the span
    for (std::size_t i = 0; i < r.size(); ++i) {
        const double ts = a.to_session(r.time_s[i]);
        EXPECT_NEAR(r.volts[3][i], 1.0 + 0.1 * ts + 0.03, 1e-9) << i;
    }
    ASSERT_NE(r.metadata.find("time_base"), nullptr);
    EXPECT_EQ(*r.metadata.find("time_base"), "reference (sync alignment)");
}

TEST(SessionSync, PeriodEstimatedDespiteMissingPulses) {
    const SyncEdges s = session_edges(200);
    EXPECT_NEAR(estimate_sync_period(s.edges, "x"), kPeriod / (1.0 + kDrift), 1e-7);
    std::vector<sy::Edge> two{{0.0, true}, {0.1, false}, {0.5, true}};
    EXPECT_THROW(estimate_sync_period(two, "x"), InputError);
}

TEST(SessionSync, PeriodEstimateBearsALateFirstPulse) {
    // 16 pulses at 4 Hz whose first edge left a loaded sender 5 ms late: the span from
    // first to last start would be 0.13 % short per period, past align's 0.1 % check; the
    // least-squares line through all starts is not.
    std::vector<sy::Edge> edges;
    for (int k = 0; k < 16; ++k) {
        const double start = 1.0 + 0.25 * k + (k == 0 ? 0.005 : 0.0);
        edges.push_back({start, true});
        edges.push_back({1.0 + 0.25 * k + sy::pulse_width_s(std::uint32_t(k), 0.25), false});
    }
    const double period = estimate_sync_period(edges, "x");
    std::printf("period from 16 pulses, the first 5 ms late: %.6f s (true 0.25)\n", period);
    EXPECT_NEAR(period, 0.25, 0.25 * 0.5e-3);
}

TEST(ReferenceSync, C3dEventTimesOfARealFileAlign) {
    // The real Qualisys file with its EVENT group holding the train as a lab's system
    // stores sync pulses it saw on an event input: one label at each pulse start, another
    // at each end, times as minutes and seconds (C3D User Guide, EVENT group); a gait
    // event among them that is not sync.
    c3d::File f = c3d::read(std::string(KINELOG_SHARED_DATA) + "/c3d/qualisys-gait.c3d");
    const std::uint32_t pulses = 120;  // 240 events: EVENT dims are bytes (at most 255)
    std::vector<std::string> labels;
    std::vector<float> times;
    auto add = [&](const std::string& label, double t) {
        labels.push_back(label);
        const double minutes = std::floor(t / 60.0);
        times.push_back(static_cast<float>(minutes));
        times.push_back(static_cast<float>(t - 60.0 * minutes));
    };
    for (std::uint32_t k = 0; k < pulses; ++k) {
        const double start = 2.0 + k * kPeriod;
        add("SYNC_ON", start);
        add("SYNC_OFF", start + sy::pulse_width_s(k, kPeriod));
        if (k == 40) add("Foot Strike", start + 0.01);
    }
    if (f.find("EVENT", "USED") == nullptr) {
        std::int8_t id = 0;
        for (const auto& g : f.groups) id = std::max(id, g.id);
        f.groups.push_back({"EVENT", "events", static_cast<std::int8_t>(id + 1), false});
    }
    auto set = [&](const std::string& name, c3d::Parameter p) {
        p.group = "EVENT";
        p.name = name;
        if (c3d::Parameter* old = f.find("EVENT", name))
            *old = std::move(p);
        else
            f.parameters.push_back(std::move(p));
    };
    c3d::Parameter used;
    used.type = 2;
    used.ints = {static_cast<std::int16_t>(labels.size())};
    set("USED", used);
    c3d::Parameter lab;
    lab.type = -1;
    lab.dims = {16, static_cast<std::uint8_t>(labels.size())};
    for (const std::string& l : labels) {
        std::string padded = l;
        padded.resize(16, ' ');
        lab.bytes.insert(lab.bytes.end(), padded.begin(), padded.end());
    }
    set("LABELS", lab);
    c3d::Parameter tim;
    tim.type = 4;
    tim.dims = {2, static_cast<std::uint8_t>(labels.size())};
    tim.floats = times;
    set("TIMES", tim);
    const std::string path = temp_path("events.c3d");
    c3d::write(path, f, c3d::Processor::intel, true);

    ReferenceSyncSource src;
    src.event_start = "sync_on";  // labels match without regard to case
    src.event_end = "SYNC_OFF";
    const SyncEdges ref = read_reference_sync(path, src);
    ASSERT_EQ(ref.edges.size(), 2u * pulses);
    EXPECT_NEAR(ref.period_s, kPeriod, 1e-4);
    const SyncEdges session = session_edges(pulses);
    const SyncAlignment a = align_sync(session, ref, AlignOptions{}, "session", path);
    expect_recovered(a);

    // Through the program, as a user runs it.
    const std::string session_csv = temp_path("session_sync.csv");
    write_sync_edges_csv(session_csv, session);
    const std::string bin = KINELOG_BIN_DIR;
    const std::string out = temp_path("align.json");
    ASSERT_EQ(std::system((bin + "/kinelog align " + session_csv + " " + path +
                           " --ref-events SYNC_ON,SYNC_OFF --json > " + out)
                              .c_str()),
              0);
    std::ifstream in(out);
    const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto figure = [&](const std::string& key) {
        const auto at = json.find("\"" + key + "\": ");
        return at == std::string::npos ? std::nan("") : std::stod(json.substr(at + key.size() + 4));
    };
    EXPECT_NEAR(figure("offset_s"), kOffset, kOffsetBoundS) << json;
    EXPECT_NEAR(figure("drift_ppm"), kDrift * 1e6, kDriftBoundPpm) << json;
    // Labels that are not there: the error names them.
    src.event_start = "TRIGGER_ON";
    src.event_end = "TRIGGER_OFF";
    try {
        (void)read_reference_sync(path, src);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no events labelled 'TRIGGER_ON' or 'TRIGGER_OFF'"),
                  std::string::npos)
            << e.what();
    }
    std::filesystem::remove(path);
    std::filesystem::remove(session_csv);
    std::filesystem::remove(out);
}
