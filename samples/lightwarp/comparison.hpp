#pragma once
// `--compare` of the built-in graph: unwarped | warped | curvature side by side
// with labels, and the measures of the warped against the unwarped linear
// images (lw::compareImages, docs/reports.md).
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightwarp/image_io.hpp"
#include "lightwarp/image_metrics.hpp"

namespace lw::cli {

// Window radii of the local contrast measure.
inline constexpr uint32_t kContrastRadii[] = {2, 5};

// The slots of the built-in graph a comparison reads.
std::vector<std::string> compareSlots();

struct Comparison {
    ImageRGBA32F picture;  // display values: unwarped | warped | curvature, labelled
    ImageComparison measures;
};

// From the images read back from compareSlots().
Comparison makeComparison(const std::map<std::string, ImageRGBA32F>& images);

// The report's "compare" section (docs/reports.md).
nlohmann::ordered_json toJson(const ImageComparison& measures);

// "contrast r2 x1.31, r5 x1.18, luminance x0.97": the warped / unwarped ratios.
std::string ratiosText(const ImageComparison& measures);

}  // namespace lw::cli
