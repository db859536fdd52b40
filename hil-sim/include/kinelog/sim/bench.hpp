// The HIL bench: a scripted scenario (docs/bench.md) run against the simulated logger
// (virtual time) or against a real KL-1 whose pins are wired to a Linux board's GPIO
// lines (libgpiod for the pins, the `kinelog` USB verbs for the data). Both run the same
// file; the checks are made on the downloaded session.
//
//   # a comment
//   reset                       power-cycle / reset the logger
//   wait 0.5                    seconds
//   press [HOLD_S]              the button, held HOLD_S (default 0.2 s)
//   sync RATE DURATION [FIRST]  a sync code train (as `kinelog trigger` sends it)
//   download                    fetch the log; only `expect` lines may follow
//   expect sessions N           the log holds N sessions
//   expect frames MIN           the newest session has at least MIN frames
//   expect end REASON           its end reason (button, usb, battery-low, log-full, power-loss)
//   expect sync-edges N         it recorded N SYNC edges
//   expect sync-timing TOL_US [REAL_TOL_US]
//                               the last train's edges as logged match the sent ones
//                               (after the offset/drift fit) within TOL_US each;
//                               REAL_TOL_US instead on the real bench (default TOL_US)
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "kinelog/host/log_decoder.hpp"
#include "kinelog/host/sync_align.hpp"

namespace kinelog::sim {

enum class BenchAction : std::uint8_t { reset, wait, press, sync, download, expect };

struct BenchStep {
    BenchAction action = BenchAction::wait;
    std::size_t line = 0;           // 1-based line in the scenario file
    double a = 0.0, b = 0.0;        // wait/press: seconds; sync: rate, duration; expect: value
                                    // (sync-timing: b the real bench's tolerance)
    std::uint32_t first_index = 0;  // sync: place in the code of the first pulse
    std::string check;              // expect: sessions, frames, end, sync-edges, sync-timing
    std::string text;               // expect end: the reason
};

struct Scenario {
    std::string name;
    std::vector<BenchStep> steps;
};

/// Parses a scenario; InputError(file, line, column, what) for anything it does not
/// know, a missing or bad number, a step after `download`, or no `download` at all.
Scenario parse_scenario(std::istream& in, const std::string& name);
Scenario read_scenario(const std::string& path);

/// What a bench drives. Times are the bench's own clock (virtual for the simulator,
/// CLOCK_MONOTONIC for the real bench).
class BenchTarget {
  public:
    virtual ~BenchTarget() = default;
    virtual void reset() = 0;
    virtual void wait(double seconds) = 0;
    virtual void press(double hold_s) = 0;
    /// Sends a train; returns the edges as sent (bench clock).
    virtual host::SyncEdges sync(double rate_hz, double duration_s, std::uint32_t first_index) = 0;
    virtual host::DecodedLog download() = 0;
    /// A real bench: its sent edges are dated by the host after each set call.
    virtual bool real() const { return false; }
};

/// The simulated logger (the firmware application over the simulated board and NOR
/// chip), in virtual time; `seed` for the chip's timing and the board's id.
std::unique_ptr<BenchTarget> make_simulated_bench(std::uint64_t seed);

/// Lines and tools of a real bench (docs/bench.md, wiring table).
struct RealBenchConfig {
    std::string chip = "gpiochip0";
    std::string sync_line = "KL1_SYNC";
    std::string button_line = "KL1_BUTTON";
    std::string reset_line = "KL1_NRST";
    std::string vbus_line = "KL1_VBUS_EN";
    bool sync_active_low = false;
    std::string kinelog = "kinelog";  // the host tool, for `kinelog download`
    std::string work_dir = ".";       // where the downloaded image goes
    double usb_settle_s = 2.0;        // after VBUS on, before the download
};
std::unique_ptr<BenchTarget> make_real_bench(const RealBenchConfig& config);

struct CheckResult {
    std::size_t line;
    std::string what;  // "sync-timing 50 us"
    bool pass;
    std::string figures;  // what was found
};

struct BenchReport {
    std::vector<CheckResult> checks;
    bool pass() const;
};

/// Runs the steps against `target`, then checks the downloaded log.
BenchReport run_scenario(const Scenario& scenario, BenchTarget& target, std::ostream& progress);

}  // namespace kinelog::sim
