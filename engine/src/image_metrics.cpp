#include "lightwarp/image_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lightwarp/error.hpp"

namespace lw {
namespace {

// (width + 1) x (height + 1) table: entry (x, y) sums f over the pixels above
// and left of it.
template <typename F>
std::vector<double> summedArea(uint32_t width, uint32_t height, F f) {
    const size_t stride = size_t(width) + 1;
    std::vector<double> table(stride * (size_t(height) + 1), 0.0);
    for (uint32_t y = 0; y < height; ++y) {
        double row = 0.0;
        for (uint32_t x = 0; x < width; ++x) {
            row += f(size_t(y) * width + x);
            table[(y + 1) * stride + x + 1] = table[y * stride + x + 1] + row;
        }
    }
    return table;
}

void requireSameSize(const ImageRGBA32F& a, const ImageRGBA32F& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("image comparison: sizes differ (" + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                    std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
}

bool coveredAt(const ImageRGBA32F& image, size_t pixel) { return image.texels[pixel * 4 + 3] > 0.5f; }

double luminanceAt(const ImageRGBA32F& image, size_t pixel) {
    const float* t = &image.texels[pixel * 4];
    return luminance709(t[0], t[1], t[2]);
}

}  // namespace

LocalContrast windowedCovariance(const MaskedImage& a, const MaskedImage& b, uint32_t radius) {
    if (a.width != b.width || a.height != b.height)
        throw Error("windowed covariance: images of " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
    const size_t pixels = size_t(a.width) * a.height;
    const auto covered = [&](size_t i) { return a.covered[i] && b.covered[i]; };
    // Sums of (v - shift): with shift the surface mean, the products stay small
    // and E[ab] - E[a]E[b] loses little to cancellation.
    double shiftA = 0.0, shiftB = 0.0;
    size_t coveredCount = 0;
    for (size_t i = 0; i < pixels; ++i)
        if (covered(i)) shiftA += a.values[i], shiftB += b.values[i], ++coveredCount;
    if (coveredCount == 0) return {};
    shiftA /= double(coveredCount), shiftB /= double(coveredCount);
    auto centeredA = [&](size_t i) { return covered(i) ? a.values[i] - shiftA : 0.0; };
    auto centeredB = [&](size_t i) { return covered(i) ? b.values[i] - shiftB : 0.0; };
    const std::vector<double> count = summedArea(a.width, a.height, [&](size_t i) { return double(covered(i)); });
    const std::vector<double> sumA = summedArea(a.width, a.height, centeredA);
    const std::vector<double> sumB = summedArea(a.width, a.height, centeredB);
    const std::vector<double> products = summedArea(a.width, a.height, [&](size_t i) { return centeredA(i) * centeredB(i); });

    const size_t stride = size_t(a.width) + 1, side = 2 * size_t(radius) + 1;
    const double area = double(side * side);
    auto box = [&](const std::vector<double>& table, size_t x0,
                   size_t y0) {  // window with top-left (x0, y0)
        const size_t x1 = x0 + side, y1 = y0 + side;
        return table[y1 * stride + x1] - table[y0 * stride + x1] - table[y1 * stride + x0] + table[y0 * stride + x0];
    };
    LocalContrast result;
    double total = 0.0;
    for (size_t y = radius; y + radius < a.height; ++y) {
        for (size_t x = radius; x + radius < a.width; ++x) {
            if (!covered(y * a.width + x) || box(count, x - radius, y - radius) != area) continue;
            const double covariance = box(products, x - radius, y - radius) / area -
                                      box(sumA, x - radius, y - radius) / area * (box(sumB, x - radius, y - radius) / area);
            total += std::sqrt(std::max(covariance, 0.0));
            ++result.windows;
        }
    }
    if (result.windows > 0) result.mean = total / double(result.windows);
    return result;
}

LocalContrast windowedStdDev(const MaskedImage& image, uint32_t radius) { return windowedCovariance(image, image, radius); }

MaskedImage logLuminance(const ImageRGBA32F& image, const ImageRGBA32F& coverageFrom, double floor) {
    requireSameSize(image, coverageFrom);
    if (!(floor > 0.0)) throw Error("log luminance: the floor must be positive, got " + std::to_string(floor));
    MaskedImage result{image.width, image.height, {}, {}};
    const size_t pixels = size_t(image.width) * image.height;
    result.values.assign(pixels, 0.0);
    result.covered.assign(pixels, 0);
    for (size_t i = 0; i < pixels; ++i) {
        if (!coveredAt(coverageFrom, i)) continue;
        result.covered[i] = 1;
        result.values[i] = std::log(std::max(luminanceAt(image, i), floor));
    }
    return result;
}

ImageComparison compareImages(const ImageRGBA32F& warped, const ImageRGBA32F& unwarped, std::span<const uint32_t> radii,
                              double relativeFloor) {
    requireSameSize(warped, unwarped);
    ImageComparison result;
    const size_t pixels = size_t(warped.width) * warped.height;
    double warpedSum = 0.0, unwarpedSum = 0.0;
    for (size_t i = 0; i < pixels; ++i) {
        if (!coveredAt(warped, i)) continue;
        warpedSum += luminanceAt(warped, i);
        unwarpedSum += luminanceAt(unwarped, i);
        ++result.surfacePixels;
    }
    if (result.surfacePixels == 0) throw Error("image comparison: no surface pixels (alpha > 0.5) in the warped image");
    auto ratio = [](double a, double b) { return b != 0.0 ? a / b : 0.0; };
    result.meanLuminanceWarped = warpedSum / double(result.surfacePixels);
    result.meanLuminanceUnwarped = unwarpedSum / double(result.surfacePixels);
    result.luminanceRatio = ratio(result.meanLuminanceWarped, result.meanLuminanceUnwarped);
    // A black unwarped image still needs a positive floor: fall back to the
    // absolute one.
    result.luminanceFloor = result.meanLuminanceUnwarped > 0.0 ? relativeFloor * result.meanLuminanceUnwarped : relativeFloor;

    const MaskedImage warpedLog = logLuminance(warped, warped, result.luminanceFloor);
    const MaskedImage unwarpedLog = logLuminance(unwarped, warped, result.luminanceFloor);
    for (const uint32_t radius : radii) {
        const LocalContrast w = windowedStdDev(warpedLog, radius), u = windowedStdDev(unwarpedLog, radius);
        result.contrast.push_back({radius, w.windows, w.mean, u.mean, ratio(w.mean, u.mean)});
    }
    return result;
}

}  // namespace lw
