// The lightwarp program as a user meets it: renders of every shared model and map, AOVs,
// the profile report's structure, one-line errors with no partial output for bad input,
// interruption by signals, exhausted devices. Every command that creates a device runs with
// --validation, and any validation message fails it (the program exits 1, and the output
// is checked for the layer's messages too).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gpu_test.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/image_metrics.hpp"
#include "lightwarp/scene.hpp"
#include "lightwarp/tone_map_math.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

struct RunResult {
    int exitCode;
    std::string output;  // stdout and stderr together
};

// The prefix of every validation layer message the program echoes (lw::Context).
constexpr const char* kValidationMessage = "lightwarp: validation: ";

// Any validation message fails the test, whatever the command's exit status says.
RunResult gated(RunResult result, const std::string& arguments) {
    EXPECT_EQ(result.output.find(kValidationMessage), std::string::npos) << arguments << ":\n" << result.output;
    return result;
}

// As run from a script: output redirected to a file (not a pipe), exit status
// kept. `launcher` goes before the program ("timeout 60 ", "env NAME=VALUE ").
RunResult runLightwarpToFile(const std::string& arguments, const fs::path& log, const std::string& launcher = "") {
    const int status = std::system((launcher + LIGHTWARP_CLI + " " + arguments + " > " + log.string() + " 2>&1").c_str());
    std::ifstream file(log);
    return gated({WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                  std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>())},
                 arguments);
}

RunResult runLightwarp(const std::string& arguments) {
    const std::string command = std::string(LIGHTWARP_CLI) + " " + arguments + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return {-1, "popen failed"};
    std::string output;
    std::array<char, 4096> buffer;
    while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
    const int status = pclose(pipe);
    return gated({WIFEXITED(status) ? WEXITSTATUS(status) : -1, output}, arguments);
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

// A render runs what its outputs need and nothing else: without --compare the default graph's
// unwarped Shade is culled (it is there only for the panels), and a graph of the user's need
// not have one. With --compare it runs.
TEST(Cli, RenderRunsOnlyWhatItsOutputsNeed) {
    const fs::path dir = test::makeTempDir("lightwarp-culled");
    const std::string small = "render --validation --frames 1 --width 48 --height 32 --model sphere";
    const auto passesOf = [&](const std::string& options) {
        const fs::path report = dir / "report.json";
        fs::remove(report);
        const RunResult result =
            runLightwarp(small + options + " --out " + (dir / "out.png").string() + " --report " + report.string());
        EXPECT_EQ(result.exitCode, 0) << options << ": " << result.output;
        std::ifstream file(report);
        return file ? nlohmann::json::parse(file)["passes"] : nlohmann::json::object();
    };
    const nlohmann::json plain = passesOf("");
    EXPECT_TRUE(plain.contains("lighting")) << plain.dump();
    EXPECT_FALSE(plain.contains("unwarped")) << plain.dump();
    EXPECT_TRUE(passesOf(" --compare").contains("unwarped"));

    const fs::path graph = dir / "graph.json";
    std::ofstream(graph) << R"({"lightwarp_graph": "1.0",
        "nodes": [{"name": "g", "type": "GBuffer", "params": {}}, {"name": "s", "type": "Shade", "params": {}},
                  {"name": "t", "type": "ToneMap", "params": {}}],
        "connections": ["g.normal -> s.normal", "g.depth -> s.depth", "g.albedo -> s.albedo", "s.color -> t.color"],
        "outputs": ["t.color"]})";
    const nlohmann::json own = passesOf(" --graph " + graph.string());
    EXPECT_TRUE(own.contains("s")) << own.dump();
    EXPECT_EQ(loadImageRGBA32F(dir / "out.png").width, 48u);
}

// Caching is the only difference between these two renders of the default graph: the images
// (the tone-mapped PNG, the linear color and the curvature) are bit-identical; with caching
// the report names the passes the last frame kept (the G-buffer and the analysis, not the
// lighting), and their kept outputs cost memory that aliasing shared without it.
TEST(Cli, CachingChangesNothingButWhatRunsAndTheMemory) {
    const fs::path dir = test::makeTempDir("lightwarp-cache");
    std::map<std::string, nlohmann::json> reports;
    for (const std::string mode : {"cached", "uncached"}) {
        const fs::path out = dir / mode;
        fs::create_directories(out);
        const RunResult result =
            runLightwarp("render --validation --frames 4 --width 80 --height 60 --model bumpy" +
                         std::string(mode == "uncached" ? " --no-cache" : "") + " --out " + (out / "final.png").string() +
                         " --aov color=" + (out / "color.exr").string() + " --aov curvature=" + (out / "curvature.exr").string() +
                         " --report " + (out / "report.json").string());
        ASSERT_EQ(result.exitCode, 0) << result.output;
        std::ifstream reportFile(out / "report.json");
        reports[mode] = nlohmann::json::parse(reportFile);
    }
    for (const char* file : {"final.png", "color.exr", "curvature.exr"}) {
        if (std::string(file) == "final.png") {
            const auto bytes = [](const fs::path& path) {
                std::ifstream in(path, std::ios::binary);
                return std::string(std::istreambuf_iterator<char>(in), {});
            };
            EXPECT_EQ(bytes(dir / "cached" / file), bytes(dir / "uncached" / file)) << file;
            continue;
        }
        const ImageRGBA32F cached = loadImageRGBA32F(dir / "cached" / file), uncached = loadImageRGBA32F(dir / "uncached" / file);
        EXPECT_EQ(cached.texels, uncached.texels) << file;
    }
    const auto cachedPasses = reports["cached"]["cached_passes"].get<std::vector<std::string>>();
    EXPECT_NE(std::find(cachedPasses.begin(), cachedPasses.end(), "gbuffer"), cachedPasses.end());
    EXPECT_NE(std::find(cachedPasses.begin(), cachedPasses.end(), "shape/blend"), cachedPasses.end());
    EXPECT_EQ(std::find(cachedPasses.begin(), cachedPasses.end(), "lighting"), cachedPasses.end());
    EXPECT_TRUE(reports["uncached"]["cached_passes"].empty());
    EXPECT_GT(reports["cached"]["graph_memory"]["allocated_bytes"].get<uint64_t>(),
              reports["uncached"]["graph_memory"]["allocated_bytes"].get<uint64_t>());
}

