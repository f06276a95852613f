// The compare measures (docs/reports.md): the summed-area-table window
// statistics against a brute-force double computation on fresh random images
// with random coverage, and against windows whose standard deviation is known
// in closed form.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_metrics.hpp"

namespace lw {
namespace {

// Direct definition: every covered pixel whose window is inside the image and
// covered, window mean then the mean squared deviation from it.
LocalContrast bruteForce(const MaskedImage& image, uint32_t radius) {
    const int r = int(radius), w = int(image.width), h = int(image.height);
    double total = 0.0;
    size_t windows = 0;
    for (int y = r; y + r < h; ++y) {
        for (int x = r; x + r < w; ++x) {
            bool full = true;
            double sum = 0.0;
            for (int dy = -r; dy <= r && full; ++dy)
                for (int dx = -r; dx <= r && full; ++dx) {
                    const size_t i = size_t(y + dy) * w + (x + dx);
                    full = image.covered[i] != 0;
                    sum += image.values[i];
                }
            if (!full) continue;
            const double n = double((2 * r + 1) * (2 * r + 1)), mean = sum / n;
            double squares = 0.0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) squares += std::pow(image.values[size_t(y + dy) * w + (x + dx)] - mean, 2);
            total += std::sqrt(squares / n);
            ++windows;
        }
    }
    return {windows ? total / double(windows) : 0.0, windows};
}

// Coverage as a union of random rectangles (so wide windows fit) with scattered
// holes.
std::vector<uint8_t> randomCoverage(std::mt19937& rng, uint32_t width, uint32_t height) {
    std::vector<uint8_t> covered(size_t(width) * height, 0);
    std::uniform_int_distribution<uint32_t> px(0, width - 1), py(0, height - 1);
    for (int rect = 0; rect < 4; ++rect) {
        uint32_t x0 = px(rng), x1 = px(rng), y0 = py(rng), y1 = py(rng);
        if (x0 > x1) std::swap(x0, x1);
        if (y0 > y1) std::swap(y0, y1);
        for (uint32_t y = y0; y <= y1; ++y)
            for (uint32_t x = x0; x <= x1; ++x) covered[size_t(y) * width + x] = 1;
    }
    for (int hole = 0; hole < 6; ++hole) covered[size_t(py(rng)) * width + px(rng)] = 0;
    return covered;
}

// Gray RGBA image of luminance exp(logValue(x, y)) (the Rec. 709 weights sum to
// 1), alpha 1 inside the rectangle [x0, x1) x [y0, y1), 0 outside.
template <typename F>
ImageRGBA32F grayImage(uint32_t width, uint32_t height, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1, F logValue) {
    ImageRGBA32F image{width, height, std::vector<float>(size_t(width) * height * 4, 0.0f)};
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            float* t = &image.texels[(size_t(y) * width + x) * 4];
            t[0] = t[1] = t[2] = float(std::exp(logValue(x, y)));
            t[3] = (x >= x0 && x < x1 && y >= y0 && y < y1) ? 1.0f : 0.0f;
        }
    return image;
}

TEST(ImageMetrics, SummedAreaTablesMatchBruteForceOnRandomImages) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 12; ++trial) {
        const uint32_t width = std::uniform_int_distribution<uint32_t>(20, 90)(rng);
        const uint32_t height = std::uniform_int_distribution<uint32_t>(15, 70)(rng);
        MaskedImage image{width, height, {}, randomCoverage(rng, width, height)};
        // Log luminance far from zero mean, as real images have it (cancellation
        // test).
        std::normal_distribution<double> value(std::uniform_real_distribution<double>(-8.0, 8.0)(rng), 1.5);
        for (size_t i = 0; i < image.covered.size(); ++i) image.values.push_back(image.covered[i] ? value(rng) : 0.0);
        for (uint32_t radius : {1u, 2u, 5u, 7u}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial) + " radius " +
                         std::to_string(radius));
            const LocalContrast expected = bruteForce(image, radius), actual = windowedStdDev(image, radius);
            EXPECT_EQ(actual.windows, expected.windows);
            EXPECT_NEAR(actual.mean, expected.mean, 1e-9 * (1.0 + expected.mean));
        }
    }
}

