// Round trip (issue 4 acceptance), through the programs: a 10-minute simulated walk
// (`kinelog-sim walk`, the walking generator at 100 Hz) recorded by
// `kinelog-sim record` and exported by `kinelog export --counts` equals, bit for bit, the
// sums of the conversions the ADC model made (its --dump-adc); `--volts` is within half
// a 12-bit LSB of the capture at the sampling instants (the mean over a frame's 16 hold
// instants, which is what a boxcar frame measures; docs/simulated-logger.md).
// The ADC's timing is checked against a truth of its own: a capture of triangle waves
// (piecewise linear, so the model's linear interpolation is exact) whose frame counts are
// computed in closed form at the conversion instants docs/sampling.md gives, not by the
// model's code; a hold instant moved by a fraction of a microsecond changes counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "kinelog/fw/sampler.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/sampling.hpp"
#include "kinelog/sim/adc_dump.hpp"

namespace {

namespace fs = std::filesystem;
using namespace kinelog;

int run(const std::string& command) {
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A CSV's rows as numbers (integers parsed exactly), its header line, and its metadata
// lines ("# key: value").
template <class T>
std::vector<std::vector<T>> read_csv(const std::string& path, std::string& header,
                                     std::vector<std::string>* metadata = nullptr) {
    std::ifstream in(path);
    std::vector<std::vector<T>> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '#' && metadata != nullptr) {
            metadata->push_back(line);
        }
        if (line.empty() || line[0] == '#') {
            continue;
        }
        if (header.empty()) {
            header = line;
            continue;
        }
        std::vector<T> row;
        std::stringstream ss(line);
        std::string field;
        while (std::getline(ss, field, ',')) {
            if constexpr (std::is_integral_v<T>) {
                row.push_back(std::stoll(field));
            } else {
                row.push_back(std::stod(field));
            }
        }
        rows.push_back(row);
    }
    return rows;
}

// docs/sampling.md "Timing within a frame": channel k of a scan triggered at t is held at
// t + (k x 156 + 144) / 21 MHz; scans every 625 us, 16 to a frame of 10 ms.
double documented_hold_offset_s(std::size_t k) { return (double(k) * 156.0 + 144.0) / 21e6; }
constexpr double kDocumentedScanPeriodS = 625e-6;
constexpr std::uint64_t kDocumentedFramePeriodUs = 10'000;

double interpolate(const std::vector<double>& v, double dt, double t) {
    const double x = t / dt;
    if (x <= 0.0) return v.front();
    if (x >= double(v.size() - 1)) return v.back();
    const auto i = static_cast<std::size_t>(x);
    const double f = x - double(i);
    return v[i] + (v[i + 1] - v[i]) * f;
}

