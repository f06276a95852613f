// CPU checks of the light-warping math (lightwarp/warp.hpp) and of the shared shading
// helpers (lightwarp/shading.hpp), against analytic ground truth and double-precision
// quadrature on fresh random inputs.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "lightwarp/shading.hpp"
#include "lightwarp/warp.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

struct SeededRng {
    uint32_t seed = lw::test::testSeed();  // replay with LIGHTWARP_TEST_SEED
    std::mt19937 engine{seed};
    std::string trace() const { return "seed " + std::to_string(seed); }

    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine); }
    glm::dvec3 direction() {
        const double z = uniform(-1.0, 1.0);
        const double phi = uniform(0.0, 2.0 * kPi);
        const double r = std::sqrt(1.0 - z * z);
        return {r * std::cos(phi), r * std::sin(phi), z};
    }
    // Log-uniform in [1/8, 8] per axis: from strong stretching to strong compression.
    glm::dvec2 lambda() {
        return {std::exp(uniform(-std::log(8.0), std::log(8.0))), std::exp(uniform(-std::log(8.0), std::log(8.0)))};
    }
};

// Direction at polar angle theta and azimuth phi around z.
glm::dvec3 polar(double theta, double phi) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Direction at angle delta from the antipode -z, with exact tangential components even where
// pi - delta rounds to pi.
glm::dvec3 nearAntipode(double delta, double phi) {
    return {std::sin(delta) * std::cos(phi), std::sin(delta) * std::sin(phi), -std::cos(delta)};
}

// Integral of f over the directions within thetaMax of `axis`: composite 8-point
// Gauss-Legendre in theta (64 panels), periodic trapezoid in phi (1024 nodes). Accurate to
// ~1e-9 for the smooth, peaked integrands below (peaks of width >= 0.03 rad).
template <typename F>
double integrateDirections(F f, const glm::dvec3& axis = {0.0, 0.0, 1.0}, double thetaMax = kPi) {
    static constexpr std::array<double, 8> nodes{-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                                 -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                                 0.7966664774136267,  0.9602898564975363};
    static constexpr std::array<double, 8> weights{0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                                   0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                                   0.2223810344533745, 0.1012285362903763};
    constexpr int panels = 64;
    constexpr int azimuths = 1024;
    const lw::LocalFrameD frame = lw::LocalFrameD::fromAxis(axis);
    const double panelWidth = thetaMax / panels;
    double sum = 0.0;
    for (int panel = 0; panel < panels; ++panel) {
        for (size_t node = 0; node < nodes.size(); ++node) {
            const double theta = panelWidth * (panel + 0.5 * (nodes[node] + 1.0));
            double ring = 0.0;
            for (int k = 0; k < azimuths; ++k) {
                ring += f(frame.toWorld(polar(theta, 2.0 * kPi * (k + 0.5) / azimuths)));
            }
            sum += 0.5 * panelWidth * weights[node] * std::sin(theta) * ring * (2.0 * kPi / azimuths);
        }
    }
    return sum;
}

double relativeError(double value, double reference) { return std::abs(value - reference) / std::abs(reference); }

double distance(const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b); }

// J written directly from the seed's final formula, with 1 + l'_z from the polar angle so that
// it carries no cancellation near the antipode.
double seedJacobian(double theta, double phi, const glm::dvec2& lambda) {
    const double onePlusZ = 2.0 * std::cos(theta / 2.0) * std::cos(theta / 2.0);
    const double lu = std::sin(theta) * std::cos(phi);
    const double lv = std::sin(theta) * std::sin(phi);
    const double a = lambda.x;
    const double b = lambda.y;
    const double denominator = a * a * b * b * onePlusZ * onePlusZ + b * b * lu * lu + a * a * lv * lv;
    return 4.0 * a * a * a * b * b * b * onePlusZ * onePlusZ / (denominator * denominator);
}

// ---- stereographic map and warp ---------------------------------------------------------

TEST(Stereographic, KnownPointsAndRoundTrip) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    EXPECT_EQ(lw::stereographic(glm::dvec3(0, 0, 1)), glm::dvec2(0, 0));
    EXPECT_EQ(lw::stereographic(glm::dvec3(1, 0, 0)), glm::dvec2(1, 0));
    EXPECT_EQ(lw::stereographic(glm::dvec3(0, -1, 0)), glm::dvec2(0, -1));
    EXPECT_EQ(lw::fromStereographic(glm::dvec2(0, 0)), glm::dvec3(0, 0, 1));
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 l = rng.direction();
        // a^2 + b^2 = tan^2(theta / 2) (seed, section 2).
        const glm::dvec2 ab = lw::stereographic(l);
        const double tanHalf = std::tan(std::acos(l.z) / 2.0);
        EXPECT_LT(relativeError(glm::length(ab), tanHalf), 1e-9);
        EXPECT_LT(distance(lw::fromStereographic(ab), l), 1e-12);
    }
}

