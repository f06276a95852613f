// Replays the fuzz targets' committed inputs (fuzz/seeds, fuzz/regressions) through the
// same harness the libFuzzer programs run: a seed loads or is rejected with lw::Error; a
// regression input (something that once crashed, hung or ran out of memory) is rejected
// with one clean lw::Error line. Anything else thrown is a failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "harness.hpp"
#include "lightwarp/error.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> readBytes(const fs::path& file) {
    std::ifstream stream(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(stream), {}};
}

std::vector<fs::path> inputsOf(const std::string& kind, std::string_view target) {
    std::vector<fs::path> files;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(fs::path(LIGHTWARP_FUZZ_DIR) / kind / target, error))
        if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

// The error message, "" when the input was accepted; other exceptions propagate.
std::string run(const lw::fuzz::Target& target, const fs::path& file) {
    try {
        target.run(readBytes(file));
    } catch (const lw::Error& error) {
        return error.what();
    }
    return "";
}

TEST(FuzzInputs, EveryTargetHasSeeds) {
    for (const lw::fuzz::Target& target : lw::fuzz::targets())
        EXPECT_FALSE(inputsOf("seeds", target.name).empty()) << target.name;
}

TEST(FuzzInputs, SeedsLoadOrFailCleanly) {
    for (const lw::fuzz::Target& target : lw::fuzz::targets()) {
        for (const fs::path& file : inputsOf("seeds", target.name)) {
            SCOPED_TRACE(file.string());
            const std::string message = run(target, file);
            EXPECT_EQ(message.find('\n'), std::string::npos) << message;
            std::printf("%s/%s: %s\n", std::string(target.name).c_str(), file.filename().c_str(),
                        message.empty() ? "accepted" : message.c_str());
        }
    }
}

TEST(FuzzInputs, RegressionInputsEndInOneLineError) {
    for (const lw::fuzz::Target& target : lw::fuzz::targets()) {
        for (const fs::path& file : inputsOf("regressions", target.name)) {
            SCOPED_TRACE(file.string());
            const std::string message = run(target, file);
            EXPECT_FALSE(message.empty()) << "accepted";
            EXPECT_EQ(message.find('\n'), std::string::npos) << message;
            std::printf("%s/%s: %s\n", std::string(target.name).c_str(), file.filename().c_str(), message.c_str());
        }
    }
}

TEST(FuzzInputs, FileSetsSplitOnMarkerLinesAndDropUnsafeNames) {
    const std::string input = "main\n@@file a.bin\nAB\n@@file ../evil\nX\n@@file sub/c.png\n\n@@file /abs\nY";
    const auto files = lw::fuzz::splitFiles({reinterpret_cast<const uint8_t*>(input.data()), input.size()}, "model.gltf");
    ASSERT_EQ(files.size(), 3u);
    EXPECT_EQ(files[0].name, "model.gltf");
    EXPECT_EQ(std::string(files[0].bytes.begin(), files[0].bytes.end()), "main");
    EXPECT_EQ(files[1].name, "a.bin");
    EXPECT_EQ(std::string(files[1].bytes.begin(), files[1].bytes.end()), "AB");
    EXPECT_EQ(files[2].name, "sub/c.png");
    EXPECT_TRUE(files[2].bytes.empty());
}

}  // namespace