// windowedCovariance by its definition (pixels covered in both, window means, then the mean
// product of deviations), and its purpose: for one picture plus two independent noises, the
// covariance's root stays at the picture's standard deviation where the variance grows.
TEST(ImageMetrics, WindowedCovarianceMatchesBruteForceAndIgnoresIndependentNoise) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 8; ++trial) {
        const uint32_t width = std::uniform_int_distribution<uint32_t>(20, 90)(rng);
        const uint32_t height = std::uniform_int_distribution<uint32_t>(15, 70)(rng);
        MaskedImage a{width, height, {}, randomCoverage(rng, width, height)};
        MaskedImage b{width, height, {}, a.covered};
        for (int hole = 0; hole < 6; ++hole) b.covered[std::uniform_int_distribution<size_t>(0, b.covered.size() - 1)(rng)] = 0;
        std::normal_distribution<double> value(std::uniform_real_distribution<double>(-8.0, 8.0)(rng), 1.5);
        for (size_t i = 0; i < a.covered.size(); ++i) {
            a.values.push_back(value(rng));
            b.values.push_back(0.5 * a.values.back() + value(rng));
        }
        for (uint32_t radius : {1u, 2u, 5u}) {
            const int r = int(radius), w = int(width), h = int(height);
            double total = 0.0;
            size_t windows = 0;
            for (int y = r; y + r < h; ++y)
                for (int x = r; x + r < w; ++x) {
                    bool full = true;
                    double sumA = 0.0, sumB = 0.0;
                    for (int dy = -r; dy <= r; ++dy)
                        for (int dx = -r; dx <= r; ++dx) {
                            const size_t i = size_t(y + dy) * w + (x + dx);
                            full = full && a.covered[i] && b.covered[i];
                            sumA += a.values[i], sumB += b.values[i];
                        }
                    if (!full) continue;
                    const double n = double((2 * r + 1) * (2 * r + 1));
                    double products = 0.0;
                    for (int dy = -r; dy <= r; ++dy)
                        for (int dx = -r; dx <= r; ++dx) {
                            const size_t i = size_t(y + dy) * w + (x + dx);
                            products += (a.values[i] - sumA / n) * (b.values[i] - sumB / n);
                        }
                    total += std::sqrt(std::max(products / n, 0.0));
                    ++windows;
                }
            const LocalContrast actual = windowedCovariance(a, b, radius);
            EXPECT_EQ(actual.windows, windows) << "trial " << trial << " radius " << radius;
            EXPECT_NEAR(actual.mean, windows ? total / double(windows) : 0.0, 1e-9 * (1.0 + actual.mean));
        }
    }
    // A smooth picture (std 0.1 in a 5x5 window) under noise of std 0.2, twice independently.
    const uint32_t width = 200, height = 150;
    MaskedImage picture{width, height, std::vector<double>(size_t(width) * height),
                        std::vector<uint8_t>(size_t(width) * height, 1)};
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) picture.values[size_t(y) * width + x] = 0.1 * std::sqrt(2.0) * std::sin(0.9 * x);
    MaskedImage noisyA = picture, noisyB = picture;
    std::normal_distribution<double> noise(0.0, 0.2);
    for (size_t i = 0; i < picture.values.size(); ++i) noisyA.values[i] += noise(rng), noisyB.values[i] += noise(rng);
    const double clean = windowedStdDev(picture, 2).mean;
    EXPECT_GT(windowedStdDev(noisyA, 2).mean, 1.8 * clean) << "the noise passes for contrast in the variance";
    EXPECT_NEAR(windowedCovariance(noisyA, noisyB, 2).mean, clean, 0.15 * clean) << "but not in the covariance";
}