TEST(Warp, ScalesStereographicCoordinates) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 l = rng.direction();
        const glm::dvec2 lambda = rng.lambda();
        const glm::dvec3 warped = lw::warp(l, lambda);
        EXPECT_NEAR(glm::length(warped), 1.0, 1e-14);
        const glm::dvec2 expected = lambda * lw::stereographic(l);
        EXPECT_LT(glm::length(lw::stereographic(warped) - expected), 1e-9 * (1.0 + glm::length(expected)));
        EXPECT_LT(distance(lw::warp(l, glm::dvec2(1.0)), l), 1e-15);
    }
}

TEST(Warp, RoundTripsInDoubleAndFloatUpToTheAntipode) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 2000; ++i) {
        // Half the points within 1e-7..1e-1 rad of the antipode, where 1 + l_z cancels.
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const glm::dvec3 x = i % 2 == 0 ? polar(std::acos(rng.uniform(-1.0, 1.0)), phi)
                                        : nearAntipode(std::exp(rng.uniform(std::log(1e-7), std::log(1e-1))), phi);
        const glm::dvec2 lambda = rng.lambda();
        EXPECT_LT(distance(lw::warp(lw::unwarp(x, lambda), lambda), x), 1e-13);
        EXPECT_LT(distance(lw::unwarp(lw::warp(x, lambda), lambda), x), 1e-13);
        const glm::vec3 xf(x);
        const glm::vec2 lambdaf(lambda);
        EXPECT_LT(glm::length(lw::warp(lw::unwarp(xf, lambdaf), lambdaf) - xf), 2e-6f);
        EXPECT_LT(glm::length(lw::unwarp(lw::warp(xf, lambdaf), lambdaf) - xf), 2e-6f);
        EXPECT_LT(glm::length(glm::dvec3(lw::warp(xf, lambdaf)) - lw::warp(glm::dvec3(xf), glm::dvec2(lambdaf))), 2e-6);
    }
}

TEST(Warp, FixesTheAntipodeAndIsContinuousThere) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    const glm::dvec2 lambda = rng.lambda();
    EXPECT_EQ(lw::warp(glm::dvec3(0, 0, -1), lambda), glm::dvec3(0, 0, -1));
    EXPECT_EQ(lw::warp(glm::vec3(0, 0, -1), glm::vec2(lambda)), glm::vec3(0, 0, -1));
    EXPECT_EQ(lw::unwarp(glm::dvec3(0, 0, -1), lambda), glm::dvec3(0, 0, -1));
    const double maxLambda = std::max(lambda.x, lambda.y);
    const double minLambda = std::min(lambda.x, lambda.y);
    for (double delta : {1e-2, 1e-5, 1e-9, 1e-20}) {
        const glm::dvec3 l = nearAntipode(delta, rng.uniform(0.0, 2.0 * kPi));
        // Near the antipode the warp divides the angle to it by a factor in [minLambda, maxLambda].
        const double warpedDelta = glm::length(glm::dvec2(lw::warp(l, lambda)));
        EXPECT_GE(warpedDelta, delta / maxLambda * (1.0 - 1e-3)) << "delta " << delta;
        EXPECT_LE(warpedDelta, delta / minLambda * (1.0 + 1e-3)) << "delta " << delta;
    }
}

// ---- Jacobian -----------------------------------------------------------------------------

TEST(WarpJacobian, IsOneWithoutWarpAndInverseAreaAtTheEye) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        EXPECT_NEAR(lw::warpJacobian(rng.direction(), glm::dvec2(1.0)), 1.0, 1e-13);
        const glm::dvec2 lambda = rng.lambda();
        EXPECT_LT(relativeError(lw::warpJacobian(glm::dvec3(0, 0, 1), lambda), 1.0 / (lambda.x * lambda.y)), 1e-15);
    }
}

TEST(WarpJacobian, MatchesTheSeedFormula) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const double theta = std::acos(rng.uniform(-1.0, 1.0));
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const glm::dvec2 lambda = rng.lambda();
        EXPECT_LT(relativeError(lw::warpJacobian(polar(theta, phi), lambda), seedJacobian(theta, phi, lambda)), 1e-12);
    }
}

