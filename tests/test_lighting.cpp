// The lighting shader (shaders/lighting.comp) behind the Shade and WarpedLighting nodes
// against its CPU twin (lightwarp/reference/lighting.hpp), and the estimator's physics on the CPU:
// the warp moves light and creates none, and the (F) and (J) forms agree.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "gpu_test.hpp"
#include "lighting_pass.hpp"
#include "lightwarp/environment_cosine_power.hpp"
#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/reference/lighting.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/resources.hpp"
#include "lightwarp/shading.hpp"
#include "shade.hpp"
#include "warped_lighting.hpp"

namespace lw {
namespace {

using namespace reference;
using test::GpuTest;
constexpr double kPi = std::numbers::pi;

// A G-buffer and curvature image on the CPU, in the formats the nodes read.
struct SyntheticFrame {
    uint32_t width = 0, height = 0;
    std::vector<glm::vec4> normal, albedo, curvature;
    std::vector<float> depth;
};

glm::vec3 randomDirection(std::mt19937& rng) {
    std::normal_distribution<float> gauss;
    glm::vec3 d(gauss(rng), gauss(rng), gauss(rng));
    return glm::length(d) > 1e-6f ? glm::normalize(d) : glm::vec3(0, 0, 1);
}

// A sphere patch in the middle (analytic normals, curvature 1/R), random normals around it
// (grazing ones included), a background border, random curvatures and directions; `extreme`
// adds zero and back-facing normals and huge or tiny curvatures.
SyntheticFrame makeFrame(uint32_t width, uint32_t height, uint32_t seed, bool extreme) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    SyntheticFrame f{width, height, {}, {}, {}, {}};
    const float radius = 0.35f * float(std::min(width, height));
    for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            const glm::vec2 offset(float(x) + 0.5f - 0.5f * width, 0.5f * height - float(y) - 0.5f);
            glm::vec3 n;
            glm::vec4 curvature;
            float depth = 2.0f + unit(rng);
            if (glm::length(offset) < radius) {
                const glm::vec2 s = offset / radius;
                n = glm::vec3(s, std::sqrt(std::max(1.0f - glm::dot(s, s), 0.0f)));
                curvature = {1.0f / radius, 1.0f / radius, 0.0f, 0.0f};
                depth = 2.5f - n.z * 0.3f;
            } else {
                n = randomDirection(rng);
                n.z = std::abs(n.z) * (unit(rng) < 0.2f ? 1e-3f : 1.0f);  // some grazing
                n = glm::normalize(n);
                const float angle = 2.0f * float(kPi) * unit(rng);
                const float magnitude = std::exp(std::log(1e-3f) + unit(rng) * (std::log(2.0f) - std::log(1e-3f)));
                const float ku = (unit(rng) < 0.5f ? -1.0f : 1.0f) * magnitude;
                const float kv = ku * (2.0f * unit(rng) - 1.0f);
                curvature = unit(rng) < 0.1f ? glm::vec4(0.0f) : glm::vec4(ku, kv, std::cos(angle), std::sin(angle));
            }
            if (extreme) {
                const float pick = unit(rng);
                if (pick < 0.1f)
                    n = glm::vec3(0.0f);
                else if (pick < 0.2f)
                    n = -n;
                else if (pick < 0.3f)
                    n = glm::normalize(glm::vec3(n.x, n.y, 0.0f) + glm::vec3(1e-7f, 0.0f, 0.0f));
                const float scale = unit(rng) < 0.5f ? 1e30f : 1e-30f;
                curvature.x *= scale;
                curvature.y *= scale;
            }
            if (x == 0 || y == 0 || x + 1 == width) depth = 0.0f;  // background border
            f.normal.push_back(glm::vec4(n, depth > 0.0f ? 1.0f : 0.0f));
            f.depth.push_back(depth);
            f.albedo.push_back(glm::vec4(0.1f + 0.9f * unit(rng), 0.1f + 0.9f * unit(rng), 0.1f + 0.9f * unit(rng), 0.5f));
            f.curvature.push_back(curvature);
        }
    }
    return f;
}

// A smooth random environment with a few bright spots, as a lat-long map (spots of 60 put many
// texels above the environment lights' threshold).
ImageRGBA32F makeRandomEnvironment(uint32_t width, uint32_t seed, float spotPeak = 8.0f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    ImageRGBA32F image{width, width / 2, std::vector<float>(size_t(width) * width / 2 * 4), 0};
    std::vector<glm::vec3> spots;
    for (int i = 0; i < 4; ++i) spots.push_back(randomDirection(rng));
    const glm::vec3 tint(unit(rng), unit(rng), unit(rng));
    for (uint32_t y = 0; y < image.height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            const glm::vec3 d = latLongDirection(glm::vec2((x + 0.5f) / width, (y + 0.5f) / image.height));
            glm::vec3 c =
                0.3f + 0.2f * glm::vec3(std::sin(3.0f * d.x + 1.0f), std::cos(2.0f * d.y), std::sin(5.0f * d.z)) + 0.2f * tint;
            for (const glm::vec3& spot : spots) c += glm::vec3(spotPeak * std::pow(std::max(glm::dot(d, spot), 0.0f), 40.0f));
            float* t = &image.texels[(size_t(y) * width + x) * 4];
            t[0] = c.x, t[1] = c.y, t[2] = c.z, t[3] = 1.0f;
        }
    }
    return image;
}

// A smooth random environment for comparing the (F) form, whose lookups are filtered, with the
// (J) form, whose are not: per channel linear in v (the mip chain's 2x2 box averages and the
// trilinear lookups reproduce a linear function exactly, but for the clamped half texel at
// the poles) plus a weak longitudinal wave (blurred by a fraction of a percent of its small
// amplitude), so that filtering barely biases the (F) form.
ImageRGBA32F makeSmoothEnvironment(uint32_t width, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    ImageRGBA32F image{width, width / 2, std::vector<float>(size_t(width) * width / 2 * 4), 0};
    glm::vec3 base, slope, phase;
    for (int c = 0; c < 3; ++c) base[c] = 0.5f + 0.5f * unit(rng), slope[c] = 1.6f * unit(rng) - 0.8f, phase[c] = unit(rng);
    for (uint32_t y = 0; y < image.height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            const glm::vec2 uv((x + 0.5f) / width, (y + 0.5f) / image.height);
            float* t = &image.texels[(size_t(y) * width + x) * 4];
            for (int c = 0; c < 3; ++c)
                t[c] =
                    base[c] * (1.0f + slope[c] * (2.0f * uv.y - 1.0f) + 0.1f * std::cos(2.0f * float(kPi) * (uv.x + phase[c])));
            t[3] = 1.0f;
        }
    }
    return image;
}

ImageRGBA32F constantEnvironment(uint32_t width, glm::vec3 value) {
    ImageRGBA32F image{width, width / 2, {}, 0};
    for (size_t i = 0; i < size_t(width) * width / 2; ++i)
        image.texels.insert(image.texels.end(), {value.x, value.y, value.z, 1.0f});
    return image;
}

ImageRGBA32F boxDownsample(const ImageRGBA32F& image, uint32_t factor) {
    ImageRGBA32F small{image.width / factor, image.height / factor, {}, 0};
    small.texels.assign(size_t(small.width) * small.height * 4, 0.0f);
    for (uint32_t y = 0; y < small.height * factor; ++y)
        for (uint32_t x = 0; x < small.width * factor; ++x)
            for (int c = 0; c < 4; ++c)
                small.texels[(size_t(y / factor) * small.width + x / factor) * 4 + c] +=
                    image.texels[(size_t(y) * image.width + x) * 4 + c] / float(factor * factor);
    return small;
}

Camera testCamera() {
    Camera camera;
    camera.eye = {1.2f, 0.8f, 3.0f};
    camera.target = {0.0f, 0.1f, 0.0f};
    return camera;
}

nlohmann::json testLights() {
    return nlohmann::json::parse(R"([
        {"type": "directional", "direction": [-0.4, 0.7, 0.6], "color": [1.0, 0.9, 0.8], "intensity": 2.0},
        {"type": "directional", "direction": [0.8, -0.2, 0.3], "color": [0.5, 0.6, 1.0], "intensity": 0.7},
        {"type": "directional", "direction": [0.0, 0.1, -1.0], "intensity": 1.5},
        {"type": "point", "position": [0.5, 1.0, 2.0], "color": [1.0, 0.5, 0.2], "intensity": 6.0},
        {"type": "point", "position": [-1.0, -0.5, 1.0], "intensity": 3.0}
    ])");
}

