#include "kinelog/sim/sim_board.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "kinelog/fw/recording_log.hpp"
#include "kinelog/sampling.hpp"

namespace kinelog::sim {

namespace {
// Time from a trigger to the end of its scan (11 conversions of 156 ADC cycles), when
// the DMA has written the last value: ceil(11 * 156 / 21 MHz) = 82 us.
constexpr std::uint64_t kScanDurationUs =
    (std::uint64_t{sampling::kChannelCount} * sampling::kAdcConversionCycles * 1'000'000u +
     sampling::kAdcClockHz - 1) /
    sampling::kAdcClockHz;

// The KL-1 capture's timing (firmware/board/kl1/sync_capture.hpp): latched 60 ns after
// the pin edge, with the microsecond counter's value.
constexpr std::uint64_t kSyncCaptureLatencyNs = 60;
constexpr std::uint64_t kSyncTickNs = 1000;
}  // namespace

SimBoard::SimBoard(VirtualClock& clock, const AdcModel& adc, SimFlash& flash, std::uint64_t seed)
    : clock_(clock), adc_(adc), flash_(flash) {
    std::mt19937_64 rng(seed ^ 0x6B696E656C6F67ull);
    for (auto& b : unique_id_) {
        b = static_cast<std::uint8_t>(rng() & 0xFFu);
    }
}

std::uint64_t SimBoard::block_first_trigger_us(std::uint32_t sequence) const {
    // TIM2's first update event comes one period after the timer is enabled.
    return sampling_start_us_ +
           (std::uint64_t{sequence} * sampling::kOversampling + 1u) * sampling::kScanPeriodUs;
}

std::uint64_t SimBoard::block_ready_us(std::uint32_t sequence) const {
    return block_first_trigger_us(sequence) +
           std::uint64_t{sampling::kOversampling - 1u} * sampling::kScanPeriodUs + kScanDurationUs;
}

void SimBoard::start_sampling() {
    if (sampling_) {
        return;
    }
    sampling_ = true;
    sampling_start_us_ = clock_.now_us();
    next_sequence_ = 0;
    overruns_ = 0;
    ++runs_;
}

void SimBoard::stop_sampling() { sampling_ = false; }

void SimBoard::set_analog_power(bool on) { analog_power_ = on; }

std::uint16_t SimBoard::measure_battery_mv() {
    const double t = double(clock_.now_us()) * 1e-6;
    // The battery pin through the same converter model as the scan's channel 10.
    const std::uint16_t code = adc_.convert(sampling::kBatteryChannel, t);
    return static_cast<std::uint16_t>(
        std::lround(double(code) * sampling::kAdcLsbVolts * sampling::kBatteryDivider * 1000.0));
}

std::uint64_t SimBoard::rtc_elapsed_us() const {
    const std::uint64_t now = clock_.now_us();
    if (crystals_.exact()) {
        return now;
    }
    // Virtual time / HSE rate = reference time; x LSE rate = what the RTC has counted.
    return static_cast<std::uint64_t>(
        std::floor(double(now) / crystals_.hse_rate() * crystals_.lse_rate()));
}

fw::RtcTime SimBoard::rtc_now() const {
    const std::uint64_t now = rtc_elapsed_us();
    return {rtc_offset_s_ + static_cast<std::int64_t>(now / 1'000'000u),
            static_cast<std::uint16_t>((now / 1000u) % 1000u), true};
}

void SimBoard::rtc_set(std::int64_t unix_seconds) {
    rtc_offset_s_ = unix_seconds - static_cast<std::int64_t>(rtc_elapsed_us() / 1'000'000u);
}

void SimBoard::set_crystals(const LoggerCrystals& crystals) { crystals_ = crystals; }

void SimBoard::schedule_sync_reference(std::uint64_t at_reference_ns, bool level) {
    schedule_sync_level(
        static_cast<std::uint64_t>(std::llround(double(at_reference_ns) * crystals_.hse_rate())),
        level);
}

bool SimBoard::pop_button_edge(fw::ButtonEdge& edge) {
    if (edge_queue_.empty()) {
        return false;
    }
    edge = edge_queue_.front();
    edge_queue_.pop_front();
    return true;
}

void SimBoard::set_led(bool on) {
    if (on != led_) {
        led_ = on;
        ++led_changes_;
    }
}

bool SimBoard::usb_vbus_present() const {
    const std::uint64_t now = clock_.now_us();
    return std::any_of(vbus_.begin(), vbus_.end(),
                       [now](const Interval& i) { return now >= i.from_us && now < i.until_us; });
}

void SimBoard::schedule_button_press(std::uint64_t at_us, std::uint32_t hold_ms) {
    // Contact bounce: a few edges 1-3 ms apart at press and at release.
    const std::uint64_t release = at_us + std::uint64_t{hold_ms} * 1000u;
    for (const Edge e :
         {Edge{at_us, true}, Edge{at_us + 800, false}, Edge{at_us + 2100, true},
          Edge{release, false}, Edge{release + 1500, true}, Edge{release + 2600, false}}) {
        scheduled_edges_.push_back(e);
    }
    std::stable_sort(scheduled_edges_.begin(), scheduled_edges_.end(),
                     [](const Edge& a, const Edge& b) { return a.at_us < b.at_us; });
}

void SimBoard::schedule_button_edge(std::uint64_t at_us, bool pressed) {
    const Edge e{at_us, pressed};
    auto at = std::upper_bound(scheduled_edges_.begin(), scheduled_edges_.end(), e,
                               [](const Edge& a, const Edge& b) { return a.at_us < b.at_us; });
    scheduled_edges_.insert(at, e);
}

void SimBoard::schedule_sync_level(std::uint64_t at_ns, bool level) {
    const SyncChange change{at_ns, level};
    auto at = std::upper_bound(
        scheduled_sync_.begin(), scheduled_sync_.end(), change,
        [](const SyncChange& a, const SyncChange& b) { return a.at_ns < b.at_ns; });
    scheduled_sync_.insert(at, change);
}

void SimBoard::drive_sync(bool level) {
    deliver_due_events();  // everything scheduled before now happens first
    capture_sync({clock_.now_us() * kSyncTickNs, level});
    deliver_due_events();
}

void SimBoard::capture_sync(const SyncChange& change) {
    if (change.level == sync_pin_) {
        return;  // no edge: the pin already had this level
    }
    sync_pin_ = change.level;
    if (!powered_) {
        return;  // TIM8 does not run without supply
    }
    const std::uint64_t stamp_us = (change.at_ns + kSyncCaptureLatencyNs) / kSyncTickNs;
    sync_captured_.push_back({change.level, stamp_us});
}

bool SimBoard::pop_sync_edge(fw::SyncEdge& edge) {
    if (sync_queue_.empty()) {
        return false;
    }
    edge = sync_queue_.front();
    sync_queue_.pop_front();
    return true;
}

void SimBoard::schedule_vbus(std::uint64_t from_us, std::uint64_t until_us) {
    vbus_.push_back({from_us, until_us});
}

void SimBoard::deliver_due_events() {
    const std::uint64_t now = clock_.now_us();
    // A pin change is captured once its capture instant has come.
    while (!scheduled_sync_.empty() &&
           (scheduled_sync_.front().at_ns + kSyncCaptureLatencyNs) / kSyncTickNs <= now) {
        const SyncChange c = scheduled_sync_.front();
        scheduled_sync_.pop_front();
        capture_sync(c);
    }
    while (!sync_captured_.empty() && sync_captured_.front().at_us <= now) {
        if (sync_queue_.size() < fw::kSyncEdgeQueueEdges) {
            sync_queue_.push_back(sync_captured_.front());
        } else {
            ++sync_lost_;
        }
        sync_captured_.pop_front();
    }
    while (!scheduled_edges_.empty() && scheduled_edges_.front().at_us <= now) {
        const Edge e = scheduled_edges_.front();
        scheduled_edges_.pop_front();
        // The EXTI queue of the board layer holds 8 edges; more are bounce and dropped.
        if (edge_queue_.size() < 8) {
            edge_queue_.push_back({e.pressed, static_cast<std::uint32_t>(e.at_us / 1000u)});
        }
    }
    while (sampling_ && block_ready_us(next_sequence_) <= now) {
        fw::AdcBlock* slot = queue_.begin_push_from_isr();
        fw::AdcBlock& block = slot != nullptr ? *slot : dropped_;  // filled in full below
        adc_.fill_block(block_first_trigger_us(next_sequence_), block);
        block.sequence = next_sequence_;
        if (slot != nullptr) {
            queue_.commit_push_from_isr();
        } else {
            ++overruns_;
        }
        if (observer_) {
            observer_(block, runs_, slot != nullptr);
        }
        ++next_sequence_;
    }
}

std::uint64_t SimBoard::next_event_us() const {
    std::uint64_t next = fw::RecordingLog::kNever;
    if (sampling_) {
        next = block_ready_us(next_sequence_);
    }
    if (!scheduled_edges_.empty()) {
        next = std::min(next, scheduled_edges_.front().at_us);
    }
    const std::uint64_t now = clock_.now_us();
    for (const Interval& i : vbus_) {
        if (i.from_us > now) {
            next = std::min(next, i.from_us);
        }
        if (i.until_us > now) {
            next = std::min(next, i.until_us);
        }
    }
    if (!scheduled_sync_.empty()) {
        next =
            std::min(next, (scheduled_sync_.front().at_ns + kSyncCaptureLatencyNs) / kSyncTickNs);
    }
    if (!sync_captured_.empty()) {
        next = std::min(next, sync_captured_.front().at_us);
    }
    if (!edge_queue_.empty()) {
        next = now;
    }
    return next;
}

void SimBoard::power_loss() {
    sampling_ = false;
    queue_.clear();
    edge_queue_.clear();
    sync_captured_.clear();
    sync_queue_.clear();
    powered_ = false;
    analog_power_ = false;
    led_ = false;
}

void SimBoard::power_on() {
    reset_cause_ = fw::ResetCause::power_on;
    // SYNC edges while the MCU had no supply were captured by nobody.
    const std::uint64_t now_ns = clock_.now_us() * kSyncTickNs;
    while (!scheduled_sync_.empty() && scheduled_sync_.front().at_ns < now_ns) {
        sync_pin_ = scheduled_sync_.front().level;
        scheduled_sync_.pop_front();
    }
    powered_ = true;
    // Edges while the MCU had no supply were seen by nobody (EXTI is not running).
    const std::uint64_t now = clock_.now_us();
    while (!scheduled_edges_.empty() && scheduled_edges_.front().at_us < now) {
        scheduled_edges_.pop_front();
    }
}

}  // namespace kinelog::sim
