// ToneMap node: the metered exposure (log-average luminance of the covered pixels) and
// every output byte against the double-precision reference of tone_map_math.hpp on fresh
// random HDR images with random coverage; the analytic constant-image exposure; coverage
// respected; the no-coverage fallback; a connected exposure overriding the measurement;
// parameter changes applying on the next frame without a recompile.
#include <algorithm>
#include <cmath>
#include <random>

#include <glm/gtc/packing.hpp>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/tone_map_math.hpp"
#include "tone_map.hpp"

namespace lw {
namespace {

constexpr ExternalState kSampled{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};

// An HDR input: what was asked for, and the values the image holds (rounded to its format).
struct HdrInput {
    uint32_t width = 0, height = 0;
    std::vector<double> texels;  // RGBA as stored
    Image image;
};

// The exposure the node must apply, in double precision.
struct ReferenceExposure {
    double ev = 0, logAverage = 0;
    uint32_t meteredPixels = 0;
    ExposureSource source = ExposureSource::Manual;
};

bool covered(double alpha) { return alpha > 0.5; }  // lw_isCovered

ReferenceExposure meteredExposure(const std::vector<double>& rgba, double key, double compensation) {
    double coveredSum = 0, allSum = 0;
    uint32_t coveredCount = 0, allCount = 0;
    for (size_t i = 0; i < rgba.size() / 4; ++i) {
        const glm::dvec3 radiance(rgba[i * 4], rgba[i * 4 + 1], rgba[i * 4 + 2]);
        if (!isMetered(radiance)) continue;
        const double logL = meteredLogLuminance(radiance);
        allSum += logL;
        ++allCount;
        if (covered(rgba[i * 4 + 3])) {
            coveredSum += logL;
            ++coveredCount;
        }
    }
    const bool any = coveredCount > 0;
    const uint32_t count = any ? coveredCount : allCount;
    const double meanLog = count > 0 ? (any ? coveredSum : allSum) / count : std::log(kMeteredLuminanceFloor);
    return {autoExposureEv(meanLog, key, compensation), std::exp(meanLog), count,
            any ? ExposureSource::CoveredPixels : ExposureSource::AllPixels};
}

class ToneMapTest : public test::GpuTest {
protected:
    void SetUp() override {
        test::GpuTest::SetUp();
        random.seed(test::testSeed());
    }

    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(random); }
    uint32_t uniformInt(uint32_t lo, uint32_t hi) { return std::uniform_int_distribution<uint32_t>(lo, hi)(random); }

    // Radiance over 14 stops with a few black and negative values (the meter skips them);
    // a `coverage` fraction of the pixels covered (alpha above 0.5), alpha partly outside [0, 1].
    std::vector<double> randomRadiance(uint32_t width, uint32_t height, double coverage) {
        std::vector<double> rgba(size_t(width) * height * 4);
        for (size_t i = 0; i < rgba.size(); ++i) {
            const double pick = uniform(0.0, 1.0);
            if (i % 4 == 3)
                rgba[i] = uniform(0.0, 1.0) < coverage ? uniform(0.75, 1.5) : uniform(-0.5, 0.25);
            else
                rgba[i] = pick < 0.05 ? 0.0 : pick < 0.1 ? -uniform(0.0, 1.0) : std::exp2(uniform(-7.0, 7.0));
        }
        return rgba;
    }