template <class T>
Image uploadTexels(const Context& context, const SyntheticFrame& f, const std::vector<T>& texels, VkFormat format,
                   const char* name) {
    Image image(context, {f.width, f.height, format, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1}, name);
    uploadImage(context, image, asBytes(texels), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    return image;
}

// The synthetic frame on the GPU (G-buffer formats of the GBuffer and ShapeAnalysis nodes).
struct GpuFrame {
    GpuFrame(const Context& context, const SyntheticFrame& f)
        : frame(f),
          normal(uploadTexels(context, f, toHalf4(f.normal), VK_FORMAT_R16G16B16A16_SFLOAT, "normal")),
          depth(uploadTexels(context, f, f.depth, VK_FORMAT_R32_SFLOAT, "depth")),
          albedo(uploadTexels(context, f, toHalf4(f.albedo), VK_FORMAT_R16G16B16A16_SFLOAT, "albedo")),
          curvature(uploadTexels(context, f, f.curvature, VK_FORMAT_R32G32B32A32_SFLOAT, "curvature")) {
        // The reference reads what the GPU reads: the half-float normals and albedos.
        for (size_t i = 0; i < f.normal.size(); ++i) {
            frame.normal[i] = halfRoundTrip(f.normal[i]);
            frame.albedo[i] = halfRoundTrip(f.albedo[i]);
        }
    }
    static glm::vec4 halfRoundTrip(glm::vec4 v) { return glm::unpackHalf4x16(glm::packHalf4x16(v)); }
    static std::vector<uint64_t> toHalf4(const std::vector<glm::vec4>& values) {
        std::vector<uint64_t> halves;
        for (const glm::vec4& v : values) halves.push_back(glm::packHalf4x16(v));
        return halves;
    }
    SyntheticFrame frame;
    Image normal, depth, albedo, curvature;
};

// What the MIS form samples besides the map, as the pass builds it from the map's pixels: the
// tables and the control variate's cosine-power map (for the settings' material, made on first use).
struct SamplingReference {
    explicit SamplingReference(const ImageRGBA32F& pixels) : pixels(pixels), distribution(pixels) {}
    void apply(LightingSettings& settings) const {
        settings.distribution = &distribution;
        const int exponent = controlExponent(settings.material);
        if (exponent == 0) return;
        auto found = filtered.find(exponent);
        if (found == filtered.end())
            found = filtered.emplace(exponent, MipChain({environmentCosinePower(pixels, exponent)})).first;
        settings.filtered = &found->second;
    }
    ImageRGBA32F pixels;
    EnvironmentDistribution distribution;
    mutable std::map<int, MipChain> filtered;
};

// What the pass makes of an environment with env_lights = `count` (lightwarp/environment_lights.hpp),
// rebuilt here from the map for the CPU twin: the residual (on the GPU, for its mip chain),
// its tables and the lights.
struct SplitReference {
    SplitReference(const Context& context, ShaderCompiler& compiler, const EnvironmentMap& environment, int count)
        : threshold(kEnvironmentThresholdFactor * environmentMeanLuminance(environment.pixels())),
          residual(context, compiler, environmentResidual(environment.pixels(), threshold), "residual"),
          chain(readBackMipChain(context, residual.image())),
          sampling(residual.pixels()),
          lights(environmentLights(environment.pixels(), threshold, count)) {}
    // The twin's settings for the split: the residual integrated, the lights (times the
    // intensity, as the pass converts them) after the delta lights.
    void apply(LightingSettings& settings, const Camera& camera, float intensity) const {
        settings.environmentLightBegin = settings.lights.size();
        for (const EnvironmentLight& light : lights.lights)
            settings.lights.push_back(toViewSpace(light, intensity, camera.view()));
        for (const EnvironmentLight& child : lights.children)
            settings.lightChildren.push_back(toViewSpace(child, intensity, camera.view()));
        settings.residual = &chain;
        sampling.apply(settings);
    }
    double threshold;
    EnvironmentMap residual;
    MipChain chain;
    SamplingReference sampling;
    EnvironmentLights lights;
};

class LightingTest : public GpuTest {
protected:
    // Renders `frames` frames numbered firstFrame, firstFrame + 1, ... with one node in one
    // graph (so the node accumulates when `accumulate` is on); `between(k, inputs, node)` runs
    // before frame k (k > 0). Returns every frame's image.
    std::vector<std::vector<glm::vec4>> runFrames(const std::string& type, const nlohmann::json& params, const GpuFrame& frame,
                                                  const EnvironmentMap* environment, uint32_t firstFrame, uint32_t frames,
                                                  const std::function<void(uint32_t, FrameInputs&, Node&)>& between = {}) {
        std::unique_ptr<Node> node = NodeRegistry::instance().create(type, "lit");
        for (const auto& [name, value] : params.items()) node->setParam(name, value);
        FrameInputs inputs;
        inputs.environment = environment;
        inputs.camera = testCamera();
        RenderGraph graph(context());
        graph.setOutputExtent({frame.frame.width, frame.frame.height});
        const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        graph.importImage("gb.normal", frame.normal, sampled, sampled);
        graph.importImage("gb.depth", frame.depth, sampled, sampled);
        graph.importImage("gb.albedo", frame.albedo, sampled, sampled);
        graph.importImage("shape.curvature", frame.curvature, sampled, sampled);
        NodeSetup setup(graph, context(), compiler(), inputs, "lit", [](const std::string& slot) {
            return slot == "curvature" ? std::string("shape.curvature") : "gb." + slot;
        });
        node->setup(setup);
        graph.markOutput("lit.color");
        graph.compile();
        std::vector<std::vector<glm::vec4>> images;
        for (uint32_t k = 0; k < frames; ++k) {
            if (k > 0 && between) between(k, inputs, *node);
            inputs.frameNumber = firstFrame + k;
            graph.executeAndWait();
            images.push_back(
                fromBytes<glm::vec4>(readImage(context(), graph.image("lit.color"), graph.finalLayout("lit.color"))));
        }
        return images;
    }

    std::vector<glm::vec4> run(const std::string& type, const nlohmann::json& params, const GpuFrame& frame,
                               const EnvironmentMap* environment, uint32_t frameNumber) {
        return runFrames(type, params, frame, environment, frameNumber, 1).front();
    }

    // The same image, bit for bit.
    static bool bitIdentical(const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec4)) == 0;
    }

    // A pixel's reference value, and the magnitudes of its terms (shadePixel), with its normal
    // nudged by trial `trial` (0: as given).
    struct ReferencePixel {
        glm::dvec4 value;
        glm::dvec4 magnitude;
        // How far the GPU's sampling can move it (SamplingSensitivity): the lod sensitivity times
        // half a step of the device's mipmapPrecisionBits (lod snapping), the sub-texel one times a
        // step of its subTexelPrecisionBits (the bilinear weights, rounded or truncated), plus the
        // toon edge error (a toon sample at a band edge, on the other side in float).
        glm::dvec4 samplingError{0.0};
    };
    using PixelReference = std::function<ReferencePixel(size_t pixel, uint32_t trial)>;
    // shadePixel with its magnitudes; alpha is exact.
    static ReferencePixel referencePixel(const LightingSettings& settings, const MipChain& chain, glm::ivec2 pixel, float depth,
                                         glm::vec3 normal, glm::vec3 albedo, glm::vec4 curvature) {
        glm::dvec3 magnitude;
        SamplingSensitivity sensitivity;
        const glm::dvec4 value = shadePixel(settings, chain, pixel, depth, normal, albedo, curvature, &magnitude, &sensitivity);
        const VkPhysicalDeviceLimits& limits = test::gpuContext().properties().limits;
        // Rounded to 2^-bits, a lod is off by up to half of that.
        const double lodStep = std::ldexp(0.5, -int(limits.mipmapPrecisionBits));
        const double subTexelStep = std::ldexp(1.0, -int(limits.subTexelPrecisionBits));
        const glm::dvec3 error = sensitivity.perLod * lodStep + sensitivity.perSubTexel * subTexelStep + sensitivity.toonEdge;
        return {value, glm::dvec4(magnitude, std::abs(value.w)), glm::dvec4(error, 0.0)};
    }

    // `normal` moved by ~1e-5 in a direction fixed by `trial` (unchanged for trial 0): about how
    // far float arithmetic moves a sample direction derived from it.
    static glm::vec3 nudged(glm::vec3 normal, uint32_t trial) {
        if (trial == 0) return normal;
        std::mt19937 random(trial);
        std::uniform_real_distribution<float> offset(-1e-5f, 1e-5f);
        return normal + glm::vec3(offset(random), offset(random), offset(random));
    }
    // The curvature scaled by 1 +- 1e-5 per component (trial 0: unchanged): the warp's lambda
    // and frame come from it, in float on the GPU.
    static glm::vec4 nudged(glm::vec4 curvature, uint32_t trial) {
        if (trial == 0) return curvature;
        std::mt19937 random(trial + 0x9e3779b9u);
        std::uniform_real_distribution<float> factor(1.0f - 1e-5f, 1.0f + 1e-5f);
        return curvature * glm::vec4(factor(random), factor(random), factor(random), factor(random));
    }

    // How many pixels of `gpu` match reference(i, 0), every channel, up to the first that does
    // not; a failure names `what`, the pixel and the channel. The tolerance is 1e-3 of the
    // magnitudes of the estimate's terms: float, half-float maps and the sampler's fixed-point
    // weights err relative to each term (a control variate's integral and its samples), not to
    // their sum, which cancels toward 0 at dark pixels and can be a small part of its terms where
    // the warp compresses (J << 1 makes h / J large: mis glossy, J = 0.004, a term of -29 in a sum
    // of -21, seed 4106520074). The absolute floor is 1e-4 of the image's mean magnitude per
    // channel (at least 1e-6). The (F) form's filtered lookups add what the sampler's lod snapping
    // may move them by, every sampled lookup what the sampler's fixed-point bilinear weights may, and
    // a toon sample at a band edge its band step (ReferencePixel::samplingError; seed 3024594702:
    // forward toon, a hemisphere sample at an edge; seed 3545203083: a sample at lod 3.4 between
    // levels that differ 2x, the GPU 0.2% above; seed 2041331147: mis glossy 500, a dark pixel whose
    // BRDF samples fall between texels of very different radiance, the GPU 0.8 % above).
    // Up to kIllConditioned pixels per image may instead lie within the envelope of references
    // whose normal is nudged by float-sized steps (trials 1 .. kNudges), widened by its own width
    // on either side: where the reference moves by more than the tolerance under such a step it
    // is ill-conditioned, and float arithmetic lands anywhere of that order from it. Two causes
    // are known: a sample next to a discontinuity (the toon response, the environment's density)
    // falls on the other side, and a sample in the brightness weight's wedge by -e at a grazing
    // pixel carries the whole estimate with P / J changing by ~3e2 per radian of the normal
    // (seed 814880050, glossy, J = 0.003: the reference spans 29.57 .. 29.72, the GPU 29.53).
    static size_t agreeingPixels(const std::vector<glm::vec4>& gpu, const PixelReference& reference, uint32_t width,
                                 const std::string& what) {
        constexpr int kIllConditioned = 2;
        constexpr uint32_t kNudges = 16;
        glm::dvec4 floor(0.0);
        for (const glm::vec4& value : gpu) floor += glm::abs(glm::dvec4(value)) * (1e-4 / double(gpu.size()));
        floor = glm::max(floor, glm::dvec4(1e-6));
        int illConditioned = 0;
        for (size_t i = 0; i < gpu.size(); ++i) {
            const auto tolerance = [&](const ReferencePixel& cpu, int c) {
                return 1e-3 * cpu.magnitude[c] + cpu.samplingError[c] + floor[c];
            };
            const ReferencePixel cpu = reference(i, 0);
            const auto matches = [&](const ReferencePixel& cpu) {
                for (int c = 0; c < 4; ++c)
                    if (!(std::abs(gpu[i][c] - cpu.value[c]) <= tolerance(cpu, c))) return false;
                return true;
            };
            if (matches(cpu)) continue;
            if (illConditioned < kIllConditioned) {
                glm::dvec4 lowest = cpu.value, highest = cpu.value;
                for (uint32_t trial = 1; trial <= kNudges; ++trial) {
                    const glm::dvec4 nudgedValue = reference(i, trial).value;
                    lowest = glm::min(lowest, nudgedValue), highest = glm::max(highest, nudgedValue);
                }
                bool withinEnvelope = true;
                for (int c = 0; c < 4; ++c) {
                    const double width = highest[c] - lowest[c];
                    withinEnvelope = withinEnvelope && gpu[i][c] >= lowest[c] - width - tolerance(cpu, c) &&
                                     gpu[i][c] <= highest[c] + width + tolerance(cpu, c);
                }
                if (withinEnvelope) {
                    ++illConditioned;
                    continue;
                }
            }
            for (int c = 0; c < 4; ++c)
                EXPECT_NEAR(gpu[i][c], cpu.value[c], tolerance(cpu, c))
                    << what << " pixel (" << i % width << ", " << i / width << ") channel " << c;
            return i;  // one report, not thousands
        }
        return gpu.size();
    }

    // agreeingPixels against shadePixel's reference.
    static size_t matchingPixels(const std::vector<glm::vec4>& gpu, const LightingSettings& settings, const MipChain& chain,
                                 const GpuFrame& frame, const std::string& what) {
        const SyntheticFrame& f = frame.frame;
        EXPECT_EQ(gpu.size(), f.depth.size()) << what;
        const auto reference = [&](size_t i, uint32_t trial) {
            const glm::ivec2 pixel(int(i % f.width), int(i / f.width));
            return referencePixel(settings, chain, pixel, f.depth[i], nudged(glm::vec3(f.normal[i]), trial),
                                  glm::vec3(f.albedo[i]), nudged(f.curvature[i], trial));
        };
        return agreeingPixels(gpu, reference, f.width, what);
    }

    // shadePixel's settings for the node parameters `params`; `form` as the node reads it
    // (default auto), `sampling` the environment's tables and irradiance (the Jacobian and MIS forms).
    static LightingSettings settingsFor(const nlohmann::json& params, uint32_t frameNumber, uint32_t width, uint32_t height,
                                        const SamplingReference* sampling = nullptr, const Camera& camera = testCamera()) {
        LightingSettings settings;
        settings.view = ViewUniforms::from(camera, width, height);
        const glm::mat4 view = camera.view();
        settings.viewToWorld = glm::dmat3(glm::transpose(glm::mat3(view)));
        for (const WorldLight& light : parseLights(params.value("lights", nlohmann::json::array()), "test"))
            settings.lights.push_back(toViewSpace(light, view));
        settings.environmentSamples = params.value("env_samples", 16);
        settings.seedOffset = uint32_t(params.value("seed", 0));
        settings.seed = frameNumber + settings.seedOffset;
        const std::string material = params.value("material", "lambert");
        settings.material.kind = material == "glossy"       ? ShadingModel::Glossy
                                 : material == "mirror"     ? ShadingModel::Mirror
                                 : material == "toon"       ? ShadingModel::Toon
                                 : material == "lit_sphere" ? ShadingModel::LitSphere
                                                            : ShadingModel::Lambert;
        settings.material.exponent = double(float(params.value("exponent", 32.0)));
        settings.material.bands = params.value("bands", 3);
        settings.environmentIntensity = double(float(params.value("env_intensity", 1.0)));
        settings.warp.enabled = params.value("warp", true);
        settings.warp.alpha = double(float(params.value("strength", 1.0)));
        settings.warp.c0 = double(float(params.value("sensitivity", 0.25)));
        settings.warp.sigma = double(float(params.value("scale", 2.0)));
        settings.warp.profile =
            params.value("profile", "signed") == std::string("compress") ? WarpProfile::Compress : WarpProfile::Signed;
        settings.warp.weight =
            params.value("warp_weight", "brightness") == std::string("jacobian") ? WarpWeight::Jacobian : WarpWeight::Brightness;
        settings.scaling = {double(float(params.value("scaling", 0.0))), params.value("scaling_invert", false)};
        const std::string form = params.value("form", "auto");
        settings.form = form == "forward"    ? EnvironmentForm::Forward
                        : form == "jacobian" ? EnvironmentForm::Jacobian
                        : form == "mis"      ? EnvironmentForm::Mis
                                             : environmentForm(kMaterialForm, settings.material.kind);
        if (sampling) sampling->apply(settings);
        return settings;
    }
};

TEST(LightingNodes, AreRegisteredWithTheirSlotsAndParameters) {
    ASSERT_EQ(NodeRegistry::instance().find("Shade"), &Shade::typeInfo());
    ASSERT_EQ(NodeRegistry::instance().find("WarpedLighting"), &WarpedLighting::typeInfo());
    for (const NodeTypeInfo* info : {&Shade::typeInfo(), &WarpedLighting::typeInfo()}) {
        for (const char* slot : {"normal", "depth", "albedo"}) EXPECT_NE(info->input(slot), nullptr) << info->type << " " << slot;
        EXPECT_NE(info->output("color"), nullptr);
        for (const char* param :
             {"lights", "env_samples", "env_intensity", "material", "exponent", "bands", "form", "accumulate"})
            EXPECT_NE(info->param(param), nullptr) << info->type << " " << param;
    }
    ASSERT_NE(Shade::typeInfo().input("curvature"), nullptr);
    EXPECT_TRUE(Shade::typeInfo().input("curvature")->optional) << "read only by the radiance scaling";
    ASSERT_NE(WarpedLighting::typeInfo().input("curvature"), nullptr);
    EXPECT_FALSE(WarpedLighting::typeInfo().input("curvature")->optional);
    for (const char* param : {"strength", "sensitivity", "profile", "warp"})
        EXPECT_NE(WarpedLighting::typeInfo().param(param), nullptr) << param;
    for (const NodeTypeInfo* info : {&Shade::typeInfo(), &WarpedLighting::typeInfo()})
        for (const char* param : {"scaling", "scaling_invert", "scale"})
            EXPECT_NE(info->param(param), nullptr) << info->type << " " << param;
    // A bad light is reported when it is set (the lights are parsed then, not per frame),
    // naming the node and the parameter, and the previous value stays.
    std::unique_ptr<Node> node = NodeRegistry::instance().create("Shade", "shade");
    const nlohmann::json before = node->params().at("lights");
    try {
        node->setParam("lights", nlohmann::json::parse(R"([{"type": "spot"}])"));
        ADD_FAILURE() << "no error for an unknown light type";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("node 'shade': parameter 'lights'[0]"), std::string::npos) << error.what();
    }
    EXPECT_EQ(node->params().at("lights"), before);
    // Enum values are resolved to their index when set; an unknown one names the choices.
    node->setParam("form", "jacobian");
    EXPECT_EQ(Shade::typeInfo().param("form")->choices.at(node->enumIndex("form")), "jacobian");
    try {
        node->setParam("form", "nonsense");
        ADD_FAILURE() << "no error for an unknown enum value";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("node 'shade': parameter 'form'"), std::string::npos) << message;
        EXPECT_NE(message.find("jacobian"), std::string::npos) << message;
    }
    EXPECT_EQ(Shade::typeInfo().param("form")->choices.at(node->enumIndex("form")), "jacobian");
}

