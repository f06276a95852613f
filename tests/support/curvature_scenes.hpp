#pragma once
// Analytic test scenes of the shape analysis, shared by the CPU reference tests and the
// GPU ShapeAnalysis tests: G-buffers sampled from spheres, bowls and height fields at pixel
// centres, and tensor-field comparisons (docs/shape_analysis.md).
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "lightwarp/curvature_reference.hpp"

namespace lw::test {

struct SurfacePoint {
    glm::dvec3 normal;
    double depth;
};

// Samples an analytic surface at pixel centres: (x, y) relative to the image centre,
// x right and y up, in pixels.
inline reference::GBufferView makeGBuffer(uint32_t width, uint32_t height,
                                          const std::function<std::optional<SurfacePoint>(double x, double y)>& surface) {
    reference::GBufferView g{width, height, std::vector<glm::vec4>(size_t(width) * height, glm::vec4(0.0f)),
                             std::vector<float>(size_t(width) * height, 0.0f)};
    for (uint32_t j = 0; j < height; ++j)
        for (uint32_t i = 0; i < width; ++i)
            if (const auto point = surface(i + 0.5 - width * 0.5, height * 0.5 - (j + 0.5))) {
                g.normalCoverage[size_t(j) * width + i] = glm::vec4(glm::vec3(point->normal), 1.0f);
                g.depth[size_t(j) * width + i] = float(point->depth);
            }
    return g;
}

// Orthographic sphere (or, with `hollow`, the inside of one: normals point at the centre
// and the middle is deepest), centre (cx, cy), nearest depth `front`.
inline std::optional<SurfacePoint> spherePoint(double x, double y, double radius, double cx, double cy, double front,
                                               bool hollow = false) {
    const double dx = x - cx, dy = y - cy;
    const double r2 = dx * dx + dy * dy;
    if (r2 >= radius * radius) return std::nullopt;
    const double z = std::sqrt(radius * radius - r2);
    if (hollow) return SurfacePoint{glm::dvec3(-dx, -dy, z) / radius, front + z};
    return SurfacePoint{glm::dvec3(dx, dy, z) / radius, front + radius - z};
}

// Orthographic cylinder of `radius` with its axis along image y at x = cx.
inline std::optional<SurfacePoint> cylinderPoint(double x, double radius, double cx, double front) {
    const double dx = x - cx;
    if (std::abs(dx) >= radius) return std::nullopt;
    const double z = std::sqrt(radius * radius - dx * dx);
    return SurfacePoint{glm::dvec3(dx, 0.0, z) / radius, front + radius - z};
}

// Height field z = h(x, y) (toward the viewer) with gradient (hx, hy).
inline SurfacePoint heightPoint(double h, double hx, double hy, double base) {
    return {glm::normalize(glm::dvec3(-hx, -hy, 1.0)), base - h};
}

inline double distanceToCircle(double x, double y, double radius, double cx, double cy) {
    return radius - std::hypot(x - cx, y - cy);
}

inline double pixelX(uint32_t i, uint32_t width) { return i + 0.5 - width * 0.5; }
inline double pixelY(uint32_t j, uint32_t height) { return height * 0.5 - (j + 0.5); }

inline bool isZero(const reference::CurvatureSample& c) {
    return c.kappaU == 0.0 && c.kappaV == 0.0 && c.ux == 0.0 && c.uy == 0.0;
}

inline double frobenius(const reference::SymmetricTensor& t) {
    return std::sqrt(t.xx * t.xx + 2.0 * t.xy * t.xy + t.yy * t.yy);
}

inline reference::SymmetricTensor difference(const reference::SymmetricTensor& a, const reference::SymmetricTensor& b) {
    return {a.xx - b.xx, a.xy - b.xy, a.yy - b.yy};
}

// RMS over `pixels` of |a - b| / RMS of |b|, tensors compared as matrices.
inline double relativeRms(const std::vector<reference::CurvatureSample>& a,
                          const std::vector<reference::CurvatureSample>& b, const std::vector<size_t>& pixels) {
    double diff = 0.0, signal = 0.0;
    for (size_t p : pixels) {
        diff += std::pow(frobenius(difference(tensorFromSample(a[p]), tensorFromSample(b[p]))), 2);
        signal += std::pow(frobenius(tensorFromSample(b[p])), 2);
    }
    return std::sqrt(diff / signal);
}

struct Seeded {
    uint32_t seed;
    std::mt19937 rng{seed};
    explicit Seeded(uint32_t seed = std::random_device{}()) : seed(seed) {}
    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
};

// z = A1 sin(2 pi x / P1) + A2 sin(2 pi y / P2 + phase): small bumps curve along x
// (H.xx), the large undulation along y (H.yy).
struct TwoScaleField {
    double smallAmplitude, smallPeriod, largeAmplitude, largePeriod, phase;

    reference::GBufferView render(uint32_t width, uint32_t height) const {
        return makeGBuffer(width, height, [this](double x, double y) -> std::optional<SurfacePoint> {
            const double ws = 2.0 * std::numbers::pi / smallPeriod, wl = 2.0 * std::numbers::pi / largePeriod;
            return heightPoint(smallAmplitude * std::sin(ws * x) + largeAmplitude * std::sin(wl * y + phase),
                               smallAmplitude * ws * std::cos(ws * x), largeAmplitude * wl * std::cos(wl * y + phase),
                               1000.0);
        });
    }
};

inline TwoScaleField randomTwoScaleField(Seeded& random) {
    // Slopes 0.05 (bumps) and 0.3 (undulation): the bumps' curvature is ~3 times the
    // undulation's, and s stays within 2 % of linear in the height field's gradient.
    const double smallPeriod = random.uniform(6, 8), largePeriod = random.uniform(110, 130);
    return {0.05 * smallPeriod / (2 * std::numbers::pi), smallPeriod, 0.3 * largePeriod / (2 * std::numbers::pi),
            largePeriod, random.uniform(0, 2 * std::numbers::pi)};
}

// Width of the band along silhouettes and image borders where smoothing over one side
// only bends the result (measured, docs/shape_analysis.md): 3 sigma + 2 for diffusion;
// for the pyramid 5 * 2^L - 3 with L its coarsest level in use, whose connectivity also
// breaks on the steep rim.
inline double diffusionBand(double sigma) { return 3.0 * sigma + 2.0; }
inline double pyramidBand(double sigma) {
    const reference::LevelBlend blend = reference::levelBlend(sigma, reference::topPyramidLevel(4096, 4096));
    return 5.0 * std::ldexp(1.0, blend.upperWeight > 0.0 ? blend.upper : blend.lower) - 3.0;
}

}  // namespace lw::test
