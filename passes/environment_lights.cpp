#include "lightwarp/environment_lights.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>

#include "lightwarp/shading.hpp"

namespace lw {
namespace {

constexpr double kPi = std::numbers::pi;

double luminance(const float* rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

struct ExcessTexel {
    glm::dvec3 direction;
    glm::dvec3 power;  // excess radiance x solid angle, RGB
    double weight;     // its luminance
};

struct Cluster {
    size_t begin, end;  // into the texel array
    double weight = 0.0;
    glm::dvec3 centroid{0.0};  // power-weighted mean direction (not normalized)
    glm::dvec3 variance{0.0};  // power-weighted variance per axis
    double score() const { return end - begin > 1 ? weight * (variance.x + variance.y + variance.z) : -1.0; }
};

Cluster makeCluster(const std::vector<ExcessTexel>& texels, size_t begin, size_t end) {
    Cluster c{begin, end};
    for (size_t i = begin; i < end; ++i) {
        c.weight += texels[i].weight;
        c.centroid += texels[i].weight * texels[i].direction;
    }
    c.centroid /= c.weight;
    for (size_t i = begin; i < end; ++i) {
        const glm::dvec3 d = texels[i].direction - c.centroid;
        c.variance += texels[i].weight * d * d;
    }
    c.variance /= c.weight;
    return c;
}

// Splits c at the power median along the axis of its largest spread (c has two texels or more).
std::pair<Cluster, Cluster> splitCluster(std::vector<ExcessTexel>& texels, const Cluster& c) {
    const int axis = c.variance.x >= c.variance.y && c.variance.x >= c.variance.z ? 0 : c.variance.y >= c.variance.z ? 1 : 2;
    std::sort(texels.begin() + ptrdiff_t(c.begin), texels.begin() + ptrdiff_t(c.end),
              [axis](const ExcessTexel& a, const ExcessTexel& b) { return a.direction[axis] < b.direction[axis]; });
    double below = 0.0;
    size_t split = c.begin;
    while (split + 1 < c.end && below + texels[split].weight < 0.5 * c.weight) below += texels[split++].weight;
    split = std::max(split, c.begin + 1);
    return {makeCluster(texels, c.begin, split), makeCluster(texels, split, c.end)};
}

// Cuts the cluster with the largest power x spread until `count` clusters (or none can split).
std::vector<Cluster> medianCut(std::vector<ExcessTexel>& texels, std::vector<Cluster> clusters, size_t count) {
    while (clusters.size() < count) {
        const auto widest = std::max_element(clusters.begin(), clusters.end(),
                                             [](const Cluster& a, const Cluster& b) { return a.score() < b.score(); });
        if (widest->score() <= 0.0) break;  // every cluster is one texel (or one direction)
        const auto [below, above] = splitCluster(texels, *widest);
        *widest = below;
        clusters.push_back(above);
    }
    return clusters;
}

// An empty cluster (an unused place) gives a light without power in its centroid's direction.
EnvironmentLight toLight(const std::vector<ExcessTexel>& texels, const Cluster& c) {
    if (c.end == c.begin) return {glm::normalize(c.centroid), glm::dvec3(0.0), 0.0};
    EnvironmentLight light;
    for (size_t i = c.begin; i < c.end; ++i) light.irradiance += texels[i].power;
    light.direction = glm::normalize(c.centroid);
    // About the unit centroid: sum w |d - c / |c||^2 / W = variance + (1 - |c|)^2.
    const double shortfall = 1.0 - glm::length(c.centroid);
    light.spread = c.variance.x + c.variance.y + c.variance.z + shortfall * shortfall;
    return light;
}

}  // namespace

double latLongTexelSolidAngle(uint32_t width, uint32_t height, uint32_t y) {
    return (2.0 * kPi / width) * (kPi / height) * std::sin(kPi * (y + 0.5) / height);
}

double environmentMeanLuminance(const ImageRGBA32F& map) {
    double sum = 0.0;
    for (uint32_t y = 0; y < map.height; ++y) {
        double row = 0.0;
        for (uint32_t x = 0; x < map.width; ++x) row += luminance(&map.texels[(size_t(y) * map.width + x) * 4]);
        sum += row * latLongTexelSolidAngle(map.width, map.height, y);
    }
    return sum / (4.0 * kPi);
}

ImageRGBA32F environmentResidual(const ImageRGBA32F& map, double threshold) {
    ImageRGBA32F residual = map;
    for (size_t i = 0; i < size_t(map.width) * map.height; ++i) {
        float* rgb = &residual.texels[i * 4];
        const double y = luminance(rgb);
        if (!(y > threshold)) continue;
        const double scale = threshold / y;
        for (int c = 0; c < 3; ++c) rgb[c] = static_cast<float>(rgb[c] * scale);
    }
    return residual;
}

EnvironmentLights environmentLights(const ImageRGBA32F& map, double threshold, int count) {
    std::vector<ExcessTexel> texels;
    for (uint32_t y = 0; y < map.height; ++y) {
        const double solidAngle = latLongTexelSolidAngle(map.width, map.height, y);
        for (uint32_t x = 0; x < map.width; ++x) {
            const float* rgb = &map.texels[(size_t(y) * map.width + x) * 4];
            const double lum = luminance(rgb);
            if (!(lum > threshold)) continue;
            // The residual keeps rgb * (T / lum) (as a float, environmentResidual): the rest is
            // the excess, so that residual + excess is the texel.
            const double scale = threshold / lum;
            glm::dvec3 excess;
            for (int c = 0; c < 3; ++c) excess[c] = double(rgb[c]) - double(static_cast<float>(rgb[c] * scale));
            const glm::dvec2 uv((x + 0.5) / map.width, (y + 0.5) / map.height);
            texels.push_back({latLongDirection(uv), excess * solidAngle, (lum - threshold) * solidAngle});
        }
    }
    EnvironmentLights result;
    if (texels.empty() || count <= 0) return result;
    for (const Cluster& c : medianCut(texels, {makeCluster(texels, 0, texels.size())}, size_t(count))) {
        result.lights.push_back(toLight(texels, c));
        // The same cut within the cluster, into kEnvironmentLightChildren parts; a part that
        // cannot split (one texel or one direction) stays whole, the unused places are empty.
        std::vector<Cluster> parts = medianCut(texels, {c}, size_t(kEnvironmentLightChildren));
        parts.resize(kEnvironmentLightChildren, Cluster{c.begin, c.begin, 0.0, c.centroid});
        for (const Cluster& part : parts) result.children.push_back(toLight(texels, part));
    }
    return result;
}

}  // namespace lw