TEST_F(LightingTest, GpuMatchesTheCppReferenceForEveryMaterial) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    const MipChain chain = readBackMipChain(context(), environment.image());
    const SamplingReference sampling(environment.pixels());
    ASSERT_EQ(chain.levels(), 7u);
    // The split (env_lights > 0) of a map with many texels above the threshold, so that there are lights.
    const EnvironmentMap spotted(context(), compiler(), makeRandomEnvironment(64, seed + 2, 60.0f), "spotted");
    const MipChain spottedChain = readBackMipChain(context(), spotted.image());
    const SplitReference split(context(), compiler(), spotted, 6);
    ASSERT_EQ(split.lights.lights.size(), 6u);
    size_t checked = 0;
    for (const int environmentLights : {0, 6}) {
        for (const char* form : {"mis", "forward"}) {
            for (const char* material : {"lambert", "glossy", "mirror", "toon"}) {
                for (const char* profile : {"compress", "signed"}) {
                    // Both warp weights, one with each profile.
                    const char* weight = std::string(profile) == "compress" ? "jacobian" : "brightness";
                    const nlohmann::json params = {{"lights", testLights()},
                                                   {"env_samples", 9},
                                                   {"material", material},
                                                   {"exponent", 24.0},
                                                   {"bands", 4},
                                                   {"strength", 1.5},
                                                   {"sensitivity", 0.3},
                                                   {"profile", profile},
                                                   {"env_intensity", 0.8},
                                                   {"form", form},
                                                   {"warp_weight", weight},
                                                   {"env_lights", environmentLights}};
                    const uint32_t frameNumber = seed + 7;
                    const bool splitting = environmentLights > 0;
                    const std::vector<glm::vec4> gpu =
                        run("WarpedLighting", params, frame, splitting ? &spotted : &environment, frameNumber);
                    LightingSettings settings =
                        settingsFor(params, frameNumber, frame.frame.width, frame.frame.height, &sampling);
                    if (splitting) split.apply(settings, testCamera(), 0.8f);
                    checked += matchingPixels(
                        gpu, settings, splitting ? spottedChain : chain, frame,
                        std::string(form) + " " + material + " " + profile + " env_lights " + std::to_string(environmentLights));
                }
            }
        }
    }
    // The MIS form unwarped (Shade): the same estimator with lambda = (1, 1).
    // Glossy at exponents whose control variate uses another map (128) or none (above 362).
    for (const auto& [material, exponent] :
         {std::pair{"lambert", 24.0}, {"glossy", 24.0}, {"glossy", 100.0}, {"glossy", 500.0}}) {
        const nlohmann::json params = {{"lights", testLights()}, {"env_samples", 8}, {"material", material},
                                       {"exponent", exponent},   {"env_lights", 0},  {"form", "mis"}};
        const std::vector<glm::vec4> gpu = run("Shade", params, frame, &environment, seed + 3);
        LightingSettings settings = settingsFor(params, seed + 3, frame.frame.width, frame.frame.height, &sampling);
        settings.warp.enabled = false;
        checked +=
            matchingPixels(gpu, settings, chain, frame, std::string("Shade mis ") + material + " " + std::to_string(exponent));
    }
    // Delta lights only (env_samples 0): the variants compiled without the environment term.
    for (const char* node : {"WarpedLighting", "Shade"})
        for (const char* material : {"lambert", "glossy", "mirror", "toon"}) {
            const bool warping = std::string(node) == "WarpedLighting";
            nlohmann::json params = {
                {"lights", testLights()}, {"env_samples", 0}, {"material", material}, {"exponent", 24.0}, {"bands", 4}};
            if (warping) params["strength"] = 1.5;
            const std::vector<glm::vec4> gpu = run(node, params, frame, &environment, seed + 5);
            LightingSettings settings = settingsFor(params, seed + 5, frame.frame.width, frame.frame.height, &sampling);
            settings.warp.enabled = warping;
            checked += matchingPixels(gpu, settings, chain, frame, std::string(node) + " delta lights " + material);
        }
    // The radiance scaling per light (`scaling`, LW_SCALING): the lights, the split's lights and
    // the sampled residual, warped and not, both signs.
    for (const char* node : {"WarpedLighting", "Shade"})
        for (const char* material : {"lambert", "glossy", "mirror", "toon"}) {
            const bool warping = std::string(node) == "WarpedLighting";
            nlohmann::json params = {{"lights", testLights()},
                                     {"env_samples", 9},
                                     {"material", material},
                                     {"exponent", 24.0},
                                     {"bands", 4},
                                     {"env_lights", 6},
                                     {"env_intensity", 0.8},
                                     {"scaling", 0.7},
                                     {"scale", 3.0},
                                     {"scaling_invert", std::string(material) == "glossy"}};
            if (warping) params["strength"] = 1.5;
            const std::vector<glm::vec4> gpu = run(node, params, frame, &spotted, seed + 9);
            LightingSettings settings = settingsFor(params, seed + 9, frame.frame.width, frame.frame.height, &sampling);
            settings.warp.enabled = warping;
            split.apply(settings, testCamera(), 0.8f);
            checked += matchingPixels(gpu, settings, spottedChain, frame, std::string(node) + " scaling " + material);
        }
    EXPECT_EQ(checked, 52u * 24 * 16);
}

// sigma(s, beta) of I3D 2010 in its quotient form, alpha = 0.1 (the twins evaluate 1 + ...).
double papersScalingFunction(double s, double beta) {
    const double alpha = 0.1, decay = std::exp(-beta);
    return (alpha * decay + s * (1.0 - alpha - alpha * decay)) / (alpha + s * (decay - alpha - alpha * decay));
}

// beta of the radiance scaling per light at a curvature texel, written out from docs/lighting.md.
double papersScalingCurvature(glm::vec4 curvature, double enhancement, double scale, bool invert) {
    const double c0 = (double(curvature.x) + double(curvature.y)) * std::max(scale, 1.0);
    const double c = std::clamp(std::tanh(c0 * 15.0 * enhancement / 3.11622), -1.0, 1.0) / 2.0;
    return invert ? -c : c;
}

// Radiance scaling per light (docs/lighting.md, "Radiance scaling per light") under the delta
// lights, against I3D 2010's formula written out here in double apart from the twins: per light,
// its reflected radiance times sigma(s, beta) in the quotient form, s the light's shading value
// (max(n.l, 0) for Lambert, the toon response, the Phong lobe (r.l)^n for glossy) and beta from
// the curvature texel. Random curvatures of both signs, a random enhancement and scale, with and
// without invert. The shading value n.l for glossy, no factor 1/2 in beta, the scale ignored or
// the sum scaled instead of each light each fail; the unscaled image differs from it.
TEST_F(LightingTest, RadianceScalingPerLightIsThePapersFormulaPerDeltaLight) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed ^ 0x5ca1edu);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const SyntheticFrame& f = frame.frame;
    for (const char* material : {"lambert", "glossy", "toon"}) {
        for (const bool invert : {false, true}) {
            const double enhancement = double(float(0.2 + 0.8 * unit(rng)));
            const double scale = double(float(unit(rng) < 0.3 ? 0.5 : 1.0 + 3.0 * unit(rng)));
            const nlohmann::json params = {
                {"lights", testLights()}, {"env_samples", 0}, {"material", material},    {"exponent", 24.0}, {"bands", 4},
                {"scaling", enhancement}, {"scale", scale},   {"scaling_invert", invert}};
            const std::vector<glm::vec4> gpu = run("Shade", params, frame, nullptr, seed);
            const LightingSettings settings = settingsFor(params, seed, f.width, f.height);
            const std::string what = std::string(material) + (invert ? " inverted" : "") + ", e " + std::to_string(enhancement) +
                                     ", scale " + std::to_string(scale);
            size_t checked = 0, changed = 0;
            for (size_t i = 0; i < gpu.size(); ++i) {
                if (!(f.depth[i] > 0.0f)) continue;
                const glm::ivec2 pixel(int(i % f.width), int(i / f.width));
                const glm::dvec3 n = glm::normalize(glm::dvec3(glm::vec3(f.normal[i])));
                const glm::dvec3 p(settings.view.viewPosition(pixel, f.depth[i]));
                const glm::dvec3 eye(settings.view.toEye(pixel, f.depth[i]));
                const glm::dvec3 r = 2.0 * glm::dot(n, eye) * n - eye;
                const glm::dvec3 albedo(glm::vec3(f.albedo[i]));
                const double beta = papersScalingCurvature(f.curvature[i], enhancement, scale, invert);
                glm::dvec3 scaled(0.0), plain(0.0);
                bool nearBandEdge = false;
                for (const GpuLight& light : settings.lights) {
                    glm::dvec3 l(light.vector), irradiance(light.radiance);
                    if (light.type == LightType::Point) {
                        const glm::dvec3 d = glm::dvec3(light.vector) - p;
                        l = glm::normalize(d);
                        irradiance /= glm::dot(d, d);
                    }
                    const double cosine = glm::dot(n, l);
                    double shading = std::max(cosine, 0.0);
                    glm::dvec3 reflected = albedo / kPi * shading;
                    if (std::string(material) == "toon") {
                        const double bands = 4.0 * std::clamp(cosine, 0.0, 1.0);
                        nearBandEdge = nearBandEdge || (cosine > -1e-4 && cosine < 1.0 &&
                                                        std::abs(4.0 * cosine - std::round(4.0 * cosine)) < 1e-4);
                        shading = std::ceil(bands) / 4.0;
                        reflected = albedo / kPi * shading;
                    } else if (std::string(material) == "glossy") {
                        const double toMirror = glm::dot(r, l);
                        shading = toMirror > 0.0 ? std::pow(toMirror, 24.0) : 0.0;
                        reflected = albedo * (26.0 / (2.0 * kPi) * shading * std::max(cosine, 0.0));
                    }
                    scaled += reflected * irradiance * papersScalingFunction(shading, beta);
                    plain += reflected * irradiance;
                }
                if (nearBandEdge) continue;  // float n.l may fall in the other band
                ++checked;
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(gpu[i][c], scaled[c], 1e-4 * std::max(1.0, std::abs(scaled[c])))
                        << what << ", pixel (" << pixel.x << ", " << pixel.y << ") channel " << c << ", beta " << beta;
                changed += std::abs(scaled.g - plain.g) > 0.01 * plain.g;
            }
            EXPECT_GT(checked, gpu.size() / 2) << what;
            EXPECT_GT(changed, checked / 4) << what << ": the scaling changes the image";
        }
    }
}

// Radiance scaling per light under a constant environment L (the whole map sampled, forward
// form): Lambert's reflected radiance is then albedo L 2 Integral_0^1 mu sigma(mu, beta) d mu for
// every normal (the hemisphere about n sees L everywhere), by Simpson's rule here, and the
// mirror's is albedo L sigma(1, beta) = albedo L e^beta exactly. A constant curvature gives one
// beta, of either sign (invert). The Lambert estimate is a mean over 64 frames of 16 cosine samples,
// checked as the mean over the covered pixels within 0.4 %, while the scaling moves it by 6 % or more.
TEST_F(LightingTest, RadianceScalingPerLightIntegratesAConstantEnvironmentAnalytically) {
    const uint32_t seed = test::testSeed();
    SyntheticFrame synthetic = makeFrame(24, 16, seed, false);
    const float kappa = 0.08f;  // 1/pixel: c0 = 2 kappa max(2, 1) = 0.32, beta = tanh(0.32 * 15 / 3.11622) / 2 = 0.456
    for (glm::vec4& curvature : synthetic.curvature) curvature = {kappa, kappa, 1.0f, 0.0f};
    const GpuFrame frame(context(), synthetic);
    const SyntheticFrame& f = frame.frame;
    const glm::vec3 value(0.7f, 0.5f, 0.25f);
    const EnvironmentMap environment(context(), compiler(), constantEnvironment(64, value), "constant");
    const glm::dvec3 stored(glm::unpackHalf1x16(glm::packHalf1x16(value.x)), glm::unpackHalf1x16(glm::packHalf1x16(value.y)),
                            glm::unpackHalf1x16(glm::packHalf1x16(value.z)));
    for (const bool invert : {false, true}) {
        const double beta = papersScalingCurvature(f.curvature[0], 0.6, 2.0, invert);
        // 2 Integral_0^1 mu sigma(mu, beta) d mu, Simpson's rule on 2000 intervals.
        constexpr int kIntervals = 2000;
        double integral = 0.0;
        for (int k = 0; k <= kIntervals; ++k) {
            const double mu = double(k) / kIntervals;
            const double weight = k == 0 || k == kIntervals ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
            integral += weight * mu * papersScalingFunction(mu, beta);
        }
        integral *= 2.0 / (3.0 * kIntervals);
        ASSERT_GT(std::abs(integral - 1.0), 0.06) << "beta " << beta;
        const nlohmann::json base = {{"lights", nlohmann::json::array()},
                                     {"env_samples", 16},
                                     {"env_lights", 0},
                                     {"form", "forward"},
                                     {"scaling", 0.6},
                                     {"scale", 2.0},
                                     {"scaling_invert", invert}};
        nlohmann::json lambert = base, mirror = base;
        lambert["material"] = "lambert";
        mirror["material"] = "mirror";
        const std::vector<glm::vec4> diffuse = runFrames("Shade", lambert, frame, &environment, seed, 64).back();
        const std::vector<glm::vec4> mirrored = run("Shade", mirror, frame, &environment, seed);
        glm::dvec3 ratio(0.0);
        size_t covered = 0;
        for (size_t i = 0; i < diffuse.size(); ++i) {
            if (!(f.depth[i] > 0.0f)) continue;
            ++covered;
            const glm::dvec3 albedo(glm::vec3(f.albedo[i]));
            ratio += glm::dvec3(glm::vec3(diffuse[i])) / (albedo * stored);
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(mirrored[i][c], albedo[c] * stored[c] * std::exp(beta), 1e-5)
                    << "mirror, pixel " << i << ", beta " << beta;
        }
        ASSERT_GT(covered, diffuse.size() / 2);
        ratio /= double(covered);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(ratio[c], integral, 0.004 * integral) << "Lambert, channel " << c << ", beta " << beta;
    }
}

// `scaling` turns the radiance scaling's variant on and off, so crossing 0 rebuilds the graph and
// a change within (0, 1] does not; Shade with the scaling on and no `curvature` input is an
// lw::Error naming the node when the graph is set up.
TEST_F(LightingTest, ScalingCrossingZeroRebuildsTheGraphAndNeedsTheCurvature) {
    std::unique_ptr<Node> node = NodeRegistry::instance().create("Shade", "plain");
    EXPECT_TRUE(node->setParam("scaling", 0.5)) << "0 -> 0.5 turns it on";
    const GpuFrame frame(context(), makeFrame(8, 8, test::testSeed(), false));
    FrameInputs inputs;
    inputs.camera = testCamera();
    RenderGraph graph(context());
    graph.setOutputExtent({8, 8});
    const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    for (const auto& [name, image] : {std::pair<const char*, const Image*>{"gb.normal", &frame.normal},
                                      {"gb.depth", &frame.depth},
                                      {"gb.albedo", &frame.albedo}})
        graph.importImage(name, *image, sampled, sampled);
    NodeSetup setup(graph, context(), compiler(), inputs, "plain",
                    [](const std::string& slot) { return slot == "curvature" ? std::string() : "gb." + slot; });
    try {
        node->setup(setup);
        ADD_FAILURE() << "no error for the scaling without a curvature input";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("node 'plain' (Shade)"), std::string::npos) << message;
        EXPECT_NE(message.find("curvature"), std::string::npos) << message;
    }
    EXPECT_FALSE(node->setParam("scaling", 0.8)) << "within (0, 1]: a push constant";
    EXPECT_TRUE(node->setParam("scaling", 0.0)) << "0.8 -> 0 turns it off";
}

