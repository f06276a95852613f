#pragma once
// ToneMap node (docs/tone_map.md): linear HDR radiance -> display-ready sRGB-encoded
// R8G8B8A8_UNORM, at an automatic exposure metered on the GPU (the log-average luminance of
// the covered pixels) or a manual one, or at the exposure of another ToneMap connected to
// the `exposure` input. Every parameter applies on the next frame without a recompile.
#include <cstdint>
#include <memory>

#include "lightwarp/host_layout.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"
#include "shared_constants.h"

namespace lw {

// The `exposure` buffer slot's content (std430; GLSL twin LwExposureRecord in
// shaders/include/tone_map.glsl).
struct ExposureRecord {
    float ev;                // exposure applied: radiance x 2^ev
    float logAverage;        // exp(mean ln L) over the metered pixels; 0 in manual mode
    uint32_t meteredPixels;  // pixels that average is over; 0 in manual mode
    uint32_t source;         // ExposureSource
};
// The shaders' Exposure block: one record, as its member `record`.
inline const HostLayout& exposureBlockLayout() {
    static const HostLayout layout = HostLayout{"ExposureRecord buffer", sizeof(ExposureRecord), {}}.nest(
        "record", 0, LW_HOST_LAYOUT(ExposureRecord, ev, logAverage, meteredPixels, source));
    return layout;
}
enum class ExposureSource : uint32_t {
    Manual = LW_EXPOSURE_MANUAL,
    CoveredPixels = LW_EXPOSURE_COVERED,
    AllPixels = LW_EXPOSURE_ALL_PIXELS
};

class ToneMap : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    std::unique_ptr<ComputePipeline> meter_, exposure_, toneMap_;
    std::unique_ptr<Sampler> sampler_;
};

}  // namespace lw
