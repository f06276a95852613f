#pragma once
// Analytic test scenes of the shape analysis, shared by the CPU reference tests and the
// GPU ShapeAnalysis tests: G-buffers sampled from spheres, bowls and height fields at pixel
// centres, and tensor-field comparisons (docs/shape_analysis.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "lightwarp/reference/curvature.hpp"
#include "test_seed.hpp"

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

inline double frobenius(const reference::SymmetricTensor& t) { return std::sqrt(t.xx * t.xx + 2.0 * t.xy * t.xy + t.yy * t.yy); }

inline reference::SymmetricTensor difference(const reference::SymmetricTensor& a, const reference::SymmetricTensor& b) {
    return {a.xx - b.xx, a.xy - b.xy, a.yy - b.yy};
}

// RMS over `pixels` of |a - b| / RMS of |b|, tensors compared as matrices.
inline double relativeRms(const std::vector<reference::CurvatureSample>& a, const std::vector<reference::CurvatureSample>& b,
                          const std::vector<size_t>& pixels) {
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
    explicit Seeded(uint32_t seed = test::testSeed()) : seed(seed) {}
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
                               smallAmplitude * ws * std::cos(ws * x), largeAmplitude * wl * std::cos(wl * y + phase), 1000.0);
        });
    }
};

inline TwoScaleField randomTwoScaleField(Seeded& random) {
    // Slopes 0.05 (bumps) and 0.3 (undulation): the bumps' curvature is ~3 times the
    // undulation's, and s stays within 2 % of linear in the height field's gradient.
    const double smallPeriod = random.uniform(6, 8), largePeriod = random.uniform(110, 130);
    return {0.05 * smallPeriod / (2 * std::numbers::pi), smallPeriod, 0.3 * largePeriod / (2 * std::numbers::pi), largePeriod,
            random.uniform(0, 2 * std::numbers::pi)};
}

// How far smoothing at scale sigma reaches (3 sigma, plus the finite
// difference's pixel): the band around a contour where a leak across it would
// show, and the image-border band where a field whose tensor is not constant is
// smoothed over one side only.
inline double smoothingReach(double sigma) { return 3.0 * sigma + 2.0; }

// The G-buffer as the GPU reads it: the normal is stored as RGBA16F.
inline reference::GBufferView halfPrecisionNormals(reference::GBufferView g) {
    for (glm::vec4& n : g.normalCoverage) n = glm::unpackHalf4x16(glm::packHalf4x16(n));
    return g;
}

// Largest error per band of distance inside a silhouette, in px: [2, 3), [3,
// 7), [7, 13) and [13, inf); closer than 2 px is not counted (the requirement
// of docs/shape_analysis.md, "Limits", starts there).
struct BandErrors {
    static constexpr double kEdges[4] = {2.0, 3.0, 7.0, 13.0};
    std::array<double, 4> worst{};

    void add(double inside, double error) {
        if (inside < kEdges[0]) return;
        size_t band = 3;
        while (inside < kEdges[band]) --band;
        worst[band] = std::max(worst[band], error);
    }
    double max() const { return *std::max_element(worst.begin(), worst.end()); }
    std::string text() const {
        char line[160];
        std::snprintf(line, sizeof line, "2-3 px %.2e, 3-7 px %.2e, 7-13 px %.2e, >= 13 px %.2e", worst[0], worst[1], worst[2],
                      worst[3]);
        return line;
    }
};

// The analytic scenes whose view-centered tensor is constant: s is linear in
// the image, so every smoothing must return the truth up to the silhouette.
// Orthographic sphere and bowl (H = +-I / R) and a cylinder with its axis along
// image y (H = diag(1 / R, 0)), reaching the image's top and bottom rows (its
// "ends").
struct ConstantTensorScenes {
    double radius, cx, cy;
    reference::GBufferView sphere, bowl, cylinder;

    static ConstantTensorScenes random(Seeded& random, uint32_t width, uint32_t height) {
        ConstantTensorScenes scenes{random.uniform(60, 70), random.uniform(-3, 3), random.uniform(-3, 3), {}, {}, {}};
        const double r = scenes.radius, cx = scenes.cx, cy = scenes.cy;
        scenes.sphere = makeGBuffer(width, height, [&](double x, double y) { return spherePoint(x, y, r, cx, cy, 4.0 * r); });
        scenes.bowl = makeGBuffer(width, height, [&](double x, double y) { return spherePoint(x, y, r, cx, cy, 3.0 * r, true); });
        scenes.cylinder = makeGBuffer(width, height, [&](double x, double) { return cylinderPoint(x, r, cx, 3.0 * r); });
        return scenes;
    }
    ConstantTensorScenes withHalfPrecisionNormals() const {
        return {radius, cx, cy, halfPrecisionNormals(sphere), halfPrecisionNormals(bowl), halfPrecisionNormals(cylinder)};
    }
};

// Errors (kappa R against the truth) of the three scenes' curvature images, by
// band inside the silhouette; the cylinder's also by distance to its ends
// (image rows 0 and height - 1) over the pixels at least 2 px inside its
// silhouette.
struct ConstantTensorErrors {
    BandErrors sphere, bowl, cylinderAcross, cylinderAlong, cylinderEnds;
    double worstDirectionDegrees = 0.0;  // the cylinder's u against the x axis

    ConstantTensorErrors(const ConstantTensorScenes& scenes, const std::vector<reference::CurvatureSample>& sphereK,
                         const std::vector<reference::CurvatureSample>& bowlK,
                         const std::vector<reference::CurvatureSample>& cylinderK) {
        const uint32_t width = scenes.sphere.width, height = scenes.sphere.height;
        const double r = scenes.radius;
        for (uint32_t j = 0; j < height; ++j)
            for (uint32_t i = 0; i < width; ++i) {
                const size_t p = size_t(j) * width + i;
                const double x = pixelX(i, width), y = pixelY(j, height);
                const double inside = distanceToCircle(x, y, r, scenes.cx, scenes.cy);
                const reference::CurvatureSample &s = sphereK[p], &b = bowlK[p], &c = cylinderK[p];
                sphere.add(inside, std::max(std::abs(s.kappaU * r - 1.0), std::abs(s.kappaV * r - 1.0)));
                bowl.add(inside, std::max(std::abs(b.kappaU * r + 1.0), std::abs(b.kappaV * r + 1.0)));
                const double insideCylinder = r - std::abs(x - scenes.cx);
                if (insideCylinder < BandErrors::kEdges[0]) continue;
                const double across = std::abs(c.kappaU * r - 1.0), along = std::abs(c.kappaV * r);
                cylinderAcross.add(insideCylinder, across);
                cylinderAlong.add(insideCylinder, along);
                cylinderEnds.add(std::min(j, height - 1 - j) + 0.5, std::max(across, along));
                worstDirectionDegrees =
                    std::max(worstDirectionDegrees, std::acos(std::min(std::abs(c.ux), 1.0)) * 180.0 / std::numbers::pi);
            }
    }
    double max() const {
        return std::max({sphere.max(), bowl.max(), cylinderAcross.max(), cylinderAlong.max(), cylinderEnds.max()});
    }
    std::string text() const {
        return "sphere " + sphere.text() + "\n  bowl " + bowl.text() + "\n  cylinder across " + cylinderAcross.text() +
               "\n  cylinder along " + cylinderAlong.text() + "\n  cylinder ends " + cylinderEnds.text();
    }
};

}  // namespace lw::test
