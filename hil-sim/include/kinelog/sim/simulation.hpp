// One simulated logger over virtual time: the NOR chip, the simulated board, and the
// firmware application (fw::Application: log writer + recorder, the same object the
// logger image runs) that is rebuilt from nothing at every boot, as the MCU's RAM is. Runs the main
// loop event by event, so hours of recording take seconds; injects power cuts at given instants or
// at instants chosen from a seed among page programs, sector erases, session starts and stops.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "kinelog/fw/application.hpp"
#include "kinelog/fw/logger_services.hpp"
#include "kinelog/fw/recorder.hpp"
#include "kinelog/fw/recording_log.hpp"
#include "kinelog/host/capture_csv.hpp"
#include "kinelog/sim/adc_model.hpp"
#include "kinelog/sim/nor_flash.hpp"
#include "kinelog/sim/sim_board.hpp"
#include "kinelog/sim/sim_flash.hpp"

namespace kinelog::sim {

/// Where a power cut falls.
enum class CutKind : std::uint8_t {
    at_time,        // at `at_us` exactly
    program,        // inside the first page program starting at or after `at_us`
    erase,          // inside the first sector erase starting at or after `at_us`
    session_start,  // within 50 ms after the first session start at or after `at_us`
    session_stop,   // within 5 ms after the first stop begun at or after `at_us`
};
// Aimed cuts press the button themselves at `at_us` to make their moment come: program
// and erase cuts start a recording if none runs, start cuts start one (stopping a
// running one first), stop cuts stop one (starting one first if needed). A trigger
// that has not come by at_us + window_us becomes a cut at that instant.
const char* to_string(CutKind kind);

struct PowerCut {
    CutKind kind = CutKind::at_time;
    std::uint64_t at_us = 0;
    double fraction = 0.5;       // where inside the operation / window (0..1)
    std::uint32_t off_ms = 100;  // supply off for this long, then reboot
    /// A trigger that has not come by at_us + window_us falls back to a cut at that
    /// instant, so a rare trigger never holds back the cuts after it. 0: no limit.
    std::uint64_t window_us = 0;
};

/// What happened at a cut (for the torture report).
struct CutRecord {
    PowerCut cut;
    std::uint64_t happened_us = 0;
    NorFlashChip::OpKind op = NorFlashChip::OpKind::none;  // operation cut in flight
    fw::RecorderState state = fw::RecorderState::idle;
    bool sampling = false;           // the ADC was running at the cut
    std::uint32_t sampling_run = 0;  // the board's start_sampling() count at the cut
    bool hit = false;                // false if the trigger never came before the end of the run
    bool fallback = false;           // the trigger did not come in its window: cut at its end
};

/// Builds a stand-in for the application's flash log (tests that watch the seam between
/// recorder and log); an empty factory runs the application as built, over its own
/// flash log.
using LogFactory = std::function<std::unique_ptr<fw::RecordingLog>(fw::Board& board)>;

struct SimulationConfig {
    NorChipType chip = w25q128jv();
    NorTiming timing = NorTiming::typical;
    std::uint64_t seed = 1;
    fw::SessionConfig session{};
    double capture_start_s = 0.0;  // virtual time of the capture's first sample
    bool loop_capture = false;
    std::uint64_t duration_us = 0;  // virtual time to simulate
    std::vector<std::uint64_t> button_presses_us;
    std::vector<PowerCut> cuts;  // any order
    /// The logger's crystals (crystal.hpp): virtual time is the HSE's; the capture, the
    /// battery curve and SYNC changes scheduled with SimBoard::schedule_sync_reference()
    /// are on the reference clock. Default: exact.
    LoggerCrystals crystals{};
    /// Cell voltage over reference time (default a steady 3.9 V).
    std::function<double(double t_s)> battery;
    /// The USB device controller the logger's USB stack runs on (the device-controller
    /// model of a simulated bus); null: no USB. It outlives the simulation.
    fw::usb::Controller* usb_controller = nullptr;
    /// SPI2's clock for the flash's reads (Hz): each read then takes its bus time, during
    /// which the main loop is stalled (sim_flash.hpp). 0: reads take no time.
    std::uint32_t read_clock_hz = 0;
};

/// Random cuts spread over programs, erases, session starts and stops and arbitrary
/// instants, `count` of them, the i-th in the i-th of `count` equal slices of the run.
std::vector<PowerCut> random_cuts(std::uint32_t count, std::uint64_t duration_us,
                                  std::uint64_t seed);

struct SimulationStats {
    std::uint64_t main_loop_iterations = 0;
    std::uint32_t boots = 0;
    std::uint32_t sessions_started = 0;
    std::uint32_t sessions_ended = 0;
    std::uint64_t frames_logged = 0;
    std::uint32_t faults = 0;
};

class Simulation {
  public:
    Simulation(const host::Capture& capture, SimulationConfig config, LogFactory make_log = {});
    ~Simulation();

