#pragma once
// The page of `lightwarp gallery` (docs/reports.md): one row per model and look, a column per
// technique (its picture, linked at full size, and its measures against unwarped), a 1:1
// slider between unwarped and a technique chosen in the row, and measures that sort the rows.
// Plain HTML with a little inline JavaScript: no other file than the pictures.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lightwarp/image_metrics.hpp"

namespace lw::cli {

struct GalleryPicture {
    std::string technique;
    std::string file;                         // in the page's folder
    std::optional<ImageComparison> measures;  // against unwarped; none for unwarped and curvature
    std::string strength;                     // the auto strength chosen (strengthText); empty without
};

// One model under one look.
struct GalleryLook {
    std::string title;                     // "Lambert, delta lights"
    std::string comparePicture;            // the labelled side-by-side picture
    std::vector<GalleryPicture> pictures;  // in the page's technique order
};

struct GalleryModel {
    std::string name;   // the model's file (or built-in) name
    std::string error;  // why it did not load; empty when it did
    std::vector<GalleryLook> looks;
};

struct GalleryPage {
    uint32_t width = 0, height = 0;  // of every picture
    uint32_t frames = 0;
    std::string environment, device;
    double seconds = 0;
    bool interrupted = false;             // the models and looks rendered until a signal
    std::vector<std::string> techniques;  // the columns; `unwarped` among them
    std::vector<GalleryModel> models;
};

// The page's HTML. The URL's hash sets its initial view and follows the page's controls:
// `technique=NAME` (compared with unwarped in every row), `split=P` (the slider, 0..100 %: unwarped
// left of it) and `sort=[-]TECHNIQUE.MEASURE` (r2, r5 or luminance; `-`: descending).
std::string galleryPageHtml(const GalleryPage& page);

// galleryPageHtml(page), written atomically to `file`.
void writeGalleryPage(const std::filesystem::path& file, const GalleryPage& page);

}  // namespace lw::cli
