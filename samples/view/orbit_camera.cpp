#include "orbit_camera.hpp"

#include <algorithm>
#include <cmath>

#include <GLFW/glfw3.h>

namespace lw::view {

void OrbitCamera::drag(int button, float dx, float dy) {
    framed_ = false;
    if (button == GLFW_MOUSE_BUTTON_LEFT)
        orbit(dx, dy);
    else
        pan(dx, dy);
}

void OrbitCamera::scroll(double dy) {
    framed_ = false;
    zoom(std::pow(0.9f, float(dy)));
}

void OrbitCamera::reset() {
    setup_.inputs.camera = frameBounds(setup_.scene->bounds(), setup_.projection, float(setup_.width) / float(setup_.height));
    applyOverrides(setup_.inputs.camera, setup_.cameraOverrides);
    framed_ = true;
}

void OrbitCamera::orbit(float dx, float dy) {
    Camera& camera = setup_.inputs.camera;
    const glm::vec3 offset = camera.eye - camera.target;
    const float radius = glm::length(offset);
    float yaw = std::atan2(offset.x, offset.z);
    float pitch = std::asin(std::clamp(offset.y / radius, -1.0f, 1.0f));
    yaw -= dx * 0.01f;
    pitch = std::clamp(pitch + dy * 0.01f, -1.55f, 1.55f);
    camera.eye =
        camera.target + radius * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
}

void OrbitCamera::pan(float dx, float dy) {
    Camera& camera = setup_.inputs.camera;
    const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::cross(right, forward);
    // One pixel moves the target by one pixel's footprint at the target's depth.
    const float height = camera.projection == Camera::Projection::Orthographic
                             ? camera.orthoHeight
                             : 2.0f * glm::length(camera.target - camera.eye) * std::tan(glm::radians(camera.fovYDegrees) / 2);
    const glm::vec3 shift = (-dx * right + dy * up) * (height / float(std::max(1u, setup_.height)));
    camera.eye += shift;
    camera.target += shift;
}

void OrbitCamera::zoom(float factor) {
    Camera& camera = setup_.inputs.camera;
    if (camera.projection == Camera::Projection::Orthographic) {
        camera.orthoHeight *= factor;
        return;
    }
    // The depth range scales with the distance, so the model stays between the planes.
    camera.eye = camera.target + (camera.eye - camera.target) * factor;
    camera.nearPlane *= factor;
    camera.farPlane *= factor;
}

}  // namespace lw::view
