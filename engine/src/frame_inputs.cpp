#include "lightwarp/frame_inputs.hpp"

namespace lw {

ViewUniforms ViewUniforms::from(const Camera& camera, uint32_t width, uint32_t height) {
    ViewUniforms view;
    view.inverseProjection = glm::inverse(camera.projectionMatrix(float(width) / float(height)));
    view.extent = {float(width), float(height)};
    view.orthographic = camera.projection == Camera::Projection::Orthographic ? 1 : 0;
    return view;
}

glm::vec3 ViewUniforms::viewPosition(glm::ivec2 pixel, float depth) const {
    const glm::vec2 ndc = (glm::vec2(pixel) + 0.5f) / extent * 2.0f - 1.0f;
    glm::vec4 nearPoint = inverseProjection * glm::vec4(ndc, 0.0f, 1.0f);
    nearPoint /= nearPoint.w;
    if (orthographic) return {nearPoint.x, nearPoint.y, -depth};
    return glm::vec3(nearPoint) * (depth / -nearPoint.z);
}

glm::vec3 ViewUniforms::toEye(glm::ivec2 pixel, float depth) const {
    if (orthographic) return {0.0f, 0.0f, 1.0f};
    return glm::normalize(-viewPosition(pixel, depth));
}

}  // namespace lw
