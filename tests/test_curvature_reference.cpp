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
#include "lightwarp/curvature_scale.hpp"
#include "lightwarp/reference/curvature.hpp"

namespace {

using namespace lw::reference;
using namespace lw::test;
// The analysis scale is the runtime's (ShapeAnalysis builds its passes from it).
using lw::diffusionPassesForSigma;
using lw::diffusionReach;
using lw::LevelBlend;
using lw::levelBlend;
using lw::levelSigma;
using lw::pyramidReach;
using lw::topPyramidLevel;
constexpr double kThreshold = 0.03;

// Both scale paths at analysis scale sigma.
struct ScaleMethod {
    const char* name;
    std::vector<CurvatureSample> (*run)(const GBufferView&, double sigma);
};
const ScaleMethod kMethods[] = {
    {"diffusion",
     [](const GBufferView& g, double sigma) { return curvatureDiffusion(g, diffusionPassesForSigma(sigma), kThreshold); }},
    {"pyramid", [](const GBufferView& g, double sigma) { return curvaturePyramid(g, sigma, kThreshold); }},
};

TEST(CurvatureReference, EigenDecompositionReconstructsOrdersAndNormalizes) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    std::vector<SymmetricTensor> tensors{{0, 0, 0}, {1, 0, 1}, {-2, 0, -2}, {0, 0, 3}, {-1, 0, 2}, {2, 0, -3}, {0, 1, 0}};
    for (int n = 0; n < 20000; ++n) tensors.push_back({random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)});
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
    const TensorField tensors = curvatureTensor(field, kThreshold);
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
                return ni >= 0 && nj >= 0 && ni < long(width) && nj < long(height) && field.covered[nj * width + ni] &&
                       field.depth[nj * width + ni] == field.depth[p];
            };
            const bool hasX = connects(1, 0) || connects(-1, 0), hasY = connects(0, 1) || connects(0, -1);
            if (!hasX && !hasY) {
                ++isolated;
                EXPECT_EQ(tensors.depth[p], 0.0);
                continue;
            }
            // An axis without connected neighbour has derivative 0 and makes the
            // tensor partial (negative depth). Inputs are floats: 1e-6 covers their
            // rounding over 1 pixel.
            EXPECT_EQ(tensors.depth[p], hasX && hasY ? field.depth[p] : -field.depth[p]);
            EXPECT_NEAR(tensors.tensor[p].xx, hasX ? a : 0.0, 1e-6);
            EXPECT_NEAR(tensors.tensor[p].xy, 0.5 * ((hasY ? b : 0.0) + (hasX ? c : 0.0)), 1e-6);
            EXPECT_NEAR(tensors.tensor[p].yy, hasY ? d : 0.0, 1e-6);
        }
    const auto samples = curvatureSamples(tensors);
    for (size_t p = 0; p < samples.size(); ++p) EXPECT_NE(tensors.depth[p] == 0.0, !isZero(samples[p]));
    RecordProperty("isolated_pixels", isolated);
}

// A tensor field of `width` x `height` with no tensor anywhere.
TensorField emptyTensors(uint32_t width, uint32_t height) {
    return {width, height, std::vector<SymmetricTensor>(size_t(width) * height),
            std::vector<double>(size_t(width) * height, 0.0)};
}

TEST(CurvatureReference, DiffusionGrowsVarianceByHalfPixelPerAxisPerPass) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // An impulse of H.xx on a connected plane of full tensors: after k passes its
    // spread is the k-fold binomial, variance k / 2 per axis, mean at the
    // impulse, total preserved.
    const int passes = 1 + int(random.uniform(0, 12));
    const uint32_t size = 41;
    const uint32_t ci = 20 + uint32_t(random.uniform(-3, 3)), cj = 20 + uint32_t(random.uniform(-3, 3));
    TensorField field = emptyTensors(size, size);
    std::fill(field.depth.begin(), field.depth.end(), 5.0);
    field.tensor[field.index(ci, cj)].xx = 1.0;
    for (int k = 0; k < passes; ++k) field = diffusionPass(field, kThreshold);
    double total = 0, mi = 0, mj = 0, vi = 0, vj = 0, cov = 0;
    for (uint32_t j = 0; j < size; ++j)
        for (uint32_t i = 0; i < size; ++i) {
            const double w = field.tensor[field.index(i, j)].xx;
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

// Two depth layers in a random pattern with holes; each covered pixel holds a
// random tensor, full or (one in five) partial.
struct LayeredTensors {
    TensorField field;
    std::vector<int> layer;  // -1: no tensor

    int at(long i, long j) const {
        return i < 0 || j < 0 || i >= long(field.width) || j >= long(field.height) ? -1
                                                                                   : layer[field.index(uint32_t(i), uint32_t(j))];
    }
    bool full(long i, long j) const { return at(i, j) >= 0 && field.depth[field.index(uint32_t(i), uint32_t(j))] > 0.0; }
};

LayeredTensors randomLayeredTensors(Seeded& random, uint32_t width, uint32_t height,
                                    const std::function<SymmetricTensor(int layer)>& tensorOfLayer) {
    LayeredTensors result{emptyTensors(width, height), std::vector<int>(size_t(width) * height, -1)};
    for (size_t p = 0; p < result.layer.size(); ++p) {
        const double u = random.uniform(0, 1);
        if (u < 0.15) continue;
        result.layer[p] = u < 0.55 ? 0 : 1;
        // Depths within 1 % on a layer (connected at 3 %), layers 2x apart (never
        // connected).
        const double depth = (result.layer[p] + 1) * random.uniform(1.0, 1.01);
        const bool partial = random.uniform(0, 1) < 0.2;
        result.field.depth[p] = partial ? -depth : depth;
        result.field.tensor[p] = partial ? SymmetricTensor{random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)}
                                         : tensorOfLayer(result.layer[p]);
    }
    return result;
}

