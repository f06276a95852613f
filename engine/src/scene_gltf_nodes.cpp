// The node hierarchy of a parsed model: which nodes carry a mesh, and their world transforms.
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

glm::dmat4 localTransform(const ModelContext& context, const tinygltf::Node& node, size_t nodeIndex) {
    const std::string where = "node " + std::to_string(nodeIndex);
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) throw context.fail(where + " has a matrix without 16 numbers");
        return glm::make_mat4(node.matrix.data());  // both column-major
    }
    glm::dmat4 transform(1.0);
    if (!node.translation.empty()) {
        if (node.translation.size() != 3) throw context.fail(where + " has a translation without 3 numbers");
        transform = glm::translate(transform, glm::make_vec3(node.translation.data()));
    }
    if (!node.rotation.empty()) {
        if (node.rotation.size() != 4) throw context.fail(where + " has a rotation without 4 numbers");
        const glm::dquat rotation(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        const double length = glm::length(rotation);
        if (!(length > 0.0)) throw context.fail(where + " has a zero or non-finite rotation quaternion");
        transform *= glm::mat4_cast(rotation / length);
    }
    if (!node.scale.empty()) {
        if (node.scale.size() != 3) throw context.fail(where + " has a scale without 3 numbers");
        transform = glm::scale(transform, glm::make_vec3(node.scale.data()));
    }
    return transform;
}

}  // namespace

// Walks with an explicit stack so a deep hierarchy cannot overflow the call stack, and
// visits each node once so a cycle cannot loop.
std::vector<MeshNode> meshNodes(const ModelContext& context, uint32_t maxNodeDepth) {
    std::vector<int> roots;
    if (!context.model.scenes.empty()) {
        const int sceneIndex = context.model.defaultScene >= 0 ? context.model.defaultScene : 0;
        if (size_t(sceneIndex) >= context.model.scenes.size())
            throw context.fail("default scene " + std::to_string(sceneIndex) + " does not exist");
        roots = context.model.scenes[size_t(sceneIndex)].nodes;
    } else {
        std::vector<bool> isChild(context.model.nodes.size(), false);
        for (const tinygltf::Node& node : context.model.nodes) {
            for (int child : node.children) {
                if (child >= 0 && size_t(child) < isChild.size()) isChild[size_t(child)] = true;
            }
        }
        for (size_t i = 0; i < context.model.nodes.size(); ++i) {
            if (!isChild[i]) roots.push_back(int(i));
        }
    }
    struct Pending {
        int node;
        glm::dmat4 parent;
        uint32_t depth;
    };
    std::vector<Pending> pending;
    for (auto root = roots.rbegin(); root != roots.rend(); ++root) pending.push_back({*root, glm::dmat4(1.0), 1});
    std::vector<bool> visited(context.model.nodes.size(), false);
    std::vector<MeshNode> found;
    while (!pending.empty()) {
        const auto [nodeIndex, parent, depth] = pending.back();
        pending.pop_back();
        if (nodeIndex < 0 || size_t(nodeIndex) >= context.model.nodes.size())
            throw context.fail("node " + std::to_string(nodeIndex) + " does not exist");
        if (visited[size_t(nodeIndex)]) {
            throw context.fail("node " + std::to_string(nodeIndex) + " is reached twice; the node graph must be a tree");
        }
        visited[size_t(nodeIndex)] = true;
        const tinygltf::Node& node = context.model.nodes[size_t(nodeIndex)];
        const glm::dmat4 world = parent * localTransform(context, node, size_t(nodeIndex));
        const double determinant = glm::determinant(glm::dmat3(world));
        if (!std::isfinite(determinant) || !std::isfinite(world[3][0] + world[3][1] + world[3][2])) {
            throw context.fail("node " + std::to_string(nodeIndex) + " has a non-finite transform");
        }
        // Vertices are transformed in float: a transform finite in double may not be.
        for (int column = 0; column < 4; ++column) {
            for (int row = 0; row < 4; ++row) {
                if (!(std::abs(world[column][row]) <= double(std::numeric_limits<float>::max())))
                    throw context.fail("node " + std::to_string(nodeIndex) + " has a transform beyond the float range");
            }
        }
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= context.model.meshes.size())
                throw context.fail("node " + std::to_string(nodeIndex) + " refers to a missing mesh");
            // A node scaled to nothing (a common way to hide it) shows nothing.
            if (determinant != 0.0) found.push_back({size_t(nodeIndex), glm::mat4(world)});
        }
        if (!node.children.empty() && depth >= maxNodeDepth) {
            throw context.fail("node " + std::to_string(nodeIndex) + " has children deeper than the limit of " +
                               std::to_string(maxNodeDepth) + " hierarchy levels");
        }
        for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) {
            pending.push_back({*child, world, depth + 1});
        }
    }
    return found;
}

}  // namespace lw::gltf
