#include "kinelog/sim/bench.hpp"

#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>

#include "kinelog/host/gpio_trigger.hpp"
#include "kinelog/host/input_error.hpp"
#include "kinelog/host/session_dir.hpp"
#include "kinelog/host/session_sync.hpp"
#include "kinelog/sim/simulation.hpp"
#include "kinelog/sim/synthetic_capture.hpp"

namespace kinelog::sim {

namespace {

using host::InputError;

bool parse_number(const std::string& s, double& v) {
    std::istringstream in(s);
    in >> v;
    return in && in.eof() && std::isfinite(v);
}

const char* const kChecks[] = {"sessions", "frames", "end", "sync-edges", "sync-timing"};
const char* const kEndReasons[] = {"button",   "usb",        "battery-low",
                                   "log-full", "power-loss", "error"};

// The edges of a code train as `kinelog trigger` sends it, from `start_s`.
host::SyncEdges code_train(double start_s, double rate_hz, double duration_s, std::uint32_t first) {
    host::TriggerOptions o;
    o.rate_hz = rate_hz;
    o.duration_s = duration_s;
    const std::uint32_t pulses = host::trigger_pulse_count(o);
    host::SyncEdges e;
    e.period_s = 1.0 / rate_hz;
    for (std::uint32_t k = 0; k < pulses; ++k) {
        const double t = start_s + e.period_s * k;
        e.edges.push_back({t, true});
        e.edges.push_back({t + sync::pulse_width_s(first + k, e.period_s), false});
    }
    return e;
}

class SimulatedBench final : public BenchTarget {
  public:
    explicit SimulatedBench(std::uint64_t seed) : seed_(seed) {}

    void reset() override {
        PowerCut cut;
        cut.kind = CutKind::at_time;
        cut.at_us = us(now_s_);
        cut.off_ms = 50;
        cuts_.push_back(cut);
        now_s_ += 0.05 + kBootS;
    }
    void wait(double seconds) override { now_s_ += seconds; }
    void press(double hold_s) override {
        presses_.push_back({us(now_s_), static_cast<std::uint32_t>(std::lround(hold_s * 1e3))});
        now_s_ += hold_s;
    }
    host::SyncEdges sync(double rate_hz, double duration_s, std::uint32_t first) override {
        // As the trigger does: the first pulse 0.1 s after the call (and 0.4 us more, so
        // the edges fall between the capture's microsecond ticks, as real ones do).
        host::SyncEdges e = code_train(now_s_ + 0.1 + 0.4e-6, rate_hz, duration_s, first);
        for (const sync::Edge& edge : e.edges)
            levels_.push_back(
                {static_cast<std::uint64_t>(std::llround(edge.time_s * 1e9)), edge.active});
        now_s_ = e.edges[e.edges.size() - 2].time_s + e.period_s;  // the last pulse's period over
        e.metadata.set("source", "kinelog-sim bench (simulated logger)");
        e.metadata.set("clock", "virtual time, s");
        return e;
    }
    host::DecodedLog download() override {
        const double span = std::max(now_s_, 1.0);
        const host::Capture capture = synthetic_capture(std::min(span + 1.0, 120.0), seed_);
        SimulationConfig config;
        config.seed = seed_;
        config.chip = small_w25q(1u << 22);
        config.duration_us = us(now_s_);
        config.loop_capture = true;
        config.cuts = cuts_;
        Simulation simulation(capture, config);  // the application as built, its own flash log
        for (const Press& p : presses_)
            simulation.board().schedule_button_press(p.at_us, p.hold_ms);
        for (const auto& [at_ns, level] : levels_)
            simulation.board().schedule_sync_level(at_ns, level);
        simulation.run();
        return host::decode_log(simulation.chip().contents());
    }

  private:
    static constexpr double kBootS = 0.05;
    static std::uint64_t us(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e6)); }
    struct Press {
        std::uint64_t at_us;
        std::uint32_t hold_ms;
    };
    std::uint64_t seed_;
    double now_s_ = 0.5;  // after the first boot
    std::vector<PowerCut> cuts_;
    std::vector<Press> presses_;
    std::vector<std::pair<std::uint64_t, bool>> levels_;
};