bool sameTensor(const SymmetricTensor& a, const SymmetricTensor& b, double tolerance) {
    return std::abs(a.xx - b.xx) <= tolerance && std::abs(a.xy - b.xy) <= tolerance && std::abs(a.yy - b.yy) <= tolerance;
}

TEST(CurvatureReference, DiffusionNeverMixesAcrossContoursAndKeepsAConstantTensor) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // A constant full tensor per layer, partial pixels holding junk: every pass
    // keeps each layer's constant exactly on whatever one-sided support a pixel
    // has, never mixes the layers, and never averages a partial tensor. A partial
    // pixel takes its layer's constant once a full connected neighbour reaches it
    // and keeps its own tensor before.
    const SymmetricTensor constants[2] = {{random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)},
                                          {random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)}};
    const uint32_t width = 31, height = 23;
    const LayeredTensors start = randomLayeredTensors(random, width, height, [&](int layer) { return constants[layer]; });
    TensorField field = start.field;
    for (int k = 0; k < 7; ++k) field = diffusionPass(field, kThreshold);
    for (uint32_t j = 0; j < height; ++j)
        for (uint32_t i = 0; i < width; ++i) {
            const size_t p = field.index(i, j);
            const int layer = start.at(i, j);
            if (layer < 0) {
                EXPECT_EQ(field.depth[p], 0.0);
                continue;
            }
            bool fullNeighbour = false;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di)
                    fullNeighbour |= start.full(long(i) + di, long(j) + dj) && start.at(long(i) + di, long(j) + dj) == layer;
            EXPECT_EQ(std::abs(field.depth[p]), std::abs(start.field.depth[p]));
            if (field.depth[p] > 0.0) {
                EXPECT_TRUE(sameTensor(field.tensor[p], constants[layer], 1e-12)) << i << "," << j;
            } else {
                EXPECT_FALSE(fullNeighbour) << i << "," << j;
                EXPECT_TRUE(sameTensor(field.tensor[p], start.field.tensor[p], 0.0)) << i << "," << j;
            }
        }
}

