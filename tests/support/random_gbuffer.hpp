#pragma once
// Random inputs of the screen-space node tests (ScreenNodeRun): G-buffers of blocks at
// depth layers, with edges between blocks and holes inside them, and random colours.
// Header-only, like curvature_scenes.hpp: the support library does not see the reference.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "curvature_scenes.hpp"
#include "lightwarp/reference/curvature.hpp"

namespace lw::test {

// How randomBlockGBuffer fills a block: a layer drawn from 0 to `layers` (that last value
// is the background), the depth of a layer and the tilt of the block's normals (drawn
// after its layer).
struct BlockRule {
    int layers;
    std::function<double(int layer)> depth;
    std::function<double(Seeded&)> tilt;
};

// Blocks of 4-15 random rows by 4-23 random columns, each at a layer of `rule`'s with a depth
// jitter of at most 0.5 % and normals tilted by up to the block's tilt per axis; 1 % of the
// pixels are background holes. The normals as the GPU reads them (RGBA16F).
inline reference::GBufferView randomBlockGBuffer(Seeded& random, uint32_t width, uint32_t height, const BlockRule& rule) {
    reference::GBufferView g{width, height, std::vector<glm::vec4>(size_t(width) * height, glm::vec4(0.0f)),
                             std::vector<float>(size_t(width) * height, 0.0f)};
    for (uint32_t y0 = 0; y0 < height;) {
        const uint32_t rows = uint32_t(random.uniform(4, 16));
        for (uint32_t x0 = 0; x0 < width;) {
            const uint32_t columns = uint32_t(random.uniform(4, 24));
            const int layer = int(random.uniform(0, rule.layers + 1));
            const double tilt = rule.tilt(random);
            for (uint32_t y = y0; y < std::min(height, y0 + rows); ++y)
                for (uint32_t x = x0; x < std::min(width, x0 + columns); ++x) {
                    if (layer == rule.layers || random.uniform(0, 1) < 0.01) continue;
                    const size_t p = size_t(y) * width + x;
                    const glm::dvec3 n =
                        glm::normalize(glm::dvec3(tilt * random.uniform(-1, 1), tilt * random.uniform(-1, 1), 1.0));
                    g.normalCoverage[p] = glm::vec4(glm::vec3(n), 1.0f);
                    g.depth[p] = float(rule.depth(layer) * (1.0 + random.uniform(-0.005, 0.005)));
                }
            x0 += columns;
        }
        y0 += rows;
    }
    return halfPrecisionNormals(std::move(g));
}

// `count` texels, red, green and blue in [0, maxRgb), alpha in [0, 1).
inline std::vector<glm::vec4> randomVec4s(Seeded& random, size_t count, double maxRgb) {
    std::vector<glm::vec4> texels;
    for (size_t p = 0; p < count; ++p)
        texels.emplace_back(random.uniform(0, maxRgb), random.uniform(0, maxRgb), random.uniform(0, maxRgb),
                            random.uniform(0, 1));
    return texels;
}

// The inputs of a formula comparison: a random size, 40-89 x 30-69 pixels, a G-buffer of
// that size by `rule` and a colour per pixel by randomVec4s, drawn in that order.
struct RandomScreenInputs {
    reference::GBufferView gbuffer;
    std::vector<glm::vec4> colors;
};

inline RandomScreenInputs randomScreenInputs(Seeded& random, const BlockRule& rule, double maxRgb) {
    const uint32_t width = uint32_t(random.uniform(40, 90)), height = uint32_t(random.uniform(30, 70));
    reference::GBufferView g = randomBlockGBuffer(random, width, height, rule);
    std::vector<glm::vec4> colors = randomVec4s(random, g.depth.size(), maxRgb);
    return {std::move(g), std::move(colors)};
}

}  // namespace lw::test
