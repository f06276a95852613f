// Built-in models with analytic normals, so the engine shows something and the tests
// have ground truth without any downloaded asset.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/scene.hpp"

namespace lw {
namespace {

constexpr float pi = glm::pi<float>();

// Samples a parametric surface on a (uSegments+1) x (vSegments+1) grid over [0,1]^2.
// point(u, v) must return a vertex whose normal points along dP/du x dP/dv, so the
// triangles wind counter-clockwise seen from that side. Triangles collapsed at a pole
// are left out.
Mesh parametricGrid(uint32_t uSegments, uint32_t vSegments, const std::function<Vertex(float, float)>& point) {
    Mesh mesh;
    mesh.vertices.reserve(size_t(uSegments + 1) * (vSegments + 1));
    for (uint32_t j = 0; j <= vSegments; ++j) {
        for (uint32_t i = 0; i <= uSegments; ++i) {
            const float u = float(i) / float(uSegments), v = float(j) / float(vSegments);
            Vertex vertex = point(u, v);
            vertex.uv = {u, v};
            mesh.vertices.push_back(vertex);
        }
    }
    const auto index = [&](uint32_t i, uint32_t j) { return j * (uSegments + 1) + i; };
    const auto addTriangle = [&](uint32_t a, uint32_t b, uint32_t c) {
        const glm::vec3 &pa = mesh.vertices[a].position, &pb = mesh.vertices[b].position, &pc = mesh.vertices[c].position;
        if (pa == pb || pb == pc || pc == pa) return;
        mesh.indices.insert(mesh.indices.end(), {a, b, c});
    };
    for (uint32_t j = 0; j < vSegments; ++j) {
        for (uint32_t i = 0; i < uSegments; ++i) {
            addTriangle(index(i, j), index(i + 1, j), index(i + 1, j + 1));
            addTriangle(index(i, j), index(i + 1, j + 1), index(i, j + 1));
        }
    }
    return mesh;
}

// (cos, sin) of 2*pi*t, exactly periodic so that seam vertices at t = 0 and 1 coincide.
glm::vec2 circle(float t) {
    const double angle = 2.0 * std::numbers::pi * (double(t) - std::floor(double(t)));
    return {float(std::cos(angle)), float(std::sin(angle))};
}

// Unit direction at azimuth 2*pi*u around +Y and polar angle pi*v from +Y, exact at both
// poles so the collapsed triangles there are recognized; along (u, v) it winds outward.
glm::vec3 direction(float u, float v) {
    const glm::vec2 azimuth = circle(u);
    const float sinPolar = float(std::sin(std::numbers::pi * std::min(double(v), 1.0 - double(v))));
    return {sinPolar * azimuth.x, float(std::cos(std::numbers::pi * double(v))), sinPolar * azimuth.y};
}

// Point on the unit circle in the XZ plane, winding like direction() around +Y.
glm::vec3 around(float u) {
    const glm::vec2 azimuth = circle(u);
    return {azimuth.x, 0.0f, azimuth.y};
}

Mesh sphereMesh() {
    return parametricGrid(256, 128, [](float u, float v) {
        const glm::vec3 d = direction(u, v);
        return Vertex{d, d, {}};
    });
}

// r(d) = 1 + sum of A * prod_i sin(k d_i + phase_i) over two octaves of bumps: smooth on
// the whole sphere (no pole singularity) because it is a smooth function of d.
struct BumpOctave {
    float amplitude, frequency;
    std::array<float, 3> phase;
};
constexpr std::array<BumpOctave, 2> bumpOctaves{{{0.06f, 6.0f, {0.3f, 0.7f, 1.1f}}, {0.015f, 24.0f, {0.5f, 1.3f, 0.2f}}}};

// Grid sizes: the named models are fine enough for the curvature tests; the default
// scene uses coarser grids (normals stay analytic) because a software rasterizer pays
// per triangle, and sub-pixel triangles add nothing to an 800x600 image.
Mesh bumpyMesh(uint32_t uSegments = 512, uint32_t vSegments = 256) {
    return parametricGrid(uSegments, vSegments, [](float u, float v) {
        const glm::vec3 d = direction(u, v);
        float radius = 1.0f;
        glm::vec3 gradient(0.0f);  // of r as a function of Cartesian d
        for (const BumpOctave& octave : bumpOctaves) {
            glm::vec3 sine, cosine;
            for (int i = 0; i < 3; ++i) {
                sine[i] = std::sin(octave.frequency * d[i] + octave.phase[size_t(i)]);
                cosine[i] = std::cos(octave.frequency * d[i] + octave.phase[size_t(i)]);
            }
            radius += octave.amplitude * sine.x * sine.y * sine.z;
            gradient += octave.amplitude * octave.frequency *
                        glm::vec3(cosine.x * sine.y * sine.z, sine.x * cosine.y * sine.z, sine.x * sine.y * cosine.z);
        }
        // For P = r(d) d the outward normal is d - (tangential part of grad r) / r.
        const glm::vec3 tangential = gradient - glm::dot(gradient, d) * d;
        return Vertex{radius * d, glm::normalize(d - tangential / radius), {}};
    });
}

Mesh torusMesh(float major, float minor, uint32_t uSegments = 256, uint32_t vSegments = 128) {
    return parametricGrid(uSegments, vSegments, [=](float u, float v) {
        // The tube angle runs a full turn from the top of the tube, like a polar angle.
        const glm::vec2 tubeAngle = circle(v);
        const glm::vec3 tube = tubeAngle.y * around(u) + glm::vec3(0.0f, tubeAngle.x, 0.0f);
        const glm::vec3 ringPoint = major * around(u);
        return Vertex{ringPoint + minor * tube, tube, {}};
    });
}

// Side along +Y plus two caps with their own vertices, so the rim stays sharp.
Mesh cylinderMesh(float radius, float height) {
    const float halfHeight = 0.5f * height;
    Mesh mesh = parametricGrid(256, 8, [=](float u, float v) {
        const glm::vec3 outward = around(u);
        return Vertex{radius * outward + glm::vec3(0.0f, halfHeight * (1.0f - 2.0f * v), 0.0f), outward, {}};
    });
    for (const float side : {1.0f, -1.0f}) {
        // The top cap runs center to rim, the bottom rim to center, so both face outward.
        const Mesh cap = parametricGrid(256, 4, [=](float u, float v) {
            const float fromCenter = side > 0.0f ? v : 1.0f - v;
            return Vertex{
                fromCenter * radius * around(u) + glm::vec3(0.0f, side * halfHeight, 0.0f), glm::vec3(0.0f, side, 0.0f), {}};
        });
        const uint32_t base = uint32_t(mesh.vertices.size());
        mesh.vertices.insert(mesh.vertices.end(), cap.vertices.begin(), cap.vertices.end());
        for (const uint32_t index : cap.indices) mesh.indices.push_back(base + index);
    }
    return mesh;
}

// Back half (z <= 0) of the unit sphere, normals toward the center: a concave bowl that
// opens toward +Z, where frameBounds puts the camera.
Mesh bowlMesh() {
    return parametricGrid(128, 256, [](float u, float v) {
        const float theta = 0.5f * pi * u;
        const glm::vec2 azimuth = circle(v);
        const glm::vec3 d(std::sin(theta) * azimuth.x, std::sin(theta) * azimuth.y, -std::cos(theta));
        return Vertex{d, -d, {}};
    });
}

Scene sceneOf(std::vector<Mesh> meshes, std::vector<Material> materials) {
    Scene scene;
    scene.meshes = std::move(meshes);
    scene.materials = std::move(materials);
    scene.bounds = computeBounds(scene.meshes);
    return scene;
}

Mesh transformed(Mesh mesh, const glm::mat4& transform, uint32_t material) {
    transformMesh(mesh, transform);
    mesh.material = material;
    return mesh;
}

// A bumpy ball ringed by a tilted thin torus, on a short pedestal: positive, negative
// and mixed curvature, silhouettes and a concave gap, all within radius 2.
Scene defaultComposition() {
    const glm::vec3 ballCenter(0.0f, 0.2f, 0.0f);
    const glm::mat4 ball = glm::scale(glm::translate(glm::mat4(1.0f), ballCenter), glm::vec3(0.8f));
    const glm::mat4 ring = glm::rotate(glm::translate(glm::mat4(1.0f), ballCenter), glm::radians(20.0f), glm::vec3(1, 0, 0));
    const glm::mat4 pedestal = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -0.9f, 0.0f));
    return sceneOf({transformed(bumpyMesh(256, 128), ball, 0), transformed(torusMesh(1.2f, 0.12f, 192, 24), ring, 1),
                    transformed(cylinderMesh(0.3f, 0.6f), pedestal, 2)},
                   {Material{{0.85f, 0.82f, 0.78f, 1.0f}, -1, 0.0f, 0.4f}, Material{{0.9f, 0.55f, 0.35f, 1.0f}, -1, 0.0f, 0.3f},
                    Material{{0.35f, 0.5f, 0.8f, 1.0f}, -1, 0.0f, 0.6f}});
}

