// GBuffer node and GpuScene. Ground truth is a CPU ray caster in double over the very
// triangles the GPU rasterizes, with the vertex attributes interpolated barycentrically:
// what a rasterizer must produce at each pixel center. The tessellated unit sphere is
// also checked against the analytic sphere, so a reference that agreed with a wrong GPU
// result by sharing its mistake would be caught.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>

#include "gbuffer.hpp"
#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_inputs.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "lightwarp/node_graph.hpp"
#include "lightwarp/readback.hpp"
#include "lightwarp/render_graph.hpp"

namespace lw {
namespace {

// What one pixel center sees.
struct Hit {
    bool covered = false;
    glm::dvec3 position{0.0};  // view space
    glm::dvec3 normal{0.0};    // unit, facing the eye
    glm::dvec2 uv{0.0};
    glm::dvec3 color{1.0};  // the linear vertex colour
    uint32_t material = 0;
    uint32_t triangle = 0;
    // Largest change per pixel step over the hit triangle's plane: where a facet is seen at
    // a grazing angle, a tiny offset in the rasterizer's sample position changes a lot.
    double depthSlope = 0, normalSlope = 0;
    double depth() const { return -position.z; }
};

double srgbToLinear(uint8_t value) {
    const double c = value / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Bilinear filtering of the sRGB-decoded texels, u repeating and v clamped like GpuScene's sampler.
// A texel index outside [0, n) under a wrap mode, as Vulkan's address modes define it.
int wrapIndex(int i, int n, TextureWrap wrap) {
    switch (wrap) {
        case TextureWrap::ClampToEdge: return std::clamp(i, 0, n - 1);
        case TextureWrap::MirroredRepeat: {
            const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
            return m < n ? m : 2 * n - 1 - m;
        }
        case TextureWrap::Repeat: break;
    }
    return ((i % n) + n) % n;
}

glm::dvec3 sampleBilinear(const TextureRGBA8& texture, glm::dvec2 uv, TextureWrap wrapU, TextureWrap wrapV) {
    const int w = int(texture.width), h = int(texture.height);
    const auto texel = [&](int i, int j) {
        i = wrapIndex(i, w, wrapU);
        j = wrapIndex(j, h, wrapV);
        const uint8_t* t = &texture.texels[(size_t(j) * w + i) * 4];
        return glm::dvec3(srgbToLinear(t[0]), srgbToLinear(t[1]), srgbToLinear(t[2]));
    };
    const double x = uv.x * w - 0.5, y = uv.y * h - 0.5;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    const double fx = x - i, fy = y - j;
    return glm::mix(glm::mix(texel(i, j), texel(i + 1, j), fx), glm::mix(texel(i, j + 1), texel(i + 1, j + 1), fx), fy);
}

glm::dvec3 expectedAlbedo(const Scene& scene, const Hit& hit) {
    const Material& material = scene.materials[hit.material];
    glm::dvec3 color = glm::dvec3(material.baseColorFactor) * hit.color;
    if (material.baseColorTexture >= 0)
        color *= sampleBilinear(scene.textures[size_t(material.baseColorTexture)], hit.uv, material.wrapU, material.wrapV);
    return color;
}

// Casts rays through pixel centers against the scene's triangles in view space.
// Triangles are binned by their projected bounding boxes so each ray tests only a few.
class RayCaster {
public:
    // cull: the GBuffer node's rule (material | none | back).
    RayCaster(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height, const std::string& cull)
        : width_(width),
          height_(height),
          orthographic_(camera.projection == Camera::Projection::Orthographic),
          inverseProjection_(glm::inverse(glm::dmat4(camera.projectionMatrix(float(width) / float(height))))),
          bins_(size_t(width) * height) {
        const glm::dmat4 view(camera.view());
        const glm::dmat4 projection = glm::inverse(inverseProjection_);
        for (const Mesh& mesh : scene.meshes) {
            for (size_t i = 0; i < mesh.indices.size(); i += 3) {
                Triangle t{};
                t.material = mesh.material;
                for (int k = 0; k < 3; ++k) {
                    const Vertex& v = mesh.vertices[mesh.indices[i + size_t(k)]];
                    t.p[k] = glm::dvec3(view * glm::dvec4(glm::dvec3(v.position), 1.0));
                    t.n[k] = glm::dmat3(view) * glm::dvec3(v.normal);
                    t.uv[k] = glm::dvec2(v.uv);
                    t.color[k] = {srgbToLinear(v.color.r), srgbToLinear(v.color.g), srgbToLinear(v.color.b)};
                    const glm::dvec4 clip = projection * glm::dvec4(t.p[k], 1.0);
                    t.screen[k] = (glm::dvec2(clip) / clip.w * 0.5 + 0.5) * glm::dvec2(width, height);
                }
                // Facing is per triangle, as the rasterizer decides it: seen from the eye
                // (perspective) or along -Z (orthographic), not along each pixel's ray.
                const glm::dvec3 toTriangle = orthographic_ ? glm::dvec3(0, 0, -1) : t.p[0];
                const bool cullBack = cull == "back" || (cull == "material" && !scene.materials[mesh.material].doubleSided);
                if (cullBack && glm::dot(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]), toTriangle) > 0.0) continue;
                const glm::dvec2 lo = glm::min(glm::min(t.screen[0], t.screen[1]), t.screen[2]);
                const glm::dvec2 hi = glm::max(glm::max(t.screen[0], t.screen[1]), t.screen[2]);
                const int x0 = std::max(0, int(std::floor(lo.x)) - 1), x1 = std::min(int(width) - 1, int(std::ceil(hi.x)));
                const int y0 = std::max(0, int(std::floor(lo.y)) - 1), y1 = std::min(int(height) - 1, int(std::ceil(hi.y)));
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) bins_[size_t(y) * width + size_t(x)].push_back(uint32_t(triangles_.size()));
                triangles_.push_back(t);
            }
        }
    }

