// kinelog align: offset and drift from shared sync pulses (library and program), the
// sync edges CSV, and the refusals.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "kinelog/host/input_error.hpp"
#include "kinelog/host/sync_align.hpp"

using namespace kinelog::host;
namespace sy = kinelog::sync;

namespace {

constexpr double kPeriod = 0.5;

struct Scenario {
    double offset_s = 21.7;  // reference time at session time 0: the session started late
    double drift = 50e-6;    // reference = offset + (1 + drift) session
    std::uint32_t pulses = 600;
    double session_length_s = 200.0;
    double drop_fraction = 0.15;
    unsigned seed = 7;
};

// The reference (the trigger's file: host timestamps with scheduling jitter) and the
// session (logger clock, 1 us event resolution, missing pulses).
std::pair<SyncEdges, SyncEdges> make(const Scenario& sc) {
    std::mt19937 rng(sc.seed);
    std::uniform_real_distribution<double> jitter(-40e-6, 40e-6);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    SyncEdges ref, ses;
    ref.period_s = ses.period_s = kPeriod;
    for (std::uint32_t k = 0; k < sc.pulses; ++k) {
        const double start = 3.0 + k * kPeriod;
        const double width = sy::pulse_width_s(k, kPeriod);
        const double r0 = start + jitter(rng), r1 = start + width + jitter(rng);
        ref.edges.push_back({r0, true});
        ref.edges.push_back({r1, false});
        const double s0 = (start - sc.offset_s) / (1.0 + sc.drift);
        const double s1 = (start + width - sc.offset_s) / (1.0 + sc.drift);
        const bool dropped = u(rng) < sc.drop_fraction || (k >= 120 && k < 150);
        if (s0 < 0.0 || s1 > sc.session_length_s || dropped) continue;
        ses.edges.push_back({std::round(s0 * 1e6) / 1e6, true});
        ses.edges.push_back({std::round(s1 * 1e6) / 1e6, false});
    }
    return {ref, ses};
}

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("kinelog_sync_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

int run(const std::string& cmd, std::string& out) {
    const std::string log = temp_path("out.txt");
    const int rc = std::system((cmd + " > " + log + " 2>&1").c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    std::filesystem::remove(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

// Bounds near what the fit achieves: over seeds 1-20 at +-50 ppm (+-40 us jitter on the
// reference, about 420 shared pulses) the worst errors measured are 6.5 us in offset and
// 0.044 ppm in drift; the bounds are 3x that. (They were 1 ms and 2 ppm: an offset 0.5 ms off
// or a drift 1 ppm off passed.)
constexpr double kAlignOffsetBoundS = 20e-6;
constexpr double kAlignDriftBoundPpm = 0.15;

TEST(SyncAlign, RecoversOffsetAndDriftWithMissingPulsesAndLateStart) {
    double worst_offset_s = 0.0, worst_drift_ppm = 0.0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
        for (double drift : {50e-6, -50e-6}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + ", drift " + std::to_string(drift));
            Scenario sc;
            sc.drift = drift;
            sc.seed = seed;
            const auto [ref, ses] = make(sc);
            const SyncAlignment a = align_sync(ses, ref, {}, "session", "reference");
            EXPECT_NEAR(a.offset_s, sc.offset_s, kAlignOffsetBoundS);
            EXPECT_NEAR(a.drift_ppm, drift * 1e6, kAlignDriftBoundPpm);
            worst_offset_s = std::max(worst_offset_s, std::fabs(a.offset_s - sc.offset_s));
            worst_drift_ppm = std::max(worst_drift_ppm, std::fabs(a.drift_ppm - drift * 1e6));
            // The fit's stated uncertainty covers the true error.
            EXPECT_LT(std::fabs(a.offset_s - sc.offset_s), 4 * a.offset_sd_s + 1e-6);
            EXPECT_LT(std::fabs(a.drift_ppm - drift * 1e6), 4 * a.drift_sd_ppm + 1e-3);
            EXPECT_LT(a.session_pulses, 400u - 30u);  // late start, drops and the gap
            EXPECT_EQ(a.shared_pulses, a.session_pulses);
            EXPECT_GT(a.offset_sd_s, 0.0);
        }
    }
    std::printf(
        "[ measured ] seeds 1-20 at +-50 ppm: worst offset error %.2f us (bound %.0f us), "
        "worst drift error %.4f ppm (bound %.2f ppm)\n",
        worst_offset_s * 1e6, kAlignOffsetBoundS * 1e6, worst_drift_ppm, kAlignDriftBoundPpm);
}

TEST(SyncAlign, RefusesWhenTooFewPulsesAreShared) {
    Scenario sc;
    sc.pulses = 60;  // the reference's train ends at 33 s
    sc.drop_fraction = 0.0;
    const SyncEdges ref = make(sc).first;
    Scenario later = sc;
    later.pulses = 100;
    later.offset_s = 26.2;  // the session sees pulses 47 on: 13 shared
    const SyncEdges ses = make(later).second;
    try {
        align_sync(ses, ref, {}, "session", "reference");
        FAIL() << "aligned with too few shared pulses";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("shares only 13 sync pulses"), std::string::npos)
            << e.what();
    }
    AlignOptions fewer;
    fewer.min_shared = 13;
    const SyncAlignment a = align_sync(ses, ref, fewer, "session", "reference");
    // 13 pulses over 6 s pin the offset less well: measured 9.2 us off (1.9 ppm in drift,
    // which so short a span cannot tell); bound 3x the offset error.
    std::printf("[ measured ] 13 shared pulses: offset error %.2f us, drift error %.3f ppm\n",
                std::fabs(a.offset_s - later.offset_s) * 1e6, std::fabs(a.drift_ppm - 50.0));
    EXPECT_NEAR(a.offset_s, later.offset_s, 30e-6);
}

TEST(SyncAlign, NamesTheProblemOfABadTrain) {
    Scenario sc;
    auto [ref, ses] = make(sc);
    for (auto& e : ses.edges) e.active = !e.active;  // inverted active level
    try {
        align_sync(ses, ref, {}, "session", "reference");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("inverted active level"), std::string::npos)
            << e.what();
    }
}

TEST(SyncEdgesCsv, RoundTripAndStrictness) {
    const auto [ref, ses] = make(Scenario{});
    std::stringstream ss;
    write_sync_edges_csv(ss, ref);
    const SyncEdges back = read_sync_edges_csv(ss, "edges.csv");
    ASSERT_EQ(back.edges.size(), ref.edges.size());
    EXPECT_DOUBLE_EQ(back.period_s, kPeriod);
    for (std::size_t i = 0; i < ref.edges.size(); ++i) {
        EXPECT_DOUBLE_EQ(back.edges[i].time_s, ref.edges[i].time_s);
        EXPECT_EQ(back.edges[i].active, ref.edges[i].active);
    }
    auto fails = [](const std::string& text, const std::string& what) {
        std::istringstream in(text);
        try {
            read_sync_edges_csv(in, "x.csv");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    fails("time_s,level\n1,1\n", "sync.period_s");
    fails("# sync.period_s: -1\ntime_s,level\n1,1\n", "positive");
    fails("# sync.period_s: 0.5\ntime_s,level\n1,2\n", "x.csv:3:2: level must be 0 or 1");
    fails("# sync.period_s: 0.5\ntime_s,level\n1,1\n0.5,0\n", "x.csv:4");
    fails("# sync.period_s: 0.5\ntime_s,edge\n1,1\n", "x.csv:2");
}

TEST(SyncAlign, ResamplesKinematicsOntoTheReferenceClock) {
    SyncAlignment a;
    a.offset_s = 21.7;
    a.drift_ppm = 50.0;
    Kinematics k;
    for (int i = 0; i < 1000; ++i) {
        KinematicsFrame f;
        f.time_s = i / 100.0;
        for (auto& v : f.values) v = 2.0 * f.time_s;  // linear in session time: exact
        k.push_back(f);
    }
    const Kinematics r = resample_to_reference(k, a);
    ASSERT_GT(r.size(), 990u);
    EXPECT_NEAR(r.sample_rate_hz(), 100.0, 1e-9);
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_NEAR(r.column(KinematicsQuantity::knee_angle)[i], 2.0 * a.to_session(r.time_s[i]),
                    1e-9);
    }
    ASSERT_NE(r.metadata.find("sync.drift_ppm"), nullptr);
}

TEST(SyncAlignCli, PrintsFiguresAndRefuses) {
    const auto [ref, ses] = make(Scenario{});
    const std::string rp = temp_path("ref.csv"), sp = temp_path("ses.csv");
    write_sync_edges_csv(rp, ref);
    write_sync_edges_csv(sp, ses);
    const std::string bin = std::string(KINELOG_BIN_DIR) + "/kinelog";
    std::string out;
    ASSERT_EQ(run(bin + " align " + sp + " " + rp + " --json", out), 0) << out;
    const auto j = nlohmann::json::parse(out);
    EXPECT_NEAR(j.at("offset_s").get<double>(), 21.7, kAlignOffsetBoundS);
    EXPECT_NEAR(j.at("drift_ppm").get<double>(), 50.0, kAlignDriftBoundPpm);
    EXPECT_EQ(run(bin + " align " + sp + " " + rp + " --min-shared 100000", out), 1) << out;
    EXPECT_NE(out.find("shares only"), std::string::npos) << out;
    EXPECT_EQ(run(bin + " align " + sp + " /nonexistent.csv", out), 1) << out;
    std::filesystem::remove(rp);
    std::filesystem::remove(sp);
}

TEST(SyncAlignCli, CompareUsesSyncWhenBothSidesHaveIt) {
    Scenario sc;
    const auto [ref_sync, est_sync] = make(sc);
    SyncAlignment truth;
    truth.offset_s = sc.offset_s;
    truth.drift_ppm = sc.drift * 1e6;
    // A gait-like curve on the reference clock, and the session's copy on its own clock.
    auto curve = [](double t) {
        return 0.5 * std::sin(2 * M_PI / 1.1 * t) + 0.2 * std::sin(4 * M_PI / 1.1 * t + 1.0);
    };
    Kinematics ref, est;
    for (int i = 0; i < 20000; ++i) {
        KinematicsFrame f;
        f.time_s = i / 100.0;
        f.values.fill(curve(f.time_s));
        ref.push_back(f);
        if (i < 18000) {
            KinematicsFrame g;
            g.time_s = i / 100.0;
            g.values.fill(curve(truth.to_reference(g.time_s)));
            est.push_back(g);
        }
    }
    const std::string rk = temp_path("ref_k.csv"), ek = temp_path("est_k.csv");
    const std::string rs = temp_path("ref_s.csv"), es = temp_path("est_s.csv");
    write_kinematics_csv(rk, ref);
    write_kinematics_csv(ek, est);
    write_sync_edges_csv(rs, ref_sync);
    write_sync_edges_csv(es, est_sync);
    const std::string bin = std::string(KINELOG_BIN_DIR) + "/kinelog compare ";
    std::string out;
    ASSERT_EQ(
        run(bin + rk + " " + ek + " -q knee.angle --json --ref-sync " + rs + " --est-sync " + es,
            out),
        0)
        << out;
    auto j = nlohmann::json::parse(out);
    EXPECT_EQ(j.at("alignment"), "sync");
    EXPECT_NEAR(j.at("sync").at("drift_ppm").get<double>(), 50.0, kAlignDriftBoundPpm);
    EXPECT_NEAR(j.at("sync").at("offset_s").get<double>(), 21.7, kAlignOffsetBoundS);
    // Linear interpolation of a 0.7-amplitude curve at 100 Hz: errors of a few 1e-4.
    std::printf("[ measured ] knee.angle RMS after the sync resampling %.3g\n",
                j.at("quantities").at(0).at("rms").get<double>());
    EXPECT_LT(j.at("quantities").at(0).at("rms").get<double>(), 2e-3) << out;
    ASSERT_EQ(
        run(bin + rk + " " + ek + " -q knee.angle --ref-sync " + rs + " --est-sync " + es, out), 0);
    EXPECT_NE(out.find("alignment: sync pulses, offset 21.7"), std::string::npos) << out;
    // Without the sync files the 21.7 s offset is beyond any cross-correlation lag.
    ASSERT_EQ(run(bin + rk + " " + ek + " -q knee.angle --json", out), 0) << out;
    j = nlohmann::json::parse(out);
    EXPECT_EQ(j.at("alignment"), "cross-correlation");
    // Sync events for one side only cannot relate the clocks: cross-correlation, and why.
    ASSERT_EQ(run(bin + rk + " " + ek + " -q knee.angle --ref-sync " + rs, out), 0) << out;
    EXPECT_NE(
        out.find("alignment: cross-correlation (no sync events for the estimate (--est-sync))"),
        std::string::npos)
        << out;
    ASSERT_EQ(run(bin + rk + " " + ek + " -q knee.angle --json --est-sync " + es, out), 0) << out;
    j = nlohmann::json::parse(out);
    EXPECT_EQ(j.at("alignment"), "cross-correlation");
    EXPECT_EQ(j.at("alignment_reason"), "no sync events for the reference (--ref-sync)");
    for (const auto& p : {rk, ek, rs, es}) std::filesystem::remove(p);
}

TEST(SyncAlign, TheProgramRefusesBadTrainsWithTheReasonAndStatus1) {
    // What a user gets from `kinelog align` for each kind of bad train: status 1 and a
    // message naming the file and the rule broken; nothing written.
    Scenario all;
    all.drop_fraction = 0.0;
    const SyncEdges ref = make(all).first;
    const SyncEdges ses = make(Scenario{}).second;
    const std::string bin = KINELOG_BIN_DIR;
    const std::string ref_csv = temp_path("bad_ref.csv");
    write_sync_edges_csv(ref_csv, ref);
    struct Case {
        const char* name;
        SyncEdges session;
        const char* says;
    };
    std::vector<Case> cases;
    SyncEdges inverted = ses;
    for (auto& e : inverted.edges) e.active = !e.active;
    cases.push_back({"inverted", inverted, "inverted active level"});
    SyncEdges garbled = ses;
    // One pulse 0.3 periods wide: neither code width (0.2, 0.4), within no margin.
    garbled.edges[41].time_s = garbled.edges[40].time_s + 0.3 * kPeriod;
    cases.push_back({"garbled", garbled, "fit no place in the code: a garbled train"});
    SyncEdges few;
    few.period_s = kPeriod;
    few.edges.assign(ses.edges.begin(), ses.edges.begin() + 2 * 12);
    cases.push_back({"ambiguous", few, "which fit 2 places in the code"});
    Scenario later;
    later.offset_s = 3.0 + 587 * kPeriod - 0.05;  // starts 13 pulses before the train ends
    later.drop_fraction = 0.0;
    cases.push_back({"late", make(later).second, "shares only 13 sync pulses"});
    for (const Case& c : cases) {
        const std::string path = temp_path(std::string("bad_") + c.name + ".csv");
        write_sync_edges_csv(path, c.session);
        const std::string out = temp_path("aligned.csv");
        std::string text;
        EXPECT_EQ(run(bin + "/kinelog align " + path + " " + ref_csv + " -o " + out, text), 1)
            << c.name << text;
        EXPECT_NE(text.find(c.says), std::string::npos) << c.name << ": " << text;
        EXPECT_NE(text.find(path), std::string::npos) << c.name << ": " << text;
        EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
        std::printf("%s train: %s", c.name, text.c_str());
        std::filesystem::remove(path);
    }
    std::filesystem::remove(ref_csv);
}