// The lit_sphere material (docs/lighting.md) on a picture linear in uv, (u, v, 1/4) with u, v in
// multiples of 1/128 (exact in half floats; bilinear filtering reproduces it exactly): unwarped
// (Shade) it must be albedo times the picture at the normal itself, uv = n.xy / 2 + 1/2,
// clamped to the outer texel centres; warped it must be shadePixel's, at the warped mirror
// normal, and the warp must change it. The sampler's 8-bit sub-texel weights move a lookup by
// at most 1/256 of a texel's step; m = normalize(r + e) loses ~1e-7 / |n.e| in float at grazing
// pixels. A flipped v, a lookup at n instead of n / 2 + 1/2 or -n behind the eye fail at once.
TEST_F(LightingTest, LitSphereMaterialReadsThePictureAtTheWarpedMirrorNormal) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    const MipChain chain = readBackMipChain(context(), environment.image());
    constexpr uint32_t kSize = 64;
    ImageRGBA32F picture{kSize, kSize, {}, 0};
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x)
            picture.texels.insert(picture.texels.end(), {(x + 0.5f) / kSize, 1.0f - (y + 0.5f) / kSize, 0.25f, 1.0f});
    const std::filesystem::path file = test::makeTempDir("lw_lit_sphere_material") / "sphere.exr";
    writeImage(file, kSize, kSize, 4, picture.texels, ImageEncoding::Float32);
    const nlohmann::json params = {{"material", "lit_sphere"}, {"lit_sphere", file.string()}, {"lights", testLights()}};
    nlohmann::json warping = params;
    warping.update({{"strength", 1.5}, {"sensitivity", 0.3}, {"profile", "signed"}});
    const std::vector<glm::vec4> shade = run("Shade", params, frame, &environment, seed);
    const std::vector<glm::vec4> warped = run("WarpedLighting", warping, frame, &environment, seed);
    const SyntheticFrame& f = frame.frame;
    const ViewUniforms view = ViewUniforms::from(testCamera(), f.width, f.height);
    const double lowest = 0.5 / kSize, highest = 1.0 - lowest;
    size_t covered = 0, changed = 0;
    for (size_t i = 0; i < shade.size(); ++i) {
        if (!(f.depth[i] > 0.0f)) continue;
        ++covered;
        const glm::ivec2 pixel(int(i % f.width), int(i / f.width));
        const glm::dvec3 n = glm::normalize(glm::dvec3(glm::vec3(f.normal[i])));
        const double facing = std::abs(glm::dot(n, glm::dvec3(view.toEye(pixel, f.depth[i]))));
        const glm::dvec2 uv = glm::clamp(glm::dvec2(n.x, n.y) * 0.5 + 0.5, glm::dvec2(lowest), glm::dvec2(highest));
        const glm::dvec3 expected = glm::dvec3(glm::vec3(f.albedo[i])) * glm::dvec3(uv, 0.25);
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(shade[i][c], expected[c], 1e-4 + 1e-6 / std::max(facing, 1e-3))
                << "pixel (" << pixel.x << ", " << pixel.y << ") channel " << c << ", |n.e| " << facing;
        ASSERT_EQ(shade[i].a, 1.0f);
        const glm::vec4 difference = glm::abs(warped[i] - shade[i]);
        changed += std::max({difference.r, difference.g, difference.b}) > 1e-3f;
    }
    EXPECT_GT(covered, shade.size() / 2);
    EXPECT_GT(changed, covered / 4) << "the warp bends the lookup";
    LightingSettings settings = settingsFor(warping, seed, f.width, f.height);
    std::vector<float> halves = picture.texels;  // as the GPU holds them: exact here
    for (float& value : halves) value = glm::unpackHalf1x16(glm::packHalf1x16(value));
    ASSERT_EQ(halves, picture.texels);
    settings.litSphere = &picture;
    EXPECT_EQ(matchingPixels(warped, settings, chain, frame, "lit_sphere warped"), warped.size());
}

// The lit_sphere material's convex/concave pair (`lit_spheres` = pair, MeshLab's) on two pictures
// linear in uv, convex (u, v, 1/4) and concave (1 - u, 1/2, v) (exact in half floats, reproduced
// exactly by bilinear filtering), on random curvatures of both signs: unwarped (Shade, reading its
// optional `curvature`) each pixel must be albedo times mix(concave, convex, smoothstep(0.3, 0.7,
// c_t / 2 + 1/2)) at uv = n.xy / 2 + 1/2, c_t the analysis curvature at `transition`, written out
// here in double; warped, with the radiance scaling on too (sigma(|colour|, beta)), it must be
// shadePixel's. Pixels of the convex picture alone, the concave one alone and mixes all occur.
// Swapped pictures, the enhancement in place of the transition or a flipped invert fail.
TEST_F(LightingTest, LitSpherePairMixesThePicturesByTheCurvature) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed ^ 0x11f5u);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const SyntheticFrame& f = frame.frame;
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    const MipChain chain = readBackMipChain(context(), environment.image());
    constexpr uint32_t kSize = 64;
    const auto convexPicture = [](double u, double v) { return glm::dvec3(u, v, 0.25); };
    const auto concavePicture = [](double u, double v) { return glm::dvec3(1.0 - u, 0.5, v); };
    ImageRGBA32F convex{kSize, kSize, {}, 0}, concave{kSize, kSize, {}, 0};
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const double u = (x + 0.5) / kSize, v = 1.0 - (y + 0.5) / kSize;  // v up, row 0 at the top
            for (const auto& [picture, colour] : {std::pair{&convex, convexPicture(u, v)}, {&concave, concavePicture(u, v)}})
                picture->texels.insert(picture->texels.end(), {float(colour.x), float(colour.y), float(colour.z), 1.0f});
        }
    const std::filesystem::path folder = test::makeTempDir("lw_lit_sphere_pair");
    writeImage(folder / "convex.exr", kSize, kSize, 4, convex.texels, ImageEncoding::Float32);
    writeImage(folder / "concave.exr", kSize, kSize, 4, concave.texels, ImageEncoding::Float32);
    const double transition = double(float(0.4 + 0.6 * unit(rng)));
    const bool invert = unit(rng) < 0.5;
    const nlohmann::json params = {{"material", "lit_sphere"},
                                   {"lit_sphere", (folder / "convex.exr").string()},
                                   {"lit_sphere_concave", (folder / "concave.exr").string()},
                                   {"lit_spheres", "pair"},
                                   {"transition", transition},
                                   {"scaling_invert", invert},
                                   {"scale", 2.0}};
    const std::vector<glm::vec4> shade = run("Shade", params, frame, &environment, seed);
    const ViewUniforms view = ViewUniforms::from(testCamera(), f.width, f.height);
    const double lowest = 0.5 / kSize, highest = 1.0 - lowest;
    size_t convexOnly = 0, concaveOnly = 0, mixed = 0;
    for (size_t i = 0; i < shade.size(); ++i) {
        if (!(f.depth[i] > 0.0f)) continue;
        const glm::ivec2 pixel(int(i % f.width), int(i / f.width));
        const glm::dvec3 n = glm::normalize(glm::dvec3(glm::vec3(f.normal[i])));
        const double facing = std::abs(glm::dot(n, glm::dvec3(view.toEye(pixel, f.depth[i]))));
        const glm::dvec2 uv = glm::clamp(glm::dvec2(n.x, n.y) * 0.5 + 0.5, glm::dvec2(lowest), glm::dvec2(highest));
        const double ct = papersScalingCurvature(f.curvature[i], transition, 2.0, invert);
        const double t = std::clamp((ct / 2.0 + 0.5 - 0.3) / 0.4, 0.0, 1.0);
        const double share = t * t * (3.0 - 2.0 * t);
        convexOnly += share == 1.0, concaveOnly += share == 0.0, mixed += share > 0.0 && share < 1.0;
        const glm::dvec3 expected =
            glm::dvec3(glm::vec3(f.albedo[i])) * glm::mix(concavePicture(uv.x, uv.y), convexPicture(uv.x, uv.y), share);
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(shade[i][c], expected[c], 1e-4 + 1e-6 / std::max(facing, 1e-3))
                << "pixel (" << pixel.x << ", " << pixel.y << ") channel " << c << ", c_t " << ct << ", transition " << transition
                << (invert ? ", inverted" : "");
    }
    EXPECT_GT(convexOnly, 0u);
    EXPECT_GT(concaveOnly, 0u);
    EXPECT_GT(mixed, 0u);
    nlohmann::json warping = params;
    warping.update({{"strength", 1.5}, {"sensitivity", 0.3}, {"scaling", 0.6}});
    const std::vector<glm::vec4> warped = run("WarpedLighting", warping, frame, &environment, seed);
    LightingSettings settings = settingsFor(warping, seed, f.width, f.height);
    settings.litSphere = &convex;
    settings.litSphereConcave = &concave;
    settings.transition = transition;
    EXPECT_EQ(matchingPixels(warped, settings, chain, frame, "lit_sphere pair warped and scaled"), warped.size());
}

// The glossy control variate's map is bound when the graph is set up, for controlExponent of the
// exponent then: an exponent that moves it to another map rebuilds the graph (setParam says so),
// one that keeps it does not; Lambert's map does not depend on the exponent.
TEST_F(LightingTest, AnExponentThatChangesTheControlVariatesMapRebuildsTheGraph) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(8, 8, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(32, seed + 1), "random");
    std::vector<bool> rebuilds;
    for (const char* material : {"glossy", "lambert"})
        runFrames("WarpedLighting", {{"material", material}, {"exponent", 32.0}}, frame, &environment, seed, 2,
                  [&](uint32_t, FrameInputs&, Node& node) {
                      for (const double exponent : {40.0, 32.0, 100.0}) rebuilds.push_back(node.setParam("exponent", exponent));
                  });
    EXPECT_EQ(rebuilds, (std::vector<bool>{false, false, true, false, false, false}));
    // The environment term is compiled in or out (LW_ENVIRONMENT): env_samples crossing 0 rebuilds.
    rebuilds.clear();
    runFrames("WarpedLighting", {{"env_samples", 8}}, frame, &environment, seed, 2, [&](uint32_t, FrameInputs&, Node& node) {
        for (const int samples : {4, 0}) rebuilds.push_back(node.setParam("env_samples", samples));
    });
    EXPECT_EQ(rebuilds, (std::vector<bool>{false, true}));
}

// Progressive accumulation: K frames with a still camera are the mean of the K per-frame
// estimates of the sample blocks 0 .. K-1, all with the scramble of the first frame's number
// (the CPU twin computes each); a changed parameter and a changed camera each restart it (the
// frame after the change is that frame's estimate alone, block 0, its own seed), and with
// accumulate = false every frame is its own estimate.
TEST_F(LightingTest, AccumulatedFramesAreTheMeanOfTheFrameEstimatesAndRestartOnChanges) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    const MipChain chain = readBackMipChain(context(), environment.image());
    const SamplingReference sampling(environment.pixels());
    const SyntheticFrame& f = frame.frame;
    // The CPU mean of shadePixel over the sample blocks of `blocks` (settings' seed fixed), at
    // every pixel with its normal nudged by `trial` (agreeingPixels).
    const auto pixelMean = [&](const LightingSettings& settings, const std::vector<uint32_t>& blocks, size_t i, uint32_t trial) {
        LightingSettings frameSettings = settings;
        ReferencePixel mean{glm::dvec4(0.0), glm::dvec4(0.0), glm::dvec4(0.0)};
        for (const uint32_t block : blocks) {
            frameSettings.accumulationIndex = block;
            const ReferencePixel estimate =
                referencePixel(frameSettings, chain, glm::ivec2(int(i % f.width), int(i / f.width)), f.depth[i],
                               nudged(glm::vec3(f.normal[i]), trial), glm::vec3(f.albedo[i]), nudged(f.curvature[i], trial));
            mean.value += estimate.value / double(blocks.size());
            mean.magnitude += estimate.magnitude / double(blocks.size());
            mean.samplingError += estimate.samplingError / double(blocks.size());
        }
        return mean;
    };
    // Every pixel as agreeingPixels counts them.
    const auto expectClose = [&](const std::vector<glm::vec4>& gpu, const LightingSettings& settings,
                                 const std::vector<uint32_t>& blocks, const std::string& what) {
        ASSERT_EQ(gpu.size(), f.depth.size()) << what;
        const auto reference = [&](size_t i, uint32_t trial) { return pixelMean(settings, blocks, i, trial); };
        EXPECT_EQ(agreeingPixels(gpu, reference, f.width, what), gpu.size()) << what;
    };
    for (const char* material : {"lambert", "glossy"}) {
        const nlohmann::json params = {{"lights", testLights()}, {"env_samples", 6},   {"material", material}, {"exponent", 24.0},
                                       {"strength", 1.5},        {"sensitivity", 0.3}, {"env_lights", 0}};
        const LightingSettings settings = settingsFor(params, seed, f.width, f.height, &sampling);

        // A still camera: frame k is the mean of blocks 0 .. k.
        const auto still = runFrames("WarpedLighting", params, frame, &environment, seed, 4);
        for (uint32_t k = 0; k < 4; ++k) {
            std::vector<uint32_t> blocks(k + 1);
            for (uint32_t b = 0; b <= k; ++b) blocks[b] = b;
            expectClose(still[k], settings, blocks, std::string(material) + " accumulated frame " + std::to_string(k));
        }
        // Accumulation is not the same as one frame alone (else the test above proves nothing).
        double change = 0.0;
        for (size_t i = 0; i < still[3].size(); ++i)
            change = std::max(change, std::abs(still[3][i].x - pixelMean(settings, {0}, i, 0).value.x));
        EXPECT_GT(change, 1e-3) << material;

        // env_intensity changes before frame 2, the camera before frame 4: each restarts.
        Camera moved = testCamera();
        moved.eye += glm::vec3(0.05f, 0.0f, 0.0f);
        const auto changed =
            runFrames("WarpedLighting", params, frame, &environment, seed, 6, [&](uint32_t k, FrameInputs& inputs, Node& node) {
                if (k == 2) node.setParam("env_intensity", 0.7);
                if (k == 4) inputs.camera = moved;
            });
        nlohmann::json dimmer = params;
        dimmer["env_intensity"] = 0.7;
        expectClose(changed[1], settings, {0, 1}, std::string(material) + " before the change");
        const LightingSettings restarted = settingsFor(dimmer, seed + 2, f.width, f.height, &sampling);
        expectClose(changed[2], restarted, {0}, std::string(material) + " after a parameter change");
        expectClose(changed[3], restarted, {0, 1}, std::string(material) + " accumulating again");
        expectClose(changed[4], settingsFor(dimmer, seed + 4, f.width, f.height, &sampling, moved), {0},
                    std::string(material) + " after a camera change");

        // accumulate = false: frame k is block 0 seeded by its own frame number plus the seed
        // offset (more than a pool window: the pool takes the frame number without it).
        nlohmann::json single = params;
        single["accumulate"] = false;
        single["seed"] = 21;
        const auto independent = runFrames("WarpedLighting", single, frame, &environment, seed, 2);
        expectClose(independent[1], settingsFor(single, seed + 1, f.width, f.height, &sampling), {0},
                    std::string(material) + " without accumulation");
    }
}