    // The nearest surface the ray through the center of pixel (x, y) meets.
    Hit castPixel(uint32_t x, uint32_t y) const {
        const Ray centerRay = ray(glm::dvec2(x, y) + 0.5);
        const Triangle* nearest = nullptr;
        double nearestS = std::numeric_limits<double>::max();
        for (const uint32_t index : bins_[size_t(y) * width_ + x]) {
            const Triangle& t = triangles_[index];
            const std::optional<PlaneHit> plane = intersectPlane(t, centerRay);
            // A hair of slack so that shared edges are never missed by both sides.
            constexpr double slack = 1e-12;
            if (plane && plane->b1 >= -slack && plane->b2 >= -slack && plane->b1 + plane->b2 <= 1.0 + slack && plane->s > 0.0 &&
                plane->s < nearestS) {
                nearest = &t;
                nearestS = plane->s;
            }
        }
        return nearest ? evaluate(*nearest, x, y) : Hit{};
    }

    std::vector<Hit> cast() const {
        std::vector<Hit> hits(size_t(width_) * height_);
        for (uint32_t y = 0; y < height_; ++y)
            for (uint32_t x = 0; x < width_; ++x) hits[size_t(y) * width_ + x] = castPixel(x, y);
        return hits;
    }

    // Every triangle whose projection comes within `radius` pixels of the center of pixel
    // (x, y), evaluated there on its plane: the surfaces a rasterizer that samples up to
    // `radius` away from the center (snapped vertices) may show at that pixel.
    std::vector<Hit> nearbySurfaces(uint32_t x, uint32_t y, double radius) const {
        std::vector<Hit> hits;
        const glm::dvec2 center = glm::dvec2(x, y) + 0.5;
        for (const uint32_t index : bins_[size_t(y) * width_ + x]) {
            const Triangle& t = triangles_[index];
            if (!inside(t, center) && edgeDistance(t, center) > radius) continue;
            if (Hit hit = evaluate(t, x, y); hit.covered) hits.push_back(hit);
        }
        return hits;
    }

    // The center of pixel (x, y) is within `radius` pixels of an edge of the triangle it sees.
    bool nearEdge(const Hit& hit, uint32_t x, uint32_t y, double radius) const {
        return hit.covered && edgeDistance(triangles_[hit.triangle], glm::dvec2(x, y) + 0.5) <= radius;
    }

private:
    struct Triangle {
        glm::dvec3 p[3], n[3];
        glm::dvec2 uv[3];
        glm::dvec3 color[3];
        glm::dvec2 screen[3];  // pixel units, (0, 0) the top-left corner of the image
        uint32_t material;
    };
    struct Ray {
        glm::dvec3 origin, direction;
    };
    struct PlaneHit {
        double s, b1, b2;  // ray parameter, barycentrics of vertices 1 and 2
    };

    // `pixel` in pixel units, (0.5, 0.5) the center of the top-left pixel.
    Ray ray(glm::dvec2 pixel) const {
        const glm::dvec2 ndc = pixel / glm::dvec2(width_, height_) * 2.0 - 1.0;
        const auto unproject = [&](double z) {
            const glm::dvec4 p = inverseProjection_ * glm::dvec4(ndc, z, 1.0);
            return glm::dvec3(p) / p.w;
        };
        const glm::dvec3 origin = unproject(0.0);
        return {origin, unproject(1.0) - origin};
    }