TEST(WarpJacobian, IntegratesToTheSphereArea) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    std::vector<glm::dvec2> lambdas{{1.0, 1.0}, {3.0, 0.5}, {8.0, 8.0}, {0.125, 0.125}, {8.0, 0.125}};
    for (int i = 0; i < 3; ++i) {
        lambdas.push_back(rng.lambda());
    }
    for (const glm::dvec2& lambda : lambdas) {
        const double integral = integrateDirections([&](const glm::dvec3& l) { return lw::warpJacobian(l, lambda); });
        EXPECT_LT(relativeError(integral, 4.0 * kPi), 1e-6) << "lambda " << lambda.x << ", " << lambda.y;
    }
}

TEST(WarpJacobian, EqualsTheAreaRatioOfUnwarp) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 lPrime = rng.direction();
        const glm::dvec2 lambda = rng.lambda();
        // unwarp bends on the scale of the angle to the antipode (where it is not differentiable),
        // so the step shrinks with that angle to keep the O(h^2) error below the tolerance.
        const double h = 1e-5 * std::min(1.0, std::acos(-lPrime.z));
        const lw::LocalFrameD tangent = lw::LocalFrameD::fromAxis(lPrime);
        auto unwarpAt = [&](const glm::dvec3& offset) { return lw::unwarp(glm::normalize(lPrime + offset), lambda); };
        const glm::dvec3 du = (unwarpAt(h * tangent.u) - unwarpAt(-h * tangent.u)) / (2.0 * h);
        const glm::dvec3 dv = (unwarpAt(h * tangent.v) - unwarpAt(-h * tangent.v)) / (2.0 * h);
        const double areaRatio = glm::length(glm::cross(du, dv));
        EXPECT_LT(relativeError(lw::warpJacobian(lPrime, lambda), areaRatio), 1e-6)
            << "l' " << lPrime.x << ", " << lPrime.y << ", " << lPrime.z << " lambda " << lambda.x << ", " << lambda.y;
    }
}

// The (F) integral of f(W(l)) g(l) N(l) dl against the (J) integral of f(l') g(W^-1(l')) w(l') dl'
// on smooth random lobes: with w = J and N = 1 (docs/lighting.md: (F) == (J)), and with the brightness
// weight w = P(l') = brightnessWeight(l', W^-1 l') and N(l) = P(W(l)) / J(W(l)) (docs/warp.md).
void expectOneIntegral(lw::WarpWeight weight) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    const bool exact = weight == lw::WarpWeight::Jacobian;
    for (int i = 0; i < 3; ++i) {
        const glm::dvec2 lambda = rng.lambda();
        const glm::dvec3 lightAxis = 3.0 * rng.direction();
        const glm::dvec3 lobeAxis = 3.0 * rng.direction();
        auto lighting = [&](const glm::dvec3& d) { return std::exp(glm::dot(lightAxis, d)); };
        auto lobe = [&](const glm::dvec3& d) { return std::exp(glm::dot(lobeAxis, d)); };
        const double forward = integrateDirections([&](const glm::dvec3& l) {
            const glm::dvec3 lookup = lw::warp(l, lambda);
            const double n = exact ? 1.0 : lw::brightnessWeight(lookup, l) / lw::warpJacobian(lookup, lambda);
            return lighting(lookup) * lobe(l) * n;
        });
        const double jacobianForm = integrateDirections([&](const glm::dvec3& l) {
            const glm::dvec3 seenFrom = lw::unwarp(l, lambda);
            const double w = exact ? lw::warpJacobian(l, lambda) : lw::brightnessWeight(l, seenFrom);
            return lighting(l) * lobe(seenFrom) * w;
        });
        // Quadrature error grows with the warp's anisotropy: 1.0e-5 seen once in 300 seeds at
        // lambda (0.127, 7.24) (seed 553053425); a wrong weight is off by percents.
        EXPECT_LT(relativeError(jacobianForm, forward), 5e-5) << "lambda " << lambda.x << ", " << lambda.y;
    }
}

TEST(WarpJacobian, ChangesVariablesBetweenTheTwoIntegrals) { expectOneIntegral(lw::WarpWeight::Jacobian); }

// ---- brightness weight ------------------------------------------------------------------