TEST(CurvatureReference, DownsampleAveragesTheFullTensorsOfTheFrontLayerOfEachBlock) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // The parent of a 2x2 block takes the layer of its front-most full child and
    // averages that layer's full tensors of the 4x4 children around it with [1 3
    // 3 1] / 8 weights per axis; partial tensors never count. Odd sizes exercise
    // the ceil edge.
    const uint32_t width = 33, height = 19;
    const LayeredTensors fine = randomLayeredTensors(random, width, height, [&](int) {
        return SymmetricTensor{random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)};
    });
    const TensorField coarse = downsample(fine.field, kThreshold);
    ASSERT_EQ(coarse.width, 17u);
    ASSERT_EQ(coarse.height, 10u);
    const double tent[4] = {1, 3, 3, 1};
    for (uint32_t j = 0; j < coarse.height; ++j)
        for (uint32_t i = 0; i < coarse.width; ++i) {
            int frontLayer = 2;
            for (long b = 0; b < 2; ++b)
                for (long a = 0; a < 2; ++a)
                    if (fine.full(2 * i + a, 2 * j + b)) frontLayer = std::min(frontLayer, fine.at(2 * i + a, 2 * j + b));
            const size_t parent = coarse.index(i, j);
            if (frontLayer == 2) {
                EXPECT_EQ(coarse.depth[parent], 0.0);
                continue;
            }
            SymmetricTensor sum;
            double depth = 0.0, weights = 0.0;
            for (long b = 0; b < 4; ++b)
                for (long a = 0; a < 4; ++a) {
                    const long ci = 2 * long(i) - 1 + a, cj = 2 * long(j) - 1 + b;
                    if (!fine.full(ci, cj) || fine.at(ci, cj) != frontLayer) continue;
                    const size_t child = fine.field.index(uint32_t(ci), uint32_t(cj));
                    const double w = tent[a] * tent[b];
                    sum = {sum.xx + w * fine.field.tensor[child].xx, sum.xy + w * fine.field.tensor[child].xy,
                           sum.yy + w * fine.field.tensor[child].yy};
                    depth += w * fine.field.depth[child];
                    weights += w;
                }
            ASSERT_GT(coarse.depth[parent], 0.0);
            EXPECT_TRUE(sameTensor(coarse.tensor[parent], {sum.xx / weights, sum.xy / weights, sum.yy / weights}, 1e-12));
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

TEST(CurvatureReference, ConstantTensorIsExactUpToTheSilhouetteAtEveryScale) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    // Sphere, bowl and cylinder: s is linear, so H is constant and the finite
    // differences (central or one-sided) are exact at every pixel; every average
    // of H is then exact too, however one-sided its support
    // (docs/shape_analysis.md). Checked at every covered pixel at least 2 px
    // inside the silhouette, in bands: with float normals the errors are the
    // inputs' rounding (1e-4 would be a 0.01 % bias); with the GPU's RGBA16F
    // normals, within the 5 % that the warp needs.
    const uint32_t width = 200, height = 190;
    const ConstantTensorScenes floats = ConstantTensorScenes::random(random, width, height);
    const ConstantTensorScenes halves = floats.withHalfPrecisionNormals();
    for (const ScaleMethod& method : kMethods) {
        for (double sigma : {0.0, 1.0, 2.0, 4.0, 8.0}) {
            for (const ConstantTensorScenes* scenes : {&floats, &halves}) {
                const bool half = scenes == &halves;
                const std::string what =
                    std::string(method.name) + "_sigma_" + std::to_string(int(sigma)) + (half ? "_rgba16f" : "_float");
                SCOPED_TRACE(what);
                const auto sphere = method.run(scenes->sphere, sigma), bowl = method.run(scenes->bowl, sigma),
                           cylinder = method.run(scenes->cylinder, sigma);
                for (size_t p = 0; p < sphere.size(); ++p) {
                    if (scenes->sphere.normalCoverage[p].w == 0.0f) {
                        ASSERT_TRUE(isZero(sphere[p]));
                    }
                }
                const ConstantTensorErrors errors(*scenes, sphere, bowl, cylinder);
                EXPECT_LT(errors.max(), half ? 0.05 : 1e-4) << errors.text();
                EXPECT_LT(errors.worstDirectionDegrees, half ? 1.0 : 1e-3);
                RecordProperty(what, std::to_string(errors.max()));
                if (half) std::printf("%s:\n  %s\n", what.c_str(), errors.text().c_str());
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
        // The pyramid's blend of two levels passes more of features far below sigma than a
        // Gaussian (docs/shape_analysis.md, Limits): over 60 random fields it kept a median 0.057
        // and at most 0.112 of the bumps; diffusion ~1e-4.
        const double kept = std::string(method.name) == "pyramid" ? 0.2 : 0.1;
        EXPECT_LT(bumps4, kept * bumps0);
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
                    if (toContour > smoothingReach(sigma) || distanceToCircle(x, y, backRadius, bx, cy) < smoothingReach(sigma))
                        continue;
                    worst = std::max(worst, std::abs(curvature[size_t(j) * width + i].kappaU) / bound);
                }
            // A difference across the contour would give ~1 / pixel, R times the front
            // sphere's curvature; both spheres keep theirs exactly up to the contour
            // (measured 1.000 with float normals, 1.005 with RGBA16F ones).
            EXPECT_LT(worst, 1.05);
            RecordProperty(std::string(method.name) + "_sigma_" + std::to_string(sigma), std::to_string(worst));
        }
    }
}

TEST(CurvatureReference, PyramidMatchesDiffusionAtTheSameScale) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const uint32_t width = 160, height = 160;
    const double radius = random.uniform(55, 70);
    const GBufferView sphere =
        makeGBuffer(width, height, [&](double x, double y) { return spherePoint(x, y, radius, 0.0, 0.0, 4.0 * radius); });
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
                if (std::min({i, j, width - 1 - i, height - 1 - j}) >= 3.0 * sigma + 2.0) bumpPixels.push_back(j * width + i);
            }
        const double sphereError = relativeRms(curvaturePyramid(sphere, matchedSigma, kThreshold),
                                               curvatureDiffusion(sphere, passes, kThreshold), spherePixels);
        const double bumpError = relativeRms(curvaturePyramid(bumps, matchedSigma, kThreshold),
                                             curvatureDiffusion(bumps, passes, kThreshold), bumpPixels);
        // Sphere (constant tensor): both exact but for the few rim pixels that keep a partial
        // tensor, measured 0.00-0.04. Bumps: between two levels the mix of two kernels lets
        // more of a feature much smaller than sigma through than a Gaussian does; worst over
        // 40 seeds 0.09 / 0.32 / 0.25 / 0.02 at these four scales, and over a sweep of sigma
        // 1-6 about as bad as with the s pyramid before (0.30 vs 0.28; docs/shape_analysis.md,
        // "Limits").
        EXPECT_LT(sphereError, 0.1);
        EXPECT_LT(bumpError, 0.4);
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

