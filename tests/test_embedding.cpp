// Drop-in use: lightwarp on a device it did not create, and the installed package as an
// out-of-tree consumer sees it (samples/embedding built against a temporary install).
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "lightwarp/context.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

// A host's own instance and device, created with the features it is given.
struct HostDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t family = 0;
    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};

    HostDevice(VkPhysicalDeviceVulkan13Features v13, VkPhysicalDeviceVulkan12Features v12, VkPhysicalDeviceFeatures core)
        : v13_(v13), v12_(v12) {
        VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
        app.apiVersion = VK_API_VERSION_1_3;
        VkInstanceCreateInfo instanceInfo{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
        instanceInfo.pApplicationInfo = &app;
        EXPECT_EQ(vkCreateInstance(&instanceInfo, nullptr, &instance), VK_SUCCESS);
        uint32_t count = 1;
        vkEnumeratePhysicalDevices(instance, &count, &physicalDevice);
        const float priority = 1.0f;
        VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        queueInfo.queueFamilyIndex = family;  // lavapipe's one family has graphics + compute
        queueInfo.queueCount = 1;
        queueInfo.pQueuePriorities = &priority;
        v12_.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
        v13_.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES;
        v12_.pNext = &v13_;
        core_ = core;
        info.pNext = &v12_;
        info.pEnabledFeatures = &core_;
        info.queueCreateInfoCount = 1;
        info.pQueueCreateInfos = &queueInfo;
        EXPECT_EQ(vkCreateDevice(physicalDevice, &info, nullptr, &device), VK_SUCCESS);
        info.pQueueCreateInfos = nullptr;
        vkGetDeviceQueue(device, family, 0, &queue);
    }
    ~HostDevice() {
        vkDestroyDevice(device, nullptr);
        vkDestroyInstance(instance, nullptr);
    }
    ExternalDevice external() const { return {instance, physicalDevice, device, queue, family, &info}; }

private:
    VkPhysicalDeviceVulkan13Features v13_;
    VkPhysicalDeviceVulkan12Features v12_;
    VkPhysicalDeviceFeatures core_;
};

VkPhysicalDeviceVulkan13Features v13(bool synchronization2, bool dynamicRendering) {
    VkPhysicalDeviceVulkan13Features features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    features.synchronization2 = synchronization2;
    features.dynamicRendering = dynamicRendering;
    return features;
}

VkPhysicalDeviceVulkan12Features v12(bool timelineSemaphore, bool hostQueryReset) {
    VkPhysicalDeviceVulkan12Features features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    features.timelineSemaphore = timelineSemaphore;
    features.hostQueryReset = hostQueryReset;
    return features;
}

VkPhysicalDeviceFeatures core(bool storageWriteWithoutFormat) {
    VkPhysicalDeviceFeatures features{};
    features.shaderStorageImageWriteWithoutFormat = storageWriteWithoutFormat;
    return features;
}

std::string contextError(const ExternalDevice& external) {
    try {
        Context context(external);
    } catch (const Error& error) {
        return error.what();
    }
    return "";
}

TEST(ExternalDevice, AcceptsADeviceWithTheDocumentedFeatures) {
    HostDevice host(v13(true, true), v12(true, true), core(true));
    EXPECT_EQ(contextError(host.external()), "");
}

TEST(ExternalDevice, RejectsEachMissingFeatureByName) {
    HostDevice noSync2(v13(false, true), v12(true, true), core(true));
    EXPECT_NE(contextError(noSync2.external()).find("created without synchronization2"), std::string::npos);
    HostDevice noDynamicRendering(v13(true, false), v12(true, true), core(true));
    EXPECT_NE(contextError(noDynamicRendering.external()).find("without dynamicRendering"), std::string::npos);
    HostDevice noTimeline(v13(true, true), v12(false, true), core(true));
    EXPECT_NE(contextError(noTimeline.external()).find("without timelineSemaphore"), std::string::npos);
    HostDevice noQueryReset(v13(true, true), v12(true, false), core(true));
    EXPECT_NE(contextError(noQueryReset.external()).find("without hostQueryReset"), std::string::npos);
    HostDevice noStorageWrite(v13(true, true), v12(true, true), core(false));
    EXPECT_NE(contextError(noStorageWrite.external()).find("without shaderStorageImageWriteWithoutFormat"), std::string::npos);
}

TEST(ExternalDevice, RequiresTheCreateInfo) {
    HostDevice host(v13(true, true), v12(true, true), core(true));
    ExternalDevice external = host.external();
    external.createInfo = nullptr;
    EXPECT_NE(contextError(external).find("createInfo"), std::string::npos);
}

