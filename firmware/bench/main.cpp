// On-target benchmark of the per-frame firmware work (kinelog-bench.elf), run in QEMU
// with `-icount shift=0`, where virtual time advances 1 ns per instruction, so counts are
// exact and identical on every run.
//
// One frame period's work on the sampling path, as the logger does it:
//   1. the DMA interrupt's hand-over: copy one half of the DMA buffer (16 scans x 11
//      channels) into a slot of the ADC block queue (fw::AdcBlockQueue);
//   2. the main loop pops the block, and fw::Sampler decimates it (16x boxcar) and
//      numbers the frame;
//   3. record assembly: the frame is encoded (logfmt le16) into the page buffer, and
//      every full record gets its samples header and is sealed with its CRC-32C.
// Flash programming itself is chip time (polled), not CPU work, and not counted.
//
// Time is read from SysTick, which QEMU clocks from the 168 MHz CPU clock in virtual
// time; a calibration loop of a known instruction count converts ticks to instructions.
// Output over semihosting; the ctest (tests/firmware/run_qemu.cmake, MODE=bench) checks
// the load.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "kinelog/fw/board.hpp"
#include "kinelog/fw/sampler.hpp"
#include "kinelog/kl1/regs_core.hpp"
#include "kinelog/logfmt.hpp"
#include "kinelog/sampling.hpp"
#include "kinelog/startup/startup.hpp"

extern "C" void initialise_monitor_handles();
extern "C" void _fini() {}  // see selftest/main.cpp

namespace {

namespace fw = kinelog::fw;
namespace logfmt = kinelog::logfmt;
namespace sampling = kinelog::sampling;
using ST = kinelog::kl1::SysTick<kinelog::kl1::DirectIo>;

constexpr std::uint32_t kFrames = 1000;          // 10 s of recording
constexpr std::uint32_t kCalibrationLoops = 500'000;
constexpr std::uint32_t kCpuHz = 168'000'000;

// Filled like the DMA fills it: two blocks, scan-major 12-bit codes.
std::uint16_t g_dma_buffer[2 * fw::kAdcBlockValues];
fw::AdcBlockQueue g_queue;
std::uint8_t g_page[logfmt::kPageSize];

void start_free_running_systick() {
    ST::CSR::write(0);
    ST::RVR::write(kinelog::kl1::systick::counter_mask);
    ST::CVR::write(0);
    ST::CSR::write(kinelog::kl1::systick::csr_enable | kinelog::kl1::systick::csr_clksource_cpu);
}

std::uint32_t ticks_now() { return ST::CVR::read() & kinelog::kl1::systick::counter_mask; }
std::uint32_t ticks_since(std::uint32_t start) {
    return (start - ticks_now()) & kinelog::kl1::systick::counter_mask;  // down-counter
}

// 2 instructions per iteration (subs, bne) plus the mov: a known instruction count.
__attribute__((noinline)) void calibration_loop(std::uint32_t n) {
    __asm volatile(
        "1: subs %0, %0, #1\n\t"
        "bne 1b\n\t"
        : "+r"(n)
        :
        : "cc");
}

struct RecordAssembler {
    std::uint32_t frames_in_record = 0;
    std::uint32_t first_index = 0;
    std::uint32_t records = 0;
    std::uint32_t checksum = 0;
    const std::size_t capacity = logfmt::frames_fitting(
        logfmt::Encoding::le16, logfmt::kPageSize - logfmt::kSamplesOverhead, logfmt::kChannelCount);