// The G-buffer's pixels [x0, x0 + width) x [y0, y0 + height): what a tile of a still renders.
GBufferView crop(const GBufferView& g, uint32_t x0, uint32_t y0, uint32_t width, uint32_t height) {
    GBufferView tile{width, height, {}, {}};
    for (uint32_t j = y0; j < y0 + height; ++j)
        for (uint32_t i = x0; i < x0 + width; ++i) {
            tile.normalCoverage.push_back(g.normalCoverage[size_t(j) * g.width + i]);
            tile.depth.push_back(g.depth[size_t(j) * g.width + i]);
        }
    return tile;
}

// Tiles of a still (docs/tiling.md): a tile holding its core and the analysis's reach around it,
// its origin a multiple of the coarsest level the pyramid's blend reads, has the whole image's
// curvature on its core, exactly; with half the reach it does not.
TEST(CurvatureReference, ATileWithTheAnalysisReachHasTheWholeImagesCurvatureOnItsCore) {
    Seeded random;
    SCOPED_TRACE("seed " + std::to_string(random.seed));
    const uint32_t width = 240, height = 200, core = 40;
    // Bumps with a sphere in front: contours, one-sided supports, flagged pixels.
    GBufferView whole = randomTwoScaleField(random).render(width, height);
    const double radius = random.uniform(40, 60), cx = random.uniform(-20, 20), cy = random.uniform(-20, 20);
    const GBufferView sphere =
        makeGBuffer(width, height, [&](double x, double y) { return spherePoint(x, y, radius, cx, cy, 1.0); });
    for (size_t p = 0; p < whole.depth.size(); ++p)
        if (sphere.depth[p] > 0) whole.normalCoverage[p] = sphere.normalCoverage[p], whole.depth[p] = sphere.depth[p];
    struct Case {
        std::string name;
        std::function<std::vector<CurvatureSample>(const GBufferView&)> run;
        int reach;
        uint32_t alignment;
    };
    std::vector<Case> cases;
    for (int passes : {1, 8}) {
        cases.push_back({"diffusion " + std::to_string(passes),
                         [=](const GBufferView& g) { return curvatureDiffusion(g, passes, kThreshold); }, diffusionReach(passes),
                         1});
    }
    for (double sigma : {1.0, 2.0, 6.0, 20.0}) {
        const LevelBlend blend = levelBlend(sigma, topPyramidLevel(width, height));
        cases.push_back({"pyramid " + std::to_string(sigma),
                         [=](const GBufferView& g) { return curvaturePyramid(g, sigma, kThreshold); }, pyramidReach(blend.upper),
                         1u << blend.upper});
    }
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::vector<CurvatureSample> reference = c.run(whole);
        const auto differing = [&](int reach, uint32_t x, uint32_t y) {
            const uint32_t x0 = std::max(int(x) - reach, 0) / c.alignment * c.alignment;
            const uint32_t y0 = std::max(int(y) - reach, 0) / c.alignment * c.alignment;
            const uint32_t x1 = std::min(x + core + reach, width), y1 = std::min(y + core + reach, height);
            const std::vector<CurvatureSample> tile = c.run(crop(whole, x0, y0, x1 - x0, y1 - y0));
            size_t count = 0;
            for (uint32_t j = y; j < y + core; ++j)
                for (uint32_t i = x; i < x + core; ++i) {
                    const CurvatureSample& a = reference[size_t(j) * width + i];
                    const CurvatureSample& b = tile[size_t(j - y0) * (x1 - x0) + (i - x0)];
                    count += a.kappaU != b.kappaU || a.kappaV != b.kappaV || a.ux != b.ux || a.uy != b.uy ? 1 : 0;
                }
            return count;
        };
        size_t withHalf = 0;
        for (uint32_t y = 0; y < height; y += core)
            for (uint32_t x = 0; x < width; x += core) {
                EXPECT_EQ(differing(c.reach, x, y), 0u) << "core at " << x << ", " << y;
                withHalf += differing(c.reach / 2, x, y);
            }
        EXPECT_GT(withHalf, 0u) << "half the reach is not enough";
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