    // Moller-Trumbore against the triangle's plane: barycentrics may lie outside.
    static std::optional<PlaneHit> intersectPlane(const Triangle& t, const Ray& ray) {
        const glm::dvec3 e1 = t.p[1] - t.p[0], e2 = t.p[2] - t.p[0];
        const glm::dvec3 pv = glm::cross(ray.direction, e2);
        const double det = glm::dot(e1, pv);
        if (std::abs(det) < 1e-300) return std::nullopt;
        const glm::dvec3 tv = ray.origin - t.p[0];
        const glm::dvec3 qv = glm::cross(tv, e1);
        const double s = glm::dot(e2, qv) / det;
        if (s <= 0.0) return std::nullopt;
        return PlaneHit{s, glm::dot(tv, pv) / det, glm::dot(ray.direction, qv) / det};
    }

    static double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
    static bool inside(const Triangle& t, glm::dvec2 p) {
        double sides[3];
        for (int k = 0; k < 3; ++k) sides[k] = cross2(t.screen[(k + 1) % 3] - t.screen[k], p - t.screen[k]);
        return (sides[0] >= 0 && sides[1] >= 0 && sides[2] >= 0) || (sides[0] <= 0 && sides[1] <= 0 && sides[2] <= 0);
    }
    static double edgeDistance(const Triangle& t, glm::dvec2 p) {
        double distance = std::numeric_limits<double>::max();
        for (int k = 0; k < 3; ++k) {
            const glm::dvec2 a = t.screen[k], edge = t.screen[(k + 1) % 3] - a;
            const double along = std::clamp(glm::dot(p - a, edge) / std::max(glm::dot(edge, edge), 1e-300), 0.0, 1.0);
            distance = std::min(distance, glm::length(p - (a + along * edge)));
        }
        return distance;
    }

    std::optional<Hit> shade(const Triangle& t, glm::dvec2 pixel) const {
        const Ray r = ray(pixel);
        const std::optional<PlaneHit> plane = intersectPlane(t, r);
        if (!plane) return std::nullopt;
        const double b0 = 1.0 - plane->b1 - plane->b2;
        Hit hit;
        hit.covered = true;
        hit.position = r.origin + plane->s * r.direction;
        hit.normal = glm::normalize(b0 * t.n[0] + plane->b1 * t.n[1] + plane->b2 * t.n[2]);
        const glm::dvec3 eye = orthographic_ ? glm::dvec3(0, 0, 1) : glm::normalize(-hit.position);
        // gbuffer.frag's rule: a back face (wound clockwise as seen, its geometric normal away
        // from the eye) shows -n; a front face's normal tipped away is mirrored about the view plane.
        const double facing = glm::dot(hit.normal, eye);
        const bool frontFacing = glm::dot(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]), eye) > 0.0;
        if (facing < 0.0) hit.normal = frontFacing ? glm::normalize(hit.normal - 2.0 * facing * eye) : -hit.normal;
        hit.uv = b0 * t.uv[0] + plane->b1 * t.uv[1] + plane->b2 * t.uv[2];
        hit.color = b0 * t.color[0] + plane->b1 * t.color[1] + plane->b2 * t.color[2];
        hit.material = t.material;
        hit.triangle = uint32_t(&t - triangles_.data());
        return hit;
    }

    // The triangle's attributes at the center of pixel (x, y), and how fast they change.
    Hit evaluate(const Triangle& t, uint32_t x, uint32_t y) const {
        const glm::dvec2 center = glm::dvec2(x, y) + 0.5;
        std::optional<Hit> hit = shade(t, center);
        if (!hit) return {};
        // From an eighth of a pixel away: a whole one may leave a grazing plane's visible side.
        constexpr double step = 0.125;
        for (const glm::dvec2 direction : {glm::dvec2(1, 0), glm::dvec2(0, 1)}) {
            const std::optional<Hit> next = shade(t, center + step * direction);
            if (!next) {
                hit->depthSlope = hit->normalSlope = std::numeric_limits<double>::infinity();
                continue;
            }
            hit->depthSlope = std::max(hit->depthSlope, std::abs(next->depth() - hit->depth()) / step);
            for (int c = 0; c < 3; ++c)
                hit->normalSlope = std::max(hit->normalSlope, std::abs(next->normal[c] - hit->normal[c]) / step);
        }
        return *hit;
    }

    uint32_t width_, height_;
    bool orthographic_;
    glm::dmat4 inverseProjection_;
    std::vector<Triangle> triangles_;  // those the rasterizer may draw (culling applied)
    std::vector<std::vector<uint32_t>> bins_;
};

// The three outputs read back, halfs widened to float.
struct GBufferImages {
    std::vector<glm::vec4> normal, albedo;
    std::vector<float> depth;
};

