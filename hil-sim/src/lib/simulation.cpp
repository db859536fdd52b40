#include "kinelog/sim/simulation.hpp"

#include <algorithm>
#include <random>

namespace kinelog::sim {

const char* to_string(CutKind kind) {
    switch (kind) {
        case CutKind::at_time:
            return "instant";
        case CutKind::program:
            return "program";
        case CutKind::erase:
            return "erase";
        case CutKind::session_start:
            return "session-start";
        case CutKind::session_stop:
            return "session-stop";
    }
    return "?";
}

std::vector<PowerCut> random_cuts(std::uint32_t count, std::uint64_t duration_us,
                                  std::uint64_t seed) {
    std::vector<PowerCut> cuts;
    if (count == 0 || duration_us == 0) {
        return cuts;
    }
    std::mt19937_64 rng(seed);
    const std::uint64_t slice = duration_us / count;
    std::uniform_int_distribution<int> kind(0, 9);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::uint32_t i = 0; i < count; ++i) {
        PowerCut c;
        // Programs are the most frequent operation, erases the longest; starts and
        // stops are rare, so each gets its share by aiming at them explicitly.
        const int k = kind(rng);
        c.kind = k < 3   ? CutKind::at_time
                 : k < 6 ? CutKind::program
                 : k < 8 ? CutKind::erase
                 : k < 9 ? CutKind::session_start
                         : CutKind::session_stop;
        c.at_us =
            std::uint64_t{i} * slice + static_cast<std::uint64_t>(unit(rng) * double(slice) * 0.5);
        c.fraction = unit(rng);
        c.off_ms = 10 + static_cast<std::uint32_t>(unit(rng) * 500.0);
        c.window_us = slice / 2;
        cuts.push_back(c);
    }
    return cuts;
}

Simulation::Simulation(const host::Capture& capture, SimulationConfig config, LogFactory make_log)
    : config_(std::move(config)),
      make_log_(std::move(make_log)),
      adc_(capture, config_.capture_start_s, config_.loop_capture),
      chip_(config_.chip, clock_, config_.timing, config_.seed),
      flash_(chip_, clock_) {
    flash_.set_read_clock_hz(config_.read_clock_hz);
    if (config_.battery) {
        adc_.set_battery(config_.battery);
    }
    adc_.set_clock_rate(config_.crystals.hse_rate());
    board_ = std::make_unique<SimBoard>(clock_, adc_, flash_, config_.seed);
    board_->set_crystals(config_.crystals);
    for (std::uint64_t t : config_.button_presses_us) {
        board_->schedule_button_press(t);
    }
    cuts_ = config_.cuts;
    std::stable_sort(cuts_.begin(), cuts_.end(),
                     [](const PowerCut& a, const PowerCut& b) { return a.at_us < b.at_us; });
}

Simulation::~Simulation() = default;

void Simulation::load_image(const std::string& path) { chip_.load_image(path); }
void Simulation::save_image(const std::string& path) { chip_.save_image(path); }

void Simulation::set_block_observer(SimBoard::BlockObserver observer) {
    board_->set_block_observer(std::move(observer));
}

void Simulation::boot() {
    ++stats_.boots;
    app_.reset();
    log_.reset();
    if (make_log_) {
        log_ = make_log_(*board_);
        app_ = std::make_unique<fw::Application>(*board_, *log_, config_.session);
    } else {
        app_ = std::make_unique<fw::Application>(*board_, config_.session);
    }
    if (config_.usb_controller != nullptr) {
        app_->attach_usb(*config_.usb_controller);
    }
    const std::uint64_t reads_before = flash_.reads();
    app_->boot();
    if (flash_.reads() != reads_before) cpu_busy_until_us_ = clock_.now_us();  // recovery's reads
    seen_starts_ = 0;
    last_state_ = app_->recorder().state();
    if (app_->recorder().state() == fw::RecorderState::fault) {
        ++stats_.faults;
    }
}