int run(const std::string& command, const fs::path& log) {
    const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// The whole drop-in path from a build tree: install to a prefix, build samples/embedding
// against it with nothing but find_package, run it under validation, and compare its
// image with `lightwarp render` of the same model, camera and parameters. Delta lights
// only (env_samples=0): the frame is deterministic, and the host's raster writes the
// G-buffer the GBuffer node writes, so the two agree to float rounding (measured: relative
// RMS 2e-7, largest difference 2e-5 of values near 0.4).
TEST(InstalledPackage, EmbeddingSampleBuiltAgainstItMatchesLightwarpRender) {
    if (!LIGHTWARP_INSTALLABLE) GTEST_SKIP() << "a sanitizer build has no install rules";
    const fs::path dir = test::makeTempDir("lightwarp-install");
    const fs::path prefix = dir / "prefix", consumer = dir / "consumer", log = dir / "log.txt";
    const std::string cmake = LIGHTWARP_CMAKE_COMMAND;
    ASSERT_EQ(run(cmake + " --install " + quoted(LIGHTWARP_BINARY_DIR) + " --prefix " + quoted(prefix), log), 0) << readText(log);

    // Installed nodes find their shaders in the package, never in the source tree.
    for (const auto& entry : fs::recursive_directory_iterator(prefix)) {
        if (!entry.is_regular_file() || entry.path().string().find("liblightwarp") == std::string::npos) continue;
        EXPECT_EQ(readText(entry.path()).find((test::sourceDir() / "shaders").string()), std::string::npos)
            << entry.path() << " names the source tree's shaders";
    }
    ASSERT_TRUE(fs::exists(prefix / "share" / "lightwarp" / "shaders" / "include" / "warp.glsl"));

    // pkg-config: every node registered (the passes archive linked whole), the GLSL found
    // in the prefix the .pc file was installed to.
    const fs::path pkgconfigConsumer = dir / "pkgconfig_consumer";
    // `eval`, as make's shell does: the Cflags define a string literal, -DNAME=\"path\".
    ASSERT_EQ(run("eval c++ -std=c++20 " + quoted(test::sourceDir() / "tests" / "consumers" / "pkgconfig_consumer.cpp") + " -o " +
                      quoted(pkgconfigConsumer) + " $(PKG_CONFIG_PATH=" +
                      quoted(prefix / LIGHTWARP_INSTALL_LIBDIR / "pkgconfig") + " pkg-config --cflags --libs --static lightwarp)",
                  log),
              0)
        << readText(log);
    // A shared build's libraries are found through LD_LIBRARY_PATH (pkg-config sets no rpath).
    ASSERT_EQ(run("env -u LIGHTWARP_SHADER_PATH LD_LIBRARY_PATH=" + quoted(prefix / LIGHTWARP_INSTALL_LIBDIR) + " " +
                      quoted(pkgconfigConsumer),
                  log),
              0)
        << readText(log);
    const std::string listing = readText(log);
    for (const char* type : {"GBuffer", "ShapeAnalysis", "WarpedLighting", "Shade", "ToneMap", "CurvatureView"})
        EXPECT_NE(listing.find(std::string("node ") + type + "\n"), std::string::npos) << type << " missing:\n" << listing;
    EXPECT_NE(listing.find("shader " + (fs::weakly_canonical(prefix) / "share/lightwarp/shaders/lighting.comp").string()),
              std::string::npos)
        << listing;

    ASSERT_EQ(run(cmake + " -S " + quoted(test::sourceDir() / "samples" / "embedding") + " -B " + quoted(consumer) + " -G '" +
                      LIGHTWARP_CMAKE_GENERATOR + "' -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + quoted(prefix),
                  log),
              0)
        << readText(log);
    ASSERT_EQ(run(cmake + " --build " + quoted(consumer), log), 0) << readText(log);

    const std::string size = " --width 160 --height 120", set = " --set lighting.env_samples=0";
    const fs::path embedded = dir / "embedding.exr", rendered = dir / "render.exr";
    ASSERT_EQ(run("env -u LIGHTWARP_SHADER_PATH " + quoted(consumer / "embedding") + size + set +
                      " --frames 6 --validation --out " + quoted(embedded),
                  log),
              0)
        << readText(log);
    ASSERT_EQ(run(std::string(LIGHTWARP_CLI) + " render --validation" + size + set + " --out " + quoted(rendered), log), 0)
        << readText(log);

    const ImageRGBA32F a = loadImageRGBA32F(embedded), b = loadImageRGBA32F(rendered);
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    double squaredError = 0, squaredReference = 0, largest = 0;
    for (size_t i = 0; i < a.texels.size(); i += 4)
        for (size_t c = 0; c < 3; ++c) {
            const double difference = double(a.texels[i + c]) - double(b.texels[i + c]);
            squaredError += difference * difference;
            squaredReference += double(b.texels[i + c]) * b.texels[i + c];
            largest = std::max(largest, std::abs(difference) / std::max(1e-3, std::abs(double(b.texels[i + c]))));
        }
    const double relativeRms = std::sqrt(squaredError / squaredReference);
    EXPECT_LT(relativeRms, 1e-4);
    EXPECT_LT(largest, 5e-3);  // relative to max(1e-3, |value|): a dark pixel rounds coarser
    std::printf("embedding vs render: relative RMS %.2e, largest relative difference %.2e\n", relativeRms, largest);
}

}  // namespace
}  // namespace lw
