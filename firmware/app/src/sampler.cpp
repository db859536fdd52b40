#include "kinelog/fw/sampler.hpp"

namespace kinelog::fw {

void decimate_block(const AdcBlock& block, sampling::Frame& frame) {
    std::uint32_t sums[sampling::kChannelCount] = {};
    const std::uint16_t* raw = block.raw.data();
    for (std::uint32_t scan = 0; scan < sampling::kOversampling; ++scan) {
        for (std::uint32_t c = 0; c < sampling::kChannelCount; ++c) {
            // The DMA writes 12-bit right-aligned codes; mask so a stray high bit can
            // never carry into the next channel's range.
            sums[c] += raw[c] & sampling::kAdcCodeMax;
        }
        raw += sampling::kChannelCount;
    }
    for (std::uint32_t c = 0; c < sampling::kChannelCount; ++c) {
        frame.counts[c] = static_cast<std::uint16_t>(sums[c]);
    }
}

bool Sampler::convert(const AdcBlock& block, sampling::Frame& frame) {
    if (block.sequence < kSettlingBlocks) {
        return false;
    }
    const std::uint32_t index = block.sequence - kSettlingBlocks;
    if (index > next_index_) {
        lost_ += index - next_index_;  // blocks the queue dropped
    }
    decimate_block(block, frame);
    frame.index = index;
    next_index_ = index + 1;
    ++frames_;
    return true;
}

}  // namespace kinelog::fw
