#include "lightwarp/state_hash.hpp"

#include <atomic>
#include <bit>

namespace lw {

uint64_t uniqueObjectId() {
    static std::atomic<uint64_t> counter{0};
    return ++counter;
}

StateHash& StateHash::add(float value) { return add(std::bit_cast<uint32_t>(value)); }

StateHash& StateHash::add(const glm::vec3& value) { return add(value.x).add(value.y).add(value.z); }

StateHash& StateHash::add(const Camera& camera) {
    return add(camera.projection == Camera::Projection::Orthographic ? 1u : 0u)
        .add(camera.eye)
        .add(camera.target)
        .add(camera.up)
        .add(camera.fovYDegrees)
        .add(camera.orthoHeight)
        .add(camera.nearPlane)
        .add(camera.farPlane);
}

}  // namespace lw
