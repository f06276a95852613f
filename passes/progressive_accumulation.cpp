#include "progressive_accumulation.hpp"

namespace lw {

ProgressiveAccumulation::Frame ProgressiveAccumulation::next(bool enabled, const std::string& key, uint64_t frameNumber) {
    if (!enabled) {
        accumulated_ = 0;
        return {-1, static_cast<uint32_t>(frameNumber)};
    }
    if (accumulated_ == 0 || key != key_) {
        key_ = key;
        accumulated_ = 0;
        seed_ = static_cast<uint32_t>(frameNumber);
    }
    return {accumulated_++, seed_};
}

}  // namespace lw