// The triangle sweep renders the bumpy model at each size: its points are the meshes' actual
// triangle counts, the series are per pass group, and the G-buffer's line is a target.
TEST(Cli, ProfileSweepOverTrianglesMeasuresTheGBufferPerMillionTriangles) {
    const fs::path dir = test::makeTempDir("lightwarp-profile-triangles");
    const RunResult result = runLightwarp(
        "profile --validation --sweep triangles --range 0.01:0.04:x2 --frames 2 --warmup 1 "
        "--width 64 --height 48 --out " +
        dir.string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
    std::ifstream file(dir / "report.json");
    const nlohmann::json report = nlohmann::json::parse(file);
    EXPECT_EQ(report["sweep"], "triangles");
    std::vector<double> expected;
    for (const double millions : {0.01, 0.02, 0.04}) {
        size_t count = 0;
        for (const Mesh& mesh : makeBumpyModel(uint64_t(millions * 1e6)).meshes) count += mesh.indices.size() / 3;
        expected.push_back(double(count) / 1e6);
    }
    bool sawGBuffer = false;
    for (const auto& series : report["series"]) {
        std::vector<double> values;
        for (const auto& point : series["points"]) values.push_back(point["value"].get<double>());
        EXPECT_EQ(values, expected) << series["name"];
        sawGBuffer = sawGBuffer || series["name"] == "gbuffer";
    }
    EXPECT_TRUE(sawGBuffer);
    EXPECT_NE(result.output.find("pass 'gbuffer' linear in triangle count"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("ms per million triangles"), std::string::npos) << result.output;
}

TEST(Cli, ProfileSweepWritesAConsistentReport) {
    const fs::path dir = test::makeTempDir("lightwarp-profile");
    const RunResult result = runLightwarp(
        "profile --validation --sweep lights --range 1:2:1 --frames 2 --warmup 1 --width 64 --height 48 --out " + dir.string());
    ASSERT_EQ(result.exitCode, 0) << result.output;
    std::ifstream file(dir / "report.json");
    const nlohmann::json report = nlohmann::json::parse(file);
    EXPECT_EQ(report["schema_version"], "2.1");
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
            // At least the final RGBA8 image and the lighting's RGBA32F color: 20 bytes a pixel.
            EXPECT_GT(point["graph_bytes_per_pixel"].get<double>(), 20.0);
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

// Local contrast by its definition (docs/reports.md), brute force: the mean over the windows of
// radius r wholly on the surface (alpha of `coverage`) of the standard deviation of log
// luminance, floored at `floor`; and how many windows.
std::pair<double, int> localContrast(const ImageRGBA32F& image, const ImageRGBA32F& coverage, int r, double floor) {
    const int width = int(image.width), height = int(image.height), n = (2 * r + 1) * (2 * r + 1);
    double total = 0;
    int windows = 0;
    for (int y = r; y + r < height; ++y)
        for (int x = r; x + r < width; ++x) {
            std::vector<double> logs;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    const size_t i = size_t(y + dy) * width + (x + dx);
                    if (coverage.texels[i * 4 + 3] > 0.5f) logs.push_back(std::log(std::max(luminance(image, i), floor)));
                }
            if (int(logs.size()) < n) continue;
            double mean = 0, variance = 0;
            for (double v : logs) mean += v / n;
            for (double v : logs) variance += (v - mean) * (v - mean) / n;
            total += std::sqrt(variance), ++windows;
        }
    return {total / windows, windows};
}

// The ratios of `technique` to `unwarped` by the definitions: local contrast at r = 5 and mean
// luminance over the surface, the floor 1e-3 of the unwarped mean.
std::pair<double, double> contrastAndLuminanceRatios(const ImageRGBA32F& technique, const ImageRGBA32F& unwarped) {
    double techniqueSum = 0, unwarpedSum = 0;
    size_t surface = 0;
    for (size_t i = 0; i < size_t(unwarped.width) * unwarped.height; ++i)
        if (unwarped.texels[i * 4 + 3] > 0.5f)
            techniqueSum += luminance(technique, i), unwarpedSum += luminance(unwarped, i), ++surface;
    const double floor = 1e-3 * unwarpedSum / surface;
    return {localContrast(technique, unwarped, 5, floor).first / localContrast(unwarped, unwarped, 5, floor).first,
            techniqueSum / unwarpedSum};
}

// The report's compare section measures the linear images the graph made: the
// mean luminance ratio recomputed from the same slots written as AOVs, the
// contrast ratio by the definition (brute force), the summary line prints the
// same ratios, and the picture has three labelled panels.
// The comparison is fair only under the same light: the unwarped panel takes the warped node's
// shading parameters (here all changed from their defaults). With strength 0 the warped node is
// Shade bit for bit, so the two images are equal exactly when every parameter followed; an
// explicit --set unwarped.<param> keeps its own value.
TEST(Cli, CompareShadesTheUnwarpedPanelWithTheWarpedNodesParameters) {
    const fs::path dir = test::makeTempDir("lightwarp-compare-follow");
    const std::string common =
        "render --validation --compare --frames 2 --width 48 --height 36 --model bumpy --out " + (dir / "c.png").string() +
        " --set lighting.strength=0 --set 'lighting.lights=[{\"type\": \"point\", \"position\": [1, 2, 3]}]'"
        " --set lighting.material=glossy --set lighting.exponent=7 --set lighting.env_samples=5 --set lighting.env_lights=3"
        " --set lighting.env_intensity=0.5 --set lighting.form=forward --set lighting.seed=9 --set lighting.accumulate=false" +
        " --aov color=" + (dir / "warped.exr").string() + " --aov unwarped.color=" + (dir / "unwarped.exr").string();
    const auto differingTexels = [&] {
        const ImageRGBA32F warped = loadImageRGBA32F(dir / "warped.exr"), unwarped = loadImageRGBA32F(dir / "unwarped.exr");
        size_t differing = 0;
        for (size_t i = 0; i < warped.texels.size(); ++i) differing += warped.texels[i] != unwarped.texels[i];
        return differing;
    };
    RunResult result = runLightwarpToFile(common, dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_EQ(differingTexels(), 0u) << "the unwarped panel followed every shading parameter";
    result = runLightwarpToFile(common + " --set unwarped.env_intensity=2", dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_GT(differingTexels(), 100u) << "its own --set wins";
    // The per-light radiance scaling's Shade follows too, but for its scaling: at 0 it is the
    // unwarped image bit for bit, at 0.5 not; lighting's scaling reaches neither.
    const std::string perLight = common + " --techniques unwarped,warped,radiance_scaling_per_light" +
                                 " --aov radiance_scaling_per_light.color=" + (dir / "per_light.exr").string() +
                                 " --set lighting.scaling_invert=true";
    const auto differingFromUnwarped = [&] {
        const ImageRGBA32F scaled = loadImageRGBA32F(dir / "per_light.exr"), unwarped = loadImageRGBA32F(dir / "unwarped.exr");
        size_t differing = 0;
        for (size_t i = 0; i < scaled.texels.size(); ++i) differing += scaled.texels[i] != unwarped.texels[i];
        return differing;
    };
    result = runLightwarpToFile(perLight + " --set radiance_scaling_per_light.scaling=0", dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_EQ(differingFromUnwarped(), 0u) << "the per-light scaling's Shade followed every shading parameter";
    EXPECT_EQ(differingTexels(), 0u) << "lighting's scaling_invert did not reach unwarped";
    result = runLightwarpToFile(perLight, dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_GT(differingFromUnwarped(), 100u) << "its own scaling, 0.5";
}

// The gallery's looks set the material and the environment on `lighting`, and every Shade of the
// built-in graph follows: with its scaling at 0 (`--set`), the per-light radiance scaling's
// picture is the unwarped one's bit for bit in each look.
TEST(Cli, GalleryLooksReachEveryShadeNode) {
    const fs::path out = test::makeTempDir("lightwarp-gallery-follow") / "site";
    const RunResult result = runLightwarpToFile(
        "gallery --validation --width 48 --height 36 --models sphere --looks lambert,glossy --techniques "
        "unwarped,radiance_scaling_per_light --set radiance_scaling_per_light.scaling=0 --out " +
            out.string(),
        out.parent_path() / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    for (const char* look : {"lambert", "glossy"}) {
        const std::string stem = std::string("sphere_") + look + "_";
        const ImageRGBA32F unwarped = loadImageRGBA32F(out / (stem + "unwarped.png"));
        const ImageRGBA32F scaled = loadImageRGBA32F(out / (stem + "radiance_scaling_per_light.png"));
        EXPECT_EQ(scaled.texels, unwarped.texels) << look;
    }
    const ImageRGBA32F lambert = loadImageRGBA32F(out / "sphere_lambert_unwarped.png");
    EXPECT_NE(lambert.texels, loadImageRGBA32F(out / "sphere_glossy_unwarped.png").texels) << "the looks differ";
}

TEST(Cli, CompareReportMatchesTheImagesWritten) {
    const fs::path dir = test::makeTempDir("lightwarp-compare");
    const uint32_t width = 96, height = 72;
    const RunResult result = runLightwarpToFile(
        "render --validation --compare --frames 1 --width 96 --height 72 --model bumpy --out " + (dir / "compare.png").string() +
            " --report " + (dir / "report.json").string() + " --aov color=" + (dir / "warped.exr").string() +
            " --aov unwarped.color=" + (dir / "unwarped.exr").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json techniques = nlohmann::json::parse(readText(dir / "report.json")).at("compare");
    ASSERT_EQ(techniques.size(), 1u) << "the default panels measure warped only: " << techniques;
    const nlohmann::json& compare = techniques.at("warped");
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

    const auto [warpedContrast, windows] = localContrast(warped, warped, 2, floor);
    const double unwarpedContrast = localContrast(unwarped, warped, 2, floor).first;
    const nlohmann::json& r2 = compare.at("local_contrast").at(0);
    EXPECT_EQ(r2.at("radius"), 2);
    EXPECT_EQ(r2.at("windows"), windows);
    EXPECT_NEAR(r2.at("technique").get<double>(), warpedContrast, 1e-9);
    EXPECT_NEAR(r2.at("ratio").get<double>(), warpedContrast / unwarpedContrast, 1e-9);
    EXPECT_EQ(compare.at("local_contrast").at(1).at("radius"), 5);

    char ratios[160];
    std::snprintf(ratios, sizeof ratios, "warped/unwarped contrast r2 x%.3f, r5 x%.3f, luminance x%.3f",
                  r2.at("ratio").get<double>(), compare.at("local_contrast").at(1).at("ratio").get<double>(),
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

// Each strength node's target_contrast is its technique's target: --target-contrast sets them
// all, --set one of them after it.
TEST(Cli, AutoStrengthTakesEachNodesTargetContrast) {
    const fs::path dir = test::makeTempDir("lightwarp-matched-targets");
    const RunResult result = runLightwarpToFile(
        "render --validation --frames 2 --width 200 --height 150 --model bumpy --techniques unwarped,warped,radiance_scaling "
        "--matched --target-contrast 1.05 --set lighting.target_contrast=1.15 --out " +
            (dir / "c.png").string() + " --aov unwarped.color=" + (dir / "unwarped.exr").string() +
            " --aov color=" + (dir / "warped.exr").string() + " --report " + (dir / "report.json").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json matched = nlohmann::json::parse(readText(dir / "report.json")).at("matched");
    EXPECT_EQ(matched.at("target_contrast").get<double>(), 1.05);
    const nlohmann::json& warped = matched.at("techniques").at("warped");
    EXPECT_EQ(warped.at("target_contrast").get<double>(), 1.15);
    EXPECT_EQ(matched.at("techniques").at("radiance_scaling").at("target_contrast").get<double>(), 1.05);
    ASSERT_TRUE(warped.at("reached").get<bool>()) << matched;
    const auto [gain, luminance] =
        contrastAndLuminanceRatios(loadImageRGBA32F(dir / "warped.exr"), loadImageRGBA32F(dir / "unwarped.exr"));
    EXPECT_NEAR(gain, 1.15, 0.005 * 1.15) << matched;
    EXPECT_LE(std::abs(luminance - 1), 0.05);
}

// --compensate-luminance: the cavity, which brightens as it enhances, reaches the target gain
// (the luminance bound no longer stops it), measured again here on the linear images, and its
// panel is the one its ToneMap gives with the reported offset: the same render with the chosen
// strength and `--set cavity_tonemap.exposure=` that offset is the same picture bit for bit.
// Without an auto strength the option is a one-line error.
TEST(Cli, CompensatedLuminanceReachesTheGainAndOffsetsThePanel) {
    const fs::path dir = test::makeTempDir("lightwarp-compensated");
    const std::string render =
        "render --validation --frames 2 --width 200 --height 150 --model bumpy --techniques unwarped,cavity ";
    const RunResult result = runLightwarpToFile(
        render + "--matched --compensate-luminance --out " + (dir / "c.png").string() +
            " --aov unwarped.color=" + (dir / "unwarped.exr").string() + " --aov cavity.color=" + (dir / "cavity.exr").string() +
            " --aov cavity_tonemap.color=" + (dir / "panel.exr").string() + " --report " + (dir / "report.json").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json cavity =
        nlohmann::json::parse(readText(dir / "report.json")).at("matched").at("techniques").at("cavity");
    ASSERT_TRUE(cavity.at("reached").get<bool>()) << cavity;
    const auto [gain, luminance] =
        contrastAndLuminanceRatios(loadImageRGBA32F(dir / "cavity.exr"), loadImageRGBA32F(dir / "unwarped.exr"));
    EXPECT_NEAR(gain, 1.2, 0.005 * 1.2) << cavity;
    EXPECT_NEAR(cavity.at("luminance_ratio").get<double>(), luminance, 1e-4);
    const double offset = cavity.at("compensation_ev").get<double>();
    EXPECT_NEAR(offset, -std::log2(cavity.at("luminance_ratio").get<double>()), 1e-12);
    EXPECT_LT(offset, 0.0) << "the cavity brightens";
    char strength[32], ev[32];
    std::snprintf(strength, sizeof strength, "%.17g", cavity.at("strength").get<double>());
    std::snprintf(ev, sizeof ev, "%.17g", offset);
    const RunResult fixed = runLightwarpToFile(
        render + "--set cavity.ridge=" + strength + " --set cavity.valley=" + strength + " --set cavity_tonemap.exposure=" + ev +
            " --out " + (dir / "fixed.png").string() + " --aov cavity_tonemap.color=" + (dir / "fixed_panel.exr").string(),
        dir / "log.txt");
    ASSERT_EQ(fixed.exitCode, 0) << fixed.output;
    EXPECT_EQ(loadImageRGBA32F(dir / "panel.exr").texels, loadImageRGBA32F(dir / "fixed_panel.exr").texels);
    const RunResult plain =
        runLightwarpToFile(render + "--set cavity.ridge=" + strength + " --set cavity.valley=" + strength + " --out " +
                               (dir / "plain.png").string() + " --aov cavity_tonemap.color=" + (dir / "plain_panel.exr").string(),
                           dir / "log.txt");
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_NE(loadImageRGBA32F(dir / "panel.exr").texels, loadImageRGBA32F(dir / "plain_panel.exr").texels)
        << "the offset shows in the panel";
    expectOneLineError(runLightwarp(render + "--compensate-luminance --out " + (dir / "x.png").string()),
                       "--compensate-luminance needs --matched or an auto strength");
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// The lit_sphere technique shows its sphere file as it is: a constant-colour picture at
// enhancement 0 (sigma = 1) comes out over the model as that colour, sRGB-encoded (EV 0,
// clamped), and is not measured; an unusable file is one line naming it, before any output.
TEST(Cli, LitSpherePanelShowsTheSphereFileAsItIs) {
    const fs::path dir = test::makeTempDir("lightwarp-lit-sphere");
    const uint32_t width = 96, height = 72;
    const glm::vec3 colour(0.2f, 0.5f, 0.8f);
    std::vector<float> sphere;
    for (int i = 0; i < 8 * 8; ++i) sphere.insert(sphere.end(), {colour.r, colour.g, colour.b, 1.0f});
    writeImage(dir / "sphere.exr", 8, 8, 4, sphere, ImageEncoding::Float32);
    const std::string render =
        "render --validation --frames 1 --width 96 --height 72 --model bumpy --techniques unwarped,lit_sphere "
        "--set lit_sphere.lit_spheres=convex --set lit_sphere.enhancement=0 ";
    const RunResult result = runLightwarpToFile(
        render + "--set lit_sphere.convex_sphere=" + (dir / "sphere.exr").string() + " --out " + (dir / "panels.png").string() +
            " --report " + (dir / "report.json").string() + " --aov unwarped.color=" + (dir / "unwarped.exr").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_FALSE(nlohmann::json::parse(readText(dir / "report.json")).at("compare").contains("lit_sphere"));
    const ImageRGBA32F unwarped = loadImageRGBA32F(dir / "unwarped.exr");
    const ImageRGBA32F panels = loadImageRGBA32F(dir / "panels.png");  // decoded to linear
    ASSERT_EQ(panels.width, 2 * width);
    const auto srgb8 = [](float linear) {
        const double encoded = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(double(linear), 1.0 / 2.4) - 0.055;
        return std::lround(255.0 * encoded);
    };
    size_t checked = 0;
    for (uint32_t y = 20; y < height; ++y)  // below the label
        for (uint32_t x = 0; x < width; ++x) {
            const size_t i = size_t(y) * width + x;
            if (!(unwarped.texels[i * 4 + 3] > 0.5f)) continue;
            const float* texel = &panels.texels[(size_t(y) * panels.width + width + x) * 4];
            for (int c = 0; c < 3; ++c)
                ASSERT_LE(std::abs(srgb8(texel[c]) - srgb8(colour[c])), 1) << "pixel " << x << "," << y << " channel " << c;
            ++checked;
        }
    EXPECT_GT(checked, 500u);
    expectOneLineError(runLightwarp(render + "--set lit_sphere.convex_sphere=" + (dir / "missing.png").string() + " --out " +
                                    (dir / "x.png").string()),
                       (dir / "missing.png").string());
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// An auto strength reaches the target gain, measured here by the definition on the linear images
// written, and is the strength the frames used: the same render at the reported strength is the
// same image. The cavity brightens more than it darkens, so at its strength for the target the
// mean luminance rises past 5 %: it stops at the strongest setting within 5 %, and says so.
TEST(Cli, AutoStrengthReachesTheTargetContrastWithinTheLuminanceBound) {
    const fs::path dir = test::makeTempDir("lightwarp-matched");
    // At 200x150 the bumps span enough pixels for the warp's gain to rise with its strength (at
    // 96x72 it falls: the bumps are finer than the analysis scale).
    const std::string common =
        "render --validation --frames 2 --width 200 --height 150 --model bumpy --techniques unwarped,warped,cavity" +
        std::string(" --out ") + (dir / "c.png").string() + " --aov unwarped.color=" + (dir / "unwarped.exr").string() +
        " --aov color=" + (dir / "warped.exr").string() + " --aov cavity.color=" + (dir / "cavity.exr").string();
    const double target = 1.3;
    RunResult result = runLightwarpToFile(common + " --matched --target-contrast 1.3 --report " + (dir / "report.json").string(),
                                          dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json matched = nlohmann::json::parse(readText(dir / "report.json")).at("matched");
    EXPECT_EQ(matched.at("target_contrast").get<double>(), target);
    const ImageRGBA32F unwarped = loadImageRGBA32F(dir / "unwarped.exr");
    const auto [warpedGain, warpedLuminance] = contrastAndLuminanceRatios(loadImageRGBA32F(dir / "warped.exr"), unwarped);
    const nlohmann::json& warped = matched.at("techniques").at("warped");
    EXPECT_TRUE(warped.at("reached").get<bool>()) << matched;
    EXPECT_NEAR(warpedGain, target, 0.005 * target) << matched;
    EXPECT_NEAR(warped.at("contrast_ratio").get<double>(), warpedGain, 1e-6);
    EXPECT_LE(std::abs(warpedLuminance - 1), 0.05);
    EXPECT_GT(warped.at("strength").get<double>(), 0.0);

    const nlohmann::json& cavity = matched.at("techniques").at("cavity");
    const auto [cavityGain, cavityLuminance] = contrastAndLuminanceRatios(loadImageRGBA32F(dir / "cavity.exr"), unwarped);
    EXPECT_FALSE(cavity.at("reached").get<bool>()) << matched;
    EXPECT_LT(cavityGain, target);
    EXPECT_GT(cavityGain, 1.0);
    EXPECT_LE(cavityLuminance, 1.05);
    EXPECT_GT(cavityLuminance, 1.05 - 0.005) << "the strongest cavity within 5 %, to the search's 0.005";
    EXPECT_NEAR(cavity.at("luminance_ratio").get<double>(), cavityLuminance, 1e-6);
    EXPECT_NE(result.output.find("target not reached"), std::string::npos) << result.output;

    // The frames used the strength reported.
    const ImageRGBA32F chosen = loadImageRGBA32F(dir / "warped.exr");
    char strength[64];
    std::snprintf(strength, sizeof strength, "%.17g", warped.at("strength").get<double>());
    result = runLightwarpToFile(common + " --set lighting.strength=" + strength, dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_EQ(loadImageRGBA32F(dir / "warped.exr").texels, chosen.texels);
}

TEST(Cli, AutoStrengthOptionsRejectBadInput) {
    const fs::path dir = test::makeTempDir("lightwarp-matched-errors");
    const std::string render = "render --frames 1 --width 32 --height 24 --out " + (dir / "x.png").string() + " ";
    expectOneLineError(runLightwarp(render + "--compare --matched --target-contrast 0.9"), "--target-contrast");
    expectOneLineError(runLightwarp(render + "--compare --matched --target-contrast x"), "--target-contrast");
    expectOneLineError(runLightwarp(render + "--matched"), "--matched needs --compare or --techniques");
    expectOneLineError(runLightwarp(render + "--set cavity.ridge=auto"), "no node named 'cavity'");
    expectOneLineError(runLightwarp(render + "--set lighting.exponent=auto"), "exponent");
    expectOneLineError(runLightwarp(render + "--techniques warped,lit"), "unknown technique 'lit'");
    expectOneLineError(runLightwarp(render + "--techniques warped,warped"), "given twice");
    expectOneLineError(runLightwarp("profile --sweep passes --out " + (dir / "p").string() + " --set lighting.strength=auto"),
                       "does not choose auto strengths");
    EXPECT_FALSE(fs::exists(dir / "x.png"));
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
    const std::regex reference(R"re((?:src|href)="([^"]+)")re");
    std::set<std::string> named;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), reference); it != std::sregex_iterator(); ++it)
        named.insert((*it)[1].str());
    for (const std::string& file : named) EXPECT_TRUE(fs::exists(out / file)) << file;
    EXPECT_EQ(named.size(), 4u * 4) << "per look of the model that loaded: the default 3 techniques' pictures, the side by side";
    for (const char* technique : {"unwarped", "warped", "curvature"})
        EXPECT_EQ(loadImageRGBA32F(out / (std::string("tiny_glossy_") + technique + ".png")).width, 64u) << technique;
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
    oneLine("gallery --models torus --up sphere=z --out " + (dir / "site").string(), "--up sphere=z");
    oneLine("gallery --models torus --up torus=x --out " + (dir / "site").string(), "--up torus=x");
    oneLine("gallery --models torus --techniques warped,shiny --out " + (dir / "site").string(), "'shiny'");
    oneLine("gallery --models torus --techniques unwarped --out " + (dir / "site").string(), "--techniques unwarped");
    oneLine("gallery --models torus --looks lambert,matte --out " + (dir / "site").string(), "unknown look 'matte'");
    oneLine("gallery --models torus --looks toon,toon --out " + (dir / "site").string(), "look 'toon' given twice");
    oneLine("gallery --models torus --looks lit_sphere --lit-sphere " + (dir / "none.png").string() + " --out " +
                (dir / "site").string(),
            (dir / "none.png").string());
    EXPECT_FALSE(fs::exists(dir / "site"));
}

// --looks picks the rows' looks, in order; lit_sphere reads --lit-sphere's picture.
TEST(Cli, GalleryLooksAreTheRowsNamed) {
    const fs::path dir = test::makeTempDir("lightwarp-gallery-looks");
    std::vector<float> sphere;
    for (int i = 0; i < 4 * 4; ++i) sphere.insert(sphere.end(), {0.6f, 0.3f, 0.1f, 1.0f});
    writeImage(dir / "sphere.exr", 4, 4, 4, sphere, ImageEncoding::Float32);
    const RunResult result = runLightwarpToFile(
        "gallery --validation --models torus --width 64 --height 48 --techniques warped --looks lit_sphere,lambert "
        "--lit-sphere " +
            (dir / "sphere.exr").string() + " --out " + (dir / "site").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    EXPECT_NE(result.output.find("1 models x 2 looks x 2 techniques"), std::string::npos) << result.output;
    for (const char* file : {"torus_lit_sphere.png", "torus_lit_sphere_warped.png", "torus_lambert_unwarped.png"})
        EXPECT_TRUE(fs::exists(dir / "site" / file)) << file;
    EXPECT_FALSE(fs::exists(dir / "site" / "torus_glossy.png"));
    const std::string page = readText(dir / "site" / "index.html");
    EXPECT_LT(page.find("lit sphere (MatCap)"), page.find("Lambert, delta lights")) << "the rows in the order given";
    // A constant sphere gives the unwarped lit sphere its colour times the albedo everywhere on the
    // model: one colour, so every covered pixel of the unwarped picture has the same hue.
    const ImageRGBA32F unwarped = loadImageRGBA32F(dir / "site" / "torus_lit_sphere_unwarped.png");
    size_t warm = 0;
    for (size_t i = 0; i < size_t(unwarped.width) * unwarped.height; ++i)
        warm +=
            unwarped.texels[i * 4] > 1.5f * unwarped.texels[i * 4 + 1] && unwarped.texels[i * 4 + 1] > unwarped.texels[i * 4 + 2];
    EXPECT_GT(warm, 200u) << "the sphere's orange over the torus";
}

// --up MODEL=z turns that model only (lw::turnZUpToYUp: the torus, lying in the xy plane, is
// seen edge-on), a bare --up z every model; the pictures of the others stay the same.
TEST(Cli, GalleryTurnsTheModelsItsUpOptionNames) {
    const fs::path dir = test::makeTempDir("lightwarp-gallery-up");
    const auto gallery = [&](const std::string& up, const std::string& site) {
        const RunResult result =
            runLightwarpToFile("gallery --validation --width 64 --height 48 --models torus --models sphere " + up + " --out " +
                                   (dir / site).string(),
                               dir / "log.txt");
        EXPECT_EQ(result.exitCode, 0) << result.output;
        return std::pair{loadImageRGBA32F(dir / site / "torus_lambert.png"), loadImageRGBA32F(dir / site / "sphere_lambert.png")};
    };
    const auto difference = [](const ImageRGBA32F& a, const ImageRGBA32F& b) {
        double sum = 0.0;
        for (size_t i = 0; i < a.texels.size(); ++i) sum += std::abs(a.texels[i] - b.texels[i]);
        return sum / double(a.texels.size());
    };
    const auto [torus, sphere] = gallery("", "plain");
    const auto [turnedTorus, sameSphere] = gallery("--up torus=z", "named");
    const auto [allTorus, turnedSphere] = gallery("--up z", "all");
    EXPECT_GT(difference(torus, turnedTorus), 0.02) << "the named model was not turned";
    EXPECT_EQ(difference(sphere, sameSphere), 0.0) << "a model not named was turned";
    EXPECT_EQ(difference(turnedTorus, allTorus), 0.0);
    EXPECT_GT(difference(sphere, turnedSphere), 0.0) << "--up z leaves a model as it was";
}

// Every command and its main options exit 0 with their output in a file, not a terminal or a
// pipe, under validation (gated: no message): an object destroyed after the device makes the
// Vulkan loader abort at exit (134), and the DOT text was cut at 8 KiB.
TEST(Cli, EveryCommandExitsCleanlyWithItsOutputInAFile) {
    const fs::path dir = test::makeTempDir("cli_exit");
    const RunResult dot = runLightwarpToFile("graph --dot --validation", dir / "dot.txt");
    EXPECT_EQ(dot.exitCode, 0) << dot.output.substr(dot.output.size() > 300 ? dot.output.size() - 300 : 0);
    EXPECT_GT(dot.output.size(), 8192u) << "the whole graph, not the first buffer";
    EXPECT_NE(dot.output.find("shape/blend"), std::string::npos);
    EXPECT_EQ(dot.output.rfind('}'), dot.output.find_last_not_of("\n"));
    const std::string graphFile = (dir / "graph.json").string();
    const std::string small = " --validation --width 32 --height 24";
    const std::string profile = "profile --frames 1 --warmup 0" + small + " --out " + (dir / "profile").string();
    const std::vector<std::string> commands = {
        "--help",
        "info --validation",
        "graph --nodes",
        "graph --json",
        "graph --save " + graphFile + " --set lighting.strength=2",
        "render --frames 1" + small + " --model torus --camera ortho --out " + (dir / "a.jpg").string(),
        "render --frames 2" + small + " --model bumpy --graph " + graphFile +
            " --eye 0,1,3 --target 0,0,0 --fov 40 --set shape.scale=3 --out " + (dir / "b.exr").string() + " --report " +
            (dir / "b.json").string() + " --aov depth=" + (dir / "depth.exr").string(),
        "render --frames 1" + small + " --compare --model cylinder --out " + (dir / "c.png").string(),
        profile + " --sweep passes --range 0:2:2",
        profile + " --sweep scale --range 1:2:x2",
        profile + " --sweep env_samples --range 1:2:x2",
        profile + " --sweep resolution --range 0.001:0.002:x2",
    };  // soak: ShortSoakKeepsMemoryFlatAndTheImageIdentical
    for (const std::string& command : commands) {
        const RunResult result = runLightwarpToFile(command, dir / "out.txt");
        EXPECT_EQ(result.exitCode, 0) << command << ": " << result.output;
    }
    for (const char* command : {"info", "graph", "render", "profile", "gallery", "soak"}) {
        const RunResult help = runLightwarpToFile(std::string(command) + " --help", dir / "out.txt");
        EXPECT_EQ(help.exitCode, 0) << command << ": " << help.output;
        EXPECT_NE(help.output.find("usage: lightwarp " + std::string(command)), std::string::npos) << help.output;
    }
    for (const char* file : {"a.jpg", "b.exr", "depth.exr", "c.png"}) EXPECT_GT(loadImageRGBA32F(dir / file).width, 0u) << file;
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
    expectOneLineError(runLightwarp("render --up x --out " + out), "--up");
    expectOneLineError(runLightwarp("render --out " + (dir / "image.bmp").string()), "image.bmp");
    expectOneLineError(runLightwarp("render --validation --device NoSuchGpu --out " + out), "NoSuchGpu");
    expectOneLineError(
        runLightwarp("render --validation --model sphere --frames 1 --width 32 --height 32 --out /proc/forbidden/x.png"),
        "/proc/forbidden/x.png");
    expectOneLineError(runLightwarp("profile --sweep nothing --out " + dir.string()), "--sweep");
    expectOneLineError(runLightwarp("render --bogus"), "--bogus");
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(dir / "image.bmp"));
}

TEST(Cli, HostileMeshFilesAreOneLineAndLeaveNoOutput) {
    const fs::path dir = test::makeTempDir("lightwarp-bad-mesh");
    const std::string out = (dir / "never.png").string();
    const fs::path regressions = test::sourceDir() / "fuzz" / "regressions";
    for (const char* input : {"mesh_ply/vertex-count-lies.ply", "mesh_ply/unknown-format.ply", "mesh_ply/truncated-binary.ply",
                              "mesh_obj/zero-index.obj", "mesh_obj/mtllib-outside-folder.obj", "mesh_stl/count-lies.stl",
                              "mesh_stl/nan-vertex.stl", "mesh_stl/empty.stl"}) {
        const std::string file = (regressions / input).string();
        expectOneLineError(runLightwarp("render --validation --frames 1 --model " + file + " --out " + out), file + ": ");
    }
    EXPECT_FALSE(fs::exists(out));
}

// A folder of scans in every format: each renders, pictures of a shared stem apart.
TEST(Cli, GalleryRendersAFolderOfMixedMeshFormats) {
    const fs::path models = test::makeTempDir("lightwarp-gallery-scans");
    const fs::path out = test::makeTempDir("lightwarp-gallery") / "site";
    const char* positions = "1 1 1\n-1 -1 1\n-1 1 -1\n1 -1 -1\n";
    std::ofstream(models / "tetra.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                           "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                                           "end_header\n"
                                        << positions << "3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n";
    std::ofstream(models / "tetra.obj") << "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    std::ofstream stl(models / "other.STL");
    stl << "solid t\n";
    for (const char* facet : {"1 1 1\nvertex -1 -1 1\nvertex -1 1 -1", "1 1 1\nvertex 1 -1 -1\nvertex -1 -1 1",
                              "1 1 1\nvertex -1 1 -1\nvertex 1 -1 -1", "-1 -1 1\nvertex 1 -1 -1\nvertex -1 1 -1"})
        stl << "facet normal 0 0 0\nouter loop\nvertex " << facet << "\nendloop\nendfacet\n";
    stl << "endsolid t\n";
    stl.close();
    const RunResult result =
        runLightwarpToFile("gallery --validation --width 64 --height 48 --models " + models.string() + " --out " + out.string(),
                           out.parent_path() / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    for (const char* picture : {"tetra-ply_lambert.png", "tetra-obj_lambert.png", "other_lambert.png"})
        EXPECT_GT(contrast(loadImageRGBA32F(out / picture)), 0.01) << picture;
}

// ---- Interruption: a process started as a script's job, a signal once it renders ----

// Starts the program with stdout and stderr in `log`.
// `environment`: "NAME=value" entries added to this process's environment.
pid_t spawnLightwarp(const std::vector<std::string>& arguments, const fs::path& log,
                     const std::vector<std::string>& environment = {}) {
    std::vector<std::string> words{LIGHTWARP_CLI};
    words.insert(words.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (std::string& word : words) argv.push_back(word.data());
    argv.push_back(nullptr);
    std::vector<std::string> variables(environment);
    std::vector<char*> envp;
    for (char** variable = environ; *variable; ++variable) envp.push_back(*variable);
    for (std::string& variable : variables) envp.push_back(variable.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = -1;
    const int error = posix_spawn(&pid, LIGHTWARP_CLI, &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    return error == 0 ? pid : -1;
}

// The wait status once the process ends, or nothing (and it is killed) after `limit`.
std::optional<int> waitForExit(pid_t pid, std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
        if (waitpid(pid, &status, WNOHANG) == pid) return status;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return std::nullopt;
}

// Until `signal` is no longer pending for the process (its handler has started), or 5 s.
void waitUntilDelivered(pid_t pid, int signal) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
        std::ifstream status("/proc/" + std::to_string(pid) + "/status");
        bool pending = false;
        for (std::string line; std::getline(status, line);)
            if (line.rfind("SigPnd:", 0) == 0 || line.rfind("ShdPnd:", 0) == 0)
                pending = pending || ((std::stoull(line.substr(7), nullptr, 16) >> (signal - 1)) & 1);
        if (!pending) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

struct Interruption {
    std::optional<int> status;  // none: still running a minute after the signal (killed)
    double seconds = 0;         // from the first signal to the end of the process
    std::string output;
};

// Runs `arguments` until `started` appears in its output (it is rendering), then sends
// `signals` back to back and times the exit.
Interruption interrupt(const std::vector<std::string>& arguments, const std::string& started, const std::vector<int>& signals,
                       const fs::path& log) {
    Interruption result;
    const pid_t pid = spawnLightwarp(arguments, log);
    if (pid < 0) {
        result.output = "posix_spawn failed";
        return result;
    }
    const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    int status = 0;
    while (readText(log).find(started) == std::string::npos) {
        if (waitpid(pid, &status, WNOHANG) == pid || std::chrono::steady_clock::now() > giveUp) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            result.output = "never started rendering:\n" + readText(log);
            return result;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto sent = std::chrono::steady_clock::now();
    for (size_t i = 0; i < signals.size(); ++i) {
        // Two equal signals pending at once are one: the second waits for the first's delivery.
        if (i > 0 && signals[i] == signals[i - 1]) waitUntilDelivered(pid, signals[i - 1]);
        kill(pid, signals[i]);
    }
    result.status = waitForExit(pid, std::chrono::seconds(60));
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    result.output = readText(log);
    EXPECT_EQ(result.output.find(kValidationMessage), std::string::npos) << result.output;
    return result;
}

// Files of `dir` other than the log: a temporary left behind starts with '.'.
std::vector<std::string> namesIn(const fs::path& dir) {
    std::vector<std::string> names;
    for (const fs::path& file : filesIn(dir))
        if (file.filename() != "log.txt") names.push_back(file.filename().string());
    return names;
}

// Seconds of a whole one-frame render here and now (start, device, shaders, one frame, exit).
double oneFrameRenderSeconds() {
    const fs::path dir = test::makeTempDir("lightwarp-one-frame");
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = spawnLightwarp({"render", "--validation", "--frames", "1", "--width", "48", "--height", "32", "--model",
                                      "sphere", "--out", (dir / "image.png").string()},
                                     dir / "log.txt");
    const std::optional<int> status = pid < 0 ? std::nullopt : waitForExit(pid, std::chrono::seconds(60));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << readText(dir / "log.txt");
    std::printf("[ latency  ] a one-frame render takes %.3f s here\n", seconds);
    return seconds;
}

// A signalled program stops within 1 s, or on a machine slow enough that a whole one-frame render
// takes longer, within that render's time: stopping finishes at most the frame in flight and
// writes what is done, so it never needs a whole run, and a program that ignores the signal runs
// for hours and fails either way. The baseline is measured again when a stop took longer than the
// last one: the machine's load then is what the stop met.
void expectPromptStop(double seconds, const std::string& output) {
    static double baseline = oneFrameRenderSeconds();
    if (seconds >= std::max(1.0, baseline)) baseline = oneFrameRenderSeconds();
    EXPECT_LT(seconds, std::max(1.0, baseline)) << output;
}

TEST(Cli, RenderStopsOnASignalWithTheReportOfTheFramesDoneAndNoImage) {
    for (int signal : {SIGINT, SIGTERM}) {
        SCOPED_TRACE(signal == SIGINT ? "SIGINT" : "SIGTERM");
        const fs::path dir = test::makeTempDir("lightwarp-interrupt-render");
        const Interruption run =
            interrupt({"render", "--validation", "--frames", "1000000", "--width", "48", "--height", "32", "--model", "sphere",
                       "--out", (dir / "image.png").string(), "--report", (dir / "report.json").string()},
                      "lightwarp: rendered", {signal}, dir / "log.txt");
        ASSERT_TRUE(run.status) << run.output;
        ASSERT_TRUE(WIFEXITED(*run.status)) << run.output;
        EXPECT_EQ(WEXITSTATUS(*run.status), 128 + signal) << run.output;
        expectPromptStop(run.seconds, run.output);
        std::printf("[ latency  ] render stopped %.3f s after %s\n", run.seconds, signal == SIGINT ? "SIGINT" : "SIGTERM");
        EXPECT_NE(run.output.find("interrupted by"), std::string::npos) << run.output;
        EXPECT_EQ(namesIn(dir), std::vector<std::string>{"report.json"}) << "no image, no temporary";
        const nlohmann::json report = nlohmann::json::parse(readText(dir / "report.json"));
        EXPECT_EQ(report.at("interrupted"), true);
        EXPECT_GE(report.at("frame_count").get<int>(), 1);
        EXPECT_LT(report.at("frame_count").get<int>(), 1000000);
        EXPECT_TRUE(report.at("passes").contains("gbuffer"));
    }
}

TEST(Cli, ProfileStopsOnASignalWithTheReportsOfThePointsMeasured) {
    const fs::path dir = test::makeTempDir("lightwarp-interrupt-profile");
    const fs::path out = dir / "profile";
    const Interruption run = interrupt({"profile", "--validation", "--sweep", "lights", "--range", "1:64:1", "--frames", "3",
                                        "--warmup", "1", "--width", "32", "--height", "24", "--out", out.string()},
                                       "[4/", {SIGTERM}, dir / "log.txt");
    ASSERT_TRUE(run.status) << run.output;
    ASSERT_TRUE(WIFEXITED(*run.status)) << run.output;
    EXPECT_EQ(WEXITSTATUS(*run.status), 128 + SIGTERM) << run.output;
    expectPromptStop(run.seconds, run.output);
    std::printf("[ latency  ] profile stopped %.3f s after SIGTERM\n", run.seconds);
    EXPECT_EQ(namesIn(out), (std::vector<std::string>{"report.csv", "report.json"})) << "no plots of a partial sweep";
    const nlohmann::json report = nlohmann::json::parse(readText(out / "report.json"));
    EXPECT_EQ(report.at("interrupted"), true);
    size_t points = 0;
    for (const auto& series : report.at("series")) points += series.at("points").size();
    EXPECT_GE(points, 2u) << "the copy floor, the default graph and two points were measured before the signal";
    EXPECT_LT(points, 128u);
    // One CSV row per point and pass, every row complete.
    std::istringstream csv(readText(out / "report.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "series,value,pass,median_ms,mean_ms,min_ms,max_ms");
    size_t rows = 0;
    while (std::getline(csv, line)) {
        EXPECT_EQ(std::count(line.begin(), line.end(), ','), 6) << line;
        ++rows;
    }
    EXPECT_GE(rows, points);
}

TEST(Cli, GalleryStopsOnASignalWithAnIndexOfThePicturesWritten) {
    const fs::path dir = test::makeTempDir("lightwarp-interrupt-gallery");
    const fs::path out = dir / "site";
    std::vector<std::string> arguments{"gallery", "--validation", "--width", "32", "--height", "24", "--out", out.string()};
    for (int i = 0; i < 20; ++i)
        for (const char* model : {"sphere", "torus", "bumpy", "cylinder"}) arguments.insert(arguments.end(), {"--models", model});
    const Interruption run = interrupt(arguments, "sphere: lambert", {SIGINT}, dir / "log.txt");
    ASSERT_TRUE(run.status) << run.output;
    ASSERT_TRUE(WIFEXITED(*run.status)) << run.output;
    EXPECT_EQ(WEXITSTATUS(*run.status), 128 + SIGINT) << run.output;
    expectPromptStop(run.seconds, run.output);
    std::printf("[ latency  ] gallery stopped %.3f s after SIGINT\n", run.seconds);
    const std::string html = readText(out / "index.html");
    EXPECT_NE(html.find("Interrupted"), std::string::npos);
    EXPECT_NE(html.find("</html>"), std::string::npos) << "a complete page";
    // Every picture on disk is complete and on the page, and every picture on the page exists.
    std::set<std::string> listed;
    const std::regex reference(R"re((?:src|href)="([^"]+)")re");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), reference); it != std::sregex_iterator(); ++it)
        listed.insert((*it)[1].str());
    EXPECT_GE(listed.size(), 4u * 4)
        << "the first model's four looks (3 techniques, the side by side) were done before the signal";
    std::set<std::string> written;
    for (const std::string& name : namesIn(out))
        if (name != "index.html") written.insert(name);
    EXPECT_EQ(written, listed) << "no picture the page does not show, no temporary";
    // <model>_<look>.png is the side by side of the 3 techniques, <model>_<look>_<technique>.png one.
    for (const std::string& name : written)
        EXPECT_EQ(loadImageRGBA32F(out / name).width, std::count(name.begin(), name.end(), '_') == 2 ? 32u : 3u * 32) << name;
}

// Before the frame loop (here: building the graph, whose first shader takes seconds to compile)
// there is nothing to keep: a signal ends the program at once, by its default action, and leaves
// no file.
TEST(Cli, ASignalWhileShadersCompileEndsTheProgramAtOnce) {
    const fs::path dir = test::makeTempDir("lightwarp-interrupt-compile");
    const fs::path shaders = dir / "shaders", cache = dir / "cache", out = dir / "out";
    for (const fs::path& folder : {shaders, cache, out}) fs::create_directories(folder);
    // gbuffer.vert with 150,000 functions nobody calls, still under kMaxShaderSourceBytes.
    std::string source = readText(test::sourceDir() / "shaders" / "gbuffer.vert");
    std::string unused;
    for (int i = 0; i < 150000; ++i) unused += "float unused" + std::to_string(i) + "(float x) { return x * 2.0 + 1.0; }\n";
    const size_t afterVersion = source.find('\n', source.find("#version")) + 1;
    source.insert(afterVersion, unused);
    ASSERT_LT(source.size(), kMaxShaderSourceBytes);
    std::ofstream(shaders / "gbuffer.vert") << source;
    const pid_t pid =
        spawnLightwarp({"render", "--validation", "--frames", "1000000", "--width", "48", "--height", "32", "--model", "sphere",
                        "--out", (out / "image.png").string()},
                       dir / "log.txt",
                       {"LIGHTWARP_SHADER_CACHE=" + cache.string(),
                        "LIGHTWARP_SHADER_PATH=" + shaders.string() + ":" + (test::sourceDir() / "shaders").string()});
    ASSERT_GT(pid, 0);
    // The first shader in the cache is the procedural sky's, made with the device; the handlers
    // come next, then the graph with the large shader. A signal before the handlers would end
    // the program by default and prove nothing: it goes well after them, well before the frames.
    const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (filesIn(cache).empty() && std::chrono::steady_clock::now() < giveUp)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_FALSE(filesIn(cache).empty()) << readText(dir / "log.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(filesIn(cache).size(), 1u) << "the large shader still compiles";
    const auto sent = std::chrono::steady_clock::now();
    kill(pid, SIGTERM);
    const std::optional<int> status = waitForExit(pid, std::chrono::seconds(60));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    std::printf("[ latency  ] render stopped %.3f s after SIGTERM while compiling\n", seconds);
    ASSERT_TRUE(status);
    EXPECT_TRUE(WIFSIGNALED(*status) && WTERMSIG(*status) == SIGTERM) << "ended by the signal: " << readText(dir / "log.txt");
    expectPromptStop(seconds, readText(dir / "log.txt"));
    EXPECT_TRUE(filesIn(out).empty()) << "no image, no temporary";
}

TEST(Cli, ASecondSignalEndsTheProgramAtOnce) {
    for (const auto& [first, second] : {std::pair{SIGINT, SIGINT}, std::pair{SIGTERM, SIGINT}}) {
        SCOPED_TRACE(first == SIGINT ? "SIGINT, SIGINT" : "SIGTERM, SIGINT");
        const fs::path dir = test::makeTempDir("lightwarp-interrupt-twice");
        const Interruption run =
            interrupt({"render", "--validation", "--frames", "1000000", "--width", "48", "--height", "32", "--model", "sphere",
                       "--out", (dir / "image.png").string(), "--report", (dir / "report.json").string()},
                      "lightwarp: rendered", {first, second}, dir / "log.txt");
        ASSERT_TRUE(run.status) << run.output;
        // Two different signals pending together are delivered lowest number first: the
        // handler runs for one, and the other ends the process.
        EXPECT_TRUE(WIFSIGNALED(*run.status) && (WTERMSIG(*run.status) == first || WTERMSIG(*run.status) == second))
            << "killed by the second signal: " << run.output;
        expectPromptStop(run.seconds, run.output);
        EXPECT_FALSE(fs::exists(dir / "image.png"));
        if (fs::exists(dir / "report.json")) {
            EXPECT_NO_THROW(nlohmann::json::parse(readText(dir / "report.json")));
        }
    }
}

// Each of these would render for hours; the check comes first, with one line naming the path.
TEST(Cli, UnwritableOutputsAreFoundBeforeRendering) {
    const fs::path dir = test::makeTempDir("lightwarp-unwritable");
    fs::create_directories(dir / "folder.png");
    const std::string render = "render --validation --frames 100000000 --width 32 --height 32 --model sphere ";
    const std::string image = (dir / "image.png").string();
    struct Case {
        std::string arguments, mentions;
    };
    std::vector<Case> cases = {
        {render + "--out " + (dir / "missing" / "x.png").string(), (dir / "missing").string()},
        {render + "--out " + (dir / "folder.png").string(), "is a folder"},
        {render + "--out /proc/lightwarp-test.png", "/proc/lightwarp-test.png"},  // read-only, even for root
        {render + "--out " + image + " --report " + (dir / "missing" / "r.json").string(), "--report"},
        {render + "--out " + image + " --aov normal=" + (dir / "missing" / "n.exr").string(), "--aov"},
        {"profile --validation --sweep lights --frames 100000000 --out /proc/lightwarp-test", "/proc/lightwarp-test"},
        {"gallery --validation --frames 100000000 --models sphere --out /proc/lightwarp-test", "/proc/lightwarp-test"},
    };
    if (geteuid() != 0) {  // permissions bind everyone but root
        fs::create_directories(dir / "read-only");
        fs::permissions(dir / "read-only", fs::perms::owner_read | fs::perms::owner_exec);
        cases.push_back({render + "--out " + (dir / "read-only" / "x.png").string(), "read-only"});
    }
    for (const Case& c : cases) {
        SCOPED_TRACE(c.arguments);
        expectOneLineError(runLightwarpToFile(c.arguments, dir / "log.txt", "timeout 60 "), c.mentions);
    }
    EXPECT_EQ(namesIn(dir), (std::vector<std::string>{"folder.png"})) << "nothing written, no probe left";
}

TEST(Cli, AResolutionOverTheDeviceLimitsNamesTheLimit) {
    const fs::path dir = test::makeTempDir("lightwarp-too-large");
    const std::string out = (dir / "x.png").string();
    const RunResult side = runLightwarp("render --validation --width 100000 --height 32 --model sphere --out " + out);
    expectOneLineError(side, "100000x32");
    EXPECT_NE(side.output.find("maxImageDimension2D"), std::string::npos) << side.output;
    // Within the largest side, but over lavapipe's largest image and largest allocation: `render`
    // renders such a still in tiles (docs/tiling.md), `gallery` is refused before anything that
    // size is allocated (another device has other limits).
    if (runLightwarp("info").output.find("chosen: llvmpipe") == std::string::npos)
        GTEST_SKIP() << "the memory cases assume lavapipe's limits (maxResourceSize 4 GiB, maxMemoryAllocationSize 2 GiB)";
    const std::string gallery = "gallery --validation --models sphere --frames 1 --out " + (dir / "gallery").string();
    const RunResult resource = runLightwarp(gallery + " --width 16384 --height 16384");
    expectOneLineError(resource, "16384x16384");
    EXPECT_NE(resource.output.find("maxResourceSize"), std::string::npos) << resource.output;
    const RunResult memory = runLightwarp(gallery + " --width 16384 --height 12000");
    expectOneLineError(memory, "16384x12000");
    EXPECT_NE(memory.output.find("MiB of device memory in one allocation, over the device's maxMemoryAllocationSize"),
              std::string::npos)
        << memory.output;
    // What render cannot tile is refused before rendering, naming why it would be tiled.
    const RunResult report = runLightwarp("render --validation --width 16384 --height 12000 --model sphere --report " +
                                          (dir / "report.json").string() + " --out " + out);
    expectOneLineError(report, "16384x12000 does not fit the device untiled");
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(dir / "report.json"));
    EXPECT_TRUE(!fs::exists(dir / "gallery") || fs::is_empty(dir / "gallery"));
}

// The engine's VkResult check reports an injected result once (LIGHTWARP_INJECT_VK_RESULT);
// the program must end with one line naming the result and where it happened, no image.
TEST(Cli, ALostDeviceOrExhaustedMemoryNamesWhatWasRunning) {
    const fs::path dir = test::makeTempDir("lightwarp-injected");
    const std::string out = (dir / "x.png").string();
    const std::string render = "render --validation --frames 5 --width 32 --height 24 --model sphere --out " + out;
    auto injected = [&](const std::string& injection) {
        return runLightwarpToFile(render, dir / "log.txt", "env 'LIGHTWARP_INJECT_VK_RESULT=" + injection + "' ");
    };
    const RunResult lost = injected("vkQueueSubmit2:VK_ERROR_DEVICE_LOST:2");
    expectOneLineError(lost, "VK_ERROR_DEVICE_LOST");
    EXPECT_NE(lost.output.find("frame 2 (one submission: gbuffer, "), std::string::npos) << lost.output;
    const RunResult waiting = injected("waiting for the frame:VK_ERROR_DEVICE_LOST:0");
    expectOneLineError(waiting, "frame 0 (one submission: gbuffer, ");
    const RunResult pass = injected("vkAllocateDescriptorSets:VK_ERROR_OUT_OF_DEVICE_MEMORY:0");
    expectOneLineError(pass, "VK_ERROR_OUT_OF_DEVICE_MEMORY");
    EXPECT_TRUE(std::regex_search(pass.output, std::regex("pass '[a-z_/0-9]+': vkAllocateDescriptorSets"))) << pass.output;
    expectOneLineError(injected("vkQueueSubmit2:VK_SUCCESS"), "LIGHTWARP_INJECT_VK_RESULT");
    EXPECT_FALSE(fs::exists(out));
}

// The soak check, shortened (scripts/soak.sh runs the 10,000 frames): the same image after 300
// and after 500 frames, and no memory growth. The first check comes after 300 frames: under a
// parallel ctest, lavapipe's worker threads may take their first tile (and its scratch memory)
// well after frame 100, a one-time +1.5 % step seen once at frames 100 -> 200.
TEST(Cli, ShortSoakKeepsMemoryFlatAndTheImageIdentical) {
    const fs::path dir = test::makeTempDir("lightwarp-soak");
    const RunResult result = runLightwarpToFile(
        "soak --validation --frames 500 --check-at 300 --width 32 --height 24 --report " + (dir / "soak.json").string(),
        dir / "log.txt");
    ASSERT_EQ(result.exitCode, 0) << result.output;
    const nlohmann::json report = nlohmann::json::parse(readText(dir / "soak.json"));
    EXPECT_EQ(report.at("identical"), true);
    EXPECT_EQ(report.at("differing_pixels"), 0);
    EXPECT_GT(report.at("engine_device_memory").at("at_check_bytes").get<uint64_t>(), 0u);
    EXPECT_GT(report.at("host_heap").at("at_check_bytes").get<uint64_t>(), 0u);
    EXPECT_LT(report.at("host_heap").at("growth_percent").get<double>(), 1.0);
    EXPECT_LT(report.at("engine_device_memory").at("growth_percent").get<double>(), 1.0);
}

// --- stills in tiles (docs/tiling.md) ------------------------------------------------------

// Renders `arguments` (resolution, model, frames, AOVs) to `out`, with the `tiling` options.
ImageRGBA32F renderStill(const std::string& arguments, const fs::path& out, const std::string& tiling = "") {
    const RunResult result = runLightwarp("render --validation " + arguments + " " + tiling + " --out " + out.string());
    EXPECT_EQ(result.exitCode, 0) << result.output;
    return loadImageRGBA32F(out);
}

struct ImageDifference {
    double largest = 0;  // over every channel of every pixel
    size_t pixels = 0;   // differing in any channel by more than `tolerance`
};

// With `codes`, 8-bit images compared as the sRGB codes they store (the loader returns them
// linear); else |a - b| / max(1, |a|) of the values as they are.
ImageDifference compare(const ImageRGBA32F& a, const ImageRGBA32F& b, bool codes, double tolerance) {
    ImageDifference difference;
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.texels.size() != b.texels.size()) return {1e30, a.texels.size()};
    for (size_t pixel = 0; pixel < a.texels.size() / 4; ++pixel) {
        double largest = 0;
        for (size_t c = pixel * 4; c < pixel * 4 + 4; ++c) {
            const double x = a.texels[c], y = b.texels[c];
            largest = std::max(
                largest, codes ? std::abs(srgbEncode(x) - srgbEncode(y)) * 255.0 : std::abs(x - y) / std::max(1.0, std::abs(x)));
        }
        difference.largest = std::max(difference.largest, largest);
        difference.pixels += largest > tolerance ? 1 : 0;
    }
    return difference;
}

// Tiles forced small at a size where the whole image fits, in automatic exposure, accumulating
// frames: the 8-bit output within 1 LSB, the linear colour within what the G-buffer's rounding
// makes of it (docs/tiling.md, "Measured"), perspective and orthographic.
TEST(Cli, AStillInTilesEqualsTheUntiledOne) {
    const fs::path dir = test::makeTempDir("lightwarp-tiles");
    for (const char* camera : {"perspective", "ortho"}) {
        SCOPED_TRACE(camera);
        const std::string scene = std::string("--width 200 --height 136 --frames 2 --camera ") + camera;
        for (const char* extension : {".png", ".exr"}) {
            SCOPED_TRACE(extension);
            const bool codes = std::string(extension) == ".png";
            const ImageRGBA32F whole = renderStill(scene, dir / (std::string("whole") + extension));
            const ImageRGBA32F tiled = renderStill(scene, dir / (std::string("tiled") + extension), "--tile 48");
            const ImageDifference difference = compare(whole, tiled, codes, codes ? 0.5 : 1e-6);
            std::printf("[ tiles    ] %s %s: largest difference %.3g (%s), %zu pixels of %u differ\n", camera, extension,
                        difference.largest, codes ? "8-bit codes" : "relative", difference.pixels, whole.width * whole.height);
            EXPECT_LE(difference.largest, codes ? 1.0 + 1e-3 : 5e-3);
            EXPECT_LT(difference.pixels, size_t(whole.width) * whole.height / (codes ? 500 : 10));
        }
    }
}

// AOVs of a still in tiles are assembled from the same tiles: the G-buffer's within its rounding
// (one fp16 step of a normal, one fp32 step of a depth), the albedo exactly.
TEST(Cli, TheAovsOfAStillInTilesAreTheUntiledOnes) {
    const fs::path dir = test::makeTempDir("lightwarp-tiled-aovs");
    const std::string scene = "--width 200 --height 136 --frames 1";
    const auto aovs = [&](const std::string& prefix) {
        std::string arguments;
        for (const char* name : {"normal", "depth", "albedo"})
            arguments += std::string(" --aov ") + name + "=" + (dir / (prefix + name + ".exr")).string();
        return arguments;
    };
    renderStill(scene + aovs("whole_"), dir / "whole.png");
    renderStill(scene + aovs("tiled_"), dir / "tiled.png", "--tile 48");
    for (const char* name : {"normal", "depth", "albedo"}) {
        SCOPED_TRACE(name);
        const ImageDifference difference = compare(loadImageRGBA32F(dir / (std::string("whole_") + name + ".exr")),
                                                   loadImageRGBA32F(dir / (std::string("tiled_") + name + ".exr")), false, 0.0);
        EXPECT_LE(difference.largest, std::string(name) == "albedo" ? 0.0 : 1e-3);
    }
}

// Without the apron the tiles' borders show: the equality tests above can fail.
TEST(Cli, AStillInTilesNeedsItsApron) {
    const fs::path dir = test::makeTempDir("lightwarp-apron");
    const std::string scene = "--width 200 --height 136 --frames 1";
    const ImageRGBA32F whole = renderStill(scene, dir / "whole.png");
    const ImageRGBA32F seams = renderStill(scene, dir / "seams.png", "--tile 48 --tile-apron 0");
    const ImageDifference difference = compare(whole, seams, true, 1.5);
    EXPECT_GT(difference.largest, 4.0);
    EXPECT_GT(difference.pixels, 100u);
}

// Bits per sample of a PNG: IHDR's bit depth, byte 24 of the file.
int pngBitDepth(const fs::path& file) {
    std::ifstream stream(file, std::ios::binary);
    std::array<char, 25> head{};
    stream.read(head.data(), head.size());
    return static_cast<unsigned char>(head[24]);
}

TEST(Cli, SixteenBitPngsHoldTheEightBitImageAtFinerSteps) {
    const fs::path dir = test::makeTempDir("lightwarp-16-bit");
    const std::string scene = "--width 96 --height 64 --frames 1";
    const ImageRGBA32F eight = renderStill(scene, dir / "eight.png");
    const ImageRGBA32F sixteen = renderStill(scene, dir / "sixteen.png", "--bit-depth 16");
    EXPECT_EQ(pngBitDepth(dir / "eight.png"), 8);
    EXPECT_EQ(pngBitDepth(dir / "sixteen.png"), 16);
    // Within 1 LSB of 8 bits (the GPU's rounding) plus the 8-bit file's own half step.
    EXPECT_LE(compare(eight, sixteen, true, 1.5).largest, 1.5 + 1e-3);
    size_t offGrid = 0;
    for (float value : sixteen.texels) {
        const double code = srgbEncode(double(value)) * 255.0;
        offGrid += std::abs(code - std::round(code)) > 0.05 ? 1 : 0;
    }
    EXPECT_GT(offGrid, sixteen.texels.size() / 10) << "16-bit samples between the 8-bit codes";
}

TEST(Cli, BadTilingOptionsAreOneLineAndLeaveNoOutput) {
    const fs::path dir = test::makeTempDir("lightwarp-bad-tiles");
    const fs::path out = dir / "never.png";
    const std::string render = "render --validation --width 64 --height 48 --frames 1 --out " + out.string() + " ";
    expectOneLineError(runLightwarp(render + "--tile 0"), "--tile");
    expectOneLineError(runLightwarp(render + "--tile 8"), "--tile must be 16 to 16384");
    expectOneLineError(runLightwarp(render + "--tile 20000"), "--tile must be 16 to 16384");
    expectOneLineError(runLightwarp(render + "--tile big"), "--tile");
    expectOneLineError(runLightwarp(render + "--tile-apron 4"), "--tile-apron needs --tile");
    expectOneLineError(runLightwarp(render + "--tile 32 --tile-apron -1"), "--tile-apron");
    expectOneLineError(runLightwarp(render + "--bit-depth 12"), "--bit-depth must be 8 or 16");
    expectOneLineError(runLightwarp(render + "--bit-depth 16 --out " + (dir / "x.jpg").string()), "needs a .png");
    expectOneLineError(runLightwarp(render + "--tile 32 --compare"), "--compare is not rendered in tiles");
    // A tile's own exposure is not the image's: an AOV of a ToneMap is not tiled.
    expectOneLineError(runLightwarp(render + "--tile 32 --aov unwarped_tonemap.color=" + (dir / "t.exr").string()),
                       "node 'unwarped_tonemap' (ToneMap) does not say how far its pixels reach");
    EXPECT_TRUE(filesIn(dir).empty());
}

TEST(Cli, AStillInTilesStopsOnASignalWithNoImage) {
    const fs::path dir = test::makeTempDir("lightwarp-interrupt-tiles");
    const Interruption run = interrupt({"render", "--validation", "--frames", "1000000", "--width", "64", "--height", "48",
                                        "--model", "sphere", "--tile", "32", "--out", (dir / "image.png").string()},
                                       "lightwarp: rendered", {SIGTERM}, dir / "log.txt");
    ASSERT_TRUE(run.status) << run.output;
    ASSERT_TRUE(WIFEXITED(*run.status)) << run.output;
    EXPECT_EQ(WEXITSTATUS(*run.status), 128 + SIGTERM) << run.output;
    expectPromptStop(run.seconds, run.output);
    EXPECT_NE(run.output.find("interrupted by SIGTERM: no image"), std::string::npos) << run.output;
    EXPECT_TRUE(namesIn(dir).empty()) << "no image, no temporary";
}

}  // namespace
}  // namespace lw
