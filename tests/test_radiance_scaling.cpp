// RadianceScaling (radiance scaling as MeshLab's filter computes it, docs/techniques.md): the
// GPU node against a double-precision evaluation of MeshLab's published formula on random
// G-buffers, for every display and invert, the radiance display with and without an exposure
// input and the lit spheres among them; the scaling function's identities; the sign of
// the curvature on a rendered sphere (convex) and bowl (concave), for both sources, and its
// value on analytic spheres, cylinders and a saddle; the `analysis` source against its
// curvature input; lit-sphere images from files against analytic images; the errors of a
// missing curvature input, of a zero light and of unusable sphere files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>

#include "curvature_scenes.hpp"
#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/node.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/radiance_scaling.hpp"
#include "lightwarp/render_graph.hpp"
#include "random_gbuffer.hpp"
#include "rendered_model.hpp"
#include "screen_node_run.hpp"
#include "tone_map.hpp"

namespace lw {
namespace {

using reference::GBufferView;
using test::Seeded;

// MeshLab's formula (METHOD.md section 5) written out again in double, apart from
// lightwarp/radiance_scaling.hpp, so that the twin is tested and not its copy.
namespace meshlab {

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}
glm::dvec2 gradient(const glm::dvec3& n) { return -glm::dvec2(n.x, n.y) * std::pow(1.0 / std::max(n.z, 0.01), 0.4); }
double curvature(double c0, double enhancement) { return std::clamp(std::tanh(c0 * 15.0 * enhancement / 3.11622), -1.0, 1.0); }
double scaling(double s, double beta) {
    const double a = 0.1, eb = std::exp(-beta);
    return (a * eb + s * (1.0 - a - a * eb)) / (a + s * (eb - a - a * eb));
}
// lightwarp's colours for MeshLab's three classes (docs/techniques.md).
const glm::dvec3 kPaleYellow(1.0, 0.95, 0.6);
// The coloured descriptor past its near-flat threshold: pale yellow towards blue (convex) or red.
glm::dvec3 tintedDescriptor(double c) {
    const glm::dvec3 blue(0.1, 0.25, 1.0), red(1.0, 0.15, 0.1);
    return glm::mix(kPaleYellow, c > 0.0 ? blue : red, std::min(4.0 * std::abs(c), 1.0));
}
glm::dvec3 colorDescriptor(double c) { return std::abs(c) < 0.02 ? kPaleYellow : tintedDescriptor(c); }

}  // namespace meshlab

// lightwarp's procedural lit spheres (docs/techniques.md) written out again in double, from the
// normal n itself: at uv = n.xy / 2 + 1/2 the sphere's normal is n.xy with the z that makes it
// a unit vector, pulled onto the rim where |n.xy| > 1.
namespace spheres {

glm::dvec3 clay(const glm::dvec3& n, const glm::dvec3& base, double highlight) {
    glm::dvec2 xy(n.x, n.y);
    if (glm::length(xy) > 1.0) xy = glm::normalize(xy);
    const glm::dvec3 m(xy, std::sqrt(std::max(0.0, 1.0 - xy.x * xy.x - xy.y * xy.y)));
    const glm::dvec3 l(-0.48, 0.6, 0.64), h = glm::normalize(l + glm::dvec3(0.0, 0.0, 1.0));
    return base * (0.25 + 0.75 * std::max(glm::dot(m, l), 0.0)) + highlight * std::pow(std::max(glm::dot(m, h), 0.0), 24.0);
}
glm::dvec3 convex(const glm::dvec3& n) { return clay(n, {0.82, 0.56, 0.4}, 0.3); }
glm::dvec3 concave(const glm::dvec3& n) { return clay(n, {0.36, 0.46, 0.62}, 0.1); }
// The convex sphere's share from the transition curvature c_t.
double convexShare(double ct) { return meshlab::smoothstep(0.3, 0.7, ct / 2.0 + 0.5); }

}  // namespace spheres

// Rec. 709 luminance, the ToneMap's meter's (docs/tone_map.md).
double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b; }

struct Settings {
    double enhancement = 0.5;
    bool invert = false;
    std::string display = "lambert";
    bool doubleSided = false;
    glm::dvec3 light{-0.3, 0.3, 1.0};
    double lightIntensity = 1.0;
    double analysisScale = 2.0;
    double transition = 0.5;
    std::string litSpheres = "pair";
    std::string curvatureForm = "mean";
    nlohmann::json json() const {
        return {{"enhancement", enhancement},
                {"invert", invert},
                {"display", display},
                {"double_sided", doubleSided},
                {"light", {light.x, light.y, light.z}},
                {"light_intensity", lightIntensity},
                {"analysis_scale", analysisScale},
                {"transition", transition},
                {"lit_spheres", litSpheres},
                {"curvature_form", curvatureForm}};
    }
};

// Whether a neighbour's normalized depth difference falls in the silhouette weight's
// transition (3-4 %), where w takes values strictly between its steps.
bool inTransition(const GBufferView& g, int i, int j) {
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int x = i + dx, y = j + dy;
            if (x < 0 || y < 0 || x >= int(g.width) || y >= int(g.height)) continue;
            const double difference = std::abs(g.depth[size_t(y) * g.width + x] / g.depth[size_t(j) * g.width + i] - 1.0);
            if (difference > 0.0301 && difference < 0.0399) return true;
        }
    return false;
}