TEST(LambertPhase, FollowsLambertsPhaseLawEverywhere) {
    // Lambert's law in the angle a from z, (sin a + (pi - a) cos a) / pi, in long double, where it
    // does not cancel (a <= pi - 0.5); closer to the antipode the same law in d = pi - a,
    // (sin d - d cos d) / pi, in long double (cancellation ~3 / d^2 ulps, below 1e-10 here),
    // against which the function's Taylor branch is checked.
    constexpr long double pi = std::numbers::pi_v<long double>;
    auto lawInAngleFromZ = [&](long double a) { return (std::sin(a) + (pi - a) * std::cos(a)) / pi; };
    auto lawInAngleFromAntipode = [&](long double d) { return (std::sin(d) - d * std::cos(d)) / pi; };
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    EXPECT_DOUBLE_EQ(lw::lambertPhase(glm::dvec3(0.0, 0.0, 1.0)), 1.0);
    EXPECT_EQ(lw::lambertPhase(glm::dvec3(0.0, 0.0, -1.0)), 0.0);
    EXPECT_NEAR(lw::lambertPhase(glm::dvec3(1.0, 0.0, 0.0)), 1.0 / kPi, 1e-15);
    for (int i = 0; i < 2000; ++i) {
        // Half the angles log-uniform in [1e-4, 1] rad from the antipode.
        const double delta = i % 2 ? std::exp(rng.uniform(std::log(1e-4), 0.0)) : rng.uniform(0.0, kPi);
        const glm::dvec3 l = nearAntipode(delta, rng.uniform(0.0, 2.0 * kPi));
        const double expected = double(delta < 0.5 ? lawInAngleFromAntipode(delta) : lawInAngleFromZ(pi - delta));
        EXPECT_LT(relativeError(lw::lambertPhase(l), expected), 1e-8) << "angle from -z " << delta;
    }
}

// Integral over the image of an orthographic unit sphere (projected area n_z per solid angle of
// normals) of the reflected Lambert response max(n . x, 0) w for a light seen from x with weight w.
double sphereBrightness(const glm::dvec3& seenFrom, double weight) {
    return weight * integrateDirections([&](const glm::dvec3& n) { return std::max(glm::dot(n, seenFrom), 0.0) * n.z; },
                                        glm::dvec3(0.0, 0.0, 1.0), kPi / 2.0);
}

TEST(BrightnessWeight, KeepsTheBrightnessOfAUniformlyWarpedSphereForEveryLight) {
    // A uniform isotropic lambda (a sphere's view-centred curvature is isotropic and constant)
    // moves a light from l' to W^-1(l'); the weight must give the sphere back its unwarped
    // brightness, which is integrated here directly, not taken from the phase formula. The exact
    // Jacobian does not: that is why it darkens point-lit images (docs/warp.md, "Brightness weight").
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 6; ++i) {
        // strength 1: lambda in [1/e, e]; the first case is the saturated convex e with the key light.
        const double scale = i == 0 ? std::exp(1.0) : std::exp(rng.uniform(-1.0, 1.0));
        const glm::dvec2 lambda(scale);
        glm::dvec3 lPrime = rng.direction();
        if (i == 0) lPrime = glm::normalize(glm::dvec3(-0.45, 0.7, 0.55));  // the default key light
        const glm::dvec3 seenFrom = lw::unwarp(lPrime, lambda);
        const double unwarped = sphereBrightness(lPrime, 1.0);
        if (unwarped < 1e-3) continue;  // a light from behind the sphere: nothing to preserve
        const double weighted = sphereBrightness(seenFrom, lw::brightnessWeight(lPrime, seenFrom));
        EXPECT_LT(relativeError(weighted, unwarped), 2e-4) << "lambda " << scale << " l' z " << lPrime.z;
        if (i == 0) {
            const double jacobian = sphereBrightness(seenFrom, lw::warpJacobian(lPrime, lambda));
            EXPECT_GT(relativeError(jacobian, unwarped), 0.02) << "the exact Jacobian changes the brightness";
        }
    }
}

TEST(BrightnessWeight, IsTheSameIntegralInTheForwardAndTheJacobianForm) { expectOneIntegral(lw::WarpWeight::Brightness); }

TEST(WarpJacobian, HasTheDirectionalLimitsAtTheAntipodeAndTheirMeanOnIt) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    const glm::dvec2 lambda = rng.lambda();
    const double lu = lambda.x;
    const double lv = lambda.y;
    double limitSum = 0.0;
    constexpr int directions = 4096;
    for (int k = 0; k < directions; ++k) {
        const double phi = 2.0 * kPi * (k + 0.5) / directions;
        const double c = std::cos(phi);
        const double s = std::sin(phi);
        const double limit = lu * lu * lu * lv * lv * lv / std::pow(lv * lv * c * c + lu * lu * s * s, 2.0);
        limitSum += limit;
        EXPECT_LT(relativeError(lw::warpJacobian(nearAntipode(1e-9, phi), lambda), limit), 1e-12);
        // In float, 1 + l'_z is 0 for any angle below 3e-4 rad: the stable form must still hold.
        const float Jf = lw::warpJacobian(glm::vec3(nearAntipode(1e-6, phi)), glm::vec2(lambda));
        EXPECT_LT(relativeError(Jf, limit), 1e-5);
    }
    EXPECT_LT(relativeError(lw::warpJacobian(glm::dvec3(0, 0, -1), lambda), limitSum / directions), 1e-12);
    EXPECT_FLOAT_EQ(lw::warpJacobian(glm::vec3(0, 0, -1), glm::vec2(lambda)), float((lu * lu + lv * lv) / 2.0));
}

