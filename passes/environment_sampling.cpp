#include "lightwarp/environment_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lightwarp/environment_cosine_power.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/shading.hpp"

namespace lw {
namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 texel(const ImageRGBA32F& image, uint32_t x, uint32_t y) {
    const float* t = &image.texels[(size_t(y) * image.width + x) * 4];
    return {t[0], t[1], t[2]};
}

double luminance(const float* rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

// Continuous inversion of a CDF with n + 1 entries (cdf[0] = 0, cdf[n] = 1): the position in
// [0, n) and the density of the piece it falls in.
std::pair<double, double> invertCdf(const double* cdf, uint32_t n, double xi) {
    const double* upper = std::upper_bound(cdf, cdf + n + 1, xi);
    const uint32_t piece = std::min<uint32_t>(static_cast<uint32_t>(std::max<std::ptrdiff_t>(upper - cdf - 1, 0)), n - 1);
    const double mass = cdf[piece + 1] - cdf[piece];
    const double within = mass > 0.0 ? std::clamp((xi - cdf[piece]) / mass, 0.0, 1.0) : 0.5;
    return {piece + within, mass * n};
}

std::vector<double> normalizedCdf(const double* weights, uint32_t n) {
    std::vector<double> cdf(n + 1, 0.0);
    for (uint32_t i = 0; i < n; ++i) cdf[i + 1] = cdf[i] + weights[i];
    for (double& value : cdf) value /= cdf[n];
    return cdf;
}

// Lambert and toon: their control variate is the cosine lobe, and all their MIS samples come from the map.
bool hasCosineLobe(const MaterialParams& m) { return m.kind == ShadingModel::Lambert || m.kind == ShadingModel::Toon; }

}  // namespace

MipChain::MipChain(std::vector<ImageRGBA32F> levels) : levels_(std::move(levels)) {
    if (levels_.empty()) throw Error("MipChain: no levels");
}

glm::dvec3 MipChain::bilinear(uint32_t levelIndex, glm::dvec2 uv) const {
    const ImageRGBA32F& image = levels_.at(levelIndex);
    return latLongBilinear(image.width, image.height, uv, [&](uint32_t x, uint32_t y) { return texel(image, x, y); });
}

glm::dvec3 MipChain::sampleLod(glm::dvec2 uv, double lod) const {
    const double clamped = std::clamp(lod, 0.0, double(levels() - 1));
    const auto base = static_cast<uint32_t>(std::floor(clamped));
    const double fraction = clamped - base;
    const glm::dvec3 lower = bilinear(base, uv);
    if (fraction == 0.0) return lower;
    return (1.0 - fraction) * lower + fraction * bilinear(base + 1, uv);
}

EnvironmentDistribution::EnvironmentDistribution(const ImageRGBA32F& map)
    : width_(map.width), height_(map.height), conditional_(size_t(map.height) * (map.width + 1)) {
    requireLatLong(map, "EnvironmentDistribution");
    double mean = 0.0;
    for (size_t i = 0; i < size_t(width_) * height_; ++i) mean += luminance(&map.texels[i * 4]);
    mean /= double(width_) * height_;
    const double floor = mean > 0.0 ? 0.01 * mean : 1.0;
    std::vector<double> rowWeights(height_);
    std::vector<double> weights(width_);
    for (uint32_t y = 0; y < height_; ++y) {
        double rowSum = 0.0;
        for (uint32_t x = 0; x < width_; ++x) {
            weights[x] = luminance(&map.texels[(size_t(y) * width_ + x) * 4]) + floor;
            rowSum += weights[x];
        }
        const std::vector<double> cdf = normalizedCdf(weights.data(), width_);
        std::copy(cdf.begin(), cdf.end(), conditional_.begin() + ptrdiff_t(y) * (width_ + 1));
        rowWeights[y] = rowSum * std::sin(kPi * (y + 0.5) / height_);
    }
    marginal_ = normalizedCdf(rowWeights.data(), height_);
    // The GPU reads the tables as floats (environmentTableBytes) for the densities of its BRDF
    // samples: the same rounded values here give the twin the same densities, and the pool's
    // samples the pieces of those tables.
    for (double& value : marginal_) value = double(float(value));
    for (double& value : conditional_) value = double(float(value));
}

EnvironmentDistribution::Sample EnvironmentDistribution::sample(glm::dvec2 xi) const {
    const auto [y, rowDensity] = invertCdf(marginal_.data(), height_, xi.y);
    const uint32_t row = std::min(static_cast<uint32_t>(y), height_ - 1);
    const auto [x, columnDensity] = invertCdf(&conditional_[size_t(row) * (width_ + 1)], width_, xi.x);
    const glm::dvec2 uv(x / width_, y / height_);
    return {uv, rowDensity * columnDensity / latLongJacobian(uv.y)};
}

double EnvironmentDistribution::pdf(glm::dvec2 uv) const {
    const uint32_t row = std::min(static_cast<uint32_t>(std::clamp(uv.y, 0.0, 1.0) * height_), height_ - 1);
    const uint32_t column = std::min(static_cast<uint32_t>((uv.x - std::floor(uv.x)) * width_), width_ - 1);
    const double* cdf = &conditional_[size_t(row) * (width_ + 1)];
    const double rowDensity = (marginal_[row + 1] - marginal_[row]) * height_;
    const double columnDensity = (cdf[column + 1] - cdf[column]) * width_;
    return rowDensity * columnDensity / latLongJacobian(uv.y);
}

EnvironmentPoolSample environmentPoolSample(const EnvironmentDistribution& distribution, uint32_t index, glm::uvec2 poolScramble,
                                            const std::function<glm::dvec3(glm::dvec2 uv)>& radiance) {
    const EnvironmentDistribution::Sample sample = distribution.sample(glm::dvec2(samplePoint(index, poolScramble)));
    if (!(sample.pdf > 0.0) || !std::isfinite(sample.pdf)) return {glm::dvec3(0.0, 0.0, 1.0), 0.0, glm::dvec3(0.0)};
    return {latLongDirection(sample.uv), sample.pdf, radiance(sample.uv)};
}

glm::uvec2 environmentPoolScramble(uint32_t seedOffset, uint32_t firstFrame, uint32_t accumulationIndex) {
    const uint32_t epoch = pcgHash(pcgHash(seedOffset ^ 0x27d4eb2fu) + firstFrame / kPoolFrames);
    const uint32_t hash = pcgHash(epoch + accumulationIndex / kPoolFrames);
    return {hash, pcgHash(hash)};
}

MisSampleCounts misSampleCounts(int count, const MaterialParams& m) {
    const int brdf = hasCosineLobe(m) ? 0 : count / 2;
    return {brdf, count - brdf};
}

int controlExponent(const MaterialParams& m) {
    if (hasCosineLobe(m)) return 1;
    if (m.kind != ShadingModel::Glossy || !(m.exponent <= std::sqrt(2.0) * kMaxCosinePowerExponent)) return 0;
    const int power = static_cast<int>(std::lround(std::log2(std::max(m.exponent, 1.0))));
    return 1 << std::clamp(power, 0, static_cast<int>(std::lround(std::log2(kMaxCosinePowerExponent))));
}

int environmentPoolBlockSize(EnvironmentForm form, int count, const MaterialParams& m) {
    if (m.kind == ShadingModel::Mirror || m.kind == ShadingModel::LitSphere || form == EnvironmentForm::Forward) return 0;
    return form == EnvironmentForm::Jacobian ? count : misSampleCounts(count, m).environment;
}

}  // namespace lw
