// Sending the sync code on a GPIO line through libgpiod (v1 API) and recording what was
// sent, with host timestamps (docs/sync.md, `kinelog trigger`).
#pragma once

#include <cstdint>
#include <string>

#include "kinelog/host/sync_align.hpp"

namespace kinelog::host {

struct TriggerOptions {
    std::string chip;          // name (gpiochip0), path, label or number
    std::string line;          // line name, or offset on the chip
    double rate_hz = 2.0;      // pulses per second
    double duration_s = 60.0;  // length of the train
    bool active_low = false;   // the pulse drives the line low
    std::uint32_t first_index = 0;  // place in the code of the first pulse
    std::string consumer = "kinelog-trigger";
};

/// Checks the options that need no hardware: rate and duration give at least
/// sync::kWindowPulses pulses and fewer than sync::kCodeLength. InputError otherwise.
std::uint32_t trigger_pulse_count(const TriggerOptions& o);

/// Requests the line as an output (inactive), sends the train on CLOCK_MONOTONIC
/// deadlines, releases the line, and returns the edges as set (time read right after each
/// set-value call). InputError for an unknown chip or line, a line in use, a failed
/// request or set, or a train that came out garbled (host too late).
SyncEdges send_sync_train(const TriggerOptions& o);

}  // namespace kinelog::host
