// Warped against unwarped images of the shared models under the shared environment maps:
// the warp changes the image mainly where the surface curves (the absolute difference
// correlates positively with |curvature|), and never produces NaN or Inf. Delta lights
// only (no Monte Carlo noise in the difference) and a sensitivity c0 = 1, so that lambda
// is not saturated on these finely detailed scans and can follow the curvature.
#include <cmath>

#include "gpu_test.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGraph = R"({
  "nodes": [
    {"name": "gbuffer", "type": "GBuffer"},
    {"name": "shape", "type": "ShapeAnalysis", "params": {"scale": 2}},
    {"name": "lighting", "type": "WarpedLighting", "params": {"strength": 1.5, "sensitivity": 1.0, "scale": 2, "env_samples": 0, "material": "glossy"}},
    {"name": "unwarped", "type": "Shade", "params": {"env_samples": 0, "material": "glossy"}}
  ],
  "connections": ["gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth",
    "gbuffer.normal -> lighting.normal", "gbuffer.depth -> lighting.depth", "gbuffer.albedo -> lighting.albedo",
    "shape.curvature -> lighting.curvature",
    "gbuffer.normal -> unwarped.normal", "gbuffer.depth -> unwarped.depth", "gbuffer.albedo -> unwarped.albedo"],
  "outputs": ["lighting.color", "unwarped.color", "shape.curvature", "gbuffer.normal"]
})";

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
    const double n = double(a.size());
    double ma = 0, mb = 0;
    for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
    double cov = 0, va = 0, vb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        cov += (a[i] - ma) * (b[i] - mb);
        va += (a[i] - ma) * (a[i] - ma);
        vb += (b[i] - mb) * (b[i] - mb);
    }
    return cov / std::sqrt(va * vb);
}

using WarpImages = test::GpuTest;

TEST_F(WarpImages, DifferenceFollowsCurvatureAndStaysFinite) {
    const fs::path assets = test::sourceDir().parent_path() / "shared" / "assets";
    if (!fs::exists(assets)) GTEST_SKIP() << "../shared/assets is absent: no shared models and maps";
    std::vector<fs::path> models, maps;
    for (const auto& entry : fs::directory_iterator(assets / "models")) models.push_back(entry.path());
    for (const auto& entry : fs::directory_iterator(assets / "env"))
        if (entry.path().extension() == ".hdr" || entry.path().extension() == ".exr") maps.push_back(entry.path());
    std::sort(models.begin(), models.end());
    std::sort(maps.begin(), maps.end());
    const uint32_t width = 320, height = 240;
    NodeGraph nodes = NodeGraph::fromJson(nlohmann::json::parse(kGraph), "warp images graph");
    for (size_t i = 0; i < models.size(); ++i) {
        const fs::path& modelFile = models[i];
        const fs::path& mapFile = maps[i % maps.size()];
        SCOPED_TRACE(modelFile.filename().string() + " under " + mapFile.filename().string());
        const Scene scene = loadModel(modelFile.string());
        GpuScene gpuScene(context(), scene);
        auto environment = EnvironmentMap::load(context(), compiler(), mapFile);
        FrameInputs inputs;
        inputs.scene = &gpuScene;
        inputs.environment = environment.get();
        inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, float(width) / height);
        RenderGraph graph(context());
        graph.setOutputExtent({width, height});
        nodes.build(graph, context(), compiler(), inputs);
        graph.executeAndWait();
        auto read = [&](const char* slot) { return readImageRGBA32F(context(), graph.image(slot), graph.finalLayout(slot)); };
        const ImageRGBA32F warped = read("lighting.color"), unwarped = read("unwarped.color");
        const ImageRGBA32F curvature = read("shape.curvature"), normal = read("gbuffer.normal");
        std::vector<double> difference, magnitude;
        for (size_t p = 0; p < size_t(width) * height; ++p) {
            for (int c = 0; c < 4; ++c) {
                ASSERT_TRUE(std::isfinite(warped.texels[p * 4 + c])) << "pixel " << p;
                ASSERT_TRUE(std::isfinite(unwarped.texels[p * 4 + c])) << "pixel " << p;
            }
            if (normal.texels[p * 4 + 3] < 0.5f) continue;
            double d = 0;
            for (int c = 0; c < 3; ++c) d += std::abs(double(warped.texels[p * 4 + c]) - unwarped.texels[p * 4 + c]);
            difference.push_back(d);
            magnitude.push_back(std::abs(curvature.texels[p * 4]));  // |kappa_u|, the larger one
        }
        ASSERT_GT(difference.size(), 500u) << "the model covers the image";
        const double r = correlation(difference, magnitude);
        std::printf("%s under %s: correlation of |warped - unwarped| with |kappa| = %.3f\n",
                    modelFile.filename().string().c_str(), mapFile.filename().string().c_str(), r);
        EXPECT_GT(r, 0.0);
    }
}

}  // namespace
}  // namespace lw
