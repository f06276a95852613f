// The GLSL twins (shaders/include/warp.glsl, shading.glsl) against the C++ functions in
// double precision on the same random float inputs, through tests/shaders/warp_math.comp.
// The sample sequence and hash must agree bit for bit.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"
#include "lightwarp/shading.hpp"
#include "lightwarp/warp.hpp"

namespace lw {
namespace {

using test::GpuTest;

// std430 layout of WarpCase in warp_math.comp.
struct WarpCase {
    glm::vec4 directionExponent;
    glm::vec4 lambdaKappa;
    glm::vec4 lambdaParams;
    glm::vec4 eye;
    glm::vec4 imageDirectionAb;
    glm::vec4 uvXi;
    glm::uvec4 pixelSeedIndex;
    glm::ivec4 profileBands;
};
constexpr uint32_t kValuesPerCase = 14;

struct WarpMathParams {
    uint32_t count;
};

class CaseGenerator {
public:
    explicit CaseGenerator(uint32_t seed) : engine_(seed) {}

    WarpCase next(uint32_t index) {
        WarpCase c{};
        const float phi = uniform(0.0f, 2.0f * std::numbers::pi_v<float>);
        glm::vec3 l;
        switch (index % 8) {
            case 0: l = {0.0f, 0.0f, -1.0f}; break;
            case 1: l = {0.0f, 0.0f, 1.0f}; break;
            case 2:
            case 3: {  // within 1e-8..1e-1 rad of the antipode, where 1 + l_z cancels in float
                const double delta = std::exp(uniform(std::log(1e-8f), std::log(1e-1f)));
                l = glm::vec3(std::sin(delta) * std::cos(phi), std::sin(delta) * std::sin(phi), -std::cos(delta));
                break;
            }
            default: l = direction(); break;
        }
        c.directionExponent = glm::vec4(l, uniform(0.0f, 200.0f));
        c.lambdaKappa = glm::vec4(logUniform(0.125f, 8.0f), logUniform(0.125f, 8.0f), uniform(-1.0f, 1.0f), uniform(-1.0f, 1.0f));
        c.lambdaParams = glm::vec4(uniform(0.0f, 16.0f), uniform(0.0f, 3.0f), uniform(0.05f, 2.0f), uniform(0.0f, 1.0f));
        glm::vec3 e = direction();
        e.z = std::abs(e.z);  // visible surfaces face the camera
        c.eye = glm::vec4(e, 0.0f);
        const float angle = uniform(0.0f, 2.0f * std::numbers::pi_v<float>);
        const glm::vec2 uImage = index % 5 == 0 ? glm::vec2(0.0f) : glm::vec2(std::cos(angle), std::sin(angle));
        c.imageDirectionAb = glm::vec4(uImage, uniform(-4.0f, 4.0f), uniform(-4.0f, 4.0f));
        c.uvXi = glm::vec4(uniform(0.0f, 1.0f), uniform(0.0f, 1.0f), 0.0f, 0.0f);
        c.pixelSeedIndex = glm::uvec4(engine_() % 4096u, engine_() % 4096u, engine_(), engine_() % 1024u);
        c.profileBands = glm::ivec4(int(engine_() % 2u), 1 + int(engine_() % 8u), 0, 0);
        return c;
    }

private:
    float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(engine_); }
    float logUniform(float lo, float hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
    glm::vec3 direction() {
        const float z = uniform(-1.0f, 1.0f);
        const float phi = uniform(0.0f, 2.0f * std::numbers::pi_v<float>);
        const float r = std::sqrt(std::max(1.0f - z * z, 0.0f));
        return glm::normalize(glm::vec3(r * std::cos(phi), r * std::sin(phi), z));
    }
    std::mt19937 engine_;
};

// |gpu - reference| <= tolerance * max(1, |reference|) per component.
void expectClose(const glm::vec3& gpu, const glm::dvec3& reference, double tolerance, const char* what, uint32_t index) {
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(gpu[k], reference[k], tolerance * std::max(1.0, std::abs(reference[k])))
            << what << "[" << k << "] of case " << index;
    }
}

void expectRelative(double gpu, double reference, double tolerance, const char* what, uint32_t index) {
    EXPECT_NEAR(gpu, reference, tolerance * std::abs(reference)) << what << " of case " << index;
}

TEST_F(GpuTest, WarpAndShadingGlslMatchTheCppTwins) {
    CaseGenerator generator(test::testSeed());
    constexpr uint32_t count = 4096;
    std::vector<WarpCase> cases;
    for (uint32_t i = 0; i < count; ++i) cases.push_back(generator.next(i));

    Buffer caseBuffer(context(),
                      {count * sizeof(WarpCase), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT}, "cases");
    Buffer valueBuffer(
        context(),
        {count * kValuesPerCase * sizeof(glm::vec4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT},
        "values");
    Buffer wordBuffer(
        context(), {count * sizeof(glm::uvec4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT}, "words");
    uploadBuffer(context(), caseBuffer, asBytes(cases));
    ComputePipeline pipeline(context(), compiler(), "warp_math.comp");
    DescriptorArena arena(context());
    context().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.dispatch(cmd, arena,
                          {DescriptorResource::buffer("inputs", caseBuffer.handle()),
                           DescriptorResource::buffer("outputs", valueBuffer.handle()),
                           DescriptorResource::buffer("sequence", wordBuffer.handle())},
                          WarpMathParams{count}, count, 1);
    });
    const auto values = fromBytes<glm::vec4>(readBuffer(context(), valueBuffer));
    const auto words = fromBytes<glm::uvec4>(readBuffer(context(), wordBuffer));
    ASSERT_EQ(values.size(), size_t(count) * kValuesPerCase);
    ASSERT_EQ(words.size(), size_t(count));

    for (uint32_t i = 0; i < count; ++i) {
        const WarpCase& c = cases[i];
        const glm::vec4* v = &values[size_t(i) * kValuesPerCase];
        const glm::dvec3 l(glm::vec3(c.directionExponent));
        const double exponent = c.directionExponent.w;
        const glm::dvec2 lambda(glm::vec2(c.lambdaKappa));
        const glm::dvec3 e(glm::vec3(c.eye));
        const WarpProfile profile = c.profileBands.x == 0 ? WarpProfile::Compress : WarpProfile::Signed;
        const glm::dvec4 lp(c.lambdaParams);

        expectClose(glm::vec3(v[0]), warp(l, lambda), 1e-5, "warp", i);
        expectRelative(v[0].w, warpJacobian(l, lambda), 1e-5, "warpJacobian", i);
        expectClose(glm::vec3(v[1]), unwarp(l, lambda), 1e-5, "unwarp", i);
        expectRelative(v[1].w, warpLambda(double(c.lambdaKappa.z), lp.x, lp.y, lp.z, profile), 1e-5, "warpLambda", i);
        const glm::dvec2 lambdas = warpLambdas(double(c.lambdaKappa.z), c.lambdaKappa.w, lp.x, lp.y, lp.z, profile);
        expectRelative(v[2].z, lambdas.x, 1e-5, "warpLambdas.x", i);
        expectRelative(v[2].w, lambdas.y, 1e-5, "warpLambdas.y", i);
        if (l != glm::dvec3(0, 0, -1)) {  // the antipode has no finite stereographic image
            const glm::dvec2 ab = stereographic(l);
            EXPECT_NEAR(v[2].x, ab.x, 1e-5 * std::max(1.0, glm::length(ab))) << "stereographic.x of case " << i;
            EXPECT_NEAR(v[2].y, ab.y, 1e-5 * std::max(1.0, glm::length(ab))) << "stereographic.y of case " << i;
        }
        expectClose(glm::vec3(v[3]), fromStereographic(glm::dvec2(c.imageDirectionAb.z, c.imageDirectionAb.w)), 1e-5,
                    "fromStereographic", i);
        EXPECT_NEAR(v[3].w, toonResponse(double(c.directionExponent.z), c.profileBands.y), 1e-6) << "toonResponse of case " << i;

        const glm::dvec2 uImage(c.imageDirectionAb.x, c.imageDirectionAb.y);
        const LocalFrameD frame = LocalFrameD::fromDirection(uImage, e);
        // u is the image direction less its part along e, normalized: float cancellation leaves a few
        // ulps (2^-22) of the image direction, divided by the remaining length (down to 1e-3 at the
        // branch to fromAxis). Without the conditioning, 1e-5 failed one run in ~20 (2.3e-5, seed-dependent).
        const glm::dvec3 uPlane(uImage, 0.0);
        const double remaining = glm::length(uPlane - glm::dot(uPlane, e) * e);
        const double frameTolerance = 1e-5 + (remaining > 0.0 ? std::ldexp(1.0, -22) / remaining : 0.0);
        expectClose(glm::vec3(v[4]), frame.u, frameTolerance, "localFrame.u", i);
        expectClose(glm::vec3(v[5]), frame.v, frameTolerance, "localFrame.v", i);
        expectClose(glm::vec3(v[6]), frame.z, 0.0, "localFrame.z", i);

        const glm::uvec2 scramble = pixelScramble(glm::uvec2(c.pixelSeedIndex), c.pixelSeedIndex.z);
        const glm::vec2 xi = samplePoint(c.pixelSeedIndex.w, scramble);
        ASSERT_EQ(glm::uvec2(words[i]), scramble) << "pixelScramble of case " << i;
        ASSERT_EQ(glm::vec2(glm::uintBitsToFloat(words[i].z), glm::uintBitsToFloat(words[i].w)), xi)
            << "samplePoint of case " << i;
        const DirectionSample<double> cosine = sampleCosineHemisphere(e, glm::dvec2(xi));
        expectClose(glm::vec3(v[7]), cosine.direction, 1e-5, "sampleCosineHemisphere", i);
        expectRelative(v[7].w, cosine.pdf, 1e-5, "sampleCosineHemisphere pdf", i);
        const DirectionSample<double> phong = samplePhongLobe(e, exponent, glm::dvec2(xi));
        // sin from 1 - cos^2 loses digits in float next to the lobe's axis: a few ulps (2^-22) of cos
        // become 2^-22 / sin in sin, at most sqrt(2^-21) (about 4.9e-4) where sin reaches 0. A fixed
        // 1e-4 failed one run in ~30 (1.1e-4).
        const double sinAlpha = glm::length(glm::cross(e, phong.direction));
        const double phongTolerance = 1e-4 + std::ldexp(1.0, -22) / std::max(sinAlpha, std::ldexp(1.0, -11));
        expectClose(glm::vec3(v[8]), phong.direction, phongTolerance, "samplePhongLobe", i);
        expectRelative(v[8].w, phong.pdf, 1e-4, "samplePhongLobe pdf", i);

        const glm::dvec2 uv = latLongUv(l);
        const double du = std::abs(v[9].x - uv.x);
        EXPECT_LT(std::min(du, 1.0 - du), 1e-5) << "latLongUv.u of case " << i;  // u wraps at the -z seam
        EXPECT_NEAR(v[9].y, uv.y, 1e-5) << "latLongUv.v of case " << i;
        EXPECT_NEAR(v[9].z, latLongJacobian(double(c.uvXi.y)), 1e-5 * 2.0 * std::numbers::pi * std::numbers::pi)
            << "latLongJacobian of case " << i;
        expectClose(glm::vec3(v[10]), latLongDirection(glm::dvec2(c.uvXi.x, c.uvXi.y)), 1e-5, "latLongDirection", i);
        EXPECT_NEAR(v[10].w, cosineHemispherePdf(e, l), 1e-6) << "cosineHemispherePdf of case " << i;
        expectClose(glm::vec3(v[11]), mirror(l, e), 1e-5, "mirror", i);
        const double lobePdf = phongLobePdf(e, exponent, l);
        EXPECT_NEAR(v[11].w, lobePdf, 1e-4 * lobePdf + 1e-6) << "phongLobePdf of case " << i;
        const double brdf = phongBrdf(glm::dvec3(lp.w), exponent, e, l).x;
        EXPECT_NEAR(v[12].x, brdf, 1e-4 * brdf + 1e-6) << "phongBrdf of case " << i;
        EXPECT_NEAR(v[12].w, lambertBrdf(glm::dvec3(lp.w)).x, 1e-7) << "lambertBrdf of case " << i;
        // r + d l_z takes d's error at face value (~15x at d = 1/4): measured below 1e-5 with
        // lw_angle, above 1e-4 with Mesa's atan (~2e-5 relative), which this must keep out.
        expectRelative(v[13].x, lambertPhase(l), 2e-5, "lambertPhase", i);
        expectRelative(v[13].y, brightnessWeight(l, unwarp(l, lambda)), 2e-5, "brightnessWeight", i);
    }
}

}  // namespace
}  // namespace lw
