// ToneMap node: every output byte against the double-precision reference of
// tone_map_math.hpp, for each operator and input format, with random radiance and exposure;
// exposure and operator changes apply on the next frame without a recompile.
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

class ToneMapTest : public test::GpuTest {
protected:
    void SetUp() override {
        test::GpuTest::SetUp();
        random.seed(test::freshSeed());
        width = std::uniform_int_distribution<uint32_t>(9, 40)(random);
        height = std::uniform_int_distribution<uint32_t>(9, 40)(random);
        // Radiance over 14 stops, a few black and negative values; alpha partly outside [0, 1].
        std::uniform_real_distribution<double> logRadiance(-7.0, 7.0), unit(0.0, 1.0), alpha(-0.5, 1.5);
        radiance.resize(size_t(width) * height * 4);
        for (size_t i = 0; i < radiance.size(); ++i) {
            const double pick = unit(random);
            radiance[i] = i % 4 == 3 ? alpha(random) : pick < 0.05 ? 0.0 : pick < 0.1 ? -unit(random) : std::exp2(logRadiance(random));
        }
    }

    // The node in a graph of its own, reading `hdr` (imported) into "tonemap.color".
    void build(RenderGraph& graph, VkFormat format) {
        hdr = Image(context(), {width, height, format, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, "hdr");
        if (format == VK_FORMAT_R32G32B32A32_SFLOAT) {
            std::vector<float> texels(radiance.begin(), radiance.end());
            uploadImage(context(), hdr, asBytes(texels), kSampled.layout);
            stored.assign(texels.begin(), texels.end());
        } else {
            std::vector<uint16_t> texels;
            stored.clear();
            for (double value : radiance) {
                texels.push_back(glm::packHalf1x16(float(value)));
                stored.push_back(glm::unpackHalf1x16(texels.back()));
            }
            uploadImage(context(), hdr, asBytes(texels), kSampled.layout);
        }
        graph.setOutputExtent({width, height});
        graph.importImage("hdr", hdr, kSampled, kSampled);
        NodeSetup setup(graph, context(), compiler(), inputs, "tonemap", [](const std::string&) { return std::string("hdr"); });
        node->setup(setup);
        graph.markOutput("tonemap.color");
        graph.compile();
    }

    void expectReference(RenderGraph& graph, double exposure, ToneOperator op) {
        const auto bytes = fromBytes<uint8_t>(readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color")));
        ASSERT_EQ(bytes.size(), stored.size());
        for (size_t texel = 0; texel < stored.size() / 4; ++texel) {
            const double* hdrTexel = &stored[texel * 4];
            const glm::dvec3 display = toneMap(glm::dvec3(hdrTexel[0], hdrTexel[1], hdrTexel[2]), std::exp2(exposure), op);
            for (int c = 0; c < 4; ++c) {
                const double value = c < 3 ? display[c] : std::clamp(hdrTexel[3], 0.0, 1.0);
                ASSERT_NEAR(double(bytes[texel * 4 + c]), std::round(value * 255.0), 1.0)
                    << kToneOperatorNames[size_t(op)] << " exposure " << exposure << " texel " << texel << " channel " << c
                    << " of " << hdrTexel[c];
            }
        }
    }

    std::mt19937 random;
    uint32_t width = 0, height = 0;
    std::vector<double> radiance, stored;  // what was generated, what the image holds
    Image hdr;
    FrameInputs inputs;
    std::unique_ptr<Node> node = NodeRegistry::instance().create("ToneMap", "tonemap");
};

TEST_F(ToneMapTest, DefaultsAreAcesAtZeroExposure) {
    EXPECT_EQ(node->param<double>("exposure"), 0.0);
    EXPECT_EQ(node->param<std::string>("operator"), "aces");
    EXPECT_EQ(&node->typeInfo(), &ToneMap::typeInfo());
    EXPECT_THROW(node->setParam("exposure", 21.0), Error);
    EXPECT_THROW(node->setParam("operator", "filmic"), Error);
}

TEST_F(ToneMapTest, AnInputOfAnotherSizeIsAnErrorNamingTheNodeAndTheInput) {
    RenderGraph graph(context());
    build(graph, VK_FORMAT_R16G16B16A16_SFLOAT);
    graph.setOutputExtent({width + 1, height});
    try {
        graph.executeAndWait();
        ADD_FAILURE() << "a " << width << "x" << height << " input was tone mapped at " << width + 1 << "x" << height;
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("node 'tonemap' (ToneMap)"), std::string::npos) << message;
        EXPECT_NE(message.find("'hdr'"), std::string::npos) << message;
    }
}

TEST_F(ToneMapTest, EveryByteMatchesTheReferenceForEachOperatorAndFormat) {
    for (VkFormat format : {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT}) {
        SCOPED_TRACE(formatName(format));
        RenderGraph graph(context());
        build(graph, format);
        for (size_t op = 0; op < kToneOperatorNames.size(); ++op) {
            const double exposure = std::uniform_real_distribution<double>(-3.0, 3.0)(random);
            node->setParam("exposure", exposure);
            node->setParam("operator", kToneOperatorNames[op]);
            graph.executeAndWait();
            expectReference(graph, exposure, ToneOperator(op));
        }
    }
}

TEST_F(ToneMapTest, ParameterChangesApplyNextFrameWithoutRecompiling) {
    RenderGraph graph(context());
    build(graph, VK_FORMAT_R32G32B32A32_SFLOAT);
    graph.executeAndWait();
    expectReference(graph, 0.0, ToneOperator::Aces);
    const auto first = readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color"));
    const GraphStatistics compiledOnce = graph.statistics();

    const double exposure = std::uniform_real_distribution<double>(0.5, 3.0)(random) * (random() % 2 ? 1 : -1);
    EXPECT_FALSE(node->setParam("exposure", exposure)) << "exposure asked for a recompile";
    EXPECT_FALSE(node->setParam("operator", "reinhard")) << "operator asked for a recompile";
    EXPECT_TRUE(graph.compiled());
    graph.executeAndWait();
    EXPECT_EQ(graph.statistics().compileCpuMs, compiledOnce.compileCpuMs) << "the graph was compiled again";
    EXPECT_NE(readImage(context(), graph.image("tonemap.color"), graph.finalLayout("tonemap.color")), first);
    expectReference(graph, exposure, ToneOperator::Reinhard);
}

}  // namespace
}  // namespace lw