// form = jacobian: environment importance sampling from the tables of EnvironmentMap::pixels(),
// lod-0 lookups; the CPU reference (jacobianEnvironment) with the same distribution and sample
// points reproduces it. Warped (WarpedLighting) and unwarped (Shade), Lambert and glossy; the
// mirror ignores `form`.
TEST_F(LightingTest, JacobianFormGpuMatchesTheCppReference) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    const MipChain chain = readBackMipChain(context(), environment.image());
    const EnvironmentDistribution distribution(environment.pixels());
    size_t checked = 0;
    for (const char* material : {"lambert", "glossy", "mirror"}) {
        for (const char* type : {"WarpedLighting", "Shade"}) {
            const bool warped = std::string(type) == "WarpedLighting";
            nlohmann::json params = {{"lights", testLights()}, {"env_samples", 8},     {"material", material}, {"exponent", 24.0},
                                     {"form", "jacobian"},     {"env_intensity", 0.8}, {"env_lights", 0}};
            if (warped) params.update({{"strength", 1.5}, {"sensitivity", 0.3}, {"profile", "signed"}});
            const uint32_t frameNumber = seed + 11;
            const std::vector<glm::vec4> gpu = run(type, params, frame, &environment, frameNumber);
            LightingSettings settings = settingsFor(params, frameNumber, frame.frame.width, frame.frame.height);
            settings.warp.enabled = warped;
            settings.form = EnvironmentForm::Jacobian;
            settings.distribution = &distribution;
            checked += matchingPixels(gpu, settings, chain, frame, std::string(material) + " " + type);
            if (std::string(material) == "mirror") {  // the mirror ignores `form`
                nlohmann::json forward = params;
                forward["form"] = "forward";
                const std::vector<glm::vec4> mirror = run(type, forward, frame, &environment, frameNumber);
                EXPECT_TRUE(bitIdentical(mirror, gpu)) << type;
            }
        }
    }
    EXPECT_EQ(checked, 6u * 24 * 16);
}

// The reflected radiance by the midpoint rule on a polar grid, L_i the bilinear level 0 of
// `chain`: no sampling and no filtering, and none of the twin's estimators, only the BRDFs
// (shading.hpp), the warp and the brightness weight (warp.hpp) and the lat-long lookup.
// - Exact Jacobian weight: Integral rho(e, l) <n.l> L_i(W(l)) dl over the light's direction l, on
//   the hemisphere around the lobe's axis (n for Lambert, r for glossy: the integrand is 0 beyond).
// - Brightness weight: the same integral with P(W(l)) / J(W(l)), written after the change of
//   variables l' = W(l) (dl = J dl') as Integral rho(e, W^-1 l') <n.W^-1 l'> L_i(l') P(l') dl'
//   over the whole sphere of lookups l', poles at +-e. In l, P / J reaches ~1e4 in a wedge a
//   fraction of a degree wide by -e, into which J folds a wide band of the map (lambda (4, 0.25)):
//   a grid there is right only by luck (5 % off at 256 rings for one seed in 40). In l', P is
//   bounded by max(lambda / lambda')^3 and J is not needed at all.
glm::dvec3 quadrature(const Surface& s, const MaterialParams& m, const MipChain& chain, const glm::dmat3& viewToWorld,
                      int rings) {
    const bool glossy = m.kind == ShadingModel::Glossy;
    const bool overLookups = s.warped && s.weight == WarpWeight::Brightness;
    const BasicLocalFrame<double> axis = overLookups ? s.frame : BasicLocalFrame<double>::fromAxis(glossy ? s.r : s.n);
    const double extent = overLookups ? kPi : 0.5 * kPi;  // polar angle covered
    const int segments = 2 * rings;
    glm::dvec3 sum(0.0);
    for (int a = 0; a < rings; ++a) {
        const double theta = extent * (a + 0.5) / rings;
        const double weight = extent / rings * (2.0 * kPi / segments) * std::sin(theta);
        for (int b = 0; b < segments; ++b) {
            const double phi = 2.0 * kPi * (b + 0.5) / segments;
            const glm::dvec3 direction =
                axis.toWorld(glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
            glm::dvec3 l = direction, lookup = direction;
            double warpWeight = 1.0;
            if (overLookups) {
                const glm::dvec3 local = s.frame.toLocal(lookup);
                const glm::dvec3 seenFrom = unwarp(local, s.lambda);
                l = s.frame.toWorld(seenFrom);
                warpWeight = brightnessWeight(local, seenFrom);
            } else if (s.warped) {
                lookup = s.frame.toWorld(warp(s.frame.toLocal(l), s.lambda));
            }
            const double cosine = std::max(glm::dot(s.n, l), 0.0);
            if (cosine == 0.0) continue;
            const glm::dvec3 rho = glossy ? phongBrdf(s.albedo, m.exponent, s.r, l) : lambertBrdf(s.albedo);
            sum += weight * warpWeight * cosine * rho * chain.bilinear(0, latLongUv(viewToWorld * lookup));
        }
    }
    return sum;
}

// Every form on the GPU against the independent quadrature above, per pixel, on a smooth map:
// d = estimate - quadrature over the surface pixels of 4 frames (each pixel has its own
// scramble, so the d are independent) has a mean within 5 of its standard errors measured from
// its spread (+2e-4 of the mean for the quadrature and float rounding) for the unbiased forms,
// (J) and MIS; the (F) form's filtered lookups blur, a bias by design that must stay below
// 0.5% of the mean here (measured ~0.1%). With the exact weight: the brightness weight's
// N = P / J varies across a filtered footprint, which the lod does not follow, so (F) blurs by up
// by up to several percent with it (docs/lighting_measurements.md); the brightness-weighted MIS and (J) are unbiased by the CPU
// quadrature test below and match the GPU per pixel (GpuMatchesTheCppReferenceForEveryMaterial).
TEST_F(LightingTest, EveryFormAgreesWithAnIndependentQuadratureOnTheGpu) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeSmoothEnvironment(128, seed + 1), "smooth");
    const MipChain chain = readBackMipChain(context(), environment.image());
    double worstSigma = 0.0, worstBias = 0.0;
    for (const char* material : {"lambert", "glossy"}) {
        for (const double strength : {0.0, 1.5}) {
            // The exact path (env_lights 0): the split's lights stand for their clusters within a
            // bound of their own (EnvironmentLights.ConserveThePowerAndStayWithinThePointLightBound),
            // a bias this test would count (0.15% of the mean with the default count here).
            nlohmann::json params = {{"lights", nlohmann::json::array()},
                                     {"env_samples", 128},
                                     {"env_lights", 0},
                                     {"material", material},
                                     {"exponent", 8.0},
                                     {"strength", strength},
                                     {"sensitivity", 0.3},
                                     {"warp_weight", "jacobian"}};
            const LightingSettings settings = settingsFor(params, 0, frame.frame.width, frame.frame.height);
            std::vector<glm::dvec3> exact(frame.frame.depth.size());
            for (uint32_t y = 0; y < frame.frame.height; ++y) {
                for (uint32_t x = 0; x < frame.frame.width; ++x) {
                    const size_t i = size_t(y) * frame.frame.width + x;
                    if (!(frame.frame.depth[i] > 0.0f)) continue;
                    const Surface s =
                        makeSurface(settings.view, glm::ivec2(x, y), frame.frame.depth[i], glm::vec3(frame.frame.normal[i]),
                                    glm::vec3(frame.frame.albedo[i]), settings.warp, frame.frame.curvature[i]);
                    exact[i] = quadrature(s, settings.material, chain, settings.viewToWorld, 128);
                }
            }
            for (const char* form : {"forward", "jacobian", "mis"}) {
                params["form"] = form;
                glm::dvec3 sum(0.0), sumSquares(0.0), sumExact(0.0);
                size_t count = 0;
                for (uint32_t k = 0; k < 4; ++k) {
                    const std::vector<glm::vec4> estimate = run("WarpedLighting", params, frame, &environment, seed + k);
                    for (size_t i = 0; i < exact.size(); ++i) {
                        if (!(frame.frame.depth[i] > 0.0f)) continue;
                        const glm::dvec3 d = glm::dvec3(glm::vec3(estimate[i])) - exact[i];
                        sum += d, sumSquares += d * d, sumExact += exact[i];
                        ++count;
                    }
                }
                ASSERT_GT(count, 100u);
                const double n = double(count);
                const bool filtered = std::string(form) == "forward";
                for (int c = 0; c < 3; ++c) {
                    const double mean = sum[c] / n;
                    const double standardError = std::sqrt(std::max(sumSquares[c] / n - mean * mean, 0.0) / (n - 1.0));
                    const double tolerance = (filtered ? 5e-3 : 2e-4) * sumExact[c] / n;
                    if (filtered)
                        worstBias = std::max(worstBias, std::abs(mean) / (sumExact[c] / n));
                    else
                        worstSigma = std::max(worstSigma, std::max(std::abs(mean) - tolerance, 0.0) / standardError);
                    EXPECT_LE(std::abs(mean), 5.0 * standardError + tolerance)
                        << form << " " << material << " strength " << strength << " channel " << c << ": mean of d " << mean
                        << ", standard error " << standardError << ", mean radiance " << sumExact[c] / n;
                }
            }
        }
    }
    std::printf("GPU vs quadrature: (J) and MIS within the tolerance + %.2f standard errors; (F) blur bias up to %.3f%%\n",
                worstSigma, 100.0 * worstBias);
}

// env_lights = -1 and form = auto (the defaults) evaluate the material's count of environment
// lights (environmentLightCount) with the material's estimator (environmentForm): every material's
// image is bit for bit the one of its count and form given explicitly; Lambert's (32) is not the
// one of 128 lights, and glossy's (forward) and Lambert's and toon's (mis) not the other form's,
// so one choice for all would fail.
TEST_F(LightingTest, TheDefaultEnvironmentLightCountAndFormAreTheMaterials) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap spotted(context(), compiler(), makeRandomEnvironment(64, seed + 2, 60.0f), "spotted");
    const double threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(spotted.pixels());
    ASSERT_EQ(environmentLights(spotted.pixels(), threshold, 128).lights.size(), 128u) << "too few excess texels for 128 lights";
    struct Case {
        const char* material;
        ShadingModel model;
        int count;
        EnvironmentForm form;
    };
    const Case cases[] = {{"lambert", ShadingModel::Lambert, 32, EnvironmentForm::Mis},
                          {"glossy", ShadingModel::Glossy, 128, EnvironmentForm::Forward},
                          {"mirror", ShadingModel::Mirror, 0, EnvironmentForm::Forward},
                          {"toon", ShadingModel::Toon, 128, EnvironmentForm::Mis}};
    const auto formName = [](EnvironmentForm form) { return form == EnvironmentForm::Forward ? "forward" : "mis"; };
    for (const auto& [material, model, expected, expectedForm] : cases) {
        const int count = environmentLightCount(kMaterialEnvironmentLights, model);
        EXPECT_EQ(count, expected) << material;
        EXPECT_EQ(environmentLightCount(7, model), 7) << material << ": an explicit count is kept";
        if (model != ShadingModel::Mirror) {
            EXPECT_EQ(environmentForm(kMaterialForm, model), expectedForm) << material;
        }
        EXPECT_EQ(environmentForm(int(EnvironmentForm::Jacobian), model), EnvironmentForm::Jacobian) << material;
        const nlohmann::json params = {{"env_samples", 8}, {"material", material}, {"lights", nlohmann::json::array()}};
        nlohmann::json given = params;
        given["env_lights"] = count;
        given["form"] = formName(expectedForm);
        const std::vector<glm::vec4> byDefault = run("WarpedLighting", params, frame, &spotted, seed);
        EXPECT_TRUE(bitIdentical(byDefault, run("WarpedLighting", given, frame, &spotted, seed))) << material;
        if (model == ShadingModel::Mirror) continue;
        nlohmann::json otherForm = given;
        otherForm["form"] = formName(expectedForm == EnvironmentForm::Mis ? EnvironmentForm::Forward : EnvironmentForm::Mis);
        EXPECT_FALSE(bitIdentical(byDefault, run("WarpedLighting", otherForm, frame, &spotted, seed))) << material;
        if (count != 128) {
            given["env_lights"] = 128;
            EXPECT_FALSE(bitIdentical(byDefault, run("WarpedLighting", given, frame, &spotted, seed))) << material;
        }
    }
}

TEST_F(LightingTest, StrengthZeroAndWarpOffReproduceShadeBitExactly) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    for (const char* material : {"lambert", "glossy", "mirror", "toon"}) {
        const nlohmann::json shading = {{"lights", testLights()}, {"env_samples", 8}, {"material", material}};
        const std::vector<glm::vec4> shade = run("Shade", shading, frame, &environment, seed);
        nlohmann::json zero = shading;
        zero["strength"] = 0.0;
        nlohmann::json off = shading;
        off["warp"] = false;
        off["strength"] = 3.0;
        nlohmann::json on = shading;
        on["strength"] = 3.0;
        for (const auto& [what, params, expectEqual] :
             {std::tuple{"strength 0", zero, true}, std::tuple{"warp off", off, true}, std::tuple{"warped", on, false}}) {
            const std::vector<glm::vec4> warped = run("WarpedLighting", params, frame, &environment, seed);
            ASSERT_EQ(warped.size(), shade.size());
            EXPECT_EQ(bitIdentical(warped, shade), expectEqual) << material << ", " << what;  // warping does change the image
        }
    }
}

TEST_F(LightingTest, NoNanOrInfForExtremeInputs) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, true));
    const EnvironmentMap environment(context(), compiler(), makeRandomEnvironment(64, seed + 1), "random");
    nlohmann::json lights = testLights();
    lights.push_back({{"type", "point"}, {"position", {0.0, 0.0, 0.0}}, {"intensity", 1.0}});  // at the eye
    for (const char* material : {"lambert", "glossy", "mirror", "toon"}) {
        for (double exponent : {0.0, 1e4}) {
            for (const char* profile : {"compress", "signed"}) {
                for (const char* form : {"forward", "jacobian", "mis"}) {
                    const nlohmann::json params = {{"lights", lights},     {"env_samples", 3}, {"material", material},
                                                   {"exponent", exponent}, {"strength", 8.0},  {"sensitivity", 1e-3},
                                                   {"profile", profile},   {"scale", 256.0},   {"form", form}};
                    for (const glm::vec4& texel : run("WarpedLighting", params, frame, &environment, seed)) {
                        for (int c = 0; c < 4; ++c)
                            ASSERT_TRUE(std::isfinite(texel[c]))
                                << material << " exponent " << exponent << " " << profile << " " << form;
                    }
                }
            }
        }
    }
}