// The reference at (i, j) of a G-buffer, from the formula: nothing over the background; the
// colour and the curvature c otherwise. Neighbours outside the image clamp to its edge; the
// normalized depth of a neighbour is its linear depth over the pixel's. With `curvature`
// (kappa_u, kappa_v per pixel) c comes from the analysis instead of the gradient buffer.
struct ReferencePixel {
    glm::dvec3 color;
    double c;
};
std::optional<ReferencePixel> reference(const GBufferView& g, const std::vector<glm::vec4>& albedo, const Settings& settings,
                                        int i, int j, const std::vector<glm::vec4>* curvature = nullptr) {
    const auto at = [&](int x, int y) {
        return size_t(std::clamp(y, 0, int(g.height) - 1)) * g.width + size_t(std::clamp(x, 0, int(g.width) - 1));
    };
    const glm::dvec3 n(g.normalCoverage[at(i, j)]);
    const double depth = g.depth[at(i, j)];
    if (!(g.normalCoverage[at(i, j)].w > 0.5f && depth > 0.0)) return std::nullopt;
    double w = 0.0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if (dx != 0 || dy != 0) {
                const double normalized = g.depth[at(i + dx, j + dy)] / depth;  // the pixel's depth is 1
                w += meshlab::smoothstep(0.96, 0.97, std::max(1.0 - std::abs(normalized - 1.0), 0.9)) / 8.0;
            }
    const float e = float(settings.enhancement);
    double c;
    if (curvature) {
        const glm::vec4 kappa = (*curvature)[at(i, j)];
        const double scale = std::max(double(float(settings.analysisScale)), 1.0);
        double c0 = (double(kappa.x) + kappa.y) * scale;
        const glm::dvec2 screen(glm::dvec3(glm::vec3(settings.light)));
        if (settings.curvatureForm == "anisotropic" && glm::length(screen) > 1e-6) {
            // The normal curvature along t = the light's screen direction: t^T K t, K = kappa_u u
            // u^T + kappa_v v v^T, times 2 (a round point's c0 is the mean form's).
            const glm::dvec2 t = glm::normalize(screen), u(kappa.z, kappa.w), v(-u.y, u.x);
            const glm::dmat2 tensor = double(kappa.x) * glm::outerProduct(u, u) + double(kappa.y) * glm::outerProduct(v, v);
            c0 = 2.0 * glm::dot(t, tensor * t) * scale;
        }
        c = meshlab::curvature(c0, e) * 0.5;
    } else {
        const auto gradientAt = [&](int x, int y) { return meshlab::gradient(glm::dvec3(g.normalCoverage[at(x, y)])); };
        // Rows count from the top: y + 1 (up) is row j - 1.
        const double hxx = gradientAt(i + 1, j).x - gradientAt(i - 1, j).x;
        const double hyy = gradientAt(i, j - 1).y - gradientAt(i, j + 1).y;
        c = meshlab::curvature(-(hxx + hyy) / 2.0, e) * std::max(w - 0.5, 0.0);
    }
    if (settings.invert) c = -c;
    if (settings.display == "descriptor_color") return ReferencePixel{meshlab::colorDescriptor(c), c};
    if (settings.display == "descriptor_grey") return ReferencePixel{glm::dvec3(std::clamp(c / 2 + 0.5 - (1 - w), 0.0, 1.0)), c};
    const glm::dvec3 l = glm::normalize(glm::dvec3(glm::vec3(settings.light)));
    const double cosine = glm::dot(n, l);
    const double s = settings.doubleSided ? std::abs(cosine) : std::max(cosine, 0.0);
    return ReferencePixel{glm::dvec3(albedo[at(i, j)]) * double(float(settings.lightIntensity)) * s * meshlab::scaling(s, c), c};
}

// One RadianceScaling node on the G-buffer, an albedo image and, when given, a curvature
// image (curvature_source = analysis).
test::ScreenNodeRun radianceRun(Context& context, ShaderCompiler& compiler, const GBufferView& g,
                                const std::vector<glm::vec4>& albedo, const std::vector<glm::vec4>* curvature = nullptr) {
    std::vector<test::ScreenImage> images{{"albedo", "gbuffer.albedo", albedo}};
    nlohmann::json setupParams = nlohmann::json::object();
    if (curvature) {
        images.push_back({"curvature", "shape.curvature", *curvature});
        setupParams["curvature_source"] = "analysis";
    }
    return test::ScreenNodeRun(context, compiler, "RadianceScaling", "scaling", g, images, setupParams);
}

// One RadianceScaling node with the `color` input `color` and, given an EV, the `exposure`
// input: a ToneMap's record of that EV.
test::ScreenNodeRun colorInputRun(Context& context, ShaderCompiler& compiler, const GBufferView& g,
                                  const std::vector<glm::vec4>& albedo, const std::vector<glm::vec4>& color,
                                  std::optional<double> ev) {
    const ExposureRecord record{float(ev.value_or(0.0)), 0.5f, 100u, uint32_t(ExposureSource::CoveredPixels)};
    std::vector<test::ScreenBuffer> buffers;
    if (ev) buffers.push_back({"exposure", "unwarped_tonemap.exposure", std::as_bytes(std::span(&record, 1))});
    return test::ScreenNodeRun(context, compiler, "RadianceScaling", "scaling", g,
                               {{"albedo", "gbuffer.albedo", albedo}, {"color", "unwarped.color", color}},
                               nlohmann::json::object(), buffers);
}

// Random linear radiance over six stops, as a lit image spans them: a random colour in [0, 1)
// per channel times 2^u, u uniform in [-3, 3], so that at any EV in [-2, 2] some pixels' s
// clamps at 1 and others' stays inside (0, 1); alpha in [0, 1).
std::vector<glm::vec4> randomRadiance(Seeded& random, size_t count) {
    std::vector<glm::vec4> texels = test::randomVec4s(random, count, 1.0);
    for (glm::vec4& texel : texels) {
        const float scale = float(std::exp2(random.uniform(-3.0, 3.0)));
        texel = glm::vec4(glm::vec3(texel) * scale, texel.a);
    }
    return texels;
}

// The radiance display at a covered pixel of curvature c: the input colour times sigma(s, c),
// s its luminance times the exposure factor clamped to [0, 1]; the input's alpha.
glm::dvec4 radianceDisplayed(const glm::vec4& color, double exposureScale, double c) {
    const double s = std::clamp(exposureScale * luminance(glm::dvec3(color)), 0.0, 1.0);
    return {glm::dvec3(color) * meshlab::scaling(s, c), color.a};
}

// A G-buffer facing the viewer everywhere at one depth: w = 1, no silhouette.
GBufferView flatGBuffer(uint32_t width, uint32_t height) {
    return test::makeGBuffer(width, height, [](double, double) {
        return std::optional<test::SurfacePoint>({{0.0, 0.0, 1.0}, 100.0});
    });
}

using RadianceScalingTest = test::GpuTest;

// Blocks of random size, each background or one of four depth layers 3.5 % apart (so that
// neighbouring layers fall in the silhouette weight's 3-4 % transition, the others beyond
// it), with a depth jitter of at most 0.5 % and normals tilted by a block's random amount,
// some nearly edge-on (n.z under the gradient buffer's 0.01 floor); isolated background
// pixels inside.
const test::BlockRule scalingBlocks{
    4, [](int layer) { return 100.0 * std::pow(1.035, layer); },
    [](Seeded& random) { return random.uniform(0, 1) < 0.15 ? 500.0 : random.uniform(0.02, 1.5); }};

