#include "lightwarp/environment_cosine_power.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/error.hpp"

namespace lw {

uint32_t cosinePowerGridHeight(int exponent) {
    if (exponent <= 1) return 64;
    uint32_t height = 128;
    while (double(height) < 16.0 * std::sqrt(double(exponent))) height *= 2;
    return height;
}

ImageRGBA32F environmentCosinePower(const ImageRGBA32F& map, int exponent) {
    requireLatLong(map, "environmentCosinePower");
    if (exponent < 1 || exponent > kMaxCosinePowerExponent)
        throw Error("environmentCosinePower: exponent " + std::to_string(exponent) + " is outside 1.." +
                    std::to_string(kMaxCosinePowerExponent));
    const uint32_t height = cosinePowerGridHeight(exponent), width = 2 * height;
    constexpr double pi = std::numbers::pi;
    // Taps below this share of the kernel's peak are left out (their sum is below 1e-7 of the total).
    const double smallest = 1e-7;
    // The input grid: the map's bilinear lookups averaged over each cell.
    const MipChain sampler({map});
    const uint32_t k = std::max(4u, (map.height + height - 1) / height);
    std::vector<glm::dvec3> cells(size_t(width) * height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            glm::dvec3 sum(0.0);
            for (uint32_t j = 0; j < k; ++j)
                for (uint32_t i = 0; i < k; ++i)
                    sum += sampler.bilinear(0, {(x + (i + 0.5) / k) / width, (y + (j + 0.5) / k) / height});
            cells[size_t(y) * width + x] = sum / double(k * k);
        }
    std::vector<double> sinTheta(height), cosTheta(height), solidAngle(height), cosPhi(width);
    for (uint32_t y = 0; y < height; ++y) {
        sinTheta[y] = std::sin(pi * (y + 0.5) / height);
        cosTheta[y] = std::cos(pi * (y + 0.5) / height);
        solidAngle[y] = latLongTexelSolidAngle(width, height, y);
    }
    for (uint32_t dx = 0; dx < width; ++dx) cosPhi[dx] = std::cos(2.0 * pi * dx / width);
    // Around an output texel the kernel depends only on the two rows and the column offset:
    // built once per output row, then slid along it. Rows are independent: spread over threads.
    struct Tap {
        uint32_t row, offset;
        double weight;
    };
    std::vector<glm::dvec3> out(size_t(width) * height, glm::dvec3(0.0));
    const auto filterRow = [&](uint32_t yo, std::vector<Tap>& taps) {
        taps.clear();
        double total = 0.0;
        for (uint32_t yi = 0; yi < height; ++yi)
            for (uint32_t dx = 0; dx < width; ++dx) {
                const double c = cosTheta[yo] * cosTheta[yi] + sinTheta[yo] * sinTheta[yi] * cosPhi[dx];
                if (!(c > 0.0)) continue;
                const double kernel = std::pow(c, exponent);
                if (kernel < smallest) continue;
                taps.push_back({yi, dx, kernel * solidAngle[yi]});
                total += kernel * solidAngle[yi];
            }
        glm::dvec3* row = &out[size_t(yo) * width];
        for (const Tap& tap : taps) {
            const glm::dvec3* in = &cells[size_t(tap.row) * width];
            const double w = tap.weight / total;
            const uint32_t wrapped = width - tap.offset;  // output columns whose input wraps around
            for (uint32_t x = 0; x < wrapped; ++x) row[x] += w * in[x + tap.offset];
            for (uint32_t x = wrapped; x < width; ++x) row[x] += w * in[x - wrapped];
        }
    };
    const uint32_t threadCount = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
    {
        std::vector<std::jthread> threads;  // joined on leaving the scope, also if starting one throws
        for (uint32_t t = 0; t < threadCount; ++t)
            threads.emplace_back([&, t] {
                std::vector<Tap> taps;
                for (uint32_t yo = t; yo < height; yo += threadCount) filterRow(yo, taps);
            });
    }
    ImageRGBA32F filtered{width, height, std::vector<float>(size_t(width) * height * 4, 1.0f), 0};
    for (size_t i = 0; i < out.size(); ++i)
        for (int c = 0; c < 3; ++c)  // rounded to the GPU's half floats: the CPU twin reads what the GPU does
            filtered.texels[i * 4 + c] = glm::unpackHalf1x16(glm::packHalf1x16(static_cast<float>(out[i][c])));
    return filtered;
}

}  // namespace lw
