// The lighting pass's parts on their own: LightingResources, the cache of what it keeps across
// frames and rebuilds (made once per key and reused, the uploads equal to what the CPU
// computed), and LightingNodeSettings, its parameters parsed once per change.
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/packing.hpp>

#include "gpu_test.hpp"
#include "lighting_node_settings.hpp"
#include "lighting_resources.hpp"
#include "lightwarp/environment_cosine_power.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

// A 2:1 map: a vertical gradient with a bright spot, which the split makes a light of.
ImageRGBA32F spotMap(uint32_t height, float spot) {
    ImageRGBA32F map{2 * height, height, std::vector<float>(size_t(2) * height * height * 4, 1.0f)};
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < 2 * height; ++x) {
            float* texel = &map.texels[(size_t(y) * 2 * height + x) * 4];
            const float sky = x == height / 2 && y == height / 4 ? spot : 0.2f + 0.6f * float(y) / float(height);
            texel[0] = sky;
            texel[1] = 0.5f * sky;
            texel[2] = 0.25f + 0.1f * float(x % 3);
        }
    return map;
}

std::unique_ptr<Node> lightingNode(const std::string& type) { return NodeRegistry::instance().create(type, "lighting"); }

using LightingResourcesTest = test::GpuTest;

TEST_F(LightingResourcesTest, TablesResidualsAndFilteredMapsAreMadeOncePerMapAndExponent) {
    const EnvironmentMap first(context(), compiler(), spotMap(16, 50.0f), "first");
    const EnvironmentMap second(context(), compiler(), spotMap(16, 80.0f), "second");
    LightingResources resources;
    const LightingResources::EnvironmentSampling* tables = &resources.environmentSampling(context(), first);
    const VkBuffer tablesBuffer = tables->tables.handle();
    EXPECT_NE(&resources.environmentSampling(context(), second), tables);
    EXPECT_EQ(&resources.environmentSampling(context(), first), tables);
    EXPECT_EQ(tables->tables.handle(), tablesBuffer) << "the tables are kept";

    const Image* filtered = &resources.filteredMap(context(), first, 4);
    const VkImage filteredImage = filtered->handle();
    EXPECT_NE(&resources.filteredMap(context(), first, 8), filtered) << "one per exponent";
    EXPECT_NE(&resources.filteredMap(context(), second, 4), filtered) << "one per map";
    EXPECT_EQ(&resources.filteredMap(context(), first, 4), filtered);
    EXPECT_EQ(filtered->handle(), filteredImage) << "the map is kept";

    const EnvironmentMap* residual = &resources.residual(context(), compiler(), first);
    EXPECT_NE(residual->id(), first.id());
    EXPECT_NE(&resources.residual(context(), compiler(), second), residual);
    EXPECT_EQ(&resources.residual(context(), compiler(), first), residual);
}

