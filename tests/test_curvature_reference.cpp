// The CPU reference of the shape analysis against analytic ground truth: exact results
// on linear fields, the binomial variance, curvature of spheres, cylinders and bowls at
// several scales, scale selection on a two-scale height field, contours, and pyramid
// against diffusion at matched scale.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <random>

#include "curvature_scenes.hpp"
#include "lightwarp/curvature_reference.hpp"

namespace {

using namespace lw::reference;
using namespace lw::test;
constexpr double kThreshold = 0.03;

// Both scale paths at analysis scale sigma, with the width of their silhouette band.
struct ScaleMethod {
    const char* name;
    std::vector<CurvatureSample> (*run)(const GBufferView&, double sigma);
    double (*band)(double sigma);
};
const ScaleMethod kMethods[] = {
    {"diffusion",
     [](const GBufferView& g, double sigma) {
         return curvatureDiffusion(g, diffusionPassesForSigma(sigma), kThreshold);
     },
     diffusionBand},
    {"pyramid", [](const GBufferView& g, double sigma) { return curvaturePyramid(g, sigma, kThreshold); },
     pyramidBand},
};

TEST(CurvatureReference, EigenDecompositionReconstructsOrdersAndNormalizes) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    std::vector<SymmetricTensor> tensors{{0, 0, 0}, {1, 0, 1}, {-2, 0, -2}, {0, 0, 3}, {-1, 0, 2}, {2, 0, -3}, {0, 1, 0}};
    for (int n = 0; n < 20000; ++n)
        tensors.push_back({random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)});
    for (const SymmetricTensor& t : tensors) {
        const CurvatureSample c = eigenDecompose(t);
        EXPECT_GE(std::abs(c.kappaU), std::abs(c.kappaV));
        EXPECT_NEAR(std::hypot(c.ux, c.uy), 1.0, 1e-12);
        EXPECT_GE(c.ux, 0.0);
        // H u = kappa_u u
        EXPECT_NEAR(t.xx * c.ux + t.xy * c.uy, c.kappaU * c.ux, 1e-12);
        EXPECT_NEAR(t.xy * c.ux + t.yy * c.uy, c.kappaU * c.uy, 1e-12);
        const SymmetricTensor back = tensorFromSample(c);
        EXPECT_NEAR(back.xx, t.xx, 1e-12);
        EXPECT_NEAR(back.xy, t.xy, 1e-12);
        EXPECT_NEAR(back.yy, t.yy, 1e-12);
    }
}

TEST(CurvatureReference, TensorIsExactOnLinearFieldsWithContoursAndHoles) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const double a = random.uniform(-0.05, 0.05), b = random.uniform(-0.05, 0.05);
    const double c = random.uniform(-0.05, 0.05), d = random.uniform(-0.05, 0.05);
    // s = (a x + b y, c x + d y) on two depth layers with random holes: one-sided and central
    // differences are both exact on a linear field, so every pixel with a connected
    // neighbour must hold exactly the analytic tensor.
    const uint32_t width = 37, height = 29;
    GBufferView g{width, height, std::vector<glm::vec4>(width * height, glm::vec4(0.0f)),
                  std::vector<float>(width * height, 0.0f)};
    for (uint32_t j = 0; j < height; ++j)
        for (uint32_t i = 0; i < width; ++i) {
            if (random.uniform(0, 1) < 0.2) continue;
            const double x = pixelX(i, width), y = pixelY(j, height);
            g.normalCoverage[j * width + i] = glm::vec4(float(a * x + b * y), float(c * x + d * y), 0.5f, 1.0f);
            g.depth[j * width + i] = random.uniform(0, 1) < 0.5 ? 10.0f : 20.0f;
        }
    const SurfaceField field = surfaceFromGBuffer(g);
    const TensorField tensors = curvatureTensor(field, kThreshold, 0.5);
    int isolated = 0;
    for (uint32_t j = 0; j < height; ++j)
        for (uint32_t i = 0; i < width; ++i) {
            const size_t p = j * width + i;
            if (!field.covered[p]) {
                EXPECT_EQ(tensors.depth[p], 0.0);
                continue;
            }
            const auto connects = [&](int di, int dj) {
                const long ni = long(i) + di, nj = long(j) + dj;
                return ni >= 0 && nj >= 0 && ni < long(width) && nj < long(height) &&
                       field.covered[nj * width + ni] && field.depth[nj * width + ni] == field.depth[p];
            };
            const bool hasX = connects(1, 0) || connects(-1, 0), hasY = connects(0, 1) || connects(0, -1);
            if (!hasX && !hasY) {
                ++isolated;
                EXPECT_EQ(tensors.depth[p], 0.0);
                continue;
            }
            // An axis without connected neighbour has derivative 0. Inputs are floats: 1e-6
            // covers their rounding over a difference of 1 pixel.
            EXPECT_NEAR(tensors.tensor[p].xx, hasX ? 0.5 * a : 0.0, 1e-6);
            EXPECT_NEAR(tensors.tensor[p].xy, 0.5 * 0.5 * ((hasY ? b : 0.0) + (hasX ? c : 0.0)), 1e-6);
            EXPECT_NEAR(tensors.tensor[p].yy, hasY ? 0.5 * d : 0.0, 1e-6);
        }
    const auto samples = curvatureSamples(tensors);
    for (size_t p = 0; p < samples.size(); ++p) EXPECT_TRUE(tensors.depth[p] > 0.0 || isZero(samples[p]));
    RecordProperty("isolated_pixels", isolated);
}

