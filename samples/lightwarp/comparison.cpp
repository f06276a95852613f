#include "comparison.hpp"

#include <algorithm>
#include <cstdio>

#include "default_graph.hpp"
#include "label.hpp"

namespace lw::cli {
namespace {

// The unwarped baseline's linear radiance, what every technique is measured against.
constexpr const char* kUnwarpedLinear = "unwarped.color";

// Equally sized RGBA images next to each other, each with its label at the top
// left.
ImageRGBA32F labelledSideBySide(const std::vector<std::pair<const ImageRGBA32F*, const char*>>& panels) {
    ImageRGBA32F result{0, panels.front().first->height, {}};
    for (const auto& [panel, label] : panels) result.width += panel->width;
    result.texels.assign(size_t(result.width) * result.height * 4, 0.0f);
    // Glyph pixels 2x2 from 300 rows up, 1x1 below: the label stays about 1/20 of
    // the height.
    const uint32_t scale = std::max(1u, result.height / 150);
    uint32_t x0 = 0;
    for (const auto& [panel, label] : panels) {
        for (uint32_t y = 0; y < panel->height; ++y)
            std::copy_n(&panel->texels[size_t(y) * panel->width * 4], panel->width * 4,
                        &result.texels[(size_t(y) * result.width + x0) * 4]);
        drawLabel(result, x0 + scale * 2, scale * 2, label, scale);
        x0 += panel->width;
    }
    return result;
}

}  // namespace

std::vector<std::string> compareSlots(std::span<const Technique* const> techniques) {
    // Without techniques nothing is compared: the unwarped node is neither needed nor, in a
    // graph of the user's, there.
    if (techniques.empty()) return {};
    std::vector<std::string> slots{kUnwarpedLinear};
    for (const Technique* technique : techniques) {
        slots.push_back(technique->display);
        if (technique->linear) slots.push_back(technique->linear);
    }
    std::sort(slots.begin(), slots.end());
    slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
    return slots;
}

Comparison makeComparison(const std::map<std::string, ImageRGBA32F>& images, std::span<const Technique* const> techniques) {
    Comparison comparison;
    std::vector<std::pair<const ImageRGBA32F*, const char*>> panels;
    for (const Technique* technique : techniques) {
        panels.emplace_back(&images.at(technique->display), technique->name);
        if (technique->linear && technique->linear != std::string(kUnwarpedLinear))
            comparison.measures.push_back(
                {technique->name, compareImages(images.at(technique->linear), images.at(kUnwarpedLinear), kContrastRadii)});
    }
    comparison.picture = labelledSideBySide(panels);
    return comparison;
}

namespace {

nlohmann::ordered_json measuresJson(const ImageComparison& measures) {
    nlohmann::ordered_json contrast = nlohmann::ordered_json::array();
    for (const ContrastComparison& c : measures.contrast)
        contrast.push_back({{"radius", c.radius},
                            {"windows", c.windows},
                            {"technique", c.warped},
                            {"unwarped", c.unwarped},
                            {"ratio", c.ratio}});
    return {{"surface_pixels", measures.surfacePixels},
            {"luminance_floor", measures.luminanceFloor},
            {"mean_luminance",
             {{"technique", measures.meanLuminanceWarped},
              {"unwarped", measures.meanLuminanceUnwarped},
              {"ratio", measures.luminanceRatio}}},
            {"local_contrast", contrast}};
}

}  // namespace

nlohmann::ordered_json toJson(std::span<const TechniqueMeasures> measures) {
    nlohmann::ordered_json json = nlohmann::ordered_json::object();
    for (const TechniqueMeasures& m : measures) json[m.technique] = measuresJson(m.measures);
    return json;
}

std::string ratiosText(const ImageComparison& measures) {
    std::string text = "contrast";
    char buffer[64];
    for (size_t k = 0; k < measures.contrast.size(); ++k) {
        const ContrastComparison& c = measures.contrast[k];
        std::snprintf(buffer, sizeof buffer, "%s r%u x%.3f", k ? "," : "", c.radius, c.ratio);
        text += buffer;
    }
    std::snprintf(buffer, sizeof buffer, ", luminance x%.3f", measures.luminanceRatio);
    return text + buffer;
}

std::string ratiosText(std::span<const TechniqueMeasures> measures) {
    std::string text;
    for (const TechniqueMeasures& m : measures)
        text += (text.empty() ? "" : " | ") + m.technique + "/unwarped " + ratiosText(m.measures);
    return text;
}

}  // namespace lw::cli