TEST(WarpJacobian, FloatAgreesWithTheSeedFormulaEverywhere) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 20000; ++i) {
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const glm::dvec2 lambda(glm::vec2(rng.lambda()));
        const glm::vec3 lPrime(i % 2 == 0 ? polar(std::acos(rng.uniform(-1.0, 1.0)), phi)
                                          : nearAntipode(std::exp(rng.uniform(std::log(1e-8), 0.0)), phi));
        // Reference at the float-rounded input, so only the evaluation error is measured.
        const double thetaRounded = std::atan2(std::hypot(double(lPrime.x), double(lPrime.y)), double(lPrime.z));
        const double phiRounded = std::atan2(double(lPrime.y), double(lPrime.x));
        const float J = lw::warpJacobian(lPrime, glm::vec2(lambda));
        EXPECT_LT(relativeError(J, seedJacobian(thetaRounded, phiRounded, lambda)), 1e-5) << "theta " << thetaRounded;
    }
}

// ---- frame and lambda ---------------------------------------------------------------------

void expectRightHandedOrthonormal(const lw::LocalFrameD& frame) {
    EXPECT_NEAR(glm::length(frame.u), 1.0, 1e-12);
    EXPECT_NEAR(glm::length(frame.v), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(frame.u, frame.v), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(frame.u, frame.z), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(frame.v, frame.z), 0.0, 1e-12);
    EXPECT_LT(distance(glm::cross(frame.u, frame.v), frame.z), 1e-12);
}

TEST(LocalFrame, IsRightHandedWithZTowardTheEyeAndUAlongTheImageDirection) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 e = rng.direction();
        if (std::abs(e.z) < 0.01) {
            continue;  // nearly grazing: (uImage, 0) may be parallel to e, see the fallback test
        }
        const double angle = rng.uniform(0.0, 2.0 * kPi);
        const glm::dvec2 uImage(std::cos(angle), std::sin(angle));
        const lw::LocalFrameD frame = lw::LocalFrameD::fromDirection(uImage, e);
        expectRightHandedOrthonormal(frame);
        EXPECT_EQ(frame.z, e);
        // u lies in the plane of (uImage, 0) and e, on the side of uImage.
        const glm::dvec3 uPlane(uImage, 0.0);
        EXPECT_NEAR(glm::dot(glm::cross(uPlane, e), frame.u), 0.0, 1e-12);
        EXPECT_GT(glm::dot(frame.u, uPlane), 0.0);
        const glm::dvec3 w = rng.direction();
        EXPECT_LT(distance(frame.toWorld(frame.toLocal(w)), w), 1e-12);
        EXPECT_LT(distance(frame.toLocal(e), glm::dvec3(0, 0, 1)), 1e-12);
    }
    const lw::LocalFrameD facing = lw::LocalFrameD::fromDirection({0.6, 0.8}, {0, 0, 1});
    EXPECT_LT(distance(facing.u, {0.6, 0.8, 0.0}), 1e-15);
    EXPECT_LT(distance(facing.v, {-0.8, 0.6, 0.0}), 1e-15);
}

TEST(LocalFrame, FallsBackToAnAxisFrameForDegenerateDirections) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 100; ++i) {
        const glm::dvec3 e = rng.direction();
        expectRightHandedOrthonormal(lw::LocalFrameD::fromDirection({0.0, 0.0}, e));
        expectRightHandedOrthonormal(lw::LocalFrameD::fromAxis(e));
        // Grazing eye direction in the image plane, image direction parallel to it.
        const double angle = rng.uniform(0.0, 2.0 * kPi);
        const glm::dvec3 grazing(std::cos(angle), std::sin(angle), 0.0);
        const lw::LocalFrameD frame = lw::LocalFrameD::fromDirection(glm::dvec2(grazing) * rng.uniform(0.1, 10.0), grazing);
        expectRightHandedOrthonormal(frame);
        EXPECT_EQ(frame.z, grazing);
    }
    for (const glm::dvec3& axis : {glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1), glm::dvec3(1, 0, 0)}) {
        expectRightHandedOrthonormal(lw::LocalFrameD::fromAxis(axis));
    }
}

