#pragma once
// Progressive accumulation for a node whose per-pixel result is a Monte Carlo estimate
// (docs/lighting.md, "Progressive accumulation"): the reset rule and the frame index and seed
// it gives; the running mean of the frames since the last reset is the node's output, a graph
// history (TransientImageDesc::keepContent). Frame k of an accumulation renders
// the k-th block of its sample sequence with the scramble fixed at the reset, so K frames of
// N samples are one estimate of K N samples; the mean is exact (equal weights).
#include <cstdint>
#include <string>

namespace lw {

class ProgressiveAccumulation {
public:
    struct Frame {
        int32_t index = -1;  // frames accumulated before this one; -1: not accumulating
        uint32_t seed = 0;   // the scramble seed of this frame
    };

    // Restarts on the next frame: the owner's graph was rebuilt (scene, environment, graph
    // or output extent changed) or its output is new memory.
    void reset() { accumulated_ = 0; }

    // The frame to render. `key` describes everything the image depends on besides the
    // frame number (camera, parameters, the identities of the inputs): a key unlike the
    // previous frame's restarts at index 0 with seed `frameNumber`. Disabled, every frame
    // is index -1 with seed `frameNumber`, reproducible alone.
    Frame next(bool enabled, const std::string& key, uint64_t frameNumber);

private:
    std::string key_;
    int32_t accumulated_ = 0;
    uint32_t seed_ = 0;
};

}  // namespace lw