    void add(const sampling::Frame& f) {
        if (frames_in_record == 0) first_index = f.index;
        logfmt::Frame lf{};
        for (std::size_t c = 0; c < logfmt::kChannelCount; ++c) lf.counts[c] = f.counts[c];
        logfmt::encode_frame(logfmt::Encoding::le16, lf, frames_in_record,
                             g_page + logfmt::kSamplesOverhead);
        if (++frames_in_record == capacity) seal();
    }
    void seal() {
        logfmt::SamplesHeader h{first_index, static_cast<std::uint16_t>(frames_in_record),
                                static_cast<std::uint8_t>(logfmt::kChannelCount),
                                static_cast<std::uint8_t>(logfmt::Encoding::le16)};
        logfmt::encode_samples_header(h, g_page + logfmt::kRecordHeaderSize);
        const std::size_t length = logfmt::kSamplesOverhead +
                                   logfmt::sample_bytes(logfmt::Encoding::le16, frames_in_record,
                                                        logfmt::kChannelCount);
        logfmt::seal_record(g_page, logfmt::RecordType::samples, 0, static_cast<std::uint16_t>(length));
        checksum ^= static_cast<std::uint32_t>(g_page[4]) | (static_cast<std::uint32_t>(g_page[5]) << 8);
        ++records;
        frames_in_record = 0;
    }
};

// The interrupt side of one frame period (Kl1Board::on_dma_interrupt without the
// register reads): copy a finished half into the queue.
void hand_over(std::uint32_t sequence) {
    const std::uint16_t* half = g_dma_buffer + (sequence & 1u) * fw::kAdcBlockValues;
    fw::AdcBlock* slot = g_queue.begin_push_from_isr();
    if (slot == nullptr) return;
    for (std::size_t i = 0; i < fw::kAdcBlockValues; ++i) slot->raw[i] = half[i];
    slot->sequence = sequence;
    slot->first_trigger_us = static_cast<std::uint64_t>(sequence) * sampling::kFramePeriodUs;
    g_queue.commit_push_from_isr();
}

}  // namespace

int main() {
    namespace startup = kinelog::startup;
    const startup::BootReport boot = startup::boot(startup::BootOptions{.start_watchdog = false});
    initialise_monitor_handles();
    // Instruction counts do not depend on the clock; the line says which one the image got.
    if (boot.clock.source == startup::ClockSource::pll_from_hse) {
        std::printf("clock: PLL 168 MHz from HSE 8 MHz, USB 48 MHz\n");
    } else {
        std::printf("clock: HSI 16 MHz (%s)\n", startup::describe(boot.clock.fallback));
    }
    start_free_running_systick();

    std::uint32_t seed = 12345;
    for (std::uint16_t& v : g_dma_buffer) {
        seed = seed * 1664525u + 1013904223u;
        v = static_cast<std::uint16_t>(seed >> 20);  // 12-bit codes
    }

    std::uint32_t t0 = ticks_now();
    calibration_loop(kCalibrationLoops);
    const std::uint32_t calibration_ticks = ticks_since(t0);
    const double instructions_per_tick = 2.0 * kCalibrationLoops / calibration_ticks;

    fw::Sampler sampler;
    sampler.restart();
    RecordAssembler assembler;
    fw::AdcBlock block;
    sampling::Frame frame;
    std::uint32_t frames = 0;
    // Settling blocks first (not counted: they are discarded work).
    for (std::uint32_t s = 0; s < fw::Sampler::kSettlingBlocks; ++s) {
        hand_over(s);
        if (g_queue.pop(block)) (void)sampler.convert(block, frame);
    }
    t0 = ticks_now();
    for (std::uint32_t i = 0; i < kFrames; ++i) {
        hand_over(fw::Sampler::kSettlingBlocks + i);
        if (g_queue.pop(block) && sampler.convert(block, frame)) {
            assembler.add(frame);
            ++frames;
        }
    }
    const std::uint32_t work_ticks = ticks_since(t0);

    const double per_frame = work_ticks * instructions_per_tick / frames;
    const double load_percent = per_frame * sampling::kFrameRateHz / kCpuHz * 100.0;
    std::printf("bench: calibration %lu instructions in %lu ticks (%.3f instructions per tick)\n",
                static_cast<unsigned long>(2 * kCalibrationLoops),
                static_cast<unsigned long>(calibration_ticks), instructions_per_tick);
    std::printf("bench: %lu frames, %lu records (%u frames each), crc xor 0x%04lx\n",
                static_cast<unsigned long>(frames), static_cast<unsigned long>(assembler.records),
                static_cast<unsigned>(assembler.capacity), static_cast<unsigned long>(assembler.checksum));
    std::printf("bench: instructions per frame: %.0f\n", per_frame);
    std::printf("bench: cpu load at 168 MHz and 100 Hz: %.4f %% (at one instruction per cycle)\n",
                load_percent);
    std::fflush(stdout);
    std::exit(frames == kFrames ? 0 : 1);
}