TEST(CurvatureReference, DiffusionGrowsVarianceByHalfPixelPerAxisPerPass) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // An impulse of s.x on a connected plane: after k passes its spread is the k-fold
    // binomial, variance k / 2 per axis, mean at the impulse, total preserved.
    const int passes = 1 + int(random.uniform(0, 12));
    const uint32_t size = 41;
    const uint32_t ci = 20 + uint32_t(random.uniform(-3, 3)), cj = 20 + uint32_t(random.uniform(-3, 3));
    GBufferView g{size, size, std::vector<glm::vec4>(size * size, glm::vec4(0, 0, 1, 1)),
                  std::vector<float>(size * size, 5.0f)};
    g.normalCoverage[cj * size + ci].x = 1.0f;
    SurfaceField field = surfaceFromGBuffer(g);
    for (int k = 0; k < passes; ++k) field = diffusionPass(field, kThreshold);
    double total = 0, mi = 0, mj = 0, vi = 0, vj = 0, cov = 0;
    for (uint32_t j = 0; j < size; ++j)
        for (uint32_t i = 0; i < size; ++i) {
            const double w = field.s[j * size + i].x;
            total += w;
            mi += w * (double(i) - ci);
            mj += w * (double(j) - cj);
            vi += w * std::pow(double(i) - ci, 2);
            vj += w * std::pow(double(j) - cj, 2);
            cov += w * (double(i) - ci) * (double(j) - cj);
        }
    EXPECT_NEAR(total, 1.0, 1e-12);
    EXPECT_NEAR(mi, 0.0, 1e-12);
    EXPECT_NEAR(mj, 0.0, 1e-12);
    EXPECT_NEAR(vi, 0.5 * passes, 1e-10);
    EXPECT_NEAR(vj, 0.5 * passes, 1e-10);
    EXPECT_NEAR(cov, 0.0, 1e-12);
}

TEST(CurvatureReference, DiffusionNeverMixesAcrossContours) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // Two constant regions on different depth layers in a random pattern: each keeps its
    // own value exactly, whatever the number of passes.
    const glm::dvec2 front(random.uniform(-1, 1), random.uniform(-1, 1));
    const glm::dvec2 back(random.uniform(-1, 1), random.uniform(-1, 1));
    const uint32_t width = 31, height = 23;
    GBufferView g{width, height, std::vector<glm::vec4>(width * height, glm::vec4(0.0f)),
                  std::vector<float>(width * height, 0.0f)};
    for (size_t p = 0; p < g.depth.size(); ++p) {
        const double u = random.uniform(0, 1);
        if (u < 0.15) continue;
        const bool isFront = u < 0.6;
        const glm::dvec2 s = isFront ? front : back;
        g.normalCoverage[p] = glm::vec4(float(s.x), float(s.y), 0.0f, 1.0f);
        g.depth[p] = isFront ? 3.0f : 3.3f;  // relative gap 10 %, threshold 3 %
    }
    SurfaceField field = surfaceFromGBuffer(g);
    for (int k = 0; k < 7; ++k) field = diffusionPass(field, kThreshold);
    for (size_t p = 0; p < g.depth.size(); ++p) {
        if (!field.covered[p]) {
            EXPECT_EQ(field.s[p], glm::dvec2(0.0));
            continue;
        }
        const glm::dvec2 expected = glm::dvec2(glm::vec2(field.depth[p] < 3.1 ? front : back));
        EXPECT_NEAR(field.s[p].x, expected.x, 1e-12);
        EXPECT_NEAR(field.s[p].y, expected.y, 1e-12);
    }
}