TEST(WarpLambda, IsOneForFlatSurfacesOrZeroStrength) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (lw::WarpProfile profile : {lw::WarpProfile::Compress, lw::WarpProfile::Signed}) {
        for (int i = 0; i < 1000; ++i) {
            const float sigma = float(rng.uniform(0.0, 32.0));
            const float c0 = float(rng.uniform(0.01, 2.0));
            EXPECT_EQ(lw::warpLambda(0.0f, sigma, float(rng.uniform(0.0, 10.0)), c0, profile), 1.0f);
            EXPECT_EQ(lw::warpLambda(float(rng.uniform(-1e3, 1e3)), sigma, 0.0f, c0, profile), 1.0f);
            EXPECT_EQ(lw::warpLambdas(float(rng.uniform(-1.0, 1.0)), float(rng.uniform(-1.0, 1.0)), sigma, 0.0f, c0, profile),
                      glm::vec2(1.0f));
        }
    }
}

TEST(WarpLambda, FollowsTheProfiles) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const double kappa = rng.uniform(0.01, 1.0);
        const double sigma = rng.uniform(0.0, 16.0);
        const double alpha = rng.uniform(0.1, 3.0);
        const double c0 = rng.uniform(0.05, 2.0);
        const double c = kappa * std::max(sigma, 1.0);
        const double expected = std::exp(alpha * std::tanh(c / c0));
        const double convex = lw::warpLambda(kappa, sigma, alpha, c0, lw::WarpProfile::Signed);
        const double concave = lw::warpLambda(-kappa, sigma, alpha, c0, lw::WarpProfile::Signed);
        EXPECT_LT(relativeError(convex, expected), 1e-14);
        EXPECT_GT(convex, 1.0);
        EXPECT_LT(concave, 1.0);
        EXPECT_NEAR(convex * concave, 1.0, 1e-14);
        EXPECT_EQ(lw::warpLambda(-kappa, sigma, alpha, c0, lw::WarpProfile::Compress), convex);
        EXPECT_EQ(lw::warpLambda(kappa, sigma, alpha, c0, lw::WarpProfile::Compress), convex);
        EXPECT_LE(convex, std::exp(alpha));
        // Scales below one pixel count as one pixel.
        EXPECT_EQ(lw::warpLambda(kappa, 0.25, alpha, c0, lw::WarpProfile::Signed),
                  lw::warpLambda(kappa, 1.0, alpha, c0, lw::WarpProfile::Signed));
    }
    for (lw::WarpProfile profile : {lw::WarpProfile::Compress, lw::WarpProfile::Signed}) {
        const float huge = lw::warpLambda(1e30f, 1.0f, 2.0f, 1e-3f, profile);
        EXPECT_EQ(huge, std::exp(2.0f));
    }
    const glm::dvec2 pair = lw::warpLambdas(0.5, -0.25, 2.0, 1.0, 0.3, lw::WarpProfile::Signed);
    EXPECT_EQ(pair.x, lw::warpLambda(0.5, 2.0, 1.0, 0.3, lw::WarpProfile::Signed));
    EXPECT_EQ(pair.y, lw::warpLambda(-0.25, 2.0, 1.0, 0.3, lw::WarpProfile::Signed));
}

// ---- BRDFs and sampling -------------------------------------------------------------------

TEST(Shading, LambertAndPhongReflectAllLightAtNormalIncidence) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 4; ++i) {
        const glm::dvec3 n = rng.direction();
        // Integer exponents: cos^n with fractional n is not smooth at the horizon, which the
        // quadrature would resolve only slowly.
        const double exponent = double(rng.engine() % 201u);
        const double lambert = integrateDirections(
            [&](const glm::dvec3& l) { return lw::lambertBrdf(glm::dvec3(1.0)).x * glm::dot(n, l); }, n, kPi / 2.0);
        EXPECT_LT(relativeError(lambert, 1.0), 1e-9);
        // e = n: the mirror direction is n and the directional albedo is exactly albedoSpec.
        const glm::dvec3 r = lw::mirror(n, n);
        const double phong = integrateDirections(
            [&](const glm::dvec3& l) { return lw::phongBrdf(glm::dvec3(1.0), exponent, r, l).x * glm::dot(n, l); }, n, kPi / 2.0);
        EXPECT_LT(relativeError(phong, 1.0), 1e-8) << "exponent " << exponent;
    }
}

TEST(Shading, MirrorReflectsAboutTheNormal) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 n = rng.direction();
        const glm::dvec3 e = rng.direction();
        const glm::dvec3 r = lw::mirror(e, n);
        EXPECT_NEAR(glm::length(r), 1.0, 1e-14);
        EXPECT_NEAR(glm::dot(r, n), glm::dot(e, n), 1e-14);
        EXPECT_LT(glm::length(glm::cross(r + e, n)), 1e-14);
    }
}

