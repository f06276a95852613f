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
    std::map<std::string, ImageRGBA32F> images;  // by graph slot; none when interrupted
    ProfileCapture capture;                      // resolution and compile time filled in
    bool interrupted = false;                    // a signal stopped it: capture holds the frames done
};

// Builds setup.nodes into a fresh render graph, renders `frames` frames, waits
// for them and reads back `slots` (made outputs of setup.nodes where they are
// not yet). Throws lw::Error when validation is on and reported anything, or
// naming the resolution when the device cannot hold the graph's images. Stops
// at the next frame boundary after SIGINT/SIGTERM (interrupt.hpp).
// Nothing is in flight afterwards, so the setup's model may be replaced.
RenderResult renderAndRead(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots);

}  // namespace lw::cli