TEST(RoundTrip, TenMinuteWalkCountsBitExactVoltsWithinHalfAnLsb) {
    const fs::path dir =
        fs::temp_directory_path() / ("kinelog_round_trip_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string bin = KINELOG_BIN_DIR;
    const std::string capture = (dir / "walk.csv").string();
    const std::string image = (dir / "walk.img").string();
    const std::string dump = (dir / "adc.csv").string();
    const std::string counts = (dir / "counts.csv").string();
    const std::string volts = (dir / "volts.csv").string();

    // Standing 5 s, then into steady walking at the paper's middle speed.
    ASSERT_EQ(run(bin + "/kinelog-sim walk --duration 600 --speed 2.7 --seed 11 --out " + capture),
              0);
    ASSERT_EQ(run(bin + "/kinelog-sim record --quiet --capture " + capture + " --flash " + image +
                  " --dump-adc " + dump),
              0);
    ASSERT_EQ(run(bin + "/kinelog export " + image + " --counts -o " + counts), 0);
    ASSERT_EQ(run(bin + "/kinelog export " + image + " --volts -o " + volts), 0);

    // What the ADC model produced, decimated here: frame = block - settling blocks.
    const std::vector<sim::AdcDumpRow> blocks = sim::read_adc_dump(dump);
    std::map<std::uint32_t, const sim::AdcDumpRow*> by_frame;
    for (const auto& b : blocks) {
        ASSERT_TRUE(b.queued);
        ASSERT_EQ(b.run, 1u);
        if (b.block >= fw::Sampler::kSettlingBlocks) {
            by_frame[b.block - fw::Sampler::kSettlingBlocks] = &b;
        }
    }

    std::string header;
    const auto rows = read_csv<long long>(counts, header);
    EXPECT_EQ(header,
              "frame,shank.t1,shank.r1,shank.t2,shank.r2,shank.gyro,thigh.t1,thigh.r1,thigh.t2,"
              "thigh.r2,thigh.gyro,battery");
    // 0.5 s + 30 ms debounce to 599.5 s + 30 ms, less 50 ms of settling.
    EXPECT_NEAR(double(rows.size()), 59'895.0, 2.0);
    ASSERT_EQ(rows.size(), by_frame.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 12u);
        ASSERT_EQ(rows[i][0], static_cast<long long>(i));
        const sim::AdcDumpRow& b = *by_frame.at(static_cast<std::uint32_t>(i));
        for (std::size_t c = 0; c < sampling::kChannelCount; ++c) {
            long long sum = 0;
            for (std::size_t s = 0; s < sampling::kOversampling; ++s) {
                sum += b.codes[s * sampling::kChannelCount + c];
            }
            ASSERT_EQ(rows[i][c + 1], sum) << "frame " << i << " channel " << c;
        }
    }

    // Volts against the capture at the frame's 16 hold instants of each channel.
    const host::Capture in = host::read_capture_csv(capture);
    const host::Capture out = host::read_capture_csv(volts);
    ASSERT_EQ(out.size(), rows.size());
    const double dt = 1.0 / in.sample_rate_hz();
    double worst_lsb = 0.0;
    double sum_sq = 0.0;
    std::size_t n = 0;
    std::size_t clipped = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        const sim::AdcDumpRow& b = *by_frame.at(static_cast<std::uint32_t>(i));
        for (std::size_t c = 0; c < host::kCaptureChannels; ++c) {
            double mean = 0.0;
            for (std::uint32_t s = 0; s < sampling::kOversampling; ++s) {
                const double t = double(b.first_trigger_us) * 1e-6 +
                                 double(s) * kDocumentedScanPeriodS + documented_hold_offset_s(c);
                // The ADC clips at its rails before it converts (none expected in a walk:
                // counted, so a clipped walk would show).
                const double v = interpolate(in.volts[c], dt, t);
                clipped += (v < 0.0 || v > sampling::kAdcReferenceVolts) ? 1u : 0u;
                mean += std::clamp(v, 0.0, sampling::kAdcReferenceVolts);
            }
            mean /= double(sampling::kOversampling);
            const double err_lsb = std::abs(out.volts[c][i] - mean) / sampling::kAdcLsbVolts;
            worst_lsb = std::max(worst_lsb, err_lsb);
            sum_sq += err_lsb * err_lsb;
            ++n;
        }
    }
    std::printf(
        "[round-trip] walk: %zu frames x 11 channels bit-exact; volts: worst %.4f LSB, rms %.4f "
        "LSB "
        "(12-bit LSB %.1f uV), %zu clipped instants\n",
        rows.size(), worst_lsb, std::sqrt(sum_sq / double(n)), sampling::kAdcLsbVolts * 1e6,
        clipped);
    // Half an LSB, plus the CSV's printed precision.
    EXPECT_LE(worst_lsb, 0.5 + 1e-3);
    fs::remove_all(dir);
}

// Triangle waves between 0.15 V and 3.15 V, channel c with a half period of kHalf[c]
// capture samples (100 Hz), so that every corner is a capture sample and the capture's
// values are whole millivolts; the battery pin sees the simulated cell's 3.9 V / 2.
constexpr std::array<int, 10> kHalf{20, 24, 25, 30, 40, 50, 60, 75, 100, 120};
double triangle_volts(std::size_t c, double t_s) {
    const double period = 2.0 * kHalf[c] / 100.0;
    const double u = t_s / period - std::floor(t_s / period);
    return 0.15 + 3.0 * (u < 0.5 ? 2.0 * u : 2.0 - 2.0 * u);
}

