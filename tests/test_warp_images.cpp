// The depiction claim on the shared scanned models (docs/warp.md, "Measured on the shared
// models"), with default parameters at the default 800x600: the warp keeps the mean surface
// luminance within 5 % under delta lights alone and under an environment alone, raises the
// local contrast (the windowed standard deviation of log luminance of lw::compareImages,
// r = 2 and r = 5) at least 1.25x (issue 10) under both, and never produces NaN or Inf.
// Measured 1.26-1.67x under delta lights and 1.28-1.58x under an environment (docs/warp.md).
// The previous design (compress profile, exact Jacobian) fails every one of these: delta means
// 0.73-0.93 and contrast 0.7-0.97x, environment means up to 1.38 and contrast 0.93-0.99x.
#include <cmath>
#include <cstdio>

#include "gpu_test.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/image_metrics.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

// The default nodes with their default parameters; only the light sources are chosen.
nlohmann::json graphJson(const nlohmann::json& lighting) {
    nlohmann::json lightingNode = {{"name", "lighting"}, {"type", "WarpedLighting"}, {"params", lighting}};
    nlohmann::json shadeNode = {{"name", "unwarped"}, {"type", "Shade"}, {"params", lighting}};
    return {
        {"nodes",
         {{{"name", "gbuffer"}, {"type", "GBuffer"}}, {{"name", "shape"}, {"type", "ShapeAnalysis"}}, lightingNode, shadeNode}},
        {"connections",
         {"gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth", "gbuffer.normal -> lighting.normal",
          "gbuffer.depth -> lighting.depth", "gbuffer.albedo -> lighting.albedo", "shape.curvature -> lighting.curvature",
          "gbuffer.normal -> unwarped.normal", "gbuffer.depth -> unwarped.depth", "gbuffer.albedo -> unwarped.albedo"}},
        {"outputs", {"lighting.color", "unwarped.color"}},
    };
}

struct Case {
    const char* model;
    const char* map;  // the environment of the environment-only case
    bool zUp;         // nefertiti is modelled with +Z up: turned, seen from the front, not from its crown
};

constexpr Case kScannedModels[] = {
    {"bunny.glb", "studio_small_03_1k.hdr", false},    {"armadillo.glb", "venice_sunset_1k.hdr", false},
    {"dragon.glb", "studio_small_03_1k.hdr", false},   {"max-planck.glb", "venice_sunset_1k.hdr", false},
    {"nefertiti.glb", "studio_small_03_1k.hdr", true}, {"venus.gltf", "venice_sunset_1k.hdr", false},
};

using WarpImages = test::GpuTest;

TEST_F(WarpImages, DefaultWarpEnhancesEveryScannedModelWithoutChangingItsBrightness) {
    const fs::path assets = test::sourceDir().parent_path() / "shared" / "assets";
    if (!fs::exists(assets)) GTEST_SKIP() << "../shared/assets is absent: no shared models and maps";
    // The default resolution: curvature is measured in pixels, so the effect depends on it.
    const uint32_t width = 800, height = 600;
    const std::array<uint32_t, 2> radii{2, 5};
    for (const Case& c : kScannedModels) {
        SCOPED_TRACE(c.model);
        Scene scene = loadModel((assets / "models" / c.model).string());
        if (c.zUp) turnZUpToYUp(scene);
        GpuScene gpuScene(context(), scene);
        auto environment = EnvironmentMap::load(context(), compiler(), assets / "env" / c.map);
        FrameInputs inputs;
        inputs.scene = &gpuScene;
        inputs.environment = environment.get();
        inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, float(width) / height);
        // Delta lights alone (the default key and fill), then the environment alone. The
        // environment case renders two independent estimates (seeds 0 and 1000, 2 accumulated
        // frames each) and takes each window's covariance of the two instead of its variance, so
        // that sampling noise, which the warped and unwarped images do not share in equal
        // measure (the control variate makes unwarped Lambert exact), does not pass for contrast.
        for (const bool delta : {true, false}) {
            const char* light = delta ? "delta lights" : c.map;
            std::vector<ImageRGBA32F> warped, unwarped;
            for (const int seed : delta ? std::vector<int>{0} : std::vector<int>{0, 1000}) {
                const nlohmann::json lighting = delta ? nlohmann::json{{"env_samples", 0}}
                                                      : nlohmann::json{{"lights", nlohmann::json::array()}, {"seed", seed}};
                NodeGraph nodes = NodeGraph::fromJson(graphJson(lighting), "warp images graph");
                RenderGraph graph(context());
                graph.setOutputExtent({width, height});
                nodes.build(graph, context(), compiler(), inputs);
                graph.compile();
                for (int frame = 0; frame < (delta ? 1 : 2); ++frame) graph.executeAndWait();
                auto read = [&](const char* slot) {
                    return readImageRGBA32F(context(), graph.image(slot), graph.finalLayout(slot));
                };
                warped.push_back(read("lighting.color"));
                unwarped.push_back(read("unwarped.color"));
                for (const ImageRGBA32F* image : {&warped.back(), &unwarped.back()})
                    for (size_t i = 0; i < image->texels.size(); ++i)
                        ASSERT_TRUE(std::isfinite(image->texels[i])) << light << ": texel " << i / 4;
            }
            ImageComparison measures = compareImages(warped[0], unwarped[0], radii);
            if (!delta) {
                const auto logOf = [&](const ImageRGBA32F& image) {
                    return logLuminance(image, warped[0], measures.luminanceFloor);
                };
                const MaskedImage warpedA = logOf(warped[0]), warpedB = logOf(warped[1]);
                const MaskedImage unwarpedA = logOf(unwarped[0]), unwarpedB = logOf(unwarped[1]);
                for (ContrastComparison& contrast : measures.contrast) {
                    contrast.warped = windowedCovariance(warpedA, warpedB, contrast.radius).mean;
                    contrast.unwarped = windowedCovariance(unwarpedA, unwarpedB, contrast.radius).mean;
                    contrast.ratio = contrast.warped / contrast.unwarped;
                }
            }
            std::printf("%-14s %-24s luminance %.3f contrast r=2 %.3f r=5 %.3f\n", c.model, light, measures.luminanceRatio,
                        measures.contrast[0].ratio, measures.contrast[1].ratio);
            ASSERT_GT(measures.contrast[1].windows, 5000u) << light << ": the model covers the image";
            EXPECT_NEAR(measures.luminanceRatio, 1.0, 0.05) << light;
            for (const ContrastComparison& contrast : measures.contrast)
                EXPECT_GE(contrast.ratio, 1.25) << light << ", r = " << contrast.radius;
        }
    }
}

}  // namespace
}  // namespace lw