struct Tolerances {
    double normal = 1e-3;  // per component
    double relativeDepth = 1e-4;
    double albedo = 1e-2;  // per channel, covers 8-bit filter weights and the sRGB8 storage (at most 4.3e-3)
    // How far from the pixel center the rasterizer may effectively sample: it snaps
    // vertices to a sub-pixel grid (lavapipe: 1/256 px) and interpolates in float.
    double sampleOffset = 1.0 / 128;  // pixels
};

class GBufferTest : public test::GpuTest {
protected:
    void SetUp() override {
        test::GpuTest::SetUp();
        random.seed(test::testSeed());
    }
    void TearDown() override {
        graph.reset();
        gpuScene.reset();
        test::GpuTest::TearDown();
    }

    // Builds the graph with one GBuffer node; inputs.camera may change between frames.
    void build(const Scene& model, uint32_t w, uint32_t h, const std::string& cullRule) {
        scene = model;
        cull = cullRule;
        width = w;
        height = h;
        gpuScene = std::make_unique<GpuScene>(context(), scene);
        inputs.scene = gpuScene.get();
        nodes = NodeGraph();
        nodes.addNode("GBuffer", "gbuffer").setParam("cull", cull);
        for (const char* slot : {"gbuffer.normal", "gbuffer.depth", "gbuffer.albedo"}) nodes.addOutput(slot);
        graph = std::make_unique<RenderGraph>(context());
        graph->setOutputExtent({width, height});
        nodes.build(*graph, context(), compiler(), inputs);
        graph->compile();
    }

    GBufferImages render() {
        graph->executeAndWait();
        const auto read = [&](const std::string& name) {
            return readImage(context(), graph->image(name), graph->finalLayout(name));
        };
        const auto halfs = [](const std::vector<std::byte>& bytes) {
            const auto raw = fromBytes<uint16_t>(bytes);
            std::vector<glm::vec4> values(raw.size() / 4);
            for (size_t i = 0; i < values.size(); ++i)
                for (int c = 0; c < 4; ++c) values[i][c] = glm::unpackHalf1x16(raw[i * 4 + size_t(c)]);
            return values;
        };
        // The albedo is sRGB-encoded 8 bits: decoded as a sampler decodes it.
        const ImageRGBA32F albedo =
            readImageRGBA32F(context(), graph->image("gbuffer.albedo"), graph->finalLayout("gbuffer.albedo"));
        std::vector<glm::vec4> albedos(albedo.texels.size() / 4);
        std::memcpy(albedos.data(), albedo.texels.data(), albedo.texels.size() * sizeof(float));
        return {halfs(read("gbuffer.normal")), albedos, fromBytes<float>(read("gbuffer.depth"))};
    }

    // Changes the node's `cull` between frames; returns whether that asks for a rebuild.
    bool setCull(const std::string& cullRule) {
        cull = cullRule;
        return nodes.node("gbuffer").setParam("cull", cull);
    }
    RayCaster reference() const { return RayCaster(scene, inputs.camera, width, height, cull); }