TEST(Shading, ToonQuantizesTheCosineIntoBands) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int bands = 1; bands <= 8; ++bands) {
        std::set<double> levels;
        for (int i = 0; i < 2000; ++i) {
            const double cosTheta = rng.uniform(-1.0, 1.0);
            const double response = lw::toonResponse(cosTheta, bands);
            levels.insert(response);
            EXPECT_EQ(response * bands, std::round(response * bands));
            EXPECT_GE(response, std::max(cosTheta, 0.0));
            EXPECT_LT(response, std::max(cosTheta, 0.0) + 1.0 / bands);
        }
        EXPECT_EQ(levels.size(), size_t(bands + 1)) << "bands " << bands;
        EXPECT_EQ(lw::toonResponse(1.0, bands), 1.0);
        EXPECT_EQ(lw::toonResponse(0.0, bands), 0.0);
    }
}

TEST(Shading, LatLongMapsDirectionsBothWays) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    EXPECT_LT(glm::length(lw::latLongUv(glm::dvec3(0, 0, -1)) - glm::dvec2(0.5, 0.5)), 1e-15);
    EXPECT_LT(glm::length(lw::latLongUv(glm::dvec3(1, 0, 0)) - glm::dvec2(0.75, 0.5)), 1e-15);
    EXPECT_LT(glm::length(lw::latLongUv(glm::dvec3(-1, 0, 0)) - glm::dvec2(0.25, 0.5)), 1e-15);
    EXPECT_NEAR(lw::latLongUv(glm::dvec3(0, 1, 0)).y, 0.0, 1e-15);
    EXPECT_NEAR(lw::latLongUv(glm::dvec3(0, -1, 0)).y, 1.0, 1e-15);
    constexpr double h = 1e-6;
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 d = rng.direction();
        EXPECT_LT(distance(lw::latLongDirection(lw::latLongUv(d)), d), 1e-12);
        const glm::dvec2 uv(rng.uniform(0.0, 1.0), rng.uniform(0.01, 0.99));
        const glm::dvec3 du =
            (lw::latLongDirection(uv + glm::dvec2(h, 0)) - lw::latLongDirection(uv - glm::dvec2(h, 0))) / (2 * h);
        const glm::dvec3 dv =
            (lw::latLongDirection(uv + glm::dvec2(0, h)) - lw::latLongDirection(uv - glm::dvec2(0, h))) / (2 * h);
        EXPECT_LT(relativeError(lw::latLongJacobian(uv.y), glm::length(glm::cross(du, dv))), 1e-7);
    }
}

TEST(Shading, PdfsIntegrateToOneOverTheirHemisphere) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 4; ++i) {
        const glm::dvec3 axis = rng.direction();
        const double exponent = double(rng.engine() % 201u);  // integer: see above
        const double cosine =
            integrateDirections([&](const glm::dvec3& l) { return lw::cosineHemispherePdf(axis, l); }, axis, kPi / 2.0);
        const double phong =
            integrateDirections([&](const glm::dvec3& l) { return lw::phongLobePdf(axis, exponent, l); }, axis, kPi / 2.0);
        EXPECT_LT(relativeError(cosine, 1.0), 1e-9);
        EXPECT_LT(relativeError(phong, 1.0), 1e-8) << "exponent " << exponent;
        const glm::dvec3 below =
            lw::LocalFrameD::fromAxis(axis).toWorld(polar(rng.uniform(kPi / 2.0, kPi), rng.uniform(0.0, 2.0 * kPi)));
        EXPECT_EQ(lw::cosineHemispherePdf(axis, below), 0.0);
        EXPECT_EQ(lw::phongLobePdf(axis, exponent, below), 0.0);
    }
}

// Sample moments of cos(angle to the axis) against the analytic moments of the pdf:
// E[cos] = (n + 1) / (n + 2) and E[cos^2] = (n + 1) / (n + 3) for density ~ cos^n (cosine: n = 1).
template <typename Sampler>
void expectSamplesFollowCosinePower(Sampler sample, const glm::dvec3& axis, double power, const glm::uvec2& scramble) {
    constexpr uint32_t count = 1u << 14u;
    double sumCos = 0.0;
    double sumCos2 = 0.0;
    glm::dvec3 sumDirection(0.0);
    for (uint32_t i = 0; i < count; ++i) {
        const lw::DirectionSample<double> s = sample(glm::dvec2(lw::samplePoint(i, scramble)));
        const double c = glm::dot(s.direction, axis);
        ASSERT_NEAR(glm::length(s.direction), 1.0, 1e-12);
        ASSERT_GT(c, 0.0);
        sumCos += c;
        sumCos2 += c * c;
        sumDirection += s.direction;
    }
    EXPECT_NEAR(sumCos / count, (power + 1.0) / (power + 2.0), 1e-3) << "power " << power;
    EXPECT_NEAR(sumCos2 / count, (power + 1.0) / (power + 3.0), 1e-3) << "power " << power;
    // No bias across the lobe: the mean direction is along the axis.
    EXPECT_LT(glm::length(sumDirection / double(count) - axis * (sumCos / count)), 2e-3);
}