TEST(ImageMetrics, CompareMatchesBruteForceWithFloorAndCoverage) {
    const uint32_t seed = test::testSeed();
    std::mt19937 rng(seed);
    const uint32_t width = 64, height = 48;
    std::vector<uint8_t> covered = randomCoverage(rng, width, height);
    // One hole-free 24x20 block, so that radius 5 has whole windows whatever the seed
    // (random rectangles alone left none for seed 9).
    const uint32_t blockX = std::uniform_int_distribution<uint32_t>(0, width - 24)(rng);
    const uint32_t blockY = std::uniform_int_distribution<uint32_t>(0, height - 20)(rng);
    for (uint32_t y = blockY; y < blockY + 20; ++y)
        for (uint32_t x = blockX; x < blockX + 24; ++x) covered[size_t(y) * width + x] = 1;
    ImageRGBA32F warped{width, height, std::vector<float>(size_t(width) * height * 4)}, unwarped = warped;
    std::uniform_real_distribution<double> logRadiance(-6.0, 3.0), unit(0.0, 1.0);
    for (size_t i = 0; i < covered.size(); ++i)
        for (ImageRGBA32F* image : {&warped, &unwarped}) {
            float* t = &image->texels[i * 4];
            // Some black surface pixels, which only the floor keeps finite.
            for (int c = 0; c < 3; ++c) t[c] = unit(rng) < 0.05 ? 0.0f : float(std::exp(logRadiance(rng)));
            t[3] = covered[i] ? 1.0f : 0.0f;
        }
    const std::vector<uint32_t> radii{2, 5};
    const ImageComparison comparison = compareImages(warped, unwarped, radii);

    auto lum = [](const ImageRGBA32F& image, size_t i) {
        return 0.2126 * image.texels[i * 4] + 0.7152 * image.texels[i * 4 + 1] + 0.0722 * image.texels[i * 4 + 2];
    };
    double warpedSum = 0, unwarpedSum = 0;
    size_t surface = 0;
    for (size_t i = 0; i < covered.size(); ++i)
        if (covered[i]) warpedSum += lum(warped, i), unwarpedSum += lum(unwarped, i), ++surface;
    ASSERT_EQ(comparison.surfacePixels, surface) << "seed " << seed;
    EXPECT_NEAR(comparison.meanLuminanceWarped, warpedSum / surface, 1e-12 * warpedSum / surface);
    EXPECT_NEAR(comparison.luminanceRatio, warpedSum / unwarpedSum, 1e-12 * warpedSum / unwarpedSum);
    const double floor = 1e-3 * unwarpedSum / surface;
    EXPECT_NEAR(comparison.luminanceFloor, floor, 1e-15 + 1e-12 * floor);
    auto logImage = [&](const ImageRGBA32F& image) {
        MaskedImage result{width, height, {}, covered};
        for (size_t i = 0; i < covered.size(); ++i)
            result.values.push_back(covered[i] ? std::log(std::max(lum(image, i), floor)) : 0.0);
        return result;
    };
    ASSERT_EQ(comparison.contrast.size(), 2u);
    for (size_t k = 0; k < radii.size(); ++k) {
        const LocalContrast w = bruteForce(logImage(warped), radii[k]), u = bruteForce(logImage(unwarped), radii[k]);
        const ContrastComparison& c = comparison.contrast[k];
        SCOPED_TRACE("seed " + std::to_string(seed) + " radius " + std::to_string(radii[k]));
        EXPECT_EQ(c.radius, radii[k]);
        EXPECT_EQ(c.windows, w.windows);
        EXPECT_GT(c.windows, 0u) << "the random coverage leaves whole windows";
        EXPECT_NEAR(c.warped, w.mean, 1e-9);
        EXPECT_NEAR(c.unwarped, u.mean, 1e-9);
        EXPECT_NEAR(c.ratio, w.mean / u.mean, 1e-9);
    }
}

// A one-pixel checkerboard of log luminance a and b: every (2r+1)^2 = n window
// holds (n+1)/2 of one and (n-1)/2 of the other, so its standard deviation is
// |a - b| sqrt(p (1 - p)) with p = (n+1)/(2n), that is |a - b| sqrt(n^2 - 1) /
// (2n).
TEST(ImageMetrics, CheckerboardWindowStdDevIsAnalytic) {
    const double a = 0.7, b = -1.9;
    // Surface [5, 55) x [4, 40) of a 60x44 image: whole windows at (50 - 2r) x
    // (36 - 2r) pixels.
    const ImageRGBA32F image = grayImage(60, 44, 5, 55, 4, 40, [&](uint32_t x, uint32_t y) { return (x + y) % 2 ? a : b; });
    for (uint32_t radius : {1u, 2u, 5u}) {
        const double n = std::pow(2.0 * radius + 1.0, 2);
        const LocalContrast contrast = windowedStdDev(logLuminance(image, image, 1e-6), radius);
        EXPECT_EQ(contrast.windows, size_t(50 - 2 * radius) * (36 - 2 * radius)) << radius;
        EXPECT_NEAR(contrast.mean, std::abs(a - b) * std::sqrt(n * n - 1.0) / (2.0 * n), 1e-6) << radius;
    }
}