// Per channel within 2e-5 x max(1, |expected|). The GPU reads exactly the values the
// reference reads (half normals, float depths and albedo), so only float arithmetic differs:
// a few ulps in pow, tanh and exp, which the silhouette weight's smoothstep (slope 150 over
// its 0.01 band) and the 15 e / 3.11622 gain (up to 4.8) amplify to ~1e-5 at worst. Near-flat
// pixels within 1e-4 of the coloured descriptor's 0.02 threshold may match either side's colour
// (float rounding may put them on either side). A wrong sign, constant, neighbour or weight
// moves values by far more. Each class must be present in every draw (the counts' bounds are
// below what 500 fresh seeds drew).
TEST_F(RadianceScalingTest, MatchesMeshLabsFormulaOnRandomBuffers) {
    Seeded random;
    auto [g, albedo] = test::randomScreenInputs(random, scalingBlocks, 1.0);
    const uint32_t width = g.width, height = g.height;
    // Some draws put no two neighbouring blocks on adjacent layers: the top-left 8 x 4 pixels
    // always hold layers 0 and 1 side by side, in the silhouette weight's transition.
    for (uint32_t j = 0; j < 4; ++j)
        for (uint32_t i = 0; i < 8; ++i) {
            const size_t p = size_t(j) * width + i;
            if (g.normalCoverage[p].w == 0.0f) g.normalCoverage[p] = glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
            g.depth[p] = float(scalingBlocks.depth(i < 4 ? 0 : 1));
        }
    test::ScreenNodeRun run = radianceRun(context(), compiler(), g, albedo);
    for (const char* display : {"lambert", "descriptor_color", "descriptor_grey"})
        for (const bool invert : {false, true})
            for (int round = 0; round < 2; ++round) {
                Settings settings;
                settings.display = display;
                settings.invert = invert;
                if (round == 1) {
                    settings.enhancement = random.uniform(0.05, 1.0);
                    settings.doubleSided = true;
                    settings.light = {random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)};
                    settings.lightIntensity = random.uniform(0.5, 4.0);
                }
                SCOPED_TRACE(settings.json().dump());
                const std::vector<glm::vec4> gpu = run.run(settings.json());
                size_t convex = 0, concave = 0, flat = 0, background = 0, nearThreshold = 0, partial = 0, transition = 0;
                double worst = 0.0;
                for (uint32_t j = 0; j < height; ++j)
                    for (uint32_t i = 0; i < width; ++i) {
                        const size_t p = size_t(j) * width + i;
                        const std::optional<ReferencePixel> want = reference(g, albedo, settings, int(i), int(j));
                        if (!want) {
                            ++background;
                            ASSERT_EQ(gpu[p], glm::vec4(0.0f)) << "background at " << i << "," << j;
                            continue;
                        }
                        ++(want->c > 0.02 ? convex : want->c < -0.02 ? concave : flat);
                        if (std::abs(want->c) > 0.001 && std::abs(want->c) < 0.45) ++partial;
                        if (inTransition(g, int(i), int(j))) ++transition;
                        // Within 1e-4 of the coloured descriptor's 0.02 threshold, float rounding may put the
                        // GPU's c on the other side: that side's colour is right too.
                        glm::dvec3 expected = want->color;
                        if (settings.display == "descriptor_color" && std::abs(std::abs(want->c) - 0.02) < 1e-4) {
                            ++nearThreshold;
                            const glm::dvec3 other =
                                std::abs(want->c) < 0.02 ? meshlab::tintedDescriptor(want->c) : meshlab::kPaleYellow;
                            const auto distance = [&](const glm::dvec3& c) {
                                return std::max({std::abs(gpu[p].r - c.r), std::abs(gpu[p].g - c.g), std::abs(gpu[p].b - c.b)});
                            };
                            if (distance(other) < distance(expected)) expected = other;
                        }
                        for (int k = 0; k < 3; ++k) {
                            const double error = std::abs(gpu[p][k] - expected[k]) / std::max(1.0, std::abs(expected[k]));
                            worst = std::max(worst, error);
                            ASSERT_LT(error, 2e-5) << "pixel " << i << "," << j << " channel " << k << ": gpu " << gpu[p][k]
                                                   << ", formula " << expected[k] << " (c " << want->c << ")";
                        }
                        ASSERT_EQ(gpu[p].a, 1.0f) << "coverage at " << i << "," << j;
                    }
                EXPECT_GT(convex, 50u);
                EXPECT_GT(concave, 50u);
                EXPECT_GT(flat, 10u) << "edges and near-flat blocks";
                EXPECT_GT(background, 10u);
                EXPECT_GT(partial, 50u) << "curvatures short of saturation";
                EXPECT_GT(transition, 5u) << "neighbours in the silhouette weight's transition";
                std::printf(
                    "%s: %zu convex, %zu concave, %zu flat (%zu at the descriptor's threshold), %zu background, %zu in "
                    "the weight's transition; worst relative error %.1e\n",
                    settings.json().dump().c_str(), convex, concave, flat, nearThreshold, background, transition, worst);
            }
}

// The radiance display (`color` input: randomRadiance)
// on the random G-buffers, without and with an `exposure` input of a random EV, each with and
// without invert at a random enhancement: per covered pixel the input times sigma(s, c), s =
// clamp(2^EV luminance, 0, 1), within the Lambert display's 2e-5 x max(1, |value|) (sigma's
// inputs are those of that display, plus exp2 and a dot product in float); the alpha and every
// background pixel exactly the input's. Pixels with s clamped at 1 (> 10: about 3 % of the
// smallest image at EV -2), with s inside (0, 1), and
// with either sign of c must all be present.
TEST_F(RadianceScalingTest, RadianceDisplayMatchesTheFormulaOnRandomBuffers) {
    Seeded random;
    const auto [g, albedo] = test::randomScreenInputs(random, scalingBlocks, 1.0);
    const std::vector<glm::vec4> color = randomRadiance(random, g.depth.size());
    const double ev = random.uniform(-2.0, 2.0);
    for (const bool exposed : {false, true}) {
        test::ScreenNodeRun run =
            colorInputRun(context(), compiler(), g, albedo, color, exposed ? std::optional(ev) : std::nullopt);
        const double exposureScale = exposed ? std::exp2(double(float(ev))) : 1.0;
        for (const bool invert : {false, true}) {
            Settings settings;
            settings.display = "radiance";
            settings.invert = invert;
            settings.enhancement = random.uniform(0.05, 1.0);
            SCOPED_TRACE(settings.json().dump() + (exposed ? ", EV " + std::to_string(ev) : ", no exposure input"));
            const std::vector<glm::vec4> gpu = run.run(settings.json());
            size_t background = 0, saturated = 0, partial = 0, convex = 0, concave = 0;
            double worst = 0.0;
            for (uint32_t j = 0; j < g.height; ++j)
                for (uint32_t i = 0; i < g.width; ++i) {
                    const size_t p = size_t(j) * g.width + i;
                    const std::optional<ReferencePixel> want = reference(g, albedo, settings, int(i), int(j));  // its c
                    if (!want) {
                        ++background;
                        ASSERT_EQ(gpu[p], color[p]) << "background passes through at " << i << "," << j;
                        continue;
                    }
                    const double exposedLuminance = exposureScale * luminance(glm::dvec3(color[p]));
                    ++(exposedLuminance > 1.0 ? saturated : partial);
                    if (want->c > 0.02) ++convex;
                    if (want->c < -0.02) ++concave;
                    const glm::dvec4 expected = radianceDisplayed(color[p], exposureScale, want->c);
                    for (int k = 0; k < 3; ++k) {
                        const double error = std::abs(gpu[p][k] - expected[k]) / std::max(1.0, std::abs(expected[k]));
                        worst = std::max(worst, error);
                        ASSERT_LT(error, 2e-5) << "pixel " << i << "," << j << " channel " << k << ": gpu " << gpu[p][k]
                                               << ", formula " << expected[k] << " (c " << want->c << ")";
                    }
                    ASSERT_EQ(gpu[p].a, color[p].a) << "alpha at " << i << "," << j;
                }
            EXPECT_GT(background, 10u);
            EXPECT_GT(saturated, 10u) << "s clamped at 1";
            EXPECT_GT(partial, 50u) << "s inside (0, 1)";
            EXPECT_GT(convex, 50u);
            EXPECT_GT(concave, 50u);
            std::printf(
                "%s, %s: %zu background, %zu saturated, %zu partial, %zu convex, %zu concave; worst relative "
                "error %.1e\n",
                settings.json().dump().c_str(), exposed ? ("EV " + std::to_string(ev)).c_str() : "no exposure input", background,
                saturated, partial, convex, concave, worst);
        }
    }
}

