// ScreenCavity (Blender Workbench's screen-space cavity, docs/techniques.md): the GPU node
// against a double-precision evaluation of Blender's published formula on random G-buffers,
// the sign on a rendered sphere (ridge) and bowl (valley), no value across a depth edge, and
// the C++ twin (lightwarp/cavity.hpp) against the same independent formula.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "curvature_scenes.hpp"
#include "gpu_test.hpp"
#include "lightwarp/cavity.hpp"
#include "lightwarp/node_graph.hpp"
#include "random_gbuffer.hpp"
#include "rendered_model.hpp"
#include "screen_node_run.hpp"

namespace lw {
namespace {

using reference::GBufferView;
using test::Seeded;

// Blender's formula (METHOD.md section 5; workbench_curvature_lib.glsl) written out again in
// double, apart from lightwarp/cavity.hpp, so that the twin is tested and not its copy.
struct Formula {
    double ridge = 1.0, valley = 1.0;

    static double soft(double x, double k) { return x < 0.5 / k ? x * (1.0 - x * k) : 0.25 / k; }
    double ridgeK() const { return 0.5 / std::max(ridge * ridge, 1e-4); }
    double valleyK() const { return 0.7 / std::max(valley * valley, 1e-4); }
    double curvature(double d) const { return d >= 0.0 ? 2.0 * soft(d, ridgeK()) : -2.0 * soft(-d, valleyK()); }
    static double factor(double curvature) { return std::clamp(1.0 + curvature, 0.0, 4.0); }
};

struct CavityParams {
    Formula formula;
    int offset = 1;
    double depthEdge = 0.05;
    // As the node declares them; the shader sees them as floats.
    nlohmann::json json() const {
        return {{"ridge", formula.ridge}, {"valley", formula.valley}, {"offset", offset}, {"depth_edge", depthEdge}};
    }
};

// The reference divergence at (i, j): none over the background, nor unless the neighbours
// `offset` away up (the row above), down, right and left are all inside the image, covered
// and within the relative depth edge of the pixel.
std::optional<double> referenceDivergence(const GBufferView& g, const CavityParams& params, int i, int j) {
    const auto at = [&](int x, int y) { return size_t(y) * g.width + size_t(x); };
    const auto covered = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < int(g.width) && y < int(g.height) && g.normalCoverage[at(x, y)].w > 0.5f &&
               g.depth[at(x, y)] > 0.0f;
    };
    if (!covered(i, j)) return std::nullopt;
    const double centre = g.depth[at(i, j)];
    const int o = params.offset;
    const int neighbours[4][2] = {{i, j - o}, {i, j + o}, {i + o, j}, {i - o, j}};
    for (const auto& [x, y] : neighbours) {
        if (!covered(x, y)) return std::nullopt;
        const double depth = g.depth[at(x, y)];
        if (std::abs(depth - centre) >= double(float(params.depthEdge)) * std::min(depth, centre)) return std::nullopt;
    }
    return (double(g.normalCoverage[at(i, j - o)].y) - g.normalCoverage[at(i, j + o)].y) +
           (double(g.normalCoverage[at(i + o, j)].x) - g.normalCoverage[at(i - o, j)].x);
}

// The normals as the GPU reads them (RGBA16F).
GBufferView halfNormals(GBufferView g) { return test::halfPrecisionNormals(std::move(g)); }

// One ScreenCavity node on the G-buffer and a colour image.
test::ScreenNodeRun cavityRun(Context& context, ShaderCompiler& compiler, const GBufferView& g,
                              const std::vector<glm::vec4>& color) {
    return test::ScreenNodeRun(context, compiler, "ScreenCavity", "cavity", g, {{"color", "lit.color", color}});
}

using ScreenCavityTest = test::GpuTest;

// Blocks of random size, each background or one of three depth layers a factor 2 apart
// (always an edge), with a depth jitter of at most 1 % (never one) and normals tilted by a
// block's random amount, so that divergences fall on both sides of the soft clamp's knee;
// isolated background pixels inside.
const test::BlockRule cavityBlocks{3, [](int layer) { return 100.0 * std::exp2(layer); },
                                   [](Seeded& random) { return random.uniform(0.02, 3.0); }};

// Per pixel within 1e-5 x max(1, |expected|): the GPU reads exactly the values the reference
// reads (half normals, float depths), so only float arithmetic on values up to 16 differs, a
// few ulps; a wrong sign, constant, neighbour or edge changes a value by far more.
TEST_F(ScreenCavityTest, MatchesBlendersFormulaOnRandomBuffers) {
    Seeded random;
    const auto [g, colors] = test::randomScreenInputs(random, cavityBlocks, 4.0);
    const uint32_t width = g.width, height = g.height;
    test::ScreenNodeRun run = cavityRun(context(), compiler(), g, colors);
    for (int round = 0; round < 4; ++round) {
        // The defaults, the largest factors (whose colour factor clamps at 0 and 4), random ones.
        CavityParams params;
        if (round == 1) params.formula = {2.0, 2.0};
        if (round > 1)
            params = {{random.uniform(0.1, 1.5), random.uniform(0.1, 1.5)}, int(random.uniform(1, 4)), random.uniform(0.02, 0.5)};
        SCOPED_TRACE(params.json().dump());
        const std::vector<glm::vec4> gpu = run.run(params.json());
        // The shader sees the factors as floats.
        const Formula formula{double(float(params.formula.ridge)), double(float(params.formula.valley))};
        size_t ridges = 0, valleys = 0, saturated = 0, clamped = 0, zero = 0;
        double worst = 0.0;
        for (uint32_t j = 0; j < height; ++j)
            for (uint32_t i = 0; i < width; ++i) {
                const size_t p = size_t(j) * width + i;
                const std::optional<double> d = referenceDivergence(g, params, int(i), int(j));
                const double curvature = d ? formula.curvature(*d) : 0.0;
                const double factor = Formula::factor(curvature);
                ++(curvature > 0 ? ridges : curvature < 0 ? valleys : zero);
                if (d && (*d >= 0.5 / formula.ridgeK() || -*d >= 0.5 / formula.valleyK())) ++saturated;
                if (factor == 0.0 || factor == 4.0) ++clamped;
                for (int c = 0; c < 3; ++c) {
                    const double want = double(colors[p][c]) * factor;
                    const double error = std::abs(gpu[p][c] - want) / std::max(1.0, std::abs(want));
                    worst = std::max(worst, error);
                    ASSERT_LT(error, 1e-5) << "pixel " << i << "," << j << " channel " << c << ": gpu " << gpu[p][c]
                                           << ", formula " << want << " (curvature " << curvature << ")";
                }
                ASSERT_EQ(gpu[p].a, colors[p].a) << "alpha at " << i << "," << j;
            }
        // A pixel counts only with its four neighbours `offset` away on its own surface, so the
        // blocks' usable interiors, and the counts, shrink about as 1 / offset^2.
        const size_t area = size_t(params.offset) * params.offset;
        EXPECT_GT(ridges, 50u / area);
        EXPECT_GT(valleys, 50u / area);
        if (round == 1) {
            EXPECT_GT(clamped, 10u) << "the colour factor at 0 or 4";
        } else {
            EXPECT_GT(saturated, 10u / area) << "past the soft clamp's knee";
        }
        EXPECT_GT(zero, 50u) << "edges and background";
        std::printf("%s: %zu ridge, %zu valley (%zu past the knee, %zu clamped), %zu zero pixels, worst relative error %.1e\n",
                    params.json().dump().c_str(), ridges, valleys, saturated, clamped, zero, worst);
    }
}

// Two flat surfaces side by side at depths 100 (left) and 150, their normals leaning apart
// (x = -0.6 and 0.6): only the pixels within `offset` of the contour see both, and none gets
// a value at the default edge (a 50 % jump); each gets the saturated ridge once `depth_edge`
// joins the surfaces.
TEST_F(ScreenCavityTest, NoValueAcrossADepthEdge) {
    const uint32_t width = 48, height = 40;
    const GBufferView g = halfNormals(test::makeGBuffer(width, height, [](double x, double) {
        return std::optional<test::SurfacePoint>({{x < 0 ? -0.6 : 0.6, 0.0, 0.8}, x < 0 ? 100.0 : 150.0});
    }));
    const std::vector<glm::vec4> ones(g.depth.size(), glm::vec4(1.0f));
    test::ScreenNodeRun run = cavityRun(context(), compiler(), g, ones);
    for (const int offset : {1, 3}) {
        SCOPED_TRACE(offset);
        CavityParams params;
        params.offset = offset;
        const std::vector<glm::vec4> cut = run.run(params.json());
        params.depthEdge = 0.6;
        const std::vector<glm::vec4> joined = run.run(params.json());
        const int contour = int(width / 2);  // the first column of the right surface
        for (int j = offset; j + offset < int(height); ++j)
            for (int i = offset; i + offset < int(width); ++i) {
                const size_t p = size_t(j) * width + size_t(i);
                const bool seesBoth = i < contour ? i + offset >= contour : i - offset < contour;
                EXPECT_EQ(cut[p], glm::vec4(1.0f)) << i << "," << j;
                // d = 1.2, past the default ridge's knee: curvature 1.
                EXPECT_EQ(joined[p], seesBoth ? glm::vec4(2.0f, 2.0f, 2.0f, 1.0f) : glm::vec4(1.0f)) << i << "," << j;
            }
    }
}

// The G-buffer of a built-in model through GBuffer -> ScreenCavity, the albedo as the colour,
// so that the output over the albedo is the cavity factor. Pixels whose 7 x 7 neighbourhood is
// covered (away from the silhouette, where Blender's rule would cut too).
test::RenderedValues renderedFactors(Context& context, ShaderCompiler& compiler, const char* model) {
    const NodeGraph nodes = NodeGraph::fromJson(nlohmann::json::parse(R"({
      "nodes": [{"name": "gbuffer", "type": "GBuffer"}, {"name": "cavity", "type": "ScreenCavity"}],
      "connections": ["gbuffer.normal -> cavity.normal", "gbuffer.depth -> cavity.depth", "gbuffer.albedo -> cavity.color"],
      "outputs": ["cavity.color", "gbuffer.albedo"]})"),
                                                "cavity graph");
    return test::renderModel(
        context, compiler, nodes, model, "cavity.color", "gbuffer.albedo",
        [](const glm::vec4& albedo) { return albedo.r > 0.0f; },
        [](const glm::vec4& shaded, const glm::vec4& albedo) { return double(shaded.r / albedo.r); });
}