void Simulation::power_cut(const PowerCut& cut) {
    CutRecord record;
    record.cut = cut;
    record.happened_us = clock_.now_us();
    record.op = chip_.current_op().kind;
    chip_.update();
    record.op = chip_.current_op().kind;
    record.state = app_ ? app_->recorder().state() : fw::RecorderState::idle;
    record.sampling = board_->sampling();
    record.sampling_run = board_->sampling_runs();
    record.hit = true;
    cut_records_.push_back(record);
    if (app_) {
        stats_.sessions_started += app_->recorder().stats().sessions_started;
        stats_.sessions_ended += app_->recorder().stats().sessions_ended;
        stats_.frames_logged += app_->recorder().stats().frames_logged;
    }
    chip_.cut_power();
    board_->power_loss();
    app_.reset();  // RAM is gone
    log_.reset();
    clock_.advance_by(std::uint64_t{cut.off_ms} * 1000u);
    chip_.power_on();
    board_->power_on();
    boot();
}

// Decides, after each main-loop iteration, whether the next cut's trigger has come and
// at which instant it falls; returns that instant or kNever.
std::uint64_t Simulation::pending_cut_time() {
    next_cut_wakeup_us_ = fw::RecordingLog::kNever;
    if (armed_cut_us_) {
        return *armed_cut_us_;
    }
    if (next_cut_ >= cuts_.size()) {
        return fw::RecordingLog::kNever;
    }
    const std::uint64_t now = clock_.now_us();
    if (next_cut_ >= cuts_.size()) {
        return fw::RecordingLog::kNever;
    }
    const PowerCut& cut = cuts_[next_cut_];
    if (cut.kind != CutKind::at_time && cut.window_us != 0 && now >= cut.at_us + cut.window_us) {
        armed_cut_us_ = now;
        armed_fallback_ = true;
        return now;
    }
    // Aimed cuts make their moment happen: programs and erases need a recording, a
    // start needs one to begin, a stop one to end; the button is pressed for that.
    if (!provoked_ && cut.kind != CutKind::at_time && now >= cut.at_us && app_) {
        provoked_ = true;
        const bool recording = app_->recorder().state() == fw::RecorderState::recording;
        switch (cut.kind) {
            case CutKind::program:
            case CutKind::erase:
                if (!recording) {
                    board_->schedule_button_press(now);
                }
                break;
            case CutKind::session_start:
                board_->schedule_button_press(now);  // start (or stop, then start in 1 s)
                if (recording) {
                    board_->schedule_button_press(now + 1'000'000u);
                }
                break;
            case CutKind::session_stop:
                board_->schedule_button_press(now);  // stop (or start, then stop in 1 s)
                if (!recording) {
                    board_->schedule_button_press(now + 1'000'000u);
                }
                break;
            case CutKind::at_time:
                break;
        }
    }
    switch (cut.kind) {
        case CutKind::at_time:
            armed_cut_us_ = cut.at_us;
            break;
        case CutKind::program:
        case CutKind::erase: {
            const auto want = cut.kind == CutKind::program ? NorFlashChip::OpKind::program
                                                           : NorFlashChip::OpKind::erase;
            const NorFlashChip::Op& op = chip_.current_op();
            if (op.kind == want && op.start_us >= cut.at_us && op.start_us != last_op_start_us_) {
                const auto length = static_cast<double>(op.end_us - op.start_us);
                armed_cut_us_ =
                    std::max(now, op.start_us + static_cast<std::uint64_t>(cut.fraction * length));
                if (*armed_cut_us_ >= op.end_us) {
                    armed_cut_us_ = op.end_us - 1;
                }
            }
            last_op_start_us_ =
                op.kind == NorFlashChip::OpKind::none ? last_op_start_us_ : op.start_us;
            break;
        }
        case CutKind::session_start:
            if (now >= cut.at_us && app_ &&
                app_->recorder().stats().sessions_started > seen_starts_) {
                armed_cut_us_ = now + static_cast<std::uint64_t>(cut.fraction * 50'000.0);
            }
            break;
        case CutKind::session_stop:
            if (now >= cut.at_us && app_ && last_state_ == fw::RecorderState::recording &&
                app_->recorder().state() == fw::RecorderState::stopping) {
                armed_cut_us_ = now + static_cast<std::uint64_t>(cut.fraction * 5'000.0);
            }
            break;
    }
    if (app_) {
        seen_starts_ = app_->recorder().stats().sessions_started;
        last_state_ = app_->recorder().state();
    }
    if (armed_cut_us_) {
        return *armed_cut_us_;
    }
    // Not armed yet: wake the loop at the aim (to press the button) and at the end of
    // the window (to fall back), so idle stretches are not jumped over.
    std::uint64_t wake = fw::RecordingLog::kNever;
    if (!provoked_ && cut.kind != CutKind::at_time) {
        wake = std::max(cut.at_us, now + 1);
    }
    if (cut.kind != CutKind::at_time && cut.window_us != 0) {
        wake = std::min(wake, std::max(cut.at_us + cut.window_us, now + 1));
    }
    next_cut_wakeup_us_ = wake;
    return fw::RecordingLog::kNever;
}

void Simulation::run() {
    start();
    run_until(config_.duration_us);
    finish();
}

void Simulation::start() {
    if (started_) return;
    started_ = true;
    boot();
}

void Simulation::run_until(std::uint64_t end) {
    start();
    // Still inside a flash read at the caller's time: the main loop has not come back.
    if (cpu_busy_until_us_ > end) return;
    bool first = true;
    while (first || clock_.now_us() < end) {
        first = false;
        const std::uint64_t reads_before = flash_.reads();
        if (step_hook_) step_hook_(*this);
        board_->deliver_due_events();
        app_->poll();
        ++stats_.main_loop_iterations;
        // The pass's flash reads moved the clock on by their SPI time (sim_flash.hpp);
        // interrupts went on meanwhile (the USB controller kept moving packets, board
        // events that fell due are delivered at the next pass). A caller at an earlier
        // time finds the main loop still busy.
        if (flash_.reads() != reads_before) cpu_busy_until_us_ = clock_.now_us();

        const std::uint64_t now = clock_.now_us();
        const std::uint64_t cut_at = pending_cut_time();
        if (cut_at <= now) {
            const PowerCut cut = cuts_[next_cut_++];
            armed_cut_us_.reset();
            const bool fallback = armed_fallback_;
            armed_fallback_ = false;
            provoked_ = false;
            power_cut(cut);
            cut_records_.back().fallback = fallback;
            continue;
        }
        std::uint64_t next = std::min(
            {board_->next_event_us(), app_->next_deadline_us(), cut_at, next_cut_wakeup_us_, end});
        const std::uint64_t flash_done = flash_.busy_until_us();
        if (flash_done > now) {
            next = std::min(next, flash_done);
        }
        // A cut waiting for an operation or a state must look at every operation start,
        // and operations start only in poll(), so the loop never skips a poll.
        if (next <= now) {
            if (now >= end) {
                break;  // driven stepwise and caught up with the caller's time
            }
            // Something can progress at once; but never spin forever on a component
            // that claims progress and makes none.
            if (++idle_spins_ < 64) {
                continue;
            }
            next = now + 100;
        }
        idle_spins_ = 0;
        clock_.advance_to(next);
    }
}

void Simulation::finish() {
    // Cuts whose trigger never came.
    for (; next_cut_ < cuts_.size(); ++next_cut_) {
        CutRecord record;
        record.cut = cuts_[next_cut_];
        cut_records_.push_back(record);
    }
    if (app_) {
        stats_.sessions_started += app_->recorder().stats().sessions_started;
        stats_.sessions_ended += app_->recorder().stats().sessions_ended;
        stats_.frames_logged += app_->recorder().stats().frames_logged;
    }
}

}  // namespace kinelog::sim