// At enhancement 0, c = 0 and sigma = 1 exactly (its form 1 + (1 - e^-beta) (...)), so the
// radiance display returns its input bit for bit, covered or not, with and without exposure.
TEST_F(RadianceScalingTest, RadianceDisplayAtEnhancementZeroReturnsItsInput) {
    Seeded random;
    const auto [g, albedo] = test::randomScreenInputs(random, scalingBlocks, 1.0);
    const std::vector<glm::vec4> color = randomRadiance(random, g.depth.size());
    for (const std::optional<double> ev : {std::optional<double>(), std::optional(random.uniform(-2.0, 2.0))}) {
        test::ScreenNodeRun run = colorInputRun(context(), compiler(), g, albedo, color, ev);
        for (const bool invert : {false, true}) {
            Settings settings;
            settings.display = "radiance";
            settings.invert = invert;
            settings.enhancement = 0.0;
            SCOPED_TRACE(settings.json().dump() + (ev ? ", EV " + std::to_string(*ev) : ", no exposure input"));
            const std::vector<glm::vec4> gpu = run.run(settings.json());
            for (size_t p = 0; p < gpu.size(); ++p) ASSERT_EQ(gpu[p], color[p]) << "pixel " << p % g.width << "," << p / g.width;
        }
    }
}

// The lit_sphere display's settings at a random enhancement and `transition` in [0.4, 1] (from
// 0.4 on, |c_t| > 0.4, one sphere alone, at dozens of pixels in every draw), and the same
// settings with the transition as the enhancement: their reference's c is c_t.
std::pair<Settings, Settings> drawLitSphereSettings(Seeded& random, const char* litSpheres, bool invert) {
    Settings settings;
    settings.display = "lit_sphere";
    settings.litSpheres = litSpheres;
    settings.invert = invert;
    settings.enhancement = random.uniform(0.05, 1.0);
    settings.transition = random.uniform(0.4, 1.0);
    Settings atTransition = settings;
    atTransition.enhancement = settings.transition;
    return {settings, atTransition};
}

// The lit-sphere display on the random G-buffers, the pair and the convex sphere alone, with
// and without invert, at a random enhancement and transition: per covered pixel the spheres
// evaluated above from the normal, mixed by the convex share of c_t (the reference's c at the
// transition in place of the enhancement), times sigma(|colour|, c); background 0. Within
// 2e-5 + 1e-6 / max(m.z, 5e-4): the shader reads the sphere at uv = n.xy / 2 + 1/2 and
// recovers m.z = sqrt(1 - |2 uv - 1|^2) from it, whose float rounding (~1e-7 in |xy|^2) grows
// as 1 / m.z towards the rim (nearly edge-on normals). The pair must show pixels of the convex
// sphere alone, the concave sphere alone and mixes.
TEST_F(RadianceScalingTest, LitSphereDisplayMatchesTheProceduralSpheres) {
    Seeded random;
    const auto [g, albedo] = test::randomScreenInputs(random, scalingBlocks, 1.0);
    test::ScreenNodeRun run = radianceRun(context(), compiler(), g, albedo);
    for (const char* litSpheres : {"pair", "convex"})
        for (const bool invert : {false, true}) {
            const auto [settings, atTransition] = drawLitSphereSettings(random, litSpheres, invert);
            SCOPED_TRACE(settings.json().dump());
            const bool pair = settings.litSpheres == "pair";
            const std::vector<glm::vec4> gpu = run.run(settings.json());
            size_t convexOnly = 0, concaveOnly = 0, mixed = 0;
            double worst = 0.0;
            for (uint32_t j = 0; j < g.height; ++j)
                for (uint32_t i = 0; i < g.width; ++i) {
                    const size_t p = size_t(j) * g.width + i;
                    const std::optional<ReferencePixel> want = reference(g, albedo, settings, int(i), int(j));  // its c
                    if (!want) {
                        ASSERT_EQ(gpu[p], glm::vec4(0.0f)) << "background at " << i << "," << j;
                        continue;
                    }
                    const glm::dvec3 n(g.normalCoverage[p]);
                    const double share = pair ? spheres::convexShare(reference(g, albedo, atTransition, int(i), int(j))->c) : 1.0;
                    ++(share == 1.0 ? convexOnly : share == 0.0 ? concaveOnly : mixed);
                    const glm::dvec3 sphere = glm::mix(spheres::concave(n), spheres::convex(n), share);
                    const glm::dvec3 expected = sphere * meshlab::scaling(glm::length(sphere), want->c);
                    const double mz = std::sqrt(std::max(0.0, 1.0 - n.x * n.x - n.y * n.y));
                    const double tolerance = 2e-5 + 1e-6 / std::max(mz, 5e-4);
                    for (int k = 0; k < 3; ++k) {
                        const double error = std::abs(gpu[p][k] - expected[k]);
                        worst = std::max(worst, error / tolerance);
                        ASSERT_LT(error, tolerance)
                            << "pixel " << i << "," << j << " channel " << k << ": gpu " << gpu[p][k] << ", formula "
                            << expected[k] << " (c " << want->c << ", share " << share << ", m.z " << mz << ")";
                    }
                    ASSERT_EQ(gpu[p].a, 1.0f) << "coverage at " << i << "," << j;
                }
            if (pair) {
                EXPECT_GT(convexOnly, 10u) << "fewest in 284 earlier draws: 39";
                EXPECT_GT(concaveOnly, 10u) << "fewest in 284 earlier draws: 48";
                EXPECT_GT(mixed, 100u) << "fewest in 284 earlier draws: 495";
            } else {
                EXPECT_EQ(concaveOnly + mixed, 0u);
            }
            std::printf("%s: %zu convex sphere only, %zu concave only, %zu mixed; worst error %.2f of its tolerance\n",
                        settings.json().dump().c_str(), convexOnly, concaveOnly, mixed, worst);
        }
}