double monotonic_s() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void sleep_s(double s) {
    const double until = monotonic_s() + s;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(std::floor(until));
    ts.tv_nsec = static_cast<long>((until - std::floor(until)) * 1e9);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
}

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'')
            out += "'\\''";
        else
            out += c;
    }
    return out + "'";
}

class RealBench final : public BenchTarget {
  public:
    explicit RealBench(RealBenchConfig c) : c_(std::move(c)) {}
    bool real() const override { return true; }

    // NRST and the button are active low with pull-ups on the KL-1: driven open-drain.
    void reset() override {
        host::pulse_gpio_line(c_.chip, c_.reset_line, true, 0.05, "kinelog-bench");
        sleep_s(0.5);  // start-up, flash identification, log recovery
    }
    void wait(double seconds) override { sleep_s(seconds); }
    void press(double hold_s) override {
        host::pulse_gpio_line(c_.chip, c_.button_line, true, hold_s, "kinelog-bench");
    }
    host::SyncEdges sync(double rate_hz, double duration_s, std::uint32_t first) override {
        host::TriggerOptions o;
        o.chip = c_.chip;
        o.line = c_.sync_line;
        o.rate_hz = rate_hz;
        o.duration_s = duration_s;
        o.active_low = c_.sync_active_low;
        o.first_index = first;
        o.consumer = "kinelog-bench";
        return host::send_sync_train(o);
    }
    host::DecodedLog download() override {
        // VBUS switched on: the logger stops recording and enumerates; its sessions
        // come over USB through the same verb a user runs, one session directory each.
        host::OutputLine vbus(c_.chip, c_.vbus_line, false, "kinelog-bench");
        vbus.set(true);
        sleep_s(c_.usb_settle_s);
        const std::filesystem::path into = std::filesystem::path(c_.work_dir) / "bench-download";
        std::error_code ec;
        std::filesystem::remove_all(into, ec);  // a previous run's sessions are not this log's
        const std::string command =
            shell_quote(c_.kinelog) + " download -q -o " + shell_quote(into.string());
        const int rc = std::system(command.c_str());
        vbus.set(false);
        if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0)
            throw InputError("download failed: `" + command + "` exited with status " +
                             std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1));
        // The log as its sessions, oldest first (session ids grow with the log).
        host::DecodedLog log;
        for (const auto& e : std::filesystem::directory_iterator(into, ec))
            if (host::is_session_directory(e.path()))
                log.sessions.push_back(host::SessionDirectory(e.path()).decode());
        std::sort(log.sessions.begin(), log.sessions.end(),
                  [](const host::DecodedSession& a, const host::DecodedSession& b) {
                      return a.id < b.id;
                  });
        return log;
    }

  private:
    RealBenchConfig c_;
};

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