TEST(RoundTrip, TriangleCaptureCountsAtTheDocumentedConversionInstants) {
    const fs::path dir =
        fs::temp_directory_path() / ("kinelog_round_trip_tri_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string bin = KINELOG_BIN_DIR;
    const std::string capture = (dir / "triangle.csv").string();
    const std::string image = (dir / "triangle.img").string();
    const std::string dump = (dir / "adc.csv").string();
    const std::string counts = (dir / "counts.csv").string();
    host::Capture in;
    for (int k = 0; k <= 2000; ++k) {  // 20 s
        host::CaptureFrame f;
        f.time_s = k / 100.0;
        for (std::size_t c = 0; c < host::kCaptureChannels; ++c) {
            const int m = k % (2 * kHalf[c]);  // exact at the samples: whole millivolts
            const int mv = 150 + (3000 / kHalf[c]) * (m < kHalf[c] ? m : 2 * kHalf[c] - m);
            f.volts[c] = mv / 1000.0;
        }
        in.push_back(f);
    }
    host::write_capture_csv(capture, in);
    ASSERT_EQ(run(bin + "/kinelog-sim record --quiet --capture " + capture + " --flash " + image +
                  " --chip small:1024 --press 0.5 19.5 --dump-adc " + dump),
              0);
    ASSERT_EQ(run(bin + "/kinelog export " + image + " --counts -o " + counts), 0);

    // The conversion instants: the dump gives the first trigger of the run's first block
    // only; every later block is 10 ms on, and frame i is block i + 5 (5 settling blocks).
    const std::vector<sim::AdcDumpRow> blocks = sim::read_adc_dump(dump);
    ASSERT_GT(blocks.size(), 10u);
    const std::uint64_t first_us = blocks.front().first_trigger_us;
    for (std::size_t j = 0; j < blocks.size(); ++j) {
        ASSERT_EQ(blocks[j].block, j);
        ASSERT_EQ(blocks[j].first_trigger_us, first_us + j * kDocumentedFramePeriodUs) << j;
    }
    constexpr std::size_t kSettling = 5;
    // A code is the nearest of 4096 steps of 3.3 V (docs/sampling.md), clipped to 0..4095.
    constexpr double kLsb = 3.3 / 4096.0;
    std::string header;
    const auto rows = read_csv<long long>(counts, header);
    ASSERT_EQ(rows.size(), blocks.size() - kSettling);
    std::size_t near_a_step = 0, mismatched = 0;
    long long worst = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 12u);
        const double block_s = double(first_us + (i + kSettling) * kDocumentedFramePeriodUs) * 1e-6;
        for (std::size_t c = 0; c <= host::kCaptureChannels; ++c) {
            long long want = 0;
            int slack = 0;  // conversions within 1e-6 LSB of a rounding step: either code
            for (int s = 0; s < 16; ++s) {
                const double t = block_s + s * kDocumentedScanPeriodS + documented_hold_offset_s(c);
                const double v = c == host::kCaptureChannels ? 3.9 / 2.0 : triangle_volts(c, t);
                const double x = std::clamp(v, 0.0, 3.3) / kLsb + 0.5;
                want += std::min(4095LL, static_cast<long long>(std::floor(x)));
                if (std::abs(x - std::round(x)) < 1e-6) ++slack;
            }
            near_a_step += std::size_t(slack);
            const long long got = rows[i][c + 1];
            const long long diff = std::abs(got - want);
            if (diff > slack) {
                ++mismatched;
                worst = std::max(worst, diff);
                if (mismatched <= 5) {
                    ADD_FAILURE() << "frame " << i << " channel " << c << ": count " << got
                                  << ", closed form " << want;
                }
            }
        }
    }
    std::printf(
        "[round-trip] triangle capture: %zu frames x 11 channels against closed-form counts at "
        "the documented instants; %zu differ (worst by %lld), %zu conversions within 1e-6 LSB of "
        "a step\n",
        rows.size(), mismatched, worst, near_a_step);
    EXPECT_EQ(mismatched, 0u);
    fs::remove_all(dir);
}

// A calibration stored in the logger's configuration (kinelog-sim record --calibration)
// travels in every session-start record, and `kinelog export --calibrated` uses it with
// no file; the result agrees with exporting against the file itself to float precision.
TEST(RoundTrip, SessionCarriesTheConfiguredCalibration) {
    const fs::path dir =
        fs::temp_directory_path() / ("kinelog_round_trip_cal_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string bin = KINELOG_BIN_DIR;
    const std::string capture = (dir / "walk.csv").string();
    const std::string truth_cal = (dir / "unit.cal.json").string();
    const std::string image = (dir / "cal.img").string();
    const std::string from_session = (dir / "session.csv").string();
    const std::string from_file = (dir / "file.csv").string();
    ASSERT_EQ(run(bin + "/kinelog-sim walk --duration 20 --seed 5 --out " + capture +
                  " --true-calibration " + truth_cal),
              0);
    ASSERT_EQ(run(bin + "/kinelog-sim record --quiet --capture " + capture + " --flash " + image +
                  " --calibration " + truth_cal + " --chip small:1024"),
              0);
    ASSERT_EQ(run(bin + "/kinelog export " + image + " --calibrated -o " + from_session), 0);
    ASSERT_EQ(run(bin + "/kinelog export " + image + " --calibrated --calibration " + truth_cal +
                  " -o " + from_file),
              0);
    std::string header_session, header_file;
    std::vector<std::string> meta_session, meta_file;
    const auto a = read_csv<double>(from_session, header_session, &meta_session);
    const auto b = read_csv<double>(from_file, header_file, &meta_file);
    auto has = [](const std::vector<std::string>& meta, const std::string& line) {
        return std::find(meta.begin(), meta.end(), line) != meta.end();
    };
    EXPECT_TRUE(has(meta_session, "# calibration: session"));
    EXPECT_TRUE(has(meta_file, "# calibration: calibration file"));
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 1000u);
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].size(), 11u);
        for (std::size_t c = 1; c < 11; ++c) {
            worst = std::max(worst, std::abs(a[i][c] - b[i][c]) / std::max(1.0, std::abs(b[i][c])));
        }
    }
    std::printf(
        "[round-trip] calibration from the session vs the file: %zu frames, worst relative "
        "difference %.2e\n",
        a.size(), worst);
    EXPECT_LT(worst, 1e-5);  // float32 offsets and gains in the record
    fs::remove_all(dir);
}

}  // namespace