TEST(CurvatureReference, DownsampleAveragesTheFrontLayerOfEachBlock) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // Each pixel is uncovered, on a front layer (depth ~1) or a back layer (depth ~2). The
    // parent of a 2x2 block takes the layer of its front-most child and averages that
    // layer's pixels of the 4x4 children around it with [1 3 3 1] / 8 weights per axis.
    // Odd sizes exercise the ceil edge.
    const uint32_t width = 33, height = 19;
    GBufferView g{width, height, std::vector<glm::vec4>(width * height, glm::vec4(0.0f)),
                  std::vector<float>(width * height, 0.0f)};
    std::vector<int> layer(width * height, -1);
    for (size_t p = 0; p < layer.size(); ++p) {
        const double u = random.uniform(0, 1);
        if (u < 0.2) continue;
        layer[p] = u < 0.5 ? 0 : 1;
        g.normalCoverage[p] = glm::vec4(float(random.uniform(-1, 1)), float(random.uniform(-1, 1)), 0.0f, 1.0f);
        g.depth[p] = float((layer[p] + 1) * random.uniform(1.0, 1.01));
    }
    const auto layerAt = [&](long i, long j) {
        return i < 0 || j < 0 || i >= long(width) || j >= long(height) ? -1 : layer[size_t(j) * width + size_t(i)];
    };
    const SurfaceField fine = surfaceFromGBuffer(g);
    const SurfaceField coarse = downsample(fine, kThreshold);
    ASSERT_EQ(coarse.width, 17u);
    ASSERT_EQ(coarse.height, 10u);
    const double tent[4] = {1, 3, 3, 1};
    for (uint32_t j = 0; j < coarse.height; ++j)
        for (uint32_t i = 0; i < coarse.width; ++i) {
            int frontLayer = 2;
            for (long b = 0; b < 2; ++b)
                for (long a = 0; a < 2; ++a)
                    if (layerAt(2 * i + a, 2 * j + b) >= 0) frontLayer = std::min(frontLayer, layerAt(2 * i + a, 2 * j + b));
            const size_t parent = coarse.index(i, j);
            if (frontLayer == 2) {
                EXPECT_FALSE(coarse.covered[parent]);
                continue;
            }
            glm::dvec2 s(0.0);
            double depth = 0.0, weights = 0.0;
            for (long b = 0; b < 4; ++b)
                for (long a = 0; a < 4; ++a) {
                    const long ci = 2 * long(i) - 1 + a, cj = 2 * long(j) - 1 + b;
                    if (layerAt(ci, cj) != frontLayer) continue;
                    const size_t child = fine.index(uint32_t(ci), uint32_t(cj));
                    s += tent[a] * tent[b] * fine.s[child];
                    depth += tent[a] * tent[b] * fine.depth[child];
                    weights += tent[a] * tent[b];
                }
            ASSERT_TRUE(coarse.covered[parent]);
            EXPECT_NEAR(coarse.s[parent].x, s.x / weights, 1e-12);
            EXPECT_NEAR(coarse.s[parent].y, s.y / weights, 1e-12);
            EXPECT_NEAR(coarse.depth[parent], depth / weights, 1e-12);
        }
}

TEST(CurvatureReference, LevelBlendMatchesTheRequestedVariance) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    EXPECT_EQ(topPyramidLevel(800, 600), 8);
    EXPECT_EQ(topPyramidLevel(3, 3), 0);
    EXPECT_EQ(topPyramidLevel(4, 9), 1);
    EXPECT_EQ(diffusionPassesForSigma(3.0), 18);
    for (int n = 0; n < 1000; ++n) {
        const double sigma = random.uniform(0.0, levelSigma(6));
        const LevelBlend blend = levelBlend(sigma, 6);
        ASSERT_EQ(blend.upper, blend.lower + 1);
        EXPECT_LE(levelSigma(blend.lower), sigma);
        EXPECT_GT(levelSigma(blend.upper), sigma);
        EXPECT_GE(blend.upperWeight, 0.0);
        EXPECT_LT(blend.upperWeight, 1.0);
        const double variance = (1.0 - blend.upperWeight) * std::pow(levelSigma(blend.lower), 2) +
                                blend.upperWeight * std::pow(levelSigma(blend.upper), 2);
        EXPECT_NEAR(variance, sigma * sigma, 1e-9 * (1.0 + sigma * sigma));
    }
    const LevelBlend clamped = levelBlend(2.0 * levelSigma(6), 6);
    EXPECT_EQ(clamped.lower, 6);
    EXPECT_EQ(clamped.upperWeight, 0.0);
}