TEST_F(LightingResourcesTest, TheUploadsHoldWhatTheCpuComputed) {
    const EnvironmentMap environment(context(), compiler(), spotMap(16, 50.0f), "spot");
    LightingResources resources;

    // The filtered map: environmentCosinePower's values (half floats already), as halves.
    for (const int exponent : {1, 8}) {
        const ImageRGBA32F expected = environmentCosinePower(environment.pixels(), exponent);
        const Image& filtered = resources.filteredMap(context(), environment, exponent);
        ASSERT_EQ(filtered.desc().format, VK_FORMAT_R16G16B16A16_SFLOAT);
        ASSERT_EQ(filtered.desc().width, expected.width);
        ASSERT_EQ(filtered.desc().height, expected.height);
        const std::vector<uint16_t> halves =
            fromBytes<uint16_t>(readImage(context(), filtered, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL));
        ASSERT_EQ(halves.size(), expected.texels.size());
        for (size_t i = 0; i < halves.size(); ++i)
            ASSERT_EQ(halves[i], glm::packHalf1x16(expected.texels[i])) << "m = " << exponent << ", value " << i;
    }

    // The tables: width, height, then the marginal and conditional CDFs as floats.
    const LightingResources::EnvironmentSampling& sampling = resources.environmentSampling(context(), environment);
    const std::vector<std::byte> tables = readBuffer(context(), sampling.tables);
    const EnvironmentDistribution& distribution = sampling.distribution;
    ASSERT_EQ(tables.size(),
              2 * sizeof(uint32_t) + (distribution.marginal().size() + distribution.conditional().size()) * sizeof(float));
    uint32_t size[2];
    std::memcpy(size, tables.data(), sizeof size);
    EXPECT_EQ(size[0], environment.pixels().width);
    EXPECT_EQ(size[1], environment.pixels().height);
    std::vector<float> expected;
    for (const double value : distribution.marginal()) expected.push_back(float(value));
    for (const double value : distribution.conditional()) expected.push_back(float(value));
    std::vector<float> values(expected.size());
    std::memcpy(values.data(), tables.data() + sizeof size, values.size() * sizeof(float));
    EXPECT_EQ(values, expected);

    // The split at kEnvironmentThresholdFactor x the mean luminance: its residual and its lights.
    const double threshold = kEnvironmentThresholdFactor * environmentMeanLuminance(environment.pixels());
    EXPECT_EQ(resources.residual(context(), compiler(), environment).pixels().texels,
              environmentResidual(environment.pixels(), threshold).texels);
    for (const int count : {3, 1, 3}) {
        const EnvironmentLights expectedLights = environmentLights(environment.pixels(), threshold, count);
        const EnvironmentLights& lights = resources.environmentLights(environment, count);
        ASSERT_EQ(lights.lights.size(), expectedLights.lights.size()) << count << " lights";
        ASSERT_FALSE(lights.lights.empty());
        for (size_t i = 0; i < lights.lights.size(); ++i) {
            EXPECT_EQ(lights.lights[i].direction, expectedLights.lights[i].direction) << i;
            EXPECT_EQ(lights.lights[i].irradiance, expectedLights.lights[i].irradiance) << i;
        }
        EXPECT_EQ(lights.children.size(), expectedLights.children.size());
    }
}

TEST_F(LightingResourcesTest, ThePoolIsRedrawnOnlyForAnotherMapBlockSizeOrScramble) {
    const EnvironmentMap first(context(), compiler(), spotMap(16, 50.0f), "first");
    const EnvironmentMap second(context(), compiler(), spotMap(16, 80.0f), "second");
    LightingResources resources;
    resources.environmentSampling(context(), first);
    resources.environmentSampling(context(), second);
    const auto directions = [](const std::vector<EnvironmentPoolSample>& pool) {
        std::vector<glm::dvec3> all;
        for (const EnvironmentPoolSample& sample : pool) all.push_back(sample.direction);
        return all;
    };
    const glm::uvec2 scramble = environmentPoolScramble(0, 0, 0), other = environmentPoolScramble(1, 0, 0);
    const std::vector<glm::dvec3> drawn = directions(resources.poolSamples(first, 2, scramble));
    EXPECT_EQ(drawn.size(), size_t(kPoolGroups) * kPoolFrames * 2);
    EXPECT_EQ(directions(resources.poolSamples(first, 2, scramble)), drawn);
    EXPECT_NE(directions(resources.poolSamples(first, 2, other)), drawn) << "another scramble";
    EXPECT_EQ(resources.poolSamples(first, 3, scramble).size(), size_t(kPoolGroups) * kPoolFrames * 3);
    EXPECT_NE(directions(resources.poolSamples(second, 2, scramble)), drawn) << "another map";
    EXPECT_EQ(directions(resources.poolSamples(first, 2, scramble)), drawn) << "the same draw again";
}