// "The warp moves light, it creates none". (F) form: its samples and weights do not depend on
// W, only the lookups do, so with a constant environment warped == unwarped on the GPU (up to
// float rounding), and for Lambert both equal L * albedo. (J) form: the integral of
// rho(W^-1 l) <n.W^-1 l> J over the sphere is the unwarped directional albedo; checked on the
// CPU at high N, for constant environment lighting and for a dense set of directional lights.
TEST_F(LightingTest, ConstantEnvironmentIsNotChangedByTheWarp) {
    const uint32_t seed = test::testSeed();
    const GpuFrame frame(context(), makeFrame(24, 16, seed, false));
    const glm::vec3 value(0.7f, 0.5f, 0.25f);
    const EnvironmentMap environment(context(), compiler(), constantEnvironment(64, value), "constant");
    for (const char* material : {"lambert", "glossy"}) {
        // env_lights 0: the whole map sampled. A constant map is above T = 0.7 x its mean
        // everywhere, so the split would give 30% of it to lights evaluated in the (J) form.
        const nlohmann::json base = {{"lights", nlohmann::json::array()},
                                     {"env_samples", 16},
                                     {"env_lights", 0},
                                     {"material", material},
                                     {"form", "forward"}};
        nlohmann::json warped = base;
        warped["strength"] = 4.0;
        warped["warp_weight"] = "jacobian";  // the exact change of variables: moves light, creates none
        const std::vector<glm::vec4> flat = run("Shade", base, frame, &environment, seed);
        const std::vector<glm::vec4> bent = run("WarpedLighting", warped, frame, &environment, seed);
        for (size_t i = 0; i < flat.size(); ++i) {
            for (int c = 0; c < 3; ++c) {
                ASSERT_NEAR(bent[i][c], flat[i][c], 1e-5 * std::abs(flat[i][c]) + 1e-7) << material << " pixel " << i;
                if (std::string(material) == "lambert" && frame.frame.depth[i] > 0.0f) {
                    const float stored = glm::unpackHalf1x16(glm::packHalf1x16(value[c]));  // RGBA16F map
                    ASSERT_NEAR(flat[i][c], stored * frame.frame.albedo[i][c], 1e-5) << "pixel " << i;
                }
            }
        }
    }

    // CPU, (J) form with uniform sphere sampling of a constant environment, and many lights.
    const MipChain constant({constantEnvironment(16, glm::vec3(1.0f))});
    const EnvironmentDistribution uniform(constantEnvironment(16, glm::vec3(1.0f)));
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 6; ++trial) {
        Surface s;
        s.e = glm::dvec3(0, 0, 1);
        glm::dvec3 n(randomDirection(rng));
        n.z = std::abs(n.z) + 0.05;
        s.n = glm::normalize(n);
        s.r = mirror(s.e, s.n);
        s.albedo = glm::dvec3(0.8, 0.6, 0.4);
        s.weight = WarpWeight::Jacobian;
        const double angle = 0.7 * trial;
        s.frame = LocalFrameD::fromDirection(glm::dvec2(std::cos(angle), std::sin(angle)), s.e);
        const std::array<glm::dvec2, 6> lambdas{glm::dvec2(1.5, 1.0), {3.0, 2.0}, {0.5, 2.0},
                                                {6.0, 6.0},           {0.3, 0.3}, {4.0, 0.25}};
        for (const ShadingModel kind : {ShadingModel::Lambert, ShadingModel::Glossy}) {
            const MaterialParams m{kind, 8.0, 3};
            Surface unwarped = s;
            unwarped.lambda = glm::dvec2(1.0);
            unwarped.warped = false;
            Surface warped = s;
            warped.lambda = lambdas[trial];
            warped.warped = true;
            // Many independent scrambles give the estimator's mean and its standard error.
            constexpr int runs = 32;
            constexpr int count = 4096;
            glm::dvec3 mean(0.0), meanSquare(0.0);
            for (int k = 0; k < runs; ++k) {
                const glm::uvec2 scramble = pixelScramble(glm::uvec2(k, trial), seed);
                const glm::uvec2 pool = environmentPoolScramble(scramble.x, 0, 0);  // one pool per run
                const glm::dvec3 value =
                    jacobianEnvironment(warped, m, constant, uniform, glm::dmat3(1.0), count, scramble, pool) -
                    jacobianEnvironment(unwarped, m, constant, uniform, glm::dmat3(1.0), count, scramble, pool);
                mean += value / double(runs);
                meanSquare += value * value / double(runs);
            }
            const glm::dvec3 error = glm::sqrt(glm::max(meanSquare - mean * mean, 0.0) / double(runs - 1));
            for (int c = 0; c < 3; ++c)
                EXPECT_LE(std::abs(mean[c]), 5.0 * error[c] + 1e-3) << "trial " << trial << " channel " << c;

            // Directional lights on a fine sphere quadrature, each weighted by its solid angle.
            constexpr int rings = 400, segments = 800;
            std::vector<GpuLight> lights;
            for (int a = 0; a < rings; ++a) {
                const double theta = kPi * (a + 0.5) / rings;
                const double weight = 2.0 * kPi * kPi / (rings * double(segments)) * std::sin(theta);
                for (int b = 0; b < segments; ++b) {
                    const double phi = 2.0 * kPi * (b + 0.5) / segments;
                    // Around the frame's z so the quadrature resolves the warp's pole at e.
                    const glm::dvec3 local(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
                    lights.push_back({glm::vec3(s.frame.toWorld(local)), LightType::Directional, glm::vec3(float(weight))});
                }
            }
            const glm::dvec3 warpedSum = deltaLighting(warped, m, lights);
            const glm::dvec3 flatSum = deltaLighting(unwarped, m, lights);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(warpedSum[c], flatSum[c], 2e-3 * flatSum[c]) << "lights, trial " << trial;
            if (kind == ShadingModel::Lambert) {
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(flatSum[c], s.albedo[c], 1e-3);
            }
        }
    }
}

// A surface facing the camera with a random normal, its warp frame turned by lambda.x, warped by lambda.
Surface randomWarpedSurface(std::mt19937& rng, const glm::dvec2& lambda) {
    Surface s;
    s.e = glm::normalize(glm::dvec3(0.1, -0.2, 1.0));
    glm::dvec3 n(randomDirection(rng));
    n.z = std::abs(n.z) + 0.3;
    s.n = glm::normalize(n);
    s.r = mirror(s.e, s.n);
    s.albedo = glm::dvec3(0.9, 0.7, 0.5);
    s.frame = LocalFrameD::fromDirection(glm::dvec2(std::cos(lambda.x), std::sin(lambda.x)), s.e);
    s.lambda = lambda;
    s.warped = lambda != glm::dvec2(1.0);
    return s;
}

