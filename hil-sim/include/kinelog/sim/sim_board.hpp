// The simulated KL-1 board: the firmware's Board interface in virtual time. The ADC
// path behaves like TIM2 + ADC1 scan + DMA2 double buffer: from start_sampling() a scan
// is triggered every sampling::kScanPeriodUs, and when kOversampling scans are complete
// (the DMA half/full-transfer instant) the block is pushed into the SPSC queue exactly
// as the ISR does, dropped and counted when the queue is full. Button edges (with
// contact bounce), VBUS and the battery follow schedules set by the simulation. The SYNC
// input behaves like the KL-1's TIM8 capture (firmware/board/kl1/sync_capture.hpp): an
// edge at virtual time t (nanoseconds) is captured kSyncCaptureLatencyNs later and dated
// with the microsecond tick the capture falls in, floor((t + latency) / 1 us), so the
// stamp lies within (-1 us, +60 ns] of the pin edge; the "interrupt" delivers it at that
// microsecond into a queue of fw::kSyncEdgeQueueEdges, overflow counted. Edges come from
// a schedule or live (drive_sync(), e.g. an emulated GPIO line).
//
// Virtual time is the logger's own clock, the HSE crystal's (crystal.hpp): the sample
// trigger, the time base and the SYNC capture count it. set_crystals() relates it to the
// reference time of the world outside: schedule_sync_reference() takes a SYNC change on the
// reference clock, and the RTC runs on the LSE, at its own rate against the reference.
//
// The board does not advance time itself: wait_for_event() returns at once, and the
// simulation loop (simulation.hpp) moves the clock to next_event_us().
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "kinelog/fw/board.hpp"
#include "kinelog/sim/adc_model.hpp"
#include "kinelog/sim/crystal.hpp"
#include "kinelog/sim/sim_flash.hpp"
#include "kinelog/sim/virtual_clock.hpp"

namespace kinelog::sim {

class SimBoard final : public fw::Board {
  public:
    /// Called for every block the "DMA" completes while sampling (also those the queue
    /// then drops), with the number of the sampling run (start_sampling() calls).
    using BlockObserver =
        std::function<void(const fw::AdcBlock& block, std::uint32_t run, bool queued)>;

    SimBoard(VirtualClock& clock, const AdcModel& adc, SimFlash& flash, std::uint64_t seed);

    // --- fw::Board -------------------------------------------------------------------
    std::uint64_t now_us() const override { return clock_.now_us(); }
    void wait_for_event() override {}
    void start_sampling() override;
    void stop_sampling() override;
    fw::AdcBlockQueue& adc_blocks() override { return queue_; }
    std::uint32_t adc_overruns() const override { return overruns_; }
    void set_analog_power(bool on) override;
    std::uint16_t measure_battery_mv() override;
    fw::Flash& flash() override { return flash_; }
    fw::RtcTime rtc_now() const override;
    void rtc_set(std::int64_t unix_seconds) override;
    bool pop_button_edge(fw::ButtonEdge& edge) override;
    void set_led(bool on) override;
    bool usb_vbus_present() const override;
    bool pop_sync_edge(fw::SyncEdge& edge) override;
    std::uint32_t sync_edges_lost() const override { return sync_lost_; }
    fw::UniqueId unique_id() const override { return unique_id_; }
    fw::ResetCause reset_cause() const override { return reset_cause_; }
    void kick_watchdog() override { ++watchdog_kicks_; }