    // Compares a frame with the ray-cast reference of the current camera. A pixel passes
    // when it matches the exact result at its center, or, at an edge, that of a triangle
    // (or the background) within tolerance.sampleOffset of the center.
    void expectMatches(const GBufferImages& images, const RayCaster& caster, const Tolerances& tolerance = {}) {
        const bool orthographic = inputs.camera.projection == Camera::Projection::Orthographic;
        double worstNormal = 0, worstDepth = 0, worstAlbedo = 0;
        uint32_t covered = 0, nearEdges = 0;
        for (uint32_t y = 0; y < height; ++y) {
            for (uint32_t x = 0; x < width; ++x) {
                const size_t i = size_t(y) * width + x;
                const glm::vec4 n = images.normal[i], a = images.albedo[i];
                const float d = images.depth[i];
                ASSERT_TRUE(n.w == 0.0f || n.w == 1.0f) << "coverage " << n.w << " at (" << x << ", " << y << ")";
                const bool gpuCovered = n.w == 1.0f;
                if (!gpuCovered) {
                    ASSERT_TRUE(n == glm::vec4(0.0f) && a == glm::vec4(0.0f) && d == 0.0f)
                        << "background at (" << x << ", " << y << ") is not exactly 0";
                }
                covered += gpuCovered;
                // Errors of the pixel against one exact sample; nullopt: a different surface.
                struct Errors {
                    double normal, relativeDepth, albedo;
                };
                const auto errorsAgainst = [&](const Hit& hit) -> std::optional<Errors> {
                    if (hit.covered != gpuCovered) return std::nullopt;
                    if (!hit.covered) return Errors{0, 0, 0};
                    // Facing the eye, up to half-float rounding at grazing pixels.
                    const glm::dvec3 toEye = orthographic ? glm::dvec3(0, 0, 1) : glm::normalize(-hit.position);
                    if (glm::dot(glm::dvec3(n), toEye) < -tolerance.normal) return std::nullopt;
                    Errors e{0, std::abs(d - hit.depth()) / hit.depth(), 0};
                    const glm::dvec3 albedo = expectedAlbedo(scene, hit);
                    for (int c = 0; c < 3; ++c) {
                        e.normal = std::max(e.normal, std::abs(n[c] - hit.normal[c]));
                        e.albedo = std::max(e.albedo, std::abs(a[c] - albedo[c]));
                    }
                    e.albedo = std::max(e.albedo, std::abs(a.w - double(scene.materials[hit.material].roughness)));
                    // What exceeds the base tolerances must be explained by the sample
                    // moving at most sampleOffset at the rate the value changes per pixel.
                    const double slack = tolerance.sampleOffset;
                    if (e.normal > tolerance.normal + slack * hit.normalSlope ||
                        e.relativeDepth * hit.depth() > tolerance.relativeDepth * hit.depth() + slack * hit.depthSlope ||
                        e.albedo > tolerance.albedo)
                        return std::nullopt;
                    return e;
                };
                const Hit center = caster.castPixel(x, y);
                std::optional<Errors> errors = errorsAgainst(center);
                if (!errors) {
                    // Within sampleOffset of an edge the rasterizer may show no surface
                    // or a neighbouring one.
                    if (!gpuCovered && caster.nearEdge(center, x, y, tolerance.sampleOffset)) errors = Errors{0, 0, 0};
                    if (gpuCovered)
                        for (const Hit& nearby : caster.nearbySurfaces(x, y, tolerance.sampleOffset))
                            if ((errors = errorsAgainst(nearby))) break;
                    nearEdges += errors.has_value();
                }
                ASSERT_TRUE(errors) << "at (" << x << ", " << y << "): GPU normal (" << n.x << ", " << n.y << ", " << n.z << ", "
                                    << n.w << ") depth " << d << ", exact at the center: covered " << center.covered
                                    << " normal (" << center.normal.x << ", " << center.normal.y << ", " << center.normal.z
                                    << ") depth " << center.depth();
                worstNormal = std::max(worstNormal, errors->normal);
                worstDepth = std::max(worstDepth, errors->relativeDepth);
                worstAlbedo = std::max(worstAlbedo, errors->albedo);
            }
        }
        std::printf("%u covered pixels, %u matched only at an edge; worst normal %.2e, relative depth %.2e, albedo %.2e\n",
                    covered, nearEdges, worstNormal, worstDepth, worstAlbedo);
        EXPECT_GT(covered, width * height / 8) << "the scene hardly shows: the test would prove little";
        EXPECT_LE(nearEdges, (width + height) / 4) << "too many pixels match only at an edge";
    }

    glm::vec3 randomUnit() {
        std::normal_distribution<float> gauss;
        return glm::normalize(glm::vec3(gauss(random), gauss(random), gauss(random)));
    }
    // Looking at the origin from `distance` in a random direction, with a random roll, so
    // view space differs from world space.
    Camera randomCamera(Camera::Projection projection, float distance) {
        Camera camera;
        camera.projection = projection;
        camera.eye = distance * randomUnit();
        camera.target = glm::vec3(0.0f);
        do camera.up = randomUnit();
        while (std::abs(glm::dot(camera.up, glm::normalize(camera.eye))) > 0.9f);
        camera.nearPlane = 0.1f * distance;
        camera.farPlane = 4.0f * distance;
        return camera;
    }
    uint32_t randomSize(uint32_t lo, uint32_t hi) { return std::uniform_int_distribution<uint32_t>(lo, hi)(random); }

    std::mt19937 random;
    Scene scene;
    std::string cull;
    uint32_t width = 0, height = 0;
    FrameInputs inputs;
    NodeGraph nodes;
    std::unique_ptr<GpuScene> gpuScene;
    std::unique_ptr<RenderGraph> graph;
};

