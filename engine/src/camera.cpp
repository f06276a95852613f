#include "lightwarp/camera.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "lightwarp/error.hpp"

namespace lw {

glm::mat4 Camera::view() const { return glm::lookAtRH(eye, target, up); }

glm::mat4 Camera::projectionMatrix(float aspect) const {
    glm::mat4 matrix;
    if (projection == Projection::Perspective) {
        matrix = glm::perspectiveRH_ZO(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
    } else {
        const float halfHeight = 0.5f * orthoHeight;
        matrix = glm::orthoRH_ZO(-halfHeight * aspect, halfHeight * aspect, -halfHeight, halfHeight, nearPlane, farPlane);
    }
    // Vulkan's framebuffer y points down; flipping clip y puts view-space +y on top.
    matrix[1][1] = -matrix[1][1];
    return matrix;
}

Camera frameBounds(const Bounds& bounds, Camera::Projection projection, float aspect) {
    constexpr float margin = 1.05f;
    const float radius = std::max(bounds.radius(), 1e-6f) * margin;
    Camera camera;
    camera.projection = projection;
    camera.target = bounds.center();
    float distance;
    if (projection == Camera::Projection::Perspective) {
        // The sphere fits when it is inside the narrower of the two half-angles.
        const float halfY = 0.5f * glm::radians(camera.fovYDegrees);
        const float halfX = std::atan(std::tan(halfY) * aspect);
        distance = radius / std::sin(std::min(halfY, halfX));
    } else {
        camera.orthoHeight = 2.0f * radius * std::max(1.0f, 1.0f / aspect);
        distance = 2.0f * radius;
    }
    camera.eye = camera.target + glm::vec3(0.0f, 0.0f, distance);
    camera.nearPlane = std::max(0.5f * (distance - radius), 1e-3f * distance);
    camera.farPlane = distance + 2.0f * radius;
    return camera;
}

void applyOverrides(Camera& camera, const CameraOverrides& overrides) {
    const float oldDistance = glm::length(camera.eye - camera.target);
    if (overrides.eye) camera.eye = *overrides.eye;
    if (overrides.target) camera.target = *overrides.target;
    if (overrides.fovYDegrees) camera.fovYDegrees = *overrides.fovYDegrees;
    if (overrides.orthoHeight) camera.orthoHeight = *overrides.orthoHeight;
    const float newDistance = glm::length(camera.eye - camera.target);
    const float shift = newDistance - oldDistance;
    camera.farPlane += shift;
    camera.nearPlane = std::max(camera.nearPlane + shift, 1e-3f * camera.farPlane);
}

glm::vec3 parseVec3(std::string_view text, std::string_view what) {
    const auto fail = [&] {
        return Error(std::string(what) + ": expected three comma-separated numbers \"x,y,z\", got '" + std::string(text) + "'");
    };
    glm::vec3 value;
    const char* at = text.data();
    const char* end = text.data() + text.size();
    for (int i = 0; i < 3; ++i) {
        while (at < end && *at == ' ') ++at;
        const auto [next, error] = std::from_chars(at, end, value[i]);
        if (error != std::errc() || !std::isfinite(value[i])) throw fail();
        at = next;
        while (at < end && *at == ' ') ++at;
        if (i < 2) {
            if (at == end || *at != ',') throw fail();
            ++at;
        }
    }
    if (at != end) throw fail();
    return value;
}

}  // namespace lw