CheckResult check(const BenchStep& s, const host::DecodedLog& log,
                  const host::SyncEdges* last_train, bool real_bench) {
    CheckResult r{s.line, s.check, false, {}};
    const host::DecodedSession* newest = log.sessions.empty() ? nullptr : &log.sessions.back();
    if (s.check == "sessions") {
        r.what += " " + fixed(s.a, 0);
        r.pass = log.sessions.size() == std::size_t(s.a);
        r.figures = std::to_string(log.sessions.size()) + " sessions";
        return r;
    }
    if (newest == nullptr) {
        r.figures = "no session in the log";
        return r;
    }
    const std::string id = "session " + std::to_string(newest->id) + ": ";
    if (s.check == "frames") {
        r.what += " " + fixed(s.a, 0);
        r.pass = newest->frames.size() >= std::size_t(s.a);
        r.figures = id + std::to_string(newest->frames.size()) + " frames";
    } else if (s.check == "end") {
        r.what += " " + s.text;
        const std::string got =
            newest->have_end ? logfmt::to_string(static_cast<logfmt::EndReason>(newest->end.reason))
                             : "none (no end record)";
        r.pass = got == s.text;
        r.figures = id + "end " + got;
    } else if (s.check == "sync-edges") {
        r.what += " " + fixed(s.a, 0);
        const std::size_t n = host::sync_event_count(*newest);
        r.pass = n == std::size_t(s.a);
        r.figures = id + std::to_string(n) + " SYNC edges";
    } else if (s.check == "sync-timing") {
        const double tolerance_us = real_bench ? s.b : s.a;
        r.what += " " + fixed(tolerance_us, 1) + " us";
        if (last_train == nullptr) {
            r.figures = "no sync train was sent";
            return r;
        }
        try {
            host::SessionSyncOptions o;
            o.period_s = last_train->period_s;
            const host::SyncEdges logged = host::session_sync_edges(*newest, o, "the download");
            host::AlignOptions ao;
            ao.min_shared = std::max<std::size_t>(3, last_train->edges.size() / 2);
            ao.max_residual_periods = 1.0;  // judged here against the tolerance instead
            const host::SyncAlignment a =
                host::align_sync(logged, *last_train, ao, "session", "sent");
            r.pass = a.residual_max_s * 1e6 <= tolerance_us &&
                     a.shared_pulses == last_train->edges.size() / 2;
            r.figures = id + std::to_string(a.shared_pulses) + " of " +
                        std::to_string(last_train->edges.size() / 2) +
                        " pulses shared, residual max " + fixed(a.residual_max_s * 1e6, 2) +
                        " us, rms " + fixed(a.residual_rms_s * 1e6, 2) + " us, offset " +
                        fixed(a.offset_s, 6) + " s, drift " + fixed(a.drift_ppm, 3) + " ppm";
        } catch (const InputError& e) {
            r.figures = id + e.what();
        }
    }
    return r;
}

}  // namespace

