#pragma once
// Image measures of the warped-vs-unwarped comparison (docs/reports.md,
// "compare"): local contrast as the windowed standard deviation of log
// luminance, and mean luminance, over the surface pixels of two linear HDR
// renders of the same view.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "lightwarp/image_io.hpp"

namespace lw {

// Rec. 709 / sRGB primaries' luminance of linear RGB.
inline double luminance709(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

// A scalar image with a coverage mask, row-major, row 0 = top.
struct MaskedImage {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<double> values;
    std::vector<uint8_t> covered;  // 1: surface pixel, 0: background
};

struct LocalContrast {
    double mean = 0.0;   // mean window standard deviation; 0 when no window qualifies
    size_t windows = 0;  // surface pixels whose whole window lies on the surface
};

// Mean, over covered pixels whose (2 radius + 1)^2 window lies inside the image and is
// covered everywhere, of the (population) standard deviation of `values` in that window.
// Summed-area tables in double: O(width * height) for any radius. The variance, a difference
// of table entries, carries a rounding error of about 1e-16 times the image's sum of squared
// deviations, so a constant window reads about 1e-8 rather than 0.
LocalContrast windowedStdDev(const MaskedImage& image, uint32_t radius);

// The same over pixels covered in both, with the window's covariance of `a` and `b` in place of
// the variance: sqrt(max(cov, 0)). For two renders of one view with independent sampling noise
// (different seeds) the noise drops out of the covariance's expectation, so noise does not pass
// for contrast; windowedStdDev(image) is windowedCovariance(image, image).
LocalContrast windowedCovariance(const MaskedImage& a, const MaskedImage& b, uint32_t radius);

// log(max(L, floor)) of every pixel's Rec. 709 luminance, covered where alpha >
// 0.5 in `coverageFrom` (background pixels hold 0). Throws lw::Error unless
// floor > 0 and both images have the same size.
MaskedImage logLuminance(const ImageRGBA32F& image, const ImageRGBA32F& coverageFrom, double floor);

struct ContrastComparison {
    uint32_t radius = 0;
    size_t windows = 0;  // fully covered windows (the same for both images)
    double warped = 0.0, unwarped = 0.0, ratio = 0.0;
};

struct ImageComparison {
    size_t surfacePixels = 0;
    double luminanceFloor = 0.0;  // absolute floor of the logs, the same for both images
    double meanLuminanceWarped = 0.0, meanLuminanceUnwarped = 0.0, luminanceRatio = 0.0;
    std::vector<ContrastComparison> contrast;  // one per radius, in the order asked
};

// The measures of `warped` against `unwarped` (linear HDR, same size). Surface
// pixels: alpha > 0.5 in `warped`. The log floor is relativeFloor times the
// mean unwarped surface luminance, applied to both images so the contrast ratio
// compares like with like. Ratios are warped / unwarped (0 when the unwarped
// value is 0). Throws lw::Error for different sizes or an image without surface
// pixels.
ImageComparison compareImages(const ImageRGBA32F& warped, const ImageRGBA32F& unwarped, std::span<const uint32_t> radii,
                              double relativeFloor = 1e-3);

}  // namespace lw
