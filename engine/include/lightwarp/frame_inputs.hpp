#pragma once
// Per-frame data that nodes read but no node owns: the scene's GPU geometry, the camera,
// the environment map. The application fills it; nodes read it while recording.
#include <cstdint>

#include <glm/glm.hpp>

#include "lightwarp/camera.hpp"
#include "lightwarp/host_layout.hpp"

namespace lw {

class GpuScene;
class EnvironmentMap;

// What a screen-space pass needs to rebuild view-space positions from linear depth,
// laid out for a push-constant block (std430): shaders/include/view.glsl is its twin.
struct ViewUniforms {
    glm::mat4 inverseProjection{1.0f};
    glm::vec2 extent{1.0f};
    int32_t orthographic = 0;
    float padding = 0;

    static ViewUniforms from(const Camera& camera, uint32_t width, uint32_t height);
    // View-space position of the surface at `pixel` (row 0 = top) with linear depth.
    glm::vec3 viewPosition(glm::ivec2 pixel, float depth) const;
    // Unit vector from that surface point to the eye.
    glm::vec3 toEye(glm::ivec2 pixel, float depth) const;
};
// LwView, checked where a pass nests it in its push constants.
inline const HostLayout& viewUniformsLayout() {
    static const HostLayout layout = LW_HOST_LAYOUT(ViewUniforms, inverseProjection, extent, orthographic, padding);
    return layout;
}

// The part of the image a frame renders. A still larger than the device renders in tiles
// (docs/tiling.md): each frame renders the output extent's pixels of the image from `origin`
// on, through the camera of the whole image, so that a tile's pixels are the image's.
struct ImageWindow {
    glm::ivec2 origin{0};
    glm::uvec2 imageExtent{0};  // 0: the output extent is the whole image

    // The whole image's extent, for a frame rendered at `outputExtent`.
    glm::uvec2 image(glm::uvec2 outputExtent) const { return imageExtent.x > 0 ? imageExtent : outputExtent; }
};

struct FrameInputs {
    const GpuScene* scene = nullptr;
    const EnvironmentMap* environment = nullptr;  // null: nodes use their fallback sky
    Camera camera;
    uint64_t frameNumber = 0;
    ImageWindow window;
    // Progressive accumulation starts over when this changes, as it does when the camera, a
    // parameter or the scene changes: a host's "render afresh" without a rebuild.
    uint64_t accumulationEpoch = 0;
};

}  // namespace lw