TEST_F(GBufferTest, OrthographicSphereMatchesTheTessellationAndTheAnalyticSphere) {
    build(makeProceduralModel("sphere"), randomSize(80, 112), randomSize(80, 112), "none");
    inputs.camera = randomCamera(Camera::Projection::Orthographic, 3.0f);
    inputs.camera.orthoHeight = 2.2f;
    const RayCaster caster = reference();
    expectMatches(render(), caster);
    const std::vector<Hit> hits = caster.cast();

    // The tessellated reference against the analytic unit sphere, centered at the view-space
    // image of the origin: 256 x 128 facets are this close away from the silhouette.
    const glm::dvec3 center = glm::dvec3(glm::dmat4(inputs.camera.view()) * glm::dvec4(0, 0, 0, 1));
    const double pixel = inputs.camera.orthoHeight / height;
    double worstNormal = 0, worstGap = 0;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const glm::dvec2 p = glm::dvec2((x + 0.5) - 0.5 * width, 0.5 * height - (y + 0.5)) * pixel - glm::dvec2(center);
            const double r2 = glm::dot(p, p);
            const Hit& hit = hits[size_t(y) * width + x];
            if (std::abs(std::sqrt(r2) - 1.0) > 1.5 * pixel) {
                EXPECT_EQ(hit.covered, r2 < 1.0) << x << ", " << y;
            }
            if (!hit.covered || r2 > 0.9) continue;
            const glm::dvec3 normal(p, std::sqrt(1.0 - r2));
            worstNormal = std::max(worstNormal, glm::length(hit.normal - normal));
            // Flat facets lie inside the sphere by up to 1 - cos(facet circumradius) ~ 1.5e-4
            // along the normal; the ray meets them that much further along 1 / n.z.
            worstGap = std::max(worstGap, std::abs(hit.depth() - (-center.z - normal.z)) * normal.z);
        }
    std::printf("analytic sphere vs tessellation (r^2 <= 0.9): worst normal %.2e, gap along the normal %.2e\n", worstNormal,
                worstGap);
    EXPECT_LT(worstNormal, 1e-3);
    EXPECT_LT(worstGap, 2e-4);
}

TEST_F(GBufferTest, CameraChangesApplyWithoutRecompiling) {
    build(makeProceduralModel("torus"), randomSize(80, 112), randomSize(64, 96), "none");
    inputs.camera = randomCamera(Camera::Projection::Perspective, 3.5f);
    inputs.camera.fovYDegrees = std::uniform_real_distribution<float>(35.0f, 50.0f)(random);
    expectMatches(render(), reference());
    const uint64_t compiles = graph->statistics().compileCount;
    // Another view and projection, same compiled graph.
    inputs.camera = randomCamera(Camera::Projection::Orthographic, 4.0f);
    inputs.camera.orthoHeight = 3.2f;
    expectMatches(render(), reference());
    EXPECT_EQ(graph->statistics().compileCount, compiles) << "a camera change recompiled the graph";
}

TEST_F(GBufferTest, MaterialsTexturesAndDepthOrderOfSeveralMeshes) {
    // A unit sphere and a smaller one in front of it, each its own material with random
    // factors and random wrap modes (two different pairs, so two samplers) over one texture,
    // texture coordinates in [-1, 2] so that the wraps show: albedo = factor x bilinear
    // sRGB-decoded texture. A third, untextured sphere reads the white fallback. The small
    // and the untextured one have vertex colours, by normal with a random tint (smooth: a
    // colour that jumps from vertex to vertex would measure the rasterizer's sample snapping),
    // decoded from sRGB and interpolated: albedo x vertex colour.
    Scene model;
    Mesh big = makeProceduralModel("sphere").meshes[0], small = big, plain = big;
    for (Vertex& vertex : big.vertices) vertex.uv = vertex.uv * 3.0f - 1.0f;
    for (Vertex& vertex : small.vertices) vertex.uv = vertex.uv * 3.0f - 1.0f;
    std::uniform_real_distribution<float> unit(0.05f, 1.0f);
    for (Mesh* colored : {&small, &plain}) {
        const glm::vec3 tint(unit(random), unit(random), unit(random));
        for (Vertex& vertex : colored->vertices)
            vertex.color = glm::u8vec4(glm::round(255.0f * tint * (0.5f + 0.5f * vertex.normal)), 255);
    }
    big.material = 0;
    transformMesh(small, glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.3f, 0.9f)), glm::vec3(0.45f)));
    small.material = 1;
    transformMesh(plain, glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, -0.4f, 0.9f)), glm::vec3(0.3f)));
    plain.material = 2;
    model.meshes = {big, small, plain};
    for (int m = 0; m < 3; ++m)
        model.materials.push_back({{unit(random), unit(random), unit(random), 1.0f}, m < 2 ? 0 : -1, 0.0f, unit(random)});
    const auto randomWrap = [&] { return TextureWrap(std::uniform_int_distribution<int>(0, 2)(random)); };
    model.materials[0].wrapU = randomWrap();
    model.materials[0].wrapV = randomWrap();
    do {
        model.materials[1].wrapU = randomWrap();
        model.materials[1].wrapV = randomWrap();
    } while (model.materials[1].wrapU == model.materials[0].wrapU && model.materials[1].wrapV == model.materials[0].wrapV);
    TextureRGBA8 texture{4, 4, std::vector<uint8_t>(4 * 4 * 4)};
    for (uint8_t& texel : texture.texels) texel = uint8_t(std::uniform_int_distribution<int>(0, 255)(random));
    model.textures = {texture};
    model.bounds = computeBounds(model.meshes);

    build(model, randomSize(80, 112), randomSize(80, 112), "back");
    Camera camera;  // on +Z, so the small sphere hides part of the big one
    camera.eye = {0.2f, -0.1f, 4.0f};
    camera.fovYDegrees = 40.0f;
    camera.nearPlane = 0.5f;
    inputs.camera = camera;
    const RayCaster caster = reference();
    expectMatches(render(), caster);
    const std::vector<Hit> hits = caster.cast();
    uint32_t seen[3] = {0, 0, 0};
    for (const Hit& hit : hits)
        if (hit.covered) ++seen[hit.material];
    EXPECT_GT(seen[0], 100u);
    EXPECT_GT(seen[1], 100u);
    EXPECT_GT(seen[2], 30u);
}