TEST(CurvatureReference, SphereHasCurvatureOneOverRadiusAtEveryScale) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const double radius = random.uniform(60, 80), cx = random.uniform(-3, 3), cy = random.uniform(-3, 3);
    const uint32_t width = 200, height = 190;
    const GBufferView g = makeGBuffer(width, height, [&](double x, double y) {
        return spherePoint(x, y, radius, cx, cy, 4.0 * radius);
    });
    for (const ScaleMethod& method : kMethods) {
        for (double sigma : {0.0, 1.0, 2.5, 5.0}) {
            SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
            const auto curvature = method.run(g, sigma);
            const double band = method.band(sigma);
            double worst = 0.0;
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    const size_t p = size_t(j) * width + i;
                    const double inside = distanceToCircle(pixelX(i, width), pixelY(j, height), radius, cx, cy);
                    if (inside <= 0.0) {
                        EXPECT_TRUE(isZero(curvature[p]));
                        continue;
                    }
                    if (inside < band) continue;
                    worst = std::max({worst, std::abs(curvature[p].kappaU * radius - 1.0),
                                      std::abs(curvature[p].kappaV * radius - 1.0)});
                }
            EXPECT_LT(worst, 0.02);
            RecordProperty(std::string(method.name) + "_sigma_" + std::to_string(sigma), std::to_string(worst));
        }
    }
}

TEST(CurvatureReference, CylinderCurvesAcrossItsAxisOnly) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const double radius = random.uniform(50, 70), cx = random.uniform(-3, 3);
    const uint32_t width = 180, height = 160;
    const GBufferView g = makeGBuffer(width, height, [&](double x, double) { return cylinderPoint(x, radius, cx, 3.0 * radius); });
    for (const ScaleMethod& method : kMethods) {
        for (double sigma : {0.0, 1.5, 4.0}) {
            SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
            const auto curvature = method.run(g, sigma);
            const double band = method.band(sigma);
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    // The image's top and bottom rows are boundaries too, and the corners where
                    // they meet the silhouette bend the result further.
                    if (radius - std::abs(pixelX(i, width) - cx) < band || std::min(j, height - 1 - j) < 2 * band)
                        continue;
                    const CurvatureSample& c = curvature[size_t(j) * width + i];
                    ASSERT_NEAR(c.kappaU * radius, 1.0, 0.02) << i << "," << j;
                    ASSERT_NEAR(c.kappaV * radius, 0.0, 0.02) << i << "," << j;
                    ASSERT_GT(std::abs(c.ux), std::cos(2.0 * std::numbers::pi / 180.0)) << i << "," << j;
                }
        }
    }
}

TEST(CurvatureReference, BowlHasNegativeCurvature) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const double radius = random.uniform(60, 80), cx = random.uniform(-3, 3), cy = random.uniform(-3, 3);
    const uint32_t width = 180, height = 180;
    const GBufferView g = makeGBuffer(width, height, [&](double x, double y) {
        return spherePoint(x, y, radius, cx, cy, 3.0 * radius, true);
    });
    for (const ScaleMethod& method : kMethods) {
        for (double sigma : {0.0, 3.0}) {
            SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
            const auto curvature = method.run(g, sigma);
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    if (distanceToCircle(pixelX(i, width), pixelY(j, height), radius, cx, cy) < method.band(sigma))
                        continue;
                    const CurvatureSample& c = curvature[size_t(j) * width + i];
                    ASSERT_NEAR(c.kappaU * radius, -1.0, 0.02) << i << "," << j;
                    ASSERT_NEAR(c.kappaV * radius, -1.0, 0.02) << i << "," << j;
                }
        }
    }
}