    /// Loads an existing flash image instead of an erased chip.
    void load_image(const std::string& path);
    void save_image(const std::string& path);

    /// Boots and runs to config.duration_us (power cuts and reboots included).
    void run();

    /// Stepwise, for a simulation driven from outside (the USB bus in real time): boot
    /// once, then run main-loop iterations until virtual time reaches `end_us`, always
    /// at least one (so work that arrived without an event, USB traffic, is done).
    void start();
    void run_until(std::uint64_t end_us);
    /// The virtual time until which the main loop is still inside the flash reads of its
    /// last pass (with SimulationConfig::read_clock_hz); run_until makes no pass before.
    std::uint64_t busy_until_us() const { return cpu_busy_until_us_; }

    /// Called at every main-loop iteration before the board delivers its due events:
    /// the place to feed inputs from outside (button, SYNC) into the board's schedules.
    using StepHook = std::function<void(Simulation& simulation)>;
    void set_step_hook(StepHook hook) { step_hook_ = std::move(hook); }

    NorFlashChip& chip() { return chip_; }
    SimFlash& flash() { return flash_; }
    SimBoard& board() { return *board_; }
    VirtualClock& clock() { return clock_; }
    const std::vector<CutRecord>& cuts() const { return cut_records_; }
    const SimulationStats& stats() const { return stats_; }
    fw::Recorder* recorder() { return app_ ? &app_->recorder() : nullptr; }
    fw::Application* application() { return app_.get(); }
    /// The logger's USB side (null without a controller, or before the first boot).
    fw::LoggerUsb* usb() { return app_ ? app_->usb() : nullptr; }
    void set_block_observer(SimBoard::BlockObserver observer);

  private:
    void boot();
    void finish();
    void power_cut(const PowerCut& cut);
    void arm_next_cut();
    std::uint64_t pending_cut_time();

    SimulationConfig config_;
    LogFactory make_log_;
    VirtualClock clock_;
    AdcModel adc_;
    NorFlashChip chip_;
    SimFlash flash_;
    std::unique_ptr<SimBoard> board_;
    std::unique_ptr<fw::RecordingLog> log_;  // the factory's stand-in, if any
    std::unique_ptr<fw::Application> app_;
    StepHook step_hook_;
    bool started_ = false;
    std::uint32_t idle_spins_ = 0;
    std::uint64_t cpu_busy_until_us_ = 0;
    std::vector<PowerCut> cuts_;  // sorted by at_us, not yet happened
    std::size_t next_cut_ = 0;
    std::optional<std::uint64_t> armed_cut_us_;
    bool armed_fallback_ = false;
    bool provoked_ = false;
    std::uint64_t next_cut_wakeup_us_ =
        ~std::uint64_t{0};  // the current start/stop cut has pressed the button
    std::uint32_t seen_starts_ = 0;
    fw::RecorderState last_state_ = fw::RecorderState::idle;
    std::uint64_t last_op_start_us_ = ~std::uint64_t{0};
    std::vector<CutRecord> cut_records_;
    SimulationStats stats_{};
};

}  // namespace kinelog::sim
