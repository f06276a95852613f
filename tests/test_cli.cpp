// The lightwarp program as a user meets it: renders of every shared model and map, AOVs,
// the profile report's structure, and one-line errors with no partial output for bad input.
#include <array>
#include <cstdio>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gpu_test.hpp"
#include "lightwarp/image_io.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

struct RunResult {
    int exitCode;
    std::string output;  // stdout and stderr together
};

RunResult runLightwarp(const std::string& arguments) {
    const std::string command = std::string(LIGHTWARP_CLI) + " " + arguments + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return {-1, "popen failed"};
    std::string output;
    std::array<char, 4096> buffer;
    while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
    const int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

fs::path sharedAssets() { return test::sourceDir().parent_path() / "shared" / "assets"; }

std::vector<fs::path> filesIn(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

// Standard deviation of the luminance: zero for a constant image.
double contrast(const ImageRGBA32F& image) {
    double sum = 0, sumSquares = 0;
    const size_t n = size_t(image.width) * image.height;
    for (size_t i = 0; i < n; ++i) {
        const double y = 0.2126 * image.texels[i * 4] + 0.7152 * image.texels[i * 4 + 1] + 0.0722 * image.texels[i * 4 + 2];
        sum += y, sumSquares += y * y;
    }
    return std::sqrt(std::max(0.0, sumSquares / n - (sum / n) * (sum / n)));
}

void expectOneLineError(const RunResult& result, const std::string& mentions) {
    EXPECT_NE(result.exitCode, 0) << result.output;
    std::string trimmed = result.output;
    while (!trimmed.empty() && trimmed.back() == '\n') trimmed.pop_back();
    EXPECT_EQ(trimmed.find('\n'), std::string::npos) << "one line: " << result.output;
    EXPECT_NE(result.output.find(mentions), std::string::npos) << result.output;
}

TEST(Cli, RendersEverySharedModelAndEnvironmentMap) {
    if (!fs::exists(sharedAssets())) GTEST_SKIP() << "../shared/assets is absent: no shared models to render";
    const auto models = filesIn(sharedAssets() / "models");
    std::vector<fs::path> maps;
    for (const fs::path& file : filesIn(sharedAssets() / "env"))
        if (file.extension() == ".hdr" || file.extension() == ".exr") maps.push_back(file);
    ASSERT_FALSE(models.empty());
    ASSERT_FALSE(maps.empty());
    const fs::path dir = test::makeTempDir("lightwarp-cli");
    // Every model once, every map at least once.
    for (size_t i = 0; i < std::max(models.size(), maps.size()); ++i) {
        const fs::path& model = models[i % models.size()];
        const fs::path& map = maps[i % maps.size()];
        SCOPED_TRACE(model.filename().string() + " with " + map.filename().string());
        const fs::path out = dir / (model.stem().string() + ".png");
        const RunResult result = runLightwarp("render --validation --frames 1 --width 160 --height 120 --model " + model.string() +
                                              " --env " + map.string() + " --out " + out.string());
        ASSERT_EQ(result.exitCode, 0) << result.output;
        const ImageRGBA32F image = loadImageRGBA32F(out);
        EXPECT_EQ(image.width, 160u);
        EXPECT_EQ(image.height, 120u);
        EXPECT_GT(contrast(image), 0.02) << "a model lit by a map is not a constant image";
    }
}

TEST(Cli, WritesAovsAndAReport) {
    const fs::path dir = test::makeTempDir("lightwarp-aov");
    const RunResult result = runLightwarp("render --validation --frames 2 --width 96 --height 64 --model sphere --camera ortho --out " +
                                          (dir / "final.exr").string() + " --aov normal=" + (dir / "normal.exr").string() +
                                          " --aov depth=" + (dir / "depth.exr").string() + " --aov curvature=" +
                                          (dir / "curvature.exr").string() + " --report " + (dir / "report.json").string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_NE(result.output.find("96x64"), std::string::npos) << "the summary names the resolution: " << result.output;
    const ImageRGBA32F normal = loadImageRGBA32F(dir / "normal.exr");
    const ImageRGBA32F depth = loadImageRGBA32F(dir / "depth.exr");
    const ImageRGBA32F curvature = loadImageRGBA32F(dir / "curvature.exr");
    ASSERT_EQ(normal.width, 96u);
    // Center pixel of an orthographic sphere: normal toward the viewer, positive depth and
    // convex (positive) curvature.
    const size_t center = (32 * 96 + 48) * 4;
    EXPECT_GT(normal.texels[center + 2], 0.99f);
    EXPECT_GT(depth.texels[center], 0.0f);
    EXPECT_GT(curvature.texels[center], 0.0f);
    EXPECT_EQ(normal.texels[3], 0.0f) << "corner is background: coverage 0";
    std::ifstream reportFile(dir / "report.json");
    const nlohmann::json report = nlohmann::json::parse(reportFile);
    EXPECT_EQ(report["resolution"], nlohmann::json::array({96, 64}));
    EXPECT_EQ(report["frame_count"], 2);
    EXPECT_TRUE(report["passes"].contains("gbuffer"));
}

TEST(Cli, ProfileSweepWritesAConsistentReport) {
    const fs::path dir = test::makeTempDir("lightwarp-profile");
    const RunResult result = runLightwarp("profile --sweep lights --range 1:2:1 --frames 2 --warmup 1 --width 64 --height 48 --out " +
                                          dir.string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
    std::ifstream file(dir / "report.json");
    const nlohmann::json report = nlohmann::json::parse(file);
    EXPECT_EQ(report["schema_version"], 1);
    EXPECT_EQ(report["sweep"], "lights");
    EXPECT_EQ(report["resolution"], nlohmann::json::array({64, 48}));
    EXPECT_GT(report["copy_floor_ms"].get<double>(), 0.0);
    ASSERT_EQ(report["series"].size(), 2u);
    for (const auto& series : report["series"]) {
        ASSERT_EQ(series["points"].size(), 2u) << series["name"];
        std::vector<double> x, y;
        for (const auto& point : series["points"]) {
            EXPECT_GT(point["total_ms"].get<double>(), 0.0);
            EXPECT_NEAR(point["fps"].get<double>(), 1000.0 / point["total_ms"].get<double>(), 1e-6);
            for (const auto& [name, stats] : point["passes"].items()) {
                EXPECT_GT(stats["median_ms"].get<double>(), 0.0) << name;
                EXPECT_LE(stats["min_ms"].get<double>(), stats["median_ms"].get<double>()) << name;
                EXPECT_LE(stats["median_ms"].get<double>(), stats["max_ms"].get<double>()) << name;
            }
            x.push_back(point["value"]), y.push_back(point["total_ms"]);
        }
        // The fit is the line through the two points.
        const double slope = (y[1] - y[0]) / (x[1] - x[0]);
        EXPECT_NEAR(series["fit"]["slope_ms"].get<double>(), slope, 1e-9 + 1e-9 * std::abs(slope));
        EXPECT_NEAR(series["fit"]["intercept_ms"].get<double>(), y[0] - slope * x[0], 1e-6);
    }
    std::ifstream csv(dir / "report.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header, "series,value,pass,median_ms,mean_ms,min_ms,max_ms");
    std::ifstream trace(dir / "trace.json");
    EXPECT_TRUE(nlohmann::json::parse(trace).contains("traceEvents"));
    // The page references files that exist.
    std::ifstream page(dir / "index.html");
    const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
    const std::regex reference(R"((?:src|href)=\"([^\"]+)\")");
    int references = 0;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), reference); it != std::sregex_iterator(); ++it, ++references)
        EXPECT_TRUE(fs::exists(dir / (*it)[1].str())) << (*it)[1].str();
    EXPECT_GE(references, 4);
}

TEST(Cli, BadInputIsOneLineAndLeavesNoOutput) {
    const fs::path dir = test::makeTempDir("lightwarp-bad");
    const std::string out = (dir / "never.png").string();
    std::ofstream(dir / "broken.glb") << "glTF garbage";
    std::ofstream(dir / "broken.json") << "{ \"nodes\": [";
    std::ofstream(dir / "truncated.hdr") << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 512 +X 1024\n";
    expectOneLineError(runLightwarp("render --model " + (dir / "broken.glb").string() + " --out " + out), "broken.glb");
    expectOneLineError(runLightwarp("render --model missing.glb --out " + out), "missing.glb");
    expectOneLineError(runLightwarp("render --model sphere --env " + (dir / "truncated.hdr").string() + " --out " + out), "truncated.hdr");
    expectOneLineError(runLightwarp("render --graph " + (dir / "broken.json").string() + " --out " + out), "broken.json");
    expectOneLineError(runLightwarp("render --set lighting.strength=-3 --out " + out), "strength");
    expectOneLineError(runLightwarp("render --set nobody.x=1 --out " + out), "nobody");
    expectOneLineError(runLightwarp("render --width 0 --out " + out), "--width");
    expectOneLineError(runLightwarp("render --out " + (dir / "image.bmp").string()), "image.bmp");
    expectOneLineError(runLightwarp("render --device NoSuchGpu --out " + out), "NoSuchGpu");
    expectOneLineError(runLightwarp("render --model sphere --frames 1 --width 32 --height 32 --out /proc/forbidden/x.png"),
                       "/proc/forbidden/x.png");
    expectOneLineError(runLightwarp("profile --sweep nothing --out " + dir.string()), "--sweep");
    expectOneLineError(runLightwarp("render --bogus"), "--bogus");
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(dir / "image.bmp"));
}

}  // namespace
}  // namespace lw