TEST(CurvatureReference, LargeScaleKeepsTheUndulationAndDropsTheBumps) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const TwoScaleField field = randomTwoScaleField(random);
    const uint32_t width = 160, height = 160;
    const GBufferView g = field.render(width, height);
    const double margin = 16.0;  // image-border band: one-sided smoothing there
    const auto rmsComponents = [&](const std::vector<CurvatureSample>& c) {
        double xx = 0, yy = 0;
        int n = 0;
        for (uint32_t j = uint32_t(margin); j < height - margin; ++j)
            for (uint32_t i = uint32_t(margin); i < width - margin; ++i) {
                const SymmetricTensor t = tensorFromSample(c[size_t(j) * width + i]);
                xx += t.xx * t.xx;
                yy += t.yy * t.yy;
                ++n;
            }
        return std::pair{std::sqrt(xx / n), std::sqrt(yy / n)};
    };
    for (const ScaleMethod& method : kMethods) {
        SCOPED_TRACE(method.name);
        const auto [bumps0, undulation0] = rmsComponents(method.run(g, 0.0));
        const auto [bumps4, undulation4] = rmsComponents(method.run(g, 4.0));
        // sigma = 0: the bumps' peak curvature A1 (2 pi / P1)^2 up to the central
        // difference's sin(w) / w, RMS = peak / sqrt 2.
        const double ws = 2 * std::numbers::pi / field.smallPeriod;
        EXPECT_NEAR(bumps0, field.smallAmplitude * ws * ws / std::sqrt(2.0) * std::sin(ws) / ws, 0.05 * bumps0);
        EXPECT_LT(bumps4, 0.1 * bumps0);
        EXPECT_GT(undulation4, 0.9 * undulation0);
        RecordProperty(std::string(method.name) + "_bumps_ratio", std::to_string(bumps4 / bumps0));
        RecordProperty(std::string(method.name) + "_undulation_ratio", std::to_string(undulation4 / undulation0));
    }
}

TEST(CurvatureReference, OccludingContourCreatesNoCurvature) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // A front sphere overlapping a larger one well behind it (relative gap > 20 %).
    const double frontRadius = random.uniform(40, 50), backRadius = random.uniform(60, 70);
    const double fx = random.uniform(-35, -25), bx = random.uniform(20, 30), cy = random.uniform(-5, 5);
    const uint32_t width = 240, height = 180;
    const GBufferView g = makeGBuffer(width, height, [&](double x, double y) {
        if (auto front = spherePoint(x, y, frontRadius, fx, cy, 4.0 * frontRadius)) return front;
        return spherePoint(x, y, backRadius, bx, cy, 4.0 * frontRadius * 1.7);
    });
    const double bound = 1.0 / frontRadius;
    for (const ScaleMethod& method : kMethods) {
        for (double sigma : {0.0, 2.0, 5.0}) {
            SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
            const auto curvature = method.run(g, sigma);
            double worst = 0.0;
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    const double x = pixelX(i, width), y = pixelY(j, height);
                    // Along the front sphere's outline where it occludes the back sphere.
                    const double toContour = std::abs(distanceToCircle(x, y, frontRadius, fx, cy));
                    if (toContour > method.band(sigma) || distanceToCircle(x, y, backRadius, bx, cy) < method.band(sigma))
                        continue;
                    worst = std::max(worst, std::abs(curvature[size_t(j) * width + i].kappaU) / bound);
                }
            // The front sphere's own staircase rim is in the band and bends its curvature by
            // up to ~15 %; a difference across the contour would give ~1 / pixel, R times more.
            EXPECT_LT(worst, 1.25);
            RecordProperty(std::string(method.name) + "_sigma_" + std::to_string(sigma), std::to_string(worst));
        }
    }
}

TEST(CurvatureReference, PyramidMatchesDiffusionAtTheSameScale) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const uint32_t width = 160, height = 160;
    const double radius = random.uniform(55, 70);
    const GBufferView sphere = makeGBuffer(width, height, [&](double x, double y) {
        return spherePoint(x, y, radius, 0.0, 0.0, 4.0 * radius);
    });
    const GBufferView bumps = randomTwoScaleField(random).render(width, height);
    for (double sigma : {1.0, 2.0, 3.0, 6.0}) {
        SCOPED_TRACE("sigma " + std::to_string(sigma));
        const int passes = diffusionPassesForSigma(sigma);
        const double matchedSigma = std::sqrt(passes / 2.0);
        std::vector<size_t> spherePixels, bumpPixels;
        for (uint32_t j = 0; j < height; ++j)
            for (uint32_t i = 0; i < width; ++i) {
                if (distanceToCircle(pixelX(i, width), pixelY(j, height), radius, 0, 0) > 0)
                    spherePixels.push_back(j * width + i);
                if (std::min({i, j, width - 1 - i, height - 1 - j}) >= 3.0 * sigma + 2.0)
                    bumpPixels.push_back(j * width + i);
            }
        const double sphereError = relativeRms(curvaturePyramid(sphere, matchedSigma, kThreshold),
                                               curvatureDiffusion(sphere, passes, kThreshold), spherePixels);
        const double bumpError = relativeRms(curvaturePyramid(bumps, matchedSigma, kThreshold),
                                             curvatureDiffusion(bumps, passes, kThreshold), bumpPixels);
        // Measured 0.01-0.21: the rims (sphere, all pixels kept) and, between two levels,
        // the mix of two kernels, which lets more of a feature much smaller than sigma
        // through than a Gaussian does (bumps at sigma 2-3).
        EXPECT_LT(sphereError, 0.25);
        EXPECT_LT(bumpError, 0.25);
        RecordProperty("sphere_sigma_" + std::to_string(sigma), std::to_string(sphereError));
        RecordProperty("bumps_sigma_" + std::to_string(sigma), std::to_string(bumpError));
    }
}

