#include "lightwarp/reference/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lightwarp/error.hpp"

namespace lw::reference {

namespace {

void checkThreshold(double depthThreshold) {
    if (!(depthThreshold > 0.0)) throw Error("curvature reference: depth threshold must be positive");
}

// d/dx or d/dy of s at `centre` from its two axis neighbours `forward` (+x or +y) and
// `backward`; an index of -1 marks a neighbour outside the image.
bool axisDerivative(const SurfaceField& field, size_t centre, long forward, long backward, double depthThreshold,
                    glm::dvec2& derivative) {
    const bool hasForward = forward >= 0 && connected(field, centre, size_t(forward), depthThreshold);
    const bool hasBackward = backward >= 0 && connected(field, centre, size_t(backward), depthThreshold);
    if (hasForward && hasBackward) {
        derivative = (field.s[size_t(forward)] - field.s[size_t(backward)]) * 0.5;
    } else if (hasForward) {
        derivative = field.s[size_t(forward)] - field.s[centre];
    } else if (hasBackward) {
        derivative = field.s[centre] - field.s[size_t(backward)];
    } else {
        derivative = glm::dvec2(0.0);
    }
    return hasForward || hasBackward;
}

// Only full tensors (depth > 0) enter averages.
bool isFull(const TensorField& field, size_t p) { return field.depth[p] > 0.0; }

SymmetricTensor weighted(const SymmetricTensor& t, double w) { return {t.xx * w, t.xy * w, t.yy * w}; }

SymmetricTensor added(const SymmetricTensor& a, const SymmetricTensor& b) { return {a.xx + b.xx, a.xy + b.xy, a.yy + b.yy}; }

}  // namespace

SurfaceField surfaceFromGBuffer(const GBufferView& gbuffer) {
    const size_t count = size_t(gbuffer.width) * gbuffer.height;
    if (gbuffer.normalCoverage.size() != count || gbuffer.depth.size() != count)
        throw Error("curvature reference: G-buffer arrays do not match its size");
    SurfaceField field{gbuffer.width, gbuffer.height, std::vector<glm::dvec2>(count, glm::dvec2(0.0)),
                       std::vector<double>(count, 0.0), std::vector<uint8_t>(count, 0)};
    for (size_t p = 0; p < count; ++p) {
        const glm::vec4& n = gbuffer.normalCoverage[p];
        if (n.w > 0.5f && gbuffer.depth[p] > 0.0f) {
            field.s[p] = glm::dvec2(n.x, n.y);
            field.depth[p] = gbuffer.depth[p];
            field.covered[p] = 1;
        }
    }
    return field;
}

bool depthsConnected(double depthA, double depthB, double depthThreshold) {
    return std::abs(depthA - depthB) < depthThreshold * std::min(depthA, depthB);
}

bool connected(const SurfaceField& field, size_t a, size_t b, double depthThreshold) {
    return field.covered[a] && field.covered[b] && depthsConnected(field.depth[a], field.depth[b], depthThreshold);
}

TensorField curvatureTensor(const SurfaceField& field, double depthThreshold) {
    checkThreshold(depthThreshold);
    const size_t count = size_t(field.width) * field.height;
    TensorField result{field.width, field.height, std::vector<SymmetricTensor>(count), std::vector<double>(count, 0.0)};
    for (uint32_t j = 0; j < field.height; ++j) {
        for (uint32_t i = 0; i < field.width; ++i) {
            const size_t centre = field.index(i, j);
            if (!field.covered[centre]) continue;
            const long right = i + 1 < field.width ? long(field.index(i + 1, j)) : -1;
            const long left = i > 0 ? long(field.index(i - 1, j)) : -1;
            const long up = j > 0 ? long(field.index(i, j - 1)) : -1;  // +y is the row above
            const long down = j + 1 < field.height ? long(field.index(i, j + 1)) : -1;
            glm::dvec2 dsdx, dsdy;
            const bool hasX = axisDerivative(field, centre, right, left, depthThreshold, dsdx);
            const bool hasY = axisDerivative(field, centre, up, down, depthThreshold, dsdy);
            if (!hasX && !hasY) continue;
            result.tensor[centre] = {dsdx.x, 0.5 * (dsdy.x + dsdx.y), dsdy.y};
            result.depth[centre] = hasX && hasY ? field.depth[centre] : -field.depth[centre];
        }
    }
    return result;
}

TensorField diffusionPass(const TensorField& field, double depthThreshold) {
    checkThreshold(depthThreshold);
    constexpr double kBinomial[3] = {1.0, 2.0, 1.0};
    TensorField result = field;
    for (uint32_t j = 0; j < field.height; ++j) {
        for (uint32_t i = 0; i < field.width; ++i) {
            const size_t centre = field.index(i, j);
            if (field.depth[centre] == 0.0) continue;
            const double centreDepth = std::abs(field.depth[centre]);
            SymmetricTensor sum;
            double weightSum = 0.0;
            for (int dj = -1; dj <= 1; ++dj) {
                for (int di = -1; di <= 1; ++di) {
                    const long ni = long(i) + di;
                    const long nj = long(j) + dj;
                    if (ni < 0 || nj < 0 || ni >= long(field.width) || nj >= long(field.height)) continue;
                    const size_t neighbour = field.index(uint32_t(ni), uint32_t(nj));
                    if (!isFull(field, neighbour) || !depthsConnected(centreDepth, field.depth[neighbour], depthThreshold))
                        continue;
                    const double weight = kBinomial[di + 1] * kBinomial[dj + 1];
                    sum = added(sum, weighted(field.tensor[neighbour], weight));
                    weightSum += weight;
                }
            }
            // A full centre always counts itself; a partial one without full
            // neighbour stays as it is.
            if (!(weightSum > 0.0)) continue;
            result.tensor[centre] = weighted(sum, 1.0 / weightSum);
            result.depth[centre] = centreDepth;
        }
    }
    return result;
}

CurvatureSample eigenDecompose(const SymmetricTensor& t) {
    const double mean = 0.5 * (t.xx + t.yy);
    const double halfDifference = 0.5 * (t.xx - t.yy);
    const double radius = std::sqrt(halfDifference * halfDifference + t.xy * t.xy);
    // Angle of the eigenvector of the algebraically larger eigenvalue, in (-pi/2, pi/2];
    // atan2(0, 0) and the sign of a zero xy are left out of it on purpose (GLSL leaves them
    // undefined).
    double angle = t.xy != 0.0 ? 0.5 * std::atan2(2.0 * t.xy, t.xx - t.yy) : (t.xx >= t.yy ? 0.0 : 0.5 * std::numbers::pi);
    CurvatureSample sample;
    if (mean >= 0.0) {
        sample.kappaU = mean + radius;
        sample.kappaV = mean - radius;
    } else {
        // The smaller eigenvalue has the larger magnitude: u is the perpendicular direction,
        // turned back into (-pi/2, pi/2] so that u.x >= 0.
        sample.kappaU = mean - radius;
        sample.kappaV = mean + radius;
        angle += angle > 0.0 ? -0.5 * std::numbers::pi : 0.5 * std::numbers::pi;
    }
    sample.ux = std::cos(angle);
    sample.uy = std::sin(angle);
    return sample;
}

SymmetricTensor tensorFromSample(const CurvatureSample& c) {
    // v = perp(u) = (-u.y, u.x)
    return {c.kappaU * c.ux * c.ux + c.kappaV * c.uy * c.uy, (c.kappaU - c.kappaV) * c.ux * c.uy,
            c.kappaU * c.uy * c.uy + c.kappaV * c.ux * c.ux};
}

std::vector<CurvatureSample> curvatureSamples(const TensorField& field) {
    std::vector<CurvatureSample> samples(field.tensor.size());
    for (size_t p = 0; p < samples.size(); ++p)
        if (field.depth[p] != 0.0) samples[p] = eigenDecompose(field.tensor[p]);
    return samples;
}

TensorField downsample(const TensorField& fine, double depthThreshold) {
    checkThreshold(depthThreshold);
    // [1 3 3 1] / 8 per axis over the 4x4 children around the parent's centre: a box filter
    // would leave half the amplitude of 3-4 pixel features to alias into the coarse levels.
    constexpr double kTent[4] = {1.0, 3.0, 3.0, 1.0};
    const uint32_t width = (fine.width + 1) / 2;
    const uint32_t height = (fine.height + 1) / 2;
    const size_t count = size_t(width) * height;
    TensorField coarse{width, height, std::vector<SymmetricTensor>(count), std::vector<double>(count, 0.0)};
    for (uint32_t j = 0; j < height; ++j) {
        for (uint32_t i = 0; i < width; ++i) {
            // The front-most full child of the 2x2 block the parent stands for.
            double front = 0.0;
            for (uint32_t b = 0; b < 2; ++b)
                for (uint32_t a = 0; a < 2; ++a)
                    if (2 * i + a < fine.width && 2 * j + b < fine.height) {
                        const size_t child = fine.index(2 * i + a, 2 * j + b);
                        if (isFull(fine, child) && (front == 0.0 || fine.depth[child] < front)) front = fine.depth[child];
                    }
            if (front == 0.0) continue;
            SymmetricTensor tensor;
            double depth = 0.0;
            double weightSum = 0.0;
            for (int b = 0; b < 4; ++b) {
                for (int a = 0; a < 4; ++a) {
                    const long ci = 2 * long(i) - 1 + a;
                    const long cj = 2 * long(j) - 1 + b;
                    if (ci < 0 || cj < 0 || ci >= long(fine.width) || cj >= long(fine.height)) continue;
                    const size_t child = fine.index(uint32_t(ci), uint32_t(cj));
                    if (!isFull(fine, child) || !depthsConnected(fine.depth[child], front, depthThreshold)) continue;
                    const double weight = kTent[a] * kTent[b];
                    tensor = added(tensor, weighted(fine.tensor[child], weight));
                    depth += weight * fine.depth[child];
                    weightSum += weight;
                }
            }
            const size_t parent = coarse.index(i, j);
            coarse.tensor[parent] = weighted(tensor, 1.0 / weightSum);
            coarse.depth[parent] = depth / weightSum;
        }
    }
    return coarse;
}

bool upsampleTensor(const TensorField& level, int levelIndex, uint32_t i, uint32_t j, double pixelDepth, double depthThreshold,
                    SymmetricTensor& result) {
    // Level pixel I covers full-resolution pixels [I * 2^l, (I + 1) * 2^l): centres line up
    // at (i + 0.5) / 2^l = I + 0.5.
    const double scale = std::ldexp(1.0, -levelIndex);
    const double x = (i + 0.5) * scale - 0.5;
    const double y = (j + 0.5) * scale - 0.5;
    const double x0 = std::floor(x);
    const double y0 = std::floor(y);
    const double fx = x - x0;
    const double fy = y - y0;
    SymmetricTensor sum;
    double weightSum = 0.0;
    for (int b = 0; b < 2; ++b) {
        for (int a = 0; a < 2; ++a) {
            const long ti = long(x0) + a;
            const long tj = long(y0) + b;
            if (ti < 0 || tj < 0 || ti >= long(level.width) || tj >= long(level.height)) continue;
            const size_t tap = size_t(tj) * level.width + size_t(ti);
            if (!isFull(level, tap) || !depthsConnected(level.depth[tap], pixelDepth, depthThreshold)) continue;
            const double weight = (a ? fx : 1.0 - fx) * (b ? fy : 1.0 - fy);
            sum = added(sum, weighted(level.tensor[tap], weight));
            weightSum += weight;
        }
    }
    if (!(weightSum > 0.0)) return false;
    result = weighted(sum, 1.0 / weightSum);
    return true;
}

std::vector<CurvatureSample> curvatureDiffusion(const GBufferView& gbuffer, int passes, double depthThreshold) {
    if (passes < 0) throw Error("curvature reference: diffusion passes must be >= 0");
    TensorField field = curvatureTensor(surfaceFromGBuffer(gbuffer), depthThreshold);
    for (int pass = 0; pass < passes; ++pass) field = diffusionPass(field, depthThreshold);
    return curvatureSamples(field);
}

std::vector<CurvatureSample> curvaturePyramid(const GBufferView& gbuffer, double sigma, double depthThreshold) {
    const LevelBlend blend = levelBlend(sigma, topPyramidLevel(gbuffer.width, gbuffer.height));
    std::vector<TensorField> levels{curvatureTensor(surfaceFromGBuffer(gbuffer), depthThreshold)};
    while (int(levels.size()) <= blend.upper) levels.push_back(downsample(levels.back(), depthThreshold));
    const TensorField& base = levels[0];
    // A level >= 1 through upsampleTensor; level 0 is the pixel's own tensor when
    // full.
    const auto levelTensor = [&](int level, uint32_t i, uint32_t j, double depth, SymmetricTensor& result) {
        if (level >= 1) return upsampleTensor(levels[size_t(level)], level, i, j, depth, depthThreshold, result);
        result = base.tensor[base.index(i, j)];
        return isFull(base, base.index(i, j));
    };

    std::vector<CurvatureSample> samples(base.tensor.size());
    for (uint32_t j = 0; j < gbuffer.height; ++j) {
        for (uint32_t i = 0; i < gbuffer.width; ++i) {
            const size_t p = base.index(i, j);
            if (base.depth[p] == 0.0) continue;
            const double depth = std::abs(base.depth[p]);
            SymmetricTensor lowerTensor, upperTensor;
            const bool hasLower = levelTensor(blend.lower, i, j, depth, lowerTensor);
            const bool hasUpper = blend.upperWeight > 0.0 && levelTensor(blend.upper, i, j, depth, upperTensor);
            const double lowerWeight = hasLower ? 1.0 - blend.upperWeight : 0.0;
            const double upperWeight = hasUpper ? blend.upperWeight : 0.0;
            if (lowerWeight + upperWeight > 0.0) {
                samples[p] =
                    eigenDecompose(weighted(added(weighted(lowerTensor, lowerWeight), weighted(upperTensor, upperWeight)),
                                            1.0 / (lowerWeight + upperWeight)));
            } else {
                samples[p] = eigenDecompose(base.tensor[p]);
            }
        }
    }
    return samples;
}

}  // namespace lw::reference