Scenario parse_scenario(std::istream& in, const std::string& name) {
    Scenario sc;
    sc.name = name;
    std::string line;
    std::size_t line_no = 0;
    bool downloaded = false;
    while (std::getline(in, line)) {
        ++line_no;
        if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
        std::istringstream words(line);
        std::vector<std::string> w;
        for (std::string x; words >> x;) w.push_back(x);
        if (w.empty()) continue;
        const std::size_t column = line.find(w[0]) + 1;
        auto fail = [&](const std::string& what) -> void {
            throw InputError(name, line_no, column, what);
        };
        auto number = [&](std::size_t i, const char* what, double min, double max) {
            double v = 0;
            if (i >= w.size()) fail("'" + w[0] + "' needs " + what);
            if (!parse_number(w[i], v)) fail("'" + w[i] + "' is not a number (" + what + ")");
            if (v < min || v > max)
                fail(std::string(what) + " " + w[i] + " is out of range [" + fixed(min, 3) + ", " +
                     fixed(max, 0) + "]");
            return v;
        };
        auto arity = [&](std::size_t lo, std::size_t hi) {
            if (w.size() < lo + 1 || w.size() > hi + 1)
                fail("'" + w[0] + "' takes " +
                     (lo == hi ? std::to_string(lo)
                               : std::to_string(lo) + " to " + std::to_string(hi)) +
                     " arguments, got " + std::to_string(w.size() - 1));
        };
        BenchStep st;
        st.line = line_no;
        if (w[0] == "expect") {
            if (!downloaded) fail("'expect' before 'download': there is nothing to check yet");
            if (w.size() < 2)
                fail("'expect' needs a check: sessions, frames, end, sync-edges, sync-timing");
            st.action = BenchAction::expect;
            st.check = w[1];
            if (std::find(std::begin(kChecks), std::end(kChecks), st.check) == std::end(kChecks))
                fail("unknown check '" + st.check +
                     "' (sessions, frames, end, sync-edges, sync-timing)");
            if (st.check == "sync-timing") {
                if (w.size() != 3 && w.size() != 4)
                    fail("'expect sync-timing' takes one or two values");
            } else if (w.size() != 3) {
                fail("'expect " + st.check + "' takes one value");
            }
            if (st.check == "end") {
                st.text = w[2];
                if (std::find(std::begin(kEndReasons), std::end(kEndReasons), st.text) ==
                    std::end(kEndReasons))
                    fail("unknown end reason '" + st.text +
                         "' (button, usb, battery-low, log-full, power-loss, error)");
            } else if (st.check == "sync-timing") {
                st.a = number(2, "tolerance in us", 0.001, 1e6);
                // An optional second tolerance for the real bench, whose sent edges carry the
                // sending host's scheduling latency (docs/bench.md).
                st.b = w.size() == 4 ? number(3, "real-bench tolerance in us", 0.001, 1e6) : st.a;
            } else {
                st.a = number(2, "count", 0, 1e9);
                if (std::fabs(st.a - std::floor(st.a)) > 0.0)
                    fail("count '" + w[2] + "' is not a whole number");
            }
            sc.steps.push_back(st);
            continue;
        }
        if (downloaded) fail("'" + w[0] + "' after 'download': only 'expect' lines may follow it");
        if (w[0] == "reset") {
            arity(0, 0);
            st.action = BenchAction::reset;
        } else if (w[0] == "wait") {
            arity(1, 1);
            st.action = BenchAction::wait;
            st.a = number(1, "seconds", 0.0, 86400.0);
        } else if (w[0] == "press") {
            arity(0, 1);
            st.action = BenchAction::press;
            st.a = w.size() > 1 ? number(1, "hold seconds", 0.05, 60.0) : 0.2;
        } else if (w[0] == "sync") {
            arity(2, 3);
            st.action = BenchAction::sync;
            st.a = number(1, "rate in Hz", 0.01, 50.0);
            st.b = number(2, "duration in s", 0.1, 86400.0);
            if (w.size() > 3)
                st.first_index =
                    static_cast<std::uint32_t>(number(3, "first index", 0, sync::kCodeLength - 1));
            host::TriggerOptions o;
            o.rate_hz = st.a;
            o.duration_s = st.b;
            try {
                (void)host::trigger_pulse_count(o);
            } catch (const InputError& e) {
                fail(std::string("sync: ") + e.what());
            }
        } else if (w[0] == "download") {
            arity(0, 0);
            st.action = BenchAction::download;
            downloaded = true;
        } else {
            fail("unknown step '" + w[0] + "' (reset, wait, press, sync, download, expect)");
        }
        sc.steps.push_back(st);
    }
    if (!downloaded)
        throw InputError(name, line_no, 0, "no 'download' step: nothing would be checked");
    return sc;
}

Scenario read_scenario(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, 0, 0, "cannot open the scenario file");
    return parse_scenario(in, path);
}

std::unique_ptr<BenchTarget> make_simulated_bench(std::uint64_t seed) {
    return std::make_unique<SimulatedBench>(seed);
}

std::unique_ptr<BenchTarget> make_real_bench(const RealBenchConfig& config) {
    return std::make_unique<RealBench>(config);
}

bool BenchReport::pass() const {
    return !checks.empty() &&
           std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.pass; });
}

BenchReport run_scenario(const Scenario& scenario, BenchTarget& target, std::ostream& progress) {
    BenchReport report;
    host::DecodedLog log;
    std::optional<host::SyncEdges> last_train;
    for (const BenchStep& s : scenario.steps) {
        switch (s.action) {
            case BenchAction::reset:
                progress << scenario.name << ":" << s.line << ": reset\n";
                target.reset();
                break;
            case BenchAction::wait:
                target.wait(s.a);
                break;
            case BenchAction::press:
                progress << scenario.name << ":" << s.line << ": press " << s.a << " s\n";
                target.press(s.a);
                break;
            case BenchAction::sync:
                progress << scenario.name << ":" << s.line << ": sync " << s.a << " Hz for " << s.b
                         << " s\n";
                last_train = target.sync(s.a, s.b, s.first_index);
                break;
            case BenchAction::download:
                progress << scenario.name << ":" << s.line << ": download\n";
                log = target.download();
                break;
            case BenchAction::expect:
                report.checks.push_back(
                    check(s, log, last_train ? &*last_train : nullptr, target.real()));
                break;
        }
    }
    return report;
}

}  // namespace kinelog::sim