// Two analytic lit-sphere images, 64 x 64 EXR, linear in uv (uv.y up, row 0 at the top): the
// convex (u, v, 1/4), the concave (1 - u, 1/2, v). Their texels are multiples of 1/128, exact
// in the node's half floats, and bilinear filtering reproduces a linear function exactly, so
// the node must return the function at uv = n.xy / 2 + 1/2, clamped to the outer texel centres.
constexpr uint32_t kSphereSize = 64;
glm::dvec3 analyticSphere(glm::dvec2 uv, bool convex) {
    const double lowest = 0.5 / kSphereSize, highest = 1.0 - lowest;
    uv = glm::clamp(uv, glm::dvec2(lowest), glm::dvec2(highest));
    return convex ? glm::dvec3(uv.x, uv.y, 0.25) : glm::dvec3(1.0 - uv.x, 0.5, uv.y);
}
std::filesystem::path writeAnalyticSphere(const std::filesystem::path& directory, bool convex) {
    std::vector<float> texels;
    for (uint32_t y = 0; y < kSphereSize; ++y)
        for (uint32_t x = 0; x < kSphereSize; ++x) {
            const glm::dvec3 rgb = analyticSphere({(x + 0.5) / kSphereSize, 1.0 - (y + 0.5) / kSphereSize}, convex);
            texels.insert(texels.end(), {float(rgb.r), float(rgb.g), float(rgb.b), 1.0f});
        }
    const std::filesystem::path path = directory / (convex ? "convex.exr" : "concave.exr");
    writeImage(path, kSphereSize, kSphereSize, 4, texels, ImageEncoding::Float32);
    return path;
}

// The lit_sphere display with both spheres from files, against the analytic images at the
// formula's uv, mix and scaling, in double. The sampler's 8-bit sub-texel weights move a lookup
// by at most 1/256 of a texel's step (1/64 here), float arithmetic far less: 1e-4 x max(1,
// |expected|) covers both. A flipped uv.y, swapped spheres or a lookup at n instead of
// n / 2 + 1/2 move values by 0.1 to 1.
TEST_F(RadianceScalingTest, LitSphereImagesAreReadAtTheNormal) {
    Seeded random;
    const auto [g, albedo] = test::randomScreenInputs(random, scalingBlocks, 1.0);
    const std::filesystem::path directory = test::makeTempDir("lw_lit_sphere");
    const nlohmann::json files{{"convex_sphere", writeAnalyticSphere(directory, true).string()},
                               {"concave_sphere", writeAnalyticSphere(directory, false).string()}};
    test::ScreenNodeRun run(context(), compiler(), "RadianceScaling", "scaling", g, {{"albedo", "gbuffer.albedo", albedo}},
                            files);
    for (const char* litSpheres : {"pair", "convex"}) {
        const auto [settings, atTransition] = drawLitSphereSettings(random, litSpheres, false);
        SCOPED_TRACE(settings.json().dump());
        const bool pair = settings.litSpheres == "pair";
        const std::vector<glm::vec4> gpu = run.run(settings.json());
        size_t covered = 0;
        for (uint32_t j = 0; j < g.height; ++j)
            for (uint32_t i = 0; i < g.width; ++i) {
                const size_t p = size_t(j) * g.width + i;
                const std::optional<ReferencePixel> want = reference(g, albedo, settings, int(i), int(j));
                if (!want) continue;
                ++covered;
                const glm::dvec3 n(g.normalCoverage[p]);
                const glm::dvec2 uv = glm::dvec2(n.x, n.y) * 0.5 + 0.5;
                const double share = pair ? spheres::convexShare(reference(g, albedo, atTransition, int(i), int(j))->c) : 1.0;
                const glm::dvec3 sphere = glm::mix(analyticSphere(uv, false), analyticSphere(uv, true), share);
                const glm::dvec3 expected = sphere * meshlab::scaling(glm::length(sphere), want->c);
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(gpu[p][k], expected[k], 1e-4 * std::max(1.0, std::abs(expected[k])))
                        << "pixel " << i << "," << j << " channel " << k << " (uv " << uv.x << "," << uv.y << ", share " << share
                        << ", c " << want->c << ")";
            }
        EXPECT_GT(covered, g.depth.size() / 4);
    }
    std::filesystem::remove_all(directory);
}

// A sphere file that cannot be read, or is not square, is an error naming the node, the
// parameter and the file.
TEST_F(RadianceScalingTest, UnusableSphereFilesNameTheNodeTheParameterAndTheFile) {
    const GBufferView g = flatGBuffer(8, 8);
    const std::vector<glm::vec4> albedo(g.depth.size(), glm::vec4(1.0f));
    const std::filesystem::path directory = test::makeTempDir("lw_lit_sphere_errors");
    const std::filesystem::path wide = directory / "wide.png";
    writeImage(wide, 4, 2, std::vector<uint8_t>(4 * 2 * 4, 200));
    const std::filesystem::path missing = directory / "missing.png";
    for (const auto& [param, path, reason] :
         {std::tuple{"convex_sphere", missing, "cannot load"}, std::tuple{"concave_sphere", wide, "4x2, not square"}}) {
        try {
            test::ScreenNodeRun run(context(), compiler(), "RadianceScaling", "scaling", g,
                                    {{"albedo", "gbuffer.albedo", albedo}}, {{param, path.string()}});
            Settings settings;
            settings.display = "lit_sphere";
            run.run(settings.json());
            ADD_FAILURE() << param << ": no error";
        } catch (const Error& error) {
            const std::string message = error.what();
            for (const std::string& part :
                 {std::string("node 'scaling' (RadianceScaling)"), std::string(param), path.string(), std::string(reason)})
                EXPECT_NE(message.find(part), std::string::npos) << message << " lacks " << part;
        }
    }
    std::filesystem::remove_all(directory);
}