TEST_F(GBufferTest, WithoutASceneEveryPixelIsBackground) {
    build(makeProceduralModel("sphere"), 33, 17, "none");
    inputs.scene = nullptr;
    const GBufferImages images = render();
    for (size_t i = 0; i < images.depth.size(); ++i) {
        ASSERT_EQ(images.normal[i], glm::vec4(0.0f));
        ASSERT_EQ(images.albedo[i], glm::vec4(0.0f));
        ASSERT_EQ(images.depth[i], 0.0f);
    }
}

// The camera inside two overlapping spheres, where every face it sees is a back face: the
// single-sided sphere (material 0) vanishes under `material` and `back`, the double-sided
// one (material 1) only under `back`. `cull` changes between frames without a rebuild.
TEST_F(GBufferTest, CullFollowsDoubleSidedMaterialsAndChangesBetweenFrames) {
    Scene model;
    const Mesh sphere = makeProceduralModel("sphere").meshes[0];
    model.meshes = {sphere, sphere};
    for (int m = 0; m < 2; ++m) {
        const glm::vec3 center(m == 0 ? -0.5f : 0.5f, 0.0f, 0.0f);
        transformMesh(model.meshes[m], glm::scale(glm::translate(glm::mat4(1.0f), center), glm::vec3(2.0f)));
        model.meshes[m].material = uint32_t(m);
    }
    model.materials = {Material{}, Material{.doubleSided = true}};
    model.bounds = computeBounds(model.meshes);
    build(model, randomSize(64, 96), randomSize(48, 72), "material");
    // Looking toward +X, the single-sided sphere's wall is the nearer one in every pixel.
    std::uniform_real_distribution<float> off(-0.4f, 0.4f);
    Camera camera;
    camera.eye = glm::vec3(0.0f);
    camera.target = glm::normalize(glm::vec3(1.0f, off(random), off(random)));
    camera.up = glm::cross(camera.target, randomUnit());
    camera.nearPlane = 0.05f;
    camera.farPlane = 10.0f;
    inputs.camera = camera;
    for (const auto& [rule, shownMaterial] : {std::pair{"material", 1}, std::pair{"none", 0}}) {
        EXPECT_FALSE(setCull(rule)) << rule;
        const RayCaster caster = reference();
        expectMatches(render(), caster);
        std::array<uint32_t, 2> seen{0, 0};
        for (const Hit& hit : caster.cast()) seen[hit.material] += hit.covered;
        EXPECT_EQ(seen[size_t(shownMaterial)], width * height) << rule << ": material " << shownMaterial << " fills the view";
    }
    EXPECT_FALSE(setCull("back"));
    for (const glm::vec4& normal : render().normal) ASSERT_EQ(normal.w, 0.0f) << "back: only back faces in view";
}

TEST(GBufferNodeTest, RegistersItsTypeWithDescribedSlotsAndParams) {
    const NodeTypeInfo* info = NodeRegistry::instance().find("GBuffer");
    ASSERT_EQ(info, &GBufferNode::typeInfo());
    EXPECT_TRUE(info->inputs.empty());
    ASSERT_EQ(info->outputs.size(), 3u);
    for (const char* slot : {"normal", "depth", "albedo"}) {
        ASSERT_NE(info->output(slot), nullptr) << slot;
        EXPECT_FALSE(info->output(slot)->description.empty()) << slot;
    }
    ASSERT_NE(info->param("cull"), nullptr);
    EXPECT_FALSE(info->param("cull")->description.empty());
    EXPECT_FALSE(info->param("cull")->changesGraph) << "the cull mode is dynamic state";
    EXPECT_EQ(info->param("cull")->defaultValue, "material");
}

