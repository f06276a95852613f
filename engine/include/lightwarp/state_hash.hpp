#pragma once
// What cached passes compare from frame to frame (PassBuilder::cacheWhileUnchanged): a hash
// of the values a pass's execute callback reads from outside the graph, and ids that tell
// objects apart even where a new one takes a freed one's address.
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "lightwarp/camera.hpp"

namespace lw {

// Unique among the objects of this process that take one, never reused.
uint64_t uniqueObjectId();

// FNV-1a over the bytes of the values added, in order.
class StateHash {
public:
    template <class T>
    requires std::is_trivially_copyable_v<T> && std::has_unique_object_representations_v<T> StateHash& add(const T& value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (unsigned char byte : bytes) hash_ = (hash_ ^ byte) * 0x100000001b3ull;
        return *this;
    }
    // Floats by their bits (no padding, but no unique representation either: -0 and 0 differ).
    StateHash& add(float value);
    StateHash& add(const glm::vec3& value);
    // Everything the camera's matrices are made of.
    StateHash& add(const Camera& camera);
    uint64_t value() const { return hash_; }

private:
    uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace lw