// The scaling function's identities (METHOD.md section 5) on the twin, in double and float:
// flat regions unchanged, e^beta at s = 1 and e^-beta at s = 0, monotone in s (rising for a
// convex beta > 0, falling for a concave one).
TEST(RadianceScalingMath, ScalingFunctionIdentities) {
    Seeded random;
    for (int n = 0; n < 500; ++n) {
        const double beta = random.uniform(-1.0, 1.0), s = random.uniform(0.0, 1.0);
        ASSERT_EQ(radianceScalingFunction(s, 0.0), 1.0) << "exactly, s " << s;
        ASSERT_EQ(radianceScalingFunction(float(s), 0.0f), 1.0f) << "exactly, s " << s;
        ASSERT_NEAR(radianceScalingFunction(1.0, beta), std::exp(beta), 1e-15 * std::exp(beta)) << "beta " << beta;
        ASSERT_NEAR(radianceScalingFunction(0.0, beta), std::exp(-beta), 1e-15 * std::exp(-beta)) << "beta " << beta;
        ASSERT_NEAR(radianceScalingFunction(float(s), float(beta)), meshlab::scaling(double(float(s)), double(float(beta))),
                    1e-6);
        ASSERT_NEAR(radianceScalingFunction(s, beta), meshlab::scaling(s, beta), 1e-15 * meshlab::scaling(s, beta));
        double previous = radianceScalingFunction(0.0, beta);
        for (int k = 1; k <= 64; ++k) {
            const double next = radianceScalingFunction(k / 64.0, beta);
            if (beta > 0) {
                ASSERT_GT(next, previous) << "rising, beta " << beta << " s " << k / 64.0;
            } else if (beta < 0) {
                ASSERT_LT(next, previous) << "falling, beta " << beta << " s " << k / 64.0;
            }
            previous = next;
        }
    }
    // The other pieces against the formula written out above.
    for (int n = 0; n < 500; ++n) {
        const double c0 = random.uniform(-2.0, 2.0), e = random.uniform(0.0, 1.0), nz = random.uniform(-0.1, 1.0);
        ASSERT_DOUBLE_EQ(radianceCurvature(c0, e), meshlab::curvature(c0, e));
        ASSERT_DOUBLE_EQ(radianceGradientScale(nz), -meshlab::gradient({1.0, 0.0, nz}).x);
        const double difference = random.uniform(-0.1, 0.1);
        ASSERT_DOUBLE_EQ(radianceSilhouetteTerm(difference),
                         meshlab::smoothstep(0.96, 0.97, std::max(1.0 - std::abs(difference), 0.9)));
        const double c = random.uniform(-0.5, 0.5);
        const glm::dvec3 color = radianceColorDescriptor(c), want = meshlab::colorDescriptor(c);
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(color[k], want[k], 1e-15) << "c " << c;
        const glm::dvec3 normal =
            glm::normalize(glm::dvec3(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(0.05, 1)));
        const glm::dvec2 uv = glm::dvec2(normal.x, normal.y) / 2.0 + 0.5;
        const glm::dvec3 convex = radianceConvexSphere(uv), concave = radianceConcaveSphere(uv);
        for (int k = 0; k < 3; ++k) {
            ASSERT_NEAR(convex[k], spheres::convex(normal)[k], 1e-12) << "n.z " << normal.z;
            ASSERT_NEAR(concave[k], spheres::concave(normal)[k], 1e-12) << "n.z " << normal.z;
        }
        ASSERT_DOUBLE_EQ(radianceSphereTransition(c), spheres::convexShare(c));
        const double radiance = random.uniform(0.0, 3.0), scale = random.uniform(0.0, 4.0);
        ASSERT_EQ(radianceExposedShading(radiance, scale), std::min(radiance * scale, 1.0));
    }
    EXPECT_EQ(radianceSilhouetteTerm(0.029), 1.0);
    EXPECT_EQ(radianceSilhouetteTerm(-0.041), 0.0);
    EXPECT_EQ(radianceNormalizedDepthDifference(0.0, 50.0), -1.0) << "a background neighbour";
    EXPECT_EQ(radianceWeightedCurvature(0.8, 1.0), 0.4);
    EXPECT_EQ(radianceWeightedCurvature(0.8, 0.4), 0.0);
    EXPECT_EQ(radianceCurvatureFromGradient(-0.5, 0.5, -0.25, 0.25), 0.75) << "convex: g points inwards";
}

// The curvature c (descriptor_grey = c / 2 + 1/2 where w = 1) of a built-in model through
// GBuffer -> RadianceScaling, at pixels whose 7 x 7 neighbourhood is covered; NaN elsewhere.
test::RenderedValues renderedCurvature(Context& context, ShaderCompiler& compiler, const char* model, const std::string& source) {
    nlohmann::json description = nlohmann::json::parse(R"({
      "nodes": [{"name": "gbuffer", "type": "GBuffer"}, {"name": "shape", "type": "ShapeAnalysis"}],
      "connections": ["gbuffer.normal -> scaling.normal", "gbuffer.depth -> scaling.depth", "gbuffer.albedo -> scaling.albedo",
                      "gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth"],
      "outputs": ["scaling.color", "gbuffer.normal"]})");
    description["nodes"].push_back({{"name", "scaling"},
                                    {"type", "RadianceScaling"},
                                    {"params", {{"display", "descriptor_grey"}, {"curvature_source", source}}}});
    if (source == "analysis") description["connections"].push_back("shape.curvature -> scaling.curvature");
    const NodeGraph nodes = NodeGraph::fromJson(description, "radiance scaling graph");
    return test::renderModel(
        context, compiler, nodes, model, "scaling.color", "gbuffer.normal",
        [](const glm::vec4& normal) { return normal.a > 0.5f; },
        [](const glm::vec4& grey, const glm::vec4&) { return 2.0 * grey.r - 1.0; });
}

// Both sources: MeshLab's gradient buffer and the ShapeAnalysis curvature at its default scale.
class RadianceScalingSourceTest : public test::GpuTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(RadianceScalingSourceTest, ASphereIsConvexAndABowlConcave) {
    const std::string source = GetParam();
    test::expectConvexSphereAndConcaveBowl(renderedCurvature(context(), compiler(), "sphere", source),
                                           renderedCurvature(context(), compiler(), "bowl", source), 0.0, source + ": ", "c");
}
INSTANTIATE_TEST_SUITE_P(Sources, RadianceScalingSourceTest, ::testing::Values("gradient", "analysis"));