TEST_F(LightingResourcesTest, SlotBuffersGrowAndAreKeptPerFrameSlot) {
    LightingResources resources;
    const Buffer& slot0 = resources.frameBuffer(context(), 0, 256);
    const VkBuffer first = slot0.handle();
    EXPECT_NE(slot0.mapped(), nullptr) << "the host writes it";
    EXPECT_EQ(resources.frameBuffer(context(), 0, 100).handle(), first) << "a smaller need keeps the buffer";
    EXPECT_EQ(resources.frameBuffer(context(), 0, 256).handle(), first);
    const VkBuffer slot2 = resources.frameBuffer(context(), 2, 256).handle();
    EXPECT_NE(slot2, first) << "each slot has its own";

    const Buffer& grown = resources.frameBuffer(context(), 0, 300);
    EXPECT_NE(grown.handle(), first);
    EXPECT_EQ(grown.size(), 512u) << "at least twice the last size";
    EXPECT_EQ(resources.frameBuffer(context(), 0, 512).handle(), grown.handle());
    EXPECT_EQ(resources.frameBuffer(context(), 0, 2000).size(), 2000u) << "or the need, when larger";
    EXPECT_EQ(resources.frameBuffer(context(), 2, 256).handle(), slot2) << "another slot's growth leaves it";

    const VkBuffer pool = resources.poolBuffer(context(), 0, 256).handle();
    EXPECT_NE(pool, resources.frameBuffer(context(), 0, 256).handle()) << "the pool has buffers of its own";
    EXPECT_EQ(resources.poolBuffer(context(), 0, 64).handle(), pool);
}

TEST_F(LightingResourcesTest, ABuildBindsOneVariantPerMaterialAndFormAndRestartsTheAccumulation) {
    const EnvironmentMap environment(context(), compiler(), spotMap(16, 50.0f), "spot");
    RenderGraph graph(context());
    graph.setOutputExtent({8, 6});
    FrameInputs inputs;
    inputs.environment = &environment;
    const NodeSetup setup(graph, context(), compiler(), inputs, "lighting", [](const std::string&) { return std::string(); });
    std::unique_ptr<Node> node = lightingNode("Shade");
    node->setParam("material", "mirror");
    LightingNodeSettings settings = lightingNodeSettings(*node, /*warping=*/false);
    LightingResources resources;

    const LightingResources::Bindings mirror = resources.bind(setup, settings, /*warping=*/false);
    EXPECT_EQ(mirror.material, ShadingModel::Mirror);
    EXPECT_EQ(mirror.form, EnvironmentForm::Forward) << "the mirror ignores the form";
    EXPECT_EQ(mirror.environment, &environment);
    EXPECT_EQ(mirror.sampling, &resources.environmentSampling(context(), environment));
    EXPECT_EQ(mirror.residual, &resources.residual(context(), compiler(), environment));
    EXPECT_EQ(mirror.filtered, &environment.image()) << "only the MIS form binds a cosine-power map";
    EXPECT_EQ(mirror.residualFiltered, &mirror.residual->image());
    ASSERT_NE(mirror.flatCurvature, nullptr);

    settings.form = int(EnvironmentForm::Mis);
    const LightingResources::Bindings again = resources.bind(setup, settings, /*warping=*/false);
    for (const auto& [made, kept] :
         std::vector<std::pair<const void*, const void*>>{{mirror.pipeline, again.pipeline},
                                                          {mirror.sampler, again.sampler},
                                                          {mirror.sampling, again.sampling},
                                                          {mirror.residualSampling, again.residualSampling},
                                                          {mirror.flatCurvature, again.flatCurvature}})
        EXPECT_EQ(made, kept) << "a rebuild reuses what the last one made";

    // A build restarts the accumulation.
    ProgressiveAccumulation& accumulation = resources.accumulation();
    EXPECT_EQ(accumulation.next(true, "key", 5).index, 0);
    EXPECT_EQ(accumulation.next(true, "key", 6).index, 1);
    resources.bind(setup, settings, /*warping=*/false);
    EXPECT_EQ(accumulation.next(true, "key", 7).index, 0);

    settings.material = ShadingModel::Lambert;
    const LightingResources::Bindings lambert = resources.bind(setup, settings, /*warping=*/true);
    EXPECT_EQ(lambert.form, EnvironmentForm::Mis);
    EXPECT_NE(lambert.pipeline, mirror.pipeline) << "one variant per material";
    EXPECT_EQ(lambert.controlExponent, settings.controlExponent());
    EXPECT_EQ(lambert.filtered, &resources.filteredMap(context(), environment, std::max(lambert.controlExponent, 1)));
    EXPECT_EQ(lambert.residualFiltered,
              &resources.filteredMap(context(), *lambert.residual, std::max(lambert.controlExponent, 1)));
    EXPECT_EQ(lambert.flatCurvature, nullptr) << "warping reads the curvature input";

    graph.setOutputExtent({10, 6});
    inputs.environment = nullptr;
    settings.material = ShadingModel::Mirror;
    const LightingResources::Bindings resized = resources.bind(setup, settings, /*warping=*/false);
    EXPECT_NE(resized.environment, &environment) << "without an environment, the fallback sky";
    EXPECT_EQ(resources.bind(setup, settings, /*warping=*/false).environment, resized.environment);
    EXPECT_EQ(resized.pipeline, mirror.pipeline);
}