struct ProceduralModel {
    std::string_view name;
    Scene (*make)();
};

constexpr std::array<ProceduralModel, 6> proceduralModels{{
    {"default", &defaultComposition},
    {"sphere", [] { return sceneOf({sphereMesh()}, {Material{}}); }},
    {"bumpy", [] { return sceneOf({bumpyMesh()}, {Material{}}); }},
    {"torus", [] { return sceneOf({torusMesh(1.0f, 0.4f)}, {Material{}}); }},
    {"cylinder", [] { return sceneOf({cylinderMesh(1.0f, 4.0f)}, {Material{}}); }},
    // Open: its outside shows at the rim.
    {"bowl", [] { return sceneOf({bowlMesh()}, {Material{.doubleSided = true}}); }},
}};

}  // namespace

bool isProceduralModel(std::string_view name) {
    return std::any_of(proceduralModels.begin(), proceduralModels.end(),
                       [&](const ProceduralModel& model) { return model.name == name; });
}

std::vector<std::string> proceduralModelNames() {
    std::vector<std::string> names;
    for (const ProceduralModel& model : proceduralModels) names.emplace_back(model.name);
    return names;
}

Scene makeBumpyModel(uint64_t triangles) {
    // 2 u v triangles on a u = 2 v grid (less the poles' collapsed ones).
    const auto v = static_cast<uint32_t>(std::clamp(std::sqrt(double(triangles) / 4.0), 2.0, 46340.0));
    return sceneOf({bumpyMesh(2 * v, v)}, {Material{}});
}

Scene makeProceduralModel(std::string_view name) {
    for (const ProceduralModel& model : proceduralModels) {
        if (model.name == name) return model.make();
    }
    std::string names;
    for (const ProceduralModel& model : proceduralModels) names += (names.empty() ? "" : ", ") + std::string(model.name);
    throw Error("unknown procedural model '" + std::string(name) + "'; valid names: " + names);
}

}  // namespace lw