// Orthographic sphere and cylinder (axis along image y) of the same radius R pixels. With
// rho = r / R (the distance to the centre or to the axis) and A = (1 - rho^2)^-0.2 the
// gradient buffer's foreshortening, g = -s A, and its divergence gives
//     c0_sphere = (2 A + B) / R,   c0_cylinder = (A + B) / R,   B = 0.4 rho^2 (1 - rho^2)^-1.2
// (B, the derivative of the foreshortening, is the same for both): the cylinder's c0 is half
// the sphere's at the centre only, and the sphere's exceeds it by A / R everywhere. The test
// reads c0 back through the tanh (descriptor_grey, w = 1 inside) at rho < 0.8, where the
// central difference's error (~(1 / R)^2 relative) and the half normals' (~5e-4 / (R c0))
// stay within 2 %.
TEST_F(RadianceScalingTest, CylinderAgainstSphereOnAnalyticScenes) {
    const uint32_t width = 120, height = 100;
    const double radius = 40.0, e = 0.5;
    const GBufferView sphere = test::halfPrecisionNormals(test::makeGBuffer(
        width, height, [&](double x, double y) { return test::spherePoint(x, y, radius, 0.0, 0.0, 4.0 * radius); }));
    const GBufferView cylinder = test::halfPrecisionNormals(
        test::makeGBuffer(width, height, [&](double x, double) { return test::cylinderPoint(x, radius, 0.0, 4.0 * radius); }));
    Settings settings;
    settings.display = "descriptor_grey";
    settings.enhancement = e;
    const std::vector<glm::vec4> white(sphere.depth.size(), glm::vec4(1.0f));
    const std::vector<glm::vec4> sphereGrey = radianceRun(context(), compiler(), sphere, white).run(settings.json());
    const std::vector<glm::vec4> cylinderGrey = radianceRun(context(), compiler(), cylinder, white).run(settings.json());
    const auto c0Of = [&](float grey) { return std::atanh(2.0 * (2.0 * grey - 1.0)) * 3.11622 / (15.0 * e); };
    double worst = 0.0, centreRatio = 0.0;
    size_t counted = 0, centre = 0;
    for (uint32_t j = 0; j < height; ++j)
        for (uint32_t i = 0; i < width; ++i) {
            const double x = i + 0.5 - width * 0.5, y = height * 0.5 - (j + 0.5);
            const size_t p = size_t(j) * width + i;
            const double rhoSphere = std::hypot(x, y) / radius, rhoCylinder = std::abs(x) / radius;
            const auto derived = [&](double rho, double axes) {
                const double a = std::pow(1.0 - rho * rho, -0.2), b = 0.4 * rho * rho * std::pow(1.0 - rho * rho, -1.2);
                return (axes * a + b) / radius;
            };
            if (rhoSphere < 0.8) {
                const double error = std::abs(c0Of(sphereGrey[p].r) / derived(rhoSphere, 2.0) - 1.0);
                worst = std::max(worst, error);
                ASSERT_LT(error, 0.02) << "sphere at " << i << "," << j;
                ++counted;
            }
            if (rhoCylinder < 0.8) {
                const double error = std::abs(c0Of(cylinderGrey[p].r) / derived(rhoCylinder, 1.0) - 1.0);
                worst = std::max(worst, error);
                ASSERT_LT(error, 0.02) << "cylinder at " << i << "," << j;
            }
            if (rhoSphere < 0.1) {
                centreRatio += c0Of(cylinderGrey[p].r) / c0Of(sphereGrey[p].r);
                ++centre;
            }
        }
    ASSERT_GT(counted, 1000u);
    ASSERT_GT(centre, 10u);
    centreRatio /= double(centre);
    EXPECT_NEAR(centreRatio, 0.5, 0.01) << "the cylinder's c0 is half the sphere's at the centre";
    std::printf("worst relative error of c0 %.2e, cylinder / sphere at the centre %.4f\n", worst, centreRatio);
}

// An orthographic saddle, the height field z = (x^2 - y^2) / (2 R) towards the viewer: n =
// (-x / R, y / R, 1) / L with L = sqrt(1 + (x^2 + y^2) / R^2), so 1 / n.z = L and g = (x, -y)
// L^-0.6 / R, whose divergence gives
//     c0 = 0.6 (x^2 - y^2) / (R^3 L^2.6)
// 0 at the centre and on the diagonals, but not elsewhere: the normal's projection
// compresses its variation along the tilted axis, and the exponent 0.4 undoes only part of
// it (an exponent of 1 would make g the height field's gradient, whose divergence is 0 on
// this saddle). Compared within 1e-3 absolute (the half normals' rounding, ~2.4e-4 per
// component, differenced), where the values reach 0.018.
TEST_F(RadianceScalingTest, SaddleOnAnAnalyticScene) {
    const uint32_t size = 64;
    const double radius = 16.0, e = 0.5;
    const GBufferView saddle = test::halfPrecisionNormals(test::makeGBuffer(size, size, [&](double x, double y) {
        const glm::dvec3 n = glm::normalize(glm::dvec3(-x / radius, y / radius, 1.0));
        return std::optional<test::SurfacePoint>({n, 1000.0 - (x * x - y * y) / (2.0 * radius)});
    }));
    Settings settings;
    settings.display = "descriptor_grey";
    settings.enhancement = e;
    const std::vector<glm::vec4> grey =
        radianceRun(context(), compiler(), saddle, std::vector<glm::vec4>(saddle.depth.size(), glm::vec4(1.0f)))
            .run(settings.json());
    double worst = 0.0;
    size_t positive = 0, negative = 0;
    for (uint32_t j = 0; j < size; ++j)
        for (uint32_t i = 0; i < size; ++i) {
            const double x = i + 0.5 - size * 0.5, y = size * 0.5 - (j + 0.5);
            if (std::abs(x) > 1.5 * radius || std::abs(y) > 1.5 * radius) continue;
            const double c = 2.0 * grey[size_t(j) * size + i].r - 1.0;
            const double c0 = std::atanh(2.0 * c) * 3.11622 / (15.0 * e);
            const double l2 = 1.0 + (x * x + y * y) / (radius * radius);
            const double derived = 0.6 * (x * x - y * y) / (std::pow(radius, 3) * std::pow(l2, 1.3));
            worst = std::max(worst, std::abs(c0 - derived));
            ASSERT_NEAR(c0, derived, 1e-3) << "at " << x << "," << y;
            if (derived > 5e-3) ++positive;
            if (derived < -5e-3) ++negative;
        }
    EXPECT_GT(positive, 100u);
    EXPECT_GT(negative, 100u);
    std::printf("saddle: worst error of c0 %.2e\n", worst);
}

// The `analysis` source on a flat, facing G-buffer (w = 1 everywhere) and a random curvature
// input: c = 0.5 tanh((kappa_u + kappa_v) max(sigma, 1) 15 e / 3.11622), so its sign is the
// mean curvature's and it is exactly 0 (grey 1/2) where the input is flat.
TEST_F(RadianceScalingTest, AnalysisSourceFollowsTheCurvatureInput) {
    Seeded random;
    const uint32_t width = 48, height = 40;
    const GBufferView g = flatGBuffer(width, height);
    std::vector<glm::vec4> curvature;
    for (size_t p = 0; p < g.depth.size(); ++p) {
        if (random.uniform(0, 1) < 0.2) {
            curvature.emplace_back(0.0f);  // flat (or flagged)
            continue;
        }
        const double kappaU = random.uniform(-0.3, 0.3);
        curvature.emplace_back(float(kappaU), float(kappaU * random.uniform(-1, 1)), 1.0f, 0.0f);
    }
    const std::vector<glm::vec4> white(g.depth.size(), glm::vec4(1.0f));
    test::ScreenNodeRun run = radianceRun(context(), compiler(), g, white, &curvature);
    for (const double scale : {0.0, 4.0})
        for (const bool invert : {false, true}) {
            Settings settings;
            settings.display = "descriptor_grey";
            settings.analysisScale = scale;
            settings.invert = invert;
            SCOPED_TRACE(settings.json().dump());
            const std::vector<glm::vec4> gpu = run.run(settings.json());
            size_t flat = 0, convex = 0, concave = 0;
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    const size_t p = size_t(j) * width + i;
                    const ReferencePixel want = *reference(g, white, settings, int(i), int(j), &curvature);
                    ASSERT_NEAR(gpu[p].r, want.color.r, 2e-6) << i << "," << j;
                    const double mean = (double(curvature[p].x) + curvature[p].y) * (invert ? -1.0 : 1.0);
                    if (mean == 0.0) {
                        ++flat;
                        ASSERT_EQ(gpu[p].r, 0.5f) << "flat at " << i << "," << j;
                    } else if (std::abs(want.c) > 1e-6) {  // below, c / 2 + 1/2 may round to 1/2 in float
                        ++(mean > 0 ? convex : concave);
                        ASSERT_EQ(gpu[p].r > 0.5f, mean > 0.0) << "the mean curvature's sign at " << i << "," << j;
                    }
                }
            EXPECT_GT(flat, 100u);
            EXPECT_GT(convex, 300u);
            EXPECT_GT(concave, 300u);
        }
}

