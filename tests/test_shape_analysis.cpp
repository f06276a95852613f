// ShapeAnalysis and CurvatureView on the GPU: the curvature image against the
// double-precision reference (lw::reference) on random scenes for both methods, analytic
// spheres, cylinders and bowls, occluding contours, pyramid against diffusion at matched
// scale, scale changes without recompiling, and the cost at 800x600 (docs/shape_analysis.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>

#include <glm/gtc/packing.hpp>

#include "curvature_scenes.hpp"
#include "gpu_test.hpp"
#include "lightwarp/curvature_scale.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_profiler.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"
#include "lightwarp/timing_stats.hpp"

namespace lw {
namespace {

using reference::CurvatureSample;
using reference::GBufferView;
using reference::SymmetricTensor;
using test::Seeded;

// The node's default, as the shader sees it (a float push constant).
const double kThreshold = double(0.03f);
// What storing a value in the curvature image's rgba16f may change it by, relative: one unit in
// the last place (2^-10), since Vulkan lets the conversion round to nearest or toward zero.
const double kHalfRounding = std::ldexp(1.0, -10);

// The G-buffer as the GPU reads it: the normal is stored as RGBA16F.
GBufferView quantized(const GBufferView& g) { return test::halfPrecisionNormals(g); }

CurvatureSample sample(const glm::vec4& c) { return {c.x, c.y, c.z, c.w}; }
std::vector<CurvatureSample> samples(const std::vector<glm::vec4>& texels) {
    std::vector<CurvatureSample> result;
    for (const glm::vec4& c : texels) result.push_back(sample(c));
    return result;
}
bool coveredPixel(const GBufferView& g, size_t p) { return g.normalCoverage[p].w > 0.5f && g.depth[p] > 0.0f; }

// A chain of nodes after an imported G-buffer ("gbuffer.normal", "gbuffer.depth"): the
// first node reads the G-buffer, each next one the first output of the one before; the
// last one's first output is read back. The nodes are named "shape", "view", ...
struct Stage {
    std::string type;
    nlohmann::json params;
};

class NodeRun {
public:
    NodeRun(Context& context, ShaderCompiler& compiler, const GBufferView& g, const std::vector<Stage>& stages)
        : context_(context),
          compiler_(compiler),
          graph_(context),
          normal_(
              context,
              {g.width, g.height, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
              "gbuffer.normal"),
          depth_(context, {g.width, g.height, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                 "gbuffer.depth") {
        std::vector<uint64_t> packed;
        for (const glm::vec4& n : g.normalCoverage) packed.push_back(glm::packHalf4x16(n));
        uploadImage(context, normal_, asBytes(packed), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        uploadImage(context, depth_, asBytes(g.depth), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        graph_.setOutputExtent({g.width, g.height});
        const char* names[] = {"shape", "view"};
        for (size_t n = 0; n < stages.size(); ++n) {
            nodes_.push_back(NodeRegistry::instance().create(stages[n].type, names[n]));
            for (const auto& [name, value] : stages[n].params.items()) nodes_.back()->setParam(name, value);
        }
        build();
    }

    // Declares the graph anew, as the application does when setParam asks for it.
    void build() {
        graph_.clear();
        const ExternalState sampled{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        graph_.importImage("gbuffer.normal", normal_, sampled, sampled);
        graph_.importImage("gbuffer.depth", depth_, sampled, sampled);
        std::string previous;
        for (const auto& node : nodes_) {
            NodeSetup setup(graph_, context_, compiler_, inputs_, node->name(),
                            [&](const std::string& slot) { return previous.empty() ? "gbuffer." + slot : previous; });
            node->setup(setup);
            previous = node->name() + "." + node->typeInfo().outputs.front().name;
        }
        output_ = previous;
        graph_.markOutput(output_);
        graph_.compile();
    }

    // The output as floats (RGBA32F, or RGBA16F converted).
    std::vector<glm::vec4> run(GpuProfiler* profiler = nullptr) {
        graph_.executeAndWait(profiler);
        const Image& image = graph_.image(output_);
        const auto bytes = readImage(context_, image, graph_.finalLayout(output_));
        if (image.format() == VK_FORMAT_R32G32B32A32_SFLOAT) return fromBytes<glm::vec4>(bytes);
        std::vector<glm::vec4> texels;
        for (uint64_t half : fromBytes<uint64_t>(bytes)) texels.push_back(glm::unpackHalf4x16(half));
        return texels;
    }

    Node& node(size_t index = 0) { return *nodes_.at(index); }
    RenderGraph& graph() { return graph_; }

private:
    Context& context_;
    ShaderCompiler& compiler_;
    RenderGraph graph_;
    Image normal_, depth_;
    FrameInputs inputs_;
    std::vector<std::unique_ptr<Node>> nodes_;
    std::string output_;
};

struct Method {
    const char* name;
    nlohmann::json params(double sigma) const { return {{"method", name}, {"scale", sigma}}; }
    std::vector<CurvatureSample> reference(const GBufferView& g, double sigma) const {
        return std::string(name) == "diffusion" ? reference::curvatureDiffusion(g, diffusionPassesForSigma(sigma), kThreshold)
                                                : reference::curvaturePyramid(g, sigma, kThreshold);
    }
};
const Method kMethods[] = {{"diffusion"}, {"pyramid"}};

class ShapeAnalysisTest : public test::GpuTest {
protected:
    std::vector<glm::vec4> analyse(const GBufferView& g, const nlohmann::json& params) {
        return NodeRun(context(), compiler(), g, {{"ShapeAnalysis", params}}).run();
    }

    // GPU against reference: background and flags exactly, tensors H = k_u u u^T + k_v v v^T
    // to 1e-3 of |H| (of 1 % of the image's RMS |H| where |H| is smaller than that).
    void expectMatchesReference(const GBufferView& g, const std::vector<glm::vec4>& gpu, const std::vector<CurvatureSample>& cpu,
                                const std::string& what) {
        SCOPED_TRACE(what);
        ASSERT_EQ(gpu.size(), cpu.size());
        double signal = 0.0;
        size_t covered = 0;
        for (size_t p = 0; p < cpu.size(); ++p)
            if (coveredPixel(g, p)) {
                signal += std::pow(test::frobenius(tensorFromSample(cpu[p])), 2);
                ++covered;
            }
        const double floor = 0.01 * std::sqrt(signal / double(std::max<size_t>(covered, 1)));
        double worst = 0.0;
        size_t flagged = 0;
        for (size_t p = 0; p < cpu.size(); ++p) {
            const uint32_t i = uint32_t(p % g.width), j = uint32_t(p / g.width);
            const bool gpuZero = gpu[p] == glm::vec4(0.0f);
            if (!coveredPixel(g, p)) {
                ASSERT_TRUE(gpuZero) << "background at " << i << "," << j;
                continue;
            }
            ASSERT_EQ(gpuZero, test::isZero(cpu[p])) << "flag at " << i << "," << j;
            if (gpuZero) {
                ++flagged;
                continue;
            }
            ASSERT_GE(gpu[p].z, 0.0f) << i << "," << j;
            ASSERT_NEAR(std::hypot(gpu[p].z, gpu[p].w), 1.0, 1e-5 + kHalfRounding) << i << "," << j;
            ASSERT_GE(std::abs(gpu[p].x), std::abs(gpu[p].y)) << i << "," << j;
            const SymmetricTensor want = tensorFromSample(cpu[p]);
            const double norm = std::max(test::frobenius(want), floor);
            const double error = test::frobenius(test::difference(tensorFromSample(sample(gpu[p])), want)) / norm;
            // The curvature image is rgba16f: each of kappa_u, kappa_v, u.x, u.y is rounded by up
            // to kHalfRounding relative, so each product kappa u_a u_b of the reconstructed tensor
            // by up to 3 of it (first order). Its entries' products sum to at most
            // |kappa_u| + |kappa_v| (xx, yy) and half that (xy): in the Frobenius norm (xy twice)
            // at most 3 sqrt(2.5) kHalfRounding (|kappa_u| + |kappa_v|).
            const double storage =
                1.01 * 3.0 * std::sqrt(2.5) * kHalfRounding * (std::abs(cpu[p].kappaU) + std::abs(cpu[p].kappaV)) / norm;
            worst = std::max(worst, error / (1e-3 + storage));
            ASSERT_LT(error, 1e-3 + storage)
                << i << "," << j << ": gpu (" << gpu[p].x << ", " << gpu[p].y << ", " << gpu[p].z << ", " << gpu[p].w
                << ") reference (" << cpu[p].kappaU << ", " << cpu[p].kappaV << ", " << cpu[p].ux << ", " << cpu[p].uy << ")";
        }
        RecordProperty(what, std::to_string(worst));
        std::printf("%-28s worst relative tensor error %.2f of its tolerance, %zu flagged pixels\n", what.c_str(), worst,
                    flagged);
    }
};

// Spheres in front of a bumpy height field split into two depth layers, a hollow bowl,
// holes, an uncovered strip and isolated pixels (flagged) in it.
GBufferView randomScene(Seeded& random, uint32_t width, uint32_t height) {
    struct Ball {
        double radius, x, y, front;
        bool hollow;
    };
    std::vector<Ball> balls;
    for (int n = 0; n < 3; ++n)
        balls.push_back({random.uniform(8, 25), random.uniform(-0.4, 0.4) * width, random.uniform(-0.4, 0.4) * height,
                         random.uniform(150, 400), n == 2});
    struct Hole {
        double x, y, radius;
    };
    std::vector<Hole> holes;
    for (int n = 0; n < 4; ++n)
        holes.push_back({random.uniform(-0.5, 0.5) * width, random.uniform(-0.5, 0.5) * height, random.uniform(1.5, 4)});
    const double strip = -0.5 * width + random.uniform(4, 10);
    const double kx = random.uniform(0.2, 0.6), ky = random.uniform(0.2, 0.6), amplitude = random.uniform(0.2, 1.0);
    const double step = random.uniform(-10, 10);
    GBufferView g = test::makeGBuffer(width, height, [&](double x, double y) -> std::optional<test::SurfacePoint> {
        for (const Ball& b : balls)
            if (auto point = test::spherePoint(x, y, b.radius, b.x, b.y, b.front, b.hollow)) return point;
        if (x < strip) return std::nullopt;
        for (const Hole& h : holes)
            if (std::hypot(x - h.x, y - h.y) < h.radius) return std::nullopt;
        const double h = amplitude * std::sin(kx * x) * std::cos(ky * y);
        return test::heightPoint(h, amplitude * kx * std::cos(kx * x) * std::cos(ky * y),
                                 -amplitude * ky * std::sin(kx * x) * std::sin(ky * y), x > step ? 800.0 : 900.0);
    });
    for (int n = 0; n < 3; ++n) {  // isolated pixels in the strip
        const size_t p = size_t(random.uniform(1, height - 1)) * width + size_t(random.uniform(0, strip + 0.5 * width - 1));
        if (p % 2) {
            g.normalCoverage[p] = glm::vec4(0.6f, 0.0f, 0.8f, 1.0f);
            g.depth[p] = 500.0f;
        }
    }
    return quantized(g);
}

TEST_F(ShapeAnalysisTest, MatchesTheReferenceOnRandomScenes) {
    Seeded random(test::testSeed());
    const uint32_t width = 97,
                   height = 75;  // odd sides: ceil halving at every level
    const GBufferView g = randomScene(random, width, height);
    // Explicit passes (the scale is then unused), or passes = 0 and the count from the
    // scale: round(2 sigma^2) = 0 at sigma 0, 3 at sigma 1.2.
    struct Diffusion {
        int passes;
        double scale;
        int expectedPasses;
    };
    for (const Diffusion& d : {Diffusion{0, 0.0, 0}, Diffusion{1, 9.0, 1}, Diffusion{5, 9.0, 5}, Diffusion{0, 1.2, 3}})
        expectMatchesReference(g, analyse(g, {{"method", "diffusion"}, {"passes", d.passes}, {"scale", d.scale}}),
                               reference::curvatureDiffusion(g, d.expectedPasses, kThreshold),
                               "diffusion_passes_" + std::to_string(d.expectedPasses));
    // 40 is beyond the coarsest level's scale (top level 5 here): clamped to it.
    for (double sigma : {0.5, 2.0, 6.0, 20.0, 40.0})
        expectMatchesReference(g, analyse(g, {{"method", "pyramid"}, {"scale", sigma}}),
                               reference::curvaturePyramid(g, sigma, kThreshold),
                               "pyramid_sigma_" + std::to_string(sigma).substr(0, 4));
}

TEST_F(ShapeAnalysisTest, DepthThresholdReachesTheShaders) {
    Seeded random(test::testSeed());
    const GBufferView g = randomScene(random, 64, 48);
    for (const Method& method : kMethods) {
        nlohmann::json params = method.params(2.0);
        params["depth_threshold"] = 0.2;  // merges the two depth layers of the height field
        expectMatchesReference(g, analyse(g, params),
                               std::string(method.name) == "diffusion" ? reference::curvatureDiffusion(g, 8, double(0.2f))
                                                                       : reference::curvaturePyramid(g, 2.0, double(0.2f)),
                               std::string(method.name) + "_threshold_0.2");
    }
}

// Sphere, bowl and cylinder (constant tensor): the analytic curvature within 5
// % at every pixel at least 2 px inside the silhouette, in bands
// (docs/shape_analysis.md, "Limits"); the CPU reference checks every scale, the
// GPU the smallest and the largest required.
TEST_F(ShapeAnalysisTest, SphereCylinderAndBowlHaveTheirAnalyticCurvatureUpToTheSilhouette) {
    Seeded random(test::testSeed());
    const test::ConstantTensorScenes scenes = test::ConstantTensorScenes::random(random, 180, 170).withHalfPrecisionNormals();
    for (const Method& method : kMethods) {
        for (double sigma : {2.0, 8.0}) {
            const std::string what = std::string(method.name) + "_sigma_" + std::to_string(int(sigma));
            SCOPED_TRACE(what);
            const test::ConstantTensorErrors errors(scenes, samples(analyse(scenes.sphere, method.params(sigma))),
                                                    samples(analyse(scenes.bowl, method.params(sigma))),
                                                    samples(analyse(scenes.cylinder, method.params(sigma))));
            EXPECT_LT(errors.max(), 0.05) << errors.text();
            EXPECT_LT(errors.worstDirectionDegrees, 1.0);
            RecordProperty(what, std::to_string(errors.max()));
            std::printf("%s:\n  %s\n", what.c_str(), errors.text().c_str());
        }
    }
}

TEST_F(ShapeAnalysisTest, OccludingContourCreatesNoCurvature) {
    Seeded random(test::testSeed());
    const double frontRadius = random.uniform(40, 50), backRadius = random.uniform(60, 70);
    const double fx = random.uniform(-35, -25), bx = random.uniform(20, 30), cy = random.uniform(-5, 5);
    const uint32_t width = 240, height = 180;
    const GBufferView g = quantized(test::makeGBuffer(width, height, [&](double x, double y) {
        if (auto front = test::spherePoint(x, y, frontRadius, fx, cy, 4.0 * frontRadius)) return front;
        return test::spherePoint(x, y, backRadius, bx, cy, 4.0 * frontRadius * 1.7);
    }));
    for (const Method& method : kMethods) {
        for (double sigma : {0.0, 2.0, 5.0}) {
            SCOPED_TRACE(std::string(method.name) + " sigma " + std::to_string(sigma));
            const auto curvature = analyse(g, method.params(sigma));
            const double band = test::smoothingReach(sigma);
            double worst = 0.0;
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    const double x = test::pixelX(i, width), y = test::pixelY(j, height);
                    if (std::abs(test::distanceToCircle(x, y, frontRadius, fx, cy)) > band ||
                        test::distanceToCircle(x, y, backRadius, bx, cy) < band)
                        continue;
                    worst = std::max(worst, std::abs(curvature[size_t(j) * width + i].x) * frontRadius);
                }
            // A difference across the contour would give ~1 / pixel, R times the front
            // sphere's curvature; both spheres keep theirs exactly up to the contour
            // (measured 1.000 with float normals, 1.005 with RGBA16F ones).
            EXPECT_LT(worst, 1.05);
            RecordProperty(std::string(method.name) + "_sigma_" + std::to_string(sigma), std::to_string(worst));
        }
    }
}

TEST_F(ShapeAnalysisTest, PyramidMatchesDiffusionAtTheSameScale) {
    Seeded random(test::testSeed());
    const uint32_t width = 160, height = 160;
    const double radius = random.uniform(55, 70);
    const GBufferView sphere = quantized(test::makeGBuffer(
        width, height, [&](double x, double y) { return test::spherePoint(x, y, radius, 0.0, 0.0, 4.0 * radius); }));
    const GBufferView bumps = quantized(test::randomTwoScaleField(random).render(width, height));
    for (double sigma : {1.0, 2.0, 3.0, 6.0}) {
        SCOPED_TRACE("sigma " + std::to_string(sigma));
        const int passes = diffusionPassesForSigma(sigma);
        const double matched = std::sqrt(passes / 2.0);
        std::vector<size_t> spherePixels, bumpPixels;
        for (uint32_t j = 0; j < height; ++j)
            for (uint32_t i = 0; i < width; ++i) {
                if (test::distanceToCircle(test::pixelX(i, width), test::pixelY(j, height), radius, 0, 0) > 0)
                    spherePixels.push_back(j * width + i);
                if (std::min({i, j, width - 1 - i, height - 1 - j}) >= test::smoothingReach(sigma))
                    bumpPixels.push_back(j * width + i);
            }
        const auto error = [&](const GBufferView& g, const std::vector<size_t>& pixels) {
            return test::relativeRms(samples(analyse(g, {{"method", "pyramid"}, {"scale", matched}})),
                                     samples(analyse(g, {{"method", "diffusion"}, {"passes", passes}})), pixels);
        };
        const double sphereError = error(sphere, spherePixels), bumpError = error(bumps, bumpPixels);
        // As the reference (tests/test_curvature_reference.cpp, the same measurement).
        EXPECT_LT(sphereError, 0.1);
        EXPECT_LT(bumpError, 0.4);
        RecordProperty("sphere_sigma_" + std::to_string(sigma), std::to_string(sphereError));
        RecordProperty("bumps_sigma_" + std::to_string(sigma), std::to_string(bumpError));
        std::printf(
            "sigma %.3f (%d passes): RMS(pyramid - diffusion) / "
            "RMS(diffusion) sphere %.3f, bumps %.3f\n",
            matched, passes, sphereError, bumpError);
    }
}

// The same agreement on the shared scanned models (real G-buffers, with self-occlusion
// contours inside the silhouette) at sigma 2 (8 passes), over the covered pixels farther than
// the diffusion band from the background; the test fails above 0.5 and prints each model's value.
TEST_F(ShapeAnalysisTest, PyramidMatchesDiffusionOnTheSharedModels) {
    const std::filesystem::path models = test::sourceDir().parent_path() / "shared" / "assets" / "models";
    if (!std::filesystem::exists(models)) GTEST_SKIP() << "../shared/assets is absent: no shared models";
    const nlohmann::json graphJson = nlohmann::json::parse(R"({
      "nodes": [{"name": "gbuffer", "type": "GBuffer"},
                {"name": "pyramid", "type": "ShapeAnalysis", "params": {"method": "pyramid", "scale": 2}},
                {"name": "diffusion", "type": "ShapeAnalysis", "params": {"method": "diffusion", "passes": 8}}],
      "connections": ["gbuffer.normal -> pyramid.normal", "gbuffer.depth -> pyramid.depth",
                      "gbuffer.normal -> diffusion.normal", "gbuffer.depth -> diffusion.depth"],
      "outputs": ["pyramid.curvature", "diffusion.curvature", "gbuffer.normal"]})");
    const uint32_t width = 320, height = 240;
    const int band = int(std::ceil(test::smoothingReach(2.0)));
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(models)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty());
    NodeGraph nodes = NodeGraph::fromJson(graphJson, "pyramid vs diffusion graph");
    for (const std::filesystem::path& file : files) {
        SCOPED_TRACE(file.filename().string());
        const Scene scene = loadModel(file.string());
        GpuScene gpuScene(context(), scene);
        FrameInputs inputs;
        inputs.scene = &gpuScene;
        inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, float(width) / height);
        RenderGraph graph(context());
        graph.setOutputExtent({width, height});
        nodes.build(graph, context(), compiler(), inputs);
        graph.compile();
        graph.executeAndWait();
        const auto read = [&](const char* slot) {
            return readImageRGBA32F(context(), graph.image(slot), graph.finalLayout(slot));
        };
        const ImageRGBA32F pyramid = read("pyramid.curvature"), diffusion = read("diffusion.curvature"),
                           normal = read("gbuffer.normal");
        // Covered pixels whose (2 band + 1)^2 neighbourhood is covered.
        std::vector<size_t> pixels;
        for (int y = band; y < int(height) - band; ++y)
            for (int x = band; x < int(width) - band; ++x) {
                bool inside = true;
                for (int dy = -band; dy <= band && inside; ++dy)
                    for (int dx = -band; dx <= band && inside; ++dx)
                        inside = normal.texels[(size_t(y + dy) * width + size_t(x + dx)) * 4 + 3] > 0.5f;
                if (inside) pixels.push_back(size_t(y) * width + size_t(x));
            }
        ASSERT_GT(pixels.size(), 1000u) << "the model covers the image";
        const auto curvatures = [](const ImageRGBA32F& image) {
            std::vector<CurvatureSample> result;
            for (size_t p = 0; p < image.texels.size(); p += 4)
                result.push_back({image.texels[p], image.texels[p + 1], image.texels[p + 2], image.texels[p + 3]});
            return result;
        };
        const double error = test::relativeRms(curvatures(pyramid), curvatures(diffusion), pixels);
        std::printf(
            "%s, sigma 2 (8 passes), %zu pixels: RMS(pyramid - diffusion) "
            "/ RMS(diffusion) %.3f\n",
            file.filename().string().c_str(), pixels.size(), error);
        EXPECT_LT(error, 0.5);
    }
}

// Each pyramid pass's work shows in its own timestamps, behind a raster
// G-buffer pass as in every real graph: the level-1 and level-2 downsamples (a
// quarter and a sixteenth of the pixels) cost a visible share of the
// full-resolution blend. On lavapipe they read ~0.02 ms whatever their work
// while a pass's first timestamp followed its barriers (docs/render_graph.md,
// Profiling).
TEST_F(ShapeAnalysisTest, EveryPyramidPassShowsItsWorkInTheProfile) {
    if (!context().timestampsSupported()) GTEST_SKIP() << "the device has no timestamps";
    NodeGraph nodes = NodeGraph::fromJson(nlohmann::json::parse(R"({
      "nodes": [{"name": "gbuffer", "type": "GBuffer"},
                {"name": "shape", "type": "ShapeAnalysis", "params": {"method": "pyramid", "scale": 4}}],
      "connections": ["gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth"],
      "outputs": ["shape.curvature"]})"),
                                          "profiled pyramid graph");
    const Scene scene = makeProceduralModel("default");
    GpuScene gpuScene(context(), scene);
    FrameInputs inputs;
    inputs.scene = &gpuScene;
    inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, 320.0f / 240.0f);
    RenderGraph graph(context());
    graph.setOutputExtent({320, 240});
    nodes.build(graph, context(), compiler(), inputs);
    graph.compile();
    GpuProfiler profiler(context(), 1);
    for (int frame = 0; frame < 5; ++frame) graph.executeAndWait(&profiler);
    const ProfileCapture& capture = profiler.capture();
    const auto median = [&](const std::string& name) {
        const auto found = std::find(capture.passNames.begin(), capture.passNames.end(), name);
        EXPECT_NE(found, capture.passNames.end()) << name;
        if (found == capture.passNames.end()) return 0.0;
        std::vector<double> times;
        for (const FrameTiming& frame : capture.frames)
            times.push_back(frame.passGpuMs[size_t(found - capture.passNames.begin())]);
        return summarize(times).median;
    };
    const double blend = median("shape/blend");
    for (const char* pass : {"shape/downsample1", "shape/downsample2"})
        EXPECT_GT(median(pass), 0.02 * blend) << pass << " " << median(pass) << " ms, blend " << blend << " ms";
}

std::vector<std::string> passNames(const RenderGraph& graph) {
    std::vector<std::string> names;
    for (const CompiledPass& pass : graph.orderedPasses()) names.push_back(pass.name);
    return names;
}

TEST_F(ShapeAnalysisTest, PyramidScaleIsAPushConstantAndDiffusionScaleSetsThePasses) {
    Seeded random(test::testSeed());
    const GBufferView g = randomScene(random, 90, 70);
    NodeRun pyramid(context(), compiler(), g, {{"ShapeAnalysis", {{"method", "pyramid"}, {"scale", 1.0}}}});
    const std::vector<std::string> passes = passNames(pyramid.graph());
    // The full-resolution tensor, a downsample per level 1..5 (70 px: top level
    // 5), the blend.
    ASSERT_EQ(passes.size(), 5u + 2u);
    EXPECT_EQ(passes.front(), "shape/tensor");
    for (int level = 1; level <= 5; ++level) EXPECT_EQ(passes[size_t(level)], "shape/downsample" + std::to_string(level));
    EXPECT_EQ(passes.back(), "shape/blend");
    std::vector<glm::vec4> previous = pyramid.run();
    const uint64_t compiles = pyramid.graph().statistics().compileCount;
    for (double sigma : {3.0, 9.0, 30.0}) {
        EXPECT_FALSE(pyramid.node().setParam("scale", sigma));
        const std::vector<glm::vec4> now = pyramid.run();  // no build(): the compiled graph runs on
        EXPECT_EQ(pyramid.graph().statistics().compileCount, compiles) << "scale " << sigma << " recompiled";
        EXPECT_EQ(passNames(pyramid.graph()), passes);
        EXPECT_NE(now, previous) << "scale " << sigma << " changed nothing";
        expectMatchesReference(g, now, reference::curvaturePyramid(g, sigma, kThreshold),
                               "pyramid_rescaled_" + std::to_string(int(sigma)));
        previous = now;
    }
    EXPECT_FALSE(pyramid.node().setParam("depth_threshold", 0.05));
    EXPECT_TRUE(pyramid.node().setParam("method", "diffusion"));
    pyramid.build();
    // Diffusion with passes = 0: the scale sets the pass count, so it recompiles.
    EXPECT_EQ(passNames(pyramid.graph()).size(), size_t(diffusionPassesForSigma(30.0)) + 1);
    EXPECT_TRUE(pyramid.node().setParam("scale", 2.0));
    pyramid.build();
    const std::vector<std::string> diffusion = passNames(pyramid.graph());
    ASSERT_EQ(diffusion.size(), 9u);
    EXPECT_EQ(diffusion.front(), "shape/tensor");
    for (int step = 1; step <= 8; ++step) EXPECT_EQ(diffusion[size_t(step)], "shape/diffuse" + std::to_string(step));
    EXPECT_TRUE(pyramid.node().setParam("passes", 4));
    EXPECT_FALSE(pyramid.node().setParam("scale", 5.0));  // explicit passes: the scale is unused
    EXPECT_TRUE(pyramid.node().setParam("passes", 0));
    pyramid.build();
    expectMatchesReference(g, pyramid.run(), reference::curvatureDiffusion(g, 50, double(0.05f)), "diffusion_rescaled");
}

TEST_F(ShapeAnalysisTest, AGBufferOfAnotherSizeIsAnErrorNamingTheNode) {
    Seeded random(test::testSeed());
    const GBufferView g = quantized(test::randomTwoScaleField(random).render(40, 32));
    for (const char* method : {"pyramid", "diffusion"}) {
        NodeRun run(context(), compiler(), g, {{"ShapeAnalysis", {{"method", method}, {"scale", 2.0}}}});
        run.graph().setOutputExtent({48, 32});
        run.graph().compile();
        try {
            run.run();
            ADD_FAILURE() << method << ": a 40x32 G-buffer was analysed at 48x32";
        } catch (const Error& error) {
            const std::string message = error.what();
            EXPECT_NE(message.find("node 'shape' (ShapeAnalysis)"), std::string::npos) << message;
            EXPECT_NE(message.find("40x32"), std::string::npos) << message;
        }
    }
}

TEST_F(ShapeAnalysisTest, ParametersOutOfRangeNameTheNode) {
    auto node = NodeRegistry::instance().create("ShapeAnalysis", "analysis");
    for (const auto& [param, value] : std::vector<std::pair<std::string, nlohmann::json>>{
             {"scale", -1.0}, {"scale", 65.0}, {"passes", 513}, {"depth_threshold", 0.0}, {"method", "mipmap"}}) {
        try {
            node->setParam(param, value);
            ADD_FAILURE() << param << " = " << value.dump() << " was accepted";
        } catch (const Error& error) {
            EXPECT_NE(std::string(error.what()).find("analysis"), std::string::npos) << error.what();
            EXPECT_NE(std::string(error.what()).find(param), std::string::npos) << error.what();
        }
    }
}

TEST_F(ShapeAnalysisTest, CurvatureViewTintsConvexWarmAndConcaveCool) {
    const uint32_t width = 96, height = 64;
    // A ball on the left, a bowl on the right, a flat plane between, background at the top.
    const GBufferView g =
        quantized(test::makeGBuffer(width, height, [&](double x, double y) -> std::optional<test::SurfacePoint> {
            if (y > 26) return std::nullopt;
            if (auto ball = test::spherePoint(x, y, 18, -26, 0, 200)) return ball;
            if (auto bowl = test::spherePoint(x, y, 18, 26, 0, 200, true)) return bowl;
            return test::SurfacePoint{{0, 0, 1}, 300};
        }));
    const auto colour =
        NodeRun(context(), compiler(), g, {{"ShapeAnalysis", {{"scale", 0.0}}}, {"CurvatureView", {{"range", 1.0 / 18.0}}}})
            .run();
    const auto at = [&](uint32_t i, uint32_t j) { return colour[j * width + i]; };
    const glm::vec4 ball = at(22, 32), bowl = at(74, 32), flat = at(48, 50);
    EXPECT_GT(ball.r, 0.9f);
    EXPECT_LT(ball.b, 0.1f);
    EXPECT_EQ(ball.a, 1.0f);
    EXPECT_GT(bowl.b, 0.9f);
    EXPECT_LT(bowl.r, 0.1f);
    EXPECT_NEAR(flat.r, 0.18f, 1e-3f);
    EXPECT_NEAR(flat.b, 0.18f, 1e-3f);
    EXPECT_EQ(at(48, 2), glm::vec4(0.0f));  // background
}

TEST_F(ShapeAnalysisTest, CurvatureViewGlyphsFollowThePrincipalDirection) {
    const uint32_t width = 96, height = 48;
    const double radius = 40;  // axis along y: u = x, kappa_u = 1 / radius
    const GBufferView g =
        quantized(test::makeGBuffer(width, height, [&](double x, double) { return test::cylinderPoint(x, radius, 0, 100); }));
    const auto colour = NodeRun(context(), compiler(), g,
                                {{"ShapeAnalysis", {{"scale", 0.0}}},
                                 {"CurvatureView", {{"range", 1.0 / radius}, {"glyphs", true}, {"glyph_spacing", 16}}}})
                            .run();
    const auto at = [&](uint32_t i, uint32_t j) { return colour[j * width + i]; };
    // The cell [48, 64) x [16, 32) has its centre at (56, 24); full curvature: half-length 7.2 px.
    const glm::vec4 white(1.0f);
    EXPECT_EQ(at(56, 24), white);
    EXPECT_EQ(at(61, 24), white);
    EXPECT_EQ(at(50, 23), white);
    EXPECT_NE(at(56, 29), white);  // across the glyph
    EXPECT_NE(at(56, 19), white);
    EXPECT_NE(at(63, 24), white);  // beyond its end
}

}  // namespace
}  // namespace lw