// The MIS estimator is unbiased: its mean over many scrambles equals the independent
// quadrature of the (F) integral for strong, anisotropic and stretching lambdas, Lambert and
// glossy, both warp weights, on a small map with bright spots. A BRDF sample's density in the lookup space is
// p_brdf(l) J(W(l)); a wrong transform (dividing by J instead) misweights both techniques and
// fails this by many standard errors.
// The split conserves the map's power exactly (residual + lights = map, per channel), keeps
// every texel at or below T in the residual unchanged and clamps the others to T, and its
// lights reproduce the excess's integral against smooth lobes within the second-order bound
// M/2 sum_c P_c spread_c (environment_lights.hpp), against the per-texel quadrature of the
// excess computed here from the map and the residual.
TEST(EnvironmentLights, ConserveThePowerAndStayWithinThePointLightBound) {
    const uint32_t seed = test::testSeed();
    const ImageRGBA32F map = makeRandomEnvironment(128, seed, 60.0f);
    const double threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(map);
    const ImageRGBA32F residual = environmentResidual(map, threshold);
    const auto luminance = [](const float* t) { return 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]; };
    const auto luminance3 = [](const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
    glm::dvec3 mapPower(0.0), residualPower(0.0);
    struct Texel {
        glm::dvec3 direction, power;
    };
    std::vector<Texel> excess;
    for (uint32_t y = 0; y < map.height; ++y) {
        for (uint32_t x = 0; x < map.width; ++x) {
            const size_t i = (size_t(y) * map.width + x) * 4;
            const double solidAngle = latLongTexelSolidAngle(map.width, map.height, y);
            const double before = luminance(&map.texels[i]), after = luminance(&residual.texels[i]);
            if (before <= threshold) {
                EXPECT_EQ(std::memcmp(&map.texels[i], &residual.texels[i], 4 * sizeof(float)), 0) << x << ", " << y;
            } else {
                EXPECT_NEAR(after, threshold, 1e-6 * threshold) << x << ", " << y;
            }
            glm::dvec3 difference;
            for (int c = 0; c < 3; ++c) {
                mapPower[c] += map.texels[i + c] * solidAngle;
                residualPower[c] += residual.texels[i + c] * solidAngle;
                difference[c] = (double(map.texels[i + c]) - residual.texels[i + c]) * solidAngle;
            }
            if (before > threshold)
                excess.push_back({latLongDirection(glm::dvec2((x + 0.5) / map.width, (y + 0.5) / map.height)), difference});
        }
    }
    ASSERT_GT(excess.size(), 64u);
    std::mt19937 rng(seed);
    for (const int count : {1, 8, 128, 100000}) {
        const EnvironmentLights split = environmentLights(map, threshold, count);
        const std::vector<EnvironmentLight>& lights = split.lights;
        ASSERT_EQ(lights.size(), std::min<size_t>(count, excess.size())) << count;
        // Each light's children carry its power, point along unit directions and, each about its
        // own unit centroid (the one nearest its texels), spread no more on average than the light.
        ASSERT_EQ(split.children.size(), kEnvironmentLightChildren * lights.size()) << count;
        for (size_t i = 0; i < lights.size(); ++i) {
            glm::dvec3 power(0.0);
            double spreadSum = 0.0;
            for (size_t j = kEnvironmentLightChildren * i; j < kEnvironmentLightChildren * (i + 1); ++j) {
                const EnvironmentLight& child = split.children[j];
                power += child.irradiance;
                spreadSum += luminance3(child.irradiance) * child.spread;
                EXPECT_NEAR(glm::length(child.direction), 1.0, 1e-12) << count << " lights, child " << j;
            }
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(power[c], lights[i].irradiance[c], 1e-12 * lights[i].irradiance[c]);
            EXPECT_LE(spreadSum, luminance3(lights[i].irradiance) * lights[i].spread * (1.0 + 1e-6) + 1e-15)
                << count << " lights, light " << i;
        }
        glm::dvec3 lightPower(0.0);
        double boundSum = 0.0;
        for (const EnvironmentLight& light : lights) {
            lightPower += light.irradiance;
            EXPECT_NEAR(glm::length(light.direction), 1.0, 1e-12);
            boundSum += luminance3(light.irradiance) * light.spread;
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(residualPower[c] + lightPower[c], mapPower[c], 1e-12 * mapPower[c]) << count;
        // A Phong lobe (max(r.l, 0))^n: the radially constant extension's Hessian is bounded
        // by n (n - 1) + 3 n on the unit sphere.
        const double exponent = 32.0, hessianBound = exponent * (exponent - 1.0) + 3.0 * exponent;
        for (int trial = 0; trial < 16; ++trial) {
            const glm::dvec3 axis = glm::dvec3(randomDirection(rng));
            const auto lobe = [&](const glm::dvec3& l) { return std::pow(std::max(glm::dot(axis, l), 0.0), exponent); };
            double quadrature = 0.0, estimate = 0.0;
            for (const Texel& t : excess) quadrature += lobe(t.direction) * luminance3(t.power);
            for (const EnvironmentLight& light : lights) estimate += lobe(light.direction) * luminance3(light.irradiance);
            EXPECT_LE(std::abs(estimate - quadrature), 0.5 * hessianBound * boundSum * 1.001 + 1e-6 * std::abs(quadrature))
                << count << " lights, trial " << trial;
        }
        if (count == 100000) {  // one light per texel: exact
            EXPECT_LT(boundSum, 1e-12 * luminance3(lightPower));
        }
        // The lights as the glossy lobe weighs them (widenedExponent: each cluster's spread
        // widens the normalized lobe) err less than as points, on lobes aimed at the excess, at
        // glossy's default count (with 8 lights the clusters outgrow the second-order correction: it
        // lost in 19 seeds of 150). At T = 0.7 x mean, 128 lights, 128 lobes: widened / point error
        // median 0.34, largest 0.66 over 3000 seeds (with 32 lobes and 0.6, 1 seed in 40 failed).
        if (count == environmentLightCount(kMaterialEnvironmentLights, ShadingModel::Glossy)) {
            double pointError = 0.0, widenedError = 0.0;
            std::uniform_int_distribution<size_t> pick(0, excess.size() - 1);
            for (int trial = 0; trial < 128; ++trial) {
                const glm::dvec3 axis = glm::normalize(excess[pick(rng)].direction + 0.1 * glm::dvec3(randomDirection(rng)));
                const auto normalized = [&](double n, const glm::dvec3& l) {
                    return (n + 2.0) * std::pow(std::max(glm::dot(axis, l), 0.0), n);
                };
                double quadrature = 0.0, point = 0.0, widened = 0.0;
                for (const Texel& t : excess) quadrature += normalized(exponent, t.direction) * luminance3(t.power);
                for (const EnvironmentLight& light : lights) {
                    point += normalized(exponent, light.direction) * luminance3(light.irradiance);
                    widened +=
                        normalized(widenedExponent(exponent, light.spread), light.direction) * luminance3(light.irradiance);
                }
                pointError += std::abs(point - quadrature), widenedError += std::abs(widened - quadrature);
            }
            std::printf("%d lights, glossy 32 aimed at the excess: summed error as points %.4g, widened %.4g\n", count,
                        pointError, widenedError);
            EXPECT_LT(widenedError, 0.75 * pointError) << count << " lights";
        }
    }
}

// Refined lights (deltaLighting with the children, docs/lighting.md "Refined lights") weigh the
// excess closer to its per-texel sum than the lights alone, under glossy lobes aimed at it, warped
// and not: the truth is the sum over the excess texels of the exact (J) integrand at each.
TEST(EnvironmentLights, RefinedLightsWeighTheExcessCloserThanTheLights) {
    const uint32_t seed = test::testSeed();
    const ImageRGBA32F map = makeRandomEnvironment(128, seed, 60.0f);
    const double threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(map);
    const ImageRGBA32F residual = environmentResidual(map, threshold);
    struct Texel {
        glm::dvec3 direction, power;
    };
    std::vector<Texel> excess;
    for (uint32_t y = 0; y < map.height; ++y) {
        const double solidAngle = latLongTexelSolidAngle(map.width, map.height, y);
        for (uint32_t x = 0; x < map.width; ++x) {
            const size_t i = (size_t(y) * map.width + x) * 4;
            const glm::dvec3 difference = (glm::dvec3(map.texels[i], map.texels[i + 1], map.texels[i + 2]) -
                                           glm::dvec3(residual.texels[i], residual.texels[i + 1], residual.texels[i + 2])) *
                                          solidAngle;
            if (difference != glm::dvec3(0.0))
                excess.push_back({latLongDirection(glm::dvec2((x + 0.5) / map.width, (y + 0.5) / map.height)), difference});
        }
    }
    const int count = environmentLightCount(kMaterialEnvironmentLights, ShadingModel::Glossy);
    const EnvironmentLights split = environmentLights(map, threshold, count);
    std::vector<GpuLight> lights, children;
    for (const EnvironmentLight& light : split.lights) lights.push_back(toViewSpace(light, 1.0f, glm::mat4(1.0f)));
    for (const EnvironmentLight& child : split.children) children.push_back(toViewSpace(child, 1.0f, glm::mat4(1.0f)));
    const MaterialParams m{ShadingModel::Glossy, 32.0, 3};
    const auto luminance = [](const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
    std::mt19937 rng(seed);
    std::uniform_int_distribution<size_t> pick(0, excess.size() - 1);
    std::uniform_real_distribution<double> stretch(std::log(0.5), std::log(2.0));
    double lightsError = 0.0, refinedError = 0.0;
    int refinedSurfaces = 0;
    for (int trial = 0; trial < 128; ++trial) {
        // r aimed near an excess texel, e within 60 degrees of it, n their half vector; every
        // other trial warped by random lambdas in [1/2, 2].
        Surface s;
        s.r = glm::normalize(excess[pick(rng)].direction + 0.1 * glm::dvec3(randomDirection(rng)));
        do s.e = glm::dvec3(randomDirection(rng));
        while (glm::dot(s.e, s.r) < 0.5);
        s.n = glm::normalize(s.e + s.r);
        s.albedo = glm::dvec3(1.0);
        if (trial % 2 == 1) {
            s.lambda = glm::dvec2(std::exp(stretch(rng)), std::exp(stretch(rng)));
            s.frame = LocalFrameD::fromDirection(glm::dvec2(std::cos(trial), std::sin(trial)), s.e);
            s.warped = true;
        }
        double truth = 0.0;
        for (const Texel& t : excess) truth += luminance(warpedReflectance(s, m, t.direction) * t.power);
        const double alone = luminance(deltaLighting(s, m, lights));
        const double refined = luminance(deltaLighting(s, m, lights, 0, children));
        lightsError += std::abs(alone - truth), refinedError += std::abs(refined - truth);
        refinedSurfaces += alone != refined;
    }
    std::printf(
        "%d lights, glossy 32 aimed at the excess: summed error of the lights %.4g, refined %.4g (%d of 128 "
        "surfaces refined)\n",
        count, lightsError, refinedError, refinedSurfaces);
    EXPECT_GT(refinedSurfaces, 64);
    EXPECT_LT(refinedError, 0.5 * lightsError);  // 1000 seeds: median 0.19, largest 0.34
}

// Analytic truth: for L(l) = a + b.l + c (l_y^2 - 1/3) (degrees 0, 1 and 2 of the spherical
// harmonics), the normalized kernel (m + 1) / (2 pi) max(cos, 0)^m scales each degree by its
// Funk-Hecke factor 2 pi Integral_0^1 k(t) P_l(t) dt: 1, (m + 1) / (m + 2) and m / (m + 3), so
// P_m(d) = a + (m + 1) / (m + 2) b.d + m / (m + 3) c (d_y^2 - 1/3); m = 1 is the irradiance,
// a + 2/3 b.d + 1/4 c (d_y^2 - 1/3) (Ramamoorthi and Hanrahan 2001: A_l / pi).
TEST(LightingReference, CosinePowerMapsAreTheConvolutionsOfTheMap) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    glm::dvec3 a, c;
    glm::dmat3 b;  // column k: channel k's b
    for (int k = 0; k < 3; ++k) {
        b[k] = 0.4 * glm::dvec3(unit(rng), unit(rng), unit(rng));
        c[k] = 0.5 * unit(rng);
        a[k] = 1.5 + 0.5 * unit(rng);  // > |b| + |c| (2/3): positive everywhere
    }
    const auto radiance = [&](const glm::dvec3& l) {
        glm::dvec3 value;
        for (int k = 0; k < 3; ++k) value[k] = a[k] + glm::dot(b[k], l) + c[k] * (l.y * l.y - 1.0 / 3.0);
        return value;
    };
    for (const uint32_t width : {512u, 64u}) {  // finer and coarser than the irradiance grid
        ImageRGBA32F map{width, width / 2, std::vector<float>(size_t(width) * width / 2 * 4, 1.0f), 0};
        for (uint32_t y = 0; y < map.height; ++y)
            for (uint32_t x = 0; x < map.width; ++x) {
                const glm::dvec3 value = radiance(latLongDirection(glm::dvec2((x + 0.5) / map.width, (y + 0.5) / map.height)));
                for (int k = 0; k < 3; ++k) map.texels[(size_t(y) * map.width + x) * 4 + k] = float(value[k]);
            }
        for (const int m : {1, 8, 64}) {
            const ImageRGBA32F filtered = m == 1 ? environmentIrradiance(map) : environmentCosinePower(map, m);
            ASSERT_EQ(filtered.height, cosinePowerGridHeight(m));
            const MipChain chain({filtered});
            const double degree1 = (m + 1.0) / (m + 2.0), degree2 = m / (m + 3.0);
            // Within half a row of a pole the lookup clamps to the first row's centre: there the error
            // grows by at most the gradient times half a row, which the polar bound adds (without it,
            // m = 1's 64 rows failed one seed in ~3 at 3.7e-3, all polar).
            const double halfRow = std::numbers::pi / (2.0 * filtered.height);
            double worst = 0.0, worstPolar = 0.0;
            for (int trial = 0; trial < 300; ++trial) {
                const glm::dvec3 d = glm::dvec3(randomDirection(rng));
                const glm::dvec3 got = chain.bilinear(0, latLongUv(d));
                const bool polar = std::acos(std::abs(d.y)) < halfRow;
                for (int k = 0; k < 3; ++k) {
                    const double expected = a[k] + degree1 * glm::dot(b[k], d) + degree2 * c[k] * (d.y * d.y - 1.0 / 3.0);
                    const double error = std::abs(got[k] - expected) / expected;
                    const double gradient = degree1 * glm::length(b[k]) + 2.0 * degree2 * std::abs(c[k]);
                    if (polar)
                        worstPolar = std::max(worstPolar, error - gradient * halfRow / expected);
                    else
                        worst = std::max(worst, error);
                }
            }
            // The map's bilinear texels, the grid's quadrature and interpolation, half floats. The
            // 64x32 map's own bilinear error (its texels 5.6 degrees apart) is what narrow kernels see
            // (seen up to 3.3e-3 at m = 64; 5.8e-4 for the 512x256 map away from the poles, over 30 seeds).
            const double bound = width == 512 ? 2e-3 : 5e-3;
            EXPECT_LT(worst, bound) << width << " m " << m;
            EXPECT_LT(worstPolar, bound) << width << " m " << m << ", within half a row of a pole";
            std::printf("cosine power %d of a %ux%u degree-2 map: largest relative error %.2e (polar, beyond the clamp: %.2e)\n",
                        m, map.width, map.height, worst, worstPolar);
        }
    }
}

// The largest relative deviation from `expected` of 16 MIS estimates (16 samples, scrambles of
// 16 pixels, a pool each): 0 when every sample's g - h is 0.
double largestDeviation(const Surface& s, const MaterialParams& m, const MipChain& chain,
                        const EnvironmentDistribution& distribution, const MipChain& filtered, const glm::dmat3& viewToWorld,
                        const glm::dvec3& expected, uint32_t seed) {
    double largest = 0.0;
    for (uint32_t k = 0; k < 16; ++k) {
        const glm::uvec2 scramble = pixelScramble(glm::uvec2(k, 5), seed);
        const glm::dvec3 value = misEnvironment(s, m, chain, distribution, &filtered, viewToWorld, 16, scramble,
                                                environmentPoolScramble(scramble.x, 0, 0));
        largest = std::max(largest, glm::length(value - expected) / glm::length(expected));
    }
    return largest;
}

// Unwarped, the MIS form's control variate is the Lambert integrand itself: every sample's
// g - h is 0 and the estimate is albedo I(n), whatever the samples; warped it is not.
TEST(LightingReference, TheControlVariateMakesUnwarpedLambertExact) {
    const uint32_t seed = test::testSeed();
    const ImageRGBA32F map = makeRandomEnvironment(64, seed);
    const MipChain chain({map});
    const EnvironmentDistribution distribution(map);
    const MipChain irradiance({environmentIrradiance(map)});
    std::mt19937 rng(seed);
    const glm::dmat3 viewToWorld(glm::transpose(glm::mat3(testCamera().view())));
    const MaterialParams lambert{ShadingModel::Lambert, 32.0, 3};
    for (const glm::dvec2 lambda : {glm::dvec2(1.0), glm::dvec2(2.0, 0.7)}) {
        const Surface s = randomWarpedSurface(rng, lambda);
        const glm::dvec3 control = s.albedo * irradiance.bilinear(0, latLongUv(viewToWorld * s.n));
        const double spread = largestDeviation(s, lambert, chain, distribution, irradiance, viewToWorld, control, seed);
        if (lambda == glm::dvec2(1.0))
            EXPECT_LT(spread, 1e-12) << "unwarped: the estimate is albedo I(n)";
        else
            EXPECT_GT(spread, 1e-3) << "warped: the samples carry what the unwarped lobe misses";
    }
}

// Glossy: the control variate is the image of the Phong lobe under the warp, with the integrand's
// integral. Seen head-on (e = n, so r = n) and unwarped, the glossy integrand of exponent 31 is
// albedo 33 / (2 pi) <r.l>+^32 L_i, exactly h for m = 32 (controlExponent(31)): every sample's
// g - h is 0 and the estimate is albedo P_32(n), whatever the samples. Not so at another
// exponent, another view or warped.
TEST(LightingReference, TheControlVariateMakesHeadOnUnwarpedGlossyExact) {
    const uint32_t seed = test::testSeed();
    const ImageRGBA32F map = makeRandomEnvironment(64, seed);
    const MipChain chain({map});
    const EnvironmentDistribution distribution(map);
    const MipChain filtered({environmentCosinePower(map, 32)});
    std::mt19937 rng(seed);
    const glm::dmat3 viewToWorld(glm::transpose(glm::mat3(testCamera().view())));
    const auto spread = [&](const Surface& s, const MaterialParams& m, const glm::dvec3& expected) {
        return largestDeviation(s, m, chain, distribution, filtered, viewToWorld, expected, seed);
    };
    Surface headOn = randomWarpedSurface(rng, glm::dvec2(1.0));
    headOn.e = headOn.n;
    headOn.r = mirror(headOn.e, headOn.n);
    headOn.frame = LocalFrameD::fromDirection(glm::dvec2(1.0, 0.0), headOn.e);
    const MaterialParams glossy31{ShadingModel::Glossy, 31.0, 3};
    ASSERT_EQ(controlExponent(glossy31), 32);
    const glm::dvec3 exact = headOn.albedo * filtered.bilinear(0, latLongUv(viewToWorld * headOn.n));
    EXPECT_LT(spread(headOn, glossy31, exact), 1e-12);
    const MaterialParams glossy24{ShadingModel::Glossy, 24.0, 3};  // m = 32 too, but h is not the integrand
    ASSERT_EQ(controlExponent(glossy24), 32);
    EXPECT_GT(spread(headOn, glossy24, controlIntegral(controlVariate(headOn, glossy24), filtered, viewToWorld)), 1e-3);
    // Seen 45 degrees off the normal, <n.l> varies over the lobe (a random surface may be seen
    // almost head-on: seed 4003043895's deviated by 8.8e-4).
    Surface oblique = headOn;
    oblique.e = glm::normalize(headOn.n + glm::normalize(glm::cross(headOn.n, glm::dvec3(0.3, 1.0, 0.2))));
    oblique.r = mirror(oblique.e, oblique.n);
    oblique.frame = LocalFrameD::fromDirection(glm::dvec2(1.0, 0.0), oblique.e);
    EXPECT_GT(spread(oblique, glossy31, controlIntegral(controlVariate(oblique, glossy31), filtered, viewToWorld)), 1e-3);
    Surface warped = headOn;
    warped.lambda = glm::dvec2(1.6, 0.8);
    warped.warped = true;
    EXPECT_GT(spread(warped, glossy31, controlIntegral(controlVariate(warped, glossy31), filtered, viewToWorld)), 1e-3);
}

// The glossy taps follow the warped lobe: directions drawn from the Phong lobe about r (by this
// test's own inversion, cos theta = u^(1 / (n + 1))) and warped spread around W(r) with a
// covariance whose major axis the taps lie along, their spacing^2 its eigenvalues' difference
// (controlVariate takes both from the warp's secants instead); unwarped, the taps coincide.
TEST(LightingReference, TheGlossyControlTapsFollowTheWarpedLobe) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const MaterialParams glossy{ShadingModel::Glossy, 32.0, 3};
    const ControlVariate unwarped = controlVariate(randomWarpedSurface(rng, glm::dvec2(1.0)), glossy);
    for (const glm::dvec3& tap : unwarped.taps) EXPECT_LT(glm::length(tap - unwarped.taps[2]), 1e-12);
    // Per lambda, over random surfaces: the median error is what the fit does. Surfaces whose r
    // points away from the eye (r.e below about -0.15), where the lobe nears the warp's antipode
    // and the warp bends it beyond the secants' reach, are worse (seen up to 1.1): 8 to 18 % of the
    // surfaces per lambda exceeded 0.15 (1120 surfaces, 40 seeds), so only the median of many is
    // bounded (7 surfaces per lambda failed one CI run in tens, seed 1961123644).
    for (const glm::dvec2 lambda : {glm::dvec2(2.0, 0.6), glm::dvec2(0.5, 1.8), glm::dvec2(2.5, 1.6), glm::dvec2(0.6, 0.9)}) {
        std::vector<double> errors, alignments;
        for (int trial = 0; trial < 31; ++trial) {
            const Surface s = randomWarpedSurface(rng, lambda);
            const ControlVariate control = controlVariate(s, glossy);
            const glm::dvec3 axis = control.taps[2];
            const glm::dvec3 b1 =
                glm::normalize(glm::cross(axis, std::abs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
            const glm::dvec3 b2 = glm::cross(axis, b1);
            const glm::dvec3 r1 =
                glm::normalize(glm::cross(s.r, std::abs(s.r.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
            const glm::dvec3 r2 = glm::cross(s.r, r1);
            glm::dmat2 covariance(0.0);
            constexpr int count = 20000;
            for (int i = 0; i < count; ++i) {
                const double cosTheta = std::pow(unit(rng), 1.0 / (glossy.exponent + 1.0));
                const double sinTheta = std::sqrt(std::max(1.0 - cosTheta * cosTheta, 0.0)), phi = 2.0 * kPi * unit(rng);
                const glm::dvec3 l = cosTheta * s.r + sinTheta * (std::cos(phi) * r1 + std::sin(phi) * r2);
                double jacobian;
                const glm::dvec3 lookup = warpDirection(s, l, jacobian);
                const glm::dvec2 x(glm::dot(lookup, b1), glm::dot(lookup, b2));
                covariance += glm::outerProduct(x, x) / double(count);
            }
            const double halfDifference = 0.5 * (covariance[0][0] - covariance[1][1]);
            const double difference = 2.0 * std::sqrt(halfDifference * halfDifference + covariance[0][1] * covariance[0][1]);
            const double major = 0.5 * (covariance[0][0] + covariance[1][1]) + 0.5 * difference;
            const double angle = 0.5 * std::atan2(2.0 * covariance[0][1], covariance[0][0] - covariance[1][1]);
            const glm::dvec3 majorAxis = std::cos(angle) * b1 + std::sin(angle) * b2;
            const glm::dvec3 spacing = control.taps[3] - axis;
            errors.push_back(std::abs(glm::dot(spacing, spacing) - difference) / major);
            if (difference > 0.25 * major) alignments.push_back(std::abs(glm::dot(glm::normalize(spacing), majorAxis)));
            EXPECT_NEAR(glm::dot(control.taps[1], axis), glm::dot(control.taps[3], axis), 1e-12) << "symmetric taps";
            EXPECT_NEAR(glm::dot(control.taps[0], axis), glm::dot(control.taps[4], axis), 1e-12) << "symmetric taps";
            EXPECT_LT(glm::dot(control.taps[0], axis), glm::dot(control.taps[1], axis)) << "the outer taps outside";
        }
        std::sort(errors.begin(), errors.end());
        std::sort(alignments.begin(), alignments.end());
        std::printf(
            "lambda (%.1f, %.1f): tap spacing^2 - eigenvalue difference, of the major: median %.3f, largest %.3f; "
            "alignment with the major axis: median %.4f\n",
            lambda.x, lambda.y, errors[errors.size() / 2], errors.back(),
            alignments.empty() ? 1.0 : alignments[alignments.size() / 2]);
        EXPECT_LT(errors[errors.size() / 2], 0.15) << lambda.x << " " << lambda.y;
        if (!alignments.empty()) {
            EXPECT_GT(alignments[alignments.size() / 2], 0.97) << lambda.x << " " << lambda.y;
        }
    }
}

// controlExponent: the power of 2 nearest the glossy exponent in log, 1 for the cosine lobes, none
// for the mirror and above sqrt(2) kMaxCosinePowerExponent.
TEST(LightingReference, ControlExponentIsTheNearestPowerOfTwo) {
    struct Case {
        ShadingModel kind;
        double exponent;
        int expected;
    };
    using enum ShadingModel;
    for (const Case& c : {Case{Lambert, 500.0, 1},
                          {Toon, 32.0, 1},
                          {Mirror, 32.0, 0},
                          {Glossy, 0.0, 1},
                          {Glossy, 1.3, 1},
                          {Glossy, 1.5, 2},
                          {Glossy, 24.0, 32},
                          {Glossy, 32.0, 32},
                          {Glossy, 45.0, 32},
                          {Glossy, 46.0, 64},
                          {Glossy, 362.0, 256},
                          {Glossy, 363.0, 0},
                          {Glossy, 1e4, 0}})
        EXPECT_EQ(controlExponent({c.kind, c.exponent, 3}), c.expected) << int(c.kind) << " " << c.exponent;
}

// The pool's blocks (environmentPoolBlock): in the kPoolFrames frames of an epoch a pixel reads
// each block of its group once, so its samples over the epoch are the group's kPoolFrames n
// consecutive points of the pool's sequence, stratified like the per-pixel sequence was (one
// point in every elementary box of the net); pixels spread over every group and frame slot; the
// pool's scramble holds for an epoch and changes with the next.
TEST(LightingReference, APixelReadsEachBlockOfItsPoolGroupOncePerEpoch) {
    const uint32_t seed = test::testSeed();
    constexpr uint32_t pixels = 4096, n = 16;
    std::vector<int> perGroup(kPoolGroups, 0), perSlot(kPoolFrames, 0);
    for (uint32_t p = 0; p < pixels; ++p) {
        const glm::uvec2 scramble = pixelScramble(glm::uvec2(p % 64, p / 64), seed);
        const uint32_t group = environmentPoolBlock(scramble, 0) / kPoolFrames;
        ++perGroup[group], ++perSlot[environmentPoolBlock(scramble, 0) % kPoolFrames];
        std::vector<int> reads(kPoolFrames, 0);
        for (uint32_t frame = 0; frame < 2 * kPoolFrames; ++frame) {
            const uint32_t block = environmentPoolBlock(scramble, frame);
            ASSERT_EQ(block / kPoolFrames, group) << "pixel " << p << " frame " << frame;
            if (frame < kPoolFrames) ++reads[block % kPoolFrames];
            if (frame >= kPoolFrames) {
                EXPECT_EQ(block, environmentPoolBlock(scramble, frame - kPoolFrames));
            }
        }
        for (const int count : reads) ASSERT_EQ(count, 1) << "pixel " << p;
    }
    // 256 pixels per group and per slot on average: a binomial spread of 16, so 64 is 4 of them.
    for (const int count : perGroup) EXPECT_NEAR(count, int(pixels / kPoolGroups), 64);
    for (const int count : perSlot) EXPECT_NEAR(count, int(pixels / kPoolFrames), 64);

    // One pool per kPoolFrames frames of an accumulation, another for another seed offset.
    const uint32_t first = seed >> 1;
    const glm::uvec2 pool = environmentPoolScramble(seed, first, 0);
    EXPECT_EQ(environmentPoolScramble(seed, first, kPoolFrames - 1), pool);
    EXPECT_NE(environmentPoolScramble(seed, first, kPoolFrames), pool);
    EXPECT_NE(environmentPoolScramble(seed + 1, first, 0), pool);
    // Frames that each start anew (index 0) share a pool within a window of kPoolFrames frame
    // numbers, and only there.
    const uint32_t window = first - first % kPoolFrames;
    EXPECT_EQ(environmentPoolScramble(seed, window, 0), environmentPoolScramble(seed, window + kPoolFrames - 1, 0));
    EXPECT_NE(environmentPoolScramble(seed, window + kPoolFrames - 1, 0), environmentPoolScramble(seed, window + kPoolFrames, 0));
    EXPECT_NE(environmentPoolScramble(seed, window, 0), environmentPoolScramble(seed, window, kPoolFrames));
    // A group's epoch: kPoolFrames n = 256 points, one in every box of 2^-k by 2^-(8-k).
    for (uint32_t group = 0; group < kPoolGroups; ++group) {
        for (uint32_t k = 0; k <= 8; ++k) {
            std::vector<int> occupancy(256, 0);
            for (uint32_t i = 0; i < kPoolFrames * n; ++i) {
                const glm::vec2 point = samplePoint(group * kPoolFrames * n + i, pool);
                ++occupancy[(uint32_t(point.y * float(1u << (8 - k))) << k) | uint32_t(point.x * float(1u << k))];
            }
            for (const int occupied : occupancy) ASSERT_EQ(occupied, 1) << "group " << group << " k " << k;
        }
    }
}

TEST(LightingReference, MisEstimatorMatchesAnIndependentQuadrature) {
    const uint32_t seed = test::testSeed();
    const ImageRGBA32F map = makeRandomEnvironment(32, seed);
    const MipChain chain({map});
    const EnvironmentDistribution distribution(map);
    std::mt19937 rng(seed);
    const glm::dmat3 viewToWorld(glm::transpose(glm::mat3(testCamera().view())));
    const std::array<glm::dvec2, 6> lambdas{glm::dvec2(1.0), {2.5, 1.0}, {3.0, 1.5}, {0.5, 2.0}, {6.0, 6.0}, {4.0, 0.25}};
    double worstSigma = 0.0;
    for (const ShadingModel kind : {ShadingModel::Lambert, ShadingModel::Glossy}) {
        const MaterialParams m{kind, 12.0, 3};
        const MipChain filtered({environmentCosinePower(map, controlExponent(m))});
        for (const glm::dvec2& lambda : lambdas) {
            Surface s = randomWarpedSurface(rng, lambda);
            s.weight = &lambda - lambdas.data() < 3 ? WarpWeight::Jacobian : WarpWeight::Brightness;
            const glm::dvec3 exact = quadrature(s, m, chain, viewToWorld, 256);
            constexpr int runs = 64;
            glm::dvec3 mean(0.0), meanSquare(0.0);
            for (int k = 0; k < runs; ++k) {
                const glm::uvec2 scramble = pixelScramble(glm::uvec2(k, 3), seed);  // and one pool per run
                const glm::dvec3 value = misEnvironment(s, m, chain, distribution, &filtered, viewToWorld, 64, scramble,
                                                        environmentPoolScramble(scramble.x, 0, 0));
                mean += value / double(runs), meanSquare += value * value / double(runs);
            }
            // The control variate's integral comes from the cosine-power map: half floats (2^-11
            // relative) and the grid's quadrature (IrradianceMapIsTheCosineConvolutionOfTheMap).
            const glm::dvec3 control = controlIntegral(controlVariate(s, m), filtered, viewToWorld);
            for (int c = 0; c < 3; ++c) {
                const double standardError = std::sqrt(std::max(meanSquare[c] - mean[c] * mean[c], 0.0) / (runs - 1));
                const double tolerance = 2e-4 * exact[c] + 4e-3 * control[c];
                worstSigma = std::max(worstSigma, std::max(std::abs(mean[c] - exact[c]) - tolerance, 0.0) / standardError);
                EXPECT_LE(std::abs(mean[c] - exact[c]), 5.0 * standardError + tolerance)
                    << "lambda (" << lambda.x << ", " << lambda.y << ") glossy " << (kind == ShadingModel::Glossy) << " channel "
                    << c << ": MIS " << mean[c] << ", quadrature " << exact[c] << ", standard error " << standardError;
            }
        }
    }
    std::printf("MIS vs quadrature: within the tolerance + %.2f standard errors\n", worstSigma);
}

// (F) with BRDF sampling and (J) with environment importance sampling estimate one integral:
// on a real map, for several lambdas and both lobes, they agree within the measured MC error.
// Exact weight: the brightness weight reaches lambda^-3 near the antipode, whose rare large
// samples make a sample variance untrustworthy (its one-integral property is proved by
// quadrature in test_warp_math).
TEST(LightingReference, ForwardAndJacobianFormsAgreeOnARealEnvironment) {
    const std::filesystem::path file = test::sourceDir() / ".." / "shared" / "assets" / "env" / "grace_latlong_256.hdr";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    // Box-filtered to 32 x 16: the same kind of lighting with its brightest spots spread over
    // enough solid angle that BRDF sampling finds them (the comparison needs the sample
    // variance of both estimators to be a trustworthy error, i.e. no rare huge samples). At
    // 64 x 32 the preimage of a window under a 3x compression was too small for some surfaces
    // (seed 1069991725, lambda (3, 1.5), Lambert): 1% of the (F) runs came out at 2-4x the median,
    // that region held 3% of the integral, and 128 runs that missed it put (F) 3% low at 8.5
    // standard errors; at 32 x 16 more than 10% of the runs reach it, the largest at 1.9x the median.
    const ImageRGBA32F map = boxDownsample(loadImageRGBA32F(file), 8);
    const MipChain chain({map});
    const EnvironmentDistribution distribution(map);
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    const glm::dmat3 viewToWorld(glm::transpose(glm::mat3(testCamera().view())));
    // Up to 3x compression: at (5, 0.4) the (F) lookups scatter over the map's bright spots and
    // one run in three had rare huge samples (that lambda is covered on smooth maps by the
    // quadrature tests above).
    const std::array<glm::dvec2, 4> lambdas{glm::dvec2(1.0), {2.0, 1.0}, {3.0, 1.5}, {0.5, 2.0}};
    double worstSigma = 0.0;
    for (const ShadingModel kind : {ShadingModel::Lambert, ShadingModel::Glossy}) {
        for (const glm::dvec2& lambda : lambdas) {
            Surface s = randomWarpedSurface(rng, lambda);
            s.weight = WarpWeight::Jacobian;
            const MaterialParams m{kind, 6.0, 3};
            // 128 runs: with 32 (and one scramble for both), 5 seeds in 300 had a difference past 5
            // standard errors (up to 8.5): rare large samples the sample variance had not seen.
            constexpr int runs = 128;
            constexpr int count = 2048;
            glm::dvec3 meanF(0.0), squareF(0.0), meanJ(0.0), squareJ(0.0);
            for (int k = 0; k < runs; ++k) {
                // Independent scrambles: the standard error of the difference adds two variances.
                const glm::dvec3 f = forwardEnvironment(s, m, chain, viewToWorld, count, pixelScramble(glm::uvec2(k, 1), seed),
                                                        /*filtered=*/false);
                const glm::uvec2 scramble = pixelScramble(glm::uvec2(k, 2), seed);
                const glm::dvec3 j = jacobianEnvironment(s, m, chain, distribution, viewToWorld, count, scramble,
                                                         environmentPoolScramble(scramble.x, 0, 0));
                meanF += f / double(runs), squareF += f * f / double(runs);
                meanJ += j / double(runs), squareJ += j * j / double(runs);
            }
            for (int c = 0; c < 3; ++c) {
                const double variance =
                    (std::max(squareF[c] - meanF[c] * meanF[c], 0.0) + std::max(squareJ[c] - meanJ[c] * meanJ[c], 0.0)) /
                    (runs - 1);
                const double sigma = std::sqrt(variance) + 1e-4 * meanF[c];
                worstSigma = std::max(worstSigma, std::abs(meanF[c] - meanJ[c]) / sigma);
                EXPECT_LE(std::abs(meanF[c] - meanJ[c]), 5.0 * sigma)
                    << "lambda (" << lambda.x << ", " << lambda.y << ") glossy " << (kind == ShadingModel::Glossy) << " channel "
                    << c << ": F " << meanF[c] << " J " << meanJ[c];
            }
        }
    }
    std::printf("(F) vs (J): largest difference %.2f standard errors\n", worstSigma);
}

}  // namespace
}  // namespace lw