TEST(CurvatureReference, RotatingTheImageRotatesTheTensor) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // A random smooth height field with holes and a depth step, rotated by 90 degrees
    // counter-clockwise: pixel (i, j) moves to (j, W - 1 - i), s to (-s.y, s.x), and the
    // tensor to R H R^T. Side 128 keeps the pyramid's 2x2 blocks onto themselves.
    const uint32_t size = 128;
    struct Wave {
        double kx, ky, amplitude, phase;
    };
    std::vector<Wave> waves;
    for (int n = 0; n < 6; ++n) {
        const double period = random.uniform(10, 60), angle = random.uniform(0, 2 * std::numbers::pi);
        const double k = 2 * std::numbers::pi / period;
        waves.push_back({k * std::cos(angle), k * std::sin(angle), 0.05 / k, random.uniform(0, 2 * std::numbers::pi)});
    }
    const double holeX = random.uniform(-30, 30), holeY = random.uniform(-30, 30);
    const auto surface = [&](double x, double y) -> std::optional<SurfacePoint> {
        if (std::hypot(x - holeX, y - holeY) < 9.0) return std::nullopt;
        double h = 0, hx = 0, hy = 0;
        for (const Wave& w : waves) {
            const double phase = w.kx * x + w.ky * y + w.phase;
            h += w.amplitude * std::sin(phase);
            hx += w.amplitude * w.kx * std::cos(phase);
            hy += w.amplitude * w.ky * std::cos(phase);
        }
        return heightPoint(h, hx, hy, x + y > 20.0 ? 500.0 : 600.0);
    };
    const GBufferView original = makeGBuffer(size, size, surface);
    GBufferView rotated = original;
    for (uint32_t j = 0; j < size; ++j)
        for (uint32_t i = 0; i < size; ++i) {
            const glm::vec4 n = original.normalCoverage[j * size + i];
            rotated.normalCoverage[(size - 1 - i) * size + j] = glm::vec4(-n.y, n.x, n.z, n.w);
            rotated.depth[(size - 1 - i) * size + j] = original.depth[j * size + i];
        }
    for (const ScaleMethod& method : kMethods) {
        const double sigma = random.uniform(0.5, 6.0);
        SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
        const auto before = method.run(original, sigma);
        const auto after = method.run(rotated, sigma);
        for (uint32_t j = 0; j < size; ++j)
            for (uint32_t i = 0; i < size; ++i) {
                const SymmetricTensor h = tensorFromSample(before[j * size + i]);
                const SymmetricTensor r = tensorFromSample(after[(size - 1 - i) * size + j]);
                // R = [[0, -1], [1, 0]]: R H R^T = [[yy, -xy], [-xy, xx]]
                ASSERT_NEAR(r.xx, h.yy, 1e-9) << i << "," << j;
                ASSERT_NEAR(r.xy, -h.xy, 1e-9) << i << "," << j;
                ASSERT_NEAR(r.yy, h.xx, 1e-9) << i << "," << j;
            }
    }
}

TEST(CurvatureReference, IsolatedPixelIsFlaggedAndBackgroundIsZero) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const uint32_t width = 24, height = 20;
    GBufferView g{width, height, std::vector<glm::vec4>(width * height, glm::vec4(0.0f)),
                  std::vector<float>(width * height, 0.0f)};
    const uint32_t i = uint32_t(random.uniform(0, width)), j = uint32_t(random.uniform(0, height));
    g.normalCoverage[j * width + i] = glm::vec4(0.6f, 0.0f, 0.8f, 1.0f);
    g.depth[j * width + i] = 2.0f;
    for (const ScaleMethod& method : kMethods) {
        SCOPED_TRACE(method.name);
        for (const CurvatureSample& c : method.run(g, random.uniform(0, 4))) EXPECT_TRUE(isZero(c));
    }
}

}  // namespace
