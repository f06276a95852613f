#pragma once
// The render path `render` and `gallery` share: a setup's graph rendered for
// some frames, validation checked, chosen outputs read back, and the GPU
// timings of those frames.
#include <map>
#include <string>
#include <vector>

#include "lightwarp/image_io.hpp"
#include "lightwarp/profile_report.hpp"
#include "render_setup.hpp"

namespace lw::cli {

struct RenderResult {
    std::map<std::string, ImageRGBA32F> images;  // by graph slot
    ProfileCapture capture;                      // resolution and compile time filled in
};

// Builds setup.nodes into a fresh render graph, renders `frames` frames, waits
// for them and reads back `slots` (made outputs of setup.nodes where they are
// not yet). Throws lw::Error when validation is on and reported anything.
// Nothing is in flight afterwards, so the setup's model may be replaced.
RenderResult renderAndRead(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots);

}  // namespace lw::cli