// The anisotropic form: c0 is the curvature along the light's screen direction, against t^T K t
// in double on random tensors and lights (the grey descriptor and Lambert displays, both signs);
// on a cylinder's tensor (kappa_v = 0) it vanishes for a light along the axis and is twice the
// mean form's across it; a light along the view axis gives the mean form bit for bit. A swapped
// u and v, a dropped square or the image's y for the view's fail by far more than 2e-6.
TEST_F(RadianceScalingTest, AnisotropicFormIsTheCurvatureAlongTheLight) {
    Seeded random;
    const uint32_t width = 48, height = 40;
    const GBufferView g = flatGBuffer(width, height);
    std::vector<glm::vec4> curvature;
    for (size_t p = 0; p < g.depth.size(); ++p) {
        const double kappaU = random.uniform(-0.3, 0.3), angle = random.uniform(-0.5, 0.5) * 3.14159265358979;
        curvature.emplace_back(float(kappaU), float(kappaU * random.uniform(-1, 1)), float(std::cos(angle)),
                               float(std::sin(angle)));
    }
    const std::vector<glm::vec4> white(g.depth.size(), glm::vec4(1.0f));
    test::ScreenNodeRun run = radianceRun(context(), compiler(), g, white, &curvature);
    for (const char* display : {"descriptor_grey", "lambert"})
        for (const bool invert : {false, true}) {
            Settings settings;
            settings.display = display;
            settings.invert = invert;
            settings.analysisScale = 3.0;
            settings.curvatureForm = "anisotropic";
            const double angle = random.uniform(0.0, 2.0 * 3.14159265358979);
            settings.light = glm::dvec3(std::cos(angle), std::sin(angle), random.uniform(0.3, 1.0));
            SCOPED_TRACE(settings.json().dump());
            const std::vector<glm::vec4> gpu = run.run(settings.json());
            for (uint32_t j = 0; j < height; ++j)
                for (uint32_t i = 0; i < width; ++i) {
                    const size_t p = size_t(j) * width + i;
                    const ReferencePixel want = *reference(g, white, settings, int(i), int(j), &curvature);
                    for (int k = 0; k < 3; ++k) ASSERT_NEAR(gpu[p][k], want.color[k], 2e-6) << i << "," << j;
                }
        }

    // A cylinder's tensor everywhere: kappa_u = 0.2 across the axis u = (1, 0), 0 along it.
    const std::vector<glm::vec4> cylinder(g.depth.size(), glm::vec4(0.2f, 0.0f, 1.0f, 0.0f));
    test::ScreenNodeRun cylinderRun = radianceRun(context(), compiler(), g, white, &cylinder);
    Settings grey;
    grey.display = "descriptor_grey";
    grey.curvatureForm = "anisotropic";
    grey.light = glm::dvec3(0.0, 1.0, 1.0);  // along the axis
    EXPECT_EQ(cylinderRun.run(grey.json())[0].r, 0.5f) << "no curvature along the axis";
    grey.light = glm::dvec3(1.0, 0.0, 1.0);  // across it
    Settings mean = grey;
    mean.curvatureForm = "mean";
    const double across = cylinderRun.run(grey.json())[0].r, meanForm = cylinderRun.run(mean.json())[0].r;
    const auto c = [](double greyValue) { return 2.0 * greyValue - 1.0; };  // interior: c / 2 + 1/2
    EXPECT_NEAR(c(across), meshlab::curvature(2.0 * 0.4, 0.5f) * 0.5, 2e-6) << "c0 = 2 kappa_u max(sigma, 1)";
    EXPECT_NEAR(c(meanForm), meshlab::curvature(0.4, 0.5f) * 0.5, 2e-6) << "c0 = (kappa_u + kappa_v) max(sigma, 1)";
    grey.light = glm::dvec3(0.0, 0.0, 1.0);
    mean.light = grey.light;
    const std::vector<glm::vec4> headOn = run.run(grey.json()), meanOnly = run.run(mean.json());
    EXPECT_EQ(std::memcmp(headOn.data(), meanOnly.data(), headOn.size() * sizeof(glm::vec4)), 0)
        << "a light along the view axis has no screen direction: the mean form";
}

// A frame of one RadianceScaling node on a flat 8 x 8 G-buffer with `settings` must throw an
// lw::Error naming the node and `mentions`.
void expectErrorNamingTheNode(Context& context, ShaderCompiler& compiler, const Settings& settings, const std::string& mentions) {
    const GBufferView g = flatGBuffer(8, 8);
    test::ScreenNodeRun run = radianceRun(context, compiler, g, std::vector<glm::vec4>(g.depth.size(), glm::vec4(1.0f)));
    try {
        run.run(settings.json());
        ADD_FAILURE() << "no error for " << settings.json().dump();
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("node 'scaling' (RadianceScaling)"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find(mentions), std::string::npos) << error.what();
    }
}

TEST_F(RadianceScalingTest, AnisotropicFormWithoutTheAnalysisNamesTheNode) {
    Settings settings;
    settings.curvatureForm = "anisotropic";
    expectErrorNamingTheNode(context(), compiler(), settings, "curvature_form = anisotropic needs curvature_source = analysis");
}

TEST_F(RadianceScalingTest, AnalysisWithoutCurvatureInputNamesTheNode) {
    RenderGraph graph(context());
    FrameInputs inputs;
    std::unique_ptr<Node> node = NodeRegistry::instance().create("RadianceScaling", "scaling");
    node->setParam("curvature_source", "analysis");
    NodeSetup setup(graph, context(), compiler(), inputs, node->name(),
                    [](const std::string& slot) { return slot == "curvature" ? std::string() : "gbuffer." + slot; });
    try {
        node->setup(setup);
        FAIL() << "no error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("node 'scaling' (RadianceScaling)"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find("curvature"), std::string::npos) << error.what();
    }
}

TEST_F(RadianceScalingTest, RadianceDisplayWithoutColorInputNamesTheNode) {
    Settings settings;
    settings.display = "radiance";
    expectErrorNamingTheNode(context(), compiler(), settings, "`color` input");
}

TEST_F(RadianceScalingTest, AZeroLightNamesTheNode) {
    Settings settings;
    settings.light = glm::dvec3(0.0);
    expectErrorNamingTheNode(context(), compiler(), settings, "light");
}

}  // namespace
}  // namespace lw
