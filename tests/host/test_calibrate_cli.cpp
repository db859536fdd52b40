// `kinelog calibrate` and the generator's verbs as programs: exit status and messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <sstream>

#include "kinelog/host/calibration.hpp"

namespace {

namespace fs = std::filesystem;

struct ProgramRun {
    int status = -1;
    std::string output;  // stdout and stderr
};

ProgramRun run_program(const std::string& args) {
    const fs::path out = fs::temp_directory_path() / ("kinelog-gen-cli-" + std::to_string(::getpid()) + ".txt");
    const std::string cmd = args + " > " + out.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    ProgramRun r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    std::ifstream in(out);
    std::stringstream ss;
    ss << in.rdbuf();
    r.output = ss.str();
    return r;
}

const std::string kBin = KINELOG_BIN_DIR;
const std::string kSim = kBin + "/kinelog-sim";
const std::string kHost = kBin + "/kinelog";
const std::string kWinter = std::string(KINELOG_SHARED_DATA) + "/winter/winter-normal-cadence.csv";

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("kinelog-gen-" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

TEST(CalibrateCli, CalibratesTheSimulatedLogger) {
    const fs::path d = fresh_dir("cli-cal");
    const ProgramRun gen = run_program(kSim + " calibration-captures --seed 4 -d " + d.string() + " --true-calibration " +
                        (d / "true.json").string());
    ASSERT_EQ(gen.status, 0) << gen.output;
    const ProgramRun cal = run_program(kHost + " calibrate " + (d / "cal-*.csv").string() + " -o " + (d / "cal.json").string());
    ASSERT_EQ(cal.status, 0) << cal.output;
    EXPECT_NE(cal.output.find("shank.gyro  gyroscope"), std::string::npos) << cal.output;
    const auto fitted = kinelog::host::load_calibration((d / "cal.json").string());
    const auto truth = kinelog::host::load_calibration((d / "true.json").string());
    EXPECT_EQ(fitted.created_by, "kinelog calibrate");
    EXPECT_EQ(fitted.sources.size(), 13u);
    for (std::size_t c = 0; c < kinelog::host::kCaptureChannels; ++c)
        EXPECT_NEAR(fitted.channels[c].scale / truth.channels[c].scale, 1.0, 5e-3) << c;
}

TEST(CalibrateCli, RefusesAWalkCaptureNamingTheFile) {
    const fs::path d = fresh_dir("cli-walk");
    const ProgramRun w = run_program(kSim + " walk --duration 3 -o " + (d / "walk.csv").string() + " --winter " + kWinter);
    ASSERT_EQ(w.status, 0) << w.output;
    const ProgramRun cal = run_program(kHost + " calibrate " + (d / "walk.csv").string() + " -o " + (d / "c.json").string());
    EXPECT_EQ(cal.status, 1);
    EXPECT_NE(cal.output.find("walk.csv: not a calibration capture"), std::string::npos) << cal.output;
    EXPECT_FALSE(fs::exists(d / "c.json"));
}

TEST(CalibrateCli, RefusesAnIncompleteSetNamingChannelAndPose) {
    const fs::path d = fresh_dir("cli-incomplete");
    ASSERT_EQ(run_program(kSim + " calibration-captures -d " + d.string()).status, 0);
    fs::remove(d / "cal-shank-radial-down.csv");
    const ProgramRun cal = run_program(kHost + " calibrate " + (d / "cal-*.csv").string() + " -o " + (d / "c.json").string());
    EXPECT_EQ(cal.status, 1);
    EXPECT_NE(cal.output.find("calibration of shank.t1: no capture of pose radial-down for the shank strip"), std::string::npos)
        << cal.output;
}

TEST(CalibrateCli, HelpDocumentsEveryOption) {
    const ProgramRun h = run_program(kHost + " calibrate --help");
    EXPECT_EQ(h.status, 0);
    for (const char* opt : {"--out", "--gravity", "--max-accel-residual", "--max-gyro-residual",
                            "--accel-gain-tolerance", "--gyro-gain-tolerance", "--offset-tolerance",
                            "--rotation-margin"})
        EXPECT_NE(h.output.find(opt), std::string::npos) << opt;
}

TEST(WalkCli, BadWinterFileIsAnErrorWithWhere) {
    const fs::path d = fresh_dir("cli-winter");
    std::ofstream(d / "w.csv") << "Gait cycle duration:,,abc,s.\n";
    const ProgramRun w = run_program(kSim + " walk -o " + (d / "x.csv").string() + " --winter " + (d / "w.csv").string());
    EXPECT_EQ(w.status, 1);
    EXPECT_NE(w.output.find("w.csv:1:"), std::string::npos) << w.output;
    const ProgramRun speed = run_program(kSim + " walk -o " + (d / "x.csv").string() + " --speed 40");
    EXPECT_EQ(speed.status, 2) << speed.output;  // a usage error
}

}  // namespace
