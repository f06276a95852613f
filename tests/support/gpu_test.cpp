#include "gpu_test.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

namespace lw::test {
namespace {

std::atomic<uint32_t> messagesSinceCreation{0};

std::vector<std::filesystem::path>& tempDirs() {
    static std::vector<std::filesystem::path> dirs;
    return dirs;
}

class GpuEnvironment : public ::testing::Environment {
public:
    static std::unique_ptr<Context>& context() {
        static std::unique_ptr<Context> instance;
        return instance;
    }
    void TearDown() override {
        if (auto& instance = context()) {
            const uint32_t before = messagesSinceCreation;
            instance.reset();  // destroying the device reports every object still alive
            if (messagesSinceCreation != before)
                ADD_FAILURE() << messagesSinceCreation - before << " validation messages at device destruction";
        }
        for (const auto& dir : tempDirs()) std::filesystem::remove_all(dir);
    }
};

[[maybe_unused]] ::testing::Environment* const environment = ::testing::AddGlobalTestEnvironment(new GpuEnvironment);

}  // namespace

Context& gpuContext() {
    auto& instance = GpuEnvironment::context();
    if (!instance) {
        ContextOptions options;
        options.validation = true;
        options.log = [](const LogMessage& message) {
            std::fprintf(stderr, "validation: %s\n", message.text.c_str());
            ++messagesSinceCreation;
        };
        instance = std::make_unique<Context>(options);
    }
    return *instance;
}

std::filesystem::path sourceDir() { return LIGHTWARP_SOURCE_DIR; }

std::filesystem::path makeTempDir(const std::string& prefix) {
    std::random_device random;
    const auto dir = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(random()));
    std::filesystem::create_directories(dir);
    tempDirs().push_back(dir);
    return dir;
}

ShaderCompiler& shaderCompiler() {
    static ShaderCompiler compiler({sourceDir() / "shaders", sourceDir() / "tests" / "shaders"}, makeTempDir("lightwarp-spirv"));
    return compiler;
}

void GpuTest::SetUp() { context().resetValidationMessages(); }

void GpuTest::TearDown() {
    context().waitIdle();
    const auto messages = context().validationMessages();
    EXPECT_EQ(context().validationMessageCount(), 0u)
        << "validation reported: " << (messages.empty() ? std::string("?") : messages.front());
}

}  // namespace lw::test
