#pragma once
// Text labels drawn into display images with a built-in bitmap font (no font files): 5x7
// glyphs plus a descender row, for lowercase letters, digits and . , - _ : / = + ( ) %;
// uppercase is drawn as lowercase, anything else as a hollow box.
#include <cstdint>
#include <string_view>

#include "lightwarp/image_io.hpp"

namespace lw::cli {

// Height in pixels of a label strip drawn at `scale` (glyph pixels per font
// pixel).
uint32_t labelHeight(uint32_t scale);

// Writes `text` in white at (x, y), its top-left corner, on a strip darkened to
// a quarter of the image below it, so it reads on any background. `image` holds
// display values (0..1); the strip gets alpha 1. Clipped to the image.
void drawLabel(ImageRGBA32F& image, uint32_t x, uint32_t y, std::string_view text, uint32_t scale);

}  // namespace lw::cli
