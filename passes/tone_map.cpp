#include "tone_map.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "lightwarp/error.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/tone_map_math.hpp"

namespace lw {
namespace {

// The meter (shaders/tone_map_meter.comp) runs 8 x 8 invocations per tile, on a grid of at
// most 16 x 16 tiles, one partial of 16 bytes per invocation: at most 16384 partials
// (256 KiB) whatever the resolution.
constexpr uint32_t kMeterGroupSize = 8;
constexpr uint32_t kMeterGridMax = 16;
constexpr uint32_t kMeterMaxPartials = kMeterGridMax * kMeterGridMax * kMeterGroupSize * kMeterGroupSize;
constexpr VkDeviceSize kMeterPartialBytes = 16;  // LwMeterPartial
constexpr uint32_t kExposureGroupSize = 256;     // shaders/tone_map_exposure.comp

struct MeterGrid {
    uint32_t groupsX, groupsY;
    int32_t tileX, tileY;  // pixels per tile
};

MeterGrid meterGrid(Extent extent) {
    auto axis = [](uint32_t pixels, uint32_t& groups, int32_t& tile) {
        groups = std::min(kMeterGridMax, (pixels + kMeterGroupSize - 1) / kMeterGroupSize);
        tile = static_cast<int32_t>((pixels + groups - 1) / groups);
        groups = (pixels + tile - 1) / tile;  // no empty tile
    };
    MeterGrid grid{};
    axis(extent.width, grid.groupsX, grid.tileX);
    axis(extent.height, grid.groupsY, grid.tileY);
    return grid;
}

// std430 twins of the push-constant blocks of the three shaders.
struct MeterConstants {
    int32_t tileSize[2];  // x, y
};
struct ExposureConstants {
    uint32_t automatic;
    float key;
    float compensation;
    uint32_t partialCount;
};
struct ToneMapConstants {
    int32_t toneOperator;
    uint32_t opaque;
    float evOffset;  // added to the record's EV: the `exposure` parameter when the record is another node's
};
HostBlockLayouts meterLayouts() { return {LW_HOST_LAYOUT(MeterConstants, tileSize), {}}; }
HostBlockLayouts exposureLayouts() {
    return {LW_HOST_LAYOUT(ExposureConstants, automatic, key, compensation, partialCount), {{"Exposure", exposureBlockLayout()}}};
}
HostBlockLayouts toneMapLayouts() {
    return {LW_HOST_LAYOUT(ToneMapConstants, toneOperator, opaque, evOffset), {{"Exposure", exposureBlockLayout()}}};
}

// Choices of the enum parameters; code reads them by index (Node::enumIndex).
constexpr std::array<const char*, 2> kExposureModes{"auto", "manual"};
constexpr std::array<const char*, 2> kBackgrounds{"opaque", "transparent"};
constexpr uint32_t kAutoExposure = 0, kOpaque = 0;

}  // namespace

const NodeTypeInfo& ToneMap::typeInfo() {
    static const NodeTypeInfo info{
        "ToneMap",
        "Linear HDR radiance to display-ready sRGB-encoded 8-bit color, at an automatic or manual exposure",
        {{"color", SlotKind::Image,
          "linear HDR radiance (any float color format), at the output extent; alpha > 0.5 marks surface pixels"},
         {"exposure", SlotKind::Buffer,
          "another ToneMap's `exposure` output: when connected, its EV is applied as it is (no metering; "
          "exposure, key and exposure_mode have no effect)",
          /*optional=*/true}},
        {{"color", SlotKind::Image,
          "R8G8B8A8_UNORM holding sRGB-encoded display bytes (write them as they are); alpha 1, or the input's "
          "clamped (background = transparent)"},
         {"exposure", SlotKind::Buffer,
          "16 bytes: float EV applied, float log-average luminance, uint metered pixels, uint source "
          "(0 manual, 1 covered pixels, 2 all pixels)"}},
        {{"exposure",
          ParamType::Float,
          0.0,
          -20.0,
          20.0,
          {},
          "EV: in auto mode a compensation added to the metered exposure, in manual mode the exposure "
          "(radiance is scaled by 2^EV); with an `exposure` input, an offset added to its EV"},
         {"exposure_mode",
          ParamType::Enum,
          "auto",
          std::nullopt,
          std::nullopt,
          {kExposureModes.begin(), kExposureModes.end()},
          "auto: EV = log2(key / log-average luminance of the covered pixels) + exposure; manual: EV = exposure"},
         {"key", ParamType::Float, 0.18, 0.001, 10.0, {}, "auto mode: the luminance the log-average is mapped to"},
         {"background",
          ParamType::Enum,
          "opaque",
          std::nullopt,
          std::nullopt,
          {kBackgrounds.begin(), kBackgrounds.end()},
          "opaque: alpha 1 everywhere (the background shows the environment); transparent: the input's alpha"},
         {"operator",
          ParamType::Enum,
          "aces",
          std::nullopt,
          std::nullopt,
          {kToneOperatorNames.begin(), kToneOperatorNames.end()},
          "tone curve: aces (Narkowicz's ACES fit), reinhard (x / (1 + x)) or clamp"}},
    };
    return info;
}

void ToneMap::setup(NodeSetup& setup) {
    // Made once: a rebuilt graph may be declared while frames that use them are in flight.
    if (!toneMap_) {
        meter_ = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "tone_map_meter.comp", meterLayouts());
        exposure_ =
            std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "tone_map_exposure.comp", exposureLayouts());
        toneMap_ = std::make_unique<ComputePipeline>(setup.context(), setup.compiler(), "tone_map.comp", toneMapLayouts());
        sampler_ = std::make_unique<Sampler>(setup.context(), /*linear=*/false, /*repeatU=*/false, setup.scoped("sampler"));
    }
    const std::string input = setup.input("color");
    const std::string shared = setup.input("exposure");
    const std::string output = setup.output("color");
    const std::string exposureOut = setup.output("exposure");
    RenderGraph& graph = setup.graph();
    // Parameters are read while recording, so a change shows on the next frame.
    if (shared.empty()) {
        const std::string partials = setup.scoped("partials");
        graph.addPass(setup.scoped("meter"), PassQueue::Compute, [&](PassBuilder& builder) {
            builder.cacheWhileUnchanged(parameterState());
            const ImageHandle radiance = builder.readImage(input, ResourceUse::SampledRead);
            const BufferHandle meter =
                builder.createBuffer(partials, {kMeterMaxPartials * kMeterPartialBytes}, ResourceUse::StorageWrite);
            return [this, radiance, meter, nodeLabel = label()](PassContext& ctx) {
                // Manual mode records nothing here (the exposure pass then reads no partial):
                // switching modes keeps the passes, so it needs no recompile.
                if (enumIndex("exposure_mode") != kAutoExposure) return;
                ctx.requireOutputExtent(radiance, nodeLabel);
                const MeterGrid grid = meterGrid(ctx.outputExtent());
                meter_->dispatch(ctx.cmd(), ctx.descriptors(),
                                 {ctx.sampledImage("radiance", radiance, sampler_->handle()), ctx.storageBuffer("meter", meter)},
                                 MeterConstants{grid.tileX, grid.tileY}, grid.groupsX * kMeterGroupSize,
                                 grid.groupsY * kMeterGroupSize);
            };
        });
        graph.addPass(setup.scoped("exposure"), PassQueue::Compute, [&](PassBuilder& builder) {
            builder.cacheWhileUnchanged(parameterState());
            const BufferHandle meter = builder.readBuffer(partials, ResourceUse::StorageRead);
            const BufferHandle exposure = builder.createBuffer(exposureOut, {sizeof(ExposureRecord)}, ResourceUse::StorageWrite);
            return [this, meter, exposure](PassContext& ctx) {
                const MeterGrid grid = meterGrid(ctx.outputExtent());
                const ExposureConstants constants{enumIndex("exposure_mode") == kAutoExposure ? 1u : 0u,
                                                  static_cast<float>(param<double>("key")),
                                                  static_cast<float>(param<double>("exposure")),
                                                  grid.groupsX * grid.groupsY * kMeterGroupSize * kMeterGroupSize};
                exposure_->dispatch(ctx.cmd(), ctx.descriptors(),
                                    {ctx.storageBuffer("meter", meter), ctx.storageBuffer("exposure", exposure)}, constants,
                                    kExposureGroupSize, 1);
            };
        });
    } else {
        // The applied EV is the connected one; the output passes it on (culled unless used).
        graph.addPass(setup.scoped("exposure"), PassQueue::Transfer, [&](PassBuilder& builder) {
            builder.cacheWhileUnchanged(parameterState());
            const BufferHandle source = builder.readBuffer(shared, ResourceUse::TransferRead);
            const BufferHandle copy = builder.createBuffer(exposureOut, {sizeof(ExposureRecord)}, ResourceUse::TransferWrite);
            return [source, copy](PassContext& ctx) {
                const VkBufferCopy region{0, 0, sizeof(ExposureRecord)};
                vkCmdCopyBuffer(ctx.cmd(), ctx.buffer(source).handle(), ctx.buffer(copy).handle(), 1, &region);
            };
        });
    }
    const std::string applied = shared.empty() ? exposureOut : shared;
    graph.addPass(setup.scoped(), PassQueue::Compute, [&](PassBuilder& builder) {
        builder.cacheWhileUnchanged(parameterState());
        const ImageHandle radiance = builder.readImage(input, ResourceUse::SampledRead);
        const BufferHandle exposure = builder.readBuffer(applied, ResourceUse::StorageRead);
        const ImageHandle display =
            builder.createImage(output, {ImageSize::relative(1.0f), VK_FORMAT_R8G8B8A8_UNORM}, ResourceUse::StorageWrite);
        const bool connected = !shared.empty();
        return [this, radiance, exposure, display, applied, connected, nodeLabel = label()](PassContext& ctx) {
            ctx.requireOutputExtent(radiance, nodeLabel);
            if (ctx.buffer(exposure).size() < sizeof(ExposureRecord))
                throw Error(nodeLabel + ": exposure input '" + applied + "' holds " +
                            std::to_string(ctx.buffer(exposure).size()) + " bytes, not an exposure record (" +
                            std::to_string(sizeof(ExposureRecord)) + ")");
            // The node's own record already holds its `exposure`; a connected one does not.
            const ToneMapConstants constants{static_cast<int32_t>(enumIndex("operator")),
                                             enumIndex("background") == kOpaque ? 1u : 0u,
                                             connected ? static_cast<float>(param<double>("exposure")) : 0.0f};
            toneMap_->dispatch(ctx.cmd(), ctx.descriptors(),
                               {ctx.sampledImage("radiance", radiance, sampler_->handle()), ctx.storageImage("display", display),
                                ctx.storageBuffer("exposure", exposure)},
                               constants, ctx.outputExtent().width, ctx.outputExtent().height);
        };
    });
}

LW_REGISTER_NODE(ToneMap)

}  // namespace lw
