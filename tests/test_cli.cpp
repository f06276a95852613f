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
#include "lightwarp/image_metrics.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

struct RunResult {
    int exitCode;
    std::string output;  // stdout and stderr together
};

// As run from a script: output redirected to a file (not a pipe), exit status
// kept.
RunResult runLightwarpToFile(const std::string& arguments, const fs::path& log) {
    const int status = std::system((std::string(LIGHTWARP_CLI) + " " + arguments + " > " + log.string() + " 2>&1").c_str());
    std::ifstream file(log);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
            std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>())};
}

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
        const RunResult result = runLightwarp("render --validation --frames 1 --width 160 --height 120 --model " +
                                              model.string() + " --env " + map.string() + " --out " + out.string());
        ASSERT_EQ(result.exitCode, 0) << result.output;
        const ImageRGBA32F image = loadImageRGBA32F(out);
        EXPECT_EQ(image.width, 160u);
        EXPECT_EQ(image.height, 120u);
        EXPECT_GT(contrast(image), 0.02) << "a model lit by a map is not a constant image";
    }
}

TEST(Cli, WritesAovsAndAReport) {
    const fs::path dir = test::makeTempDir("lightwarp-aov");
    const RunResult result =
        runLightwarp("render --validation --frames 2 --width 96 --height 64 --model sphere --camera ortho --out " +
                     (dir / "final.exr").string() + " --aov normal=" + (dir / "normal.exr").string() +
                     " --aov depth=" + (dir / "depth.exr").string() + " --aov curvature=" + (dir / "curvature.exr").string() +
                     " --report " + (dir / "report.json").string());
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
    const RunResult result =
        runLightwarp("profile --sweep lights --range 1:2:1 --frames 2 --warmup 1 --width 64 --height 48 --out " + dir.string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
    std::ifstream file(dir / "report.json");
    const nlohmann::json report = nlohmann::json::parse(file);
    EXPECT_EQ(report["schema_version"], "2.0");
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

double luminance(const ImageRGBA32F& image, size_t pixel) {
    return 0.2126 * image.texels[pixel * 4] + 0.7152 * image.texels[pixel * 4 + 1] + 0.0722 * image.texels[pixel * 4 + 2];
}

std::string readText(const fs::path& file) {
    std::ifstream in(file);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Pixels of a panel's label box (top left, 1x1 glyphs below 300 rows) that are
// pure white and that are dark: the text and the strip behind it.
std::pair<int, int> labelPixels(const ImageRGBA32F& picture, uint32_t panelX) {
    int white = 0, dark = 0;
    for (uint32_t y = 2; y < 2 + 11; ++y)
        for (uint32_t x = panelX + 2; x < panelX + 2 + 40; ++x) {
            const float* t = &picture.texels[(size_t(y) * picture.width + x) * 4];
            white += t[0] == 1.0f && t[1] == 1.0f && t[2] == 1.0f;
            dark += t[0] < 0.3f && t[1] < 0.3f && t[2] < 0.3f;
        }
    return {white, dark};
}

// The report's compare section measures the linear images the graph made: the
// mean luminance ratio recomputed from the same slots written as AOVs, the
// contrast ratio by the definition (brute force), the summary line prints the
// same ratios, and the picture has three labelled panels.
TEST(Cli, CompareReportMatchesTheImagesWritten) {
    const fs::path dir = test::makeTempDir("lightwarp-compare");
    const uint32_t width = 96, height = 72;
    const RunResult result = runLightwarpToFile(
        "render --validation --compare --frames 1 --width 96 --height 72 --model bumpy --out " + (dir / "compare.png").string() +
            " --report " + (dir / "report.json").string() + " --aov color=" + (dir / "warped.exr").string() +
            " --aov unwarped.color=" + (dir / "unwarped.exr").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json compare = nlohmann::json::parse(readText(dir / "report.json")).at("compare");
    const ImageRGBA32F warped = loadImageRGBA32F(dir / "warped.exr"), unwarped = loadImageRGBA32F(dir / "unwarped.exr");
    ASSERT_EQ(warped.width, width);

    double warpedSum = 0, unwarpedSum = 0;
    size_t surface = 0;
    for (size_t i = 0; i < size_t(width) * height; ++i)
        if (warped.texels[i * 4 + 3] > 0.5f) warpedSum += luminance(warped, i), unwarpedSum += luminance(unwarped, i), ++surface;
    ASSERT_GT(surface, 1000u) << "the model covers a good part of the view";
    EXPECT_EQ(compare.at("surface_pixels").get<size_t>(), surface);
    EXPECT_NEAR(compare.at("mean_luminance").at("ratio").get<double>(), warpedSum / unwarpedSum, 1e-6 * warpedSum / unwarpedSum);
    const double floor = 1e-3 * unwarpedSum / surface;
    EXPECT_NEAR(compare.at("luminance_floor").get<double>(), floor, 1e-9 * floor);

    // Local contrast at r = 2 by its definition.
    auto contrast = [&](const ImageRGBA32F& image) {
        double total = 0;
        int windows = 0;
        for (int y = 2; y + 2 < int(height); ++y)
            for (int x = 2; x + 2 < int(width); ++x) {
                std::vector<double> logs;
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx) {
                        const size_t i = size_t(y + dy) * width + (x + dx);
                        if (warped.texels[i * 4 + 3] > 0.5f) logs.push_back(std::log(std::max(luminance(image, i), floor)));
                    }
                if (logs.size() < 25) continue;
                double mean = 0, variance = 0;
                for (double v : logs) mean += v / 25;
                for (double v : logs) variance += (v - mean) * (v - mean) / 25;
                total += std::sqrt(variance), ++windows;
            }
        return std::pair{total / windows, windows};
    };
    const auto [warpedContrast, windows] = contrast(warped);
    const double unwarpedContrast = contrast(unwarped).first;
    const nlohmann::json& r2 = compare.at("local_contrast").at(0);
    EXPECT_EQ(r2.at("radius"), 2);
    EXPECT_EQ(r2.at("windows"), windows);
    EXPECT_NEAR(r2.at("warped").get<double>(), warpedContrast, 1e-9);
    EXPECT_NEAR(r2.at("ratio").get<double>(), warpedContrast / unwarpedContrast, 1e-9);
    EXPECT_EQ(compare.at("local_contrast").at(1).at("radius"), 5);

    char ratios[160];
    std::snprintf(ratios, sizeof ratios, "contrast r2 x%.3f, r5 x%.3f, luminance x%.3f", r2.at("ratio").get<double>(),
                  compare.at("local_contrast").at(1).at("ratio").get<double>(),
                  compare.at("mean_luminance").at("ratio").get<double>());
    EXPECT_NE(result.output.find(ratios), std::string::npos) << ratios << " in " << result.output;

    const ImageRGBA32F picture = loadImageRGBA32F(dir / "compare.png");
    ASSERT_EQ(picture.width, 3 * width);
    ASSERT_EQ(picture.height, height);
    for (uint32_t panel = 0; panel < 3; ++panel) {
        const auto [white, dark] = labelPixels(picture, panel * width);
        EXPECT_GT(white, 30) << "label text in panel " << panel;
        EXPECT_GT(dark, 100) << "dark strip behind the label in panel " << panel;
    }
}

// A two-model folder: a tiny glTF (an octahedron with an external buffer) and a
// broken file, which is reported on its row while the gallery goes on.
TEST(Cli, GalleryWritesPicturesAndAnIndex) {
    const fs::path models = test::makeTempDir("lightwarp-gallery-models");
    const fs::path out = test::makeTempDir("lightwarp-gallery") / "site";
    std::vector<float> floats;
    for (int axis = 0; axis < 3; ++axis)
        for (float sign : {1.0f, -1.0f}) {
            float v[3] = {0, 0, 0};
            v[axis] = 0.5f * sign;
            floats.insert(floats.end(), v, v + 3);
        }
    for (int i = 0; i < 18; ++i) floats.push_back(floats[i] * 2.0f);  // normals
    std::vector<uint16_t> indices;
    for (uint16_t sx : {0, 1})
        for (uint16_t sy : {2, 3})
            for (uint16_t sz : {4, 5}) {
                const bool outward = ((sx == 0) == (sy == 2)) == (sz == 4);  // sign product positive
                indices.insert(indices.end(), {sx, outward ? sy : sz, outward ? sz : sy});
            }
    std::ofstream bin(models / "tiny.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(floats.data()), floats.size() * 4);
    bin.write(reinterpret_cast<const char*>(indices.data()), indices.size() * 2);
    bin.close();
    std::ofstream(models / "tiny.gltf") << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
      "buffers": [{"uri": "tiny.bin", "byteLength": 192}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72}, {"buffer": 0, "byteOffset": 72, "byteLength": 72},
                      {"buffer": 0, "byteOffset": 144, "byteLength": 48}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
                    {"bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC3"},
                    {"bufferView": 2, "componentType": 5123, "count": 24, "type": "SCALAR"}]})";
    std::ofstream(models / "broken.glb") << "glTF garbage";
    std::ofstream(models / "notes.txt") << "not a model";

    const RunResult result =
        runLightwarpToFile("gallery --validation --width 64 --height 48 --models " + models.string() + " --out " + out.string(),
                           out.parent_path() / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_NE(result.output.find("broken.glb: failed"), std::string::npos) << result.output;
    for (const char* look : {"lambert", "glossy", "mirror", "toon"}) {
        const fs::path picture = out / (std::string("tiny_") + look + ".png");
        ASSERT_TRUE(fs::exists(picture)) << picture;
        const ImageRGBA32F image = loadImageRGBA32F(picture);
        EXPECT_EQ(image.width, 3u * 64);
        EXPECT_EQ(image.height, 48u);
    }
    const std::string html = readText(out / "index.html");
    const std::regex reference(R"re(src="([^"]+)")re");
    int images = 0;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), reference); it != std::sregex_iterator(); ++it, ++images)
        EXPECT_TRUE(fs::exists(out / (*it)[1].str())) << (*it)[1].str();
    EXPECT_EQ(images, 4) << "one picture per look of the model that loaded";
    const std::regex measures(R"(contrast r2 &times;[0-9.]+ r5 &times;[0-9.]+, luminance &times;[0-9.]+)");
    EXPECT_EQ(std::distance(std::sregex_iterator(html.begin(), html.end(), measures), std::sregex_iterator()), 4);
    EXPECT_NE(html.find("failed: "), std::string::npos);
    EXPECT_NE(html.find("broken.glb"), std::string::npos);
    EXPECT_EQ(html.find("notes.txt"), std::string::npos) << "only .gltf/.glb files are models";
}

TEST(Cli, GalleryRejectsAnUnwritableFolderAndAFolderWithoutModels) {
    const fs::path dir = test::makeTempDir("lightwarp-gallery-bad");
    fs::create_directories(dir / "empty");
    std::ofstream(dir / "empty" / "readme.txt") << "no models here";
    auto oneLine = [&](const std::string& arguments, const std::string& mentions) {
        const RunResult result = runLightwarpToFile(arguments, dir / "log.txt");
        expectOneLineError(result, mentions);
        EXPECT_EQ(result.exitCode, 1) << result.output;
    };
    oneLine("gallery --validation --models sphere --out /proc/forbidden/site", "/proc/forbidden/site");
    oneLine("gallery --validation --models " + (dir / "empty").string() + " --out " + (dir / "site").string(),
            (dir / "empty").string());
    oneLine("gallery --models sphere", "--out");
    EXPECT_FALSE(fs::exists(dir / "site"));
}

// Every command exits 0 with its output in a file, not a terminal or a pipe: an object destroyed
// after the device makes the Vulkan loader abort at exit (134), and the DOT text was cut at 8 KiB.
TEST(Cli, EveryCommandExitsCleanlyWithItsOutputInAFile) {
    const fs::path dir = test::makeTempDir("cli_exit");
    const RunResult dot = runLightwarpToFile("graph --dot", dir / "dot.txt");
    EXPECT_EQ(dot.exitCode, 0) << dot.output.substr(dot.output.size() > 300 ? dot.output.size() - 300 : 0);
    EXPECT_GT(dot.output.size(), 8192u) << "the whole graph, not the first buffer";
    EXPECT_NE(dot.output.find("shape/blend"), std::string::npos);
    EXPECT_EQ(dot.output.rfind('}'), dot.output.find_last_not_of("\n"));
    for (const char* command : {"info", "graph --nodes", "graph --json"}) {
        const RunResult result = runLightwarpToFile(command, dir / "out.txt");
        EXPECT_EQ(result.exitCode, 0) << command << ": " << result.output;
    }
}

TEST(Cli, BadInputIsOneLineAndLeavesNoOutput) {
    const fs::path dir = test::makeTempDir("lightwarp-bad");
    const std::string out = (dir / "never.png").string();
    std::ofstream(dir / "broken.glb") << "glTF garbage";
    std::ofstream(dir / "broken.json") << "{ \"nodes\": [";
    std::ofstream(dir / "truncated.hdr") << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 512 +X 1024\n";
    expectOneLineError(runLightwarp("render --model " + (dir / "broken.glb").string() + " --out " + out), "broken.glb");
    expectOneLineError(runLightwarp("render --model missing.glb --out " + out), "missing.glb");
    expectOneLineError(runLightwarp("render --model sphere --env " + (dir / "truncated.hdr").string() + " --out " + out),
                       "truncated.hdr");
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
