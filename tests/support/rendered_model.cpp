#include "rendered_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "lightwarp/camera.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/render_graph.hpp"
#include "lightwarp/scene.hpp"
#include "screen_node_run.hpp"

namespace lw::test {

RenderedValues renderModel(Context& context, ShaderCompiler& compiler, const NodeGraph& nodes, const char* model,
                           const std::string& valueOutput, const std::string& coverageOutput,
                           const std::function<bool(const glm::vec4& coverage)>& covered,
                           const std::function<double(const glm::vec4& value, const glm::vec4& coverage)>& value) {
    const uint32_t width = 160, height = 120;
    const Scene scene = makeProceduralModel(model);
    GpuScene gpuScene(context, scene);
    FrameInputs inputs;
    inputs.scene = &gpuScene;
    inputs.camera = frameBounds(scene.bounds, Camera::Projection::Perspective, float(width) / height);
    RenderGraph graph(context);
    graph.setOutputExtent({width, height});
    nodes.build(graph, context, compiler, inputs);
    graph.compile();
    graph.executeAndWait();
    const std::vector<glm::vec4> values = readTexels(context, graph, valueOutput),
                                 coverage = readTexels(context, graph, coverageOutput);
    RenderedValues result{std::vector<double>(size_t(width) * height, std::nan("")), width, height};
    const int band = 3;
    for (int y = band; y < int(height) - band; ++y)
        for (int x = band; x < int(width) - band; ++x) {
            bool inside = true;
            for (int dy = -band; dy <= band && inside; ++dy)
                for (int dx = -band; dx <= band && inside; ++dx)
                    inside = covered(coverage[size_t(y + dy) * width + size_t(x + dx)]);
            const size_t p = size_t(y) * width + size_t(x);
            if (inside) result.values[p] = value(values[p], coverage[p]);
        }
    return result;
}

void expectConvexSphereAndConcaveBowl(const RenderedValues& sphere, const RenderedValues& bowl, double flat,
                                      const std::string& prefix, const std::string& quantity) {
    size_t counted = 0;
    double lowest = std::numeric_limits<double>::infinity();
    for (const double v : sphere.values)
        if (!std::isnan(v)) {
            ++counted;
            lowest = std::min(lowest, v);
        }
    EXPECT_GT(counted, 1000u);
    EXPECT_GT(lowest, flat) << "the sphere is convex everywhere";
    std::printf("%ssphere: %zu pixels, lowest %s %.4f\n", prefix.c_str(), counted, quantity.c_str(), lowest);

    size_t covered = 0;
    double cx = 0, cy = 0;
    for (uint32_t p = 0; p < bowl.values.size(); ++p)
        if (!std::isnan(bowl.values[p])) {
            ++covered;
            cx += p % bowl.width;
            cy += p / bowl.width;
        }
    ASSERT_GT(covered, 1000u);
    cx /= double(covered);
    cy /= double(covered);
    const double radius = 0.5 * std::sqrt(double(covered) / std::numbers::pi);
    counted = 0;
    double highest = -std::numeric_limits<double>::infinity();
    for (uint32_t p = 0; p < bowl.values.size(); ++p)
        if (!std::isnan(bowl.values[p]) && std::hypot(p % bowl.width - cx, p / bowl.width - cy) < radius) {
            ++counted;
            highest = std::max(highest, bowl.values[p]);
        }
    EXPECT_GT(counted, 200u);
    EXPECT_LT(highest, flat) << "the inside of the bowl is concave everywhere";
    std::printf("%sbowl: %zu pixels, highest %s %.4f\n", prefix.c_str(), counted, quantity.c_str(), highest);
}

}  // namespace lw::test
