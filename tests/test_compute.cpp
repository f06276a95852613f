// A compute shader writes a known function into a buffer and an image; the results are
// compared with the same function evaluated on the CPU in double precision.
#include <cmath>
#include <random>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {
namespace {

using test::GpuTest;

struct KnownFunctionParams {
    float scale;
    uint32_t count;
    int32_t fieldSize[2];
};

TEST_F(GpuTest, ComputeShaderMatchesCpuOnRandomInputs) {
    std::mt19937 random(test::testSeed());
    std::uniform_real_distribution<float> value(-20.0f, 20.0f);
    std::uniform_int_distribution<uint32_t> extent(17, 97);  // odd sizes exercise partial workgroups
    const uint32_t width = extent(random), height = extent(random);
    const uint32_t count = width * height - 5;
    const float scale = std::uniform_real_distribution<float>(0.1f, 3.0f)(random);
    std::vector<float> inputs(count);
    for (float& x : inputs) x = value(random);

    Buffer inputBuffer(context(), {count * sizeof(float), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT},
                       "inputs");
    Buffer outputBuffer(context(), {count * sizeof(float), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT},
                        "outputs");
    Image field(context(),
                {width, height, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                "field");
    uploadBuffer(context(), inputBuffer, asBytes(inputs));

    ComputePipeline pipeline(context(), compiler(), "known_function.comp");
    DescriptorArena arena(context());
    const KnownFunctionParams params{scale, count, {int32_t(width), int32_t(height)}};
    context().submitAndWait([&](VkCommandBuffer cmd) {
        VkImageMemoryBarrier2 toGeneral{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        toGeneral.dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        toGeneral.dstAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        toGeneral.newLayout = VK_IMAGE_LAYOUT_GENERAL;
        toGeneral.image = field.handle();
        toGeneral.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkDependencyInfo dependency{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dependency.imageMemoryBarrierCount = 1;
        dependency.pImageMemoryBarriers = &toGeneral;
        vkCmdPipelineBarrier2(cmd, &dependency);
        pipeline.dispatch(cmd, arena,
                          {DescriptorResource::buffer("inputs", inputBuffer.handle()),
                           DescriptorResource::buffer("outputs", outputBuffer.handle()),
                           DescriptorResource::storageImage("field", field.view())},
                          params, width, height);
    });

    const auto outputs = fromBytes<float>(readBuffer(context(), outputBuffer));
    ASSERT_EQ(outputs.size(), count);
    for (uint32_t i = 0; i < count; ++i) {
        const double x = inputs[i];
        const double expected = x * double(scale) + std::sin(x);
        ASSERT_NEAR(outputs[i], expected, 1e-5 * (1.0 + std::abs(expected))) << "at " << i << " x = " << x;
    }

    const auto texels = fromBytes<float>(readImage(context(), field, VK_IMAGE_LAYOUT_GENERAL));
    ASSERT_EQ(texels.size(), size_t(width) * height * 4);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const double px = double(x) / width, py = double(y) / height;
            const float* texel = &texels[(size_t(y) * width + x) * 4];
            ASSERT_NEAR(texel[0], px * py, 1e-6);
            ASSERT_NEAR(texel[1], px - py, 1e-6);
            ASSERT_NEAR(texel[2], double(scale) * px, 1e-5);
            ASSERT_EQ(texel[3], 1.0f);
        }
}

TEST_F(GpuTest, MissingOrMistypedResourceIsAClearError) {
    ComputePipeline pipeline(context(), compiler(), "known_function.comp");
    DescriptorArena arena(context());
    Buffer buffer(context(), {256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}, "buffer");
    const KnownFunctionParams params{1.0f, 1, {1, 1}};
    VkCommandBuffer cmd = VK_NULL_HANDLE;  // never recorded into: validation fails first
    try {
        pipeline.dispatch(cmd, arena, {DescriptorResource::buffer("inputs", buffer.handle())}, params, 1, 1);
        FAIL() << "expected an error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("no resource bound to 'outputs'"), std::string::npos) << error.what();
    }
    try {
        pipeline.dispatch(cmd, arena, {DescriptorResource::buffer("inptus", buffer.handle())}, params, 1, 1);
        FAIL() << "expected an error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("no resource named 'inptus'"), std::string::npos) << error.what();
    }
}

}  // namespace
}  // namespace lw