TEST(LightingNodeSettings, EveryParameterIsParsedWhenOneIsSet) {
    std::unique_ptr<Node> node = lightingNode("WarpedLighting");
    const auto settings = [&] { return lightingNodeSettings(*node, /*warping=*/true); };
    EXPECT_EQ(settings().lights.size(), node->params().at("lights").size());
    EXPECT_EQ(settings().form, kMaterialForm);
    EXPECT_EQ(settings().parametersText, node->params().dump());

    node->setParam("material", "glossy");
    node->setParam("exponent", 40.3);
    node->setParam("form", "jacobian");
    node->setParam("seed", 12);
    node->setParam("env_lights", 5);
    node->setParam("profile", "compress");
    node->setParam("warp_weight", "jacobian");
    node->setParam("strength", 0.3);
    node->setParam("lights", nlohmann::json::parse(R"([{"type": "point", "position": [1, 2, 3], "intensity": 4}])"));
    const LightingNodeSettings parsed = settings();
    EXPECT_EQ(parsed.material, ShadingModel::Glossy);
    EXPECT_EQ(parsed.exponent, 40.3f) << "read as a float, as the shader takes it";
    EXPECT_EQ(parsed.form, int(EnvironmentForm::Jacobian));
    EXPECT_EQ(parsed.variantForm(), EnvironmentForm::Jacobian);
    EXPECT_EQ(parsed.controlExponent(), controlExponent({ShadingModel::Glossy, double(40.3f), 0}));
    EXPECT_EQ(parsed.seedOffset, 12u);
    EXPECT_EQ(parsed.environmentLights, 5);
    ASSERT_TRUE(parsed.warp.has_value());
    EXPECT_EQ(parsed.warp->profile, WarpProfile::Compress);
    EXPECT_EQ(parsed.warp->weight, WarpWeight::Jacobian);
    EXPECT_EQ(parsed.warp->strength, 0.3f);
    ASSERT_EQ(parsed.lights.size(), 1u);
    EXPECT_EQ(parsed.lights[0].type, LightType::Point);
    EXPECT_EQ(parsed.lights[0].vector, glm::vec3(1, 2, 3));
    EXPECT_EQ(parsed.parametersText, node->params().dump());

    node->setParam("material", "mirror");
    EXPECT_EQ(settings().variantForm(), EnvironmentForm::Forward) << "the mirror's one variant";
    EXPECT_FALSE(lightingNodeSettings(*lightingNode("Shade"), /*warping=*/false).warp.has_value());
    EXPECT_THROW(lightingNodeSettings(*lightingNode("Shade"), /*warping=*/true), Error) << "Shade has no warp parameters";
}

}  // namespace
}  // namespace lw