// A factor above 1 brightens (a ridge), below 1 darkens (a valley).
TEST_F(ScreenCavityTest, ASphereIsARidgeAndABowlAValley) {
    test::expectConvexSphereAndConcaveBowl(renderedFactors(context(), compiler(), "sphere"),
                                           renderedFactors(context(), compiler(), "bowl"), 1.0, "", "factor");
}

// The twin against the formula written out above, in double and float, over the linear part,
// the knee and the saturated part; the soft clamp is continuous and flat at its knee, and the
// curvature saturates at ridge^2 and -valley^2 / 1.4.
TEST(CavityMath, TwinMatchesBlendersFormula) {
    Seeded random;
    for (int n = 0; n < 2000; ++n) {
        const Formula formula{random.uniform(0.0, 2.0), random.uniform(0.0, 2.0)};
        const double d = random.uniform(-3.0, 3.0);
        const double kr = cavityRidgeControl(formula.ridge), kv = cavityValleyControl(formula.valley);
        ASSERT_DOUBLE_EQ(kr, formula.ridgeK());
        ASSERT_DOUBLE_EQ(kv, formula.valleyK());
        const double want = formula.curvature(d);
        ASSERT_DOUBLE_EQ(cavityCurvature(d, kr, kv), want) << "d " << d;
        ASSERT_NEAR(cavityCurvature(float(d), float(kr), float(kv)), want, 1e-6 * std::max(1.0, std::abs(want)));
        ASSERT_DOUBLE_EQ(cavityShading(want), Formula::factor(want));
    }
    for (const double k : {0.25, 0.5, 0.7, 12.5, 5000.0}) {
        const double knee = 0.5 / k, eps = 1e-7 * knee;
        EXPECT_NEAR(cavitySoftClamp(knee - eps, k), 0.25 / k, 1e-12 / k) << "continuous at the knee, k " << k;
        EXPECT_EQ(cavitySoftClamp(knee, k), 0.25 / k);
        EXPECT_NEAR((cavitySoftClamp(knee, k) - cavitySoftClamp(knee - eps, k)) / eps, 0.0, 1e-6) << "flat at the knee";
        EXPECT_EQ(cavitySoftClamp(10 * knee, k), 0.25 / k);
        EXPECT_NEAR((cavitySoftClamp(1e-9 * knee, k)) / (1e-9 * knee), 1.0, 1e-8) << "slope 1 at 0";
    }
    for (const double factor : {0.3, 1.0, 1.7}) {
        EXPECT_DOUBLE_EQ(cavityCurvature(100.0, cavityRidgeControl(factor), 1.0), factor * factor);
        EXPECT_DOUBLE_EQ(cavityCurvature(-100.0, 1.0, cavityValleyControl(factor)), -factor * factor / 1.4);
    }
    EXPECT_EQ(cavityCurvature(0.0, 1.0, 1.0), 0.0);
    EXPECT_EQ(cavityShading(-1.5), 0.0);
    EXPECT_EQ(cavityShading(3.5), 4.0);
    EXPECT_EQ(cavityShading(0.25), 1.25);
    EXPECT_EQ(cavityRidgeControl(0.0), 5000.0) << "a zero factor stays finite";
    EXPECT_EQ(cavityDivergence(0.5, -0.25, 0.125, -0.5), 1.375);
}

}  // namespace
}  // namespace lw
