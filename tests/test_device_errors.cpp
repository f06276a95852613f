// Device failures a healthy device never produces, reached through the engine's test-only
// VkResult injection (lw::testing::injectResult), and the device-memory accounting that
// refuses an allocation its heap cannot hold. Under validation: every failure path must
// also release what it created (the fixture checks the device's destruction).
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/resources.hpp"

namespace lw {
namespace {

std::string messageOf(const std::function<void()>& action) {
    try {
        action();
    } catch (const Error& error) {
        return error.what();
    }
    return "(no error)";
}

// Two passes, "first" and "second", each filling its own output: one descriptor set each.
class DeviceErrorTest : public test::GpuTest {
protected:
    void SetUp() override {
        test::GpuTest::SetUp();
        graph = std::make_unique<RenderGraph>(context());
        graph->setOutputExtent({16, 8});
        for (const char* pass : {"first", "second"}) {
            const std::string target = std::string(pass) + ".color";
            graph->addPass(pass, PassQueue::Compute, [&](PassBuilder& b) {
                const ImageHandle image =
                    b.createImage(target, {ImageSize::relative(1.0f), VK_FORMAT_R32G32B32A32_SFLOAT}, ResourceUse::StorageWrite);
                return [this, image](PassContext& ctx) {
                    const float coefficients[4] = {1, 2, 3, 4};
                    fill.dispatchBytes(ctx.cmd(), ctx.descriptors(), {ctx.storageImage("target", image)}, coefficients,
                                       sizeof coefficients, ctx.outputExtent().width, ctx.outputExtent().height, 1);
                };
            });
            graph->markOutput(target);
        }
    }
    void TearDown() override {
        testing::clearInjectedResult();
        graph.reset();
        test::GpuTest::TearDown();
    }
    ComputePipeline fill{context(), compiler(), "graph_fill.comp"};
    std::unique_ptr<RenderGraph> graph;
};

TEST_F(DeviceErrorTest, ALostDeviceAtSubmissionNamesTheFrameAndEveryPassOfIt) {
    FrameLoop loop(context());
    testing::injectResult("vkQueueSubmit2", VK_ERROR_DEVICE_LOST, 2);
    loop.renderFrame(*graph);
    loop.renderFrame(*graph);
    EXPECT_EQ(messageOf([&] { loop.renderFrame(*graph); }),
              "frame 2 (one submission: first, second): vkQueueSubmit2: VK_ERROR_DEVICE_LOST");
    // A loop whose submission failed is not used again; destroying it waits for the device.
}

TEST_F(DeviceErrorTest, ExhaustedMemoryWhileWaitingForAFrameNamesThatFrame) {
    FrameLoop loop(context());
    loop.renderFrame(*graph);
    loop.renderFrame(*graph);
    testing::injectResult("waiting for the frame", VK_ERROR_OUT_OF_DEVICE_MEMORY, 1);
    EXPECT_EQ(messageOf([&] { loop.finish(); }),
              "frame 1 (one submission: first, second): waiting for the frame: VK_ERROR_OUT_OF_DEVICE_MEMORY");
}

TEST_F(DeviceErrorTest, AFailureWhileAPassRecordsNamesThatPass) {
    FrameLoop loop(context());
    testing::injectResult("vkAllocateDescriptorSets", VK_ERROR_OUT_OF_DEVICE_MEMORY, 1);  // "first" allocates the one skipped
    EXPECT_EQ(messageOf([&] { loop.renderFrame(*graph); }),
              "pass 'second': vkAllocateDescriptorSets: VK_ERROR_OUT_OF_DEVICE_MEMORY");
}

// The count is the sum of what Vulkan said each allocation needs.
TEST_F(DeviceErrorTest, TheEngineCountsItsDeviceMemoryPerHeap) {
    const VkDeviceSize before = context().engineDeviceMemory();
    VkDeviceSize needed = 0;
    {
        Buffer buffer(context(), {VkDeviceSize(3) << 20, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}, "counted buffer");
        Image image(context(), {100, 60, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT}, "counted image");
        needed = buffer.memoryRequirements().size + image.memoryRequirements().size;
        EXPECT_EQ(context().engineDeviceMemory() - before, needed);
        VkDeviceSize perHeap = 0;
        for (const HeapUsage& heap : context().memoryHeaps()) perHeap += heap.engineBytes;
        EXPECT_EQ(perHeap, context().engineDeviceMemory());
    }
    EXPECT_GE(needed, VkDeviceSize(3) << 20);
    EXPECT_EQ(context().engineDeviceMemory(), before) << "destruction gives it back";
}

TEST_F(DeviceErrorTest, AnAllocationTheHeapCannotHoldIsRefusedNamingItAndTheHeap) {
    const std::vector<HeapUsage> heaps = context().memoryHeaps();
    VkPhysicalDeviceMemoryProperties memory;
    vkGetPhysicalDeviceMemoryProperties(context().physicalDevice(), &memory);
    const uint32_t type = context().findMemoryType(~0u, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    const uint32_t heap = memory.memoryTypes[type].heapIndex;
    const VkDeviceSize before = context().engineDeviceMemory();
    const VkMemoryRequirements tooLarge{heaps[heap].size + 1, 1, 1u << type};
    const std::string message =
        messageOf([&] { DeviceMemory(context(), tooLarge, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "oversized scene"); });
    EXPECT_EQ(message.rfind("oversized scene: ", 0), 0u) << message;
    EXPECT_TRUE(message.find("heap " + std::to_string(heap)) != std::string::npos ||
                message.find("maxMemoryAllocationSize") != std::string::npos)
        << message;
    EXPECT_EQ(context().engineDeviceMemory(), before);
}

// The allocation really happened; the failure path must free it and the buffer (checked by
// validation when the device is destroyed).
TEST_F(DeviceErrorTest, AFailedAllocationLeavesNothingBehind) {
    const VkDeviceSize before = context().engineDeviceMemory();
    testing::injectResult("allocating", VK_ERROR_OUT_OF_DEVICE_MEMORY);
    const std::string message = messageOf([&] {
        Buffer(context(), {4096, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}, "doomed buffer");
    });
    EXPECT_EQ(message.rfind("allocating ", 0), 0u) << message;
    EXPECT_NE(message.find(" bytes for doomed buffer: VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << message;
    EXPECT_EQ(context().engineDeviceMemory(), before);
    EXPECT_EQ(messageOf([&] {
                  Buffer(context(), {4096, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}, "next buffer");
              }),
              "(no error)")
        << "an injection fires once";
    testing::injectResult("allocating", VK_ERROR_OUT_OF_DEVICE_MEMORY);
    EXPECT_NE(messageOf([&] {
                  Image(context(), {8, 8, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_STORAGE_BIT}, "doomed image");
              }).find("doomed image"),
              std::string::npos);
}

// The library prints nothing: a validation error goes to the context's log callback, with
// its level and source, and to the context's own count.
TEST(ContextLog, ValidationMessagesReachTheCallbackAndNothingIsPrinted) {
    std::mutex mutex;
    std::vector<LogMessage> received;
    ContextOptions options;
    options.validation = true;
    options.log = [&](const LogMessage& message) {
        std::lock_guard lock(mutex);
        received.push_back(message);
    };
    ::testing::internal::CaptureStderr();
    {
        Context context(options);
        VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        info.size = 64;  // usage 0 breaks VUID-VkBufferCreateInfo-usage-requiredbitmask
        VkBuffer buffer = VK_NULL_HANDLE;
        if (vkCreateBuffer(context.device(), &info, nullptr, &buffer) == VK_SUCCESS)
            vkDestroyBuffer(context.device(), buffer, nullptr);
        EXPECT_EQ(context.validationMessageCount(), 1u);
    }
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "the library printed";
    ASSERT_EQ(received.size(), 1u);
    EXPECT_EQ(received[0].level, LogLevel::Error);
    EXPECT_EQ(received[0].source, "validation");
    EXPECT_NE(received[0].text.find("VUID-VkBufferCreateInfo-usage-requiredbitmask"), std::string::npos) << received[0].text;
}

}  // namespace
}  // namespace lw
