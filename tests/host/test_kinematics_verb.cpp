// `kinelog kinematics` as a program: a simulated walk (kinelog-sim's generator, exact
// signals) with its own exact calibration file through the verb, against the truth; and
// the refusals with their messages.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "kinelog/host/calibration.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/host/kinematics_csv.hpp"
#include "kinelog/sim/capture_generator.hpp"

using namespace kinelog;

namespace {

struct RunResult {
    int status;
    std::string err;
};

RunResult run_kinelog(const std::string& args, const std::filesystem::path& dir) {
    const auto err = dir / "stderr.txt";
    const std::string cmd = std::string(KINELOG_BIN_DIR) + "/kinelog " + args + " 2>" + err.string();
    const int rc = std::system(cmd.c_str());
    std::ifstream in(err);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
}

class KinematicsVerb : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("kinelog-kin-verb-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }
    std::filesystem::path dir_;
};

}  // namespace

TEST_F(KinematicsVerb, IdealWalkThroughTheVerbMatchesTruth) {
    sim::GeneratorConfig cfg;
    cfg.realism = sim::Realism::ideal();
    const sim::SessionGenerator gen(cfg);
    const sim::WinterCurves curves =
        sim::load_winter_csv(std::string(KINELOG_SHARED_DATA) + "/winter/winter-normal-cadence.csv");
    sim::WalkTiming timing;
    timing.speed_kmh = 3.6;
    const auto walk = gen.walk(curves, timing, 20.0);
    host::write_capture_csv((dir_ / "walk.csv").string(), walk.capture);
    host::save_calibration((dir_ / "cal.json").string(), gen.unit().true_calibration(cfg.gravity));
    const RunResult r = run_kinelog("kinematics " + (dir_ / "walk.csv").string() + " -c " + (dir_ / "cal.json").string() +
                                        " -o " + (dir_ / "kin.csv").string(),
                                    dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("static period"), std::string::npos) << r.err;
    const host::Kinematics k = host::read_kinematics_csv((dir_ / "kin.csv").string());
    ASSERT_GT(k.size(), 900u);
    EXPECT_NEAR(k.sample_rate_hz(), 50.0, 1e-6);
    // Truth at 100 Hz: compare at the output's times, away from the first and last second.
    const host::Kinematics& truth = walk.truth;
    using Q = host::KinematicsQuantity;
    for (Q q : {Q::shank_angle, Q::thigh_angle, Q::knee_angle, Q::shank_omega}) {
        double sq = 0.0, lo = INFINITY, hi = -INFINITY;
        std::size_t n = 0;
        for (std::size_t i = 0; i < k.size(); ++i) {
            const double t = k.time_s[i];
            if (t < 1.0 || t > 19.0) continue;
            const auto j = static_cast<std::size_t>(std::llround((t - truth.time_s[0]) * truth.sample_rate_hz()));
            ASSERT_LT(j, truth.size());
            const double tv = truth.column(q)[j];
            sq += (k.column(q)[i] - tv) * (k.column(q)[i] - tv);
            lo = std::min(lo, tv);
            hi = std::max(hi, tv);
            ++n;
        }
        const double rms = std::sqrt(sq / static_cast<double>(n));
        // The truth is not low-passed; the paper's 3 Hz filter removes the walk's content
        // above 3 Hz, which the angular velocity has most of (about 3 % of its range here).
        EXPECT_LT(rms, (q == Q::shank_omega ? 0.04 : 0.02) * (hi - lo)) << host::name_of(q) << " rms " << rms << " range " << hi - lo;
    }
}

TEST_F(KinematicsVerb, MissingCalibrationIsAnInputError) {
    std::ofstream(dir_ / "c.csv") << "time_s,shank.t1,shank.r1,shank.t2,shank.r2,shank.gyro,thigh.t1,thigh.r1,"
                                     "thigh.t2,thigh.r2,thigh.gyro\n0,1,1,1,1,1,1,1,1,1,1\n";
    const RunResult r = run_kinelog("kinematics " + (dir_ / "c.csv").string() + " -c " + (dir_ / "none.json").string(), dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
}

TEST_F(KinematicsVerb, MalformedCaptureNamesLineAndColumn) {
    sim::GeneratorConfig cfg;
    const sim::SessionGenerator gen(cfg);
    host::save_calibration((dir_ / "cal.json").string(), gen.unit().true_calibration(cfg.gravity));
    std::ofstream(dir_ / "c.csv") << "# shank.r1_m: 0.1\n# shank.r2_m: 0.3\n# thigh.r1_m: 0.1\n# thigh.r2_m: 0.3\ntime_s,shank.t1,shank.r1,shank.t2,shank.r2,shank.gyro,thigh.t1,"
                                     "thigh.r1,thigh.t2,thigh.r2,thigh.gyro\n0,1,1,1,1,1,1,1,1,1,1\n0.01,1,x,1,1,1,1,1,1,1,1\n";
    const RunResult r =
        run_kinelog("kinematics " + (dir_ / "c.csv").string() + " -c " + (dir_ / "cal.json").string(), dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("c.csv:7:8: not a number in column 'shank.r1': 'x'"), std::string::npos) << r.err;
}

TEST_F(KinematicsVerb, MissingGeometryIsNamed) {
    sim::GeneratorConfig cfg;
    const sim::SessionGenerator gen(cfg);
    host::save_calibration((dir_ / "cal.json").string(), gen.unit().true_calibration(cfg.gravity));
    std::string text = "time_s,shank.t1,shank.r1,shank.t2,shank.r2,shank.gyro,thigh.t1,thigh.r1,thigh.t2,thigh.r2,thigh.gyro\n";
    for (int i = 0; i < 400; ++i) text += std::to_string(i / 100.0) + ",1.65,1.92,1.65,1.92,1.65,1.65,1.92,1.65,1.92,1.65\n";
    std::ofstream(dir_ / "c.csv") << text;
    const RunResult r =
        run_kinelog("kinematics " + (dir_ / "c.csv").string() + " -c " + (dir_ / "cal.json").string(), dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("no geometry: give --shank.r1_m"), std::string::npos) << r.err;
}