    // --- simulation ------------------------------------------------------------------
    /// A press of `hold_ms` starting at `at_us`, with a few bounce edges at both ends.
    void schedule_button_press(std::uint64_t at_us, std::uint32_t hold_ms = 200);
    /// One clean edge of the button node at `at_us` (pressed: pulled low), as a GPIO
    /// line driving the node gives it (no bounce). Edges in the past are taken as now.
    void schedule_button_edge(std::uint64_t at_us, bool pressed);
    /// The SYNC pin goes to `level` at virtual time `at_ns` (a level equal to the pin's
    /// level then is no edge). Any order; edges in the past are taken as now.
    void schedule_sync_level(std::uint64_t at_ns, bool level);
    /// The SYNC pin goes to `level` at `at_reference_ns` on the reference clock: at virtual
    /// time at_reference_ns x the HSE's rate (set_crystals()).
    void schedule_sync_reference(std::uint64_t at_reference_ns, bool level);
    /// The crystals' errors against the reference clock (default: both exact). Set before
    /// the run: the SYNC schedule of schedule_sync_reference() and the RTC follow them.
    void set_crystals(const LoggerCrystals& crystals);
    /// Live input: the SYNC pin goes to `level` now.
    void drive_sync(bool level);
    bool sync_level() const { return sync_pin_; }
    /// VBUS present from `from_us` to `until_us`.
    void schedule_vbus(std::uint64_t from_us, std::uint64_t until_us);
    /// Delivers every "interrupt" due by now: completed ADC blocks, button edges.
    void deliver_due_events();
    /// The next instant at which an interrupt happens (ADC block, button edge), or
    /// fw::RecordingLog::kNever.
    std::uint64_t next_event_us() const;
    /// Supply lost: sampling, queues, LED and analog power die with the MCU.
    void power_loss();
    /// Supply back (a reset with cause power_on).
    void power_on();
    void set_block_observer(BlockObserver observer) { observer_ = std::move(observer); }
    /// The MCU's unique id (and so the USB serial number) this board reports.
    void set_unique_id(const fw::UniqueId& id) { unique_id_ = id; }

    bool led() const { return led_; }
    std::uint64_t led_changes() const { return led_changes_; }
    bool analog_power() const { return analog_power_; }
    bool sampling() const { return sampling_; }
    std::uint32_t sampling_runs() const { return runs_; }
    std::uint64_t watchdog_kicks() const { return watchdog_kicks_; }

  private:
    std::uint64_t block_ready_us(std::uint32_t sequence) const;
    std::uint64_t block_first_trigger_us(std::uint32_t sequence) const;
    /// Microseconds the RTC (LSE) has counted since virtual time 0.
    std::uint64_t rtc_elapsed_us() const;

    VirtualClock& clock_;
    const AdcModel& adc_;
    SimFlash& flash_;
    fw::AdcBlockQueue queue_;
    fw::AdcBlock dropped_{};  // where a block the full queue refuses is converted
    bool sampling_ = false;
    std::uint64_t sampling_start_us_ = 0;
    std::uint32_t next_sequence_ = 0;
    std::uint32_t overruns_ = 0;
    std::uint32_t runs_ = 0;
    bool analog_power_ = false;
    bool led_ = false;
    std::uint64_t led_changes_ = 0;
    std::int64_t rtc_offset_s_ = 1'767'225'600;  // 2026-01-01T00:00:00Z at virtual time 0
    LoggerCrystals crystals_{};
    struct Edge {
        std::uint64_t at_us;
        bool pressed;
    };
    std::deque<Edge> scheduled_edges_;       // future, sorted
    std::deque<fw::ButtonEdge> edge_queue_;  // delivered, not yet read (the EXTI queue)
    struct SyncChange {
        std::uint64_t at_ns;
        bool level;
    };
    void capture_sync(const SyncChange& change);
    std::deque<SyncChange> scheduled_sync_;   // future pin changes, sorted
    bool sync_pin_ = false;                   // level after the last scheduled change
    std::deque<fw::SyncEdge> sync_captured_;  // captured, interrupt not yet delivered
    std::deque<fw::SyncEdge> sync_queue_;     // delivered, not yet read (the board's queue)
    std::uint32_t sync_lost_ = 0;
    bool powered_ = true;
    struct Interval {
        std::uint64_t from_us;
        std::uint64_t until_us;
    };
    std::vector<Interval> vbus_;
    fw::UniqueId unique_id_{};
    fw::ResetCause reset_cause_ = fw::ResetCause::power_on;
    std::uint64_t watchdog_kicks_ = 0;
    BlockObserver observer_;
};

}  // namespace kinelog::sim