TEST(Shading, SamplersDrawFromTheirPdfs) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int i = 0; i < 4; ++i) {
        const glm::dvec3 axis = rng.direction();
        const double exponent = rng.uniform(0.0, 200.0);
        const glm::uvec2 scramble = lw::pixelScramble(glm::uvec2(i, 7), rng.seed);
        expectSamplesFollowCosinePower(
            [&](const glm::dvec2& xi) {
                const lw::DirectionSample<double> s = lw::sampleCosineHemisphere(axis, xi);
                EXPECT_LT(relativeError(s.pdf, lw::cosineHemispherePdf(axis, s.direction)), 1e-12);
                return s;
            },
            axis, 1.0, scramble);
        expectSamplesFollowCosinePower(
            [&](const glm::dvec2& xi) {
                const lw::DirectionSample<double> s = lw::samplePhongLobe(axis, exponent, xi);
                EXPECT_LT(relativeError(s.pdf, lw::phongLobePdf(axis, exponent, s.direction)), 1e-9);
                return s;
            },
            axis, exponent, scramble);
    }
}

// ---- hash and sample sequence -------------------------------------------------------------

TEST(SampleSequence, HashHasTheReferenceValues) {
    // From an independent implementation of Jarzynski and Olano's pcg_hash.
    EXPECT_EQ(lw::pcgHash(0u), 129708002u);
    EXPECT_EQ(lw::pcgHash(1u), 2831084092u);
    EXPECT_EQ(lw::pcgHash(12345u), 4099845390u);
    EXPECT_EQ(lw::pcgHash(0xFFFFFFFFu), 3861530882u);
    EXPECT_EQ(lw::pixelScramble({17u, 42u}, 3u), glm::uvec2(2716495553u, 2236976485u));
    EXPECT_EQ(lw::pixelScramble({1919u, 1079u}, 7u), glm::uvec2(693208286u, 474283746u));
}

TEST(SampleSequence, StartsWithTheSobolPoints) {
    const std::array<glm::vec2, 8> expected{{{0.0f, 0.0f},
                                             {0.5f, 0.5f},
                                             {0.25f, 0.75f},
                                             {0.75f, 0.25f},
                                             {0.125f, 0.625f},
                                             {0.625f, 0.125f},
                                             {0.375f, 0.375f},
                                             {0.875f, 0.875f}}};
    for (uint32_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(lw::samplePoint(i, glm::uvec2(0u)), expected[i]) << "index " << i;
    }
}

TEST(SampleSequence, ScrambledPrefixesAreStratifiedInEveryElementaryBox) {
    SeededRng rng;
    SCOPED_TRACE(rng.trace());
    for (int trial = 0; trial < 8; ++trial) {
        const glm::uvec2 pixel(uint32_t(rng.engine() % 4096u), uint32_t(rng.engine() % 4096u));
        const glm::uvec2 scramble = lw::pixelScramble(pixel, rng.seed);
        for (uint32_t m = 1; m <= 10; ++m) {
            const uint32_t count = 1u << m;
            std::vector<glm::vec2> points;
            for (uint32_t i = 0; i < count; ++i) {
                points.push_back(lw::samplePoint(i, scramble));
                ASSERT_GE(points.back().x, 0.0f);
                ASSERT_LT(points.back().x, 1.0f);
                ASSERT_GE(points.back().y, 0.0f);
                ASSERT_LT(points.back().y, 1.0f);
            }
            // Boxes of 2^-k by 2^-(m-k): each holds exactly one point.
            for (uint32_t k = 0; k <= m; ++k) {
                std::vector<int> occupancy(count, 0);
                for (const glm::vec2& p : points) {
                    const uint32_t column = uint32_t(p.x * float(1u << k));
                    const uint32_t row = uint32_t(p.y * float(1u << (m - k)));
                    ++occupancy[(row << k) | column];
                }
                for (int occupied : occupancy) {
                    ASSERT_EQ(occupied, 1) << "m " << m << " k " << k;
                }
            }
        }
    }
    EXPECT_NE(lw::pixelScramble({0u, 0u}, 0u), lw::pixelScramble({1u, 0u}, 0u));
    EXPECT_NE(lw::pixelScramble({0u, 0u}, 0u), lw::pixelScramble({0u, 1u}, 0u));
    EXPECT_NE(lw::pixelScramble({0u, 0u}, 0u), lw::pixelScramble({0u, 0u}, 1u));
}

}  // namespace
