#pragma once
// `--compare` of the built-in graph: the panels of the chosen techniques side by side with
// labels (unwarped | warped | curvature by default), and the measures of each technique's
// linear image against the unwarped one (lw::compareImages, docs/reports.md).
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightwarp/image_io.hpp"
#include "lightwarp/image_metrics.hpp"
#include "techniques.hpp"

namespace lw::cli {

// Window radii of the local contrast measure.
inline constexpr uint32_t kContrastRadii[] = {2, 5};

// The slots a comparison of `techniques` reads: their panels and linear images, and the
// unwarped linear image they are measured against.
std::vector<std::string> compareSlots(std::span<const Technique* const> techniques);

// A technique's measures against `unwarped` (lw::compareImages, warped = the technique).
struct TechniqueMeasures {
    std::string technique;
    ImageComparison measures;
};

struct Comparison {
    ImageRGBA32F picture;                     // display values: the techniques' panels in order, labelled
    std::vector<TechniqueMeasures> measures;  // every measured technique but `unwarped`, in order
};

// From the images read back from compareSlots(techniques).
Comparison makeComparison(const std::map<std::string, ImageRGBA32F>& images, std::span<const Technique* const> techniques);

// The report's "compare" section (docs/reports.md): the measures keyed by technique.
nlohmann::ordered_json toJson(std::span<const TechniqueMeasures> measures);

// "contrast r2 x1.31, r5 x1.18, luminance x0.97": the technique / unwarped ratios.
std::string ratiosText(const ImageComparison& measures);
// "warped/unwarped contrast r2 x1.31, ... | cavity/unwarped ...", every technique measured.
std::string ratiosText(std::span<const TechniqueMeasures> measures);

}  // namespace lw::cli
