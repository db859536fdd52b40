// A synthetic test capture: per channel a 0.95 Hz "stride" fundamental and two
// harmonics around the 1.65 V mid-rail, with the board's sensor noise (1 mV rms on the
// accelerometers, 1.5 mV on the gyros), seeded. Not a walking model (that is the
// generator's job): a signal with gait-like rates and amplitudes for the recording
// path's tests and benchmarks, where only the bits matter.
#pragma once

#include <cstdint>

#include "kinelog/host/capture_csv.hpp"

namespace kinelog::sim {

host::Capture synthetic_capture(double seconds, std::uint64_t seed, double rate_hz = 100.0);

}  // namespace kinelog::sim