// log L = g x: a window holds 2r+1 columns of values g (x0 + k), whose standard
// deviation is g sqrt(((2r+1)^2 - 1) / 12) = g sqrt(r (r + 1) / 3).
TEST(ImageMetrics, LogLuminanceRampWindowStdDevIsAnalytic) {
    const double g = 0.13;
    const ImageRGBA32F image = grayImage(40, 30, 0, 40, 0, 30, [&](uint32_t x, uint32_t) { return g * x - 2.0; });
    for (uint32_t radius : {2u, 5u}) {
        const LocalContrast contrast = windowedStdDev(logLuminance(image, image, 1e-6), radius);
        EXPECT_EQ(contrast.windows, size_t(40 - 2 * radius) * (30 - 2 * radius));
        EXPECT_NEAR(contrast.mean, g * std::sqrt(radius * (radius + 1) / 3.0), 1e-6) << radius;
    }
}

// L_w = k L_u^gamma (all above the floor): log contrast scales by gamma, mean
// luminance by mean(k L^gamma) / mean(L); with gamma = 1 the contrast ratio is
// exactly 1.
TEST(ImageMetrics, PowerLawOfLuminanceScalesContrastByItsExponent) {
    const auto base = [](uint32_t x, uint32_t y) { return 0.5 * std::sin(0.4 * x) + 0.3 * std::cos(0.7 * y); };
    const ImageRGBA32F unwarped = grayImage(48, 36, 3, 45, 2, 34, base);
    for (const double gamma : {1.0, 1.7}) {
        const double k = 2.5;
        const ImageRGBA32F warped =
            grayImage(48, 36, 3, 45, 2, 34, [&](uint32_t x, uint32_t y) { return std::log(k) + gamma * base(x, y); });
        const std::vector<uint32_t> radii{2, 5};
        const ImageComparison comparison = compareImages(warped, unwarped, radii);
        for (const ContrastComparison& c : comparison.contrast) EXPECT_NEAR(c.ratio, gamma, 1e-6) << c.radius;
        if (gamma == 1.0) {
            EXPECT_NEAR(comparison.luminanceRatio, k, 1e-6);
        }
    }
}

// Black surface pixels take log(floor), floor = 1e-3 * mean unwarped surface
// luminance: a checkerboard of L and 0 has window std |log L - log floor|
// sqrt(n^2 - 1) / (2n).
TEST(ImageMetrics, BlackPixelsTakeTheSharedFloor) {
    const double L = 3.0;
    ImageRGBA32F image = grayImage(30, 30, 0, 30, 0, 30, [&](uint32_t, uint32_t) { return std::log(L); });
    for (size_t i = 0; i < 900; ++i)
        if ((i % 30 + i / 30) % 2)
            for (int c = 0; c < 3; ++c) image.texels[i * 4 + c] = 0.0f;
    const std::vector<uint32_t> radii{2};
    const ImageComparison comparison = compareImages(image, image, radii);
    const double meanLuminance = L * 450.0 / 900.0, floor = 1e-3 * meanLuminance, n = 25.0;
    EXPECT_NEAR(comparison.luminanceFloor, floor, 1e-12);
    EXPECT_NEAR(comparison.contrast[0].unwarped, std::log(L / floor) * std::sqrt(n * n - 1) / (2 * n), 1e-6);
    EXPECT_DOUBLE_EQ(comparison.contrast[0].ratio, 1.0);
}

TEST(ImageMetrics, RejectsDifferentSizesAndImagesWithoutSurface) {
    const ImageRGBA32F small = grayImage(8, 8, 0, 8, 0, 8, [](uint32_t, uint32_t) { return 0.0; });
    const ImageRGBA32F other = grayImage(9, 8, 0, 9, 0, 8, [](uint32_t, uint32_t) { return 0.0; });
    const ImageRGBA32F empty = grayImage(8, 8, 0, 0, 0, 0, [](uint32_t, uint32_t) { return 0.0; });
    const std::vector<uint32_t> radii{2};
    EXPECT_THROW(compareImages(small, other, radii), Error);
    EXPECT_THROW(compareImages(empty, small, radii), Error);
    EXPECT_THROW(logLuminance(small, small, 0.0), Error);
}

}  // namespace
}  // namespace lw