    HdrInput upload(uint32_t width, uint32_t height, const std::vector<double>& rgba, VkFormat format, const std::string& name) {
        HdrInput input{
            width,
            height,
            {},
            Image(context(), {width, height, format, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, name)};
        if (format == VK_FORMAT_R32G32B32A32_SFLOAT) {
            const std::vector<float> texels(rgba.begin(), rgba.end());
            uploadImage(context(), input.image, asBytes(texels), kSampled.layout);
            input.texels.assign(texels.begin(), texels.end());
        } else {
            std::vector<uint16_t> texels;
            for (double value : rgba) {
                texels.push_back(glm::packHalf1x16(float(value)));
                input.texels.push_back(glm::unpackHalf1x16(texels.back()));
            }
            uploadImage(context(), input.image, asBytes(texels), kSampled.layout);
        }
        return input;
    }

    // `node` (named `name`) reading the imported `hdr` into "<name>.color", its `exposure`
    // input connected to `sharedExposure` ("" = unconnected); both of its outputs marked.
    void addNode(RenderGraph& graph, Node& toneMap, const std::string& name, const std::string& hdr,
                 const std::string& sharedExposure = "") {
        NodeSetup setup(graph, context(), compiler(), inputs, name,
                        [&](const std::string& slot) { return slot == "color" ? hdr : sharedExposure; });
        toneMap.setup(setup);
        graph.markOutput(name + ".color");
        graph.markOutput(name + ".exposure");
    }

    void build(RenderGraph& graph, const HdrInput& input) {
        graph.setOutputExtent({input.width, input.height});
        graph.importImage("hdr", input.image, kSampled, kSampled);
        addNode(graph, *node, "tonemap", "hdr");
        graph.compile();
    }

    ExposureRecord readExposure(RenderGraph& graph, const std::string& name = "tonemap") {
        const auto records = fromBytes<ExposureRecord>(readBuffer(context(), graph.buffer(name + ".exposure")));
        EXPECT_EQ(records.size(), 1u);
        return records.at(0);
    }

    void expectExposure(const ExposureRecord& gpu, const ReferenceExposure& reference) {
        EXPECT_NEAR(gpu.ev, reference.ev, 1e-4);
        EXPECT_EQ(gpu.source, uint32_t(reference.source));
        EXPECT_EQ(gpu.meteredPixels, reference.meteredPixels);
        if (reference.source == ExposureSource::Manual)
            EXPECT_EQ(gpu.logAverage, 0.0f);
        else
            EXPECT_NEAR(gpu.logAverage / reference.logAverage, 1.0, 1e-4) << "log-average " << reference.logAverage;
    }

    // Every byte of "<name>.color" against the reference at `ev`.
    void expectBytes(RenderGraph& graph, const HdrInput& input, double ev, ToneOperator op, bool opaque,
                     const std::string& name = "tonemap") {
        const auto bytes =
            fromBytes<uint8_t>(readImage(context(), graph.image(name + ".color"), graph.finalLayout(name + ".color")));
        ASSERT_EQ(bytes.size(), input.texels.size());
        for (size_t texel = 0; texel < input.texels.size() / 4; ++texel) {
            const double* hdr = &input.texels[texel * 4];
            const glm::dvec3 display = toneMap(glm::dvec3(hdr[0], hdr[1], hdr[2]), std::exp2(ev), op);
            for (int c = 0; c < 4; ++c) {
                const double value = c < 3 ? display[c] : opaque ? 1.0 : std::clamp(hdr[3], 0.0, 1.0);
                ASSERT_NEAR(double(bytes[texel * 4 + c]), std::round(value * 255.0), 1.0)
                    << kToneOperatorNames[size_t(op)] << " EV " << ev << " texel " << texel << " channel " << c << " of "
                    << hdr[c];
            }
        }
    }

    std::mt19937 random;
    FrameInputs inputs;
    std::unique_ptr<Node> node = NodeRegistry::instance().create("ToneMap", "tonemap");
};

TEST_F(ToneMapTest, DefaultsAreAutoExposureAtKey018OpaqueAces) {
    EXPECT_EQ(node->param<std::string>("exposure_mode"), "auto");
    EXPECT_EQ(node->param<double>("key"), 0.18);
    EXPECT_EQ(node->param<double>("exposure"), 0.0);
    EXPECT_EQ(node->param<std::string>("background"), "opaque");
    EXPECT_EQ(node->param<std::string>("operator"), "aces");
    EXPECT_THROW(node->setParam("exposure", 21.0), Error);
    EXPECT_THROW(node->setParam("key", 0.0), Error);
    EXPECT_THROW(node->setParam("exposure_mode", "spot"), Error);
    EXPECT_THROW(node->setParam("operator", "filmic"), Error);
}

TEST_F(ToneMapTest, ReferenceMathMatchesHandDerivedValues) {
    // ACES fit at 1: (2.51 + 0.03) / (2.43 + 0.59 + 0.14); saturates to 1 for large x.
    EXPECT_NEAR(acesFitted(1.0), 2.54 / 3.16, 1e-15);
    EXPECT_EQ(acesFitted(1e6), 1.0);
    EXPECT_EQ(reinhard(3.0), 0.75);
    // The sRGB curve's two pieces meet at 0.0031308 and it maps 1 to 1.
    EXPECT_NEAR(srgbEncode(0.0031308), 1.055 * std::pow(0.0031308, 1 / 2.4) - 0.055, 1e-6);
    EXPECT_NEAR(srgbEncode(1.0), 1.0, 1e-12);
    // Rec. 709 weights sum to 1: grey of radiance L has luminance L.
    EXPECT_NEAR(luminance(glm::dvec3(0.37)), 0.37, 1e-15);
    // An average at the key needs no exposure; twice the key needs one stop less.
    EXPECT_NEAR(autoExposureEv(std::log(0.18), 0.18, 0.0), 0.0, 1e-15);
    EXPECT_NEAR(autoExposureEv(std::log(0.36), 0.18, 0.5), -0.5, 1e-15);
    // Black, negative and NaN pixels are not metered, the floor on is; +inf meters as the ceiling.
    EXPECT_FALSE(isMetered(glm::dvec3(0.0)));
    EXPECT_FALSE(isMetered(glm::dvec3(-1.0)));
    EXPECT_FALSE(isMetered(glm::dvec3(std::nan(""))));
    EXPECT_FALSE(isMetered(glm::dvec3(0.99 * kMeteredLuminanceFloor)));
    EXPECT_TRUE(isMetered(glm::dvec3(1.01 * kMeteredLuminanceFloor)));
    EXPECT_EQ(meteredLogLuminance(glm::dvec3(INFINITY)), std::log(kMeteredLuminanceCeiling));
}

TEST_F(ToneMapTest, AnInputOfAnotherSizeIsAnErrorNamingTheNodeAndTheInput) {
    const uint32_t width = uniformInt(9, 40), height = uniformInt(9, 40);
    const HdrInput input = upload(width, height, randomRadiance(width, height, 0.5), VK_FORMAT_R16G16B16A16_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.setOutputExtent({width + 1, height});
    graph.compile();
    try {
        graph.executeAndWait();
        ADD_FAILURE() << "a " << width << "x" << height << " input was tone mapped at " << width + 1 << "x" << height;
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("node 'tonemap' (ToneMap)"), std::string::npos) << message;
        EXPECT_NE(message.find("'hdr'"), std::string::npos) << message;
    }
}

TEST_F(ToneMapTest, ManualExposureBytesMatchTheReferenceForEachOperatorFormatAndBackground) {
    node->setParam("exposure_mode", "manual");
    for (VkFormat format : {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT}) {
        SCOPED_TRACE(formatName(format));
        const uint32_t width = uniformInt(9, 40), height = uniformInt(9, 40);
        const HdrInput input = upload(width, height, randomRadiance(width, height, 0.5), format, "hdr");
        RenderGraph graph(context());
        build(graph, input);
        for (size_t op = 0; op < kToneOperatorNames.size(); ++op) {
            for (const bool opaque : {true, false}) {
                const double exposure = uniform(-3.0, 3.0);
                node->setParam("exposure", exposure);
                node->setParam("operator", kToneOperatorNames[op]);
                node->setParam("background", opaque ? "opaque" : "transparent");
                graph.executeAndWait();
                expectExposure(readExposure(graph), {exposure, 0, 0, ExposureSource::Manual});
                expectBytes(graph, input, exposure, ToneOperator(op), opaque);
            }
        }
    }
}

TEST_F(ToneMapTest, AutoExposureMatchesTheDoubleReferenceOnRandomImagesWithRandomCoverage) {
    // A small image (each meter invocation reads at most one pixel) and one past the 16 x 16
    // tile cap, where meter invocations loop over many pixels and the final pass over many
    // partials.
    const std::pair<uint32_t, uint32_t> sizes[] = {{uniformInt(9, 40), uniformInt(9, 40)},
                                                   {uniformInt(520, 900), uniformInt(520, 700)}};
    for (const auto& [width, height] : sizes) {
        for (VkFormat format : {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT}) {
            SCOPED_TRACE(std::to_string(width) + "x" + std::to_string(height) + " " + formatName(format));
            const double coverage = uniform(0.05, 0.95), key = uniform(0.05, 0.5), compensation = uniform(-2.0, 2.0);
            const HdrInput input = upload(width, height, randomRadiance(width, height, coverage), format, "hdr");
            node->setParam("key", key);
            node->setParam("exposure", compensation);
            RenderGraph graph(context());
            build(graph, input);
            graph.executeAndWait();
            const ReferenceExposure reference = meteredExposure(input.texels, key, compensation);
            ASSERT_EQ(reference.source, ExposureSource::CoveredPixels);
            expectExposure(readExposure(graph), reference);
            expectBytes(graph, input, reference.ev, ToneOperator::Aces, /*opaque=*/true);
        }
    }
}

TEST_F(ToneMapTest, AConstantImageOfLuminanceLGetsLog2KeyOverL) {
    const uint32_t width = uniformInt(9, 300), height = uniformInt(9, 300);
    const double L = std::exp2(uniform(-10.0, 10.0)), key = uniform(0.05, 0.5);
    std::vector<double> rgba(size_t(width) * height * 4, L);
    for (size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 1.0;
    node->setParam("key", key);
    const HdrInput input = upload(width, height, rgba, VK_FORMAT_R32G32B32A32_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.executeAndWait();
    const ExposureRecord record = readExposure(graph);
    EXPECT_NEAR(record.ev, std::log2(key / L), 1e-4) << "L " << L << " key " << key;
    EXPECT_NEAR(record.logAverage / L, 1.0, 1e-4);
    EXPECT_EQ(record.meteredPixels, width * height);
}

TEST_F(ToneMapTest, BackgroundPixelsOfHugeLuminanceDoNotChangeTheExposure) {
    const uint32_t width = uniformInt(20, 200), height = uniformInt(20, 200);
    const double L = std::exp2(uniform(-4.0, 4.0));
    // A grey disc of luminance L on a background 10^5..10^7 times brighter.
    std::vector<double> rgba(size_t(width) * height * 4);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const bool disc = std::hypot(x + 0.5 - width / 2.0, y + 0.5 - height / 2.0) < std::min(width, height) / 3.0;
            const double value = disc ? L : L * std::pow(10.0, uniform(5.0, 7.0));
            double* texel = &rgba[(size_t(y) * width + x) * 4];
            texel[0] = texel[1] = texel[2] = value;
            texel[3] = disc ? 1.0 : 0.0;
        }
    const HdrInput input = upload(width, height, rgba, VK_FORMAT_R32G32B32A32_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.executeAndWait();
    const ExposureRecord record = readExposure(graph);
    EXPECT_NEAR(record.ev, std::log2(0.18 / L), 1e-4) << "the background moved the exposure";
    EXPECT_EQ(record.source, uint32_t(ExposureSource::CoveredPixels));
    // Metering every pixel would be many stops darker: the test can tell them apart.
    std::vector<double> allCovered = input.texels;
    for (size_t i = 3; i < allCovered.size(); i += 4) allCovered[i] = 1.0;
    ASSERT_LT(meteredExposure(allCovered, 0.18, 0.0).ev, record.ev - 5.0);
}

// A model under delta lights alone: its shadow is exactly black. The exposure is the lit
// part's, EV = log2(key / L), however much of the model is in shadow; an all-black image
// meters as the floor.
TEST_F(ToneMapTest, BlackShadowPixelsDoNotChangeTheExposure) {
    const uint32_t width = uniformInt(20, 120), height = uniformInt(20, 120);
    const double L = std::exp2(uniform(-4.0, 4.0)), shadow = uniform(0.2, 0.8);
    std::vector<double> rgba(size_t(width) * height * 4);
    for (size_t i = 0; i < rgba.size() / 4; ++i) {
        const double value = uniform(0.0, 1.0) < shadow ? 0.0 : L;
        rgba[i * 4] = rgba[i * 4 + 1] = rgba[i * 4 + 2] = value;
        rgba[i * 4 + 3] = 1.0;
    }
    rgba[0] = rgba[1] = rgba[2] = L;  // at least one lit pixel
    const HdrInput input = upload(width, height, rgba, VK_FORMAT_R16G16B16A16_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.executeAndWait();
    const ExposureRecord record = readExposure(graph);
    const double litL = input.texels[0];  // L as the half float stores it
    EXPECT_NEAR(record.ev, std::log2(0.18 / litL), 1e-4) << "shadow fraction " << shadow;
    EXPECT_NEAR(record.logAverage, litL, 1e-4 * litL);
    size_t lit = 0;
    for (size_t i = 0; i < input.texels.size(); i += 4) lit += input.texels[i] > 0.0;
    EXPECT_EQ(record.meteredPixels, lit);

    const HdrInput black = upload(width, height, std::vector<double>(rgba.size(), 0.0), VK_FORMAT_R16G16B16A16_SFLOAT, "black");
    RenderGraph blackGraph(context());
    build(blackGraph, black);
    blackGraph.executeAndWait();
    const ExposureRecord none = readExposure(blackGraph);
    EXPECT_NEAR(none.ev, std::log2(0.18 / kMeteredLuminanceFloor), 1e-3);
    EXPECT_EQ(none.meteredPixels, 0u);
    EXPECT_EQ(none.source, uint32_t(ExposureSource::AllPixels));
}

TEST_F(ToneMapTest, WithNoCoveredPixelTheWholeImageIsMetered) {
    const uint32_t width = uniformInt(9, 80), height = uniformInt(9, 80);
    const HdrInput input = upload(width, height, randomRadiance(width, height, 0.0), VK_FORMAT_R16G16B16A16_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.executeAndWait();
    const ReferenceExposure reference = meteredExposure(input.texels, 0.18, 0.0);
    ASSERT_EQ(reference.source, ExposureSource::AllPixels);
    expectExposure(readExposure(graph), reference);
    expectBytes(graph, input, reference.ev, ToneOperator::Aces, /*opaque=*/true);
}

TEST_F(ToneMapTest, AConnectedExposureOverridesTheMeasurement) {
    // "shared" meters image A; "tonemap" shows image B, 2 to 4 stops brighter or darker, at
    // A's exposure: metering B itself would give another EV.
    const uint32_t width = uniformInt(9, 60), height = uniformInt(9, 60);
    const std::vector<double> a = randomRadiance(width, height, uniform(0.2, 0.8));
    const double stops = uniform(2.0, 4.0) * (random() % 2 ? 1 : -1);
    std::vector<double> b = a;
    for (size_t i = 0; i < b.size(); ++i)
        if (i % 4 != 3) b[i] *= std::exp2(stops);
    const HdrInput inputA = upload(width, height, a, VK_FORMAT_R32G32B32A32_SFLOAT, "a");
    const HdrInput inputB = upload(width, height, b, VK_FORMAT_R32G32B32A32_SFLOAT, "b");
    std::unique_ptr<Node> shared = NodeRegistry::instance().create("ToneMap", "shared");
    // The receiving node's own metering parameters move its own metering further from A's: they
    // must not apply; its `exposure` is an offset on A's EV.
    const double away = stops > 0 ? -1.0 : 1.0;
    node->setParam("key", 0.18 * std::exp2(away));
    node->setParam("exposure", 1.5 * away);
    RenderGraph graph(context());
    graph.setOutputExtent({width, height});
    graph.importImage("a", inputA.image, kSampled, kSampled);
    graph.importImage("b", inputB.image, kSampled, kSampled);
    addNode(graph, *shared, "shared", "a");
    addNode(graph, *node, "tonemap", "b", "shared.exposure");
    graph.compile();
    graph.executeAndWait();

    const ReferenceExposure reference = meteredExposure(inputA.texels, 0.18, 0.0);
    ASSERT_GT(std::abs(meteredExposure(inputB.texels, 0.18 * std::exp2(away), 1.5 * away).ev - reference.ev), 3.0);
    expectExposure(readExposure(graph, "shared"), reference);
    expectExposure(readExposure(graph, "tonemap"), reference);  // passed on as received
    expectBytes(graph, inputB, reference.ev + 1.5 * away, ToneOperator::Aces, /*opaque=*/true);
}

TEST_F(ToneMapTest, ParameterChangesApplyNextFrameWithoutRecompiling) {
    const uint32_t width = uniformInt(9, 40), height = uniformInt(9, 40);
    const HdrInput input = upload(width, height, randomRadiance(width, height, 0.5), VK_FORMAT_R32G32B32A32_SFLOAT, "hdr");
    RenderGraph graph(context());
    build(graph, input);
    graph.executeAndWait();
    ASSERT_EQ(graph.statistics().compileCount, 1u);
    expectBytes(graph, input, meteredExposure(input.texels, 0.18, 0.0).ev, ToneOperator::Aces, true);

    auto frame = [&](const char* param, const nlohmann::json& value) {
        SCOPED_TRACE(std::string(param) + " = " + value.dump());
        const auto before = readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color"));
        EXPECT_FALSE(node->setParam(param, value)) << param << " asked for a recompile";
        graph.executeAndWait();
        EXPECT_EQ(graph.statistics().compileCount, 1u) << "changing " << param << " recompiled the graph";
        EXPECT_NE(readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color")), before)
            << param << " did not change the picture";
    };
    const double compensation = uniform(0.5, 2.0) * (random() % 2 ? 1 : -1);
    const double key = uniform(0.3, 0.6);
    frame("exposure", compensation);
    expectBytes(graph, input, meteredExposure(input.texels, 0.18, compensation).ev, ToneOperator::Aces, true);
    frame("key", key);
    expectBytes(graph, input, meteredExposure(input.texels, key, compensation).ev, ToneOperator::Aces, true);
    frame("exposure_mode", "manual");
    expectExposure(readExposure(graph), {compensation, 0, 0, ExposureSource::Manual});
    expectBytes(graph, input, compensation, ToneOperator::Aces, true);
    frame("operator", "reinhard");
    frame("background", "transparent");
    expectBytes(graph, input, compensation, ToneOperator::Reinhard, false);
    frame("exposure_mode", "auto");
    expectBytes(graph, input, meteredExposure(input.texels, key, compensation).ev, ToneOperator::Reinhard, false);
}

}  // namespace
}  // namespace lw