TEST(GpuSceneTest, RejectsMeshesWithUnknownMaterialsAndEmptyScenes) {
    Scene scene = makeProceduralModel("sphere");
    scene.meshes[0].material = 3;
    try {
        GpuScene gpu(test::gpuContext(), scene);
        FAIL() << "no error for material 3 of 1";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("material 3"), std::string::npos) << error.what();
    }
    scene.meshes.clear();
    EXPECT_THROW(GpuScene(test::gpuContext(), scene), Error);
}

// Misses of a FIFO post-transform cache of `size` vertices per triangle (ACMR), simulated here
// apart from meshoptimizer's own analysis.
double fifoMissesPerTriangle(const std::vector<uint32_t>& indices, size_t size) {
    std::vector<uint32_t> cache;
    size_t misses = 0;
    for (uint32_t index : indices) {
        if (std::find(cache.begin(), cache.end(), index) != cache.end()) continue;
        ++misses;
        cache.push_back(index);
        if (cache.size() > size) cache.erase(cache.begin());
    }
    return double(misses) / double(indices.size() / 3);
}

TEST_F(GBufferTest, UploadOrdersAShuffledMeshForTheVertexCacheAndKeepsItsTriangles) {
    // A 60 x 60 quad grid with its vertices and triangles shuffled and each triangle's
    // indices rotated (winding kept), as an unordered scan may come.
    constexpr uint32_t n = 60;
    Mesh mesh;
    for (uint32_t y = 0; y <= n; ++y)
        for (uint32_t x = 0; x <= n; ++x)
            mesh.vertices.push_back({{float(x), float(y), 0.1f * float((x * 7 + y * 3) % 5)}, {0, 0, 1}, {0, 0}});
    std::vector<std::array<uint32_t, 3>> triangles;
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
            triangles.push_back({a, b, d});
            triangles.push_back({a, d, c});
        }
    std::vector<uint32_t> permutation(mesh.vertices.size());
    for (uint32_t i = 0; i < permutation.size(); ++i) permutation[i] = i;
    std::shuffle(permutation.begin(), permutation.end(), random);
    std::vector<Vertex> shuffled(mesh.vertices.size());
    for (uint32_t i = 0; i < permutation.size(); ++i) shuffled[permutation[i]] = mesh.vertices[i];
    mesh.vertices = shuffled;
    std::shuffle(triangles.begin(), triangles.end(), random);
    for (auto& t : triangles) {
        std::rotate(t.begin(), t.begin() + std::uniform_int_distribution<int>(0, 2)(random), t.end());
        for (uint32_t i : t) mesh.indices.push_back(permutation[i]);
    }
    Scene model;
    model.meshes.push_back(mesh);
    model.materials.emplace_back();
    model.bounds = computeBounds(model.meshes);

    const GpuScene uploaded(context(), model);
    const auto vertices = fromBytes<Vertex>(readBuffer(context(), uploaded.vertexBuffer()));
    const auto indices = fromBytes<uint32_t>(readBuffer(context(), uploaded.indexBuffer()));
    // The same triangles: as position triples rotated to start at their smallest, sorted.
    const auto canonical = [](const std::vector<Vertex>& v, const std::vector<uint32_t>& index) {
        std::vector<std::array<float, 9>> out;
        for (size_t t = 0; t < index.size(); t += 3) {
            std::array<glm::vec3, 3> p{v[index[t]].position, v[index[t + 1]].position, v[index[t + 2]].position};
            const auto less = [](const glm::vec3& a, const glm::vec3& b) {
                return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
            };
            std::rotate(p.begin(), std::min_element(p.begin(), p.end(), less), p.end());
            out.push_back({p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z});
        }
        std::sort(out.begin(), out.end());
        return out;
    };
    ASSERT_EQ(indices.size(), mesh.indices.size());
    ASSERT_EQ(vertices.size(), mesh.vertices.size());
    EXPECT_EQ(canonical(vertices, indices), canonical(mesh.vertices, mesh.indices));
    // Cache order: a shuffled grid misses about 3 vertices per triangle in a 16-entry FIFO; a
    // cache-ordered grid under 1 (the bound is 0.5 for a large regular grid).
    const double before = fifoMissesPerTriangle(mesh.indices, 16), after = fifoMissesPerTriangle(indices, 16);
    EXPECT_GT(before, 2.5);
    EXPECT_LT(after, 0.9) << "before " << before;
    // Fetch order: the vertices are stored in the order the triangles first use them.
    uint32_t nextNew = 0;
    std::vector<bool> seen(vertices.size(), false);
    for (uint32_t index : indices)
        if (!seen[index]) {
            ASSERT_EQ(index, nextNew) << "vertex stored out of first-use order";
            seen[index] = true;
            ++nextNew;
        }
}

}  // namespace
}  // namespace lw
