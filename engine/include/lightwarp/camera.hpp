#pragma once
// Cameras for Vulkan: right-handed view space (camera at the origin looking down -Z,
// +Y up), depth 0..1, and view-space +Y at the top of the image (row 0).
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

#include "lightwarp/scene.hpp"

namespace lw {

struct Camera {
    enum class Projection { Perspective, Orthographic };

    Projection projection = Projection::Perspective;
    glm::vec3 eye{0.0f, 0.0f, 3.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDegrees = 40.0f;  // perspective only
    float orthoHeight = 2.0f;   // orthographic only: world-space height of the view
    float nearPlane = 0.01f;
    float farPlane = 100.0f;

    glm::mat4 view() const;
    // Named apart from the `projection` member, which says which kind this is.
    glm::mat4 projectionMatrix(float aspect) const;
    bool operator==(const Camera&) const = default;
};

// A camera on the +Z side of the bounds' center, looking at it, that keeps the whole
// bounding sphere in view for a width / height aspect ratio.
Camera frameBounds(const Bounds& bounds, Camera::Projection projection, float aspect);

struct CameraOverrides {
    std::optional<glm::vec3> eye, target;
    std::optional<float> fovYDegrees, orthoHeight;
};

// Moving the eye or target shifts the depth range with the eye-target distance, so a
// framed scene stays between the planes.
void applyOverrides(Camera& camera, const CameraOverrides& overrides);

// Parses "x,y,z"; throws lw::Error naming `what` (for example "--eye") otherwise.
glm::vec3 parseVec3(std::string_view text, std::string_view what);

}  // namespace lw
